//! The spatial sort of the bubble store, between advance and merge. Each
//! bubble's row is worked out by the advance stage, in its chunks
//! ([`rows_chunk`]), while the bubble is in cache; the sort itself counts
//! and permutes.

use alloc::vec::Vec;

use super::BubbleSim;
use crate::bubbles::Bubbles;
use crate::grid::{CellKey, Grid};
use crate::math::Vec3;

/// The sort stage re-sorts the store once more than one bubble in this many
/// is out of row order.
const SORT_DESCENTS_PER: usize = 8;

/// Buffers of the spatial sort of the bubble store (kept between steps).
#[derive(Clone, Debug, Default)]
pub(crate) struct SortScratch {
    /// Each bubble's row (bucket), then its place in the sorted store.
    dest: Vec<u32>,
    /// Bucket starts (a histogram, then its prefix sums).
    starts: Vec<u32>,
}

impl SortScratch {
    /// The permutation buffer, for the other stages that reorder the store.
    pub(super) fn dest_mut(&mut self) -> &mut Vec<u32> {
        &mut self.dest
    }

    /// The sort of [`BubbleSim::sort_stage`], on the rows in this buffer
    /// (one a bubble, of `rows` rows; the last bucket, `rows`, holds the
    /// bubbles outside the key range), moving the store through `spare`.
    pub(super) fn sort(&mut self, bubbles: &mut Bubbles, spare: &mut Vec<CellKey>, rows: usize) {
        let n = bubbles.len();
        let buckets = rows + 1;
        let SortScratch { dest, starts } = self;
        debug_assert_eq!(dest.len(), n, "the advance stage worked out the rows");
        if dest.len() != n {
            return;
        }
        starts.clear();
        starts.resize(buckets + 1, 0);
        let mut descents = 0usize;
        let mut last = 0;
        for &b in dest.iter() {
            let b = b as usize;
            starts[b + 1] += 1;
            descents += usize::from(b < last);
            last = b;
        }
        // Nearly sorted is sorted enough: the few bubbles out of place (a
        // swap-remove's move, the new bubbles at the end) cost little, and a
        // sort would shift everything after each of them.
        if descents <= n / SORT_DESCENTS_PER {
            return;
        }
        for b in 1..=buckets {
            starts[b] += starts[b - 1];
        }
        for d in dest.iter_mut() {
            let b = *d as usize;
            *d = starts[b];
            starts[b] += 1;
        }
        // Through pushing apart's voxel buffer, free until its sort.
        let done = bubbles.permute_with(dest, true, spare);
        debug_assert!(done, "a counting sort gives a permutation");
    }

    /// The row buffer for `n` bubbles when `rows` is `Some` (the store is
    /// sorted this step), else an empty one (no rows are worked out).
    pub(super) fn rows_for(&mut self, n: usize, rows: Option<usize>) -> &mut [u32] {
        self.dest.clear();
        if rows.is_some() {
            // Room for this store at once (pushing would grow it to the
            // next power of two: 5.2 B a bubble at 50k, against 4).
            self.dest.reserve(n);
            self.dest.resize(n, 0);
        }
        &mut self.dest
    }
}

impl SortScratch {
    /// Each bubble's row into the buffer, all at once ([`SortScratch::rows_for`]
    /// and [`rows_chunk`] over the whole store).
    pub(super) fn fill_rows(&mut self, grid: &Grid, rows: Option<usize>, positions: &[Vec3]) {
        let dest = self.rows_for(positions.len(), rows);
        if let Some(rows) = rows {
            rows_chunk(grid, rows, positions, dest);
        }
    }
}

/// Each bubble's row of voxels ([`Grid::row_of_point`]; `rows`, the last
/// bucket, for a bubble outside the key range), for the bubbles of one
/// chunk of the store: `out[i]` for `positions[i]`.
pub(crate) fn rows_chunk(grid: &Grid, rows: usize, positions: &[Vec3], out: &mut [u32]) {
    for (o, &p) in out.iter_mut().zip(positions) {
        *o = grid.row_of_point(p).unwrap_or(rows) as u32;
    }
}

impl BubbleSim {
    /// The rows of this step's spatial sort: `Some` when the store is sorted
    /// (the grid has its dense index, and the store holds from 2 to 2^31
    /// bubbles), the rows of voxels of the water's key box.
    pub(super) fn sort_rows(&self) -> Option<usize> {
        let rows = self.grid.water_rows();
        (rows > 0 && (2..1 << 31).contains(&self.bubbles.len())).then_some(rows)
    }

    /// Sorts the bubble store in space, by the row of voxels (along x) that
    /// holds each bubble, rows in (z, y) order, so that the stages after it
    /// read the grid in order instead of at random: a stable counting sort,
    /// then the permutation a column at a time through a buffer
    /// ([`crate::bubbles::Bubbles::permute_with`]), once the store is out of
    /// order in more than one bubble in [`SORT_DESCENTS_PER`]. The rows are the
    /// advance stage's ([`rows_chunk`], into the scratch's buffer). The
    /// order depends on the bubbles and this frame's water only (not on the
    /// extent of the dense index), so a resumed run keeps it. No stage's
    /// result depends on the order; the hash path (sparse scenes) keeps it
    /// as it is.
    pub(super) fn sort_stage(&mut self) {
        let Some(rows) = self.sort_rows() else {
            return;
        };
        let BubbleSim {
            sort,
            separate,
            bubbles,
            ..
        } = self;
        sort.sort(bubbles, separate.spare(), rows);
    }

    /// Each bubble's row into the sort's buffer, as the advance stage does
    /// (for the sort stage run alone).
    #[cfg(feature = "bench-stages")]
    pub(super) fn sort_rows_alone(&mut self) {
        let rows = self.sort_rows();
        self.sort
            .fill_rows(&self.grid, rows, self.bubbles.positions());
    }
}
