//! The reader threads: decoding is most of a run's work, so [`READERS`]
//! threads take turns at the frames, each with its own channel of one, and
//! the frames are taken from the channels in turn: in order, and an error
//! surfaces at its frame.

use std::sync::mpsc::{Receiver, Sender, channel, sync_channel};
use std::thread::{self, JoinHandle};

use super::sample::Prefetched;
use super::{RunError, read_water_with};
use crate::sequence::FrameFile;
use crate::water::Water;

/// Threads reading and decoding frames during a run.
pub(crate) const READERS: usize = 2;

/// A frame read: its index in the plan's frames, its water, and the hash
/// of its file.
pub(super) type Read = Result<(usize, Water, u64), RunError>;

/// The running readers; joined by [`Readers::finish`].
pub(super) struct Readers {
    channels: Vec<Receiver<Read>>,
    /// Water stepped, back to the reader that read it, which decodes a
    /// later frame into its memory.
    returns: Vec<Sender<Water>>,
    from: usize,
    threads: Vec<JoinHandle<()>>,
}

impl Readers {
    /// Starts reading `frames[from..]` into metres by `units`; the frames
    /// of `prefetched` (the plan read them) are handed on as they are.
    pub(super) fn start(
        frames: &[FrameFile],
        from: usize,
        units: super::Units,
        prefetched: Vec<Prefetched>,
    ) -> Result<Self, RunError> {
        let mut readers = Self {
            channels: Vec::with_capacity(READERS),
            returns: Vec::with_capacity(READERS),
            from,
            threads: Vec::with_capacity(READERS),
        };
        // Each reader's share of them, in its turns' order.
        let mut shares: Vec<Vec<Prefetched>> = (0..READERS).map(|_| Vec::new()).collect();
        for p in prefetched.into_iter().filter(|p| p.0 >= from) {
            shares[(p.0 - from) % READERS].push(p);
        }
        for (k, share) in shares.into_iter().enumerate() {
            let (tx, rx) = sync_channel::<Read>(1);
            readers.channels.push(rx);
            let (back, recycled) = channel::<Water>();
            readers.returns.push(back);
            let mine = frames.to_vec();
            let thread = thread::Builder::new()
                .name(format!("aerate-read-{k}"))
                .spawn(move || {
                    let mut share = share.into_iter().peekable();
                    let mut buffers = crate::io::ReadBuffers::default();
                    let turns = mine.iter().enumerate().skip(from + k).step_by(READERS);
                    for (i, f) in turns {
                        while let Ok(w) = recycled.try_recv() {
                            buffers.spare.give_water(w);
                        }
                        let r = match share.next_if(|p| p.0 == i) {
                            Some(read) => Ok(read),
                            None => read_water_with(f, units, &mut buffers).map(|(w, h)| (i, w, h)),
                        };
                        let stop = r.is_err();
                        if tx.send(r).is_err() || stop {
                            return;
                        }
                    }
                })
                .map_err(|source| RunError::Thread {
                    what: "a reader thread",
                    source,
                })?;
            readers.threads.push(thread);
        }
        Ok(readers)
    }

    /// The frames, in order, until the last or the first error.
    pub(super) fn frames(&self) -> impl Iterator<Item = Read> + '_ {
        (0..).map_while(|turn: usize| self.channels[turn % READERS].recv().ok())
    }

    /// Hands the water of frame `i`, stepped, back to the reader that read
    /// it (ignored once that reader is done).
    pub(super) fn recycle(&self, i: usize, water: Water) {
        if let Some(back) = i
            .checked_sub(self.from)
            .and_then(|k| self.returns.get(k % READERS))
        {
            let _ = back.send(water);
        }
    }

    /// Stops the readers (they may be blocked on a full channel) and joins them.
    pub(super) fn finish(self) {
        drop(self.returns);
        drop(self.channels);
        for t in self.threads {
            let _ = t.join();
        }
    }
}

/// Hands each frame from index `start` on to `step`, in order, with its
/// neighbours when `derive` (velocities by finite differences need the
/// frames before and after it; the first and the last frame have one): the
/// frame before it (already stepped) and the frame after it. Without
/// `derive`, no neighbours. `step` also gets the frame's file hash. Stops
/// at the first error, the reader's or `step`'s.
pub(super) fn with_neighbours<F, R>(
    frames: impl Iterator<Item = Read>,
    derive: bool,
    start: usize,
    mut step: F,
    mut recycle: R,
) -> Result<(), RunError>
where
    F: FnMut(usize, u64, &mut Water, Option<&Water>, Option<&Water>) -> Result<(), RunError>,
    R: FnMut(usize, Water),
{
    if !derive {
        for read in frames {
            let (i, mut water, hash) = read?;
            step(i, hash, &mut water, None, None)?;
            recycle(i, water);
        }
        return Ok(());
    }
    let mut before: Option<(usize, Water)> = None;
    let mut current: Option<(usize, Water, u64)> = None;
    for read in frames {
        let (i, after, after_hash) = read?;
        if let Some((k, mut water, hash)) = current.take() {
            if k >= start {
                let b = before.as_ref().map(|(_, w)| w);
                step(k, hash, &mut water, b, Some(&after))?;
            }
            if let Some((j, old)) = before.replace((k, water)) {
                recycle(j, old);
            }
        }
        current = Some((i, after, after_hash));
    }
    if let Some((k, mut water, hash)) = current
        && k >= start
    {
        step(k, hash, &mut water, before.as_ref().map(|(_, w)| w), None)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn water(tag: f32) -> Water {
        Water {
            positions: vec![aerate_core::Vec3::splat(tag)],
            velocities: Vec::new(),
            ids: None,
        }
    }

    /// Which frames `step` saw, with the tags of their neighbours.
    fn seen(derive: bool, start: usize, n: usize) -> Vec<(usize, Option<f32>, Option<f32>)> {
        let frames =
            (start.saturating_sub(usize::from(derive))..n).map(|i| Ok((i, water(i as f32), 0)));
        let mut out = Vec::new();
        with_neighbours(
            frames,
            derive,
            start,
            |i, _, _, b, a| {
                out.push((i, b.map(|w| w.positions[0].x), a.map(|w| w.positions[0].x)));
                Ok(())
            },
            |_, _| {},
        )
        .unwrap();
        out
    }

    #[test]
    fn every_frame_comes_once_with_its_neighbours() {
        assert_eq!(
            seen(false, 0, 3),
            [(0, None, None), (1, None, None), (2, None, None)]
        );
        assert_eq!(
            seen(true, 0, 3),
            [
                (0, None, Some(1.0)),
                (1, Some(0.0), Some(2.0)),
                (2, Some(1.0), None)
            ]
        );
        // A resumed run reads one frame earlier, for the first one's neighbour.
        assert_eq!(
            seen(true, 2, 4),
            [(2, Some(1.0), Some(3.0)), (3, Some(2.0), None)]
        );
        assert_eq!(seen(true, 0, 1), [(0, None, None)]);
    }

    #[test]
    fn the_first_error_stops_it() {
        let frames = vec![
            Ok((0, water(0.0), 0)),
            Err(RunError::WriterStopped),
            Ok((2, water(2.0), 0)),
        ];
        let mut steps = 0;
        let r = with_neighbours(
            frames.into_iter(),
            true,
            0,
            |_, _, _, _, _| {
                steps += 1;
                Ok(())
            },
            |_, _| {},
        );
        assert!(matches!(r, Err(RunError::WriterStopped)));
        assert_eq!(
            steps, 0,
            "frame 0 waits for its successor, which never comes"
        );
    }
}
