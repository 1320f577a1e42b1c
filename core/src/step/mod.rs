//! [`BubbleSim`]: one frame of the method, stage by stage.

mod errors;
mod frame;
mod parts;
mod sort;
#[cfg(feature = "bench-stages")]
mod stages;
mod stats;
#[cfg(test)]
mod tests;

pub use errors::{RestoreError, StepError};
pub use frame::{FrameError, WaterFrame};
pub(crate) use parts::BubbleChunk;
use parts::{Borrowed, RunAll};
use sort::SortScratch;
pub use stats::{StatValue, StepStats};

use crate::merge::{MergeScratch, merge};
use crate::rise::RiseTable;
use crate::separate::{Parting, SeparateScratch, Separation, separate};
use alloc::vec::Vec;

use crate::air::Air;
use crate::bubbles::{Bubble, Bubbles};
use crate::cull::Fate;
use crate::emit::{EmitCounts, emit, emit_trapped, find_sites};
use crate::entrain::{Entrain, EntrainCounts};
use crate::grid::{CellKey, Grid, PartJob, Split, classify_in_parts};
use crate::neighbourhood::Neighbourhood;
use crate::params::{DT_MAX, Emission, Entrainment, Motion, ParamError, Params};
use crate::wet::WetIndex;

/// The bubble engine: parameters, the sparse grid, the bubbles, and scratch
/// space reused from frame to frame.
#[derive(Clone, Debug)]
pub struct BubbleSim {
    params: Params,
    grid: Grid,
    /// The other grids of a step in parts (one per extra worker), kept so
    /// that splitting allocates nothing after warm-up.
    workers: Vec<Grid>,
    nb: Neighbourhood,
    bubbles: Bubbles,
    sites: Vec<CellKey>,
    frame: u64,
    next_id: u64,
    rise: RiseTable,
    merge: MergeScratch,
    separate: SeparateScratch,
    sort: SortScratch,
    /// Each bubble's fate, for a cull worked out in parts (1 B a bubble).
    fates: Vec<Fate>,
    /// The trapped-air state ([`Emission::Trapped`]): this frame's and the
    /// previous frame's.
    air: Air,
    /// The sub-grid source's jets and scratch ([`Entrainment::Plunging`]).
    entrain: Entrain,
    /// The particles the cull's test of being in water reads.
    wet: WetIndex,
}

impl BubbleSim {
    /// A simulation with no bubbles yet.
    ///
    /// # Errors
    /// When `params` fails [`Params::validate`].
    pub fn new(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        let params_purity = params.purity;
        Ok(Self {
            grid: Grid::new(&params),
            air: Air::new(&params),
            workers: Vec::new(),
            nb: Neighbourhood::new(&params),
            params,
            bubbles: Bubbles::new(),
            sites: Vec::new(),
            frame: 0,
            next_id: 0,
            rise: RiseTable::new(params_purity),
            merge: MergeScratch::default(),
            separate: SeparateScratch::default(),
            sort: SortScratch::default(),
            fates: Vec::new(),
            entrain: Entrain::default(),
            wet: WetIndex::default(),
        })
    }

    /// Runs one frame. `water` is the liquid at this frame's time; `dt` (s)
    /// is the time since the previous frame. In order:
    ///
    /// 1. classify: bin the water into voxels;
    /// 2. advance: move the bubbles by their velocities over `dt`, kept in the
    ///    container, so they reach this frame's time;
    /// 3. merge overlapping bubbles (`Params::merge`); cull: remove bubbles
    ///    out of bounds, isolated, escaped, or bursting at the surface;
    /// 4. emit: spawn bubbles in trapped air (or, the paper's rule, in empty
    ///    voxels under water), and with `Params::entrainment` the air that
    ///    plunging water entrains below the grid;
    /// 5. velocities: give every bubble the water's velocity plus buoyancy,
    ///    looking one step of `dt` ahead so the next move stays in the
    ///    container; with `Params::separate`, the next moves are then changed
    ///    so that they end with the bubbles apart.
    ///
    /// After a step, the bubbles are at this frame's time and consistent with
    /// this frame's water: none outside the container, none isolated.
    ///
    /// # Errors
    /// [`StepError::InvalidDt`] when `dt` is negative, NaN or above 1e6 s;
    /// nothing is changed then.
    pub fn step(&mut self, water: &WaterFrame<'_>, dt: f32) -> Result<StepStats, StepError> {
        self.step_with(water, dt, Split::new(1), &mut |_| {})
    }

    /// [`BubbleSim::step`] with the work split into jobs that the caller
    /// runs on its own threads: the engine is `no_std` and owns no threads,
    /// so it hands `run_all` a slice of [`PartJob`]s, and `run_all` must
    /// run every job once ([`PartJob::run`]), on any threads, and return
    /// when all are done. The binning is split by particles: job 0 bins
    /// into the step's own grid, so running it on the calling thread keeps
    /// that grid in this core's cache for the stages after; it comes up to
    /// twice a frame (a second time when the water left last frame's box).
    /// Then the per-bubble stages (advancing, the cull's fates, the
    /// velocities), each split by bubbles from [`Split::bubble_min_chunk`]
    /// a job. A stage too small to split runs on the calling thread
    /// without a call. The result is bit-identical to [`BubbleSim::step`],
    /// whatever the split and the threads.
    ///
    /// ```
    /// use aerate_core::{BubbleSim, Params, Split, Vec3, WaterFrame};
    /// let mut sim = BubbleSim::new(Params::from_spacing(0.05)?)?;
    /// let p: Vec<Vec3> = (0..5000).map(|i| Vec3::new(i as f32 * 0.01, 0.0, 0.0)).collect();
    /// let v = vec![Vec3::ZERO; p.len()];
    /// let split = Split { dense_min_chunk: 1000, ..Split::new(4) };
    /// // One thread here; a rayon scope or std::thread::scope would spread them.
    /// let stats = sim.step_in_parts(&WaterFrame::try_new(&p, &v)?, 0.04, split, |jobs| {
    ///     jobs.iter_mut().for_each(|job| job.run())
    /// })?;
    /// assert_eq!(stats.water_particles, 5000);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// As [`BubbleSim::step`]; no job is run then.
    pub fn step_in_parts<F>(
        &mut self,
        water: &WaterFrame<'_>,
        dt: f32,
        split: Split,
        mut run_all: F,
    ) -> Result<StepStats, StepError>
    where
        F: FnMut(&mut [PartJob<'_>]),
    {
        let split = Split::new(split.workers).with_chunks(split);
        while self.workers.len() + 1 < split.workers {
            self.workers.push(Grid::new(&self.params));
        }
        self.step_with(water, dt, split, &mut run_all)
    }

    /// [`BubbleSim::step`] with the work split as `split` says, the jobs run
    /// by `run_all` (with one worker, nothing is split and `run_all` is not
    /// called).
    ///
    /// # Errors
    /// As [`BubbleSim::step`]; nothing is run then.
    fn step_with(
        &mut self,
        water: &WaterFrame<'_>,
        dt: f32,
        split: Split,
        run_all: &mut RunAll<'_>,
    ) -> Result<StepStats, StepError> {
        if !(0.0..=DT_MAX).contains(&dt) {
            return Err(StepError::InvalidDt(dt));
        }
        let frame = self.frame;
        let skipped = if split.workers > 1 {
            let mut workers = core::mem::take(&mut self.workers);
            let positions = (water.positions(), water.velocities());
            let s = classify_in_parts(&mut self.grid, &mut workers, positions, split, run_all);
            self.workers = workers;
            s
        } else {
            self.grid.classify(water.positions(), water.velocities())
        };
        // Stage 1b (trapped air) runs in the advance stage: beside its chunks
        // on several workers (and then, the air's job the longer, the sort
        // beside it too), before them on one.
        if !self.advance_stage(dt, split, run_all, true) {
            self.sort_stage();
        }
        let merged = self.merge_stage();
        self.wet.build(
            &self.grid,
            &self.params,
            self.bubbles.positions(),
            self.bubbles.radii(),
            water.positions(),
        );
        let culled = self.cull_stage(dt, split, run_all);
        let (mut emitted, entrained) = self.emit_stage(dt);
        emitted.emitted += entrained.emitted;
        emitted.capped += entrained.capped;
        self.velocities_stage(dt, split, run_all);
        let _ = self.separate_stage(dt, emitted.emitted as usize);
        let merged = merged + self.separate.joined();
        self.frame += 1;
        Ok(StepStats {
            frame,
            emitted: emitted.emitted,
            emission_capped: emitted.capped,
            jets: entrained.jets,
            entrained: entrained.emitted,
            culled_out_of_bounds: culled.out_of_bounds,
            culled_isolated: culled.isolated,
            burst: culled.burst,
            foamed: culled.foamed,
            foam_expired: culled.expired,
            merged,
            alive: self.bubbles.len() as u64,
            water_particles: water.len() as u64,
            water_cells: self.grid.water_cell_count() as u64,
            enclosed_cells: self.air.enclosed_count(),
            trapped_cells: self.trapped() as u64,
            air_skipped: self.trapped_air() && self.air.skipped(),
            air_subgrid: entrained.air,
            air_pockets: emitted.air,
            air_alive: self
                .bubbles
                .radii()
                .iter()
                .map(|&r| crate::math::ball_volume(r))
                .sum(),
            air_released: culled.air_released,
            air_escaped: culled.air_escaped,
            air_capped: emitted.air_capped + entrained.air_capped,
            skipped_non_finite: skipped.non_finite,
            skipped_out_of_range: skipped.out_of_range,
        })
    }

    /// Allows or forbids the grid's dense index (it is allowed by default;
    /// takes effect at the next step). Results are bit-identical either
    /// way: this exists to compare the two paths in tests and benchmarks.
    pub fn set_dense_index(&mut self, allowed: bool) {
        self.grid.set_dense_allowed(allowed);
        for w in &mut self.workers {
            w.set_dense_allowed(allowed);
        }
    }
    /// Merges overlapping bubbles, if `Params::merge`; returns the merges.
    fn merge_stage(&mut self) -> u64 {
        if !self.params.merge {
            return 0;
        }
        let contact = self
            .grid
            .container()
            .filter(|_| self.params.contact)
            .map(|c| (c, self.params.flat_axis()));
        let limit = self.params.separate.then_some(self.params.radius_max);
        merge(
            &mut self.bubbles,
            self.grid.mapping(),
            contact,
            (self.params.flat_axis(), limit),
            &mut self.merge,
        )
    }

    /// Pushes the bubbles' next positions apart through their velocities,
    /// if `Params::separate` (after this step's merges, if `Params::merge`);
    /// returns the rounds run.
    fn separate_stage(&mut self, dt: f32, fresh: usize) -> u32 {
        if !self.params.separate {
            return 0;
        }
        let contact = self.grid.container().filter(|_| self.params.contact);
        let parting = match self.params.motion {
            Motion::Physical => Parting::Physical(&self.rise),
            Motion::Paper => Parting::Paper(self.params.buoyancy),
        };
        let sep = Separation {
            mapping: self.grid.mapping(),
            contact,
            flat: self.params.flat_axis(),
            up: self.params.up.index(),
            dt,
            parting,
            radius_max: self.params.radius_max,
            fresh,
        };
        separate(
            &mut self.bubbles,
            &sep,
            &mut self.separate,
            self.sort.dest_mut(),
        )
    }

    /// True with [`Emission::Trapped`].
    fn trapped_air(&self) -> bool {
        self.params.emission == Emission::Trapped
    }

    /// Voxels whose air was trapped at this frame.
    fn trapped(&self) -> usize {
        if self.trapped_air() {
            self.air.sites().len()
        } else {
            0
        }
    }

    /// With [`Emission::Trapped`]: this frame's open, enclosed and newly
    /// trapped air.
    fn air_stage(&mut self) {
        if self.trapped_air() {
            self.air.classify(&self.grid);
        }
    }

    /// Records bubble occupancy, finds the sites and emits; then, with
    /// [`Entrainment::Plunging`], the sub-grid source's air of the step's
    /// `dt`, less the pocket air just born in its plumes.
    fn emit_stage(&mut self, dt: f32) -> (EmitCounts, EntrainCounts) {
        if !self.trapped_air() {
            self.grid.set_bubbles(self.bubbles.positions());
            find_sites(&self.grid, &self.nb, &self.params, &mut self.sites);
        }
        let before = self.bubbles.len();
        let counts = {
            // Emission reads no time step.
            let Borrowed {
                ctx,
                bubbles,
                next_id,
                sites,
                ..
            } = self.borrowed(0.0);
            match ctx.air {
                Some(air) => emit_trapped(bubbles, &ctx, next_id, air),
                None => emit(bubbles, &ctx, next_id, sites),
            }
        };
        if self.params.entrainment == Entrainment::Off {
            return (counts, EntrainCounts::default());
        }
        self.entrain.find(&self.grid, &self.params);
        let b = &self.bubbles;
        self.entrain.take_pockets(
            &self.grid,
            &self.params,
            &b.positions()[before..],
            &b.radii()[before..],
        );
        let entrain = core::mem::take(&mut self.entrain);
        let Borrowed {
            ctx,
            bubbles,
            next_id,
            ..
        } = self.borrowed(dt);
        let entrained = entrain.emit(bubbles, &ctx, next_id);
        self.entrain = entrain;
        (counts, entrained)
    }

    /// True when voxel `key` held enclosed air at the last step: with
    /// [`Emission::Trapped`], a voxel that no particle's sphere covers and
    /// that no path through the faces of such voxels joins to the open air
    /// (see [`StepStats::enclosed_cells`]). Always false with the paper's
    /// emission, and when the step skipped the test
    /// ([`StepStats::air_skipped`]). For debugging views and the tests'
    /// reference.
    #[must_use]
    pub fn is_enclosed_air(&self, key: CellKey) -> bool {
        self.trapped_air() && self.air.is_enclosed(key)
    }

    /// The jets the sub-grid source found at the last step
    /// ([`Entrainment::Plunging`]; empty otherwise): each one's flux,
    /// speed, size, fall, plume depth and air.
    #[must_use]
    pub fn jets(&self) -> &[crate::entrain::Jet] {
        if self.params.entrainment == Entrainment::Off {
            &[]
        } else {
            self.entrain.jets()
        }
    }

    /// The bubbles, in store order.
    #[must_use]
    pub fn bubbles(&self) -> &Bubbles {
        &self.bubbles
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// True when the last step's water was binned into the dense index (a
    /// compact scene) rather than the hash map (a sparse one). Results are
    /// the same bits either way; this is for tests and benchmarks.
    #[must_use]
    pub fn uses_dense_index(&self) -> bool {
        self.grid.is_dense()
    }

    /// Number of the next frame to be stepped (also the number of steps run).
    #[must_use]
    pub fn frame(&self) -> u64 {
        self.frame
    }

    /// The id the next emitted bubble will get.
    #[must_use]
    pub fn next_id(&self) -> u64 {
        self.next_id
    }

    /// Starts over at frame 0 with no bubbles and the same parameters,
    /// keeping all buffers (a rerun after warm-up allocates nothing).
    pub fn reset(&mut self) {
        self.bubbles.clear();
        self.grid.clear();
        self.sites.clear();
        self.air.clear();
        self.frame = 0;
        self.next_id = 0;
    }

    /// Shows the engine the water of the frame before the next one to be
    /// stepped, without stepping: what [`Emission::Trapped`] compares the
    /// next frame's enclosed air with. A run resumed after frame `n` calls
    /// this with frame `n`'s water, after [`BubbleSim::restore`], and then
    /// steps on exactly as the uninterrupted run did. The bubbles and the
    /// frame number are unchanged.
    pub fn prime(&mut self, water: &WaterFrame<'_>) {
        let _ = self.grid.classify(water.positions(), water.velocities());
        self.air_stage();
    }

    /// Replaces the state with a saved one (for resuming a run): the frame
    /// number, the next id and the bubbles. Ids must be below `next_id` and
    /// all bubble fields finite.
    ///
    /// # Errors
    /// [`RestoreError`] naming the first bad bubble; nothing is changed then.
    pub fn restore(
        &mut self,
        frame: u64,
        next_id: u64,
        bubbles: impl IntoIterator<Item = Bubble>,
    ) -> Result<(), RestoreError> {
        let bubbles = bubbles.into_iter();
        // Room for what the iterator says it holds, and no more.
        let mut store = Bubbles::with_capacity(bubbles.size_hint().0);
        for (index, b) in bubbles.enumerate() {
            let finite = b.position.is_finite()
                && b.velocity.is_finite()
                && b.radius.is_finite()
                && b.age.is_finite();
            if !finite {
                return Err(RestoreError::NonFinite { index });
            }
            if b.id >= next_id {
                return Err(RestoreError::IdNotBelowNext { index, id: b.id });
            }
            store.push(b);
        }
        self.bubbles = store;
        self.frame = frame;
        self.next_id = next_id;
        Ok(())
    }
}
