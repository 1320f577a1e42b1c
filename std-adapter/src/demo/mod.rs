//! `aerate demo`: water poured into a glass, bubbles, and pictures.
//!
//! The liquid comes from a small position-based-fluids solver ([`pbf`]): a
//! jet pours into a glass that holds a shallow pool. The bubble engine runs
//! inside the solver's frame loop ("live mode", as an engine would embed
//! it). The demo writes the water cache (so `aerate run` can redo the
//! bubbles afterwards, the post-process use case, which gives the same
//! bytes), the bubble cache, the stats, and pictures.

pub mod pbf;

use std::path::{Path, PathBuf};
use std::time::Instant;

use aerate_core::{
    Aabb, BubbleSim, Dimension, Params, RadiusDistribution, Shape, Vec3, WaterFrame,
};

use crate::io::{self, Format, PointCloud};
use crate::water::bubble_cloud;
use pbf::{Fluid, Glass, Jet};

mod error;

pub use error::DemoError;

/// The demo's scene: a glass, a pool in it and a jet above it.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Particle spacing (m).
    pub spacing: f32,
    /// The 2D variant (a slot one particle thick).
    pub two_d: bool,
    /// The fluid, filled and with its jet.
    pub fluid: Fluid,
}

impl Scene {
    /// The pour: a glass 0.4 m across and 0.45 m tall (3D: a cylinder; 2D:
    /// a slot) holding 8 cm of water, and a jet from a nozzle 0.3 m above
    /// its floor at 1.5 m/s (3D: radius 4 cm; 2D: half width 1 cm), for
    /// 0.2 s of every 0.3 s from 0.1 s to 3.1 s, like a bottle that glugs:
    /// each slug that lands traps air. The jet leaves fast so that gravity
    /// does not stretch a slug into separate slices. In 2D the
    /// spacing is halved, so that the slot holds a few thousand particles.
    #[must_use]
    pub fn pour(spacing: f32, two_d: bool) -> Self {
        let s = if two_d { 0.5 * spacing } else { spacing };
        let glass = Glass {
            radius: 0.2,
            height: 0.45,
            centre: [0.2, if two_d { 0.0 } else { 0.2 }],
        };
        let jet = Jet {
            nozzle: Vec3::new(glass.centre[0], 0.3, glass.centre[1]),
            radius: if two_d { 0.01 } else { 0.04 },
            speed: 1.5,
            during: [0.1, 3.1],
            pulse: [0.3, 0.2],
        };
        let mut fluid = Fluid::new(glass, Some(jet), pbf::Settings::new(s, two_d));
        fluid.fill(0.08);
        // The filled lattice compacts as it melts: let it settle first, so
        // that frame 1 is water at rest.
        fluid.settle(1.0, 1.0 / FPS);
        Self {
            spacing: s,
            two_d,
            fluid,
        }
    }

    /// The box the bubbles live in: the glass's bounding box up to its rim.
    #[must_use]
    pub fn container(&self) -> Aabb {
        let g = self.fluid.glass;
        let (cx, cz) = (g.centre[0], g.centre[1]);
        if self.two_d {
            Aabb::new(
                Vec3::new(cx - g.radius, 0.0, -self.spacing),
                Vec3::new(cx + g.radius, g.height, self.spacing),
            )
        } else {
            Aabb::new(
                Vec3::new(cx - g.radius, 0.0, cz - g.radius),
                Vec3::new(cx + g.radius, g.height, cz + g.radius),
            )
        }
    }
}

/// Options of `aerate demo`.
#[derive(Clone, Debug, clap::Args)]
pub struct DemoArgs {
    /// Where everything goes.
    #[arg(
        short = 'o',
        long = "output",
        visible_alias = "out",
        default_value = "aerate-demo"
    )]
    pub out: PathBuf,
    /// Frames to simulate (at 24 frames per second).
    #[arg(long, default_value_t = 96)]
    pub frames: u32,
    /// Particle spacing of the 3D scene (m); the 2D scene uses half.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub spacing: f32,
    /// The 2D scene (a slot one particle thick) with the 2D method.
    #[arg(long = "2d")]
    pub two_d: bool,
    /// Seed of the bubble engine.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Skip the pictures.
    #[arg(long)]
    pub no_render: bool,
    /// Print only where things went.
    #[arg(short, long)]
    pub quiet: bool,
}

/// The spacings the demo's glass can be filled at (m): from 8 particles
/// across the glass's radius to about 160,000 particles in all.
const SPACING_RANGE: std::ops::RangeInclusive<f32> = 0.004..=0.04;

/// Refuses settings the demo cannot run (before any work).
fn check_args(args: &DemoArgs) -> Result<(), DemoError> {
    if !SPACING_RANGE.contains(&args.spacing) {
        return Err(DemoError::Spacing {
            spacing: args.spacing,
            range: SPACING_RANGE,
        });
    }
    if !(1..=100_000).contains(&args.frames) {
        return Err(DemoError::Frames(args.frames));
    }
    Ok(())
}

/// Frames per second of the demo.
pub const FPS: f32 = 24.0;

/// The bubble parameters of the demo (live and replayed alike).
#[must_use]
pub fn bubble_params(scene: &Scene, seed: u64) -> Params {
    let dim = if scene.two_d {
        Dimension::Two
    } else {
        Dimension::Three
    };
    let mut p = Params::from_spacing(scene.spacing)
        .expect("the demo's spacing is valid")
        .for_dimension(dim);
    p.bounds = Some(scene.container());
    // The glass: bubbles stay inside it and its wall counts as water.
    p.shape = Shape::Cylinder;
    p.seed = seed;
    // The physically based options: many small bubbles and few large ones,
    // merging, and velocities smooth across voxel borders.
    p.radius_distribution = RadiusDistribution::log_normal_spanning(p.radius_min, p.radius_max);
    p.merge = true;
    p.interpolate_velocity = true;
    p.foam = true;
    p.foam_lifetime = 1.5;
    p
}

/// The `aerate run` config that redoes the demo's bubbles from its water
/// cache: the demo's parameters through `run::settings_of`, the inverse of
/// what `aerate run` does with a config.
#[must_use]
pub fn replay_config(p: &Params, water: &str, bubbles: &str) -> String {
    let settings = crate::settings::Settings {
        input: Some(water.to_owned()),
        output: Some(bubbles.to_owned()),
        fps: Some(FPS),
        ..crate::run::settings_of(p)
    };
    format!(
        "# Redo the demo's bubbles from its water cache: aerate run --config aerate.toml\n# (paths are relative to this file's folder)\n{}",
        settings.to_toml()
    )
}

fn water_cloud(f: &Fluid) -> PointCloud {
    let mut c = PointCloud {
        positions: f.x.iter().map(|p| p.to_array()).collect(),
        attributes: Vec::new(),
    };
    c.push_float("v", 3, f.v.iter().flat_map(|v| v.to_array()).collect());
    c.push_int("id", 1, f.id.iter().map(|&i| i64::from(i)).collect());
    c
}

/// Runs the demo; returns the output directory's main files.
///
/// # Errors
/// Settings out of range, a file that cannot be written.
pub fn demo(args: &DemoArgs) -> Result<(), DemoError> {
    check_args(args)?;
    let started = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| DemoError::Threads(e.to_string()))?;
    pool.install(|| demo_in_pool(args, started))
}

/// Where the demo writes: the caches' patterns and the pictures' folder.
struct Outputs {
    water: String,
    bubbles: String,
    pictures: PathBuf,
}

/// What the frames of a pour add up to.
#[derive(Default)]
struct Tally {
    /// Seconds in the liquid solver and in the bubble engine.
    solver_s: f64,
    bubble_s: f64,
    /// Most bubbles alive in a frame.
    peak: u64,
    /// The worst mean and maximum density over the frames (of rest).
    density_mean: f32,
    density_max: f32,
    /// The stats CSV.
    stats: String,
}

fn demo_in_pool(args: &DemoArgs, started: Instant) -> Result<(), DemoError> {
    let out = &args.out;
    let (wdir, bdir, pdir) = (out.join("water"), out.join("bubbles"), out.join("pictures"));
    for d in [&wdir, &bdir, &pdir] {
        std::fs::create_dir_all(d).map_err(|source| DemoError::Folder {
            path: d.clone(),
            source,
        })?;
    }
    let outputs = Outputs {
        water: water_pattern(out),
        bubbles: format!("{}/bubbles_####.bgeo", bdir.display()),
        pictures: pdir,
    };
    let mut scene = Scene::pour(args.spacing, args.two_d);
    let params = bubble_params(&scene, args.seed);
    if !args.quiet {
        eprintln!(
            "aerate demo: water poured into a glass ({}, spacing {} m, {} particles at the start), {} frames at {FPS} fps",
            if args.two_d { "2D" } else { "3D" },
            scene.spacing,
            scene.fluid.len(),
            args.frames
        );
    }
    let (n0, h0) = (scene.fluid.len(), scene.fluid.surface());
    let tally = pour(args, &mut scene, &params, &outputs)?;
    let stats_path = out.join("stats.csv");
    io::write_atomic(&stats_path, tally.stats.as_bytes())?;
    let config_path = out.join("aerate.toml");
    io::write_atomic(
        &config_path,
        // Paths relative to the config file's folder, so the file works from
        // anywhere (and the folder can be moved).
        replay_config(&params, "water/water_####.bgeo", "replay/bubbles_####.bgeo").as_bytes(),
    )?;
    let mut pictures = None;
    if !args.no_render {
        let t = Instant::now();
        let r = crate::render::render(
            &outputs.water,
            Some(&outputs.bubbles),
            &outputs.pictures,
            crate::sequence::FrameRange::default(),
            480,
            aerate_core::UpAxis::Y,
        )?;
        crate::render::plot(&stats_path, &outputs.pictures.join("stats.png"))?;
        pictures = Some((r, t.elapsed().as_secs_f64()));
    }
    let Tally {
        solver_s,
        bubble_s,
        peak,
        density_mean,
        density_max,
        ..
    } = tally;
    println!(
        "aerate demo done in {:.1} s (liquid {solver_s:.1} s, bubbles {bubble_s:.2} s)",
        started.elapsed().as_secs_f64()
    );
    println!(
        "  water:    {} ({} particles at the end; density at most {density_mean:.3} of rest on average, {density_max:.3} at worst)",
        outputs.water,
        scene.fluid.len()
    );
    // Volume: the glass has straight walls, so the surface should rise in
    // proportion to the particle count from the settled pool of frame 1.
    let expected = h0 * scene.fluid.len() as f32 / n0.max(1) as f32;
    let h = scene.fluid.surface();
    println!(
        "  volume:   surface {h:.4} m at the end; the settled pool ({h0:.4} m, {n0} particles) predicts {expected:.4} m ({:+.1}%)",
        (h / expected - 1.0) * 100.0
    );
    println!("  bubbles:  {} (at most {peak} alive)", outputs.bubbles);
    println!("  stats:    {}", stats_path.display());
    println!(
        "  replay:   aerate run --config {}   (same bubbles, from the water cache)",
        config_path.display()
    );
    if let Some((r, secs)) = pictures {
        let pdir = &outputs.pictures;
        println!(
            "  pictures: {} frames in {} ({secs:.1} s)",
            r.frames.len(),
            pdir.display()
        );
        if let (Some(sheet), Some(gif)) = (r.sheet, r.gif) {
            println!("            {} and {}", sheet.display(), gif.display());
        }
        println!("            {}", pdir.join("stats.png").display());
    }
    Ok(())
}

/// The pour's frames: the liquid solver's step, the bubble engine's step in
/// its loop (live mode), and both caches written.
fn pour(
    args: &DemoArgs,
    scene: &mut Scene,
    params: &Params,
    outputs: &Outputs,
) -> Result<Tally, DemoError> {
    let engine = |e: &dyn std::fmt::Display| DemoError::Engine(e.to_string());
    let mut sim = BubbleSim::new(params.clone()).map_err(|e| engine(&e))?;
    let wpat = crate::sequence::Pattern::parse(&outputs.water).expect("has ####");
    let bpat = crate::sequence::Pattern::parse(&outputs.bubbles).expect("has ####");
    let mut tally = Tally {
        stats: String::from(crate::stats::STATS_HEADER),
        ..Tally::default()
    };
    let dt = 1.0 / FPS;
    for f in 1..=i64::from(args.frames) {
        let t = Instant::now();
        let fs = scene.fluid.step_frame(dt);
        tally.solver_s += t.elapsed().as_secs_f64();
        tally.density_mean = tally.density_mean.max(fs.mean_density);
        tally.density_max = tally.density_max.max(fs.max_density);
        let t = Instant::now();
        let water = WaterFrame::try_new(&scene.fluid.x, &scene.fluid.v).map_err(|e| engine(&e))?;
        let s = sim.step(&water, dt).map_err(|e| engine(&e))?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        tally.bubble_s += ms / 1e3;
        tally.peak = tally.peak.max(s.alive);
        io::write(
            &wpat.path(f),
            Format::Bgeo { gzip: false },
            &water_cloud(&scene.fluid),
        )?;
        io::write(
            &bpat.path(f),
            Format::Bgeo { gzip: false },
            &bubble_cloud(sim.bubbles(), Format::Bgeo { gzip: false }, 1.0),
        )?;
        tally
            .stats
            .push_str(&crate::stats::stats_row(f, f as f32 / FPS, &s, ms));
        if !args.quiet && (f % 10 == 0 || f == i64::from(args.frames)) {
            let foam_alive = sim.bubbles().foams().iter().filter(|&&x| x).count() as u64;
            eprintln!(
                "  frame {f:>4}: {:>6} water, {:>5} bubbles and {} foam ({} emitted, {} burst, {} to foam this frame), {} substeps, density {:.3} mean / {:.3} max",
                scene.fluid.len(),
                s.alive - foam_alive,
                foam_alive,
                s.emitted,
                s.burst,
                s.foamed,
                fs.substeps,
                fs.mean_density,
                fs.max_density
            );
        }
    }
    Ok(tally)
}

/// The water cache pattern the demo writes under `out`.
#[must_use]
pub fn water_pattern(out: &Path) -> String {
    format!("{}/water/water_####.bgeo", out.display())
}
