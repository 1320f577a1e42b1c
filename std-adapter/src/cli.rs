//! The `aerate` command line.

use std::process::ExitCode;
use std::time::Instant;

use aerate_core::{BubbleSim, Dimension, Params, WaterFrame};
use clap::{Parser, Subcommand};

use crate::scene::DropScene;

/// Adds air bubbles to particle liquid simulations.
#[derive(Debug, Parser)]
#[command(name = "aerate", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the bubble engine on the built-in scene (a ball of water dropped
    /// into a pool) and print what happened, frame by frame.
    Demo(DemoArgs),
    /// Describe a particle file or sequence: format, frames, gaps, counts,
    /// attributes, bounds, measured spacing and a suggested cell size.
    Inspect(InspectArgs),
    /// Convert a file or a whole sequence between formats (by extension).
    Convert(ConvertArgs),
    /// Add bubbles to a cached liquid sequence: read the water frame by
    /// frame, write a bubble file per frame.
    Run(Box<crate::run::RunArgs>),
    /// Print a config file for `aerate run --config` with every setting,
    /// its meaning, unit and default, commented out.
    Config,
}

/// Options of `aerate inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// A file, or a pattern: `fluid_####.bgeo`, `fluid_%04d.vtk`,
    /// `fluid_$F4.ply`, or `ParticleData_Fluid_{}.bgeo` for unpadded numbers.
    pub input: String,
    /// Only these frames: `A-B`, `A-`, `-B` or `A`.
    #[arg(long)]
    pub frames: Option<String>,
}

/// Options of `aerate convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// The input file or pattern.
    pub input: String,
    /// The output file, or a pattern when the input is a sequence. The
    /// extension picks the format: .bgeo, .bgeo.gz, .vtk, .ply, .pdc, .bin,
    /// .csv, .xyz.
    pub output: String,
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

/// Options of `aerate demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Number of frames to simulate.
    #[arg(long, default_value_t = 48)]
    pub frames: u32,
    /// Frames per second.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f32,
    /// Particle spacing of the scene (m).
    #[arg(long, default_value_t = 0.01)]
    pub spacing: f32,
    /// Seed of every random decision.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run the 2D variant of the method on a 2D scene.
    #[arg(long = "2d")]
    pub two_d: bool,
    /// Print only the summary.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Parses the process arguments and runs the command.
#[must_use]
pub fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs a parsed command line.
///
/// # Errors
/// A one-line description of what went wrong.
pub fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Demo(args) => demo(&args),
        Command::Inspect(args) => crate::commands::inspect(&args),
        Command::Convert(args) => crate::commands::convert(&args),
        Command::Run(args) => crate::run::run(&args)
            .map(|_| ())
            .map_err(|e| e.to_string()),
        Command::Config => {
            print!("{}", crate::settings::default_config_text());
            Ok(())
        }
    }
}

fn demo(args: &DemoArgs) -> Result<(), String> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        return Err(format!("--fps {} must be a positive number", args.fps));
    }
    let scene = DropScene::new(args.spacing, args.two_d, args.seed);
    let dim = if args.two_d {
        Dimension::Two
    } else {
        Dimension::Three
    };
    let params = Params {
        bounds: Some(scene.container),
        seed: args.seed,
        ..Params::from_spacing(args.spacing)
            .map_err(|e| e.to_string())?
            .for_dimension(dim)
    };
    let mut sim = BubbleSim::new(params).map_err(|e| e.to_string())?;
    println!(
        "aerate demo: a ball of water dropped into a pool, {} particles, {} frames at {} fps, cell {} m ({})",
        scene.len(),
        args.frames,
        args.fps,
        sim.params().cell_size,
        if args.two_d { "2D" } else { "3D" },
    );
    if !args.quiet {
        println!(
            "{:>5} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
            "frame", "emitted", "isolated", "burst", "alive", "cells", "ms"
        );
    }
    let dt = 1.0 / args.fps;
    let (mut positions, mut velocities) = (Vec::new(), Vec::new());
    let (mut emitted, mut burst, mut isolated, mut peak) = (0, 0, 0, 0);
    let start = Instant::now();
    for f in 0..args.frames {
        scene.frame_into(f as f32 * dt, &mut positions, &mut velocities);
        let water = WaterFrame::try_new(&positions, &velocities).map_err(|e| e.to_string())?;
        let t = Instant::now();
        let s = sim.step(&water, dt).map_err(|e| e.to_string())?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        emitted += s.emitted;
        burst += s.burst;
        isolated += s.culled_isolated;
        peak = peak.max(s.alive);
        if !args.quiet {
            println!(
                "{:>5} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8.2}",
                f, s.emitted, s.culled_isolated, s.burst, s.alive, s.water_cells, ms
            );
        }
    }
    println!(
        "done in {:.2} s: {emitted} bubbles emitted, {burst} burst, {isolated} culled as isolated, at most {peak} alive, {} alive at the end",
        start.elapsed().as_secs_f64(),
        sim.bubbles().len()
    );
    Ok(())
}
