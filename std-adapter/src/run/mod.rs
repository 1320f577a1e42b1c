//! `aerate run`: bubbles for a whole cached sequence.
//!
//! The plan (`plan.rs`) decides everything before the first step. Then a
//! pipeline of threads: two readers take turns at the frames, the calling
//! thread steps the engine, a writer encodes and writes each frame under a
//! temporary name, and a committer makes them durable, renames them in
//! order and saves a checkpoint for the last of each batch, so a killed
//! run continues with `--resume` and writes the same bytes as an
//! uninterrupted one.

use std::path::PathBuf;
use std::sync::mpsc::sync_channel;
use std::thread;
use std::time::Instant;

use aerate_core::{BubbleSim, WaterFrame};

mod checkpoint;
mod error;
pub mod notes;
mod params;
mod plan;
mod readers;
mod report;
mod sample;
#[cfg(feature = "cli")]
pub(crate) use sample::detect_gravity;
mod stage;
#[cfg(feature = "cli")]
pub(crate) use stage::output_patterns;
mod stepper;
mod writer;

pub use error::RunError;
pub use params::{settings_of, to_params};
pub use report::Totals;

pub(crate) use readers::READERS;

use plan::{Plan, plan};
use readers::{Readers, with_neighbours};
use stepper::Stepper;
use writer::{Job, SPENT_KEPT, Spent, writer};

use crate::io;
use crate::parallel::ParallelClassifier;
use crate::sequence::FrameFile;
use crate::settings::Settings;
use crate::stats::open_stats;
use crate::water::{Water, water_and_rest};

/// Options of `aerate run` beyond the settings.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct RunArgs {
    /// Every setting (also accepted in the config file).
    #[cfg_attr(feature = "cli", command(flatten))]
    pub settings: Settings,
    /// A TOML file with any of the settings (`aerate config` prints one);
    /// flags override it.
    #[cfg_attr(feature = "cli", arg(long, help_heading = "Run"))]
    pub config: Option<PathBuf>,
    /// Continue a run that was stopped, from its checkpoint next to the outputs.
    #[cfg_attr(feature = "cli", arg(long, help_heading = "Run"))]
    pub resume: bool,
    /// Remove every file of the output pattern (and its checkpoint) before
    /// the run. Without it, a run refuses an output pattern that holds
    /// frames it would not write, an earlier run's.
    #[cfg_attr(feature = "cli", arg(long, help_heading = "Run"))]
    pub overwrite: bool,
    /// No progress bar and no report of the chosen settings.
    #[cfg_attr(feature = "cli", arg(short, long, help_heading = "Run"))]
    pub quiet: bool,
    /// Called after each frame (not a command-line option: for programs
    /// that run aerate, such as the Python module's `aerate.run`).
    #[cfg_attr(feature = "cli", arg(skip))]
    pub progress: Option<Progress>,
}

/// What [`Progress`] is told after each frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tick {
    /// The frame just stepped (its number in the sequence).
    pub frame: i64,
    /// Frames of the run done so far, this one included (with `--resume`,
    /// those of the run before too).
    pub done: usize,
    /// Frames of the whole run.
    pub total: usize,
    /// Bubbles alive after the frame.
    pub alive: u64,
    /// Bubbles born at the frame.
    pub emitted: u64,
}

/// A callback for each frame of a [`run`], on the thread that called it,
/// after the frame went to the writer. Returning false stops the run there,
/// as [`stop_flag`] does: [`run`] returns [`RunError::Interrupted`] with
/// every frame up to this one written, and `--resume` continues.
#[derive(Clone)]
pub struct Progress(pub std::sync::Arc<dyn Fn(&Tick) -> bool + Send + Sync>);

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Progress(..)")
    }
}

/// How a frame's file units become metres: `--scale`, and for a Mantaflow
/// cache (`.uni`, in domain units) its domain and time scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Units {
    pub(crate) scale: f32,
    pub(crate) uni: Option<io::uni::Domain>,
    /// `--usd-prim`, by its key ([`io::usda::prim_key`]).
    pub(crate) usd_prim: Option<u64>,
}

/// A frame's water, and the hash of its file's bytes (for `--resume`, which
/// refuses input frames that changed).
pub(crate) fn read_water(f: &FrameFile, units: Units) -> Result<(Water, u64), RunError> {
    read_water_with(f, units, &mut io::ReadBuffers::default())
}

/// [`read_water`] through `buffers`, which a reader keeps from one frame to
/// the next.
pub(crate) fn read_water_with(
    f: &FrameFile,
    units: Units,
    buffers: &mut io::ReadBuffers,
) -> Result<(Water, u64), RunError> {
    buffers.usd_prim = units.usd_prim;
    buffers.usd_time = f.usd_time();
    let (format, mut cloud, hash) =
        io::read_hashed_with(&f.path, buffers).map_err(|source| RunError::Read {
            frame: f.frame,
            source,
        })?;
    if format == io::Format::Uni {
        let Some(domain) = units.uni else {
            return Err(RunError::UniDomain { frame: f.frame });
        };
        io::uni::to_world(&mut cloud, &domain);
    }
    let (water, rest) = water_and_rest(cloud, units.scale, &mut buffers.spare);
    buffers.spare.give_cloud(rest);
    Ok((water, hash))
}

/// After a resume: shows the engine the water of the last frame done, which
/// trapped air compares the next frame with (see `BubbleSim::prime`), so
/// the resumed run goes on exactly as the uninterrupted one.
fn prime(plan: &Plan, sim: &mut BubbleSim, last: i64) -> Result<(), RunError> {
    if plan.params.emission != aerate_core::Emission::Trapped {
        return Ok(());
    }
    let Some(f) = plan.frames.iter().find(|f| f.frame == last) else {
        return Ok(());
    };
    let (mut water, _) = read_water(f, plan.units)?;
    if water.velocities.is_empty() {
        // The air test reads positions alone (derived velocities are finite
        // wherever positions are).
        water.velocities = vec![aerate_core::Vec3::ZERO; water.positions.len()];
    }
    let frame = WaterFrame::try_new(&water.positions, &water.velocities).map_err(|source| {
        RunError::Frame {
            frame: f.frame,
            source,
        }
    })?;
    sim.prime(&frame);
    Ok(())
}

/// The flag that stops a run between frames: raise it (from a signal
/// handler, another thread, a host application's cancel button) and
/// [`run`] returns [`RunError::Interrupted`] after the frame in progress,
/// with every frame before it written whole and the checkpoint saved, so
/// `--resume` continues. The command line raises it on SIGINT and SIGTERM.
/// It stays raised: a new run in the same process lowers it first.
pub fn stop_flag() -> &'static std::sync::Arc<std::sync::atomic::AtomicBool> {
    static FLAG: std::sync::OnceLock<std::sync::Arc<std::sync::atomic::AtomicBool>> =
        std::sync::OnceLock::new();
    FLAG.get_or_init(Default::default)
}

/// The engine's parameters as `aerate run` would choose them for these
/// settings: the spacing measured and the bounds sampled from the input's
/// frames, as a run does. No output is needed (nothing is written). For
/// programs that step the engine themselves (live mode) and want the run's
/// defaults: stepping the same frames with these gives the run's bubbles.
///
/// # Errors
/// As the planning of [`run`] (no input, unreadable frames, bad settings).
pub fn planned_params(settings: &Settings) -> Result<aerate_core::Params, RunError> {
    let mut s = settings.clone();
    if s.output.is_none() {
        // Only its pattern and extension are looked at.
        s.output = Some("aerate-planned-params/b_####.bgeo".to_owned());
    }
    Ok(plan(&s, true)?.params)
}

/// Runs `aerate run`; returns the totals.
///
/// # Errors
/// A [`RunError`] with the cause (file, frame) and a hint. Frames written
/// before the error are complete; `--resume` continues after them.
pub fn run(args: &RunArgs) -> Result<Totals, RunError> {
    stop_flag().store(false, std::sync::atomic::Ordering::Relaxed);
    let file = match &args.config {
        Some(p) => Settings::from_toml_file(p).map_err(RunError::Config)?,
        None => Settings::default(),
    };
    let settings = args.settings.clone().over(file);
    if args.overwrite && args.resume {
        return Err(RunError::OverwriteAndResume);
    }
    let mut plan = plan(&settings, args.quiet)?;
    plan.prepare_output_dir(args.overwrite)?;
    if !args.resume {
        plan.save_settings()?;
    }
    let mut sim = BubbleSim::new(plan.params.clone()).map_err(RunError::Params)?;
    let classifier = ParallelClassifier::new(plan.threads).map_err(|source| RunError::Threads {
        threads: plan.threads,
        source,
    })?;
    let (totals, last_done, inputs) = if args.resume {
        let (totals, last, inputs) = checkpoint::resume(&plan, &mut sim)?;
        prime(&plan, &mut sim, last)?;
        (totals, Some(last), inputs)
    } else {
        (Totals::default(), None, Vec::new())
    };
    let start = last_done.map_or(0, |l| {
        plan.frames
            .iter()
            .position(|f| f.frame > l)
            .unwrap_or(plan.frames.len())
    });
    if !args.quiet {
        report::chosen(&plan, start, classifier.threads());
    }
    let stats_file = plan
        .stats
        .as_deref()
        .map(|p| open_stats(p, last_done))
        .transpose()?;
    if start >= plan.frames.len() {
        if !args.quiet {
            eprintln!(
                "done: all {} frames were written already (the checkpoint covers frame {}); run without --resume to start over",
                plan.frames.len(),
                plan.frames[plan.frames.len() - 1].frame
            );
        }
        plan.join_one_file()?;
        return Ok(Totals {
            alive: sim.bubbles().len() as u64,
            ..totals
        });
    }

    // With derived velocities, from one frame earlier: the first one's
    // predecessor.
    let load_from = if plan.derive {
        start.saturating_sub(1)
    } else {
        start
    };
    let prefetched = std::mem::take(&mut plan.prefetched);
    let readers = Readers::start(&plan.frames, load_from, plan.units, prefetched)?;
    let (job_tx, job_rx) = sync_channel::<Job>(2);
    let (spent_tx, spent_rx) = sync_channel::<Spent>(SPENT_KEPT);
    let (format, checkpoint_path) = (plan.format, plan.checkpoint.clone());
    let stage = plan.stage();
    let writer = thread::Builder::new()
        .name("aerate-write".into())
        .spawn(move || {
            writer(
                (format, stage),
                checkpoint_path,
                stats_file,
                job_rx,
                spent_tx,
            )
        })
        .map_err(|source| RunError::Thread {
            what: "the writer thread",
            source,
        })?;
    let mut stepper = Stepper {
        plan: &plan,
        sim,
        classifier,
        totals,
        prev_frame: last_done,
        jobs: job_tx,
        spent: spent_rx,
        clouds: Vec::with_capacity(SPENT_KEPT),
        checkpoints: Vec::with_capacity(SPENT_KEPT),
        made: (0, 0),
        bar: progress_bar(args.quiet, plan.frames.len() - start),
        most_births: None,
        inputs,
        note_kept_velocity: !args.quiet,
        progress: args.progress.clone(),
        budget: stepper::Budget::default(),
    };
    let began = Instant::now();
    let result = with_neighbours(
        readers.frames(),
        plan.derive,
        start,
        |i, hash, w, b, a| stepper.step(i, hash, w, b, a),
        |i, w| readers.recycle(i, w),
    );
    // Closing the job channel lets the writer finish.
    let Stepper {
        totals,
        jobs,
        bar,
        most_births,
        budget,
        ..
    } = stepper;
    drop(jobs);
    readers.finish();
    let written = writer.join().unwrap_or(Err(RunError::Panicked {
        what: "the writer thread",
    }));
    bar.finish_and_clear();
    // The writer's own error is the cause; "the writer stopped" only tells
    // that the main loop saw it stop.
    match (result, written) {
        (Err(RunError::WriterStopped), Err(e)) | (Ok(()), Err(e)) | (Err(e), _) => return Err(e),
        (Ok(()), Ok(())) => {}
    }
    plan.join_one_file()?;
    if !args.quiet {
        report::summary(&totals, began.elapsed().as_secs_f64());
    }
    report::warnings(&plan, &totals, most_births);
    report::budget(&plan, &budget);
    Ok(totals)
}

fn progress_bar(quiet: bool, frames: usize) -> indicatif::ProgressBar {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(frames as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30} frame {msg} [{pos}/{len}] {per_sec} ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}
