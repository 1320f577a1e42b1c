//! [`DemoError`]: why `aerate demo` stopped.

use std::fmt;
use std::path::PathBuf;

use crate::io::IoError;
use crate::render::DrawError;

/// Why the demo stopped. The message names the setting or the file;
/// [`DemoError::hint`] says what to do.
#[derive(Debug)]
#[non_exhaustive]
pub enum DemoError {
    /// `--spacing` outside the glass's range.
    Spacing {
        /// The spacing given (m).
        spacing: f32,
        /// The range (m).
        range: std::ops::RangeInclusive<f32>,
    },
    /// `--frames` outside 1 to 100,000.
    Frames(u32),
    /// The thread pool could not be made.
    Threads(String),
    /// An output folder that cannot be made.
    Folder {
        /// The folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The engine refused a frame (its parameters, its water or its step).
    Engine(String),
    /// A cache file, the stats or the config that cannot be written.
    Write(IoError),
    /// The pictures.
    Draw(DrawError),
}

impl DemoError {
    /// What to do about it.
    #[must_use]
    pub fn hint(&self) -> Option<&'static str> {
        match self {
            DemoError::Spacing { .. } => {
                Some("the glass is 0.4 m across; the default 0.01 m fills it with 25,000 particles")
            }
            DemoError::Frames(_) => Some("the default 96 frames are 4 s at 24 fps"),
            DemoError::Write(_) | DemoError::Folder { .. } => {
                Some("check that the folder is writable and the disk has room (or give --out)")
            }
            DemoError::Draw(e) => e.hint(),
            DemoError::Threads(_) | DemoError::Engine(_) => None,
        }
    }
}

impl fmt::Display for DemoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DemoError::Spacing { spacing, range } => write!(
                f,
                "--spacing {spacing} is outside {} to {} m",
                range.start(),
                range.end()
            ),
            DemoError::Frames(n) => write!(f, "--frames {n} must be 1 or more (at most 100,000)"),
            DemoError::Threads(e) => write!(f, "cannot start the threads: {e}"),
            DemoError::Folder { path, source } => {
                write!(f, "{}: cannot create: {source}", path.display())
            }
            DemoError::Engine(e) => write!(f, "{e}"),
            DemoError::Write(e) => write!(f, "{e}"),
            DemoError::Draw(e) => write!(f, "{e}"),
        }
    }
}

/// The message carries the inner error: `source` is not repeated.
impl std::error::Error for DemoError {}

impl From<DrawError> for DemoError {
    fn from(e: DrawError) -> Self {
        DemoError::Draw(e)
    }
}

impl From<IoError> for DemoError {
    fn from(e: IoError) -> Self {
        DemoError::Write(e)
    }
}
