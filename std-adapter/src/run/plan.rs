//! The plan of a run: everything decided before the first step.

use std::fs;
use std::path::{Path, PathBuf};

use aerate_core::{
    Aabb, Dimension, Emission, Motion, Params, Purity, RadiusDistribution, Shape, Surface, UpAxis,
    Vec3, estimate_spacing,
};

use super::RunError;
use super::sample::{
    Fall, Prefetched, SAMPLE_FRAMES, Samples, detect_gravity, prefetch, sample_frames,
};
use crate::io::{self, Format};
use crate::sequence::{FrameFile, FrameRange, Pattern, Sequence};
use crate::settings::{
    EmissionChoice, MotionChoice, PurityChoice, RadiiChoice, Settings, SettingsError, ShapeChoice,
    SurfaceChoice, UpChoice, parse_vec3,
};

/// Everything a run decided before its first step.
#[derive(Debug)]
pub(super) struct Plan {
    /// The outputs' directory (the checkpoint's too).
    pub(super) dir: PathBuf,
    pub(super) frames: Vec<FrameFile>,
    pub(super) out: Pattern,
    pub(super) format: Format,
    pub(super) params: Params,
    pub(super) fps: f32,
    pub(super) scale: f32,
    /// How the frames' file units become metres (the scale, and a Mantaflow
    /// domain).
    pub(super) units: super::Units,
    pub(super) threads: usize,
    pub(super) derive: bool,
    pub(super) stats: Option<PathBuf>,
    pub(super) checkpoint: PathBuf,
    pub(super) fingerprint: u64,
    pub(super) spacing: Option<f32>,
    /// The frame the spacing was measured on.
    pub(super) spacing_frame: i64,
    /// The free fall seen between the sequence's first two frames, and
    /// their numbers.
    pub(super) gravity: Option<Fall>,
    /// Frames the plan read (to sample the bounds, the spacing, the fall)
    /// that the run steps: by index in `frames`, with their file hashes, so
    /// the run does not read them again (within
    /// [`PREFETCH_BYTES`](super::sample::PREFETCH_BYTES)).
    pub(super) prefetched: Vec<Prefetched>,
}

/// FNV-1a over a canonical description of everything that shapes the output.
fn fingerprint(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

pub(super) fn plan(s: &Settings, quiet: bool) -> Result<Plan, RunError> {
    let input = s.input.clone().ok_or(RunError::NoInput)?;
    let output = s.output.clone().ok_or(RunError::NoOutput)?;
    let out = Pattern::parse(&output).ok_or_else(|| RunError::NoPlaceholder {
        output: output.clone(),
    })?;
    let Some(format) = Format::for_output(Path::new(&output), s.ascii, s.big_endian) else {
        return Err(RunError::UnknownExtension { output });
    };
    let range = FrameRange::parse_opt(s.frames.as_deref()).map_err(RunError::Frames)?;
    let seq = Sequence::find(&input, range).map_err(RunError::Sequence)?;
    let gaps = seq.gaps();
    if !gaps.is_empty() && !quiet {
        eprintln!(
            "note: {} frame(s) missing from the input: {}; the time still follows the frame numbers",
            gaps.len(),
            crate::sequence::ranges(&gaps)
        );
    }
    refuse_overwriting_the_input(&seq, &out)?;
    let fps = s.fps.unwrap_or(24.0);
    if !(fps.is_finite() && fps > 0.0) {
        return Err(RunError::Fps(fps));
    }
    let scale = s.scale.unwrap_or(1.0);
    if !(scale.is_finite() && scale > 0.0) {
        return Err(RunError::Scale(scale));
    }
    let units = super::Units {
        scale,
        uni: uni_domain(s)?,
    };
    // Spacing and bounds come from the whole sequence, whatever `--frames`
    // picks, so a part of a run chooses the same defaults as the whole run:
    // the bounds over frames sampled across it, the spacing on its first
    // frame. (A settled SPH fluid is a few percent denser than the lattice
    // it starts from; voxels sized from the settled spacing show sampling
    // holes along walls as air, until water is classified by coverage.)
    let auto_bounds = s.bounds.as_deref().unwrap_or("auto") == "auto";
    let need_spacing = s.cell_size.is_none() || s.radius_min.is_none() || s.radius_max.is_none();
    let whole = Sequence::find(&input, FrameRange::default()).map_err(RunError::Sequence)?;
    let samples = if auto_bounds || need_spacing {
        // Only the first frame when only the spacing is wanted.
        let count = if auto_bounds { SAMPLE_FRAMES } else { 1 };
        sample_frames(&whole, count, units)?
    } else {
        Samples {
            kept: Vec::new(),
            bounds: None,
            count: 0,
        }
    };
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
    let (gravity, second) = detect_gravity(&whole, &samples.kept, units, fps);
    if let Some((g, ..)) = &gravity {
        gravity_warnings(g, s.up.is_some(), params.up, fps);
    }
    let mut sampled = samples.kept;
    if let Some(second) = second {
        // The sequence's second frame, read to see the fall.
        let at = sampled.partition_point(|(f, _, _)| *f < second.0);
        sampled.insert(at, second);
    }
    params.validate().map_err(RunError::Params)?;
    let threads = s.threads.unwrap_or(0);
    let dir = out
        .path(seq.frames[0].frame)
        .parent()
        .map(Path::to_path_buf)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| PathBuf::from("."));
    let stem: String = Path::new(&out.prefix)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // One checkpoint per output pattern: `b_####.vtk` and `b_####.ply` in
    // one folder are two runs.
    let checkpoint = dir.join(format!(".{stem}{}.aerate-resume", out.suffix));
    let fp = fingerprint(&format!(
        "{input}|{output}|{format:?}|{params:?}|{fps}|{scale}|{}|{:?}{}",
        s.derive_velocity,
        seq.frames.iter().map(|f| f.frame).collect::<Vec<_>>(),
        // Only a Mantaflow domain adds to it (older checkpoints stay valid).
        units.uni.map(|d| format!("|{d:?}")).unwrap_or_default()
    ));
    let prefetched = prefetch(&seq.frames, sampled);
    Ok(Plan {
        dir,
        prefetched,
        frames: seq.frames,
        out,
        format,
        params,
        fps,
        scale,
        units,
        threads,
        derive: s.derive_velocity,
        stats: s.stats.clone(),
        checkpoint,
        fingerprint: fp,
        spacing,
        spacing_frame: sampled_from,
        gravity,
    })
}

/// Says (even with `--quiet`) when the cache's fall disagrees with the up
/// axis, or looks like another frame rate. A flag given is never changed.
fn gravity_warnings(g: &crate::gravity::Gravity, up_given: bool, up: UpAxis, fps: f32) {
    let name = ["X", "Y", "Z"][g.axis];
    let detected_up = match (g.axis, g.down_is_negative) {
        (1, true) => Some(UpAxis::Y),
        (2, true) => Some(UpAxis::Z),
        _ => None,
    };
    if detected_up != Some(up) {
        let sign = if g.down_is_negative { "-" } else { "+" };
        let given = if up_given { "given" } else { "the default" };
        eprintln!(
            "warning: the water falls along {sign}{name} ({:.1} m/s^2 between the first two frames), but the up axis is {up:?} ({given})",
            g.magnitude
        );
        if let Some(d) = detected_up {
            eprintln!("  hint: --up {}", format!("{d:?}").to_lowercase());
        } else {
            eprintln!(
                "  hint: aerate's up axis is +Y or +Z; turn the cache so that one of them is up"
            );
        }
    }
    let plausible = g.plausible_fps(fps);
    if !(0.6..=1.6).contains(&(plausible / fps)) {
        eprintln!(
            "warning: falling water accelerates at {:.1} m/s^2 at {fps} fps; at {:.0} fps it would be 9.81",
            g.magnitude, plausible
        );
        eprintln!("  hint: give the cache's frame rate with --fps (or its units with --scale)");
    }
}

/// An output that would replace an input frame is refused (a typo in `-o`
/// would otherwise overwrite the water cache with bubbles).
fn refuse_overwriting_the_input(seq: &Sequence, out: &Pattern) -> Result<(), RunError> {
    let real = |p: &Path| -> Option<PathBuf> {
        let name = p.file_name()?;
        let dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        Some(fs::canonicalize(dir).ok()?.join(name))
    };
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

impl Plan {
    /// Creates the output directory, and removes the temporary files that a
    /// run killed mid-write left for this run's outputs and checkpoint
    /// (never a partial frame under a real name: those are whole).
    pub(super) fn prepare_output_dir(&self) -> Result<(), RunError> {
        fs::create_dir_all(&self.dir).map_err(|source| RunError::OutputDir {
            dir: self.dir.clone(),
            source,
        })?;
        let outputs = self.frames.iter().map(|f| self.out.path(f.frame));
        io::remove_stale_temporaries(&self.dir, outputs.chain([self.checkpoint.clone()]));
        Ok(())
    }
}

/// The engine's parameters from the settings, pure: the defaults follow
/// from the measured `spacing` (m), lengths are file units times `scale`.
/// `bounds = "auto"` is left to `aerate run` (it samples the frames): the
/// result has no bounds then.
///
/// # Errors
/// A setting of the wrong form, or no spacing and no `cell_size`.
pub fn to_params(
    s: &Settings,
    spacing: Option<f32>,
    scale: f32,
    first_frame: i64,
) -> Result<Params, RunError> {
    // The radii (and the cell, unless given) follow from the spacing.
    let mut params = match (s.cell_size, spacing) {
        (_, Some(sp)) => Params::from_spacing(sp).map_err(RunError::Spacing)?,
        (Some(_), None) => Params::default(),
        (None, None) => {
            return Err(RunError::NoSpacing {
                frame: first_frame,
                frames: 1,
            });
        }
    };
    params = params.for_dimension(if s.two_d {
        Dimension::Two
    } else {
        Dimension::Three
    });
    set_choices(s, &mut params);
    set_lengths(s, spacing, scale, &mut params)?;
    macro_rules! set {
        ($($f:ident),*) => { $( if let Some(v) = s.$f { params.$f = v; } )* };
    }
    set!(
        emit_water_above_min,
        isolated_dry_min,
        surface_dry_above_min,
        surface_water_below_min,
        burst_rate,
        rupture_thickness,
        buoyancy,
        buoyancy_water_min,
        max_bubbles,
        seed,
        walls_are_water,
        burst_in_surface_water,
        contact,
        escape,
        merge,
        separate,
        interpolate_velocity,
        foam,
        foam_lifetime
    );
    params.radius_distribution = radius_distribution(s, scale, &params);
    params.bounds = match s.bounds.as_deref().unwrap_or("auto") {
        "none" | "auto" => None,
        text => Some(explicit_bounds(text, scale)?),
    };
    Ok(params)
}

/// The enumerated settings, mapped to the engine's enums.
fn set_choices(s: &Settings, params: &mut Params) {
    params.up = match s.up.unwrap_or(UpChoice::Y) {
        UpChoice::Y => UpAxis::Y,
        UpChoice::Z => UpAxis::Z,
    };
    params.motion = match s.motion.unwrap_or(MotionChoice::Physical) {
        MotionChoice::Physical => Motion::Physical,
        MotionChoice::Paper => Motion::Paper,
    };
    params.emission = match s.emission.unwrap_or(EmissionChoice::Trapped) {
        EmissionChoice::Trapped => Emission::Trapped,
        EmissionChoice::Paper => Emission::Paper,
    };
    params.surface = match s.surface.unwrap_or(SurfaceChoice::Particles) {
        SurfaceChoice::Particles => Surface::Particles,
        SurfaceChoice::Paper => Surface::Paper,
    };
    params.purity = match s.purity.unwrap_or(PurityChoice::Contaminated) {
        PurityChoice::Contaminated => Purity::Contaminated,
        PurityChoice::Clean => Purity::Clean,
    };
    params.shape = match s.shape.unwrap_or(ShapeChoice::Box) {
        ShapeChoice::Box => Shape::Box,
        ShapeChoice::Cylinder => Shape::Cylinder,
    };
}

/// The lengths (file units times `scale`): cell size, grid origin, radii.
fn set_lengths(
    s: &Settings,
    spacing: Option<f32>,
    scale: f32,
    params: &mut Params,
) -> Result<(), RunError> {
    if let Some(h) = s.cell_size {
        params.cell_size = h * scale;
        if s.radius_min.is_none() && s.radius_max.is_none() && spacing.is_none() {
            params.radius_min = params.cell_size / 8.0;
            params.radius_max = params.cell_size / 2.0;
        }
        params.particle_radius = spacing.map_or(params.cell_size / 4.0, |sp| 0.5 * sp);
    }
    if let Some(r) = s.particle_radius {
        params.particle_radius = r * scale;
    }
    if let Some(o) = &s.grid_origin {
        let o = parse_vec3("--grid-origin", o).map_err(RunError::Setting)?;
        params.grid_origin = Vec3::from_array(o) * scale;
    }
    if let Some(r) = s.radius_min {
        params.radius_min = r * scale;
    }
    if let Some(r) = s.radius_max {
        params.radius_max = r * scale;
    }
    Ok(())
}

/// The radius distribution, over `params`' radius range.
fn radius_distribution(s: &Settings, scale: f32, params: &Params) -> RadiusDistribution {
    match s.radius_distribution.unwrap_or(RadiiChoice::Uniform) {
        RadiiChoice::Uniform => RadiusDistribution::Uniform,
        RadiiChoice::LogNormal => {
            let mut d =
                RadiusDistribution::log_normal_spanning(params.radius_min, params.radius_max);
            if let RadiusDistribution::LogNormal { median, sigma } = &mut d {
                if let Some(m) = s.radius_median {
                    *median = m * scale;
                }
                if let Some(g) = s.radius_sigma {
                    *sigma = g;
                }
            }
            d
        }
    }
}

/// `--uni-domain` and `--uni-time-scale`: a Mantaflow domain, in file units.
fn uni_domain(s: &Settings) -> Result<Option<crate::io::uni::Domain>, RunError> {
    let bad = |key: &str, message: String| {
        RunError::Setting(SettingsError::Value {
            key: key.into(),
            message,
        })
    };
    let time = s.uni_time_scale.unwrap_or(2.5);
    if !(time.is_finite() && time > 0.0) {
        return Err(bad(
            "uni_time_scale",
            format!("--uni-time-scale {time} must be a positive number"),
        ));
    }
    let Some(text) = s.uni_domain.as_deref() else {
        return Ok(None);
    };
    let v: Vec<f32> = text
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .unwrap_or_default();
    let [x0, y0, z0, x1, y1, z1] = v[..] else {
        return Err(bad(
            "uni_domain",
            format!("--uni-domain `{text}` must be six numbers, x0,y0,z0,x1,y1,z1"),
        ));
    };
    let (min, max) = ([x0, y0, z0], [x1, y1, z1]);
    if !(min.iter().chain(&max).all(|x| x.is_finite()) && (0..3).all(|a| max[a] > min[a])) {
        return Err(bad(
            "uni_domain",
            format!("--uni-domain `{text}`: each upper corner coordinate must exceed the lower"),
        ));
    }
    Ok(Some(crate::io::uni::Domain {
        min,
        max,
        time_units_per_second: time,
    }))
}

/// `--bounds x0,y0,z0,x1,y1,z1` (file units) in metres.
fn explicit_bounds(text: &str, scale: f32) -> Result<Aabb, RunError> {
    let bad = |message: String| {
        RunError::Setting(SettingsError::Value {
            key: "bounds".into(),
            message,
        })
    };
    let v: Vec<f32> = text
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            bad(format!(
                "--bounds `{text}` must be auto, none or x0,y0,z0,x1,y1,z1"
            ))
        })?;
    let [x0, y0, z0, x1, y1, z1] = v[..] else {
        return Err(bad(format!("--bounds `{text}` must have six numbers")));
    };
    Ok(Aabb::new(
        Vec3::new(x0, y0, z0) * scale,
        Vec3::new(x1, y1, z1) * scale,
    ))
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

/// The settings that give `params` back through [`to_params`] (at scale 1):
/// how the demo writes its replay config. Thresholds and rates that equal
/// the defaults are left out, so the file stays short.
#[must_use]
pub fn settings_of(params: &Params) -> Settings {
    let p = params;
    let base = Params::default().for_dimension(p.dimension);
    let differs = |a: u32, b: u32| (a != b).then_some(a);
    let (radius_distribution, radius_median, radius_sigma) = match p.radius_distribution {
        RadiusDistribution::Uniform => (None, None, None),
        RadiusDistribution::LogNormal { median, sigma } => {
            (Some(RadiiChoice::LogNormal), Some(median), Some(sigma))
        }
    };
    Settings {
        seed: Some(p.seed),
        two_d: p.dimension == Dimension::Two,
        up: (p.up != UpAxis::Y).then_some(UpChoice::Z),
        shape: Some(match p.shape {
            Shape::Box => ShapeChoice::Box,
            Shape::Cylinder => ShapeChoice::Cylinder,
        }),
        surface: Some(match p.surface {
            Surface::Particles => SurfaceChoice::Particles,
            Surface::Paper => SurfaceChoice::Paper,
        }),
        rupture_thickness: (p.rupture_thickness != base.rupture_thickness)
            .then_some(p.rupture_thickness),
        emission: Some(match p.emission {
            Emission::Trapped => EmissionChoice::Trapped,
            Emission::Paper => EmissionChoice::Paper,
        }),
        particle_radius: Some(p.particle_radius),
        motion: Some(match p.motion {
            Motion::Physical => MotionChoice::Physical,
            Motion::Paper => MotionChoice::Paper,
        }),
        purity: Some(match p.purity {
            Purity::Contaminated => PurityChoice::Contaminated,
            Purity::Clean => PurityChoice::Clean,
        }),
        cell_size: Some(p.cell_size),
        grid_origin: (p.grid_origin != Vec3::ZERO).then(|| {
            let o = p.grid_origin;
            format!("{:?},{:?},{:?}", o.x, o.y, o.z)
        }),
        radius_min: Some(p.radius_min),
        radius_max: Some(p.radius_max),
        radius_distribution,
        radius_median,
        radius_sigma,
        merge: Some(p.merge),
        separate: (p.separate != base.separate).then_some(p.separate),
        interpolate_velocity: Some(p.interpolate_velocity),
        foam: Some(p.foam),
        foam_lifetime: Some(p.foam_lifetime),
        emit_water_above_min: differs(p.emit_water_above_min, base.emit_water_above_min),
        isolated_dry_min: differs(p.isolated_dry_min, base.isolated_dry_min),
        surface_dry_above_min: differs(p.surface_dry_above_min, base.surface_dry_above_min),
        surface_water_below_min: differs(p.surface_water_below_min, base.surface_water_below_min),
        buoyancy_water_min: differs(p.buoyancy_water_min, base.buoyancy_water_min),
        burst_rate: (p.burst_rate != base.burst_rate).then_some(p.burst_rate),
        buoyancy: (p.buoyancy != base.buoyancy).then_some(p.buoyancy),
        walls_are_water: (p.walls_are_water != base.walls_are_water).then_some(p.walls_are_water),
        burst_in_surface_water: (p.burst_in_surface_water != base.burst_in_surface_water)
            .then_some(p.burst_in_surface_water),
        max_bubbles: (p.max_bubbles != base.max_bubbles).then_some(p.max_bubbles),
        contact: (p.contact != base.contact).then_some(p.contact),
        escape: (p.escape != base.escape).then_some(p.escape),
        bounds: Some(match p.bounds {
            None => "none".to_owned(),
            Some(b) => format!(
                "{:?},{:?},{:?},{:?},{:?},{:?}",
                b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z
            ),
        }),
        ..Settings::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parameters with every switch away from its default, and the default.
    fn cases() -> Vec<Params> {
        let mut odd = Params::from_spacing(0.013)
            .unwrap()
            .for_dimension(Dimension::Two);
        odd.up = UpAxis::Z;
        odd.shape = Shape::Cylinder;
        odd.motion = Motion::Paper;
        odd.purity = Purity::Clean;
        odd.grid_origin = Vec3::new(0.1, -0.25, 3.0);
        odd.radius_distribution =
            RadiusDistribution::log_normal_spanning(odd.radius_min, odd.radius_max);
        odd.merge = true;
        odd.interpolate_velocity = true;
        odd.foam = true;
        odd.foam_lifetime = 0.7;
        odd.emit_water_above_min = 3;
        odd.isolated_dry_min = 8;
        odd.surface_dry_above_min = 1;
        odd.surface_water_below_min = 3;
        odd.buoyancy_water_min = 5;
        odd.burst_rate = 3.5;
        odd.buoyancy = 7.25;
        odd.walls_are_water = false;
        odd.burst_in_surface_water = false;
        odd.contact = false;
        odd.escape = false;
        odd.max_bubbles = 1234;
        odd.seed = 99;
        odd.bounds = Some(Aabb::new(
            Vec3::new(-1.0, 0.0, -0.3),
            Vec3::new(1.0, 2.5, 0.3),
        ));
        let plain = Params::from_spacing(0.04).unwrap();
        vec![odd, plain]
    }

    #[test]
    fn settings_of_params_give_the_params_back_through_toml() {
        for p in cases() {
            let text = settings_of(&p).to_toml();
            let s = Settings::from_toml(&text).unwrap();
            let back = to_params(&s, Some(0.5), 1.0, 1).unwrap();
            assert_eq!(back, p, "{text}");
        }
    }
}
