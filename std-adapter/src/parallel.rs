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
    dense_min_chunk: usize,
}

/// Below this many particles per worker, one thread bins a sparse scene.
const MIN_CHUNK: usize = 4096;

/// Below this many particles per worker, one thread bins a compact scene:
/// the dense binning is fast enough that smaller chunks lose more to waking
/// the workers and adding their parts than they gain (sph-a's 18k-particle
/// frames ran slower on 2 workers than on one).
pub const DENSE_MIN_CHUNK: usize = 65_536;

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
            dense_min_chunk: DENSE_MIN_CHUNK,
            pool,
        })
    }

    /// Sets the fewest particles per worker for binning a compact scene on
    /// several workers (default [`DENSE_MIN_CHUNK`]); the result is the same
    /// either way.
    #[must_use]
    pub fn with_dense_min_chunk(mut self, particles: usize) -> Self {
        self.dense_min_chunk = particles.max(1);
        self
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
        let dense_min_chunk = self.dense_min_chunk;
        sim.step_with(water, dt, |grid, w| {
            let n = w.len();
            let (p, v) = (w.positions(), w.velocities());
            let workers = partials.len().min(n / dense_min_chunk).max(1);
            if workers == 1 {
                if let Some(skipped) = grid.try_classify_dense(p, v) {
                    return skipped;
                }
            } else if let Some(skipped) = Self::dense_on_workers(
                grid,
                (p, v),
                workers,
                (pool, &mut partials[..], &mut parts[..], done),
            ) {
                return skipped;
            }
            // A sparse scene (the grid is empty): partial hash grids on the
            // workers, or one thread for a small frame.
            let workers = partials.len().min(n / MIN_CHUNK).max(1);
            if workers == 1 {
                let skipped = grid.accumulate(p, v);
                grid.finish();
                return skipped;
            }
            let chunk = n.div_ceil(workers);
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

    /// A compact scene on `workers` workers: each bins its chunk into a dense
    /// index over one box, and the parts are added slot by slot (integer
    /// sums: the same bits as one thread). The last frame's box first, then,
    /// if a particle fell outside it, the particles' own box. The step's own
    /// grid bins the first chunk, so it keeps its buffers. `None` (the grid
    /// empty) when the scene is sparse.
    fn dense_on_workers(
        grid: &mut Grid,
        (p, v): (&[aerate_core::Vec3], &[aerate_core::Vec3]),
        workers: usize,
        (pool, partials, parts, done): (
            &rayon::ThreadPool,
            &mut [Grid],
            &mut [Option<DensePart>],
            &mut Vec<DensePart>,
        ),
    ) -> Option<Skipped> {
        let n = p.len();
        let chunk = n.div_ceil(workers);
        // The calling thread bins the first chunk into the step's grid
        // itself, so that grid's memory stays in this core's cache for the
        // stages after; the pool's threads take the others.
        let mut bin = |b: DenseBox, grid: &mut Grid| -> bool {
            let (first, others) = parts[..workers]
                .split_first_mut()
                .expect("2 workers or more");
            pool.in_place_scope(|s| {
                for (k, (part, out)) in partials[..workers - 1].iter_mut().zip(others).enumerate() {
                    let range = (k + 1) * chunk..((k + 2) * chunk).min(n);
                    s.spawn(move |_| {
                        *out = part.bin_dense_part(b, n, &p[range.clone()], &v[range]);
                    });
                }
                *first = grid.bin_dense_part(b, n, &p[..chunk.min(n)], &v[..chunk.min(n)]);
            });
            parts[..workers].iter().all(Option::is_some)
        };
        let binned = match grid.dense_box_guess() {
            Some(b) if bin(b, grid) => true,
            _ => match grid.dense_box_of(p, v) {
                Some(b) => bin(b, grid),
                None => false,
            },
        };
        if !binned {
            grid.clear();
            return None;
        }
        done.clear();
        done.extend(parts[..workers].iter().flatten().copied());
        grid.conclude_dense_parts(&partials[..workers - 1], done)
    }
}
