//! The large bubbles' pairs beyond the neighbouring voxels: with voxels
//! fitted to bubbles at physical sizes, the few larger than half a voxel
//! meet bubbles a few voxels away through windows of rows, each as wide as
//! its own radius needs.

use alloc::vec::Vec;

use super::voxels::{order, seek};
use crate::grid::CellKey;

/// The pairs of large bubbles beyond the neighbouring voxels. With bubbles
/// at physical sizes (0.1 to 5 mm) the voxels of the sort fit nearly all of
/// them ([`super::sort_scale`]); the few larger than half a voxel can touch
/// bubbles a few voxels away, and this meets those pairs.
///
/// How far apart two bubbles that touch may be, in voxels on an axis, with
/// neither straying from its voxel ([`crate::grid::CellMapping::strays_from`]:
/// a large one's centre at most half a voxel out, a small one's sphere at
/// most half a voxel out): `k - 2` voxels lie between the nearest points
/// their centres (a large one's) or spheres (a small one's) may reach, so a
/// large bubble of radius `R` and a small one are at most
/// `1 + ceil(R / edge)` apart, and two large ones `1 + ceil((Ra + Rb) /
/// edge)` ([`Wide::between`]). A pair further apart cannot touch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Wide {
    /// A bubble is large when its radius is over this (m): half a voxel.
    pub(super) large: f32,
    /// How many voxels away on each axis a large bubble may touch another,
    /// two of the largest radius the voxels were fitted to (0: there are no
    /// large bubbles).
    pub(crate) reach: i32,
    /// The voxel's edge (m).
    pub(super) edge: f64,
}

/// Buffers of [`Wide::visit_from`]: the cursors of the windows' rows over
/// all bubbles and over the large ones ((`2 reach + 1)^2` each, at most
/// 11^2), and the large bubbles' places, voxels and reach towards small
/// ones (at most one bubble in 64 at physical sizes: 20 B each).
#[derive(Clone, Debug, Default)]
pub(crate) struct Windows {
    rows: Vec<usize>,
    large_rows: Vec<usize>,
    large: Vec<u32>,
    large_cells: Vec<CellKey>,
    large_reach: Vec<i32>,
}

impl Wide {
    /// No large bubbles: the neighbouring voxels hold every pair.
    pub(super) const NONE: Self = Self {
        large: f32::INFINITY,
        reach: 0,
        edge: 1.0,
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

    /// Voxels on an axis a bubble of radius `r` may be from another it
    /// touches (of at most `r`, or small), at most [`Wide::reach`].
    #[inline(always)]
    fn voxels(&self, r: f64) -> i32 {
        // `r / edge` is at most a few: the conversion is exact.
        (1 + libm::ceil(r / self.edge) as i32).min(self.reach)
    }

    /// Voxels on an axis two bubbles of radii `ra` and `rb`, one of them
    /// large, may be apart and touch (the type's rule). [`Wide::visit_from`]
    /// takes the one-large cases from its buffers, where they are worked
    /// out once a bubble.
    #[inline(always)]
    fn between(&self, ra: f32, rb: f32) -> i32 {
        match (self.is_large(ra), self.is_large(rb)) {
            (true, true) => self.voxels(f64::from(ra) + f64::from(rb)),
            (true, false) => self.voxels(f64::from(ra)),
            _ => self.voxels(f64::from(rb)),
        }
    }

    /// Calls `f(a, b)` (`a < b`) for every pair of a large bubble with a
    /// bubble whose voxel is within [`Wide::between`] of its own on each
    /// axis but not a neighbour (the sweeps meet those), once each
    /// ([`Wide::visit_from`] from the large bubbles).
    #[inline(always)]
    pub(crate) fn visit(
        &self,
        cells: &[CellKey],
        radii: &[f32],
        windows: &mut Windows,
        mut f: impl FnMut(usize, usize),
    ) {
        let large = |(): &(), a: usize| self.is_large(radii[a]);
        self.visit_from(cells, radii, windows, &mut (), large, |(), a, b| f(a, b));
    }

    /// Calls `f(state, a, b)` (`a < b`) for every pair of a bubble `a` for
    /// which `from(state, a)` holds and a bubble `b`, one of the two large,
    /// whose voxels are within [`Wide::between`] of each other on each axis
    /// but not neighbours, once each. The bubbles `from` takes come in the
    /// order of `cells`; for each, a large one's small partners (a window
    /// of rows over all bubbles), then its large ones, or a small one's
    /// large ones (windows over the large bubbles alone). With `from` the
    /// large bubbles these are [`Wide::visit`]'s pairs; with `from` some
    /// bubbles, those of their pairs (a fast sweep's, with few fast
    /// bubbles). `from` must give the same answer for a bubble throughout:
    /// a pair of two it takes is met from the first, as the rule is the
    /// same both ways. A cursor a row of a window only moves forward, as in
    /// [`super::voxels::Around`].
    #[inline(always)]
    pub(super) fn visit_from<S>(
        &self,
        cells: &[CellKey],
        radii: &[f32],
        windows: &mut Windows,
        state: &mut S,
        from: impl Fn(&S, usize) -> bool,
        mut f: impl FnMut(&mut S, usize, usize),
    ) {
        let m = self.reach;
        if m <= 0 {
            return;
        }
        let Windows {
            rows,
            large_rows,
            large,
            large_cells,
            large_reach,
        } = windows;
        let side = (2 * m + 1) as usize;
        for r in [&mut *rows, &mut *large_rows] {
            r.clear();
            r.resize(side * side, 0);
        }
        large.clear();
        large_cells.clear();
        large_reach.clear();
        for (a, &r) in radii.iter().enumerate().take(cells.len()) {
            if self.is_large(r) {
                large.push(a as u32);
                large_cells.push(cells[a]);
                large_reach.push(self.voxels(f64::from(r)));
            }
        }
        let largest = large.iter().fold(0.0f32, |w, &a| w.max(radii[a as usize]));
        for a in 0..cells.len() {
            if !from(state, a) {
                continue;
            }
            let ra = radii[a];
            let key = cells[a];
            let a_large = self.is_large(ra);
            // Whether `j` (voxel `at`, within `far` of `a`'s on each axis
            // when two bubbles touch: [`Wide::between`]) is a pair to meet
            // from `a`: not one of the sweeps', near enough to touch, and
            // not met from `j`.
            let mut meet = |state: &mut S, j: usize, at: CellKey, far: i32| {
                let d = [(at.x, key.x), (at.y, key.y), (at.z, key.z)]
                    .map(|(p, q)| (i64::from(p) - i64::from(q)).abs());
                if j == a
                    || d.iter().all(|&d| d <= 1)
                    || d.iter().any(|&d| d > i64::from(far))
                    || (j < a && from(state, j))
                {
                    return;
                }
                f(state, a.min(j), a.max(j));
            };
            if a_large {
                // Its small partners, over all bubbles: the window is as
                // wide as they may be.
                let w = self.voxels(f64::from(ra));
                window(cells, rows, key, (m, w), |j| {
                    if !self.is_large(radii[j]) {
                        meet(state, j, cells[j], w);
                    }
                });
            }
            // Its large partners, over the large bubbles alone.
            let w = if a_large {
                self.voxels(f64::from(ra) + f64::from(largest))
            } else {
                self.voxels(f64::from(largest))
            };
            window(large_cells, large_rows, key, (m, w), |k| {
                let j = large[k] as usize;
                let far = if a_large {
                    self.between(ra, radii[j])
                } else {
                    large_reach[k]
                };
                meet(state, j, large_cells[k], far);
            });
        }
    }
}

/// Calls `f(j)` for each `j` of `cells` (sorted by [`order`]) whose voxel
/// is within `w` of `key` on each axis, row by row; `rows` holds a cursor
/// for each row of the widest window, `m` on each side (`w <= m`), which
/// only moves forward as long as the keys asked about come in order.
#[inline(always)]
fn window(
    cells: &[CellKey],
    rows: &mut [usize],
    key: CellKey,
    (m, w): (i32, i32),
    mut f: impl FnMut(usize),
) {
    let side = (2 * m + 1) as usize;
    for dz in -w..=w {
        for dy in -w..=w {
            let (Some(z), Some(y)) = (key.z.checked_add(dz), key.y.checked_add(dy)) else {
                continue;
            };
            let c = &mut rows[(dz + m) as usize * side + (dy + m) as usize];
            // The cursor seeks from the widest window's start, which only
            // moves on; the walk starts at this one's.
            *c = seek(cells, *c, (z, y, key.x.saturating_sub(m)));
            let lo = (z, y, key.x.saturating_sub(w));
            let hi = (z, y, key.x.saturating_add(w));
            let mut j = *c;
            while j < cells.len() && order(cells[j]) <= hi {
                if order(cells[j]) >= lo {
                    f(j);
                }
                j += 1;
            }
        }
    }
}
