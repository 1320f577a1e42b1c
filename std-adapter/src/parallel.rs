//! Parallel binning of the water, bit-identical to one thread: each worker
//! bins a contiguous chunk of particles into its own grid (integer sums),
//! the grids are added, and the means are computed once. Compact scenes bin
//! into dense indices over one box, added slot by slot; sparse ones into
//! partial hash grids.

use aerate_core::{
    BubbleSim, DenseBox, DensePart, Grid, Skipped, StepError, StepStats, WaterFrame,
};
use rayon::prelude::*;

/// A pool of workers and their scratch grids, kept between frames.
pub struct ParallelClassifier {
    pool: rayon::ThreadPool,
    partials: Vec<Grid>,
    skipped: Vec<Skipped>,
    parts: Vec<Option<DensePart>>,
    done: Vec<DensePart>,
}

/// Below this many particles per worker, one thread bins everything.
const MIN_CHUNK: usize = 4096;

impl ParallelClassifier {
    /// `threads` workers (0: one per core) for a simulation's parameters.
    ///
    /// # Errors
    /// When the thread pool cannot be built.
    pub fn new(sim: &BubbleSim, threads: usize) -> Result<Self, String> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("aerate-bin-{i}"))
            .build()
            .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
        let n = pool.current_num_threads();
        Ok(Self {
            partials: (0..n).map(|_| Grid::new(sim.params())).collect(),
            skipped: vec![Skipped::default(); n],
            parts: vec![None; n],
            done: Vec::with_capacity(n),
            pool,
        })
    }

    /// Number of worker threads.
    #[must_use]
    pub fn threads(&self) -> usize {
        self.partials.len()
    }

    /// One step of `sim` with the water binned by the workers.
    ///
    /// # Errors
    /// As [`BubbleSim::step`].
    pub fn step(
        &mut self,
        sim: &mut BubbleSim,
        water: &WaterFrame<'_>,
        dt: f32,
    ) -> Result<StepStats, StepError> {
        let partials = &mut self.partials;
        let skipped = &mut self.skipped;
        let parts = &mut self.parts;
        let done = &mut self.done;
        let pool = &self.pool;
        sim.step_with(water, dt, |grid, w| {
            let n = w.len();
            let workers = partials.len().min(n / MIN_CHUNK).max(1);
            if workers == 1 {
                if let Some(skipped) = grid.try_classify_dense(w.positions(), w.velocities()) {
                    return skipped;
                }
                // The dense pass failed (the grid is empty): hash path.
                let skipped = grid.accumulate(w.positions(), w.velocities());
                grid.finish();
                return skipped;
            }
            let chunk = n.div_ceil(workers);
            let (p, v) = (w.positions(), w.velocities());
            // A compact scene: each worker bins its chunk into a dense index
            // over one box, and the parts are added slot by slot (integer
            // sums: the same bits as one thread). The last frame's box first,
            // then, if a particle fell outside it, the particles' own box.
            // (Parallel iterators split by `join`, which, unlike spawned
            // tasks, allocates nothing.)
            // The step's own grid bins the first chunk, so it keeps its
            // buffers.
            let mut dense = |b: DenseBox, grid: &mut Grid, partials: &mut [Grid]| -> bool {
                pool.install(|| {
                    rayon::iter::once(grid)
                        .chain(partials[..workers - 1].par_iter_mut())
                        .zip(parts[..workers].par_iter_mut())
                        .enumerate()
                        .for_each(|(k, (part, out))| {
                            let range = k * chunk..((k + 1) * chunk).min(n);
                            *out = part.bin_dense_part(b, n, &p[range.clone()], &v[range]);
                        });
                });
                parts[..workers].iter().all(Option::is_some)
            };
            let binned = match grid.dense_box_guess() {
                Some(b) if dense(b, grid, partials) => true,
                _ => match grid.dense_box_of(p, v) {
                    Some(b) => dense(b, grid, partials),
                    None => false,
                },
            };
            if binned {
                done.clear();
                done.extend(parts[..workers].iter().flatten().copied());
                if let Some(skipped) = grid.conclude_dense_parts(&partials[..workers - 1], done) {
                    return skipped;
                }
            }
            // A sparse scene: partial hash grids on the workers.
            pool.install(|| {
                partials[..workers]
                    .par_iter_mut()
                    .zip(skipped[..workers].par_iter_mut())
                    .enumerate()
                    .for_each(|(k, (part, out))| {
                        let range = k * chunk..((k + 1) * chunk).min(n);
                        part.clear();
                        *out = part.accumulate(&p[range.clone()], &v[range]);
                    });
            });
            grid.clear();
            for part in &partials[..workers] {
                grid.merge(part);
            }
            grid.finish();
            skipped[..workers]
                .iter()
                .fold(Skipped::default(), |a, s| Skipped {
                    non_finite: a.non_finite + s.non_finite,
                    out_of_range: a.out_of_range + s.out_of_range,
                })
        })
    }
}
