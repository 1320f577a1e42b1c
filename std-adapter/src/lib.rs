//! # aerate
//!
//! The std side of aerate: everything that needs an operating system. The
//! engine itself is [`aerate_core`].
//!
//! - [`io`]: particle files (BGEO, VTK, PLY, PDC, RealFlow BIN, CSV/XYZ),
//!   read into and written from a [`io::PointCloud`], atomically.
//! - [`sequence`]: frame patterns (`####`, `%04d`, `$F4`, `{}`) and ranges.
//! - [`water`]: which attributes are velocity and id, units and axes, the
//!   bubble attributes per format, finite-difference velocity.
//! - [`run`]: `aerate run` as a function: a cached sequence in, bubble
//!   files out, with checkpoints; [`settings`] is its one list of options.
//! - [`parallel`]: the engine's binning on a rayon pool.
//!
//! ## Feature flags
//! - `cli` (default): the `aerate` command ([`cli`], [`commands`],
//!   [`render`], and the demo with its fluid solver) and clap. Without it,
//!   nothing in the API is clap's.

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "cli")]
pub mod commands;
#[cfg(feature = "cli")]
mod demo;
pub mod gravity;
pub mod io;
pub mod parallel;
#[cfg(feature = "cli")]
pub mod render;
pub mod run;
pub mod sequence;
pub mod settings;
pub mod stats;
pub mod water;
