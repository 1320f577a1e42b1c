//! Finishing a dense binning done in parts, on the caller's threads: the
//! parts' slots added and the voxels written out in slot order, a range of
//! rows of the index a job, in two passes: one counts each row's water
//! voxels, the other (its rows split by those counts) writes each voxel at
//! its place. The same grid as [`Grid::finish_dense`] after the parts are
//! added, bit for bit: the sums are integers, and a voxel's place is its
//! rank in slot order.

use super::DenseIndex;
use super::dense::{NO_CELL, widen};
use super::key::CellKey;
use super::parts::{MAX_PARTS, PartJob};
use super::quantize::Acc;
use super::{Cell, Grid};
use crate::math::IVec3;

/// What a [`RowsJob`] does with its rows.
#[derive(Debug)]
enum Pass<'a> {
    /// Counts each row's water voxels (a voxel is water when any part's
    /// slot holds one) into its counter.
    Count(&'a mut [u32]),
    /// Writes the rows' voxels (their sums' means, reach bits and keys) to
    /// these slices, from voxel index `first`, and sets each slot of this
    /// grid's index to its voxel's index.
    Write {
        cells: &'a mut [Cell],
        keys: &'a mut [CellKey],
        reach: &'a mut [u32],
        first: u32,
    },
}

/// The index's shape, for a job.
#[derive(Clone, Copy, Debug)]
struct Shape {
    /// Slots a row (along x).
    nx: usize,
    /// Rows a layer (along y).
    ny: usize,
    /// The key of slot 0.
    lo: IVec3,
    /// The velocity quantum (m/s).
    quantum: f64,
    /// Whether to pass over eight slots at a time that every part leaves
    /// empty (a sparse index).
    skip: bool,
}

/// One range of whole rows of the dense index, for one pass: a job of
/// [`finish_in_parts`].
#[derive(Debug)]
pub(crate) struct RowsJob<'a> {
    /// The index of the range's first row.
    first_row: usize,
    /// The step's grid's slots of the rows.
    mine: &'a mut [u32],
    /// The step's grid's sums.
    accs: &'a [Acc],
    /// The other parts (binned over the same box).
    others: &'a [Grid],
    pass: Pass<'a>,
    shape: Shape,
    /// After a write: the key box of the rows' voxels.
    bounds: Option<(CellKey, CellKey)>,
}

impl RowsJob<'_> {
    /// Runs the pass over the rows.
    pub(super) fn run(&mut self) {
        let Shape { nx, .. } = self.shape;
        let (others, accs) = (self.others, self.accs);
        let rows = self.mine.chunks_exact_mut(nx).enumerate();
        match &mut self.pass {
            Pass::Count(counts) => {
                for (r, mine) in rows {
                    let g = (self.first_row + r) * nx;
                    let mut count = 0u32;
                    for_water(mine, others, g, self.shape.skip, |x, entry| {
                        let water = *entry != NO_CELL
                            || others.iter().any(|o| o.dense.slots[g + x] != NO_CELL);
                        count += u32::from(water);
                    });
                    counts[r] = count;
                }
            }
            Pass::Write {
                cells,
                keys,
                reach,
                first: base,
            } => {
                let Shape {
                    ny, lo, quantum, ..
                } = self.shape;
                let mut k = 0usize;
                for (r, mine) in rows {
                    let row = self.first_row + r;
                    let g = row * nx;
                    let first = k;
                    for_water(mine, others, g, self.shape.skip, |x, entry| {
                        // The parts' sums, this grid's first.
                        let mut acc = (*entry != NO_CELL).then(|| accs[*entry as usize]);
                        for o in others {
                            let e = o.dense.slots[g + x];
                            if e != NO_CELL {
                                let add = &o.accs[e as usize];
                                match &mut acc {
                                    None => acc = Some(*add),
                                    Some(a) => a.add(add),
                                }
                            }
                        }
                        let Some(a) = acc else {
                            return;
                        };
                        *entry = *base + k as u32;
                        cells[k] = a.mean(quantum);
                        reach[k] = a.reach;
                        keys[k] = lo + IVec3::new(x as i32, (row % ny) as i32, (row / ny) as i32);
                        k += 1;
                    });
                    // The row's voxels run along x: its first and last bound it.
                    if k > first {
                        widen(&mut self.bounds, keys[first], keys[k - 1]);
                    }
                }
            }
        }
    }

    /// After a write: the key box of the rows' voxels.
    pub(super) fn bounds(&self) -> Option<(CellKey, CellKey)> {
        self.bounds
    }

    /// Slots in the job's rows.
    pub(super) fn len(&self) -> usize {
        self.mine.len()
    }
}

/// Calls `f(x, slot)` for each slot of one row of this grid's index
/// (`mine`, the row at slot `g`), passing over eight at a time that every
/// part leaves empty when `skip` (a sparse index).
#[inline]
fn for_water(
    mine: &mut [u32],
    others: &[Grid],
    g: usize,
    skip: bool,
    mut f: impl FnMut(usize, &mut u32),
) {
    let nx = mine.len();
    let block = if skip { 8 } else { nx.max(1) };
    for c in (0..nx).step_by(block) {
        let end = (c + block).min(nx);
        if skip {
            // An entry is `NO_CELL` or an index below it (no bubble bits
            // yet): the AND is `NO_CELL` only if all are.
            let mut m = mine[c..end].iter().fold(NO_CELL, |m, &e| m & e);
            for o in others {
                m = o.dense.slots[g + c..g + end].iter().fold(m, |m, &e| m & e);
            }
            if m == NO_CELL {
                continue;
            }
        }
        for (x, entry) in mine[c..end].iter_mut().enumerate() {
            f(c + x, entry);
        }
    }
}

/// Adds `others` (binned over `grid`'s box) into `grid` and writes its
/// voxels in slot order, in `jobs` jobs a pass run by `run_all`: the key box
/// of the voxels (`None` without any).
pub(super) fn finish_in_parts<F: FnMut(&mut [PartJob<'_>]) + ?Sized>(
    grid: &mut Grid,
    others: &[Grid],
    jobs: usize,
    run_all: &mut F,
) -> Option<(CellKey, CellKey)> {
    let nx = grid.dense.dim[0] as usize;
    if nx == 0 || grid.dense.slots.is_empty() {
        return None;
    }
    let rows = grid.dense.slots.len() / nx;
    let jobs = jobs.clamp(1, MAX_PARTS).min(rows);
    let binned = grid.accs.len() + others.iter().map(|o| o.accs.len()).sum::<usize>();
    let shape = Shape {
        nx,
        ny: grid.dense.dim[1] as usize,
        lo: grid.dense.lo,
        quantum: grid.quantum,
        // As `finish_dense`: under a quarter of the slots hold water (here
        // the parts' voxels, an upper bound).
        skip: 4 * binned < grid.dense.slots.len(),
    };
    let Grid {
        dense: DenseIndex { slots: dense, .. },
        accs,
        cells,
        keys,
        reach,
        row_counts,
        ..
    } = grid;
    let accs: &[Acc] = accs;
    row_counts.clear();
    row_counts.resize(rows, 0);
    // The count: rows split evenly.
    {
        let mut list: [PartJob<'_>; MAX_PARTS] = core::array::from_fn(|_| PartJob::idle());
        let size = rows.div_ceil(jobs);
        let chunks = dense.chunks_mut(size * nx).zip(row_counts.chunks_mut(size));
        for (j, (job, (mine, counts))) in list.iter_mut().zip(chunks).enumerate() {
            *job = PartJob::rows(RowsJob {
                first_row: j * size,
                mine,
                accs,
                others,
                pass: Pass::Count(counts),
                shape,
                bounds: None,
            });
        }
        let used = rows.div_ceil(size);
        run_all(&mut list[..used]);
    }
    let total: usize = row_counts.iter().map(|&c| c as usize).sum();
    // Each of the `total` places is written below: the cells and reach bits
    // keep what they held (`Grid::clear` leaves them), the keys (cleared for
    // the hash path's pushes) are filled once.
    cells.resize(total, Cell::default());
    keys.resize(total, CellKey::ZERO);
    reach.resize(total, 0);
    // The writes: rows split by their voxels, about `total / jobs` a job.
    let mut list: [PartJob<'_>; MAX_PARTS] = core::array::from_fn(|_| PartJob::idle());
    let (mut dense, mut cells, mut keys, mut reach) = (
        &mut dense[..],
        &mut cells[..],
        &mut keys[..],
        &mut reach[..],
    );
    let (mut row, mut first, mut used) = (0usize, 0usize, 0usize);
    for (j, job) in list[..jobs].iter_mut().enumerate() {
        // Rows up to where the voxels before them reach the job's share.
        let goal = total * (j + 1) / jobs;
        let (start, mut end, mut upto) = (row, row, first);
        while end < rows && (upto < goal || j + 1 == jobs) {
            upto += row_counts[end] as usize;
            end += 1;
        }
        if end == start {
            continue;
        }
        let (mine, rest) = core::mem::take(&mut dense).split_at_mut((end - start) * nx);
        dense = rest;
        let n = upto - first;
        let (c, rest) = core::mem::take(&mut cells).split_at_mut(n);
        cells = rest;
        let (k, rest) = core::mem::take(&mut keys).split_at_mut(n);
        keys = rest;
        let (r, rest) = core::mem::take(&mut reach).split_at_mut(n);
        reach = rest;
        *job = PartJob::rows(RowsJob {
            first_row: start,
            mine,
            accs,
            others,
            pass: Pass::Write {
                cells: c,
                keys: k,
                reach: r,
                first: first as u32,
            },
            shape,
            bounds: None,
        });
        (row, first) = (end, upto);
        used = j + 1;
    }
    // Jobs left idle by an empty share stay in the list; they do nothing.
    run_all(&mut list[..used]);
    let mut bounds: Option<(CellKey, CellKey)> = None;
    for job in &list[..used] {
        if let Some((a, b)) = job.rows_bounds() {
            widen(&mut bounds, a, b);
        }
    }
    bounds
}
