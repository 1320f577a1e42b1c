//! Fixed-point velocities: the quantum, the quantisation, the per-voxel
//! accumulator, and the count of particles that could not be binned.

use super::Cell;
use crate::math::Vec3;

/// Fixed-point velocity resolution: `2^-16` cells per second.
const VELOCITY_FRACTION_BITS: i32 = 16;
/// Largest accepted velocity component, in quanta (`2^36` quanta is `2^20`
/// cells per second: a particle crossing a million voxels per second is
/// treated as corrupt input). With i64 sums, a cell may hold `2^27` particles.
pub(super) const VELOCITY_QUANTA_MAX: f64 = (1u64 << 36) as f64;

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
    /// The neighbours (bits of the 27-offset block, see [`ReachTable`]) that
    /// the voxel's particles' spheres reach: trapped air's water. ORed, so
    /// any order and split gives the same bits. (It fills the padding.)
    pub(super) reach: u32,
}

/// Sub-voxel resolution of the coverage test: a particle's position snaps
/// to the centre of its `1/32` of a voxel on each axis (an error of at most
/// `sqrt(3)/64` of a voxel), so its reach is two table look-ups. The binning
/// computes `floor(32 t)` in place of `floor(t)` (`t` the position in
/// voxels; exact in f64), whose high bits are the voxel and low bits the
/// sub-voxel.
pub(crate) const SUB_BITS: u32 = 5;
const SUBS: usize = 1 << SUB_BITS;

/// The neighbours of its voxel that a particle's sphere reaches, by the
/// particle's sub-voxel ([`SUB_BITS`] on each axis, so `32^3` entries of
/// 2 B): the sides toward which the nearer faces lie (3 bits) and which of
/// the 7 neighbours on those sides the sphere reaches (faces x, y, z, edges
/// xy, xz, yz, the corner), which [`REACH`] turns into bits of the
/// 27-offset block, bit `9 (x + 1) + 3 (y + 1) + (z + 1)`.
#[derive(Clone, Debug)]
pub(crate) struct ReachTable {
    code: alloc::boxed::Box<[u16; SUBS * SUBS * SUBS]>,
}

impl ReachTable {
    /// The table for a sphere of radius `r` voxels (at most one half: it
    /// reaches only toward the nearer face on each axis), a flattened 2D axis
    /// ignored. `None` for a radius of 0 (no reach).
    pub(crate) fn new(r: f32, flat: Option<usize>) -> Option<Self> {
        if r.is_nan() || r <= 0.0 {
            return None;
        }
        let r = f64::from(r.min(0.5));
        let r2 = r * r;
        let mut code = alloc::boxed::Box::new([0u16; SUBS * SUBS * SUBS]);
        for (index, entry) in code.iter_mut().enumerate() {
            let mut d2 = [0.0f64; 3];
            let mut high = 0u16;
            for (axis, d2a) in d2.iter_mut().enumerate() {
                let sub = (index >> (SUB_BITS as usize * (2 - axis))) & (SUBS - 1);
                // The snapped position's fraction across the voxel, and its
                // distance to the nearer face, in voxels.
                let f = (sub as f64 + 0.5) / SUBS as f64;
                let upper = 2 * sub >= SUBS;
                let d = if upper { 1.0 - f } else { f };
                if Some(axis) == flat {
                    *d2a = 4.0;
                } else {
                    *d2a = d * d;
                    high |= u16::from(upper) << axis;
                }
            }
            let [dx, dy, dz] = d2;
            let near = u16::from(dx < r2)
                | u16::from(dy < r2) << 1
                | u16::from(dz < r2) << 2
                | u16::from(dx + dy < r2) << 3
                | u16::from(dx + dz < r2) << 4
                | u16::from(dy + dz < r2) << 5
                | u16::from(dx + dy + dz < r2) << 6;
            *entry = high << 7 | near;
        }
        Some(Self { code })
    }

    /// The block bits a particle reaches, from its sub-voxel on each axis
    /// (the low [`SUB_BITS`] bits of `floor(32 t)`).
    #[inline]
    pub(crate) fn bits(&self, sub: [u32; 3]) -> u32 {
        self.bits_at(Self::pack(sub))
    }

    /// The sub-voxels of each axis in one index, `x << 10 | y << 5 | z`.
    #[inline]
    pub(crate) fn pack(sub: [u32; 3]) -> usize {
        (sub[0] as usize) << (2 * SUB_BITS) | (sub[1] as usize) << SUB_BITS | sub[2] as usize
    }

    /// [`ReachTable::bits`] of the sub-voxels `index` packs
    /// ([`ReachTable::pack`]).
    #[inline]
    pub(crate) fn bits_at(&self, index: usize) -> u32 {
        let code = usize::from(self.code[index & (SUBS * SUBS * SUBS - 1)]);
        REACH[(code >> 7) & 7][code & 127]
    }
}

/// [`ReachTable`]'s second table: for the sides (bit a set: the high side of axis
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
    /// Adds another part's count, sums and reach bits (integers and bits:
    /// any order of parts gives the same voxel).
    #[inline]
    pub(super) fn add(&mut self, other: &Acc) {
        self.water += other.water;
        self.reach |= other.reach;
        for (s, o) in self.sum.iter_mut().zip(other.sum) {
            *s += o;
        }
    }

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
