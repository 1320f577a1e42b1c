//! The `aerate` command line.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::commands::CliError;

/// Adds air bubbles to particle liquid simulations.
#[derive(Debug, Parser)]
#[command(
    name = "aerate",
    version,
    about,
    long_about = None,
    after_help = "Exit codes: 0 done; 1 a file, the data or the machine failed; 2 the command line or its settings are wrong; 130 stopped by Ctrl-C or SIGTERM (every frame so far written whole; --resume continues)."
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Pour water into a glass (a built-in fluid solver), add bubbles live,
    /// write the water and bubble caches and render pictures.
    Demo(crate::demo::DemoArgs),
    /// Describe a particle file or sequence: format, frames, gaps, counts,
    /// attributes, bounds, measured spacing and a suggested cell size.
    Inspect(crate::commands::InspectArgs),
    /// Convert a file or a whole sequence between formats (by extension).
    Convert(crate::commands::ConvertArgs),
    /// Add bubbles to a cached liquid sequence: read the water frame by
    /// frame, write a bubble file per frame.
    #[command(
        after_help = "-h shows the common options; --help shows every one, the model's rules and rates too. `aerate config` prints them all as a config file.",
        after_long_help = "`aerate config` prints every setting as a config file, with its meaning, unit and default."
    )]
    Run(Box<crate::run::RunArgs>),
    /// Draw a water cache (and its bubbles) into PNG frames with side and top
    /// views, plus a contact sheet and an animated GIF.
    Render(RenderArgs),
    /// Draw `aerate run --stats` output (alive, emitted, burst per frame) as a PNG chart.
    Plot(PlotArgs),
    /// Print a config file for `aerate run --config` with every setting,
    /// its meaning, unit and default, commented out.
    Config,
}

/// Options of `aerate render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The water: a file or a pattern (or give it with `-i`).
    #[arg(value_name = "WATER", required_unless_present = "input")]
    pub water: Option<String>,
    /// The water, as `aerate run` takes its input.
    #[arg(
        short = 'i',
        long = "input",
        value_name = "WATER",
        conflicts_with = "water"
    )]
    pub input: Option<String>,
    /// The bubbles: a pattern (same frame numbers as the water).
    #[arg(short, long)]
    pub bubbles: Option<String>,
    /// The output directory.
    #[arg(
        short = 'o',
        long = "output",
        visible_alias = "out",
        default_value = "pictures"
    )]
    pub out: std::path::PathBuf,
    /// Only these frames.
    #[arg(long)]
    pub frames: Option<String>,
    /// The scene's up axis: y (Maya, Houdini) or z (Blender). Left out, the
    /// axis the water falls along (as `aerate run` sees it), else y.
    #[arg(long)]
    pub up: Option<crate::settings::UpChoice>,
    /// Size of each view (px, 32 to 4096); frames are twice as wide.
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u16).range(32..=4096))]
    pub size: u16,
}

impl RenderArgs {
    /// The water, however it was given.
    #[must_use]
    pub fn water(&self) -> &str {
        crate::commands::either(self.input.as_deref(), self.water.as_deref(), "")
    }
}

/// Options of `aerate plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A stats CSV from `aerate run --stats` or `aerate demo` (or give it
    /// with `-i`).
    #[arg(value_name = "STATS", required_unless_present = "input")]
    pub stats: Option<std::path::PathBuf>,
    /// The stats CSV, as `aerate run` takes its input.
    #[arg(
        short = 'i',
        long = "input",
        value_name = "STATS",
        conflicts_with = "stats"
    )]
    pub input: Option<std::path::PathBuf>,
    /// The PNG to write.
    #[arg(
        short = 'o',
        long = "output",
        visible_alias = "out",
        default_value = "stats.png"
    )]
    pub out: std::path::PathBuf,
}

impl PlotArgs {
    /// The stats CSV, however it was given.
    #[must_use]
    pub fn stats(&self) -> &std::path::Path {
        crate::commands::either(
            self.input.as_deref(),
            self.stats.as_deref(),
            std::path::Path::new(""),
        )
    }
}

/// The command line's definition, with each fixed default of `aerate run`
/// (the settings table's, which the code reads too) appended to its flag's
/// help, so `--help` shows the default the code uses.
#[must_use]
pub fn command() -> clap::Command {
    use clap::CommandFactory as _;
    Cli::command().mut_subcommand("run", |run| {
        crate::settings::KEYS
            .iter()
            .filter(|k| k.fixed)
            .fold(run, |run, k| {
                run.mut_arg(k.name, |a| {
                    let help = a.get_help().map(ToString::to_string).unwrap_or_default();
                    a.help(format!("{help} (default {})", k.example.trim_matches('"')))
                })
            })
    })
}

/// A misspelt flag or subcommand's error with the nearest name as its tip
/// (by [`aerate_core::named::closest_of`], the measure of every "did you
/// mean" aerate gives; clap's own misses transpositions such as `--fsp`).
fn with_suggestion(mut e: clap::Error) -> clap::Error {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let cmd = command();
    let given = |e: &clap::Error, kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    match e.kind() {
        ErrorKind::UnknownArgument => {
            let Some(arg) = given(&e, ContextKind::InvalidArg) else {
                return e;
            };
            let name = arg.trim_start_matches('-');
            let name = name.split('=').next().unwrap_or(name);
            let longs: Vec<&str> = cmd
                .get_subcommands()
                .flat_map(|c| c.get_arguments().filter_map(clap::Arg::get_long))
                .collect();
            if let Some(best) = aerate_core::named::closest_of(name, longs.iter().copied()) {
                e.insert(
                    ContextKind::SuggestedArg,
                    ContextValue::String(format!("--{best}")),
                );
            }
        }
        ErrorKind::InvalidSubcommand => {
            let Some(sub) = given(&e, ContextKind::InvalidSubcommand) else {
                return e;
            };
            let names: Vec<&str> = cmd.get_subcommands().map(clap::Command::get_name).collect();
            if let Some(best) = aerate_core::named::closest_of(&sub, names.iter().copied()) {
                e.insert(
                    ContextKind::SuggestedSubcommand,
                    ContextValue::Strings(vec![best.to_owned()]),
                );
            }
        }
        _ => {}
    }
    e
}

/// Parses the process arguments and runs the command.
#[must_use]
pub fn main() -> ExitCode {
    use clap::FromArgMatches as _;
    let matches = command()
        .try_get_matches()
        .unwrap_or_else(|e| with_suggestion(e).exit());
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            // 128 + SIGINT, as shells report an interrupted command.
            if crate::run::stop_flag().load(std::sync::atomic::Ordering::Relaxed) {
                ExitCode::from(130)
            } else {
                ExitCode::from(e.exit_code())
            }
        }
    }
}

/// SIGINT and SIGTERM raise [`crate::run::stop_flag`]: the run stops after
/// the frame in progress, with nothing half-written. A second SIGINT or
/// SIGTERM while it finishes ends the process at once (exit 130); the next
/// run removes what that leaves.
#[cfg(unix)]
fn stop_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let flag = crate::run::stop_flag();
    for sig in [SIGINT, SIGTERM] {
        // The conditional shutdown is registered first, so it sees the flag
        // as the previous signal left it.
        let _ = signal_hook::flag::register_conditional_shutdown(sig, 130, flag.clone());
        let _ = signal_hook::flag::register(sig, flag.clone());
    }
}

#[cfg(not(unix))]
fn stop_on_signals() {}

/// Runs a parsed command line.
///
/// # Errors
/// A [`CliError`]: the cause, naming the file and frame, and a hint.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Demo(args) => Ok(crate::demo::demo(&args)?),
        Command::Render(args) => {
            let range = crate::sequence::FrameRange::parse_opt(args.frames.as_deref())?;
            let water = args.water();
            let up = match args.up {
                Some(u) => u.0,
                None => match crate::render::detected_up(water) {
                    Some(u) => {
                        eprintln!(
                            "up {u:?}: the water falls along -{u:?} between its first two frames (--up chooses)"
                        );
                        u
                    }
                    None => aerate_core::UpAxis::Y,
                },
            };
            let r = crate::render::render(
                water,
                args.bubbles.as_deref(),
                &args.out,
                range,
                usize::from(args.size),
                up,
            )?;
            println!(
                "{} frames, contact_sheet.png and animation.gif in {}",
                r.frames.len(),
                args.out.display()
            );
            Ok(())
        }
        Command::Plot(args) => {
            crate::render::plot(args.stats(), &args.out)?;
            println!("{}", args.out.display());
            Ok(())
        }
        Command::Inspect(args) => crate::commands::inspect(&args),
        Command::Convert(args) => crate::commands::convert(&args),
        Command::Run(args) => {
            stop_on_signals();
            crate::run::run(&args)?;
            Ok(())
        }
        Command::Config => {
            // A closed stdout (`aerate config | head`) is not an error.
            let _ = std::io::Write::write_all(
                &mut std::io::stdout(),
                crate::settings::default_config_text().as_bytes(),
            );
            Ok(())
        }
    }
}
