//! The spatial sort of the bubble store, between advance and merge.

use alloc::vec::Vec;

use super::BubbleSim;

/// The sort stage re-sorts the store once more than one bubble in this many
/// is out of row order.
const SORT_DESCENTS_PER: usize = 8;

/// Buffers of the spatial sort of the bubble store (kept between steps).
#[derive(Clone, Debug, Default)]
pub(super) struct SortScratch {
    /// Each bubble's bucket, then its place in the sorted store.
    dest: Vec<u32>,
    /// Bucket starts (a histogram, then its prefix sums).
    starts: Vec<u32>,
}

impl SortScratch {
    /// The permutation buffer, for the other stages that reorder the store.
    pub(super) fn dest_mut(&mut self) -> &mut Vec<u32> {
        &mut self.dest
    }
}

impl BubbleSim {
    /// Sorts the bubble store in space, by the row of voxels (along x) that
    /// holds each bubble, rows in (z, y) order, so that the stages after it
    /// read the grid in order instead of at random: a stable counting sort,
    /// then an in-place permutation by swaps, once the store is out of order
    /// in more than one bubble in [`SORT_DESCENTS_PER`]. The order depends on the
    /// bubbles and this frame's water only (not on the extent of the dense
    /// index), so a resumed run keeps it. No stage's result depends on the
    /// order; the hash path (sparse scenes) keeps it as it is.
    pub(super) fn sort_stage(&mut self) {
        let n = self.bubbles.len();
        let rows = self.grid.water_rows();
        if rows == 0 || !(2..1 << 31).contains(&n) {
            return;
        }
        // The last bucket holds the bubbles outside the key range.
        let buckets = rows + 1;
        let SortScratch { dest, starts } = &mut self.sort;
        starts.clear();
        starts.resize(buckets + 1, 0);
        dest.clear();
        // Room for this store at once (pushing would grow it to the next
        // power of two: 5.2 B a bubble at 50k, against 4).
        dest.reserve(n);
        let mut descents = 0usize;
        let mut last = 0;
        for &p in self.bubbles.positions() {
            let b = self.grid.row_of_point(p).unwrap_or(rows);
            starts[b + 1] += 1;
            dest.push(b as u32);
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
        let done = self.bubbles.permute_to(dest);
        debug_assert!(done, "a counting sort gives a permutation");
    }
}
