//! The sparse spatial hash: cell keys, per-cell water statistics, bubble
//! occupancy, and the neighbourhood offsets of the method.
//!
//! Only occupied voxels exist. A voxel is keyed by its integer coordinates
//! `floor((p - origin) / cell_size)`, computed in f64 so that far-from-origin
//! scenes bin exactly like scenes at the origin. Keys are limited to
//! `[i32::MIN + 2, i32::MAX - 2]` so that a neighbour offset never overflows;
//! a particle outside that range is skipped and counted.
//!
//! Cell velocities are sums of particle velocities in fixed point (one quantum
//! is `cell_size / 65536` per second, see [`velocity_quantum`]), so the mean
//! of a cell does not depend on the order of its particles: the same cloud in
//! any order, binned by one thread or many, gives the same bits.

use alloc::vec::Vec;

use hashbrown::HashMap;

use crate::math::{IVec3, Vec3, floor_f64, icomp, set_icomp};
use crate::params::{Container, Dimension, Params};

/// Integer coordinates of a voxel.
pub type CellKey = IVec3;

/// The hash map type of the engine: hashbrown with a fixed (unseeded) hasher,
/// so that nothing depends on a per-run random state.
pub type FixedHashMap<K, V> = HashMap<K, V, foldhash::fast::FixedState>;

/// Smallest cell coordinate a particle may have.
pub const KEY_MIN: i32 = i32::MIN + 2;
/// Largest cell coordinate a particle may have.
pub const KEY_MAX: i32 = i32::MAX - 2;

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

/// What one voxel holds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cell {
    /// Number of water particles in the voxel.
    pub water: u32,
    /// Mean velocity of the water particles (m/s); zero when `water == 0`.
    pub velocity: Vec3,
}

/// One voxel's binning accumulator: particle count and fixed-point velocity
/// sums (32 B, so a particle's update touches one half cache line).
#[derive(Clone, Copy, Debug, Default)]
#[repr(align(32))]
struct Acc {
    sum: [i64; 3],
    water: u32,
}

impl Acc {
    /// The voxel's count and mean velocity, for a velocity quantum (m/s).
    #[inline]
    fn mean(&self, quantum: f64) -> Cell {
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

/// How a point maps to voxels: origin, inverse cell size, 2D flattening.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellMapping {
    origin: [f64; 3],
    cell_size: f64,
    inv_cell: f64,
    /// Axis whose key is forced to 0 in 2D mode.
    flat_axis: Option<usize>,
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
            flat_axis: match params.dimension {
                Dimension::Three => None,
                Dimension::Two => Some(params.up.horizontal().1),
            },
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

/// Water particles that [`Grid::classify`] did not bin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Skipped {
    /// Position or velocity held NaN or an infinity.
    pub non_finite: u64,
    /// Position outside the key range or velocity beyond `2^20` cells per second.
    pub out_of_range: u64,
}

/// The sparse voxel grid of one frame. Its storage is kept between frames:
/// after warm-up, classifying a frame of similar size allocates nothing.
#[derive(Clone, Debug)]
pub struct Grid {
    mapping: CellMapping,
    inv_quantum: f64,
    quantum: f64,
    map: FixedHashMap<CellKey, u32>,
    keys: Vec<CellKey>,
    /// What the queries read (16 B a voxel), filled from `accs` once the
    /// particles are binned...
    cells: Vec<Cell>,
    /// ...and the binning accumulators (count and fixed-point velocity sums,
    /// 32 B a voxel: one access per particle), so the queries' cache lines
    /// hold only what they need.
    accs: Vec<Acc>,
    water_cells: usize,
    /// Voxels holding a bubble that the dense index does not cover (all of
    /// them on the hash path), sorted: a second structure, so that the map
    /// only ever holds water voxels and its size depends on the water alone.
    bubble_keys: Vec<CellKey>,
    /// Whether the dense index holds bubble bits to clear.
    bubble_bits: bool,
    /// Key range of the voxels that touch the container, when voxels beyond
    /// it count as water (`Params::walls_are_water`).
    inside: Option<(CellKey, CellKey)>,
    container: Option<Container>,
    walls_are_water: bool,
    /// A dense index over a key box holding every water voxel with a voxel
    /// to spare: filled by the dense binning (the last frame's box grown by
    /// [`DENSE_MARGIN`], or this frame's), or built by [`Grid::finish`] on
    /// the hash path when the box holds at most [`DENSE_CELLS_PER_WATER`]
    /// slots per water voxel. Each slot holds the voxel's cell index (or
    /// [`NO_CELL`]) and, in its top bit, whether a bubble is there.
    /// Neighbour queries then cost an index computation instead of a hash
    /// look-up. Sparse or huge scenes keep the hash map.
    dense: Vec<u32>,
    dense_lo: IVec3,
    dense_dim: [i64; 3],
    /// Slot steps along x, y and z (`1`, `nx`, `nx * ny`).
    dense_stride: [i64; 3],
    dense_on: bool,
    /// Whether the dense index may be used (default true).
    dense_allowed: bool,
    /// The key box of the last dense frame's binned particles, to bin the
    /// next frame in without a pass to find its box.
    hint: Option<(CellKey, CellKey)>,
    /// The key box of this frame's binned particles, when the dense binning
    /// ran.
    water_box: Option<(CellKey, CellKey)>,
}

/// A key box to bin a frame in (see [`Grid::dense_box_guess`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DenseBox {
    lo: CellKey,
    hi: CellKey,
    margin: i32,
}

/// What one dense binning of some particles did (see
/// [`Grid::bin_dense_part`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DensePart {
    skipped: Skipped,
    /// Particles binned.
    binned: usize,
}

/// The key box `lo..=hi` grown by one voxel on every axis but a flattened
/// 2D one: its low corner and its size. Keys are within `[KEY_MIN,
/// KEY_MAX]`, so the growth cannot overflow.
fn grown_box(lo: IVec3, hi: IVec3, flat: Option<usize>) -> (IVec3, [i64; 3]) {
    let (mut lo, mut dim) = (lo, [0i64; 3]);
    for (axis, d) in dim.iter_mut().enumerate() {
        let grow = if Some(axis) == flat { 0 } else { 1 };
        let (l, h) = (icomp(lo, axis) - grow, icomp(hi, axis) + grow);
        set_icomp(&mut lo, axis, l);
        *d = i64::from(h) - i64::from(l) + 1;
    }
    (lo, dim)
}

/// Largest dense-index slots per water voxel (4 bytes each); beyond it the
/// scene is sparse and only the hash map is used.
pub const DENSE_CELLS_PER_WATER: usize = 16;
/// Largest dense-index slots per particle when binning straight into it.
const DENSE_CELLS_PER_PARTICLE: i64 = 4;
/// Voxels the dense binning's box extends beyond the last frame's water on
/// each side, so that water moving a little stays inside it (see
/// [`Grid::try_classify_dense`]).
const DENSE_MARGIN: i32 = 2;
/// An empty dense slot.
const NO_CELL: u32 = 0x7fff_ffff;
/// The bubble bit of a dense slot.
const BUBBLE_BIT: u32 = 0x8000_0000;

impl Grid {
    /// An empty grid for `params` (which must be valid).
    #[must_use]
    pub fn new(params: &Params) -> Self {
        let quantum = velocity_quantum(params.cell_size);
        Self {
            mapping: CellMapping::new(params),
            inv_quantum: 1.0 / quantum,
            quantum,
            map: FixedHashMap::with_hasher(foldhash::fast::FixedState::with_seed(
                0x6165_7261_7465_2121,
            )),
            keys: Vec::new(),
            cells: Vec::new(),
            accs: Vec::new(),
            water_cells: 0,
            bubble_keys: Vec::new(),
            bubble_bits: false,
            inside: Self::inside_range(params),
            container: params.container(),
            walls_are_water: params.walls_are_water,
            dense: Vec::new(),
            dense_lo: IVec3::ZERO,
            dense_dim: [0; 3],
            dense_stride: [0; 3],
            dense_on: false,
            dense_allowed: true,
            hint: None,
            water_box: None,
        }
    }

    /// The dense slot of `key`, if the dense index is on and covers it.
    #[inline]
    fn slot(&self, key: CellKey) -> Option<usize> {
        if !self.dense_on {
            return None;
        }
        let d = key - self.dense_lo;
        let (x, y, z) = (i64::from(d.x), i64::from(d.y), i64::from(d.z));
        let [nx, ny, nz] = self.dense_dim;
        if x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz {
            return None;
        }
        Some(((z * ny + y) * nx + x) as usize)
    }

    /// The dense slot of `key` when the dense index is on and `key`'s whole
    /// block (its 3x3x3 neighbourhood, 3x3 in 2D) lies inside it: then every
    /// neighbour is the slot plus [`Grid::delta`] of its offset, with no
    /// bounds checks.
    #[inline]
    fn block_slot(&self, key: CellKey) -> Option<usize> {
        if !self.dense_on {
            return None;
        }
        let d = key - self.dense_lo;
        let mut slot = 0i64;
        for axis in 0..3 {
            let (x, n) = (i64::from(icomp(d, axis)), self.dense_dim[axis]);
            let inside = if Some(axis) == self.mapping.flat_axis {
                x == 0
            } else {
                x >= 1 && x <= n - 2
            };
            if !inside {
                return None;
            }
            slot += x * self.dense_stride[axis];
        }
        Some(slot as usize)
    }

    /// With the dense binning: the row of voxels along x, in the key box of
    /// this frame's particles, that holds `p` (its key clamped into the box;
    /// `None` outside the key range or without the dense binning). Rows run
    /// in (z, y) order, and depend on this frame's water alone, not on the
    /// extent of the index.
    #[inline]
    #[must_use]
    pub fn row_of_point(&self, p: Vec3) -> Option<usize> {
        let (lo, hi) = self.water_box?;
        let k = self.mapping.cell_of(p)?.clamp(lo, hi);
        let ny = i64::from(hi.y) - i64::from(lo.y) + 1;
        let row = (i64::from(k.z) - i64::from(lo.z)) * ny + (i64::from(k.y) - i64::from(lo.y));
        Some(row as usize)
    }

    /// Rows of voxels along x in the key box of this frame's particles (0
    /// without the dense binning); see [`Grid::row_of_point`].
    #[must_use]
    pub fn water_rows(&self) -> usize {
        match self.water_box {
            Some((lo, hi)) => {
                let ny = i64::from(hi.y) - i64::from(lo.y) + 1;
                let nz = i64::from(hi.z) - i64::from(lo.z) + 1;
                (ny * nz) as usize
            }
            None => 0,
        }
    }

    /// The slot step of a neighbour offset (see [`Grid::block_slot`]).
    #[inline]
    fn delta(&self, o: IVec3) -> i64 {
        i64::from(o.x) * self.dense_stride[0]
            + i64::from(o.y) * self.dense_stride[1]
            + i64::from(o.z) * self.dense_stride[2]
    }

    /// The water voxel at dense slot `centre + delta(o)`, if any. The slot
    /// is inside the index (`centre` is a [`Grid::block_slot`] and `o` a
    /// block offset); should it not be, this answers "no water".
    #[inline]
    fn dense_cell(&self, centre: usize, o: IVec3) -> Option<&Cell> {
        let s = (centre as i64 + self.delta(o)) as usize;
        let i = *self.dense.get(s)? & !BUBBLE_BIT;
        // Only water voxels have cells.
        (i != NO_CELL).then(|| &self.cells[i as usize])
    }

    /// Allows or forbids the dense index (it is allowed by default). The
    /// results are the same either way; this exists to compare the two
    /// paths, in tests and benchmarks. Takes effect at the next classify.
    pub fn set_dense_allowed(&mut self, allowed: bool) {
        self.dense_allowed = allowed;
    }

    /// True when the dense index is in use this frame.
    #[must_use]
    pub fn is_dense(&self) -> bool {
        self.dense_on
    }

    /// Builds the dense index over the water voxels' key box, if it is small
    /// enough (see [`DENSE_CELLS_PER_WATER`]).
    fn build_dense(&mut self) {
        self.dense_on = false;
        let n = self.water_cells;
        if n == 0 || !self.dense_allowed {
            return;
        }
        let (mut lo, mut hi) = (self.keys[0], self.keys[0]);
        for k in &self.keys[..n] {
            lo = lo.min(*k);
            hi = hi.max(*k);
        }
        let (lo, dim) = grown_box(lo, hi, self.mapping.flat_axis);
        let volume = dim[0].saturating_mul(dim[1]).saturating_mul(dim[2]);
        let limit = (n as i64).saturating_mul(DENSE_CELLS_PER_WATER as i64) + 4096;
        if volume > limit || volume > i64::from(i32::MAX) {
            return;
        }
        self.dense.clear();
        self.dense.resize(volume as usize, NO_CELL);
        self.bubble_bits = false;
        self.dense_lo = lo;
        self.dense_dim = dim;
        self.dense_stride = [1, dim[0], dim[0] * dim[1]];
        self.dense_on = true;
        for i in 0..n {
            let s = self.slot(self.keys[i]).expect("inside its own box");
            self.dense[s] = i as u32;
        }
    }

    /// The container, if the domain is bounded.
    #[inline]
    #[must_use]
    pub fn container(&self) -> Option<&Container> {
        self.container.as_ref()
    }

    fn inside_range(params: &Params) -> Option<(CellKey, CellKey)> {
        let b = params.bounds.filter(|_| params.walls_are_water)?;
        let m = CellMapping::new(params);
        let lo = m.cell_of(b.min).unwrap_or(IVec3::splat(KEY_MIN));
        let hi = m.cell_of(b.max).unwrap_or(IVec3::splat(KEY_MAX));
        Some((lo, hi))
    }

    /// True when voxel `key` lies beyond the container and walls count as
    /// water: wholly outside the box, or (a cylinder) with its centre beyond
    /// the radius.
    #[inline]
    #[must_use]
    pub fn is_wall(&self, key: CellKey) -> bool {
        let Some((lo, hi)) = self.inside else {
            return false;
        };
        if key.cmplt(lo).any() || key.cmpgt(hi).any() {
            return true;
        }
        // A cylinder: voxels whose centre lies beyond its radius.
        match &self.container {
            Some(c) if c.cylinder.is_some() && self.walls_are_water => {
                !c.within_radius(self.mapping.centre(key))
            }
            _ => false,
        }
    }

    /// True when voxel `key` holds water or is a wall (see [`Grid::is_wall`]).
    #[inline]
    #[must_use]
    pub fn is_solid(&self, key: CellKey) -> bool {
        self.is_water(key) || self.is_wall(key)
    }

    /// The point-to-voxel mapping.
    #[must_use]
    pub fn mapping(&self) -> &CellMapping {
        &self.mapping
    }

    /// Empties the grid, keeping its storage.
    pub fn clear(&mut self) {
        self.dense_on = false;
        self.water_box = None;
        self.map.clear();
        self.keys.clear();
        self.cells.clear();
        self.accs.clear();
        self.water_cells = 0;
        self.bubble_keys.clear();
    }

    /// Bins water particles: clears the grid, then counts particles and sums
    /// their velocities per voxel, and finally computes each voxel's mean
    /// velocity. `positions` and `velocities` must have the same length.
    ///
    /// When the particles' key box is compact (at most 4 slots per particle),
    /// they are binned straight into the dense index, with no hashing; the
    /// result is the same grid, cell for cell, as the hash path's.
    pub fn classify(&mut self, positions: &[Vec3], velocities: &[Vec3]) -> Skipped {
        if let Some(skipped) = self.try_classify_dense(positions, velocities) {
            return skipped;
        }
        let skipped = self.accumulate(positions, velocities);
        self.finish();
        skipped
    }

    /// Clears the grid and bins the particles through the dense index, if
    /// their key box is compact enough (see [`Grid::classify`]); `None`
    /// leaves the grid empty, for the caller to bin another way (the hash
    /// path, or [`Grid::accumulate`] on several threads).
    pub fn try_classify_dense(
        &mut self,
        positions: &[Vec3],
        velocities: &[Vec3],
    ) -> Option<Skipped> {
        debug_assert_eq!(positions.len(), velocities.len());
        self.clear();
        if !self.dense_allowed {
            return None;
        }
        // First in the box of the last frame's water, grown by a margin: no
        // pass to find the box when the water has not moved out of it.
        let total = positions.len();
        let mut binned = None;
        if let Some(b) = self.dense_box_guess() {
            binned = self.bin_dense_part(b, total, positions, velocities);
        }
        let binned = match binned {
            Some(b) => b,
            None => {
                let b = self.dense_box_of(positions, velocities)?;
                let part = self.bin_dense_part(b, total, positions, velocities);
                debug_assert!(part.is_some(), "every particle is inside its own box");
                part?
            }
        };
        self.conclude_dense(binned)
    }

    /// For binning on several threads, step 1: the box of the last frame's
    /// water grown by a margin, to bin this frame in (it may turn out too
    /// small: see [`Grid::bin_dense_part`]). Clears the grid; `None` when
    /// there is no such box or the dense index is not allowed.
    pub fn dense_box_guess(&mut self) -> Option<DenseBox> {
        self.clear();
        let (lo, hi) = self.hint.take().filter(|_| self.dense_allowed)?;
        Some(DenseBox {
            lo,
            hi,
            margin: DENSE_MARGIN,
        })
    }

    /// For binning on several threads, step 1 when the guess failed: the
    /// key box of the particles themselves (one pass over them), if it is
    /// compact enough for the dense index.
    #[must_use]
    pub fn dense_box_of(&self, positions: &[Vec3], velocities: &[Vec3]) -> Option<DenseBox> {
        if !self.dense_allowed {
            return None;
        }
        let (lo, hi) = self.particle_box(positions, velocities)?;
        Some(DenseBox { lo, hi, margin: 0 })
    }

    /// For binning on several threads, step 2: clears this grid (a worker's)
    /// and bins a part of the frame's particles into a dense index over `b`.
    /// `total` is the frame's particle count (it bounds the index's size).
    /// `None` when a particle to bin falls outside the box: then every part
    /// must be binned again in [`Grid::dense_box_of`]'s box.
    pub fn bin_dense_part(
        &mut self,
        b: DenseBox,
        total: usize,
        positions: &[Vec3],
        velocities: &[Vec3],
    ) -> Option<DensePart> {
        self.clear();
        let part = self.bin_dense(b.lo, b.hi, b.margin, total, positions, velocities);
        if part.is_none() {
            self.clear();
        }
        part
    }

    /// For binning on several threads, step 3, on the grid the step uses,
    /// which binned the first part itself: adds the other workers' parts
    /// (binned in the same box) slot by slot, and finishes the grid as
    /// [`Grid::try_classify_dense`] would have, to the same bits. `parts`
    /// are all the parts' results, this grid's first. `None` (the grid left
    /// empty) when the scene is too sparse for the dense path after all.
    pub fn conclude_dense_parts(
        &mut self,
        others: &[Grid],
        parts: &[DensePart],
    ) -> Option<Skipped> {
        if !self.dense_on || others.iter().any(|w| !w.same_dense_box(self)) {
            self.clear();
            return None;
        }
        for w in others {
            for (mine, &theirs) in self.dense.iter_mut().zip(&w.dense) {
                if theirs == NO_CELL {
                    continue;
                }
                let add = w.accs[theirs as usize];
                if *mine == NO_CELL {
                    *mine = self.accs.len() as u32;
                    self.accs.push(add);
                } else {
                    let acc = &mut self.accs[*mine as usize];
                    acc.water += add.water;
                    for (s, a) in acc.sum.iter_mut().zip(add.sum) {
                        *s += a;
                    }
                }
            }
        }
        let total = parts.iter().fold(
            DensePart {
                skipped: Skipped::default(),
                binned: 0,
            },
            |a, p| DensePart {
                skipped: Skipped {
                    non_finite: a.skipped.non_finite + p.skipped.non_finite,
                    out_of_range: a.skipped.out_of_range + p.skipped.out_of_range,
                },
                binned: a.binned + p.binned,
            },
        );
        self.conclude_dense(total)
    }

    /// Whether this grid's dense index spans the same box as `other`'s.
    fn same_dense_box(&self, other: &Grid) -> bool {
        self.dense_on
            && other.dense_on
            && self.dense_lo == other.dense_lo
            && self.dense_dim == other.dense_dim
            && self.dense.len() == other.dense.len()
    }

    /// After the dense binning: decides whether the dense path stands, and
    /// finishes the grid (voxels in slot order, means, the box for next time).
    fn conclude_dense(&mut self, binned: DensePart) -> Option<Skipped> {
        // The choice of path depends on the binned particles alone (not on
        // the box binned in): the grown key box of their voxels must hold at
        // most 4 slots a particle.
        let Some((lo, hi)) = self.occupied_box() else {
            self.clear();
            return None;
        };
        let (_, dim) = grown_box(lo, hi, self.mapping.flat_axis);
        let volume = dim[0].saturating_mul(dim[1]).saturating_mul(dim[2]);
        let limit = (binned.binned as i64).saturating_mul(DENSE_CELLS_PER_PARTICLE) + 4096;
        if volume > limit {
            self.clear();
            return None;
        }
        self.water_cells = self.accs.len();
        self.finish_dense();
        self.hint = Some((lo, hi));
        self.water_box = Some((lo, hi));
        Some(binned.skipped)
    }

    /// The key box of the particles with a finite position and velocity
    /// and a voxel in the key range, if it is compact enough for the dense
    /// index. One pass over the positions, as the key is monotonic in the
    /// position on each axis (the corners' keys bound every particle's);
    /// should a corner be out of the key range, a second pass keys every
    /// particle.
    fn particle_box(&self, positions: &[Vec3], velocities: &[Vec3]) -> Option<(CellKey, CellKey)> {
        let (mut lo_p, mut hi_p) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        let mut count = 0usize;
        for (&p, v) in positions.iter().zip(velocities) {
            if p.is_finite() && v.is_finite() {
                lo_p = lo_p.min(p);
                hi_p = hi_p.max(p);
                count += 1;
            }
        }
        if count == 0 {
            return None;
        }
        let m = &self.mapping;
        let (lo, hi) = match (m.cell_of(lo_p), m.cell_of(hi_p)) {
            (Some(lo), Some(hi)) => (lo, hi),
            _ => {
                let mut bounds: Option<(CellKey, CellKey)> = None;
                count = 0;
                for (&p, v) in positions.iter().zip(velocities) {
                    if let (true, Some(k)) = (v.is_finite(), m.cell_of(p)) {
                        bounds = Some(bounds.map_or((k, k), |(l, h)| (l.min(k), h.max(k))));
                        count += 1;
                    }
                }
                bounds?
            }
        };
        let (_, dim) = grown_box(lo, hi, m.flat_axis);
        let volume = dim[0].saturating_mul(dim[1]).saturating_mul(dim[2]);
        let limit = (count as i64).saturating_mul(DENSE_CELLS_PER_PARTICLE) + 4096;
        (volume <= limit).then_some((lo, hi))
    }

    /// Bins the particles into a dense index over the key box `lo..=hi`
    /// (grown by `margin` voxels, and by one more for the block queries), or
    /// `None` when a particle that would be binned falls outside it (the
    /// grid is then half-filled: clear it) or the box is too big. Particles
    /// are skipped and counted as by [`Grid::accumulate`].
    fn bin_dense(
        &mut self,
        lo: CellKey,
        hi: CellKey,
        margin: i32,
        total: usize,
        positions: &[Vec3],
        velocities: &[Vec3],
    ) -> Option<DensePart> {
        let mapping = self.mapping;
        let (mut lo, mut hi) = (lo, hi);
        for axis in 0..3 {
            if Some(axis) != mapping.flat_axis {
                let (l, h) = (icomp(lo, axis), icomp(hi, axis));
                set_icomp(&mut lo, axis, l.saturating_sub(margin).max(KEY_MIN));
                set_icomp(&mut hi, axis, h.saturating_add(margin).min(KEY_MAX));
            }
        }
        let (lo, dim) = grown_box(lo, hi, mapping.flat_axis);
        let volume = dim[0].saturating_mul(dim[1]).saturating_mul(dim[2]);
        let limit = (total as i64).saturating_mul(DENSE_CELLS_PER_PARTICLE) + 4096;
        if volume > limit || volume > i64::from(i32::MAX) {
            return None;
        }
        self.dense.clear();
        self.dense.resize(volume as usize, NO_CELL);
        self.bubble_bits = false;
        self.dense_lo = lo;
        self.dense_dim = dim;
        self.dense_stride = [1, dim[0], dim[0] * dim[1]];
        self.dense_on = true;

        // Per axis: origin, inverse cell size and the box's low key, with a
        // flattened 2D axis mapped to 0 (a zero inverse size).
        let mut origin = mapping.origin;
        let mut inv = [mapping.inv_cell; 3];
        if let Some(a) = mapping.flat_axis {
            origin[a] = 0.0;
            inv[a] = 0.0;
        }
        let low = [i64::from(lo.x), i64::from(lo.y), i64::from(lo.z)];
        // `floor(t)` is in `low..low + dim` exactly when `t` is in
        // `[low, low + dim)`: a float test, which NaN and infinities fail.
        let t_lo = [low[0] as f64, low[1] as f64, low[2] as f64];
        let t_hi = [
            (low[0] + dim[0]) as f64,
            (low[1] + dim[1]) as f64,
            (low[2] + dim[2]) as f64,
        ];
        let stride = self.dense_stride;
        // The slot of a position, or `None` outside the box (or not finite).
        // Inside the box, keys are in the key range, where `floor_i64` is
        // exact: the same keys as `CellMapping::cell_of`.
        let slot_of = |p: Vec3| -> Option<usize> {
            let t = [
                (f64::from(p.x) - origin[0]) * inv[0],
                (f64::from(p.y) - origin[1]) * inv[1],
                (f64::from(p.z) - origin[2]) * inv[2],
            ];
            let inside = (t[0] >= t_lo[0])
                & (t[0] < t_hi[0])
                & (t[1] >= t_lo[1])
                & (t[1] < t_hi[1])
                & (t[2] >= t_lo[2])
                & (t[2] < t_hi[2]);
            if !inside {
                return None;
            }
            let mut slot = 0i64;
            for axis in 0..3 {
                let k = crate::math::floor_i64(t[axis]);
                slot += (k - low[axis]) * stride[axis];
            }
            Some(slot as usize)
        };
        let inv_q = self.inv_quantum;
        let mut out = DensePart {
            skipped: Skipped::default(),
            binned: 0,
        };
        let (dense, accs) = (&mut self.dense, &mut self.accs);
        for (&p, &v) in positions.iter().zip(velocities) {
            // Both tests refuse NaN and infinities: tell the cases apart only
            // when one fails (counted as `Grid::accumulate` counts them).
            let (q, slot) = (quantize_velocity(v, inv_q), slot_of(p));
            let (Some(q), Some(slot)) = (q, slot) else {
                if !(p.is_finite() && v.is_finite()) {
                    out.skipped.non_finite += 1;
                } else if q.is_none() || mapping.cell_of(p).is_none() {
                    out.skipped.out_of_range += 1;
                } else {
                    // A particle to bin, outside the box binned in.
                    return None;
                }
                continue;
            };
            let entry = &mut dense[slot];
            if *entry == NO_CELL {
                *entry = accs.len() as u32;
                accs.push(Acc::default());
            }
            let acc = &mut accs[*entry as usize];
            acc.water += 1;
            acc.sum[0] += q[0];
            acc.sum[1] += q[1];
            acc.sum[2] += q[2];
            out.binned += 1;
        }
        Some(out)
    }

    /// The key box of the occupied slots of the dense index.
    fn occupied_box(&self) -> Option<(CellKey, CellKey)> {
        let nx = self.dense_dim[0] as usize;
        let ny = self.dense_dim[1];
        let mut bounds: Option<(CellKey, CellKey)> = None;
        for (row, entries) in self.dense.chunks_exact(nx).enumerate() {
            let Some(first) = entries.iter().position(|&e| e != NO_CELL) else {
                continue;
            };
            let last = entries.iter().rposition(|&e| e != NO_CELL).unwrap_or(first);
            let row = row as i64;
            let (y, z) = ((row % ny) as i32, (row / ny) as i32);
            let a = self.dense_lo + IVec3::new(first as i32, y, z);
            let b = self.dense_lo + IVec3::new(last as i32, y, z);
            bounds = Some(bounds.map_or((a, b), |(l, h)| (l.min(a), h.max(b))));
        }
        bounds
    }

    /// Adds particles to the voxel counts and sums without clearing or
    /// computing means: the building block of parallel classification (each
    /// thread accumulates a chunk into its own grid, then [`Grid::merge`]
    /// adds the grids and [`Grid::finish`] computes the means). Sums are
    /// integers, so any split gives the same result.
    pub fn accumulate(&mut self, positions: &[Vec3], velocities: &[Vec3]) -> Skipped {
        debug_assert_eq!(positions.len(), velocities.len());
        let mut skipped = Skipped::default();
        let mut last: Option<(CellKey, u32)> = None;
        for (&p, &v) in positions.iter().zip(velocities) {
            if !(p.is_finite() && v.is_finite()) {
                skipped.non_finite += 1;
                continue;
            }
            let (Some(key), Some(q)) = (
                self.mapping.cell_of(p),
                quantize_velocity(v, self.inv_quantum),
            ) else {
                skipped.out_of_range += 1;
                continue;
            };
            // Solvers usually sort particles spatially: consecutive particles
            // often share a voxel, so remember the last one.
            let index = match last {
                Some((k, i)) if k == key => i,
                _ => {
                    let i = self.index_or_insert(key);
                    last = Some((key, i));
                    i
                }
            };
            let acc = &mut self.accs[index as usize];
            acc.water += 1;
            for (s, qa) in acc.sum.iter_mut().zip(q) {
                *s += qa;
            }
        }
        skipped
    }

    /// Adds another grid's counts and sums (of the same mapping) into this one.
    pub fn merge(&mut self, other: &Grid) {
        debug_assert_eq!(self.mapping, other.mapping);
        for (key, o) in other.keys.iter().zip(&other.accs) {
            if o.water == 0 {
                continue;
            }
            let i = self.index_or_insert(*key) as usize;
            let acc = &mut self.accs[i];
            acc.water += o.water;
            for (s, os) in acc.sum.iter_mut().zip(o.sum) {
                *s += os;
            }
        }
    }

    /// Computes every voxel's mean velocity after [`Grid::accumulate`] and
    /// [`Grid::merge`].
    pub fn finish(&mut self) {
        self.water_cells = self.accs.len();
        self.build_dense();
        self.compute_means();
    }

    /// After the dense binning: renumbers the voxels in slot order (so that
    /// neighbours in space are neighbours in memory, whatever the particles'
    /// order), records their keys, and computes the means.
    fn finish_dense(&mut self) {
        let quantum = self.quantum;
        let nx = self.dense_dim[0] as usize;
        let ny = self.dense_dim[1];
        let lo = self.dense_lo;
        self.cells.clear();
        self.keys.clear();
        for (row, entries) in self.dense.chunks_exact_mut(nx).enumerate() {
            let row = row as i64;
            let (y, z) = ((row % ny) as i32, (row / ny) as i32);
            for (x, entry) in entries.iter_mut().enumerate() {
                if *entry == NO_CELL {
                    continue;
                }
                let a = self.accs[*entry as usize];
                *entry = self.cells.len() as u32;
                self.cells.push(a.mean(quantum));
                self.keys.push(lo + IVec3::new(x as i32, y, z));
            }
        }
    }

    fn compute_means(&mut self) {
        let quantum = self.quantum;
        self.cells.clear();
        self.cells.extend(self.accs.iter().map(|a| a.mean(quantum)));
    }

    fn index_or_insert(&mut self, key: CellKey) -> u32 {
        let next = self.accs.len() as u32;
        let index = *self.map.entry(key).or_insert(next);
        if index == next {
            self.keys.push(key);
            self.accs.push(Acc::default());
        }
        index
    }

    /// Records which voxels hold a bubble (replacing what was recorded).
    pub fn set_bubbles(&mut self, positions: &[Vec3]) {
        // Clear the previous bubble bits (a fresh index has none), then set
        // the new ones. Voxels the dense index does not cover go to a sorted
        // list: all of them on the hash path, few or none on the dense one
        // (so it costs no memory per bubble there).
        if self.dense_on && self.bubble_bits {
            for e in &mut self.dense {
                *e &= !BUBBLE_BIT;
            }
        }
        self.bubble_keys.clear();
        for &p in positions {
            let Some(k) = self.mapping.cell_of(p) else {
                continue;
            };
            match self.slot(k) {
                Some(s) => self.dense[s] |= BUBBLE_BIT,
                None => self.bubble_keys.push(k),
            }
        }
        self.bubble_bits = self.dense_on;
        self.bubble_keys.sort_unstable_by_key(|k| (k.x, k.y, k.z));
    }

    /// True when voxel `key` holds a bubble (as of [`Grid::set_bubbles`]).
    #[must_use]
    pub fn has_bubble(&self, key: CellKey) -> bool {
        if let Some(s) = self.slot(key) {
            return self.dense[s] & BUBBLE_BIT != 0;
        }
        self.bubble_keys
            .binary_search_by_key(&(key.x, key.y, key.z), |k| (k.x, k.y, k.z))
            .is_ok()
    }

    /// True when voxel `key` holds water or a bubble (one look-up with the
    /// dense index).
    #[inline]
    #[must_use]
    pub fn is_occupied(&self, key: CellKey) -> bool {
        if self.dense_on {
            return self.slot(key).is_some_and(|s| self.dense[s] != NO_CELL);
        }
        self.is_water(key) || self.has_bubble(key)
    }

    /// The voxel at `key`, if anything is in it.
    #[inline]
    #[must_use]
    pub fn get(&self, key: CellKey) -> Option<&Cell> {
        if self.dense_on {
            // Every water voxel is inside the box: outside it, nothing.
            let s = self.slot(key)?;
            let i = self.dense[s] & !BUBBLE_BIT;
            return (i != NO_CELL).then(|| &self.cells[i as usize]);
        }
        self.map.get(&key).map(|&i| &self.cells[i as usize])
    }

    /// True when voxel `key` holds water.
    #[inline]
    #[must_use]
    pub fn is_water(&self, key: CellKey) -> bool {
        self.get(key).is_some_and(|c| c.water > 0)
    }

    /// Number of voxels holding water.
    #[must_use]
    pub fn water_cell_count(&self) -> usize {
        self.water_cells
    }

    /// Keys of the voxels holding water: in slot order (x fastest, then y,
    /// then z) when the dense binning ran, else in first-seen order.
    #[must_use]
    pub fn water_keys(&self) -> &[CellKey] {
        &self.keys[..self.water_cells]
    }
}

/// The neighbourhood shapes of the method for one up axis and dimension, as
/// cell offsets in a fixed order (lexicographic in x, y, z), so that every
/// sum over neighbours runs in the same order everywhere.
#[derive(Clone, Debug)]
pub struct Neighbourhood {
    block: Vec<IVec3>,
    above: Vec<IVec3>,
    below: Vec<IVec3>,
}

impl Neighbourhood {
    /// Offsets for `params` (which must be valid).
    #[must_use]
    pub fn new(params: &Params) -> Self {
        let up = params.up.index();
        let flat = match params.dimension {
            Dimension::Three => None,
            Dimension::Two => Some(params.up.horizontal().1),
        };
        let mut block = Vec::with_capacity(27);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let o = IVec3::new(dx, dy, dz);
                    if flat.is_some_and(|a| icomp(o, a) != 0) {
                        continue;
                    }
                    block.push(o);
                }
            }
        }
        let above = block
            .iter()
            .copied()
            .filter(|o| icomp(*o, up) == 1)
            .collect();
        let below = block
            .iter()
            .copied()
            .filter(|o| icomp(*o, up) == -1)
            .collect();
        Self {
            block,
            above,
            below,
        }
    }

    /// The block around a cell, the cell itself included (27 or 9 offsets).
    #[must_use]
    pub fn block(&self) -> &[IVec3] {
        &self.block
    }

    /// The layer directly above a cell (9 or 3 offsets).
    #[must_use]
    pub fn above(&self) -> &[IVec3] {
        &self.above
    }

    /// The layer directly below a cell (9 or 3 offsets).
    #[must_use]
    pub fn below(&self) -> &[IVec3] {
        &self.below
    }
}

/// Water around one cell: how many cells of a block hold water, and the
/// mean of their velocities (summed in block order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Surroundings {
    pub water_cells: u32,
    /// Cells beyond the container that count as water (no velocity).
    pub wall_cells: u32,
    pub mean_velocity: Vec3,
}

impl Grid {
    /// Counts water cells in `offsets` around `key` and averages their velocities.
    #[inline]
    pub(crate) fn surroundings(&self, key: CellKey, offsets: &[IVec3]) -> Surroundings {
        let mut n = 0u32;
        let mut walls = 0u32;
        let mut sum = Vec3::ZERO;
        if let Some(centre) = self.block_slot(key) {
            // Per-component scalars (the same additions in the same order as
            // a `Vec3` sum) keep the sums in registers.
            (n, sum) = self.dense_water_sum(centre, offsets);
            if (n as usize) < offsets.len() && self.inside.is_some() {
                for &o in offsets {
                    if self.dense_cell(centre, o).is_none() && self.is_wall(key + o) {
                        walls += 1;
                    }
                }
            }
        } else {
            for &o in offsets {
                if let Some(c) = self.get(key + o)
                    && c.water > 0
                {
                    n += 1;
                    sum += c.velocity;
                } else if self.is_wall(key + o) {
                    walls += 1;
                }
            }
        }
        Surroundings {
            water_cells: n,
            wall_cells: walls,
            mean_velocity: if n > 0 { sum / n as f32 } else { Vec3::ZERO },
        }
    }

    /// The water voxels among `offsets` around dense slot `centre`: their
    /// number and velocity sum (in offset order). A function of its own,
    /// and the walls counted apart, so that the sums stay in registers: a
    /// call in the loop, or the register pressure of a large caller, would
    /// put them through memory.
    #[inline(never)]
    fn dense_water_sum(&self, centre: usize, offsets: &[IVec3]) -> (u32, Vec3) {
        let mut n = 0u32;
        let (mut sx, mut sy, mut sz) = (0.0f32, 0.0f32, 0.0f32);
        for &o in offsets {
            if let Some(c) = self.dense_cell(centre, o) {
                n += 1;
                sx += c.velocity.x;
                sy += c.velocity.y;
                sz += c.velocity.z;
            }
        }
        (n, Vec3::new(sx, sy, sz))
    }

    /// True when every voxel `key - o`, for `o` in `offsets`, holds water or a
    /// bubble: a quick test with the dense index when `key`'s block is inside
    /// it; otherwise `false`, meaning "look voxel by voxel".
    #[inline]
    pub(crate) fn all_occupied_behind(&self, key: CellKey, offsets: &[IVec3]) -> bool {
        let Some(centre) = self.block_slot(key) else {
            return false;
        };
        offsets.iter().all(|&o| {
            let s = (centre as i64 - self.delta(o)) as usize;
            self.dense.get(s).is_some_and(|&e| e != NO_CELL)
        })
    }

    /// Number of cells in `offsets` around `key` that hold water.
    #[inline]
    pub(crate) fn count_water(&self, key: CellKey, offsets: &[IVec3]) -> u32 {
        if let Some(centre) = self.block_slot(key) {
            return offsets
                .iter()
                .filter(|&&o| self.dense_cell(centre, o).is_some())
                .count() as u32;
        }
        offsets.iter().filter(|&&o| self.is_water(key + o)).count() as u32
    }

    /// Number of cells in `offsets` around `key` that hold water or are walls.
    #[inline]
    pub(crate) fn count_solid(&self, key: CellKey, offsets: &[IVec3]) -> u32 {
        if let Some(centre) = self.block_slot(key) {
            let water = self.count_water(key, offsets);
            if water as usize == offsets.len() || self.inside.is_none() {
                return water;
            }
            let walls = offsets
                .iter()
                .filter(|&&o| self.dense_cell(centre, o).is_none() && self.is_wall(key + o))
                .count() as u32;
            return water + walls;
        }
        offsets.iter().filter(|&&o| self.is_solid(key + o)).count() as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(cell: f32) -> Grid {
        Grid::new(&Params {
            cell_size: cell,
            ..Params::default()
        })
    }

    #[test]
    fn floor_division_is_correct_for_negative_coordinates() {
        let g = grid(0.5);
        let m = g.mapping();
        assert_eq!(
            m.cell_of(Vec3::new(0.0, 0.49, 0.5)),
            Some(IVec3::new(0, 0, 1))
        );
        assert_eq!(
            m.cell_of(Vec3::new(-0.01, -0.5, -0.51)),
            Some(IVec3::new(-1, -1, -2))
        );
        assert_eq!(m.centre(IVec3::new(-1, 0, 2)), Vec3::new(-0.25, 0.25, 1.25));
    }

    #[test]
    fn far_coordinates_are_skipped_not_wrapped() {
        let mut g = grid(1e-3);
        let p = [
            Vec3::new(1e30, 0.0, 0.0),
            Vec3::new(3e6, 0.0, 0.0),
            Vec3::ZERO,
        ];
        let v = [Vec3::ZERO; 3];
        let s = g.classify(&p, &v);
        assert_eq!(s.out_of_range, 2);
        assert_eq!(g.water_cell_count(), 1);
        assert!(g.is_water(IVec3::ZERO));
    }

    #[test]
    fn mean_velocity_is_order_independent() {
        let p = [Vec3::splat(0.01), Vec3::splat(0.02), Vec3::splat(0.03)];
        let v = [
            Vec3::new(0.1, 1e-7, 3.0),
            Vec3::new(0.7, 0.3, -2.0),
            Vec3::new(-0.2, 5.0, 1e-3),
        ];
        let mut a = grid(0.1);
        a.classify(&p, &v);
        let mut b = grid(0.1);
        b.classify(&[p[2], p[0], p[1]], &[v[2], v[0], v[1]]);
        let (ca, cb) = (a.get(IVec3::ZERO).unwrap(), b.get(IVec3::ZERO).unwrap());
        assert_eq!(ca.velocity.to_array(), cb.velocity.to_array());
        let exact = (v[0] + v[1] + v[2]) / 3.0;
        assert!((ca.velocity - exact).abs().max_element() < 1e-5);
    }

    #[test]
    fn split_accumulation_merges_to_the_same_grid() {
        let p: alloc::vec::Vec<Vec3> = (0..500)
            .map(|i| {
                Vec3::new(
                    (i % 13) as f32 * 0.07,
                    (i % 7) as f32 * 0.11,
                    (i % 5) as f32 * 0.05,
                )
            })
            .collect();
        let v: alloc::vec::Vec<Vec3> = (0..500)
            .map(|i| Vec3::new(i as f32 * 1e-3, -0.5, (i % 3) as f32))
            .collect();
        let mut whole = grid(0.1);
        whole.classify(&p, &v);
        let mut parts = [grid(0.1), grid(0.1), grid(0.1)];
        let mut merged = grid(0.1);
        for (part, (pc, vc)) in parts.iter_mut().zip(p.chunks(170).zip(v.chunks(170))) {
            part.accumulate(pc, vc);
        }
        for part in &parts {
            merged.merge(part);
        }
        merged.finish();
        assert_eq!(merged.water_cell_count(), whole.water_cell_count());
        for k in whole.water_keys() {
            assert_eq!(merged.get(*k), whole.get(*k));
        }
    }

    #[test]
    fn neighbourhood_shapes() {
        let n3 = Neighbourhood::new(&Params::default());
        assert_eq!(
            (n3.block().len(), n3.above().len(), n3.below().len()),
            (27, 9, 9)
        );
        let n2 = Neighbourhood::new(&Params::default().for_dimension(Dimension::Two));
        assert_eq!(
            (n2.block().len(), n2.above().len(), n2.below().len()),
            (9, 3, 3)
        );
        assert!(n2.block().iter().all(|o| o.z == 0));
        let z_up = Neighbourhood::new(&Params {
            up: crate::params::UpAxis::Z,
            ..Params::default()
        });
        assert!(z_up.above().iter().all(|o| o.z == 1));
    }
}
