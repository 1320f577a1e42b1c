//! Fixed-point velocities: the quantum, the quantisation, the per-voxel
//! accumulator, and the count of particles that could not be binned.

use super::Cell;
use crate::math::Vec3;

/// Fixed-point velocity resolution: `2^-16` cells per second.
const VELOCITY_FRACTION_BITS: i32 = 16;
/// Largest accepted velocity component, in quanta (`2^36` quanta is `2^20`
/// cells per second: a particle crossing a million voxels per second is
/// treated as corrupt input). With i64 sums, a cell may hold `2^27` particles.
const VELOCITY_QUANTA_MAX: f64 = (1u64 << 36) as f64;

/// Size of one velocity quantum (m/s) for a cell size (m).
#[must_use]
pub fn velocity_quantum(cell_size: f32) -> f64 {
    f64::from(cell_size) / f64::from(1u32 << VELOCITY_FRACTION_BITS)
}

/// Converts a velocity to fixed-point quanta (rounded to nearest, halves to
/// even), or `None` if a component is out of the accepted range or not
/// finite.
#[inline]
#[must_use]
pub fn quantize_velocity(v: Vec3, inv_quantum: f64) -> Option<[i64; 3]> {
    let (x, y, z) = (
        f64::from(v.x) * inv_quantum,
        f64::from(v.y) * inv_quantum,
        f64::from(v.z) * inv_quantum,
    );
    // One test for all three (NaN fails it too), and no early exit between
    // the axes.
    let inside = (x.abs() <= VELOCITY_QUANTA_MAX)
        & (y.abs() <= VELOCITY_QUANTA_MAX)
        & (z.abs() <= VELOCITY_QUANTA_MAX);
    if !inside {
        return None;
    }
    let r = crate::math::round_even_f64;
    Some([r(x), r(y), r(z)])
}

/// sums (32 B, so a particle's update touches one half cache line).
#[derive(Clone, Copy, Debug, Default)]
#[repr(align(32))]
pub(super) struct Acc {
    pub(super) sum: [i64; 3],
    pub(super) water: u32,
    /// The neighbours (bits of the 27-offset block, see [`reach_bits`]) that
    /// the voxel's particles' spheres reach: trapped air's water. ORed, so
    /// any order and split gives the same bits. (It fills the padding.)
    pub(super) reach: u32,
}

/// The neighbours of its voxel that a particle's sphere of radius `r`
/// (voxels, at most one half: `r2 = r * r`) reaches, as bits of the
/// 27-offset block, bit `9 (x + 1) + 3 (y + 1) + (z + 1)`; `f` are the
/// particle's fractions across its voxel, a flattened 2D axis ignored. A
/// radius of at most half a voxel reaches only toward the nearer face on
/// each axis: the three faces, three edges and the corner on those sides
/// are tested, with no branch.
#[inline]
pub(crate) fn reach_bits(f: [f32; 3], r2: f32, flat: Option<usize>) -> u32 {
    let mut d2 = [0.0f32; 3];
    let mut high = 0usize;
    for axis in 0..3 {
        let (lo, hi) = (f[axis], 1.0 - f[axis]);
        let d = lo.min(hi);
        d2[axis] = d * d;
        high |= usize::from(hi < lo) << axis;
    }
    if let Some(a) = flat {
        d2[a] = 4.0;
    }
    let [dx, dy, dz] = d2;
    // Which of the 7 neighbours toward the nearer sides are reached (faces
    // x, y, z, edges xy, xz, yz, the corner), then where they are.
    let near = usize::from(dx < r2)
        | usize::from(dy < r2) << 1
        | usize::from(dz < r2) << 2
        | usize::from(dx + dy < r2) << 3
        | usize::from(dx + dz < r2) << 4
        | usize::from(dy + dz < r2) << 5
        | usize::from(dx + dy + dz < r2) << 6;
    REACH[high][near]
}

/// [`reach_bits`]' table: for the sides (bit a set: the high side of axis
/// a) and the 7 near-neighbour bits, the 27-offset block bits.
static REACH: [[u32; 128]; 8] = {
    let mut t = [[0u32; 128]; 8];
    let mut high = 0;
    while high < 8 {
        let (sx, sy, sz) = (
            9 * (2 * (high & 1) as i32 - 1),
            3 * (2 * ((high >> 1) & 1) as i32 - 1),
            2 * ((high >> 2) & 1) as i32 - 1,
        );
        let offsets = [sx, sy, sz, sx + sy, sx + sz, sy + sz, sx + sy + sz];
        let mut near = 0;
        while near < 128 {
            let mut bits = 0u32;
            let mut k = 0;
            while k < 7 {
                if near & (1 << k) != 0 {
                    bits |= 1 << (13 + offsets[k]) as u32;
                }
                k += 1;
            }
            t[high][near] = bits;
            near += 1;
        }
        high += 1;
    }
    t
};

impl Acc {
    /// The voxel's count and mean velocity, for a velocity quantum (m/s).
    #[inline]
    pub(super) fn mean(&self, quantum: f64) -> Cell {
        let n = f64::from(self.water);
        Cell {
            water: self.water,
            velocity: Vec3::new(
                (self.sum[0] as f64 * quantum / n) as f32,
                (self.sum[1] as f64 * quantum / n) as f32,
                (self.sum[2] as f64 * quantum / n) as f32,
            ),
        }
    }
}

/// Water particles that [`Grid::classify`] did not bin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Skipped {
    /// Position or velocity held NaN or an infinity.
    pub non_finite: u64,
    /// Position outside the key range or velocity beyond `2^20` cells per second.
    pub out_of_range: u64,
}

impl core::ops::AddAssign for Skipped {
    fn add_assign(&mut self, other: Self) {
        self.non_finite += other.non_finite;
        self.out_of_range += other.out_of_range;
    }
}
