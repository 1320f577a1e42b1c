//! A built-in procedural scene, so aerate runs with no input files: a still
//! pool in a glass-like box, with a ball of water dropped into it. Particles
//! of the ball fall ballistically and come to rest when they reach the pool
//! surface, so each frame is cheap to make and the same on every machine.
//!
//! It is kinematic, not a fluid solver: it exists to exercise the bubble
//! engine end to end (air is trapped under the falling ball and between
//! its particles and the pool).

use aerate_core::{Aabb, Vec3};

/// Gravity (m/s^2).
const G: f32 = 9.81;

/// The scene: a pool and a falling ball of water.
#[derive(Clone, Debug)]
pub struct DropScene {
    /// Particle spacing (m).
    pub spacing: f32,
    /// The container (m).
    pub container: Aabb,
    pool_depth: f32,
    pool: Vec<Vec3>,
    ball: Vec<Vec3>,
    ball_v0: Vec<Vec3>,
}

impl DropScene {
    /// A pool 0.6 m x 0.6 m, 0.2 m deep, and a ball of radius 0.12 m dropped
    /// from 0.45 m; `spacing` (m) sets the particle count. In 2D the scene
    /// is one particle layer thick.
    #[must_use]
    pub fn new(spacing: f32, two_d: bool, seed: u64) -> Self {
        let width = 0.6;
        let pool_depth = 0.2;
        let n = (width / spacing) as i32;
        let nd = (pool_depth / spacing) as i32;
        let nz = if two_d { 1 } else { n };
        let mut rng = seed | 1;
        let mut jitter = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            ((rng >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 0.1 * spacing
        };
        let z_of = |k: i32| {
            if two_d {
                0.0
            } else {
                (k as f32 + 0.5) * spacing
            }
        };
        let mut pool = Vec::new();
        for i in 0..n {
            for j in 0..nd {
                for k in 0..nz {
                    pool.push(Vec3::new(
                        (i as f32 + 0.5) * spacing + jitter(),
                        (j as f32 + 0.5) * spacing + jitter(),
                        z_of(k) + if two_d { 0.0 } else { jitter() },
                    ));
                }
            }
        }
        let centre = Vec3::new(0.5 * width, 0.45, if two_d { 0.0 } else { 0.5 * width });
        let r = 0.12;
        let m = (r / spacing) as i32;
        let mut ball = Vec::new();
        let mut ball_v0 = Vec::new();
        for i in -m..=m {
            for j in -m..=m {
                for k in if two_d { 0..=0 } else { -m..=m } {
                    let d = Vec3::new(i as f32, j as f32, k as f32) * spacing;
                    if d.length() <= r {
                        ball.push(centre + d);
                        // A slight spread, so the ball opens as it falls.
                        ball_v0.push(Vec3::new(d.x, 0.0, d.z) * 2.0);
                    }
                }
            }
        }
        let depth = if two_d { spacing } else { width };
        Self {
            spacing,
            container: Aabb::new(
                Vec3::new(0.0, 0.0, if two_d { -spacing } else { 0.0 }),
                Vec3::new(width, 0.8, depth),
            ),
            pool_depth,
            pool,
            ball,
            ball_v0,
        }
    }

    /// Number of water particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.pool.len() + self.ball.len()
    }

    /// True when the scene has no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Positions (m) and velocities (m/s) at time `t` (s), into reused buffers.
    pub fn frame_into(&self, t: f32, positions: &mut Vec<Vec3>, velocities: &mut Vec<Vec3>) {
        positions.clear();
        velocities.clear();
        positions.extend_from_slice(&self.pool);
        velocities.extend(std::iter::repeat_n(Vec3::ZERO, self.pool.len()));
        let top = self.pool_depth;
        for (p0, v0) in self.ball.iter().zip(&self.ball_v0) {
            let mut p = *p0 + *v0 * t - Vec3::new(0.0, 0.5 * G * t * t, 0.0);
            let mut v = *v0 - Vec3::new(0.0, G * t, 0.0);
            // Particles that reached the pool rest on top of it, spread out.
            if p.y < top + (p0.y - 0.33) {
                p.y = top + (p0.y - 0.33).max(0.0) * 0.5;
                v = Vec3::ZERO;
            }
            p = p.clamp(self.container.min, self.container.max);
            positions.push(p);
            velocities.push(v);
        }
    }
}
