//! Writes that never leave a half-written file: a temporary file next to
//! the target, flushed, then renamed; and the removal of the temporaries a
//! killed process left behind.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::IoError;

/// Writes bytes atomically (temporary file in the same directory, flushed
/// to disk, then renamed).
///
/// # Errors
/// An [`IoError`] naming the file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_pending(path, bytes)?.commit()
}

/// A file written under a temporary name in its destination's directory:
/// [`Pending::commit`] flushes it to disk and renames it into place, so the
/// destination only ever names a whole, durable file. Dropped uncommitted,
/// the temporary file is removed.
#[derive(Debug)]
pub struct Pending {
    file: Option<fs::File>,
    tmp: PathBuf,
    path: PathBuf,
    synced: bool,
}

/// What a temporary file's name holds between the target's name and the
/// writer's process id and count: `.{name}.tmp-{pid}-{n}`.
const TEMPORARY: &str = ".tmp-";

/// Removes from `dir` the temporary files of the writes to `targets` (files
/// in `dir`) that a killed process left behind, and nothing else: a file
/// goes only when its name is `.{target}.tmp-{digits}-{digits}` for one of
/// `targets`. Errors are ignored (a file that cannot go stays hidden).
pub fn remove_stale_temporaries(dir: &Path, targets: impl IntoIterator<Item = PathBuf>) {
    let names: std::collections::HashSet<std::ffi::OsString> = targets
        .into_iter()
        .filter_map(|t| t.file_name().map(std::ffi::OsStr::to_owned))
        .collect();
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else {
            continue;
        };
        let Some((target, tail)) = name
            .strip_prefix('.')
            .and_then(|n| n.rsplit_once(TEMPORARY))
        else {
            continue;
        };
        let numbers = tail.split_once('-').is_some_and(|(a, b)| {
            !a.is_empty()
                && !b.is_empty()
                && a.bytes().all(|c| c.is_ascii_digit())
                && b.bytes().all(|c| c.is_ascii_digit())
        });
        if numbers && names.contains(std::ffi::OsStr::new(target)) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Writes bytes to a temporary file next to `path`, without waiting for the
/// disk (see [`Pending`]).
///
/// # Errors
/// An [`IoError`] naming the file.
pub fn write_pending(path: &Path, bytes: &[u8]) -> Result<Pending, IoError> {
    let fail = |message: String| IoError {
        path: path.to_owned(),
        at: None,
        message,
    };
    let name = path
        .file_name()
        .ok_or_else(|| fail("not a file name".into()))?;
    // Unique within the process too: several writes may be pending at once.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    // `.{name}.tmp-{pid}-{n}` next to it, built in one string (a run writes
    // two files a frame).
    let mut file = std::ffi::OsString::with_capacity(name.len() + 48);
    file.push(".");
    file.push(name);
    file.push(TEMPORARY);
    {
        use std::fmt::Write as _;
        let _ = write!(file, "{}-{n}", std::process::id());
    }
    let tmp = path.with_file_name(file);
    let mut pending = Pending {
        file: None,
        tmp,
        path: path.to_owned(),
        synced: false,
    };
    let mut f = fs::File::create(&pending.tmp).map_err(|e| fail(format!("cannot write: {e}")))?;
    f.write_all(bytes)
        .map_err(|e| fail(format!("cannot write: {e}")))?;
    pending.file = Some(f);
    Ok(pending)
}

impl Pending {
    /// Writes more bytes after the ones given (a file too large to build in
    /// memory first).
    ///
    /// # Errors
    /// An [`IoError`] naming the destination.
    pub fn append(&mut self, bytes: &[u8]) -> Result<(), IoError> {
        let Some(f) = self.file.as_mut() else {
            return Ok(());
        };
        f.write_all(bytes).map_err(|e| IoError {
            path: self.path.clone(),
            at: None,
            message: format!("cannot write: {e}"),
        })
    }

    /// The destination.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes the file to disk (without renaming it yet). Several pending
    /// files flushed at once, from several threads, share the file system's
    /// journal commits.
    ///
    /// # Errors
    /// An [`IoError`] naming the destination.
    pub fn sync(&mut self) -> Result<(), IoError> {
        if let (Some(f), false) = (&self.file, self.synced) {
            f.sync_all().map_err(|e| IoError {
                path: self.path.clone(),
                at: None,
                message: format!("cannot write: {e}"),
            })?;
        }
        self.synced = true;
        Ok(())
    }

    /// Flushes the file to disk (unless [`Pending::sync`] did) and renames
    /// it to its destination.
    ///
    /// # Errors
    /// An [`IoError`] naming the destination; the temporary file is removed.
    pub fn commit(mut self) -> Result<(), IoError> {
        self.sync()?;
        drop(self.file.take());
        let result = fs::rename(&self.tmp, &self.path);
        result.map_err(|e| IoError {
            path: self.path.clone(),
            at: None,
            message: format!("cannot write: {e}"),
        })
        // On error, Drop removes the temporary file; on success it is gone.
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.tmp);
    }
}
