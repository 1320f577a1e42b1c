/* aerate's C ABI in a solver loop: a pool with a pocket of air that closes,
 * stepped for 24 frames; prints each frame's counts and the bubbles of the
 * last frame (ids, and the bits of their positions and radii, to compare
 * exactly with the Rust API's).
 *
 * Build (from the repository's root, after `cargo build --release -p aerate-capi`):
 *   cc -std=c11 -O2 -Icapi/include capi/examples/step.c \
 *      target/release/libaerate_capi.a -lm -lpthread -ldl -o step
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "aerate.h"

#define SPACING 0.02f
#define NX 30
#define NY 20
#define NZ 30

/* The water at frame k: a lattice pool with a spherical hole whose chimney
 * to the surface closes at frame 6. Returns the particle count. */
static size_t water(int k, float *pos, float *vel) {
    size_t n = 0;
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NY; j++)
            for (int l = 0; l < NZ; l++) {
                float x = ((float)i + 0.5f) * SPACING;
                float y = ((float)j + 0.5f) * SPACING;
                float z = ((float)l + 0.5f) * SPACING;
                float dx = x - 0.3f, dy = y - 0.2f, dz = z - 0.3f;
                int hole = dx * dx + dy * dy + dz * dz < 0.1f * 0.1f;
                int chimney = k < 6 && dx * dx + dz * dz < 0.04f * 0.04f && y > 0.2f;
                if (hole || chimney) continue;
                pos[3 * n] = x;
                pos[3 * n + 1] = y;
                pos[3 * n + 2] = z;
                vel[3 * n] = 0.0f;
                vel[3 * n + 1] = 0.0f;
                vel[3 * n + 2] = 0.0f;
                n++;
            }
    return n;
}

static unsigned bits(float f) {
    unsigned u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static int check(AerateStatus s) {
    if (s != AERATE_STATUS_OK) {
        fprintf(stderr, "aerate: %s\n", aerate_last_error());
        exit(1);
    }
    return 0;
}

int main(void) {
    AerateParams *params = aerate_params_new(SPACING);
    float lo[3] = {0.0f, 0.0f, 0.0f}, hi[3] = {0.6f, 0.6f, 0.6f};
    check(aerate_params_set_bounds(params, lo, hi));
    check(aerate_params_set_number(params, "seed", 7));
    check(aerate_params_set_text(params, "radius_distribution", "lognormal"));
    AerateSim *sim = NULL;
    check(aerate_sim_new(params, &sim));
    aerate_params_free(params);

    float *pos = malloc(sizeof(float) * 3 * NX * NY * NZ);
    float *vel = malloc(sizeof(float) * 3 * NX * NY * NZ);
    for (int k = 0; k < 24; k++) {
        size_t n = water(k, pos, vel);
        AerateStepStats st;
        check(aerate_sim_step(sim, pos, vel, n, 1.0f / 24.0f, &st));
        printf("frame %d: %zu water, %llu emitted, %llu alive\n", k + 1, n,
               (unsigned long long)st.emitted, (unsigned long long)st.alive);
    }
    size_t count = aerate_sim_bubble_count(sim);
    const float *p = aerate_sim_positions(sim);
    const float *r = aerate_sim_radii(sim);
    const uint64_t *id = aerate_sim_ids(sim);
    for (size_t b = 0; b < count; b++)
        printf("%llu %08x %08x %08x %08x\n", (unsigned long long)id[b], bits(p[3 * b]),
               bits(p[3 * b + 1]), bits(p[3 * b + 2]), bits(r[b]));
    aerate_sim_free(sim);
    free(pos);
    free(vel);
    return 0;
}
