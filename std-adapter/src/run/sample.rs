//! The frames a plan reads before the first step: evenly spaced samples
//! of the whole sequence (their bounding boxes for the automatic bounds,
//! the first for the spacing), the first two for the fall, and which of
//! them the run is handed, so it does not read them again.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::thread;

use aerate_core::Aabb;

use super::{READERS, RunError};
use crate::io;
use crate::sequence::{FrameFile, Sequence, evenly_spaced};
use crate::water::Water;

/// A frame read while planning: its index in the plan's frames, its water
/// and its file hash.
pub(crate) type Prefetched = (usize, Water, u64);

/// A frame read while planning, by its number: its water and file hash.
pub(crate) type Sampled = (i64, Water, u64);

/// The fall seen, and between which frames.
pub(crate) type Fall = (crate::gravity::Gravity, i64, i64);

/// The fall seen, or why none was.
pub(crate) type FallSeen = Result<Fall, &'static str>;

/// The most water (bytes of positions, velocities and ids) the plan keeps
/// for the run; frames beyond it are read again when their turn comes.
pub(super) const PREFETCH_BYTES: usize = 256 << 20;

/// The frames of `sampled` (by frame number, with their water and hash)
/// that are among the run's `frames`, while they fit in
/// [`PREFETCH_BYTES`], in frame order.
pub(super) fn prefetch(frames: &[FrameFile], sampled: Vec<Sampled>) -> Vec<Prefetched> {
    let mut kept = Vec::new();
    let mut bytes = 0usize;
    for (frame, water, hash) in sampled {
        let Ok(i) = frames.binary_search_by_key(&frame, |f| f.frame) else {
            continue;
        };
        bytes += water_bytes(&water);
        if bytes > PREFETCH_BYTES {
            break;
        }
        if kept.last().is_none_or(|(k, _, _)| *k < i) {
            kept.push((i, water, hash));
        }
    }
    kept
}

/// How many frames of a sequence are read to choose its defaults.
pub(super) const SAMPLE_FRAMES: usize = 16;

/// Up to `count` frames of `whole`, evenly spaced (the first and the last
/// included), read on [`READERS`] threads: the union of their bounding
/// boxes, and the water of the first and of those that fit in
/// [`PREFETCH_BYTES`] after it, with their frame numbers and hashes (the
/// rest is dropped once its box is taken). The first error in frame order
/// wins.
pub(super) fn sample_frames(
    whole: &Sequence,
    count: usize,
    units: super::Units,
) -> Result<Samples, RunError> {
    let picks: Vec<usize> = evenly_spaced(whole.frames.len(), count).collect();
    type Slot = Option<Result<(Option<Aabb>, Option<Water>, u64), RunError>>;
    let mut read: Vec<Slot> = Vec::new();
    read.resize_with(picks.len(), || None);
    let per = picks.len().div_ceil(READERS).max(1);
    // The water kept for the run, besides the first frame's (which the
    // spacing is measured on): the others are dropped once their bounds
    // are taken, so 16 frames of millions of particles are not held at once.
    let budget = AtomicUsize::new(PREFETCH_BYTES);
    thread::scope(|scope| {
        for (k, (out, mine)) in read.chunks_mut(per).zip(picks.chunks(per)).enumerate() {
            let frames = &whole.frames;
            let budget = &budget;
            scope.spawn(move || {
                let mut buffers = io::ReadBuffers::default();
                for (j, (slot, &i)) in out.iter_mut().zip(mine).enumerate() {
                    let first = k == 0 && j == 0;
                    let r =
                        super::read_water_with(&frames[i], units, &mut buffers).map(|(w, h)| {
                            let bounds = Aabb::of_finite(w.positions.iter().copied());
                            let bytes = water_bytes(&w);
                            let keep = first
                                || budget
                                    .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |b| {
                                        b.checked_sub(bytes)
                                    })
                                    .is_ok();
                            if keep {
                                (bounds, Some(w), h)
                            } else {
                                buffers.spare.give_water(w);
                                (bounds, None, h)
                            }
                        });
                    *slot = Some(r);
                }
            });
        }
    });
    let mut samples = Samples {
        kept: Vec::new(),
        bounds: None,
        count: picks.len(),
    };
    for (&i, r) in picks.iter().zip(read) {
        let (bounds, water, hash) = r.expect("every pick is read")?;
        samples.bounds = match (samples.bounds, bounds) {
            (Some(a), Some(b)) => Some(a.union(b)),
            (a, b) => a.or(b),
        };
        if let Some(w) = water {
            samples.kept.push((whole.frames[i].frame, w, hash));
        }
    }
    Ok(samples)
}

/// The frames sampled to choose a run's defaults.
pub(super) struct Samples {
    /// The water kept, in frame order: the first frame's always, the
    /// others' within [`PREFETCH_BYTES`].
    pub(super) kept: Vec<Sampled>,
    /// The union of every sampled frame's bounding box (finite particles).
    pub(super) bounds: Option<Aabb>,
    /// How many frames were sampled.
    pub(super) count: usize,
}

/// Bytes of a frame's water (positions, velocities and ids).
fn water_bytes(w: &Water) -> usize {
    w.positions.len() * 12 + w.velocities.len() * 12 + w.ids.as_ref().map_or(0, |v| v.len() * 8)
}

/// The free fall between the whole sequence's first two frames or, when
/// they show none, between a few pairs further on; and the
/// second frame as read when it was not sampled, with its number and hash
/// (for the run). Frames with velocities are reused from `samples` when
/// they are there. A frame that cannot be read says nothing here: the run
/// stops at it and names it.
pub(crate) fn detect_gravity(
    whole: &Sequence,
    samples: &[Sampled],
    units: super::Units,
    fps: f32,
) -> (FallSeen, Option<Sampled>) {
    let n = whole.frames.len();
    if n < 2 {
        return (Err("the sequence has one frame"), None);
    }
    let sampled = |f: &FrameFile| samples.iter().find(|(k, _, _)| *k == f.frame);
    let read = |f: &FrameFile| match sampled(f) {
        Some((_, w, _)) => Ok((std::borrow::Cow::Borrowed(w), None)),
        None => {
            super::read_water(f, units).map(|(w, hash)| (std::borrow::Cow::Owned(w), Some(hash)))
        }
    };
    let (a, b) = (&whole.frames[0], &whole.frames[1]);
    let Ok((wa, _)) = read(a) else {
        return (Err("its first frame cannot be read"), None);
    };
    let Ok((wb, hash)) = read(b) else {
        return (Err("its second frame cannot be read"), None);
    };
    let dt = (b.frame - a.frame) as f32 / fps;
    let seen = crate::gravity::fall(&wa, &wb, dt).map(|g| (g, a.frame, b.frame));
    let second = hash.map(|h| (b.frame, wb.into_owned(), h));
    let why = match seen {
        Ok(fall) => return (Ok(fall), second),
        Err(why) => why,
    };
    // Then the second and third frames, and the pairs a third and half way
    // through (a pour may start from rest, its jet not yet falling between
    // frames 1 and 2).
    let mut starts: Vec<usize> = [1, n / 3, n / 2]
        .into_iter()
        .filter(|&i| i >= 1 && i + 1 < n)
        .collect();
    starts.dedup();
    for i in &starts {
        let (a, b) = (&whole.frames[*i], &whole.frames[i + 1]);
        let (Ok((wa, _)), Ok((wb, _))) = (read(a), read(b)) else {
            break;
        };
        let dt = (b.frame - a.frame) as f32 / fps;
        if let Some(g) = crate::gravity::detect(&wa, &wb, dt) {
            return (Ok((g, a.frame, b.frame)), second);
        }
    }
    let why = match why {
        "no water falls freely between the first two frames" if !starts.is_empty() => {
            "no water falls freely between the first two frames, nor between the pairs tried further on"
        }
        w => w,
    };
    (Err(why), second)
}
