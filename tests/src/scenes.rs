//! Seeded generators of water clouds. The same seed gives the same cloud on
//! every machine (a SplitMix64 stream, no platform randomness).

use aerate_core::Vec3;

/// A tiny deterministic generator (SplitMix64).
#[derive(Clone, Debug)]
pub struct SplitMix(u64);

impl SplitMix {
    /// A generator from a seed.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u32 << 24) as f32
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in `0..n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// One frame of water: positions (m) and velocities (m/s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Water {
    /// Positions (m).
    pub positions: Vec<Vec3>,
    /// Velocities (m/s).
    pub velocities: Vec<Vec3>,
}

impl Water {
    /// Number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    fn push(&mut self, p: Vec3, v: Vec3) {
        self.positions.push(p);
        self.velocities.push(v);
    }
}

/// A still pool: a box of water `size` (m) on a jittered lattice of
/// `spacing` (m), resting on y = 0, moving slowly.
#[must_use]
pub fn pool(seed: u64, size: Vec3, spacing: f32) -> Water {
    let mut rng = SplitMix::new(seed);
    let n = (size / spacing).ceil().as_ivec3();
    let mut w = Water::default();
    for i in 0..n.x {
        for j in 0..n.y {
            for k in 0..n.z {
                let base = Vec3::new(i as f32, j as f32, k as f32) + 0.5;
                let jitter = Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5;
                let v = Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5;
                w.push((base + 0.2 * jitter) * spacing, 0.05 * v);
            }
        }
    }
    w
}

/// About `n` particles in a still pool whose footprint is twice its depth.
#[must_use]
pub fn pool_of(seed: u64, n: usize, spacing: f32) -> Water {
    let side = (n as f32 / 2.0).cbrt();
    pool(seed, Vec3::new(2.0 * side, side, side) * spacing, spacing)
}

/// About `n` particles in a splash: a pool on the floor with blobs of water
/// falling into it, which leaves many air pockets under the blobs.
#[must_use]
pub fn splash_of(seed: u64, n: usize, spacing: f32) -> Water {
    let mut rng = SplitMix::new(seed ^ 0x5b1a_5400);
    let side = (n as f32 / 4.0).cbrt();
    let mut w = pool(
        seed,
        Vec3::new(2.0 * side, 0.5 * side, 2.0 * side) * spacing,
        spacing,
    );
    let mut left = n.saturating_sub(w.len());
    while left > 0 {
        let centre = Vec3::new(
            rng.range(0.0, 2.0 * side),
            rng.range(0.8 * side, 1.6 * side),
            rng.range(0.0, 2.0 * side),
        ) * spacing;
        let r = rng.range(2.0, 0.12 * side + 3.0) * spacing;
        let count = ((r / spacing).powi(3) * 4.0) as usize + 1;
        let fall = Vec3::new(
            rng.range(-0.5, 0.5),
            -rng.range(0.5, 2.0),
            rng.range(-0.5, 0.5),
        );
        for _ in 0..count.min(left) {
            let d = Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            if d.length_squared() <= 1.0 {
                w.push(centre + d * r, fall);
            }
            left -= 1;
        }
    }
    w
}

/// About `n` particles in a thin sheet two particles thick, curling over,
/// moving fast: the hard case for the method (sheets fold over air).
#[must_use]
pub fn sheet_of(seed: u64, n: usize, spacing: f32) -> Water {
    let mut rng = SplitMix::new(seed ^ 0x54ee_7000);
    let side = ((n / 2) as f32).sqrt();
    let mut w = Water::default();
    for _ in 0..n {
        let u = rng.unit();
        let s = rng.unit() * side * spacing;
        let t = (rng.below(2) as f32 + 0.5 * rng.unit()) * spacing;
        let angle = u * core::f32::consts::PI * 1.5;
        let radius = 0.3 * side * spacing + t;
        let p = Vec3::new(radius * angle.cos(), radius * angle.sin() + radius, s);
        let v = Vec3::new(-angle.sin(), angle.cos(), 0.0) * 2.0;
        w.push(p, v);
    }
    w
}

/// A random water cloud for property tests: a lattice of `n^3` cells, each
/// filled with probability `fill`, holding 1 to 4 jittered particles with
/// random velocities (m/s) up to `speed`.
#[must_use]
pub fn random_cloud(seed: u64, n: u32, cell: f32, fill: f32, speed: f32) -> Water {
    let mut rng = SplitMix::new(seed);
    let mut w = Water::default();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                if rng.unit() >= fill {
                    continue;
                }
                for _ in 0..1 + rng.below(4) {
                    let p = Vec3::new(
                        i as f32 + rng.unit(),
                        j as f32 + rng.unit(),
                        k as f32 + rng.unit(),
                    ) * cell;
                    let v = (Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5) * 2.0 * speed;
                    w.push(p, v);
                }
            }
        }
    }
    w
}
