//! [`DrawError`]: why `aerate render` or `aerate plot` made no picture.

use std::fmt;
use std::path::PathBuf;

use crate::io::IoError;
use crate::sequence::SequenceError;

/// Why a picture could not be made. The message names the file and the
/// frame; [`DrawError::hint`] says what to do.
#[derive(Debug)]
#[non_exhaustive]
pub enum DrawError {
    /// The water sequence was not found.
    Sequence(SequenceError),
    /// The bubbles' pattern has no frame placeholder.
    NoPlaceholder {
        /// The pattern given.
        pattern: String,
    },
    /// A frame that cannot be read.
    Frame {
        /// Its number.
        frame: i64,
        /// Why.
        source: IoError,
    },
    /// The sampled frames hold no finite water position.
    NoWater,
    /// A folder that cannot be made, or a stats file that cannot be read.
    File {
        /// The folder or file.
        path: PathBuf,
        /// What was tried: "cannot create", "cannot read".
        doing: &'static str,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A picture that cannot be encoded (PNG or GIF).
    Encode {
        /// The picture's file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// A picture that cannot be written.
    Write(IoError),
    /// A stats CSV that is empty, lacks a column, or holds a bad number.
    Stats {
        /// The CSV.
        path: PathBuf,
        /// What is wrong, with the line where there is one.
        message: String,
    },
}

impl DrawError {
    /// What to do about it.
    #[must_use]
    pub fn hint(&self) -> Option<&'static str> {
        Some(match self {
            DrawError::Sequence(_) => {
                "check the path; patterns take ####, %04d, $F4 or {} for the frame number"
            }
            DrawError::NoPlaceholder { .. } => "for example --bubbles 'out/bubbles_####.bgeo'",
            DrawError::Frame { .. } => "check the file (`aerate inspect` describes a sequence)",
            DrawError::Stats { .. } => "give a CSV written by `aerate run --stats` or the demo",
            DrawError::NoWater | DrawError::File { .. } | DrawError::Encode { .. } => return None,
            DrawError::Write(_) => "check that the folder is writable and the disk has room",
        })
    }
}

impl fmt::Display for DrawError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DrawError::Sequence(e) => write!(f, "{e}"),
            DrawError::NoPlaceholder { pattern } => {
                write!(f, "bubbles `{pattern}` needs a frame placeholder")
            }
            DrawError::Frame { frame, source } => write!(f, "frame {frame}: {source}"),
            DrawError::NoWater => write!(f, "no finite water positions to frame the pictures"),
            DrawError::File {
                path,
                doing,
                source,
            } => write!(f, "{}: {doing}: {source}", path.display()),
            DrawError::Encode { path, message } => write!(f, "{}: {message}", path.display()),
            DrawError::Write(e) => write!(f, "{e}"),
            DrawError::Stats { path, message } => write!(f, "{}: {message}", path.display()),
        }
    }
}

/// The message carries the inner error: `source` is not repeated.
impl std::error::Error for DrawError {}
