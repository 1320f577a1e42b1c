//! The large bubbles' pairs beyond the neighbouring voxels: with voxels
//! fitted to bubbles at physical sizes, the few larger than half a voxel
//! meet bubbles a few voxels away through windows of rows.

use alloc::vec::Vec;

use super::voxels::{order, seek};
use crate::grid::CellKey;

/// The pairs of large bubbles beyond the neighbouring voxels. With bubbles
/// at physical sizes (0.1 to 5 mm) the voxels of the sort fit nearly all of
/// them ([`super::sort_scale`]); the few larger than half a voxel can touch
/// bubbles a few voxels away, and this meets those pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Wide {
    /// A bubble is large when its radius is over this (m): half a voxel.
    pub(super) large: f32,
    /// How many voxels away on each axis a large bubble may touch another
    /// (0: there are no large bubbles).
    pub(crate) reach: i32,
}

impl Wide {
    /// No large bubbles: the neighbouring voxels hold every pair.
    pub(super) const NONE: Self = Self {
        large: f32::INFINITY,
        reach: 0,
    };

    /// Whether a bubble of radius `r` is large.
    #[inline(always)]
    pub(super) fn is_large(&self, r: f32) -> bool {
        r > self.large
    }

    /// The radius the test for straying takes for a bubble of radius `r`
    /// ([`crate::grid::CellMapping::strays_from`]): its own when small; 0
    /// when large, so that it strays when its centre leaves its voxel by
    /// over half a voxel, which [`Wide::reach`] allows for.
    #[inline(always)]
    pub(super) fn stray_radius(&self, r: f32) -> f32 {
        if self.is_large(r) { 0.0 } else { r }
    }

    /// Calls `f(a, b)` (`a < b`) for every pair of a large bubble with a
    /// bubble whose voxel is within [`Wide::reach`] of its own on each axis
    /// but not a neighbour (the sweeps meet those), once each: the large
    /// bubbles in the order of `cells`, each with its window's rows in
    /// order, a pair of two large ones from the first.
    #[inline(always)]
    pub(crate) fn visit(
        &self,
        cells: &[CellKey],
        radii: &[f32],
        cursors: &mut Vec<usize>,
        mut f: impl FnMut(usize, usize),
    ) {
        let large = |(): &(), a: usize| self.is_large(radii[a]);
        self.visit_from(cells, radii, cursors, &mut (), large, |(), a, b| f(a, b));
    }

    /// Calls `f(state, a, b)` (`a < b`) for every pair of a bubble `a` for
    /// which `from(state, a)` holds and a bubble `b` in a voxel within
    /// [`Wide::reach`] of its own on each axis but not a neighbour, one of
    /// the two large, once each: the bubbles `from` takes in the order of
    /// `cells`, each with its window's rows in order, a pair of two it
    /// takes from the first. With `from` the large bubbles these are
    /// [`Wide::visit`]'s pairs; with `from` some bubbles, those of their
    /// pairs (a fast sweep's, with few fast bubbles). `from` must give the
    /// same answer for a bubble throughout. A cursor a row of the window
    /// (in `cursors`) only moves forward, as in [`super::voxels::Around`].
    #[inline(always)]
    pub(super) fn visit_from<S>(
        &self,
        cells: &[CellKey],
        radii: &[f32],
        cursors: &mut Vec<usize>,
        state: &mut S,
        from: impl Fn(&S, usize) -> bool,
        mut f: impl FnMut(&mut S, usize, usize),
    ) {
        let m = self.reach;
        if m <= 0 {
            return;
        }
        let side = (2 * m + 1) as usize;
        cursors.clear();
        cursors.resize(side * side, 0);
        for a in 0..cells.len() {
            if !from(state, a) {
                continue;
            }
            let a_large = self.is_large(radii[a]);
            let key = cells[a];
            let mut rows = cursors.iter_mut();
            for dz in -m..=m {
                for dy in -m..=m {
                    let Some(c) = rows.next() else { return };
                    let (Some(z), Some(y)) = (key.z.checked_add(dz), key.y.checked_add(dy)) else {
                        continue;
                    };
                    let lo = (z, y, key.x.saturating_sub(m));
                    let hi = (z, y, key.x.saturating_add(m));
                    *c = seek(cells, *c, lo);
                    let neighbour_row = dz.abs() <= 1 && dy.abs() <= 1;
                    let mut j = *c;
                    while j < cells.len() && order(cells[j]) <= hi {
                        let dx = i64::from(cells[j].x) - i64::from(key.x);
                        let met = (neighbour_row && dx.abs() <= 1)
                            || j == a
                            || !(a_large || self.is_large(radii[j]))
                            || (j < a && from(state, j));
                        if !met {
                            f(state, a.min(j), a.max(j));
                        }
                        j += 1;
                    }
                }
            }
        }
    }
}
