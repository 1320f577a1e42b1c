//! The checkpoint a run saves after the frames it covers are on disk, for
//! `--resume`: the state of the simulation, bit for bit.

use std::fs;

use aerate_core::{Bubble, BubbleSim, Vec3};

use super::plan::Plan;
use super::{RunError, Totals};

/// The state saved after each frame.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Checkpoint {
    pub(super) fingerprint: u64,
    pub(super) last_frame: i64,
    pub(super) sim_frame: u64,
    pub(super) next_id: u64,
    pub(super) totals: Totals,
    pub(super) bubbles: Vec<Bubble>,
    /// The file hash of every input frame stepped, in order.
    pub(super) inputs: Vec<u64>,
}

const CHECKPOINT_MAGIC: &[u8; 16] = b"aerate-resume-v4";

/// The start of every version's magic, before the version.
const MAGIC_STEM: &[u8] = b"aerate-resume-";

/// This version of the format, as the magic ends.
pub(super) const FORMAT: &str = "v4";

/// The version of a checkpoint of another format version than this one
/// (its magic's `v` and digits), if `data` starts as one does.
fn other_version(data: &[u8]) -> Option<String> {
    let rest = data.strip_prefix(MAGIC_STEM)?;
    let version = rest.get(..CHECKPOINT_MAGIC.len() - MAGIC_STEM.len())?;
    let digits = version.strip_prefix(b"v")?;
    let ok = !digits.is_empty() && digits.iter().all(u8::is_ascii_digit);
    (ok && !data.starts_with(CHECKPOINT_MAGIC))
        .then(|| String::from_utf8_lossy(version).into_owned())
}

/// The checksum that ends a checkpoint.
fn checksum(bytes: &[u8]) -> u64 {
    crate::io::content_hash(bytes)
}
/// Words of a checkpoint's header before the bubble count: the fingerprint,
/// the last frame, the steps, the next id, and the totals it keeps
/// ([`Totals::KEPT`]).
const HEADER_WORDS: usize = 4 + Totals::KEPT.len();

/// Bytes per bubble in a checkpoint: 8 f32 bit patterns, the id, the foam flag.
const BUBBLE_RECORD_BYTES: usize = 41;

/// A checkpoint's header: what it saves besides the bubbles and the input
/// hashes.
struct Header<'a> {
    fingerprint: u64,
    last_frame: i64,
    sim_frame: u64,
    next_id: u64,
    totals: &'a Totals,
}

/// Encodes a checkpoint into `out` (cleared first): the header's words,
/// the bubbles, the input hashes, the checksum. One writer for the run's
/// state ([`encode_run`]) and for a [`Checkpoint`] value.
fn encode_parts(
    out: &mut Vec<u8>,
    header: &Header<'_>,
    bubbles: impl ExactSizeIterator<Item = Bubble>,
    inputs: &[u64],
) {
    let Header {
        fingerprint,
        last_frame,
        sim_frame,
        next_id,
        totals: t,
    } = *header;
    out.clear();
    out.reserve(128 + bubbles.len() * BUBBLE_RECORD_BYTES + 8 * inputs.len());
    out.extend_from_slice(CHECKPOINT_MAGIC);
    let words = [fingerprint, last_frame as u64, sim_frame, next_id]
        .into_iter()
        .chain(t.kept())
        .chain([bubbles.len() as u64]);
    for v in words {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for x in bubbles {
        for f in x
            .position
            .to_array()
            .into_iter()
            .chain(x.velocity.to_array())
            .chain([x.radius, x.age])
        {
            out.extend_from_slice(&f.to_bits().to_le_bytes());
        }
        out.extend_from_slice(&x.id.to_le_bytes());
        out.push(u8::from(x.foam));
    }
    out.extend_from_slice(&(inputs.len() as u64).to_le_bytes());
    for h in inputs {
        out.extend_from_slice(&h.to_le_bytes());
    }
    let sum = checksum(out);
    out.extend_from_slice(&sum.to_le_bytes());
}

/// The checkpoint of a run after `last_frame`, encoded straight from the
/// engine's state into `out` (a buffer kept across frames: no copy of the
/// bubbles or the hashes is made).
pub(super) fn encode_run(
    out: &mut Vec<u8>,
    fingerprint: u64,
    last_frame: i64,
    sim: &BubbleSim,
    totals: &Totals,
    inputs: &[u64],
) {
    let header = Header {
        fingerprint,
        last_frame,
        sim_frame: sim.frame(),
        next_id: sim.next_id(),
        totals,
    };
    encode_parts(out, &header, sim.bubbles().iter(), inputs);
}

impl Checkpoint {
    #[cfg(test)]
    pub(super) fn encode(&self) -> Vec<u8> {
        let mut b = Vec::new();
        let header = Header {
            fingerprint: self.fingerprint,
            last_frame: self.last_frame,
            sim_frame: self.sim_frame,
            next_id: self.next_id,
            totals: &self.totals,
        };
        encode_parts(&mut b, &header, self.bubbles.iter().copied(), &self.inputs);
        b
    }

    /// The checkpoint in `data`, or `None` when it is cut, damaged (its
    /// checksum), or not of this format.
    pub(super) fn decode(data: &[u8]) -> Option<Self> {
        let (data, sum) = data.split_at_checked(data.len().checked_sub(8)?)?;
        if checksum(data).to_le_bytes() != sum {
            return None;
        }
        let rest = data.strip_prefix(CHECKPOINT_MAGIC)?;
        let u = |i: usize| -> Option<u64> {
            Some(u64::from_le_bytes(
                rest.get(8 * i..8 * i + 8)?.try_into().ok()?,
            ))
        };
        let n = usize::try_from(u(HEADER_WORDS)?).ok()?;
        let records = n.checked_mul(BUBBLE_RECORD_BYTES)?;
        let start = 8 * (HEADER_WORDS + 1);
        let body = rest.get(start..start.checked_add(records)?)?;
        let tail = &rest[start + records..];
        let m = usize::try_from(u64::from_le_bytes(tail.get(..8)?.try_into().ok()?)).ok()?;
        let hashes = tail.get(8..)?;
        if hashes.len() != m.checked_mul(8)? {
            return None;
        }
        let inputs = hashes
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect();
        let bubbles = body
            .chunks_exact(BUBBLE_RECORD_BYTES)
            .map(|c| {
                let f = |k: usize| {
                    f32::from_bits(u32::from_le_bytes([
                        c[4 * k],
                        c[4 * k + 1],
                        c[4 * k + 2],
                        c[4 * k + 3],
                    ]))
                };
                Bubble {
                    position: Vec3::new(f(0), f(1), f(2)),
                    velocity: Vec3::new(f(3), f(4), f(5)),
                    radius: f(6),
                    age: f(7),
                    id: u64::from_le_bytes(c[32..40].try_into().unwrap_or_default()),
                    foam: c[40] != 0,
                }
            })
            .collect();
        Some(Self {
            fingerprint: u(0)?,
            last_frame: u(1)? as i64,
            sim_frame: u(2)?,
            next_id: u(3)?,
            totals: Totals::from_kept(core::array::from_fn(|k| u(4 + k).unwrap_or(0))),
            bubbles,
            inputs,
        })
    }
}

impl Checkpoint {
    /// What the checksum cannot see: a state that no run of this plan could
    /// have saved (written by another program, or a bug). The first reason.
    fn check(&self, plan: &Plan) -> Result<(), String> {
        let Some(k) = plan.frames.iter().position(|f| f.frame == self.last_frame) else {
            return Err(format!(
                "frame {} is not one of the input frames",
                self.last_frame
            ));
        };
        if self.sim_frame != k as u64 + 1 {
            return Err(format!(
                "{} steps saved for {} frames up to frame {}",
                self.sim_frame,
                k + 1,
                self.last_frame
            ));
        }
        if self.inputs.len() != k + 1 {
            return Err(format!(
                "{} input hashes for {} frames",
                self.inputs.len(),
                k + 1
            ));
        }
        if self.next_id != self.totals.emitted {
            return Err(format!(
                "next id {} for {} bubbles emitted",
                self.next_id, self.totals.emitted
            ));
        }
        let p = &plan.params;
        let mut ids: Vec<u64> = self.bubbles.iter().map(|b| b.id).collect();
        ids.sort_unstable();
        if ids.windows(2).any(|w| w[0] == w[1]) {
            return Err("two bubbles share an id".into());
        }
        for b in &self.bubbles {
            let max = if p.merge { f32::MAX } else { p.radius_max };
            if !(b.radius >= p.radius_min && b.radius <= max) {
                return Err(format!("bubble {} has radius {}", b.id, b.radius));
            }
            if p.bounds.is_some_and(|bx| !bx.contains(b.position)) {
                return Err(format!("bubble {} is outside the container", b.id));
            }
            if b.foam && !p.foam {
                return Err(format!("bubble {} is foam in a run without foam", b.id));
            }
        }
        Ok(())
    }
}

/// Where a `--resume` starts: the checkpoint next to the outputs, checked
/// against this run's fingerprint and restored into `sim`. Returns the
/// totals so far, the last frame on disk and the stepped frames' hashes.
pub(super) fn resume(
    plan: &Plan,
    sim: &mut BubbleSim,
) -> Result<(Totals, i64, Vec<u64>), RunError> {
    let path = || plan.checkpoint.clone();
    let data = fs::read(&plan.checkpoint).map_err(|_| RunError::NoCheckpoint { path: path() })?;
    if let Some(found) = other_version(&data) {
        return Err(RunError::CheckpointVersion {
            path: path(),
            found,
        });
    }
    let cp =
        Checkpoint::decode(&data).ok_or_else(|| RunError::DamagedCheckpoint { path: path() })?;
    // The frames already stepped must be the same files, byte for byte:
    // the bubbles saved came from them. A changed frame also changes the
    // fingerprint (through the bounds it samples), so when the frame list is
    // the same, a changed frame is named rather than "the settings".
    let same_frames = usize::try_from(cp.sim_frame)
        .ok()
        .and_then(|n| plan.frames.get(n.checked_sub(1)?))
        .is_some_and(|f| f.frame == cp.last_frame && cp.inputs.len() as u64 == cp.sim_frame);
    if same_frames {
        for (f, &saved) in plan.frames.iter().zip(&cp.inputs) {
            let now = crate::io::file_hash(&f.path).map_err(|source| RunError::Read {
                frame: f.frame,
                source,
            })?;
            if now != saved {
                return Err(RunError::InputChanged {
                    frame: f.frame,
                    path: f.path.clone(),
                });
            }
        }
    }
    if cp.fingerprint != plan.fingerprint {
        return Err(RunError::Changed {
            what: plan.changed_settings(),
        });
    }
    if let Err(why) = cp.check(plan) {
        return Err(RunError::Inconsistent { path: path(), why });
    }
    sim.restore(cp.sim_frame, cp.next_id, cp.bubbles.iter().copied())
        .map_err(|source| RunError::Restore {
            path: path(),
            source,
        })?;
    Ok((cp.totals, cp.last_frame, cp.inputs))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint {
        let bubble = |i: u64| Bubble {
            position: Vec3::new(0.1 * i as f32, -2.5, 1e-7),
            velocity: Vec3::new(f32::MIN_POSITIVE, 3.0, -0.0),
            radius: 0.002 + i as f32 * 1e-4,
            age: 1.25,
            id: 1 << 40 | i,
            foam: i % 2 == 1,
        };
        Checkpoint {
            fingerprint: 0xdead_beef_0123_4567,
            last_frame: -3,
            sim_frame: 41,
            next_id: 1 << 41,
            totals: Totals {
                emitted: 1,
                culled_out_of_bounds: 2,
                culled_isolated: 3,
                burst: 4,
                peak_alive: 5,
                skipped: 6,
                merged: 7,
                foamed: 8,
                foam_expired: 9,
                ..Totals::default()
            },
            bubbles: (0..5).map(bubble).collect(),
            inputs: vec![3, 1 << 63, 7],
        }
    }

    #[test]
    fn a_checkpoint_decodes_to_itself_bit_for_bit() {
        let cp = sample();
        let bytes = cp.encode();
        assert_eq!(
            bytes.len(),
            16 + 14 * 8 + 5 * BUBBLE_RECORD_BYTES + 8 + 3 * 8 + 8
        );
        let back = Checkpoint::decode(&bytes).expect("decodes");
        assert_eq!(back, cp);
        // -0.0 and the smallest normal survive as bits.
        assert_eq!(back.bubbles[0].velocity.z.to_bits(), (-0.0f32).to_bits());
    }

    #[test]
    fn a_checkpoint_of_another_version_is_named_as_such() {
        let mut bytes = sample().encode();
        assert_eq!(other_version(&bytes), None);
        bytes[15] = b'2';
        assert_eq!(other_version(&bytes).as_deref(), Some("v2"));
        assert!(Checkpoint::decode(&bytes).is_none());
        // Not a version: damaged, not older.
        bytes[15] = b'x';
        assert_eq!(other_version(&bytes), None);
        assert_eq!(other_version(b"aerate-resume-v"), None);
        assert_eq!(other_version(b"something else entirely"), None);
    }

    #[test]
    fn a_damaged_checkpoint_is_refused() {
        let bytes = sample().encode();
        for cut in [0, 15, 16, 100, bytes.len() - 1] {
            assert!(Checkpoint::decode(&bytes[..cut]).is_none(), "cut at {cut}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(Checkpoint::decode(&longer).is_none());
        let mut magic = bytes.clone();
        magic[0] ^= 1;
        assert!(Checkpoint::decode(&magic).is_none());
        // Every single flipped bit is caught.
        for at in 0..bytes.len() {
            for bit in 0..8 {
                let mut d = bytes.clone();
                d[at] ^= 1 << bit;
                assert!(Checkpoint::decode(&d).is_none(), "byte {at} bit {bit}");
            }
        }
    }

    /// A plan of 10 frames (1..=10) in a 1 m box, without foam.
    fn plan() -> Plan {
        use crate::sequence::{FrameFile, Pattern};
        Plan {
            dir: ".".into(),
            prefetched: Vec::new(),
            frames: (1..=10)
                .map(|f| FrameFile {
                    frame: f,
                    path: format!("w_{f}.bgeo").into(),
                    sampled: false,
                })
                .collect(),
            out: Pattern::parse("b_####.bgeo").unwrap(),
            one_file: None,
            format: crate::io::Format::Bgeo { gzip: false },
            params: aerate_core::Params {
                bounds: Some(aerate_core::Aabb::new(Vec3::ZERO, Vec3::ONE)),
                radius_min: 0.001,
                radius_max: 0.01,
                ..aerate_core::Params::default()
            },
            fps: 24.0,
            fps_default: true,
            settings_text: String::new(),
            scale: 1.0,
            units: crate::run::Units {
                scale: 1.0,
                uni: None,
                usd_prim: None,
            },
            threads: 1,
            derive: false,
            stats: None,
            checkpoint: ".b_aerate-resume".into(),
            fingerprint: 1,
            spacing: None,
            spacing_frame: 1,
            gravity: None,
            unchecked: None,
        }
    }

    /// A state of that plan after frame 4: three bubbles of five emitted.
    fn state() -> Checkpoint {
        let b = |id: u64| Bubble {
            position: Vec3::splat(0.1 * (id + 1) as f32),
            velocity: Vec3::ZERO,
            radius: 0.005,
            age: 0.1,
            id,
            foam: false,
        };
        Checkpoint {
            fingerprint: 1,
            last_frame: 4,
            sim_frame: 4,
            next_id: 5,
            totals: Totals {
                emitted: 5,
                ..Totals::default()
            },
            bubbles: vec![b(0), b(2), b(4)],
            inputs: vec![11, 12, 13, 14],
        }
    }

    #[test]
    fn a_state_no_run_could_save_is_refused() {
        let plan = plan();
        assert_eq!(state().check(&plan), Ok(()));
        type Damage = fn(&mut Checkpoint);
        let damages: [(&str, Damage); 10] = [
            ("an input hash lost", |c| {
                c.inputs.pop();
            }),
            ("another last frame", |c| c.last_frame = 11),
            ("a step count off by one", |c| c.sim_frame = 5),
            ("a next id that is not the count", |c| c.next_id = 9),
            ("a bubble lost from the count", |c| c.totals.emitted = 4),
            ("a negative radius", |c| c.bubbles[1].radius = -0.005),
            ("a radius too large", |c| c.bubbles[1].radius = 0.5),
            ("a position far away", |c| {
                c.bubbles[0].position = Vec3::splat(1e30)
            }),
            ("duplicate ids", |c| c.bubbles[2].id = 0),
            ("foam without foam", |c| c.bubbles[0].foam = true),
        ];
        for (what, damage) in damages {
            let mut c = state();
            damage(&mut c);
            // Re-encoded, so the checksum holds: only the check can see it.
            let c = Checkpoint::decode(&c.encode()).unwrap();
            assert!(c.check(&plan).is_err(), "{what} was accepted");
        }
    }
}
