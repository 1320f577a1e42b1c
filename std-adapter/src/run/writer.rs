//! The writer and committer threads: encode each frame, write it under a
//! temporary name, then make it durable and rename it in order, with one
//! checkpoint per batch. A job's buffers go back to the stepping thread
//! when done with ([`Spent`]), so frames after the first few allocate no
//! buffers.

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread;

use super::RunError;
use crate::io::{self, Format};
use crate::stats::StatsFile;

/// A frame for the writer thread.
pub(super) struct Job {
    pub(super) frame: i64,
    pub(super) path: PathBuf,
    pub(super) cloud: io::PointCloud,
    pub(super) checkpoint: Vec<u8>,
    /// The stats row (empty without `--stats`).
    pub(super) stats_row: String,
}

/// A job's buffers, back from the writer (the cloud, once encoded) and from
/// the committer (the checkpoint's bytes and the stats row, once on disk)
/// for the stepping thread to fill again.
#[derive(Debug, Default)]
pub(super) struct Spent {
    pub(super) cloud: Option<io::PointCloud>,
    pub(super) checkpoint: Option<(Vec<u8>, String)>,
}

/// Room for every buffer to come back at once (a cloud and a checkpoint
/// for each of the stepper's sets), so giving one back never fails or
/// waits; a bounded channel does not allocate to send.
pub(super) const SPENT_KEPT: usize = 2 * super::stepper::JOB_BUFFERS;

/// Encodes and writes each frame under a temporary name, then hands it to
/// the committer, so that encoding the next frame overlaps the wait for the
/// disk. Spent buffers go back on `spent`. A `.usda` frame's stage is
/// `stage` at its frame.
pub(super) fn writer(
    (plan_format, stage): (Format, io::usd::Stage),
    checkpoint: PathBuf,
    stats: Option<StatsFile>,
    jobs: Receiver<Job>,
    spent: SyncSender<Spent>,
) -> Result<(), RunError> {
    let (commit_tx, commit_rx) = sync_channel::<Commit>(COMMITS_IN_FLIGHT);
    let committed = spent.clone();
    let committer = thread::Builder::new()
        .name("aerate-commit".into())
        .spawn(move || committer(checkpoint, stats, commit_rx, &committed))
        .map_err(|source| RunError::Thread {
            what: "the commit thread",
            source,
        })?;
    let mut encoder = io::Encoder::default();
    let mut result = Ok(());
    for job in jobs {
        encoder.set_stage(io::usd::Stage {
            frame: job.frame,
            ..stage
        });
        let written = encoder
            .encode(plan_format, &job.cloud)
            .map_err(|source| RunError::Encode {
                frame: job.frame,
                path: job.path.clone(),
                source,
            })
            .and_then(|bytes| {
                io::write_pending(&job.path, bytes).map_err(|source| RunError::Write {
                    frame: job.frame,
                    source,
                })
            });
        let output = match written {
            Ok(p) => p,
            Err(e) => {
                result = Err(e);
                break;
            }
        };
        let _ = spent.try_send(Spent {
            cloud: Some(job.cloud),
            checkpoint: None,
        });
        let commit = Commit {
            frame: job.frame,
            output,
            checkpoint: job.checkpoint,
            stats_row: job.stats_row,
        };
        if commit_tx.send(commit).is_err() {
            // The committer stopped on an error: it reports it below.
            break;
        }
    }
    drop(commit_tx);
    let committed = committer.join().unwrap_or(Err(RunError::Panicked {
        what: "the commit thread",
    }));
    committed.and(result)
}

/// Frames written but not yet committed, at most.
const COMMITS_IN_FLIGHT: usize = 4;

/// A written frame waiting to be made durable.
struct Commit {
    frame: i64,
    output: io::Pending,
    checkpoint: Vec<u8>,
    stats_row: String,
}

/// Commits frames in order: flushes the output to disk and renames it into
/// place, then writes the checkpoint, then the stats row. So the checkpoint
/// never names a frame that is not on disk whole, and a resume starts from
/// there. The frames waiting are taken as a batch: their outputs are flushed
/// at once (one thread each, so the file system can share journal commits)
/// and one checkpoint, for the last of them, is written. A batch of one is
/// flushed on the committer's own thread.
fn committer(
    checkpoint: PathBuf,
    mut stats: Option<StatsFile>,
    commits: Receiver<Commit>,
    spent: &SyncSender<Spent>,
) -> Result<(), RunError> {
    let give_back = |bytes: Vec<u8>, row: String| {
        let _ = spent.try_send(Spent {
            cloud: None,
            checkpoint: Some((bytes, row)),
        });
    };
    let mut batch: Vec<Commit> = Vec::with_capacity(COMMITS_IN_FLIGHT + 1);
    let mut synced: Vec<Result<(), io::IoError>> = Vec::with_capacity(COMMITS_IN_FLIGHT + 1);
    while let Ok(first) = commits.recv() {
        batch.push(first);
        while batch.len() <= COMMITS_IN_FLIGHT
            && let Ok(c) = commits.try_recv()
        {
            batch.push(c);
        }
        // One frame (the usual case when the step is slower than the disk)
        // is flushed here; a batch on a thread each, so the file system can
        // share journal commits.
        synced.clear();
        if let [one] = batch.as_mut_slice() {
            synced.push(one.output.sync());
        } else {
            thread::scope(|scope| {
                let flushes: Vec<_> = batch
                    .iter_mut()
                    .map(|c| scope.spawn(|| c.output.sync()))
                    .collect();
                synced.extend(flushes.into_iter().map(|h| {
                    h.join().unwrap_or_else(|_| {
                        Err(io::IoError {
                            path: PathBuf::new(),
                            at: None,
                            message: "the flush thread panicked".into(),
                        })
                    })
                }));
            });
        }
        // In frame order: commit up to the first failure, checkpoint that.
        let mut last: Option<(i64, Vec<u8>, String)> = None;
        let mut failed = None;
        for (c, flushed) in batch.drain(..).zip(synced.drain(..)) {
            if let Err(e) = flushed.and_then(|()| c.output.commit()) {
                failed = Some(RunError::Write {
                    frame: c.frame,
                    source: e,
                });
                break;
            }
            if let Some(f) = stats.as_mut()
                && !c.stats_row.is_empty()
            {
                f.append(&c.stats_row)?;
            }
            if let Some((_, bytes, row)) = last.replace((c.frame, c.checkpoint, c.stats_row)) {
                give_back(bytes, row);
            }
        }
        if let Some((frame, bytes, row)) = last {
            io::write_atomic(&checkpoint, &bytes)
                .map_err(|source| RunError::Checkpoint { frame, source })?;
            give_back(bytes, row);
        }
        if let Some(e) = failed {
            return Err(e);
        }
    }
    Ok(())
}
