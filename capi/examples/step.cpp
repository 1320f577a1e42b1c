// aerate's C ABI from C++: the same run as step.c, with the handles owned
// by unique_ptr and errors thrown. Prints the same lines as step.c.
//
// Build (from the repository's root, after `cargo build --release -p aerate-capi`):
//   c++ -std=c++17 -O2 -Icapi/include capi/examples/step.cpp
//       target/release/libaerate_capi.a -lpthread -ldl -o step_cpp
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "aerate.h"

namespace {

void check(AerateStatus s) {
    if (s != AERATE_STATUS_OK) throw std::runtime_error(aerate_last_error());
}

struct ParamsFree {
    void operator()(AerateParams *p) const { aerate_params_free(p); }
};
struct SimFree {
    void operator()(AerateSim *s) const { aerate_sim_free(s); }
};
using Params = std::unique_ptr<AerateParams, ParamsFree>;
using Sim = std::unique_ptr<AerateSim, SimFree>;

constexpr float kSpacing = 0.02f;

// The water at frame k (as step.c): a lattice pool with a spherical hole
// whose chimney to the surface closes at frame 6.
void water(int k, std::vector<float> &pos, std::vector<float> &vel) {
    pos.clear();
    for (int i = 0; i < 30; i++)
        for (int j = 0; j < 20; j++)
            for (int l = 0; l < 30; l++) {
                float x = (static_cast<float>(i) + 0.5f) * kSpacing;
                float y = (static_cast<float>(j) + 0.5f) * kSpacing;
                float z = (static_cast<float>(l) + 0.5f) * kSpacing;
                float dx = x - 0.3f, dy = y - 0.2f, dz = z - 0.3f;
                bool hole = dx * dx + dy * dy + dz * dz < 0.1f * 0.1f;
                bool chimney = k < 6 && dx * dx + dz * dz < 0.04f * 0.04f && y > 0.2f;
                if (hole || chimney) continue;
                pos.insert(pos.end(), {x, y, z});
            }
    vel.assign(pos.size(), 0.0f);
}

unsigned bits(float f) {
    unsigned u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

}  // namespace

int main() try {
    Params params(aerate_params_new(kSpacing));
    if (!params) throw std::runtime_error(aerate_last_error());
    const float lo[3] = {0.0f, 0.0f, 0.0f}, hi[3] = {0.6f, 0.6f, 0.6f};
    check(aerate_params_set_bounds(params.get(), lo, hi));
    check(aerate_params_set_number(params.get(), "seed", 7));
    check(aerate_params_set_text(params.get(), "radius_distribution", "lognormal"));
    AerateSim *raw = nullptr;
    check(aerate_sim_new(params.get(), &raw));
    Sim sim(raw);

    std::vector<float> pos, vel;
    for (int k = 0; k < 24; k++) {
        water(k, pos, vel);
        AerateStepStats st;
        size_t n = pos.size() / 3;
        check(aerate_sim_step(sim.get(), pos.data(), vel.data(), n, 1.0f / 24.0f, &st));
        std::printf("frame %d: %zu water, %llu emitted, %llu alive\n", k + 1, n,
                    static_cast<unsigned long long>(st.emitted),
                    static_cast<unsigned long long>(st.alive));
    }
    size_t count = aerate_sim_bubble_count(sim.get());
    const float *p = aerate_sim_positions(sim.get());
    const float *r = aerate_sim_radii(sim.get());
    const uint64_t *id = aerate_sim_ids(sim.get());
    for (size_t b = 0; b < count; b++)
        std::printf("%llu %08x %08x %08x %08x\n", static_cast<unsigned long long>(id[b]),
                    bits(p[3 * b]), bits(p[3 * b + 1]), bits(p[3 * b + 2]), bits(r[b]));
    return 0;
} catch (const std::exception &e) {
    std::fprintf(stderr, "aerate: %s\n", e.what());
    return 1;
}
