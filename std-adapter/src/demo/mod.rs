//! `aerate demo`: the bubble engine on the built-in scene, with pictures.
//!
//! The scene ([`crate::scene::DropScene`]) drops a ball of water into a pool.
//! It is kinematic (particles follow set paths), not a fluid solver; a
//! position-based-fluids solver for a pour into a glass is issue 5's next
//! step. The bubble engine runs inside the scene's frame loop ("live
//! mode", as an engine would embed it). The demo writes the water cache (so
//! `aerate run` can redo the bubbles afterwards, the post-process use case,
//! which gives the same bytes), the bubble cache, the stats, and pictures.

use std::path::{Path, PathBuf};
use std::time::Instant;

use aerate_core::{BubbleSim, Dimension, Params, Vec3, WaterFrame};

use crate::io::{self, Format, PointCloud};
use crate::scene::DropScene;
use crate::water::bubble_cloud;

/// Options of `aerate demo`.
#[derive(Clone, Debug, clap::Args)]
pub struct DemoArgs {
    /// Where everything goes.
    #[arg(long, default_value = "aerate-demo")]
    pub out: PathBuf,
    /// Frames to simulate (at 24 frames per second).
    #[arg(long, default_value_t = 48)]
    pub frames: u32,
    /// Particle spacing of the scene (m).
    #[arg(long, default_value_t = 0.01)]
    pub spacing: f32,
    /// The 2D scene (one particle layer) with the 2D method.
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

/// Frames per second of the demo.
pub const FPS: f32 = 24.0;

/// The bubble parameters of the demo (live and replayed alike).
#[must_use]
pub fn bubble_params(scene: &DropScene, two_d: bool, seed: u64) -> Params {
    let dim = if two_d {
        Dimension::Two
    } else {
        Dimension::Three
    };
    let mut p = Params::from_spacing(scene.spacing)
        .expect("the demo's spacing is valid")
        .for_dimension(dim);
    p.bounds = Some(scene.container);
    p.seed = seed;
    p
}

/// The `aerate run` config that redoes the demo's bubbles from its water cache.
#[must_use]
pub fn replay_config(p: &Params, water: &str, bubbles: &str) -> String {
    let b = p.bounds.expect("the demo has a container");
    format!(
        "# Redo the demo's bubbles from its water cache: aerate run --config {}\n\
         input = \"{water}\"\noutput = \"{bubbles}\"\nfps = {FPS:?}\nseed = {}\ntwo_d = {}\n\
         cell_size = {:?}\nradius_min = {:?}\nradius_max = {:?}\nbounds = \"{:?},{:?},{:?},{:?},{:?},{:?}\"\n",
        "aerate.toml",
        p.seed,
        p.dimension == Dimension::Two,
        p.cell_size,
        p.radius_min,
        p.radius_max,
        b.min.x,
        b.min.y,
        b.min.z,
        b.max.x,
        b.max.y,
        b.max.z
    )
}

fn water_cloud(x: &[Vec3], v: &[Vec3]) -> PointCloud {
    let mut c = PointCloud {
        positions: x.iter().map(|p| p.to_array()).collect(),
        attributes: Vec::new(),
    };
    c.push_float("v", 3, v.iter().flat_map(|v| v.to_array()).collect());
    c.push_int("id", 1, (0..x.len() as i64).collect());
    c
}

/// Runs the demo; returns the output directory's main files.
///
/// # Errors
/// A file that cannot be written.
pub fn demo(args: &DemoArgs) -> Result<(), String> {
    let started = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| demo_in_pool(args, started))
}

fn demo_in_pool(args: &DemoArgs, started: Instant) -> Result<(), String> {
    let out = &args.out;
    let (wdir, bdir, pdir) = (out.join("water"), out.join("bubbles"), out.join("pictures"));
    for d in [&wdir, &bdir, &pdir] {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: cannot create: {e}", d.display()))?;
    }
    let scene = DropScene::new(args.spacing, args.two_d, args.seed);
    let params = bubble_params(&scene, args.two_d, args.seed);
    let mut sim = BubbleSim::new(params.clone()).map_err(|e| e.to_string())?;
    let water_pattern = format!("{}/water_####.bgeo", wdir.display());
    let bubble_pattern = format!("{}/bubbles_####.bgeo", bdir.display());
    let wpat = crate::sequence::Pattern::parse(&water_pattern).expect("has ####");
    let bpat = crate::sequence::Pattern::parse(&bubble_pattern).expect("has ####");
    let mut stats = String::from(crate::run::STATS_HEADER);
    if !args.quiet {
        eprintln!(
            "aerate demo: a ball of water dropped into a pool ({}, {} particles), {} frames at {FPS} fps",
            if args.two_d { "2D" } else { "3D" },
            scene.len(),
            args.frames
        );
    }
    let (mut x, mut v) = (Vec::new(), Vec::new());
    let mut solver_s = 0.0;
    let mut bubble_s = 0.0;
    let mut peak = 0;
    let dt = 1.0 / FPS;
    for f in 1..=i64::from(args.frames) {
        let t = Instant::now();
        scene.frame_into((f - 1) as f32 * dt, &mut x, &mut v);
        solver_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let water = WaterFrame::try_new(&x, &v).map_err(|e| e.to_string())?;
        let s = sim.step(&water, dt).map_err(|e| e.to_string())?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        bubble_s += ms / 1e3;
        peak = peak.max(s.alive);
        io::write(
            &wpat.path(f),
            Format::Bgeo { gzip: false },
            &water_cloud(&x, &v),
        )
        .map_err(|e| e.to_string())?;
        io::write(
            &bpat.path(f),
            Format::Bgeo { gzip: false },
            &bubble_cloud(sim.bubbles(), Format::Bgeo { gzip: false }, 1.0),
        )
        .map_err(|e| e.to_string())?;
        stats.push_str(&crate::run::stats_row(f, f as f32 / FPS, &s, ms));
        if !args.quiet && (f % 10 == 0 || f == i64::from(args.frames)) {
            eprintln!(
                "  frame {f:>4}: {:>5} bubbles ({} emitted, {} burst this frame)",
                s.alive, s.emitted, s.burst
            );
        }
    }
    let stats_path = out.join("stats.csv");
    io::write_atomic(&stats_path, stats.as_bytes()).map_err(|e| e.to_string())?;
    let config_path = out.join("aerate.toml");
    io::write_atomic(
        &config_path,
        replay_config(
            &params,
            &water_pattern,
            &format!("{}/replay/bubbles_####.bgeo", out.display()),
        )
        .as_bytes(),
    )
    .map_err(|e| e.to_string())?;
    let mut pictures = None;
    if !args.no_render {
        let t = Instant::now();
        let r = crate::render::render(
            &water_pattern,
            Some(&bubble_pattern),
            &pdir,
            crate::sequence::FrameRange::default(),
            480,
        )?;
        crate::render::plot(&stats_path, &pdir.join("stats.png"))?;
        pictures = Some((r, t.elapsed().as_secs_f64()));
    }
    println!(
        "aerate demo done in {:.1} s (scene {solver_s:.1} s, bubbles {bubble_s:.2} s)",
        started.elapsed().as_secs_f64()
    );
    println!("  water:    {water_pattern} ({} particles)", scene.len());
    println!("  bubbles:  {bubble_pattern} (at most {peak} alive)");
    println!("  stats:    {}", stats_path.display());
    println!(
        "  replay:   aerate run --config {}   (same bubbles, from the water cache)",
        config_path.display()
    );
    if let Some((r, secs)) = pictures {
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

/// The water cache pattern the demo writes under `out`.
#[must_use]
pub fn water_pattern(out: &Path) -> String {
    format!("{}/water/water_####.bgeo", out.display())
}
