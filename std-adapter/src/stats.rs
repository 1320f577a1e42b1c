//! The stats CSV (`aerate run --stats`, the demo's `stats.csv`): one row a
//! frame, trimmed on resume to the frames kept.

use std::fs;
use std::path::Path;

use aerate_core::StepStats;

use crate::io;
use crate::run::RunError;

/// The header of a stats CSV (`--stats`, and the demo's `stats.csv`).
pub const STATS_HEADER: &str = "frame,time_s,emitted,culled_out_of_bounds,culled_isolated,burst,merged,foamed,foam_expired,alive,water_particles,skipped,enclosed_cells,trapped_cells,step_ms\n";

/// One row of a stats CSV, matching [`STATS_HEADER`].
#[must_use]
pub fn stats_row(frame: i64, time: f32, s: &StepStats, ms: f64) -> String {
    let mut row = String::new();
    stats_row_into(&mut row, frame, time, s, ms);
    row
}

/// [`stats_row`] into `row` (cleared first), a string kept from one frame
/// to the next.
pub fn stats_row_into(row: &mut String, frame: i64, time: f32, s: &StepStats, ms: f64) {
    use std::fmt::Write as _;
    row.clear();
    let _ = writeln!(
        row,
        "{frame},{time},{},{},{},{},{},{},{},{},{},{},{},{},{ms:.3}",
        s.emitted,
        s.culled_out_of_bounds,
        s.culled_isolated,
        s.burst,
        s.merged,
        s.foamed,
        s.foam_expired,
        s.alive,
        s.water_particles,
        s.skipped_non_finite + s.skipped_out_of_range,
        s.enclosed_cells,
        s.trapped_cells,
    );
}

/// The stats CSV a run appends its rows to.
#[derive(Debug)]
pub(crate) struct StatsFile {
    path: std::path::PathBuf,
    file: fs::File,
}

impl StatsFile {
    /// Appends `row` and flushes it.
    pub(crate) fn append(&mut self, row: &str) -> Result<(), RunError> {
        use std::io::Write as _;
        self.file
            .write_all(row.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| RunError::Stats(self.error(&e)))
    }

    /// The file and `e`, as a write error.
    fn error(&self, e: &std::io::Error) -> io::IoError {
        io::IoError {
            path: self.path.clone(),
            at: None,
            message: format!("cannot write: {e}"),
        }
    }
}

/// Opens the stats CSV at `path` for a run: the header and, when resuming
/// after frame `resume_after`, the rows it kept up to that frame.
pub(crate) fn open_stats(path: &Path, resume_after: Option<i64>) -> Result<StatsFile, RunError> {
    let mut kept = String::from(STATS_HEADER);
    if let Some(last) = resume_after
        && let Ok(old) = fs::read_to_string(path)
    {
        for line in old.lines().skip(1) {
            if line
                .split(',')
                .next()
                .and_then(|f| f.parse::<i64>().ok())
                .is_some_and(|f| f <= last)
            {
                kept.push_str(line);
                kept.push('\n');
            }
        }
    }
    io::write_atomic(path, kept.as_bytes()).map_err(RunError::Stats)?;
    let file = fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| {
            RunError::Stats(io::IoError {
                path: path.to_owned(),
                at: None,
                message: format!("cannot open: {e}"),
            })
        })?;
    Ok(StatsFile {
        path: path.to_owned(),
        file,
    })
}
