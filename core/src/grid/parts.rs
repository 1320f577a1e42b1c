//! Binning in parts, for callers that bin one frame on several threads.

use super::Grid;
use super::dense::DENSE_MARGIN;
use super::finish::{RowsJob, finish_in_parts};
use super::key::CellKey;
use super::quantize::Skipped;
use crate::math::Vec3;
use crate::step::BubbleChunk;

/// A key box to bin a frame in (see [`Grid::dense_box_guess`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DenseBox {
    pub(super) lo: CellKey,
    pub(super) hi: CellKey,
    pub(super) margin: i32,
}

/// What one dense binning of some particles did (see
/// [`Grid::bin_dense_part`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DensePart {
    pub(super) skipped: Skipped,
    /// Particles binned.
    pub(super) binned: usize,
}

impl Grid {
    /// For binning on several threads, step 1: the box of the last frame's
    /// water grown by a margin, to bin this frame in (it may turn out too
    /// small: see [`Grid::bin_dense_part`]). Clears the grid; `None` when
    /// there is no such box or the dense index is not allowed.
    pub fn dense_box_guess(&mut self) -> Option<DenseBox> {
        self.clear();
        let (lo, hi) = self.hint.take().filter(|_| self.dense.allowed)?;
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
        if !self.dense.allowed {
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
        // The reach bits (trapped air) in a loop of their own, so that the
        // paper's emission bins as fast as it did.
        let part = if self.reach_table.is_some() {
            self.bin_dense::<true>(b.lo, b.hi, b.margin, total, positions, velocities)
        } else {
            self.bin_dense::<false>(b.lo, b.hi, b.margin, total, positions, velocities)
        };
        if part.is_none() {
            self.clear();
        }
        part
    }

    /// For binning on several threads, step 3, on the grid the step uses,
    /// which binned the first part itself: adds the other workers' parts
    /// (binned in the same box) slot by slot and finishes the grid as
    /// [`Grid::try_classify_dense`] would have, to the same bits, in jobs
    /// run by `run_all` (`grid/finish.rs`). `parts` are all the parts'
    /// results, this grid's first. `None` (the grid left empty) when the
    /// scene is too sparse for the dense path after all.
    pub(super) fn conclude_dense_parts<F: FnMut(&mut [PartJob<'_>]) + ?Sized>(
        &mut self,
        others: &[Grid],
        parts: &[DensePart],
        run_all: &mut F,
    ) -> Option<Skipped> {
        if !self.dense.on || others.iter().any(|w| !w.same_dense_box(self)) {
            self.clear();
            return None;
        }
        let mut total = DensePart::default();
        for p in parts {
            total.skipped += p.skipped;
            total.binned += p.binned;
        }
        let bounds = finish_in_parts(self, others, others.len() + 1, run_all);
        self.conclude_dense_with(bounds, total)
    }

    /// Whether this grid's dense index spans the same box as `other`'s.
    pub(super) fn same_dense_box(&self, other: &Grid) -> bool {
        self.dense.on
            && other.dense.on
            && self.dense.lo == other.dense.lo
            && self.dense.dim == other.dense.dim
            && self.dense.slots.len() == other.dense.slots.len()
    }
}

/// Most jobs one binning pass is split into; more workers are used as this
/// many. The jobs live on the stack, so a step in parts allocates nothing.
pub const MAX_PARTS: usize = 64;

/// How [`crate::BubbleSim::step_in_parts`] splits the binning of a frame.
/// No choice here changes a bit of the result, only the speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    /// Workers the caller can run jobs on at once (1 to [`MAX_PARTS`]).
    pub workers: usize,
    /// Fewest particles a job for a compact scene (the dense index): below
    /// this, fewer jobs. Dense binning is fast enough that smaller chunks
    /// lose more to waking workers and adding their parts than they gain.
    pub dense_min_chunk: usize,
    /// Fewest particles a job for a sparse scene (the hash path).
    pub hash_min_chunk: usize,
    /// Fewest bubbles a job for the per-bubble stages (advancing, the
    /// cull's fates, the velocities); below twice this, they run in one
    /// pass on the calling thread.
    pub bubble_min_chunk: usize,
}

impl Split {
    /// Default chunk sizes for `workers` workers.
    #[must_use]
    pub fn new(workers: usize) -> Self {
        Self {
            workers: workers.clamp(1, MAX_PARTS),
            dense_min_chunk: 65_536,
            hash_min_chunk: 4096,
            bubble_min_chunk: 8192,
        }
    }

    /// `self` with `other`'s chunk sizes (at least 1).
    #[must_use]
    pub(crate) fn with_chunks(mut self, other: Split) -> Self {
        self.dense_min_chunk = other.dense_min_chunk.max(1);
        self.hash_min_chunk = other.hash_min_chunk.max(1);
        self.bubble_min_chunk = other.bubble_min_chunk.max(1);
        self
    }

    /// Jobs for `n` particles at `min_chunk` particles a job at least.
    fn jobs(&self, n: usize, min_chunk: usize) -> usize {
        self.workers.min(n / min_chunk.max(1)).clamp(1, MAX_PARTS)
    }
}

/// What a binning job does.
#[derive(Clone, Copy, Debug)]
enum Task {
    /// Bin into a dense index over a box, for a frame of `total` particles.
    Dense { b: DenseBox, total: usize },
    /// Clear the grid and accumulate into its hash map.
    Hash,
}

/// One chunk of one frame's work: the unit that
/// [`crate::BubbleSim::step_in_parts`] hands to the caller's threads. A
/// chunk of the binning, bound to one grid (jobs borrow disjoint grids), or
/// a chunk of the bubbles for one per-bubble stage (jobs borrow disjoint
/// ranges of the store, and share the frame's grid read-only), so the jobs
/// of one call may run on any threads at once.
#[derive(Debug)]
pub struct PartJob<'a>(Job<'a>);

/// The work of a [`PartJob`].
#[derive(Debug)]
enum Job<'a> {
    /// Nothing (a spare slot of the job array).
    Idle,
    /// A chunk of a per-bubble stage.
    Bubbles(BubbleChunk<'a>),
    /// A part of finishing a dense binning.
    Rows(RowsJob<'a>),
    /// A chunk of the binning.
    Bin(BinJob<'a>),
}

/// A chunk of the binning, into its own grid, with what it found.
#[derive(Debug)]
struct BinJob<'a> {
    grid: &'a mut Grid,
    positions: &'a [Vec3],
    velocities: &'a [Vec3],
    task: Task,
    /// A dense part's counts, once run (`None` when a particle fell outside
    /// the box).
    dense: Option<DensePart>,
    /// A hash part's skipped particles, once run.
    skipped: Skipped,
}

impl<'a> PartJob<'a> {
    pub(crate) fn idle() -> Self {
        Self(Job::Idle)
    }

    /// A job of a per-bubble stage.
    pub(crate) fn bubbles(chunk: BubbleChunk<'a>) -> Self {
        Self(Job::Bubbles(chunk))
    }

    /// A job of finishing a dense binning in parts.
    pub(super) fn rows(rows: RowsJob<'a>) -> Self {
        Self(Job::Rows(rows))
    }

    /// A finishing job's key box of its voxels, once run.
    pub(super) fn rows_bounds(&self) -> Option<(CellKey, CellKey)> {
        match &self.0 {
            Job::Rows(rows) => rows.bounds(),
            _ => None,
        }
    }

    /// A binning job's result, once run: the dense part's counts, or the
    /// hash part's skipped particles.
    fn binned(&self) -> Option<DensePart> {
        match &self.0 {
            Job::Bin(BinJob {
                task: Task::Hash,
                skipped,
                ..
            }) => Some(DensePart {
                skipped: *skipped,
                binned: 0,
            }),
            Job::Bin(job) => job.dense,
            _ => None,
        }
    }

    /// Runs the job (once; a second run does the same work again).
    pub fn run(&mut self) {
        match &mut self.0 {
            Job::Idle => {}
            Job::Bubbles(chunk) => chunk.run(),
            Job::Rows(rows) => rows.run(),
            Job::Bin(job) => {
                let (p, v) = (job.positions, job.velocities);
                match job.task {
                    Task::Dense { b, total } => job.dense = job.grid.bin_dense_part(b, total, p, v),
                    Task::Hash => {
                        job.grid.clear();
                        job.skipped = job.grid.accumulate(p, v);
                    }
                }
            }
        }
    }

    /// Particles (or bubbles, or slots of the dense index) in the job's
    /// chunk.
    #[must_use]
    pub fn len(&self) -> usize {
        match &self.0 {
            Job::Idle => 0,
            Job::Bubbles(chunk) => chunk.len(),
            Job::Rows(rows) => rows.len(),
            Job::Bin(job) => job.positions.len(),
        }
    }

    /// True when the job's chunk is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Chunk `k` of `jobs` equal chunks of `0..n`.
fn chunk(k: usize, jobs: usize, n: usize) -> core::ops::Range<usize> {
    let size = n.div_ceil(jobs);
    (k * size).min(n)..((k + 1) * size).min(n)
}

/// Sets up `jobs` jobs of `task` over the frame: job 0 on `grid` (the
/// step's own), job `k` on `workers[k - 1]`; runs them through `run_all`.
fn run_jobs<F: FnMut(&mut [PartJob<'_>]) + ?Sized>(
    grid: &mut Grid,
    workers: &mut [Grid],
    (p, v): (&[Vec3], &[Vec3]),
    jobs: usize,
    task: Task,
    run_all: &mut F,
) -> [Option<DensePart>; MAX_PARTS] {
    let mut list: [PartJob<'_>; MAX_PARTS] = core::array::from_fn(|_| PartJob::idle());
    let grids = core::iter::once(grid).chain(workers.iter_mut());
    for (k, (job, g)) in list[..jobs].iter_mut().zip(grids).enumerate() {
        let r = chunk(k, jobs, p.len());
        *job = PartJob(Job::Bin(BinJob {
            grid: g,
            positions: &p[r.clone()],
            velocities: &v[r],
            task,
            dense: None,
            skipped: Skipped::default(),
        }));
    }
    run_all(&mut list[..jobs]);
    let mut out = [None; MAX_PARTS];
    for (o, job) in out.iter_mut().zip(&list[..jobs]) {
        *o = job.binned();
    }
    out
}

/// Bins a frame into `grid` in jobs run by `run_all`, with `workers` as the
/// other jobs' grids (at least `split.workers - 1` of them): the same grid,
/// bit for bit, as [`Grid::classify`]. Integer sums make any split exact.
pub(crate) fn classify_in_parts<F: FnMut(&mut [PartJob<'_>]) + ?Sized>(
    grid: &mut Grid,
    workers: &mut [Grid],
    (p, v): (&[Vec3], &[Vec3]),
    split: Split,
    run_all: &mut F,
) -> Skipped {
    debug_assert_eq!(p.len(), v.len());
    let n = p.len();
    let jobs = split.jobs(n, split.dense_min_chunk).min(workers.len() + 1);
    if jobs == 1 {
        if let Some(skipped) = grid.try_classify_dense(p, v) {
            return skipped;
        }
    } else if let Some(skipped) = dense_in_parts(grid, workers, (p, v), jobs, run_all) {
        return skipped;
    }
    // A sparse scene (the grid is empty now): partial hash grids, added in
    // job order.
    let jobs = split.jobs(n, split.hash_min_chunk).min(workers.len() + 1);
    if jobs == 1 {
        let skipped = grid.accumulate(p, v);
        grid.finish();
        return skipped;
    }
    let done = run_jobs(grid, workers, (p, v), jobs, Task::Hash, run_all);
    for w in &workers[..jobs - 1] {
        grid.merge(w);
    }
    grid.finish();
    let mut skipped = Skipped::default();
    for d in done.iter().flatten() {
        skipped += d.skipped;
    }
    skipped
}

/// A compact scene in `jobs` jobs: each bins its chunk into a dense index
/// over one box, and the parts are added slot by slot. The last frame's
/// box first, then, if a particle fell outside it, the particles' own box.
/// `None` (the grid empty) when the scene is sparse.
fn dense_in_parts<F: FnMut(&mut [PartJob<'_>]) + ?Sized>(
    grid: &mut Grid,
    workers: &mut [Grid],
    (p, v): (&[Vec3], &[Vec3]),
    jobs: usize,
    run_all: &mut F,
) -> Option<Skipped> {
    let total = p.len();
    let mut bin = |b: DenseBox, grid: &mut Grid, workers: &mut [Grid]| {
        let task = Task::Dense { b, total };
        let done = run_jobs(grid, workers, (p, v), jobs, task, run_all);
        let mut parts = [DensePart::default(); MAX_PARTS];
        for (part, d) in parts.iter_mut().zip(&done[..jobs]) {
            *part = (*d)?;
        }
        Some(parts)
    };
    let mut parts = match grid.dense_box_guess() {
        Some(b) => bin(b, grid, workers),
        None => None,
    };
    if parts.is_none() {
        parts = match grid.dense_box_of(p, v) {
            Some(b) => bin(b, grid, workers),
            None => None,
        };
    }
    let Some(parts) = parts else {
        grid.clear();
        return None;
    };
    grid.conclude_dense_parts(&workers[..jobs - 1], &parts[..jobs], run_all)
}
