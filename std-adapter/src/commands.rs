//! `aerate inspect` and `aerate convert`, and [`CliError`], what every
//! command reports.

use std::borrow::Cow;
use std::fmt;
use std::io::Write as _;

/// Prints a line to stdout; when stdout is closed (`aerate inspect ... |
/// head -1`), the command stops quietly instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {
        if writeln!(std::io::stdout(), $($arg)*).is_err() {
            return Ok(());
        }
    };
}

use aerate_core::{Vec3, estimate_spacing};

use crate::io::{self, Format, Values};
use crate::sequence::{FrameRange, Pattern, Sequence, ranges};
use crate::water::{ids_of, velocity_of};

/// Options of `aerate inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// A file, or a pattern: `fluid_####.bgeo`, `fluid_%04d.vtk`,
    /// `fluid_$F4.ply`, or `ParticleData_Fluid_{}.bgeo` for unpadded numbers
    /// (or give it with `-i`, as `aerate run` takes it).
    #[arg(value_name = "INPUT", required_unless_present = "input_flag")]
    pub input: Option<String>,
    /// The input, as `aerate run` takes it.
    #[arg(
        short = 'i',
        long = "input",
        value_name = "INPUT",
        conflicts_with = "input"
    )]
    pub input_flag: Option<String>,
    /// Only these frames: `A-B`, `A-`, `-B` or `A`.
    #[arg(long)]
    pub frames: Option<String>,
}

impl InspectArgs {
    /// The input, however it was given.
    #[must_use]
    pub fn input(&self) -> &str {
        either(self.input_flag.as_deref(), self.input.as_deref(), "")
    }
}

/// The flag's value, else the positional one's (clap requires one of
/// them; the empty value, which names no file, is never reached).
pub(crate) fn either<'a, T: AsRef<std::path::Path> + ?Sized>(
    flag: Option<&'a T>,
    positional: Option<&'a T>,
    empty: &'a T,
) -> &'a T {
    flag.or(positional).unwrap_or(empty)
}

/// Options of `aerate convert`: the input and output positional or as
/// `-i` and `-o`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// The input file or pattern (or give it with `-i`).
    #[arg(value_name = "INPUT", required_unless_present = "input_flag")]
    pub input: Option<String>,
    /// The output file, or a pattern when the input is a sequence (or give
    /// it with `-o`); a sequence into one `.usda` file is one stage,
    /// time-sampled at its frames. The extension picks the format: .bgeo,
    /// .bgeo.gz, .vtk, .ply, .pdc, .bin, .csv, .xyz, .usda.
    #[arg(value_name = "OUTPUT", required_unless_present = "output_flag")]
    pub output: Option<String>,
    /// The input, as `aerate run` takes it.
    #[arg(
        short = 'i',
        long = "input",
        value_name = "INPUT",
        conflicts_with = "input"
    )]
    pub input_flag: Option<String>,
    /// The output, as `aerate run` takes it.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "OUTPUT",
        conflicts_with = "output"
    )]
    pub output_flag: Option<String>,
    /// Only these frames: `A-B`, `A-`, `-B` or `A`.
    #[arg(long)]
    pub frames: Option<String>,
    /// Text encoding for VTK and PLY outputs (default binary).
    #[arg(long)]
    pub ascii: bool,
    /// Big-endian binary PLY (default little-endian).
    #[arg(long)]
    pub big_endian: bool,
    /// Multiply positions, velocities and radii by this (0.01 turns
    /// centimetres into metres).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f32,
    /// Turn the scene to another up axis.
    #[arg(long, value_enum)]
    pub axes: Option<crate::water::Axes>,
}

impl ConvertArgs {
    /// The input, however it was given.
    #[must_use]
    pub fn input(&self) -> &str {
        either(self.input_flag.as_deref(), self.input.as_deref(), "")
    }

    /// The output, however it was given.
    #[must_use]
    pub fn output(&self) -> &str {
        either(self.output_flag.as_deref(), self.output.as_deref(), "")
    }
}

/// `aerate inspect`.
///
/// # Errors
/// A missing sequence; unreadable frames are listed and make it fail at the end.
pub fn inspect(args: &InspectArgs) -> Result<(), CliError> {
    let seq = Sequence::find(args.input(), FrameRange::parse_opt(args.frames.as_deref())?)?;
    let first = &seq.frames[0];
    let last = &seq.frames[seq.frames.len() - 1];
    out!("input:      {}", args.input());
    if first.sampled {
        // One layer holding the sequence, a frame a time code.
        out!(
            "frames:     {} ({}..{}), the time codes of one time-sampled layer",
            seq.frames.len(),
            first.frame,
            last.frame
        );
    } else if seq.pattern.is_none() {
        // One file: no sequence to describe (its frame number, taken from
        // the digits of its name, is what `aerate run` would call it).
        out!(
            "frames:     one file (as frame {} in `aerate run`)",
            first.frame
        );
    } else {
        out!(
            "frames:     {} ({}..{}){}",
            seq.frames.len(),
            first.frame,
            last.frame,
            match (seq.stride(), seq.gaps()) {
                (_, g) if g.is_empty() => String::new(),
                (Some(k), _) => format!(", every {k}th frame"),
                (None, g) => format!(", missing: {}", ranges(&g)),
            }
        );
    }
    let whole = Sequence::find(args.input(), FrameRange::default())?;
    let scan = Scan::of(&seq, &whole.frames[0]);
    scan.print()?;
    let failures = scan.failures;
    if failures.is_empty() {
        Ok(())
    } else {
        for f in &failures {
            eprintln!("error: {f}");
        }
        Err(CliError::new(
            format!(
                "{} of {} frames could not be read",
                failures.len(),
                seq.frames.len()
            ),
            "the frames that failed are listed above",
        ))
    }
}

/// What `inspect` reads from every frame: the particle counts, the finite
/// positions' bounds, the non-finite ones, the frames that failed, the
/// first cloud read, and the spacing of frames sampled across the sequence.
struct Scan {
    counts: Vec<usize>,
    lo: Vec3,
    hi: Vec3,
    non_finite: usize,
    failures: Vec<String>,
    first_cloud: Option<(Format, crate::io::PointCloud)>,
    /// The spacing as `aerate run` measures it: on the first frame of the
    /// whole sequence (whatever `--frames` picks), and that frame.
    spacing: Option<(f32, i64)>,
}

impl Scan {
    /// Reads every frame of `seq`; `first` is the whole sequence's first
    /// frame, where the spacing is measured.
    fn of(seq: &Sequence, first: &crate::sequence::FrameFile) -> Self {
        let mut counts = Vec::new();
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let mut non_finite = 0usize;
        let mut failures = Vec::new();
        let mut first_cloud = None;
        for f in &seq.frames {
            match f.read() {
                Ok((format, cloud)) => {
                    for p in &cloud.positions {
                        let v = Vec3::from_array(*p);
                        if v.is_finite() {
                            lo = lo.min(v);
                            hi = hi.max(v);
                        } else {
                            non_finite += 1;
                        }
                    }
                    counts.push(cloud.len());
                    if first_cloud.is_none() {
                        first_cloud = Some((format, cloud));
                    }
                }
                Err(e) => failures.push(format!("frame {}: {e}", f.frame)),
            }
        }
        Self {
            counts,
            lo,
            hi,
            non_finite,
            failures,
            first_cloud,
            spacing: spacing_of(first),
        }
    }

    /// Prints what the first cloud and the scan found (and stops quietly
    /// when stdout is closed).
    fn print(&self) -> Result<(), CliError> {
        let Scan {
            counts,
            lo,
            hi,
            non_finite,
            first_cloud,
            ..
        } = self;
        let (lo, hi, non_finite) = (*lo, *hi, *non_finite);
        if let Some((format, cloud)) = &first_cloud {
            out!("format:     {}", format.name());
            let (min, max) = (
                counts.iter().min().unwrap_or(&0),
                counts.iter().max().unwrap_or(&0),
            );
            if min == max {
                out!("particles:  {min} in every frame");
            } else {
                out!("particles:  {min} to {max} per frame");
            }
            out!("attributes: position (float x 3)");
            for a in &cloud.attributes {
                out!(
                    "            {} ({} x {})",
                    a.name,
                    a.values.type_name(),
                    a.components
                );
            }
            out!(
                "velocity:   {}",
                if velocity_of(cloud).is_some() {
                    "found"
                } else {
                    "none: `aerate run` needs --derive-velocity (ids or a stable order)"
                }
            );
            out!(
                "ids:        {}",
                if ids_of(cloud).is_some() {
                    "found"
                } else {
                    "none"
                }
            );
            if lo.x <= hi.x {
                out!(
                    "bounds:     ({}, {}, {}) to ({}, {}, {})",
                    lo.x,
                    lo.y,
                    lo.z,
                    hi.x,
                    hi.y,
                    hi.z
                );
            }
            if non_finite > 0 {
                out!("non-finite: {non_finite} particle positions (skipped by the engine)");
            }
            match self.spacing {
                Some((s, frame)) => out!(
                    "spacing:    {s} (volume per particle on frame {frame}, the first of the sequence, as aerate run measures it)\ncell size:  {} suggested (2 x spacing)",
                    2.0 * s
                ),
                None => {
                    out!("spacing:    cannot be measured (no particle has a neighbour near enough)")
                }
            }
        }
        Ok(())
    }
}

/// The particle spacing of frame `f` as `aerate run` measures it (the
/// volume per particle in the water's interior: `estimate_spacing`), with
/// the frame's number; `None` when it cannot be read or measured.
fn spacing_of(f: &crate::sequence::FrameFile) -> Option<(f32, i64)> {
    let (_, cloud) = f.read().ok()?;
    let p: Vec<Vec3> = cloud
        .positions
        .iter()
        .map(|p| Vec3::from_array(*p))
        .collect();
    estimate_spacing(&p).map(|s| (s, f.frame))
}

/// The output format for a path and the encoding flags.
fn output_format(path: &str, ascii: bool, big_endian: bool) -> Result<Format, CliError> {
    Format::for_output(std::path::Path::new(path), ascii, big_endian).ok_or_else(|| {
        CliError::usage(
            format!("{path}: unknown output extension"),
            format!("end it in {}", io::EXTENSION_LIST),
        )
    })
}

/// Renames attributes to the target format's conventions (velocity as `v`
/// in BGEO, `velocity` elsewhere).
fn conventions(cloud: &mut io::PointCloud, to: Format) {
    let bgeo = matches!(to, Format::Bgeo { .. });
    let want = if bgeo { "v" } else { "velocity" };
    // Velocity stored as three scalars (`vx vy vz`, as Blender's PLY and
    // aerate's own PLY hold it) becomes one vector, which every format but
    // PLY (which writes vectors split anyway) and CSV holds as a vector.
    if cloud.attribute(want).is_none()
        && !matches!(to, Format::Ply { .. } | Format::Csv | Format::Xyz)
    {
        join_split_velocity(cloud);
    }
    if cloud.attribute(want).is_none()
        && let Some(a) = cloud.attributes.iter_mut().find(|a| {
            a.components == 3
                && matches!(a.values, Values::Float(_))
                && crate::water::VELOCITY_NAMES.contains(&a.name.as_str())
        })
    {
        a.name = want.to_owned();
    }
    // Houdini sizes points by `pscale`.
    if bgeo
        && cloud.attribute("pscale").is_none()
        && let Some(a) = cloud
            .attributes
            .iter_mut()
            .find(|a| a.components == 1 && (a.name == "radius" || a.name == "radiusPP"))
    {
        a.name = "pscale".to_owned();
    }
}

/// Replaces split velocity scalars (`vx vy vz`, `velocity_x ...`) by one
/// 3-component `velocity` attribute, where the cloud has them.
fn join_split_velocity(cloud: &mut io::PointCloud) {
    let Some(v) = velocity_of(cloud) else {
        return;
    };
    if cloud
        .attributes
        .iter()
        .any(|a| a.components == 3 && crate::water::VELOCITY_NAMES.contains(&a.name.as_str()))
    {
        return;
    }
    let split = |n: &str| ["vx", "vy", "vz", "velocity_x", "velocity_y", "velocity_z"].contains(&n);
    cloud
        .attributes
        .retain(|a| !(a.components == 1 && split(&a.name)));
    cloud.push_float("velocity", 3, v.into_iter().flatten().collect());
}

/// `aerate convert`.
///
/// # Errors
/// The first frame that cannot be read or written; frames already written stay.
pub fn convert(args: &ConvertArgs) -> Result<(), CliError> {
    let seq = Sequence::find(args.input(), FrameRange::parse_opt(args.frames.as_deref())?)?;
    let format = output_format(args.output(), args.ascii, args.big_endian)?;
    if !(args.scale.is_finite() && args.scale > 0.0) {
        return Err(CliError::usage(
            format!("--scale {} must be a positive number", args.scale),
            "metres per file unit: 0.01 turns centimetres into metres",
        ));
    }
    let out_pattern = Pattern::parse(args.output());
    // A sequence into one `.usda`: one stage, time-sampled at the frames.
    let one_stage = seq.frames.len() > 1 && out_pattern.is_none() && format == Format::Usda;
    if seq.frames.len() > 1 && out_pattern.is_none() && !one_stage {
        return Err(CliError::usage(
            format!("{} frames in, one file out", seq.frames.len()),
            format!(
                "give the output a frame placeholder, such as out_####.{}",
                args.output().rsplit('.').next().unwrap_or("bgeo")
            ),
        ));
    }
    // A `.usda` stage says its frame, metres (--scale made them so), and Z
    // up where --axes y-to-z turned the scene (else Y, which the file's own
    // up axis may not be: convert does not know it).
    let mut encoder = io::Encoder::default();
    let z_up = args.axes == Some(crate::water::Axes::YToZ);
    let stage_path = std::path::PathBuf::from(args.output());
    // Its frames first go to a hidden folder beside it, one stage each, as
    // `aerate run -o bubbles.usda` writes them.
    let parts = if one_stage {
        Some(crate::run::output_patterns(args.output())?.0)
    } else {
        None
    };
    let mut written: Vec<(i64, std::path::PathBuf)> = Vec::new();
    for f in &seq.frames {
        let (_, mut cloud) = f.read().map_err(|e| CliError::frame(f.frame, &e))?;
        crate::water::transform_cloud(&mut cloud, args.scale, args.axes);
        encoder.set_stage(io::usd::Stage {
            frame: f.frame,
            z_up,
            ..io::usd::Stage::default()
        });
        conventions(&mut cloud, format);
        if format == Format::RealFlow {
            keep_realflow_channels(&mut cloud);
        }
        let out: std::path::PathBuf = match (&parts, &out_pattern) {
            (Some(p), _) | (None, Some(p)) => p.path(f.frame),
            (None, None) => args.output().into(),
        };
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| {
                CliError::new(
                    format!("{}: cannot create the output directory: {e}", dir.display()),
                    "choose an output directory you can write to",
                )
            })?;
        }
        io::write_with(&mut encoder, &out, format, &cloud)
            .map_err(|e| CliError::frame(f.frame, &e))?;
        if parts.is_some() {
            written.push((f.frame, out));
            continue;
        }
        out!(
            "{} -> {} ({} particles)",
            f.path.display(),
            out.display(),
            cloud.len()
        );
    }
    if parts.is_some() {
        let stage = io::usd::Stage {
            z_up,
            ..io::usd::Stage::default()
        };
        io::usd::assemble(&written, &stage, &stage_path).map_err(|e| {
            CliError::new(
                e.to_string(),
                "check that the output's folder can be written",
            )
        })?;
        for (_, p) in &written {
            let _ = std::fs::remove_file(p);
        }
        if let Some(dir) = written.first().and_then(|(_, p)| p.parent()) {
            let _ = std::fs::remove_dir(dir);
        }
        out!(
            "{} frames -> {} (one stage, time-sampled at frames {} to {})",
            written.len(),
            stage_path.display(),
            written.first().map_or(0, |p| p.0),
            written.last().map_or(0, |p| p.0)
        );
    }
    Ok(())
}

/// RealFlow BIN has fixed channels: attributes with none are dropped (and said).
fn keep_realflow_channels(cloud: &mut io::PointCloud) {
    cloud.attributes.retain(|a| {
        let keep = io::realflow::channel(&a.name).is_some();
        if !keep {
            eprintln!(
                "note: RealFlow BIN has no channel for `{}`; it is not written",
                a.name
            );
        }
        keep
    });
}

/// What a command reports when it fails: the cause (one line, naming the
/// file and frame) and, where one helps, a hint. Built from each layer's
/// typed error, which brings its own hint.
#[derive(Debug)]
pub struct CliError {
    /// What went wrong.
    pub cause: String,
    /// What to do about it.
    pub hint: Option<Cow<'static, str>>,
    /// The command line or the settings were wrong (exit code 2), rather
    /// than a file or the data (exit code 1).
    pub usage: bool,
}

impl CliError {
    /// A cause with a hint.
    #[must_use]
    pub fn new(cause: impl Into<String>, hint: impl Into<Cow<'static, str>>) -> Self {
        Self {
            cause: cause.into(),
            hint: Some(hint.into()),
            usage: false,
        }
    }

    /// A cause with a hint, of a command line or settings that are wrong.
    #[must_use]
    pub fn usage(cause: impl Into<String>, hint: impl Into<Cow<'static, str>>) -> Self {
        Self {
            usage: true,
            ..Self::new(cause, hint)
        }
    }

    /// The process's exit code for this error: 2 for a wrong command line
    /// or settings (as clap's own usage errors), 1 otherwise.
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        if self.usage { 2 } else { 1 }
    }

    /// A file of frame `frame` that cannot be read or written.
    fn frame(frame: i64, e: &io::IoError) -> Self {
        Self::new(
            format!("frame {frame}: {e}"),
            "check the file (`aerate inspect` describes a sequence)",
        )
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.cause)?;
        if let Some(h) = &self.hint {
            write!(f, "\n  hint: {h}")?;
        }
        Ok(())
    }
}

impl std::error::Error for CliError {}

impl From<crate::run::RunError> for CliError {
    fn from(e: crate::run::RunError) -> Self {
        Self {
            usage: e.is_usage(),
            ..Self::new(e.to_string(), e.hint())
        }
    }
}

impl From<crate::sequence::SequenceError> for CliError {
    fn from(e: crate::sequence::SequenceError) -> Self {
        Self::new(
            e.to_string(),
            "check the path; patterns take ####, %04d, $F4 or {} for the frame number",
        )
    }
}

impl From<crate::sequence::RangeError> for CliError {
    fn from(e: crate::sequence::RangeError) -> Self {
        Self::usage(e.to_string(), "for example --frames 10-50")
    }
}

impl From<crate::render::DrawError> for CliError {
    fn from(e: crate::render::DrawError) -> Self {
        Self {
            usage: matches!(e, crate::render::DrawError::NoPlaceholder { .. }),
            cause: e.to_string(),
            hint: e.hint().map(Cow::Borrowed),
        }
    }
}

impl From<crate::demo::DemoError> for CliError {
    fn from(e: crate::demo::DemoError) -> Self {
        use crate::demo::DemoError;
        Self {
            usage: matches!(e, DemoError::Spacing { .. } | DemoError::Frames(_)),
            cause: e.to_string(),
            hint: e.hint().map(Cow::Borrowed),
        }
    }
}
