//! One frame of a run on the stepping thread: velocities derived when
//! asked, the step, the totals, the checkpoint bytes, and the job for the
//! writer.

use super::notes::say;
use std::sync::mpsc::{Receiver, SyncSender};
use std::time::Instant;

use aerate_core::{BubbleSim, StepStats, WaterFrame};

use super::checkpoint::encode_run;
use super::plan::Plan;
use super::writer::{Job, Spent};
use super::{RunError, Totals};
use crate::io::PointCloud;
use crate::parallel::ParallelClassifier;
use crate::stats::stats_row_into;
use crate::water::{Water, bubble_cloud_into, derive_velocity};

/// Steps the frames of a plan in order.
pub(super) struct Stepper<'a> {
    pub(super) plan: &'a Plan,
    pub(super) sim: BubbleSim,
    pub(super) classifier: ParallelClassifier,
    pub(super) totals: Totals,
    /// The last frame stepped (its number), for `dt`.
    pub(super) prev_frame: Option<i64>,
    pub(super) jobs: SyncSender<Job>,
    /// The jobs' buffers, back from the writer and the committer.
    pub(super) spent: Receiver<Spent>,
    /// Buffers back and not used yet: clouds, and checkpoint bytes with a
    /// stats row.
    pub(super) clouds: Vec<PointCloud>,
    pub(super) checkpoints: Vec<(Vec<u8>, String)>,
    /// Clouds and checkpoint buffers made so far (at most [`JOB_BUFFERS`]).
    pub(super) made: (usize, usize),
    pub(super) bar: indicatif::ProgressBar,
    /// The frame where bubbles were born in the largest share of the water
    /// voxels, and that share (for the warning that the cell is too small).
    pub(super) most_births: Option<(i64, f64)>,
    /// The file hash of every frame stepped so far, in order (saved in the
    /// checkpoint, so `--resume` can tell when an input changed).
    pub(super) inputs: Vec<u64>,
    /// Whether to say, once, that `--derive-velocity` found velocities in a
    /// file and kept them (false after saying it, or with `--quiet`).
    pub(super) note_kept_velocity: bool,
    /// Told after each frame; false stops the run.
    pub(super) progress: Option<super::Progress>,
    /// What the bubble cap dropped (for the warning that it bit).
    pub(super) budget: Budget,
}

/// What `max_bubbles` cost this invocation: the frames where it cut births
/// short, the first of them, the sites and jets cut short, the air not born
/// (`StepStats::air_capped`: the cap's, and a pocket's air too little for
/// one more bubble) and all the air born (m^3).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Budget {
    pub frames: u64,
    pub first: Option<i64>,
    pub cut: u64,
    pub air_dropped: f64,
    pub air_born: f64,
}

impl Budget {
    /// Adds frame `frame`'s step.
    fn add(&mut self, frame: i64, s: &StepStats) {
        self.air_born += s.air_subgrid + s.air_pockets;
        self.air_dropped += s.air_capped;
        if s.emission_capped > 0 {
            self.frames += 1;
            self.first.get_or_insert(frame);
            self.cut += s.emission_capped;
        }
    }
}

/// Sets of job buffers (a cloud, the checkpoint's bytes and a stats row)
/// at most: more frames than this in the writer's hands and the stepping
/// thread waits for one to come back. So a run makes this many and no more,
/// however the threads' timing falls.
pub(super) const JOB_BUFFERS: usize = 8;

impl Stepper<'_> {
    /// Buffers for the next job: ones given back, new ones while fewer than
    /// [`JOB_BUFFERS`] exist, else the next one the writer gives back.
    fn job_buffers(&mut self) -> Result<(PointCloud, Vec<u8>, String), RunError> {
        loop {
            while let Ok(back) = self.spent.try_recv() {
                self.clouds.extend(back.cloud);
                self.checkpoints.extend(back.checkpoint);
            }
            if self.clouds.is_empty() && self.made.0 < JOB_BUFFERS {
                self.made.0 += 1;
                self.clouds.push(PointCloud::default());
            }
            if self.checkpoints.is_empty() && self.made.1 < JOB_BUFFERS {
                self.made.1 += 1;
                self.checkpoints.push(Default::default());
            }
            if !self.clouds.is_empty()
                && !self.checkpoints.is_empty()
                && let (Some(cloud), Some((bytes, row))) =
                    (self.clouds.pop(), self.checkpoints.pop())
            {
                return Ok((cloud, bytes, row));
            }
            // All in the writer's hands: wait for one (the writer gone, its
            // error is the run's).
            let back = self.spent.recv().map_err(|_| RunError::WriterStopped)?;
            self.clouds.extend(back.cloud);
            self.checkpoints.extend(back.checkpoint);
        }
    }

    /// Steps frame `i` of the plan; `before` and `after` are its
    /// neighbours, for velocities to derive.
    pub(super) fn step(
        &mut self,
        i: usize,
        hash: u64,
        water: &mut Water,
        before: Option<&Water>,
        after: Option<&Water>,
    ) -> Result<(), RunError> {
        // A stop between frames: every frame stepped so far goes to the
        // writer, which writes it whole.
        if super::stop_flag().load(std::sync::atomic::Ordering::Relaxed) {
            return Err(RunError::Interrupted {
                last: self.prev_frame,
            });
        }
        let plan = self.plan;
        let f = &plan.frames[i];
        self.ensure_velocity(i, water, before, after)?;
        let dt = self
            .prev_frame
            .map_or(1.0 / plan.fps, |p| (f.frame - p) as f32 / plan.fps);
        let frame = WaterFrame::try_new(&water.positions, &water.velocities).map_err(|source| {
            RunError::Frame {
                frame: f.frame,
                source,
            }
        })?;
        let clock = Instant::now();
        let s = self
            .classifier
            .step(&mut self.sim, &frame, dt)
            .map_err(|source| RunError::Step {
                frame: f.frame,
                source,
            })?;
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        self.prev_frame = Some(f.frame);
        self.totals += &s;
        self.inputs.push(hash);
        self.note_births(f.frame, &s);
        self.budget.add(f.frame, &s);
        self.send(i, &s, ms)?;
        self.report(i, &s)
    }

    /// Gives frame `i` velocities when it has none: derived from its
    /// neighbours with `--derive-velocity`, else an error.
    fn ensure_velocity(
        &mut self,
        i: usize,
        water: &mut Water,
        before: Option<&Water>,
        after: Option<&Water>,
    ) -> Result<(), RunError> {
        let plan = self.plan;
        let f = &plan.frames[i];
        let t = |k: usize| plan.frames[k].frame as f32 / plan.fps;
        if plan.derive && self.note_kept_velocity && water.velocities.len() == water.positions.len()
        {
            self.note_kept_velocity = false;
            self.bar.suspend(|| {
                say!(
                    "note: frame {} has velocities: --derive-velocity keeps them, and derives only for frames without",
                    f.frame
                );
            });
        }
        if water.velocities.len() == water.positions.len() {
            return Ok(());
        }
        if !plan.derive {
            return Err(RunError::NoVelocity {
                frame: f.frame,
                path: f.path.clone(),
            });
        }
        let prev = before.map(|w| (w, t(i - 1) - t(i)));
        let next = after.map(|w| (w, t(i + 1) - t(i)));
        if prev.is_none() && next.is_none() {
            return Err(RunError::NoNeighbour { frame: f.frame });
        }
        derive_velocity(water, prev, next).map_err(|source| RunError::Derive {
            frame: f.frame,
            source,
        })?;
        Ok(())
    }

    /// Keeps the frame whose births took the largest share of the water's
    /// voxels (for the warning of a cell too small).
    fn note_births(&mut self, frame: i64, s: &StepStats) {
        if s.water_cells == 0 {
            return;
        }
        // Voxels that emitted: trapped air's sites, or the paper's one
        // bubble a voxel (sub-grid entrainment's many a voxel are not
        // a sign of a small cell).
        let born = if s.trapped_cells > 0 {
            s.trapped_cells
        } else {
            s.emitted - s.entrained
        };
        let share = born as f64 / s.water_cells as f64;
        if self.most_births.is_none_or(|(_, m)| share > m) {
            self.most_births = Some((frame, share));
        }
    }

    /// Hands frame `i`'s bubbles, checkpoint and stats row to the writer.
    fn send(&mut self, i: usize, s: &StepStats, ms: f64) -> Result<(), RunError> {
        let plan = self.plan;
        let f = &plan.frames[i];
        let (mut cloud, mut checkpoint, mut stats_row) = self.job_buffers()?;
        let sim = &self.sim;
        bubble_cloud_into(sim.bubbles(), plan.format, plan.scale, &mut cloud);
        encode_run(
            &mut checkpoint,
            plan.fingerprint,
            f.frame,
            sim,
            &self.totals,
            &self.inputs,
        );
        if plan.stats.is_some() {
            let time = f.frame as f32 / plan.fps;
            stats_row_into(&mut stats_row, f.frame, time, s, ms);
        } else {
            stats_row.clear();
        }
        let job = Job {
            frame: f.frame,
            path: plan.out.path(f.frame),
            cloud,
            checkpoint,
            stats_row,
        };
        self.jobs.send(job).map_err(|_| RunError::WriterStopped)
    }

    /// The progress bar and the caller's progress callback after frame `i`;
    /// a callback that returns false stops the run.
    fn report(&self, i: usize, s: &StepStats) -> Result<(), RunError> {
        let plan = self.plan;
        let f = &plan.frames[i];
        if !self.bar.is_hidden() {
            self.bar
                .set_message(format!("{} ({} bubbles)", f.frame, s.alive));
        }
        self.bar.inc(1);
        if let Some(p) = &self.progress {
            let tick = super::Tick {
                frame: f.frame,
                done: i + 1,
                total: plan.frames.len(),
                alive: s.alive,
                emitted: s.emitted,
            };
            if !(p.0)(&tick) {
                return Err(RunError::Interrupted {
                    last: Some(f.frame),
                });
            }
        }
        Ok(())
    }
}
