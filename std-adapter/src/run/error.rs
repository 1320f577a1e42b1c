//! Why a run stopped. Each kind carries what the user needs to see (the
//! frame, the file, the OS error) and has one hint, so the same failure
//! always reads the same way and a cause is never replaced by a vaguer one.

use std::borrow::Cow;
use std::fmt;
use std::path::PathBuf;

use aerate_core::{FrameError, ParamError, RestoreError, StepError};

use crate::io::{EncodeError, IoError};
use crate::sequence::{RangeError, SequenceError};
use crate::settings::SettingsError;
use crate::water::DeriveError;

/// Why a run stopped: [`Display`](fmt::Display) is the one-line cause,
/// naming the file and frame, and [`RunError::hint`] says what to do.
#[derive(Debug)]
#[non_exhaustive]
pub enum RunError {
    /// No `--input` (nor `input` in the config file).
    NoInput,
    /// No `--output` (nor `output` in the config file).
    NoOutput,
    /// The output pattern has no frame placeholder.
    NoPlaceholder {
        /// The output as given.
        output: String,
    },
    /// An output would replace an input frame.
    OutputIsInput {
        /// The frame.
        frame: i64,
        /// The input file it would replace.
        path: PathBuf,
    },
    /// The output pattern already holds frames this run would not write
    /// (an earlier run's, with other frames or settings): they would be
    /// mixed with this run's.
    StaleOutputs {
        /// The output pattern's first file of them.
        example: PathBuf,
        /// Their frame numbers, as ranges.
        frames: String,
        /// How many files the pattern holds in all.
        files: usize,
    },
    /// The output's files would be read as frames of the input sequence
    /// (a `{}` input pattern takes `####` names beside it).
    OutputJoinsInput {
        /// The first output file.
        output: PathBuf,
        /// The input pattern.
        input: String,
    },
    /// `--overwrite` and `--resume` together.
    OverwriteAndResume,
    /// The output's extension names no format.
    UnknownExtension {
        /// The output as given.
        output: String,
    },
    /// The cell is far under the particle spacing: nearly all the water
    /// would read as air.
    CellUnderSpacing {
        /// The cell size (file units).
        cell: f32,
        /// The measured particle spacing (file units).
        spacing: f32,
    },
    /// The output's extension is of a format aerate reads but does not
    /// write (Mantaflow `.uni`).
    ReadOnlyFormat {
        /// The output as given.
        output: String,
    },
    /// `--frames` does not parse.
    Frames(RangeError),
    /// The input sequence cannot be found or is empty.
    Sequence(SequenceError),
    /// `--fps` is not a positive number.
    Fps(f32),
    /// `--scale` is not a positive number.
    Scale(f32),
    /// A Mantaflow `.uni` frame, and no `--uni-domain` to place it.
    UniDomain {
        /// The frame.
        frame: i64,
    },
    /// No sampled frame has particles close enough to measure the spacing.
    NoSpacing {
        /// The first sampled frame's number.
        frame: i64,
        /// How many frames were sampled.
        frames: usize,
    },
    /// The measured spacing gives no valid parameters.
    Spacing(ParamError),
    /// A setting's value has the wrong form (the message names it).
    Setting(SettingsError),
    /// The parameters fail validation.
    Params(ParamError),
    /// The config file cannot be read or parsed.
    Config(SettingsError),
    /// The output directory cannot be created.
    OutputDir {
        /// The directory.
        dir: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The binning threads cannot be started.
    Threads {
        /// How many were asked for.
        threads: usize,
        /// Why not.
        source: rayon::ThreadPoolBuildError,
    },
    /// A pipeline thread cannot be started.
    Thread {
        /// Which (`"a reader thread"`, `"the writer thread"`...).
        what: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// A pipeline thread panicked (a bug).
    Panicked {
        /// Which thread.
        what: &'static str,
    },
    /// `--resume` without a checkpoint.
    NoCheckpoint {
        /// Where it was looked for.
        path: PathBuf,
    },
    /// The checkpoint does not decode.
    DamagedCheckpoint {
        /// The checkpoint file.
        path: PathBuf,
    },
    /// The checkpoint is of another format version (written by another
    /// version of aerate, whose engine state differs from this one's).
    CheckpointVersion {
        /// The checkpoint file.
        path: PathBuf,
        /// Its format version, as written (e.g. `v2`).
        found: String,
    },
    /// The settings or the frame list differ from the checkpoint's.
    Changed {
        /// The settings that differ from the saved ones, when they were
        /// saved beside the checkpoint and one does.
        what: Option<String>,
    },
    /// The checkpoint decodes, but holds a state no run of these settings
    /// saves.
    Inconsistent {
        /// The checkpoint file.
        path: PathBuf,
        /// The first thing wrong.
        why: String,
    },
    /// An input frame that the checkpoint covers is not the file it was.
    InputChanged {
        /// Its frame number.
        frame: i64,
        /// Its file.
        path: PathBuf,
    },
    /// The checkpoint's state was refused by the engine.
    Restore {
        /// The checkpoint file.
        path: PathBuf,
        /// What was wrong.
        source: RestoreError,
    },
    /// A frame cannot be read.
    Read {
        /// Its frame number.
        frame: i64,
        /// What the reader found.
        source: IoError,
    },
    /// A frame has no velocity and `--derive-velocity` is off.
    NoVelocity {
        /// Its frame number.
        frame: i64,
        /// Its file.
        path: PathBuf,
    },
    /// A velocity to derive, with no neighbouring frame.
    NoNeighbour {
        /// Its frame number.
        frame: i64,
    },
    /// Velocities cannot be derived (ids or counts differ).
    Derive {
        /// Its frame number.
        frame: i64,
        /// Why.
        source: DeriveError,
    },
    /// A frame's attributes disagree in length.
    Frame {
        /// Its frame number.
        frame: i64,
        /// The engine's complaint.
        source: FrameError,
    },
    /// The engine refused a step (a bad time step).
    Step {
        /// Its frame number.
        frame: i64,
        /// The engine's complaint.
        source: StepError,
    },
    /// The output format cannot hold the bubbles.
    Encode {
        /// Its frame number.
        frame: i64,
        /// The output file.
        path: PathBuf,
        /// Why.
        source: EncodeError,
    },
    /// An output cannot be written, flushed or renamed into place.
    Write {
        /// Its frame number.
        frame: i64,
        /// The file and the OS error.
        source: IoError,
    },
    /// The one-file USD stage (`-o bubbles.usda`) cannot be joined from its
    /// frames: every frame is written, and `--resume` joins them again.
    Assemble {
        /// The stage or the frame that failed, and why.
        source: IoError,
    },
    /// The checkpoint cannot be written.
    Checkpoint {
        /// The last frame it would cover.
        frame: i64,
        /// The file and the OS error.
        source: IoError,
    },
    /// The stats CSV cannot be written.
    Stats(IoError),
    /// The writer stopped before the run ended; its own error says why
    /// (a run reports that one instead, when it has it).
    WriterStopped,
    /// [`crate::run::stop_flag`] was raised (the command line raises it on
    /// SIGINT and SIGTERM): the run stopped between frames, after writing
    /// every frame it had stepped, and removed no frame half-written.
    Interrupted {
        /// The last frame written whole, if any.
        last: Option<i64>,
    },
}

/// The hint for a frame that cannot be read.
const HINT_READ: &str = "fix or replace that frame (or leave it out with --frames); frames before it are written and --resume continues from there";
const HINT_DISK: &str = "check that the output directory exists, is writable and has space";
const HINT_THREADS: &str = "check the system's thread limits";

impl RunError {
    /// What to do about it.
    #[must_use]
    pub fn hint(&self) -> Cow<'static, str> {
        let hint = match self {
            RunError::NoInput => "give -i 'sim/fluid_####.bgeo' (or `input` in the config file)",
            RunError::NoOutput => {
                "give -o 'out/bubbles_####.bgeo' (or `output` in the config file)"
            }
            RunError::NoPlaceholder { .. } => {
                "use ####, %04d, $F4 or {} in the output name, e.g. out/bubbles_####.bgeo"
            }
            RunError::UnknownExtension { .. } => {
                return format!("end it in {}", crate::io::EXTENSION_LIST).into();
            }
            RunError::CellUnderSpacing { .. } => {
                "give a cell of at least the particle spacing (twice it, the default, sees the water as one body); `aerate inspect` measures the spacing"
            }
            RunError::ReadOnlyFormat { .. } => {
                "write bubbles as .bgeo, .vtk, .ply, .pdc, .bin, .csv, .xyz or .usda; Blender reads .ply and .bgeo"
            }
            RunError::Frames(_) => "for example --frames 10-50",
            RunError::OutputIsInput { .. } => {
                "give -o another name or folder than the input's, e.g. out/bubbles_####.bgeo"
            }
            RunError::StaleOutputs { files, .. } => {
                return format!(
                    "--overwrite removes the {files} file(s) of this output pattern first; or give -o another folder or name"
                )
                .into();
            }
            RunError::OutputJoinsInput { .. } => {
                "give -o another folder or name than the input's, e.g. out/bubbles_####.bgeo"
            }
            RunError::OverwriteAndResume => {
                "--resume continues the run its checkpoint saved; --overwrite starts over: give one"
            }
            RunError::Sequence(_) => {
                "check the path; patterns take ####, %04d, $F4 or {} for the frame number"
            }
            RunError::Fps(_) => "give the input's frame rate, e.g. --fps 25",
            RunError::Scale(_) => "metres per file unit: 1 for metres, 0.01 for centimetres",
            RunError::UniDomain { .. } => {
                "in Blender: the fluid domain object's bounding box in world space (its location plus and minus its dimensions over 2, unrotated)"
            }
            RunError::NoSpacing { .. } | RunError::Spacing(_) => "give --cell-size",
            RunError::Setting(_) => "see `aerate run --help` for the expected form",
            RunError::Params(_) => "fix that setting (values are in file units times --scale)",
            RunError::Config(_) => "`aerate config` prints a valid file with every key",
            RunError::OutputDir { .. } => "choose an output directory you can write to",
            RunError::Threads { .. } => "give a smaller --threads",
            RunError::Thread { .. } => HINT_THREADS,
            RunError::Panicked { .. } => "report this as a bug",
            RunError::NoCheckpoint { .. } => "run without --resume to start from the first frame",
            RunError::DamagedCheckpoint { .. } => "run without --resume to start over",
            RunError::CheckpointVersion { .. } => {
                "finish the run with the aerate that began it, or run without --resume to start over"
            }
            RunError::Changed { .. } => {
                "resume with exactly the same command, or run without --resume to start over"
            }
            RunError::InputChanged { .. } => {
                "put the frame back as it was, or run without --resume to start over with the new input"
            }
            RunError::Restore { .. } | RunError::Inconsistent { .. } => {
                "run without --resume to start over"
            }
            RunError::Read { .. } => HINT_READ,
            RunError::NoVelocity { .. } => {
                "add --derive-velocity to compute it from neighbouring frames (needs ids or a stable particle order)"
            }
            RunError::NoNeighbour { .. } => "give at least two frames",
            RunError::Derive { .. } => {
                "--derive-velocity needs particle ids, or the same particle count in every frame"
            }
            RunError::Frame { .. } => "the file's attributes disagree in length",
            RunError::Step { .. } => "frame numbers must increase",
            RunError::Encode { .. } => {
                "use a format that can hold the bubbles (BGEO, VTK and PLY take ids below 2^31)"
            }
            RunError::Write { .. } => HINT_DISK,
            RunError::Assemble { .. } => {
                "every frame is written in the stage's .frames folder; free space or fix the file, then run again with --resume to join them"
            }
            RunError::Checkpoint { .. } => {
                "the checkpoint lives next to the outputs; check that directory"
            }
            RunError::Stats(_) => "check the --stats path",
            RunError::WriterStopped => "see the error above",
            RunError::Interrupted { .. } => {
                "run the same command with --resume to continue after the last frame written"
            }
        };
        hint.into()
    }
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::NoInput => write!(f, "no input"),
            RunError::NoOutput => write!(f, "no output"),
            RunError::NoPlaceholder { output } => {
                write!(f, "output `{output}` has no frame placeholder")
            }
            RunError::UnknownExtension { output } => {
                write!(f, "output `{output}`: unknown extension")
            }
            RunError::CellUnderSpacing { cell, spacing } => write!(
                f,
                "--cell-size {cell} is under a quarter of the particle spacing {spacing}: nearly every voxel would hold no particle, and the water would read as air"
            ),
            RunError::ReadOnlyFormat { output } => write!(
                f,
                "output `{output}`: Mantaflow .uni is a format aerate reads, not one it writes"
            ),
            RunError::Frames(e) => write!(f, "{e}"),
            RunError::Setting(e) | RunError::Config(e) => write!(f, "{e}"),
            RunError::Stats(e) => write!(f, "{e}"),
            RunError::Sequence(e) => write!(f, "{e}"),
            RunError::Fps(v) => write!(f, "--fps {v} is not a positive number"),
            RunError::OutputIsInput { frame, path } => write!(
                f,
                "frame {frame}: the output would replace the input {}",
                path.display()
            ),
            RunError::StaleOutputs {
                example, frames, ..
            } => write!(
                f,
                "the output already holds frames {frames} that this run does not write (e.g. {}): an earlier run's, they would be mixed with this run's",
                example.display()
            ),
            RunError::OutputJoinsInput { output, input } => write!(
                f,
                "the output {} would be read as a frame of the input {input} by the next run",
                output.display()
            ),
            RunError::OverwriteAndResume => write!(f, "--overwrite and --resume together"),
            RunError::Scale(v) => write!(f, "--scale {v} is not a positive number"),
            RunError::UniDomain { frame } => write!(
                f,
                "frame {frame}: Mantaflow .uni particles are in grid cells; give the domain's corners with --uni-domain x0,y0,z0,x1,y1,z1"
            ),
            RunError::NoSpacing { frame, frames } => write!(
                f,
                "cannot measure the particle spacing on {frames} frame(s) sampled from frame {frame} on: no particle has a neighbour near enough"
            ),
            RunError::Spacing(e) | RunError::Params(e) => write!(f, "{e}"),
            RunError::OutputDir { dir, source } => write!(
                f,
                "{}: cannot create the output directory: {source}",
                dir.display()
            ),
            RunError::Threads { threads, source } => {
                write!(f, "cannot start {threads} threads: {source}")
            }
            RunError::Thread { what, source } => write!(f, "cannot start {what}: {source}"),
            RunError::Panicked { what } => write!(f, "{what} panicked"),
            RunError::NoCheckpoint { path } => {
                write!(f, "nothing to resume: no checkpoint {}", path.display())
            }
            RunError::DamagedCheckpoint { path } => {
                write!(f, "{}: damaged checkpoint", path.display())
            }
            RunError::CheckpointVersion { path, found } => write!(
                f,
                "{}: checkpoint of format {found}, from another version of aerate (this one reads {})",
                path.display(),
                super::checkpoint::FORMAT
            ),
            RunError::Changed { what: Some(what) } => {
                write!(f, "the settings changed since the checkpoint: {what}")
            }
            RunError::Changed { what: None } => write!(
                f,
                "the settings or the input frames changed since the checkpoint"
            ),
            RunError::Restore { path, source } => write!(f, "{}: {source}", path.display()),
            RunError::InputChanged { frame, path } => write!(
                f,
                "frame {frame}: {} changed since the checkpoint was written",
                path.display()
            ),
            RunError::Inconsistent { path, why } => {
                write!(f, "{}: damaged checkpoint: {why}", path.display())
            }
            RunError::Read { frame, source } => write!(f, "frame {frame}: {source}"),
            RunError::NoVelocity { frame, path } => write!(
                f,
                "frame {frame}: {}: no velocity attribute (looked for v, velocity, vel, vx/vy/vz)",
                path.display()
            ),
            RunError::NoNeighbour { frame } => write!(
                f,
                "frame {frame}: no velocity and no neighbouring frame to derive it from"
            ),
            RunError::Derive { frame, source } => write!(f, "frame {frame}: {source}"),
            RunError::Frame { frame, source } => write!(f, "frame {frame}: {source}"),
            RunError::Step { frame, source } => write!(f, "frame {frame}: {source}"),
            RunError::Encode {
                frame,
                path,
                source,
            } => write!(f, "frame {frame}: {}: {source}", path.display()),
            RunError::Write { frame, source } | RunError::Checkpoint { frame, source } => {
                write!(f, "frame {frame}: {source}")
            }
            RunError::WriterStopped => write!(f, "the writer stopped"),
            RunError::Assemble { source } => {
                write!(f, "cannot join the frames into one stage: {source}")
            }
            RunError::Interrupted { last: Some(l) } => {
                write!(f, "interrupted; every frame up to {l} is written whole")
            }
            RunError::Interrupted { last: None } => {
                write!(f, "interrupted before the first frame was written")
            }
        }
    }
}

impl RunError {
    /// True when the command line or the settings are wrong (exit code 2),
    /// not a file, the data or the machine (exit code 1).
    #[must_use]
    pub fn is_usage(&self) -> bool {
        matches!(
            self,
            RunError::NoInput
                | RunError::NoOutput
                | RunError::NoPlaceholder { .. }
                | RunError::OutputIsInput { .. }
                | RunError::StaleOutputs { .. }
                | RunError::OutputJoinsInput { .. }
                | RunError::OverwriteAndResume
                | RunError::UnknownExtension { .. }
                | RunError::ReadOnlyFormat { .. }
                | RunError::CellUnderSpacing { .. }
                | RunError::Frames(_)
                | RunError::Fps(_)
                | RunError::Scale(_)
                | RunError::UniDomain { .. }
                | RunError::Setting(_)
                | RunError::Config(_)
                | RunError::Params(_)
        )
    }
}

/// The message carries each inner error, so `source` does not repeat it:
/// a reporter that walks the chain prints every cause once.
impl std::error::Error for RunError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inner_error_is_said_once() {
        use std::error::Error as _;
        let e = RunError::Frames(crate::sequence::FrameRange::parse("9-x").unwrap_err());
        assert!(e.source().is_none());
        assert!(e.to_string().contains("9-x"), "{e}");
    }

    #[test]
    fn every_error_has_a_cause_line_and_a_hint() {
        let io = || std::io::Error::other("disk on fire");
        let errors = [
            RunError::NoInput,
            RunError::NoPlaceholder {
                output: "out/b.bgeo".into(),
            },
            RunError::Fps(-1.0),
            RunError::OutputDir {
                dir: "o".into(),
                source: io(),
            },
            RunError::Thread {
                what: "the writer thread",
                source: io(),
            },
            RunError::NoSpacing {
                frame: 12,
                frames: 16,
            },
            RunError::ReadOnlyFormat {
                output: "out/b_####.uni".into(),
            },
            RunError::CellUnderSpacing {
                cell: 0.001,
                spacing: 0.04,
            },
            RunError::WriterStopped,
            RunError::Interrupted { last: Some(40) },
            RunError::Interrupted { last: None },
            RunError::CheckpointVersion {
                path: "o/.b_.bgeo.aerate-resume".into(),
                found: "v2".into(),
            },
            RunError::StaleOutputs {
                example: "o/b_0041.bgeo".into(),
                frames: "41-84".into(),
                files: 84,
            },
            RunError::OutputJoinsInput {
                output: "sim/f_0001.bgeo".into(),
                input: "sim/f_{}.bgeo".into(),
            },
            RunError::OverwriteAndResume,
        ];
        for e in &errors {
            let text = e.to_string();
            assert!(!text.is_empty() && !text.contains('\n'), "{text:?}");
            assert!(!e.hint().is_empty());
        }
        assert!(errors[3].to_string().contains("disk on fire"));
        assert!(errors[5].to_string().contains("from frame 12"));
    }
}
