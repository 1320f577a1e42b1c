//! The voxel grid of one frame: which voxels hold water (and their mean
//! velocity), which hold a bubble, and the queries the stages make. One type
//! over several files, by concern: `key` (point to voxel), `quantize`
//! (fixed-point velocities), `hash` (the hash map path, for sparse scenes),
//! `dense` (the dense index, for compact ones), `parts` (binning in jobs on
//! the caller's threads; `finish` its last passes, also in jobs),
//! `occupancy` (bubbles) and `query` (blocks).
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

mod dense;
mod finish;
mod hash;
mod key;
mod occupancy;
#[cfg(target_arch = "x86_64")]
mod pair;
mod parts;
mod quantize;
mod query;
#[cfg(test)]
mod tests;

use alloc::vec::Vec;

pub use key::{CellKey, CellMapping, FixedHashMap};
pub(crate) use parts::classify_in_parts;
pub use parts::{MAX_PARTS, PartJob, Split};
use quantize::{Acc, ReachTable};
pub use quantize::{Skipped, quantize_velocity, velocity_quantum};

use crate::math::{IVec3, Vec3};
use crate::params::{Container, Params};

/// What one voxel holds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cell {
    /// Number of water particles in the voxel.
    pub water: u32,
    /// Mean velocity of the water particles (m/s); zero when `water == 0`.
    pub velocity: Vec3,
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
    /// Per water voxel (as `keys`), the neighbours its particles' spheres
    /// reach (bits of the 27-offset block), for trapped air.
    reach: Vec<u32>,
    /// The table those bits come from (`None`: not computed, with the
    /// paper's emission or a zero `particle_radius`).
    reach_table: Option<ReachTable>,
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
    dense: DenseIndex,
    /// The key box of the last dense frame's binned particles, to bin the
    /// next frame in without a pass to find its box.
    hint: Option<(CellKey, CellKey)>,
    /// The key box of this frame's binned particles, when the dense binning
    /// ran.
    water_box: Option<(CellKey, CellKey)>,
    /// Per row of the dense index, its water voxels (finishing a binning in
    /// parts, `grid/finish.rs`).
    row_counts: Vec<u32>,
}

/// The dense index: a slot per voxel of a compact key box (see
/// [`Grid`]'s `dense` field).
#[derive(Clone, Debug, Default)]
pub(super) struct DenseIndex {
    /// Each slot's cell index (or [`NO_CELL`]) and, in its top bit, whether
    /// a bubble is there.
    pub slots: Vec<u32>,
    /// The box's low corner.
    pub lo: IVec3,
    /// The box's size, in voxels.
    pub dim: [i64; 3],
    /// Slot steps along x, y and z (`1`, `nx`, `nx * ny`).
    pub stride: [i64; 3],
    /// Whether this frame's water is in the index.
    pub on: bool,
    /// Whether the dense index may be used (default true).
    pub allowed: bool,
}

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
            reach: Vec::new(),
            reach_table: if params.emission == crate::params::Emission::Trapped {
                ReachTable::new(
                    params.particle_radius / params.cell_size,
                    params.flat_axis(),
                )
            } else {
                None
            },
            bubble_keys: Vec::new(),
            bubble_bits: false,
            inside: Self::inside_range(params),
            container: params.container(),
            walls_are_water: params.walls_are_water,
            dense: DenseIndex {
                allowed: true,
                ..DenseIndex::default()
            },
            hint: None,
            water_box: None,
            row_counts: Vec::new(),
        }
    }

    /// Allows or forbids the dense index (it is allowed by default). The
    /// results are the same either way; this exists to compare the two
    /// paths, in tests and benchmarks. Takes effect at the next classify.
    pub fn set_dense_allowed(&mut self, allowed: bool) {
        self.dense.allowed = allowed;
    }

    /// True when the dense index is in use this frame.
    #[must_use]
    pub fn is_dense(&self) -> bool {
        self.dense.on
    }

    /// The container, if the domain is bounded.
    #[inline]
    #[must_use]
    pub fn container(&self) -> Option<&Container> {
        self.container.as_ref()
    }

    /// The point-to-voxel mapping.
    #[must_use]
    pub fn mapping(&self) -> &CellMapping {
        &self.mapping
    }

    /// Empties the grid, keeping its storage. The voxels' cells and reach
    /// bits stay as they are: only a finished grid reads them (through its
    /// index or map, and [`Grid::water_reach`] to its voxel count), and each
    /// finish sets them anew, so that finishing in parts resizes them
    /// without writing them twice.
    pub fn clear(&mut self) {
        self.dense.on = false;
        self.water_box = None;
        self.map.clear();
        self.keys.clear();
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

    /// Number of voxels holding water.
    #[must_use]
    pub fn water_cell_count(&self) -> usize {
        self.water_cells
    }

    /// The key box of the water voxels (lowest and highest key on each
    /// axis), or `None` without water.
    #[must_use]
    pub(crate) fn water_key_box(&self) -> Option<(CellKey, CellKey)> {
        if let Some(b) = self.water_box {
            return Some(b);
        }
        let keys = self.water_keys();
        let first = *keys.first()?;
        Some(
            keys.iter()
                .fold((first, first), |(lo, hi), &k| (lo.min(k), hi.max(k))),
        )
    }

    /// Per water voxel (in [`Grid::water_keys`]' order), the neighbours that
    /// its particles' spheres of `Params::particle_radius` reach, as bits of
    /// the 27-offset block (bit `9 (x + 1) + 3 (y + 1) + (z + 1)`); empty
    /// unless the emission is trapped air.
    #[must_use]
    pub(crate) fn water_reach(&self) -> &[u32] {
        &self.reach[..self.water_cells.min(self.reach.len())]
    }

    /// Keys of the voxels holding water: in slot order (x fastest, then y,
    /// then z) when the dense binning ran, else in first-seen order.
    #[must_use]
    pub fn water_keys(&self) -> &[CellKey] {
        &self.keys[..self.water_cells]
    }
}
