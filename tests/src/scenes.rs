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

/// How a still pool is sampled: the ways solvers place their particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// A regular lattice (an SPH start, SPlisHSPlasH's fluid blocks).
    Lattice,
    /// 8 particles per FLIP cell of twice the spacing, each uniform in its
    /// octant (a FLIP solver's seeding).
    Flip,
    /// A settled position-based pool: hexagonal close packing of spacing
    /// `spacing`, each particle nudged by up to 15% of it.
    Settled,
}

/// A still pool of `size` (m) resting on y = 0 at `spacing`, sampled as
/// `sampling` does, at rest.
#[must_use]
pub fn sampled_pool(seed: u64, size: Vec3, spacing: f32, sampling: Sampling) -> Water {
    let mut rng = SplitMix::new(seed ^ 0x5a3b_1e00);
    let mut w = Water::default();
    match sampling {
        Sampling::Lattice => {
            let n = (size / spacing).floor().as_ivec3();
            for i in 0..n.x {
                for j in 0..n.y {
                    for k in 0..n.z {
                        let p = (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * spacing;
                        w.push(p, Vec3::ZERO);
                    }
                }
            }
        }
        Sampling::Flip => {
            let dx = 2.0 * spacing;
            let n = (size / dx).floor().as_ivec3();
            for i in 0..n.x {
                for j in 0..n.y {
                    for k in 0..n.z {
                        for o in 0..8 {
                            let oct =
                                Vec3::new((o & 1) as f32, ((o >> 1) & 1) as f32, (o >> 2) as f32);
                            let u = Vec3::new(rng.unit(), rng.unit(), rng.unit());
                            let p =
                                (Vec3::new(i as f32, j as f32, k as f32) * 2.0 + oct + u) * spacing;
                            w.push(p, Vec3::ZERO);
                        }
                    }
                }
            }
        }
        Sampling::Settled => {
            // Hexagonal close packing: rows at spacing, layers offset.
            let (dy, dz) = (
                spacing * (2.0f32 / 3.0).sqrt(),
                spacing * 3.0f32.sqrt() / 2.0,
            );
            let (nx, ny, nz) = (
                (size.x / spacing) as i32,
                (size.y / dy) as i32,
                (size.z / dz) as i32,
            );
            for j in 0..ny {
                for k in 0..nz {
                    for i in 0..nx {
                        let shift_x = if (k + j) % 2 == 0 { 0.0 } else { 0.5 };
                        let shift_z = if j % 2 == 0 { 0.0 } else { 1.0 / 3.0 };
                        let p = Vec3::new(
                            (i as f32 + 0.5 + shift_x) * spacing,
                            (j as f32 + 0.5) * dy,
                            (k as f32 + 0.5 + shift_z) * dz,
                        );
                        let nudge = (Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5) * 0.3;
                        w.push(p + nudge * spacing, Vec3::ZERO);
                    }
                }
            }
        }
    }
    w
}

/// An air cavity in a pool: a sphere of air (m) that a vertical chimney
/// joins to the open air above the pool until `close` (s), closed after,
/// and filled with water from `collapse` (s) on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cavity {
    /// The sphere's centre at time 0 (m).
    pub centre: Vec3,
    /// Its radius (m).
    pub radius: f32,
    /// The chimney's radius (m).
    pub chimney: f32,
    /// When the chimney closes (s).
    pub close: f32,
    /// When water fills the cavity (s).
    pub collapse: f32,
}

impl Cavity {
    /// A pocket of `radius` (m) at `centre` that the water keeps closed
    /// from the start and never fills.
    #[must_use]
    pub fn closed(centre: Vec3, radius: f32) -> Self {
        Self {
            centre,
            radius,
            chimney: 0.0,
            close: 0.0,
            collapse: f32::INFINITY,
        }
    }

    /// True when `p` is air at time `t` in a pool whose surface is at
    /// height `top` (m), the cavity carried by `drift` (m/s).
    #[must_use]
    pub fn is_air(&self, p: Vec3, t: f32, top: f32, drift: Vec3) -> bool {
        if t >= self.collapse {
            return false;
        }
        let c = self.centre + drift * t;
        if (p - c).length() < self.radius {
            return true;
        }
        let (dx, dz) = (p.x - c.x, p.z - c.z);
        t < self.close
            && p.y > c.y
            && p.y < top + 1.0
            && dx * dx + dz * dz < self.chimney * self.chimney
    }
}

/// A pool 12 spacings wide with one cavity whose chimney closes at 0.05 s
/// and which water fills at 0.3 s, at time `t` (s): the fuzz targets'
/// closing cavity (and their regression tests').
#[must_use]
pub fn closing_cavity_of(spacing: f32, t: f32) -> Water {
    let side = spacing * 12.0;
    let c = Cavity {
        centre: Vec3::new(0.5, 0.4, 0.5) * side,
        radius: 0.25 * side,
        chimney: 0.1 * side,
        close: 0.05,
        collapse: 0.3,
    };
    cavity_pool(
        Vec3::new(side, 0.8 * side, side),
        spacing,
        Vec3::ZERO,
        &[c],
        t,
    )
}

/// A pool `size` (m) on y = 0, sampled on a jittered lattice of `spacing`,
/// moving at `drift` (m/s; the particles move with it and wrap around in x
/// and z, so the pool stays in place), with `cavities`, at time `t` (s).
#[must_use]
pub fn cavity_pool(size: Vec3, spacing: f32, drift: Vec3, cavities: &[Cavity], t: f32) -> Water {
    let mut rng = SplitMix::new(0xca71_7e00);
    let n = (size / spacing).floor().as_ivec3();
    let mut w = Water::default();
    for i in 0..n.x {
        for j in 0..n.y {
            for k in 0..n.z {
                let jitter = (Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5) * 0.2;
                let mut p = (Vec3::new(i as f32, j as f32, k as f32) + 0.5 + jitter) * spacing;
                p += drift * t;
                p.x = p.x.rem_euclid(size.x);
                p.z = p.z.rem_euclid(size.z);
                if cavities.iter().any(|c| c.is_air(p, t, size.y, drift)) {
                    continue;
                }
                w.push(p, drift);
            }
        }
    }
    w
}

/// A drop of water (a ball of radius `r`, m, on a lattice of `spacing`)
/// centred at `centre`, falling at `speed` (m/s), over a still pool of
/// depth `depth` on y = 0 and footprint `side` x `side` (m).
#[must_use]
pub fn drop_over_pool(
    centre: Vec3,
    r: f32,
    speed: f32,
    side: f32,
    depth: f32,
    spacing: f32,
) -> Water {
    let mut w = sampled_pool(7, Vec3::new(side, depth, side), spacing, Sampling::Lattice);
    let n = (r / spacing).ceil() as i32;
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                let d = Vec3::new(i as f32, j as f32, k as f32) * spacing;
                if d.length() <= r {
                    w.push(centre + d, Vec3::new(0.0, -speed, 0.0));
                }
            }
        }
    }
    w
}

/// Water on a lattice of `spacing` filling the boxes `boxes` (m, min and
/// max corners), at rest.
#[must_use]
pub fn boxes(boxes: &[(Vec3, Vec3)], spacing: f32) -> Water {
    let mut w = Water::default();
    for &(lo, hi) in boxes {
        let n = ((hi - lo) / spacing).floor().as_ivec3();
        for i in 0..n.x {
            for j in 0..n.y {
                for k in 0..n.z {
                    let p = lo + (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * spacing;
                    w.push(p, Vec3::ZERO);
                }
            }
        }
    }
    w
}

/// A plunging jet: a still pool of `depth` (m) on the floor, `side` square,
/// and a round jet of radius `r` (m) falling at `speed` (m/s) into its
/// middle, visible for `fall` (m) above the surface and reaching 2
/// spacings under it (the water it has pushed down). Lattices of
/// `spacing`; the jet's particles are moved down by `speed * t`, so
/// frames at successive times show a steady jet whose particles move.
#[must_use]
pub fn plunging_jet(
    side: f32,
    depth: f32,
    r: f32,
    speed: f32,
    fall: f32,
    spacing: f32,
    t: f32,
) -> Water {
    let c = 0.5 * side;
    let inside = |p: Vec3| (p.x - c).powi(2) + (p.z - c).powi(2) <= r * r;
    let under = depth - 2.0 * spacing;
    let mut w = Water::default();
    let n = (side / spacing) as i32;
    let m = (depth / spacing) as i32;
    for i in 0..n {
        for k in 0..n {
            for j in 0..m {
                let p = (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * spacing;
                if !inside(p) || p.y < under {
                    w.push(p, Vec3::ZERO);
                }
            }
            let x = (Vec3::new(i as f32, 0.0, k as f32) + 0.5) * spacing;
            if inside(x) {
                let shift = (speed * t) % spacing;
                let layers = ((depth + fall - under) / spacing) as i32;
                for j in 0..=layers {
                    let y = under + j as f32 * spacing + spacing - shift;
                    if y > under && y < depth + fall {
                        w.push(Vec3::new(x.x, y, x.z), Vec3::new(0.0, -speed, 0.0));
                    }
                }
            }
        }
    }
    w
}
