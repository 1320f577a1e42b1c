//! Parallel binning of the water, bit-identical to one thread: each worker
//! accumulates a contiguous chunk of particles into its own grid (integer
//! sums), the grids are merged, and the means are computed once.

use aerate_core::{BubbleSim, Grid, Skipped, StepError, StepStats, WaterFrame};

/// A pool of workers and their scratch grids, kept between frames.
pub struct ParallelClassifier {
    pool: rayon::ThreadPool,
    partials: Vec<Grid>,
    skipped: Vec<Skipped>,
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
        let pool = &self.pool;
        sim.step_with(water, dt, |grid, w| {
            // A compact scene bins fastest through the dense index on one
            // thread (measured: 2 threads of partial hash grids were 20%
            // slower at 1M particles); sparse scenes bin on the workers.
            if let Some(skipped) = grid.try_classify_dense(w.positions(), w.velocities()) {
                return skipped;
            }
            let n = w.len();
            let workers = partials.len().min(n / MIN_CHUNK).max(1);
            if workers == 1 {
                // The dense pass just failed (the grid is empty): hash path.
                let skipped = grid.accumulate(w.positions(), w.velocities());
                grid.finish();
                return skipped;
            }
            let chunk = n.div_ceil(workers);
            let (p, v) = (w.positions(), w.velocities());
            pool.scope(|s| {
                for ((part, k), out) in partials.iter_mut().zip(0..workers).zip(skipped.iter_mut())
                {
                    let range = k * chunk..((k + 1) * chunk).min(n);
                    s.spawn(move |_| {
                        part.clear();
                        *out = part.accumulate(&p[range.clone()], &v[range]);
                    });
                }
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
