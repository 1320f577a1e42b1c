//! Voxel keys: the point-to-voxel mapping and the key range.

use hashbrown::HashMap;

use super::quantize::SUB_BITS;
use crate::math::{IVec3, Vec3, floor_f64, icomp, set_icomp};
use crate::params::Params;

/// Integer coordinates of a voxel.
pub type CellKey = IVec3;

/// The hash map type of the engine: hashbrown with a fixed (unseeded) hasher,
/// so that nothing depends on a per-run random state.
pub type FixedHashMap<K, V> = HashMap<K, V, foldhash::fast::FixedState>;

/// Smallest cell coordinate a particle may have.
pub const KEY_MIN: i32 = i32::MIN + 2;
/// Largest cell coordinate a particle may have.
pub const KEY_MAX: i32 = i32::MAX - 2;

/// How a point maps to voxels: origin, inverse cell size, 2D flattening.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellMapping {
    pub(super) origin: [f64; 3],
    pub(super) cell_size: f64,
    pub(super) inv_cell: f64,
    /// Axis whose key is forced to 0 in 2D mode.
    pub(super) flat_axis: Option<usize>,
}

impl CellMapping {
    /// The mapping that `params` describe (which must be valid).
    #[must_use]
    pub fn new(params: &Params) -> Self {
        let h = f64::from(params.cell_size);
        let o = params.grid_origin;
        Self {
            origin: [f64::from(o.x), f64::from(o.y), f64::from(o.z)],
            cell_size: h,
            inv_cell: 1.0 / h,
            flat_axis: params.flat_axis(),
        }
    }

    /// The voxel's edge (m).
    #[must_use]
    pub(crate) fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// The same grid with voxels `k` times as large on each axis (the same
    /// origin, so its voxels are blocks of `k^3` of this one's; `k` at least
    /// 1).
    #[must_use]
    pub(crate) fn coarsened(&self, k: u32) -> Self {
        let h = self.cell_size * f64::from(k.max(1));
        Self {
            cell_size: h,
            inv_cell: 1.0 / h,
            ..*self
        }
    }

    /// The same grid (the same origin) with voxels of edge `h` (m, positive).
    #[must_use]
    pub(crate) fn with_cell_size(&self, h: f64) -> Self {
        Self {
            cell_size: h,
            inv_cell: 1.0 / h,
            ..*self
        }
    }

    /// The voxel holding `p`, or `None` when `p` is not finite or its voxel
    /// lies outside the key range.
    #[inline]
    #[must_use]
    pub fn cell_of(&self, p: Vec3) -> Option<CellKey> {
        let mut key = IVec3::ZERO;
        for axis in 0..3 {
            if Some(axis) == self.flat_axis {
                continue;
            }
            let t = (f64::from(p[axis]) - self.origin[axis]) * self.inv_cell;
            // `floor(t)` is in the key range exactly when `t` is in
            // `[KEY_MIN, KEY_MAX + 1)`; NaN fails the test too.
            if !(t >= f64::from(KEY_MIN) && t < f64::from(KEY_MAX) + 1.0) {
                return None;
            }
            set_icomp(&mut key, axis, crate::math::floor_i64(t) as i32);
        }
        Some(key)
    }

    /// Whether a sphere of radius `r` at `p` strays from voxel `key`: on an
    /// axis (not a flattened 2D one) `p` lies outside the voxel and that
    /// excursion plus `r` is over half a voxel; `true` for a NaN. Two
    /// spheres of radius at most half a voxel that touch while neither
    /// strays from its voxel are in the same or neighbouring voxels: voxels
    /// two apart on an axis leave a voxel between them, which their
    /// excursions and radii, each at most half a voxel, cannot span. A
    /// sphere inside its voxel never strays, whatever its radius: spheres
    /// larger than half a voxel can touch across a voxel without moving, so
    /// pushing apart sorts them in larger voxels (a `radius_max` over half
    /// of `cell_size`).
    #[inline]
    #[must_use]
    pub fn strays_from(&self, p: Vec3, r: f32, key: CellKey) -> bool {
        let reach = f64::from(r) * self.inv_cell;
        for axis in 0..3 {
            if Some(axis) == self.flat_axis {
                continue;
            }
            let t = (f64::from(p[axis]) - self.origin[axis]) * self.inv_cell;
            let k = f64::from(icomp(key, axis));
            let out = (k - t).max(t - (k + 1.0));
            if out > 0.0 && out + reach > 0.5 || t.is_nan() {
                return true;
            }
        }
        false
    }

    /// `p`'s sub-voxel on each axis within its voxel (which must be in the
    /// key range): the low [`SUB_BITS`] bits of `floor(32 t)`, `t` the
    /// position in voxels (0 on a flattened 2D axis), as the dense binning
    /// computes them.
    #[inline]
    #[must_use]
    pub(crate) fn sub_voxel(&self, p: Vec3) -> [u32; 3] {
        let mut sub = [0u32; 3];
        let scale = f64::from(1u32 << SUB_BITS);
        for (axis, s) in sub.iter_mut().enumerate() {
            if Some(axis) == self.flat_axis {
                continue;
            }
            let t = (f64::from(p[axis]) - self.origin[axis]) * (self.inv_cell * scale);
            *s = (crate::math::floor_i64(t) & ((1 << SUB_BITS) - 1)) as u32;
        }
        sub
    }

    /// For trilinear interpolation between voxel centres: the voxel whose
    /// centre is the lowest corner of the interpolation cell around `p`, and
    /// `p`'s fractions in `[0, 1)` across it (0 on a flattened 2D axis).
    #[inline]
    #[must_use]
    pub fn corner_of(&self, p: Vec3) -> Option<(CellKey, Vec3)> {
        let mut key = IVec3::ZERO;
        let mut t = Vec3::ZERO;
        for axis in 0..3 {
            if Some(axis) == self.flat_axis {
                continue;
            }
            let g = (f64::from(p[axis]) - self.origin[axis]) * self.inv_cell - 0.5;
            let f = floor_f64(g);
            if f.is_nan() || f < f64::from(KEY_MIN) || f > f64::from(KEY_MAX) - 1.0 {
                return None;
            }
            set_icomp(&mut key, axis, f as i32);
            t[axis] = (g - f) as f32;
        }
        Some((key, t))
    }

    /// The centre of a voxel (m). In 2D the flattened coordinate is the
    /// grid origin's.
    #[must_use]
    pub fn centre(&self, key: CellKey) -> Vec3 {
        let mut c = Vec3::ZERO;
        for axis in 0..3 {
            c[axis] = if Some(axis) == self.flat_axis {
                self.origin[axis] as f32
            } else {
                (self.origin[axis] + (f64::from(icomp(key, axis)) + 0.5) * self.cell_size) as f32
            };
        }
        c
    }
}
