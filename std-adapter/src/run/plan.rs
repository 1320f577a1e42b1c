//! The plan of a run: everything decided before the first step.

use super::notes::say;
use std::fs;
use std::path::{Path, PathBuf};

use aerate_core::{Aabb, Params, UpAxis, Vec3, estimate_spacing};

use super::RunError;
use super::params::{to_params, uni_domain};
use super::sample::{
    Fall, Prefetched, SAMPLE_FRAMES, Samples, detect_gravity, prefetch, sample_frames,
};
use crate::io::{self, Format};
use crate::sequence::{FrameFile, FrameRange, Pattern, Sequence};
use crate::settings::{Settings, default_number, default_of};

/// Everything a run decided before its first step.
#[derive(Debug)]
pub(super) struct Plan {
    /// The outputs' directory (the checkpoint's too).
    pub(super) dir: PathBuf,
    pub(super) frames: Vec<FrameFile>,
    pub(super) out: Pattern,
    /// `-o bubbles.usda` without a placeholder: the one time-sampled stage
    /// the frames (written as `out`, in a `.bubbles.usda.frames` folder
    /// beside it) are joined into at the end.
    pub(super) one_file: Option<PathBuf>,
    pub(super) format: Format,
    pub(super) params: Params,
    pub(super) fps: f32,
    /// True when the frame rate was not given (the default is used).
    pub(super) fps_default: bool,
    pub(super) scale: f32,
    /// How the frames' file units become metres (the scale, and a Mantaflow
    /// domain).
    pub(super) units: super::Units,
    pub(super) threads: usize,
    pub(super) derive: bool,
    pub(super) stats: Option<PathBuf>,
    pub(super) checkpoint: PathBuf,
    pub(super) fingerprint: u64,
    /// The settings as given (flags over the file), as TOML, and the
    /// frames: saved beside the checkpoint, so that a resume refused for
    /// changed settings can say which ones.
    pub(super) settings_text: String,
    pub(super) spacing: Option<f32>,
    /// The frame the spacing was measured on.
    pub(super) spacing_frame: i64,
    /// The free fall seen between the sequence's first two frames, and
    /// their numbers.
    pub(super) gravity: Option<Fall>,
    /// Why the up axis and the frame rate were not checked (no fall seen),
    /// and whether `--up` was given.
    pub(super) unchecked: Option<(&'static str, bool)>,
    /// Frames the plan read (to sample the bounds, the spacing, the fall)
    /// that the run steps: by index in `frames`, with their file hashes, so
    /// the run does not read them again (within
    /// [`PREFETCH_BYTES`](super::sample::PREFETCH_BYTES)).
    pub(super) prefetched: Vec<Prefetched>,
}

/// What shapes a run's output besides the input files' bytes (their hashes
/// are checked one by one).
struct Shaping<'a> {
    input: &'a str,
    output: &'a str,
    /// The switches that choose the output's encoding with its extension.
    ascii: bool,
    big_endian: bool,
    params: &'a aerate_core::Params,
    fps: f32,
    scale: f32,
    derive: bool,
    frames: &'a [i64],
    uni: Option<crate::io::uni::Domain>,
}

impl Shaping<'_> {
    /// XXH3-64 of a canonical encoding: a tag naming the layout, each text
    /// length-prefixed, numbers as little-endian bits, the parameters as
    /// [`aerate_core::Params::canonical_bytes`]. No `Debug` text goes in, so
    /// the fingerprint changes only when something that shapes the output
    /// does.
    fn fingerprint(&self) -> u64 {
        let mut b = Vec::with_capacity(256 + 8 * self.frames.len());
        b.extend_from_slice(b"aerate-run-1\0");
        for text in [self.input, self.output] {
            b.extend_from_slice(&(text.len() as u64).to_le_bytes());
            b.extend_from_slice(text.as_bytes());
        }
        b.extend([
            u8::from(self.ascii),
            u8::from(self.big_endian),
            u8::from(self.derive),
        ]);
        self.params.canonical_bytes(&mut b);
        for x in [self.fps, self.scale] {
            b.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        b.extend_from_slice(&(self.frames.len() as u64).to_le_bytes());
        for f in self.frames {
            b.extend_from_slice(&f.to_le_bytes());
        }
        match self.uni {
            None => b.push(0),
            Some(d) => {
                b.push(1);
                for x in d
                    .min
                    .into_iter()
                    .chain(d.max)
                    .chain([d.time_units_per_second])
                {
                    b.extend_from_slice(&x.to_bits().to_le_bytes());
                }
            }
        }
        xxhash_rust::xxh3::xxh3_64(&b)
    }
}

pub(super) fn plan(s: &Settings, quiet: bool) -> Result<Plan, RunError> {
    let input = s.input.clone().ok_or(RunError::NoInput)?;
    let output = s.output.clone().ok_or(RunError::NoOutput)?;
    let (out, one_file) = super::stage::output_patterns(&output)?;
    let Some(format) = Format::for_output(Path::new(&output), s.ascii, s.big_endian) else {
        if Format::from_path(Path::new(&output)) == Some(Format::Uni) {
            return Err(RunError::ReadOnlyFormat { output });
        }
        return Err(RunError::UnknownExtension { output });
    };
    let range = FrameRange::parse_opt(s.frames.as_deref()).map_err(RunError::Frames)?;
    let seq = Sequence::find(&input, range).map_err(RunError::Sequence)?;
    let gaps = seq.gaps();
    if !gaps.is_empty() && !quiet {
        say!(
            "note: {} frame(s) missing from the input: {}; the time still follows the frame numbers",
            gaps.len(),
            crate::sequence::ranges(&gaps)
        );
    }
    refuse_overwriting_the_input(&seq, &out)?;
    refuse_joining_the_input(&seq, &out)?;
    let (fps, scale) = fps_and_scale(s)?;
    let units = super::Units {
        scale,
        uni: uni_domain(s)?,
        usd_prim: s.usd_prim.as_deref().map(io::usda::prim_key),
    };
    // Spacing and bounds come from the whole sequence, whatever `--frames`
    // picks, so a part of a run chooses the same defaults as the whole run:
    // the bounds over frames sampled across it, the spacing on its first
    // frame. (A settled SPH fluid is a few percent denser than the lattice
    // it starts from; voxels sized from the settled spacing show sampling
    // holes along walls as air, until water is classified by coverage.)
    let auto_bounds = s.bounds.as_deref().or(default_of("bounds")) == Some("auto");
    let whole = Sequence::find(&input, FrameRange::default()).map_err(RunError::Sequence)?;
    let samples = samples_for_defaults(s, auto_bounds, &whole, units)?;
    let spacing = samples
        .kept
        .first()
        .and_then(|(_, w, _)| estimate_spacing(&w.positions));
    let sampled_from = samples
        .kept
        .first()
        .map_or(seq.frames[0].frame, |(f, _, _)| *f);
    let mut params = to_params(s, spacing, scale, sampled_from).map_err(|e| match e {
        RunError::NoSpacing { frame, .. } => RunError::NoSpacing {
            frame,
            frames: samples.count,
        },
        e => e,
    })?;
    if auto_bounds {
        params.bounds = padded_bounds(samples.bounds, spacing, &params);
    }
    let (seen, second) = detect_gravity(&whole, &samples.kept, units, fps);
    let gravity = seen.as_ref().ok().copied();
    let unchecked = seen.err().map(|why| (why, s.up.is_some()));
    if let Some(fall) = &gravity {
        gravity_warnings(fall, s.up.is_some(), params.up, fps, scale);
    }
    let mut sampled = samples.kept;
    if let Some(second) = second {
        // The sequence's second frame, read to see the fall.
        let at = sampled.partition_point(|(f, _, _)| *f < second.0);
        sampled.insert(at, second);
    }
    params.validate().map_err(RunError::Params)?;
    check_cell(params.cell_size, spacing, scale)?;
    check_entrainment(&mut params, s.derive_velocity);
    let threads = s.threads.unwrap_or(0);
    let (dir, checkpoint) = checkpoint_path(&out, seq.frames[0].frame);
    let frame_numbers: Vec<i64> = seq.frames.iter().map(|f| f.frame).collect();
    let fp = Shaping {
        input: &input,
        output: &output,
        ascii: s.ascii,
        big_endian: s.big_endian,
        params: &params,
        fps,
        scale,
        derive: s.derive_velocity,
        frames: &frame_numbers,
        uni: units.uni,
    }
    .fingerprint();
    let prefetched = prefetch(&seq.frames, sampled);
    Ok(Plan {
        dir,
        prefetched,
        frames: seq.frames,
        out,
        one_file,
        format,
        params,
        fps,
        fps_default: s.fps.is_none(),
        scale,
        units,
        threads,
        derive: s.derive_velocity,
        stats: s.stats.clone(),
        settings_text: format!(
            "{}# frames = {}\n",
            s.to_toml(),
            crate::sequence::ranges(&frame_numbers)
        ),
        checkpoint,
        fingerprint: fp,
        spacing,
        spacing_frame: sampled_from,
        gravity,
        unchecked,
    })
}

/// Below this fraction of the particle spacing, a cell is refused: most
/// voxels between neighbouring particles would hold none, so nearly all of
/// the water reads as air (and the voxel keys soon leave their range).
const CELL_SPACING_MIN: f32 = 0.25;

/// A cell (m) under the measured `spacing` (m): warned about when under the
/// spacing, since the gaps between particles then read as air and bubbles
/// are born in them by the hundred thousand; refused under
/// [`CELL_SPACING_MIN`] of it, where nothing sensible can follow. Said in
/// file units (`scale` metres each), before any frame is stepped.
///
/// # Errors
/// [`RunError::CellUnderSpacing`] for a cell too small to see water.
fn check_cell(cell: f32, spacing: Option<f32>, scale: f32) -> Result<(), RunError> {
    let Some(spacing) = spacing else {
        return Ok(());
    };
    if cell < CELL_SPACING_MIN * spacing {
        return Err(RunError::CellUnderSpacing {
            cell: cell / scale,
            spacing: spacing / scale,
        });
    }
    if cell < spacing {
        say!(
            "warning: --cell-size {} is under the particle spacing {}: the gaps between particles read as air, so trapped air is found nearly everywhere and bubbles flood the water",
            cell / scale,
            spacing / scale
        );
        say!(
            "  hint: give a cell of at least the spacing; twice the spacing (the default) sees the water as one body"
        );
    }
    Ok(())
}

/// Sub-grid entrainment measures jets by the cache's velocities: with
/// velocities derived from positions (`--derive-velocity`), which lag half
/// a frame and smooth the jump where a jet meets the pool, it is warned
/// about and turned off.
fn check_entrainment(params: &mut Params, derived: bool) {
    if params.entrainment == aerate_core::Entrainment::Off || !derived {
        return;
    }
    params.entrainment = aerate_core::Entrainment::Off;
    say!(
        "warning: --entrainment plunging is off: it measures each jet by the cache's own velocities, and these are derived from positions (--derive-velocity), which lag half a frame and smooth the jump where a jet meets the pool"
    );
    say!("  hint: export the solver's velocity attribute with the cache");
}

/// The frame rate (24 by default) and the scale to metres (1 by default),
/// each refused when not a positive number.
fn fps_and_scale(s: &Settings) -> Result<(f32, f32), RunError> {
    let fps = s.fps.unwrap_or_else(|| default_number("fps"));
    if !(fps.is_finite() && fps > 0.0) {
        return Err(RunError::Fps(fps));
    }
    let scale = s.scale.unwrap_or_else(|| default_number("scale"));
    if !(scale.is_finite() && scale > 0.0) {
        return Err(RunError::Scale(scale));
    }
    Ok((fps, scale))
}

/// The frames read to choose the defaults: [`SAMPLE_FRAMES`] across the
/// whole sequence for the auto bounds (`auto_bounds`), only its first for
/// the spacing alone, none when the settings give both.
fn samples_for_defaults(
    s: &Settings,
    auto_bounds: bool,
    whole: &Sequence,
    units: super::Units,
) -> Result<Samples, RunError> {
    let need_spacing = s.cell_size.is_none() || s.radius_min.is_none() || s.radius_max.is_none();
    if !(auto_bounds || need_spacing) {
        return Ok(Samples {
            kept: Vec::new(),
            bounds: None,
            count: 0,
        });
    }
    let count = if auto_bounds { SAMPLE_FRAMES } else { 1 };
    sample_frames(whole, count, units)
}

/// The output folder (of the first frame's file) and the checkpoint in it:
/// one checkpoint per output pattern, so `b_####.vtk` and `b_####.ply` in
/// one folder are two runs.
fn checkpoint_path(out: &Pattern, first_frame: i64) -> (PathBuf, PathBuf) {
    let dir = out
        .path(first_frame)
        .parent()
        .map(Path::to_path_buf)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("."));
    let stem: String = Path::new(&out.prefix)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let checkpoint = dir.join(format!(".{stem}{}.aerate-resume", out.suffix));
    (dir, checkpoint)
}

/// Says (even with `--quiet`) when the cache's fall disagrees with the up
/// axis, or looks like another frame rate. A flag given is never changed.
fn gravity_warnings(fall: &Fall, up_given: bool, up: UpAxis, fps: f32, scale: f32) {
    let (g, a, b) = fall;
    let name = ["X", "Y", "Z"][g.axis];
    let detected_up = match (g.axis, g.down_is_negative) {
        (1, true) => Some(UpAxis::Y),
        (2, true) => Some(UpAxis::Z),
        _ => None,
    };
    if detected_up != Some(up) {
        let sign = if g.down_is_negative { "-" } else { "+" };
        let given = if up_given { "given" } else { "the default" };
        say!(
            "warning: the water falls along {sign}{name} ({:.1} m/s^2 between frames {a} and {b}), but the up axis is {up:?} ({given})",
            g.magnitude
        );
        if let Some(d) = detected_up {
            say!("  hint: --up {}", format!("{d:?}").to_lowercase());
        } else {
            say!("  hint: aerate's up axis is +Y or +Z; turn the cache so that one of them is up");
        }
    }
    if !g.rate_checked {
        return;
    }
    if let Some(k) = g.scale_slip() {
        let right = g.right_scale(scale, k);
        say!(
            "warning: falling water accelerates at {:.*} m/s^2 with --scale {scale}: {}x g, as if the units were off; at --scale {right} it would be 9.8",
            if g.magnitude < 1.0 { 3 } else { 1 },
            g.magnitude,
            10f32.powi(k)
        );
        say!(
            "  hint: --scale is metres per file unit: 1 for a cache in metres, 0.01 for centimetres"
        );
        return;
    }
    let plausible = g.plausible_fps(fps);
    let tol = crate::gravity::FPS_TOLERANCE;
    if !((1.0 - tol)..=(1.0 + tol)).contains(&(plausible / fps)) {
        say!(
            "warning: falling water accelerates at {:.1} m/s^2 at {fps} fps; at {:.0} fps it would be 9.81",
            g.magnitude,
            plausible
        );
        say!("  hint: give the cache's frame rate with --fps (or its units with --scale)");
    }
}

/// `p` with its folder made canonical (the file itself need not exist), so
/// that two spellings of one place compare equal; `None` when the folder
/// does not exist.
fn real(p: &Path) -> Option<PathBuf> {
    let name = p.file_name()?;
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Some(fs::canonicalize(dir).ok()?.join(name))
}

/// An output that would replace an input frame is refused (a typo in `-o`
/// would otherwise overwrite the water cache with bubbles).
fn refuse_overwriting_the_input(seq: &Sequence, out: &Pattern) -> Result<(), RunError> {
    for f in &seq.frames {
        let target = out.path(f.frame);
        if real(&target).is_some_and(|t| Some(t) == real(&f.path)) {
            return Err(RunError::OutputIsInput {
                frame: f.frame,
                path: f.path.clone(),
            });
        }
    }
    Ok(())
}

/// An output whose files the input pattern would match is refused: the next
/// run would read bubbles as water, or find two files for a frame (a `{}`
/// input takes the `0001` of a `####` output beside it).
fn refuse_joining_the_input(seq: &Sequence, out: &Pattern) -> Result<(), RunError> {
    let (Some(input), Some(first)) = (&seq.pattern, seq.frames.first()) else {
        return Ok(());
    };
    let target = out.path(first.frame);
    let (Some(to), Some(from)) = (real(&target), real(&first.path)) else {
        return Ok(());
    };
    let name = to.file_name().map(|n| n.to_string_lossy().into_owned());
    if to.parent() == from.parent() && name.is_some_and(|n| input.frame_of(&n).is_some()) {
        return Err(RunError::OutputJoinsInput {
            output: target,
            input: format!("{}{{}}{}", input.prefix, input.suffix),
        });
    }
    Ok(())
}

impl Plan {
    /// Where the settings of the run that wrote the checkpoint are kept:
    /// the checkpoint's name, `.aerate-settings` for `.aerate-resume`.
    pub(super) fn settings_path(&self) -> PathBuf {
        self.checkpoint.with_extension("aerate-settings")
    }

    /// Saves [`Plan::settings_text`] beside the checkpoint (a fresh run's).
    pub(super) fn save_settings(&self) -> Result<(), RunError> {
        crate::io::write_atomic(&self.settings_path(), self.settings_text.as_bytes()).map_err(|e| {
            RunError::OutputDir {
                dir: self.dir.clone(),
                source: std::io::Error::other(e.to_string()),
            }
        })
    }

    /// What differs between the saved settings and this run's, key by key
    /// (`None` without saved settings, or when none differs).
    pub(super) fn changed_settings(&self) -> Option<String> {
        let saved = fs::read_to_string(self.settings_path()).ok()?;
        let lines = |t: &str| -> std::collections::BTreeMap<String, String> {
            t.lines()
                .filter_map(|l| {
                    let l = l.trim_start_matches("# ");
                    let (k, v) = l.split_once(" = ")?;
                    Some((k.trim().to_owned(), v.trim().to_owned()))
                })
                .collect()
        };
        let (was, now) = (lines(&saved), lines(&self.settings_text));
        let keys: std::collections::BTreeSet<&String> = was.keys().chain(now.keys()).collect();
        let changed: Vec<String> = keys
            .into_iter()
            .filter(|k| was.get(*k) != now.get(*k))
            .map(|k| {
                let show = |v: Option<&String>| v.map_or("not given".to_owned(), Clone::clone);
                format!("{k} {} (was {})", show(now.get(k)), show(was.get(k)))
            })
            .collect();
        (!changed.is_empty()).then(|| changed.join(", "))
    }

    /// Creates the output directory, and removes the temporary files that a
    /// run killed mid-write left for this run's outputs and checkpoint
    /// (never a partial frame under a real name: those are whole). With
    /// `overwrite`, removes every file of the output pattern and the
    /// checkpoint first; without it, refuses a pattern that holds frames this
    /// run does not write.
    pub(super) fn prepare_output_dir(&self, overwrite: bool) -> Result<(), RunError> {
        fs::create_dir_all(&self.dir).map_err(|source| RunError::OutputDir {
            dir: self.dir.clone(),
            source,
        })?;
        let entries = fs::read_dir(&self.dir).map_err(|source| RunError::OutputDir {
            dir: self.dir.clone(),
            source,
        })?;
        let ours: std::collections::HashSet<i64> = self.frames.iter().map(|f| f.frame).collect();
        let (mut files, mut stale) = (Vec::new(), Vec::new());
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let Some(frame) = self.out.frame_of(&name) else {
                continue;
            };
            let path = entry.path();
            if !path.is_file() {
                continue;
            }
            if !ours.contains(&frame) {
                stale.push((frame, path.clone()));
            }
            files.push(path);
        }
        if overwrite {
            for path in files
                .iter()
                .chain([&self.checkpoint, &self.settings_path()])
            {
                match fs::remove_file(path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(RunError::OutputDir {
                            dir: self.dir.clone(),
                            source: e,
                        });
                    }
                    _ => {}
                }
            }
        } else if !stale.is_empty() {
            stale.sort();
            let frames: Vec<i64> = stale.iter().map(|s| s.0).collect();
            return Err(RunError::StaleOutputs {
                example: stale[0].1.clone(),
                frames: crate::sequence::ranges(&frames),
                files: files.len(),
            });
        }
        let outputs = self.frames.iter().map(|f| self.out.path(f.frame));
        let kept = [self.checkpoint.clone(), self.settings_path()];
        io::remove_stale_temporaries(&self.dir, outputs.chain(kept));
        Ok(())
    }
}

/// The water's bounding box over the sampled frames, padded by half a
/// spacing.
fn padded_bounds(bounds: Option<Aabb>, spacing: Option<f32>, params: &Params) -> Option<Aabb> {
    bounds.map(|b| {
        // The particles' centres sit about half a spacing from the
        // walls: pad by that, and not more, or the voxels just past
        // the water (under the floor) would count as air under water.
        let pad = Vec3::splat(spacing.map_or(0.25 * params.cell_size, |sp| 0.5 * sp));
        let mut b = Aabb::new(b.min - pad, b.max + pad);
        if let Some(a) = params.flat_axis() {
            // 2D bubbles live at the grid origin's depth.
            b.min[a] = b.min[a].min(params.grid_origin[a]);
            b.max[a] = b.max[a].max(params.grid_origin[a]);
        }
        b
    })
}
