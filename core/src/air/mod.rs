//! Trapped air, for [`Emission::Trapped`](crate::Emission::Trapped): which
//! dry voxels are cut off from the open air, and which of them were open
//! air at the previous frame (their air was trapped now).
//!
//! Each frame works in a dense box of one byte a voxel: the water's key box
//! grown by two voxels (one for the particles' spheres, one of open air all
//! round), clipped to the container grown by one voxel (on its sides and
//! below, that layer is wall; above its top, it is sky: the flood starts
//! from every dry voxel of it, so any path of air through the sky enters
//! there, and water far above the container, a stray particle, cannot
//! grow the box). Below, the box always reaches the floor's layer: air
//! under water that spans the container from wall to wall is cut off from
//! the sky, so the box's bottom face may not seed the flood. Its other
//! faces may: beyond a side face that is not wall, and above the top face,
//! dry voxels rise to the sky. A voxel is wall when its centre lies beyond
//! the floor or a wall. In order:
//!
//! 1. *water*: every voxel that a particle's sphere of
//!    [`Params::particle_radius`] overlaps;
//! 2. *open*: a flood fill through the faces of dry voxels (not through
//!    walls) from the box's outer faces. Voxels above the container's top
//!    are open air, never wall;
//! 3. *enclosed*: the dry voxels that are neither open nor wall, grouped
//!    into pockets through faces. A pocket none of whose voxels was enclosed
//!    at the previous frame (every pocket, at the first frame) has just
//!    closed: all its voxels are this frame's trapping sites. A pocket that
//!    overlaps an enclosed voxel of the previous frame is the same pocket,
//!    carried or reshaped by the water: it traps nothing new.
//!
//! Face connectivity for the air and sphere coverage for the water go
//! together: air cannot leak through a diagonal gap between two water
//! voxels, so a pocket is enclosed exactly when a bubble could not leave it
//! without passing through water.

use alloc::vec::Vec;

use crate::grid::{CellKey, CellMapping, Grid};
use crate::math::{IVec3, Vec3, icomp, set_icomp};
use crate::params::{Container, Params};
use words::{for_each_dry, open_run_starts};

mod query;
mod words;

const WATER: u8 = 1;
const OPEN: u8 = 2;
const ENCLOSED: u8 = 4;
/// A water voxel whose air has been given to a site.
const CLAIMED: u8 = 8;
/// An enclosed voxel already grouped into its pocket.
const SEEN: u8 = 16;
/// A wall voxel of the box: no flood enters it (water may cover it).
const BLOCKED: u8 = 32;
/// The box's border layer, outside the box: no flood enters it, so the
/// floods need no bounds checks, and no water marks it.
const BORDER: u8 = 64;

/// Fewest voxels the air box may hold, whatever the water; beyond this and
/// [`AIR_CELLS_PER_WATER`] slots per water voxel a frame is too sparse for
/// the test (see [`Air::skipped`]).
const AIR_MIN_LIMIT: i64 = 1 << 22;
/// Largest air-box voxels per water voxel (one byte each, two boxes).
const AIR_CELLS_PER_WATER: i64 = 64;

/// The 27 offsets of a block, bit `9 (x + 1) + 3 (y + 1) + (z + 1)`.
const BLOCK: [[i64; 3]; 27] = {
    let mut b = [[0i64; 3]; 27];
    let mut i = 0;
    while i < 27 {
        b[i] = [
            (i / 9) as i64 - 1,
            ((i / 3) % 3) as i64 - 1,
            (i % 3) as i64 - 1,
        ];
        i += 1;
    }
    b
};

/// One frame's box of voxel states, stored with a border layer one voxel
/// thick on each axis that is not flattened (marked [`BORDER`]), so that a
/// voxel's face neighbours are always at `slot ± stride`.
#[derive(Clone, Debug, Default)]
struct AirBox {
    /// The box's lowest key (of its voxels, the border not counted).
    lo: IVec3,
    /// Its voxels on each axis (the border not counted).
    dim: [i64; 3],
    /// The border's thickness on each axis: 1, or 0 on a flattened one.
    pad: [i64; 3],
    /// Slot strides of the stored (bordered) box.
    strides: [i64; 3],
    state: Vec<u8>,
    on: bool,
}

impl AirBox {
    #[inline]
    fn slot(&self, key: CellKey) -> Option<usize> {
        if !self.on {
            return None;
        }
        let c = [
            i64::from(key.x) - i64::from(self.lo.x),
            i64::from(key.y) - i64::from(self.lo.y),
            i64::from(key.z) - i64::from(self.lo.z),
        ];
        if (0..3).any(|a| c[a] < 0 || c[a] >= self.dim[a]) {
            return None;
        }
        Some(self.slot_at(c))
    }

    /// The slot of the voxel at `c` from the box's lowest voxel (which may
    /// be -1 or `dim` on an axis with a border: the border's slots).
    #[inline]
    fn slot_at(&self, c: [i64; 3]) -> usize {
        ((c[0] + self.pad[0]) * self.strides[0]
            + (c[1] + self.pad[1]) * self.strides[1]
            + (c[2] + self.pad[2]) * self.strides[2]) as usize
    }

    #[inline]
    fn key(&self, slot: usize) -> CellKey {
        // The stored box's voxels on x and y.
        let nx = self.strides[1].max(1);
        let ny = (self.strides[2] / nx).max(1);
        let s = slot as i64;
        let (x, y, z) = (s % nx, (s / nx) % ny, s / (nx * ny));
        self.lo
            + IVec3::new(
                (x - self.pad[0]) as i32,
                (y - self.pad[1]) as i32,
                (z - self.pad[2]) as i32,
            )
    }

    /// The slot offsets of the face neighbours (none along a flattened
    /// axis): 6, or 4 in 2D, the rest 0 (the voxel itself).
    fn face_offsets(&self, flat: Option<usize>) -> ([isize; 6], usize) {
        let mut out = [0isize; 6];
        let mut n = 0;
        for axis in 0..3 {
            if Some(axis) == flat {
                continue;
            }
            out[n] = -(self.strides[axis] as isize);
            out[n + 1] = self.strides[axis] as isize;
            n += 2;
        }
        (out, n)
    }
}

/// The trapped-air state: this frame's box and the previous one, and
/// scratch reused from frame to frame.
#[derive(Clone, Debug)]
pub(crate) struct Air {
    cur: AirBox,
    prev: AirBox,
    stack: Vec<usize>,
    /// The enclosed voxels' slots.
    component: Vec<usize>,
    sites: Vec<CellKey>,
    /// Per site, the air (m^3) of the water voxels beside it that it claimed.
    border: Vec<f32>,
    /// Volume (m^3) one particle stands for: the spacing cubed.
    particle_volume: f32,
    voxel_volume: f32,
    mapping: CellMapping,
    flat: Option<usize>,
    up: usize,
    /// Key range of the voxels whose centre is inside the container's box.
    inside: Option<(CellKey, CellKey)>,
    container: Option<Container>,
    skipped: bool,
    enclosed: u64,
}

impl Air {
    /// An empty state for `params` (which must be valid).
    pub(crate) fn new(params: &Params) -> Self {
        let mapping = CellMapping::new(params);
        // Voxels whose centre lies inside the container: one mostly beyond
        // a wall has too little room inside for the particles to tell air
        // from water (a thin slice along the floor), so it is wall.
        let half = Vec3::splat(0.5 * params.cell_size);
        let inside = params.bounds.map(|b| {
            (
                mapping
                    .cell_of(b.min + half)
                    .unwrap_or(IVec3::splat(i32::MIN / 2)),
                mapping
                    .cell_of(b.max - half)
                    .unwrap_or(IVec3::splat(i32::MAX / 2)),
            )
        });
        Self {
            cur: AirBox::default(),
            prev: AirBox::default(),
            stack: Vec::new(),
            component: Vec::new(),
            sites: Vec::new(),
            border: Vec::new(),
            particle_volume: {
                let s = 2.0 * params.particle_radius;
                s * s * s
            },
            voxel_volume: params.cell_size * params.cell_size * params.cell_size,
            mapping,
            flat: params.flat_axis(),
            up: params.up.index(),
            inside,
            container: params.container(),
            skipped: false,
            enclosed: 0,
        }
    }

    /// Forgets both frames (a run starting over).
    pub(crate) fn clear(&mut self) {
        self.cur.on = false;
        self.prev.on = false;
        self.sites.clear();
        self.skipped = false;
        self.enclosed = 0;
    }

    /// True when `key` is beyond the container's floor or walls (voxels above
    /// its top are open air, not wall).
    #[inline]
    fn is_wall(&self, key: CellKey) -> bool {
        let Some((lo, hi)) = self.inside else {
            return false;
        };
        if icomp(key, self.up) > icomp(hi, self.up) {
            return false;
        }
        for axis in 0..3 {
            if Some(axis) == self.flat {
                continue;
            }
            let k = icomp(key, axis);
            if k < icomp(lo, axis) || k > icomp(hi, axis) {
                return true;
            }
        }
        self.container
            .as_ref()
            .is_some_and(|c| c.cylinder.is_some() && !c.within_radius(self.mapping.centre(key)))
    }

    /// Classifies this frame: `grid` holds its water voxels, `positions` and
    /// `velocities` its particles (those with a non-finite position or
    /// velocity are skipped, as the grid skips them).
    pub(crate) fn classify(&mut self, grid: &Grid) {
        core::mem::swap(&mut self.cur, &mut self.prev);
        self.sites.clear();
        self.border.clear();
        self.skipped = false;
        self.enclosed = 0;
        self.cur.on = false;
        let Some((lo, hi)) = grid.water_key_box() else {
            return;
        };
        if !self.reset_box(lo, hi, grid.water_cell_count()) {
            self.skipped = true;
            return;
        }
        self.mark_water(grid);
        self.flood();
        self.find_enclosed();
        self.claim_borders(grid);
    }

    /// Gives each site, in order, the air of the water voxels beside it that
    /// no earlier site claimed.
    fn claim_borders(&mut self, grid: &Grid) {
        for i in 0..self.sites.len() {
            let site = self.sites[i];
            let mut air = 0.0f32;
            if self.particle_volume > 0.0 {
                for axis in 0..3 {
                    if Some(axis) == self.flat {
                        continue;
                    }
                    for side in [-1, 1] {
                        let mut k = site;
                        set_icomp(&mut k, axis, icomp(site, axis) + side);
                        let Some(s) = self.cur.slot(k) else { continue };
                        if self.cur.state[s] != WATER {
                            continue;
                        }
                        self.cur.state[s] = WATER | CLAIMED;
                        let n = grid.get(k).map_or(0, |c| c.water);
                        air += (self.voxel_volume - n as f32 * self.particle_volume).max(0.0);
                    }
                }
            }
            self.border.push(air);
        }
    }

    /// Sizes this frame's box around the key box `lo..=hi` and empties it;
    /// `false` when it would be beyond the limit.
    fn reset_box(&mut self, lo: CellKey, hi: CellKey, water_cells: usize) -> bool {
        let (mut blo, mut bhi) = (lo, hi);
        for axis in 0..3 {
            if Some(axis) == self.flat {
                continue;
            }
            let (mut l, mut h) = (
                i64::from(icomp(lo, axis)) - 2,
                i64::from(icomp(hi, axis)) + 2,
            );
            if let Some((wlo, whi)) = self.inside {
                // Down to the floor's layer whatever the water: air below
                // the box would be taken for open air by the flood's seeds
                // on the box's bottom face, and it is not when the water
                // spans the container from wall to wall above it.
                l = if axis == self.up {
                    i64::from(icomp(wlo, axis)) - 1
                } else {
                    l.max(i64::from(icomp(wlo, axis)) - 1)
                };
                h = h.min(i64::from(icomp(whi, axis)) + 1);
                h = h.max(l);
            }
            set_icomp(&mut blo, axis, l as i32);
            set_icomp(&mut bhi, axis, h as i32);
        }
        let mut dim = [1i64; 3];
        for (axis, d) in dim.iter_mut().enumerate() {
            *d = i64::from(icomp(bhi, axis)) - i64::from(icomp(blo, axis)) + 1;
        }
        let volume = dim[0].saturating_mul(dim[1]).saturating_mul(dim[2]);
        let limit = AIR_MIN_LIMIT.max((water_cells as i64).saturating_mul(AIR_CELLS_PER_WATER));
        if volume > limit {
            return false;
        }
        let flat = self.flat;
        let b = &mut self.cur;
        b.lo = blo;
        b.dim = dim;
        b.pad = [0, 1, 2].map(|a| i64::from(Some(a) != flat));
        let stored = [0, 1, 2].map(|a| dim[a] + 2 * b.pad[a]);
        b.strides = [1, stored[0], stored[0] * stored[1]];
        b.state.clear();
        b.state
            .resize((stored[0] * stored[1] * stored[2]) as usize, BORDER);
        // The box's own voxels: dry, or wall, a row along x at a time.
        for z in 0..dim[2] {
            for y in 0..dim[1] {
                self.reset_row(y, z);
            }
        }
        self.cur.on = true;
        true
    }

    /// Sets the row along x of this frame's box at `(y, z)` (from its lowest
    /// voxel) to dry voxels and walls, as [`Air::is_wall`] says. x is
    /// never up nor flattened (up is y or z; 2D flattens the other
    /// horizontal axis), so a row's keys share their other two: the row
    /// is above the top, or beside the walls, or wall outside one run of
    /// x. Only a cylinder's test is left to each voxel of the run.
    fn reset_row(&mut self, y: i64, z: i64) {
        let (blo, len) = (self.cur.lo, self.cur.dim[0]);
        let row = self.cur.slot_at([0, y, z]);
        // Out of the box for the row's time, so that `is_wall` can be asked.
        let mut all = core::mem::take(&mut self.cur.state);
        let state = &mut all[row..row + len as usize];
        let first = blo + IVec3::new(0, y as i32, z as i32);
        let key_at = |x: usize| first + IVec3::new(x as i32, 0, 0);
        match self.inside {
            None => state.fill(0),
            Some((_, hi)) if icomp(first, self.up) > icomp(hi, self.up) => state.fill(0),
            Some((lo, hi)) => {
                let beside = (1..3).any(|a| {
                    Some(a) != self.flat
                        && (icomp(first, a) < icomp(lo, a) || icomp(first, a) > icomp(hi, a))
                });
                // The run of x keys inside the walls, from the row's first voxel.
                let from = (i64::from(lo.x) - i64::from(blo.x)).clamp(0, len) as usize;
                let to = (i64::from(hi.x) - i64::from(blo.x) + 1).clamp(from as i64, len) as usize;
                if beside {
                    state.fill(BLOCKED);
                } else {
                    state[..from].fill(BLOCKED);
                    state[to..].fill(BLOCKED);
                    let cylinder = self.container.is_some_and(|c| c.cylinder.is_some());
                    for (x, s) in state.iter_mut().enumerate().take(to).skip(from) {
                        *s = if cylinder && self.is_wall(key_at(x)) {
                            BLOCKED
                        } else {
                            0
                        };
                    }
                }
            }
        }
        self.cur.state = all;
    }

    /// Marks the water: the grid's water voxels, and the neighbours that
    /// their particles' spheres reach (the grid's reach bits, computed as it
    /// binned the particles).
    fn mark_water(&mut self, grid: &Grid) {
        let n = self.cur.dim;
        let strides = self.cur.strides;
        let deltas = BLOCK.map(|o| o[0] * strides[0] + o[1] * strides[1] + o[2] * strides[2]);
        let lo = self.cur.lo;
        let reach = grid.water_reach();
        for (i, &k) in grid.water_keys().iter().enumerate() {
            let c = [
                i64::from(k.x) - i64::from(lo.x),
                i64::from(k.y) - i64::from(lo.y),
                i64::from(k.z) - i64::from(lo.z),
            ];
            let in_box = (0..3).all(|a| c[a] >= 0 && c[a] < n[a]);
            let mut bits = reach.get(i).copied().unwrap_or(0);
            if in_box {
                let slot = self.cur.slot_at(c) as i64;
                self.cur.state[slot as usize] = WATER;
                // Every neighbour of a voxel of the box is in the stored box
                // (its border included; a flattened 2D axis has no border,
                // and the reach table never reaches along it); the border
                // stays as it is.
                while bits != 0 {
                    let bit = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let t = (slot + deltas[bit]) as usize;
                    if self.cur.state[t] != BORDER {
                        self.cur.state[t] = WATER;
                    }
                }
                continue;
            }
            while bits != 0 {
                let bit = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let o = BLOCK[bit];
                let t = [c[0] + o[0], c[1] + o[1], c[2] + o[2]];
                if (0..3).all(|a| t[a] >= 0 && t[a] < n[a]) {
                    let t = self.cur.slot_at(t);
                    self.cur.state[t] = WATER;
                }
            }
        }
    }

    /// Floods the open air from the box's outer faces.
    fn flood(&mut self) {
        self.stack.clear();
        // Seeds: the dry, non-wall voxels on the outer faces (not those of
        // a flattened 2D axis, which has one layer).
        let dim = self.cur.dim;
        for axis in 0..3 {
            if Some(axis) == self.flat {
                continue;
            }
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            for side in [0, dim[axis] - 1] {
                for i in 0..dim[a] {
                    for j in 0..dim[b] {
                        let mut c = [0i64; 3];
                        c[axis] = side;
                        c[a] = i;
                        c[b] = j;
                        let s = self.cur.slot_at(c);
                        if self.cur.state[s] == 0 {
                            self.cur.state[s] = OPEN;
                            self.stack.push(s);
                        }
                    }
                }
            }
        }
        // Walls and the border are blocked: a dry voxel is state 0.
        let (offsets, n) = self.cur.face_offsets(self.flat);
        let state = &mut self.cur.state;
        debug_assert!(self.flat != Some(0), "x is never flattened");
        // A run at a time (a scanline fill, the same voxels as one voxel at
        // a time): a seed's run of dry voxels along x (slot stride 1; the
        // border stops it), then one seed for each run of dry voxels beside
        // it on the other axes (`offsets` from 2 on: the first two are x's).
        while let Some(s) = self.stack.pop() {
            // The seed is open (marked when it was pushed); its run ends at
            // the first voxel each way that is not dry.
            let from = state[..s]
                .iter()
                .rposition(|&v| v != 0)
                .map_or(0, |i| i + 1);
            let to = state[s + 1..]
                .iter()
                .position(|&v| v != 0)
                .map_or(state.len(), |i| s + 1 + i);
            state[from..to].fill(OPEN);
            for &d in &offsets[2..n] {
                let first = from.wrapping_add_signed(d);
                let row = &mut state[first..first + (to - from)];
                open_run_starts(row, |i| self.stack.push(first + i));
            }
        }
    }

    /// Marks the enclosed voxels, groups them into pockets (through faces)
    /// and makes every voxel of each new pocket a site: a pocket none of
    /// whose voxels was enclosed at the previous frame. A pocket carried by
    /// the water overlaps itself from frame to frame and traps nothing new,
    /// whatever the frame rate; one that just closed traps all its air.
    fn find_enclosed(&mut self) {
        self.component.clear();
        // Walls and the border are blocked: what is still 0 is enclosed.
        let mut enclosed = 0;
        for_each_dry(&mut self.cur.state, |s, v| {
            *v = ENCLOSED;
            self.component.push(s);
            enclosed += 1;
        });
        self.enclosed += enclosed;
        let (offsets, n) = self.cur.face_offsets(self.flat);
        let enclosed = core::mem::take(&mut self.component);
        for &start in &enclosed {
            if self.cur.state[start] != ENCLOSED {
                continue;
            }
            // One pocket: flood it, marking its voxels as seen.
            self.stack.clear();
            self.stack.push(start);
            self.cur.state[start] = ENCLOSED | SEEN;
            let first = self.sites.len();
            let mut new = true;
            while let Some(s) = self.stack.pop() {
                let key = self.cur.key(s);
                if self
                    .prev
                    .slot(key)
                    .is_some_and(|p| self.prev.state[p] & ENCLOSED != 0)
                {
                    new = false;
                }
                self.sites.push(key);
                for &d in &offsets[..n] {
                    let t = s.wrapping_add_signed(d);
                    if self.cur.state[t] == ENCLOSED {
                        self.cur.state[t] = ENCLOSED | SEEN;
                        self.stack.push(t);
                    }
                }
            }
            if !new {
                self.sites.truncate(first);
            }
        }
        self.component = enclosed;
        self.sites.sort_unstable_by_key(|k| (k.x, k.y, k.z));
    }
}
