//! What a cache says about its own up axis and frame rate: falling water
//! accelerates at g along the true down axis. From two consecutive frames'
//! velocities, the particles that accelerate most (the tenth with the
//! largest acceleration) are taken as the free-falling ones; their mean
//! acceleration gives the down axis and, against 9.81 m/s^2, whether the
//! frame rate is plausible.

use aerate_core::Vec3;

use crate::water::Water;

/// Standard gravity (m/s^2).
pub const G: f32 = 9.81;

/// What two frames showed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity {
    /// The axis the fastest-accelerating water falls along (1 y, 2 z).
    pub axis: usize,
    /// True when it falls toward the axis's negative side (always, as
    /// [`detect`] reports only falls along -Y or -Z).
    pub down_is_negative: bool,
    /// Their mean acceleration (m/s^2, at the frame rate given).
    pub magnitude: f32,
    /// Whether `magnitude` measures the frame rate and units: false for
    /// water followed by its motion over more than [`MOTION_RATE_DT`].
    pub rate_checked: bool,
}

/// How far the frame rate may be off before a run warns: the fall is
/// measured within a few percent on free-falling water (sph-a's column:
/// 9.4 m/s^2 at its 25 fps), so 15% tells 20 or 30 fps from 25.
pub const FPS_TOLERANCE: f32 = 0.15;

impl Gravity {
    /// The power of ten `k` (not 0) when the fall is `10^k` g within 30%: a
    /// units slip (`--scale` 0.01 on a cache in metres), not a frame rate.
    #[must_use]
    pub fn scale_slip(&self) -> Option<i32> {
        slip_of(self.magnitude)
    }

    /// The `--scale` that would make a fall of `10^k` g ([`Gravity::scale_slip`])
    /// g, from the one given.
    #[must_use]
    pub fn right_scale(&self, scale: f32, k: i32) -> f32 {
        scale / 10f32.powi(k)
    }

    /// The frame rate at which that acceleration would be g, from the one
    /// assumed (`fps`): accelerations from velocity differences scale with
    /// the frame rate assumed.
    #[must_use]
    pub fn plausible_fps(&self, fps: f32) -> f32 {
        fps * G / self.magnitude
    }
}

/// The power of ten `k` (not 0, at most 6 either way) when `magnitude`
/// (m/s^2) is `10^k` g within 30%.
fn slip_of(magnitude: f32) -> Option<i32> {
    let r = f64::from(magnitude) / f64::from(G);
    let k = r.log10().round();
    let off = r / 10f64.powf(k);
    (k != 0.0 && k.abs() <= 6.0 && (0.7..1.3).contains(&off)).then_some(k as i32)
}

/// The free fall seen between `a` and `b`, `dt` seconds apart. Particles
/// are paired by id, else by index when the counts are equal, else (or when
/// pairing by index shows no fall) by their motion (`pairs_by_motion`).
/// `None` when the frames cannot be paired, have no velocities, or show no
/// clear fall: the fastest tenth accelerates by under
/// 2 m/s^2 on average, or not mostly along one axis (at least 80% of the
/// mean's length), or along X or upward (a splash against a wall, as in
/// the middle of a dam break, not a fall). Under 2 m/s^2, a fall a power of
/// ten under g (a `--scale` slip, [`Gravity::scale_slip`]) is seen when the
/// fastest tenth accelerates together (their mean at least half their mean
/// magnitude): water that drifts or jitters does not.
#[must_use]
pub fn detect(a: &Water, b: &Water, dt: f32) -> Option<Gravity> {
    fall(a, b, dt).ok()
}

/// What [`detect`] sees (its rules), or why it saw no fall: the words the
/// run prints after "up axis not checked".
///
/// # Errors
/// No velocities, no clear fall, or frames whose particles cannot be
/// followed from one to the next.
pub fn fall(a: &Water, b: &Water, dt: f32) -> Result<Gravity, &'static str> {
    const NO_FALL: &str = "no water falls freely between the first two frames";
    if a.velocities.is_empty() || b.velocities.is_empty() {
        return Err("the cache has no velocities");
    }
    if dt.is_nan() || dt <= 0.0 {
        return Err(NO_FALL);
    }
    if let (Some(_), Some(_)) = (&a.ids, &b.ids) {
        return paired(a, b).and_then(|p| fall_of(&p, dt)).ok_or(NO_FALL);
    }
    let same_count = a.velocities.len() == b.velocities.len();
    if same_count && let Some(g) = paired(a, b).and_then(|p| fall_of(&p, dt)) {
        return Ok(g);
    }
    let Some(pairs) = pairs_by_motion(a, b, dt) else {
        return Err(if same_count {
            NO_FALL
        } else {
            "the first two frames' particles cannot be followed (no particle ids, their counts differ, and under half move as their velocities say)"
        });
    };
    // Pairs by motion are neighbours, not the very particles: the fastest
    // tenth's accelerations then hold the pairing's noise too.
    let g = falling_cone(&accelerations(&pairs, dt)).ok_or(NO_FALL)?;
    Ok(Gravity {
        rate_checked: dt <= MOTION_RATE_DT,
        ..g
    })
}

/// The velocity pairs of the same particles in `a` and `b`: by id when both
/// have ids, by index when the counts are equal, else `None`.
fn paired(a: &Water, b: &Water) -> Option<Vec<(Vec3, Vec3)>> {
    Some(match (&a.ids, &b.ids) {
        (Some(ia), Some(ib)) => {
            let mut index: Vec<(u64, usize)> = ia.iter().copied().zip(0..).collect();
            index.sort_unstable();
            ib.iter()
                .zip(&b.velocities)
                .filter_map(|(id, vb)| {
                    let i = index.binary_search_by_key(id, |&(k, _)| k).ok()?;
                    Some((a.velocities[index[i].1], *vb))
                })
                .collect()
        }
        _ if a.velocities.len() == b.velocities.len() => a
            .velocities
            .iter()
            .copied()
            .zip(b.velocities.iter().copied())
            .collect(),
        _ => return None,
    })
}

/// The share of `b`'s particles that [`pairs_by_motion`] must pair (and at
/// least 20): below it, the frames are too far apart (or the water too
/// disordered) to follow. Free fall is then sought among the pairs found:
/// mismatched neighbours add accelerations every way, which the cones of
/// [`falling_cone`] tell from a fall.
const MOTION_PAIRED: f32 = 0.01;

/// The longest time between two frames over which the fall of water followed
/// by its motion measures the frame rate (s). Over longer gaps (a cache of
/// every 4th frame) most of a jet meets the pool before the second frame, so
/// the mean acceleration of the water followed is under g: the axis is
/// still clear, the rate is not (a Blender FLIP pour of every 4th frame at
/// 24 fps: 6 to 8.7 m/s^2 at five points of the pour, against 8.8 to 9.9 on
/// its consecutive frames).
pub const MOTION_RATE_DT: f32 = 0.05;

/// Particles of `b` whose motion is followed in [`pairs_by_motion`], at most
/// (evenly strided): enough for the fastest tenth to hold a pour's jet.
const MOTION_SAMPLE: usize = 100_000;

/// Velocity pairs for frames with no ids whose counts differ (a FLIP cache
/// that adds water, or sheds it). Under a constant acceleration over `dt`, a
/// particle at `p_a` with velocity `v_a` reaches `p_b` with `v_b` where
/// `p_a + v_a dt/2 = p_b - v_b dt/2` (the trapezoid rule is exact there), so
/// each particle of `b` is paired with the particle of `a` whose half-step
/// forward lands nearest its half-step back, within one particle spacing.
/// Where the match is not the very particle (a cache a few frames apart), it
/// is a neighbour in the same parcel of water, moving with it: its velocity
/// is what the fall test needs. `None` when under half of `b`'s particles
/// (sampled, at most [`MOTION_SAMPLE`]) find one.
fn pairs_by_motion(a: &Water, b: &Water, dt: f32) -> Option<Vec<(Vec3, Vec3)>> {
    use std::collections::HashMap;
    if a.velocities.len() != a.positions.len() || b.velocities.len() != b.positions.len() {
        return None;
    }
    let h = aerate_core::estimate_spacing(&a.positions)?;
    if !(h.is_finite() && h > 0.0) {
        return None;
    }
    let half = 0.5 * dt;
    // Cells of one spacing, bounded so a neighbour's index cannot overflow.
    let cell = |p: Vec3| {
        let c = (p / h).floor().clamp(Vec3::splat(-1e9), Vec3::splat(1e9));
        [c.x as i32, c.y as i32, c.z as i32]
    };
    let forward = |i: usize| a.positions[i] + a.velocities[i] * half;
    let mut sorted: Vec<([i32; 3], u32)> = (0..a.positions.len())
        .filter(|&i| forward(i).is_finite())
        .map(|i| (cell(forward(i)), i as u32))
        .collect();
    sorted.sort_unstable();
    let mut runs: HashMap<[i32; 3], (usize, usize)> = HashMap::new();
    for (k, (c, _)) in sorted.iter().enumerate() {
        runs.entry(*c).or_insert((k, k)).1 = k + 1;
    }
    let stride = b.positions.len().div_ceil(MOTION_SAMPLE).max(1);
    let (mut tried, mut pairs) = (0usize, Vec::new());
    for (p, v) in b.positions.iter().zip(&b.velocities).step_by(stride) {
        let back = *p - *v * half;
        if !back.is_finite() {
            continue;
        }
        tried += 1;
        let c = cell(back);
        let mut best = (h * h, None);
        for d in 0..27 {
            let k = [c[0] + d % 3 - 1, c[1] + d / 3 % 3 - 1, c[2] + d / 9 - 1];
            let Some(&(s, e)) = runs.get(&k) else {
                continue;
            };
            for &(_, i) in &sorted[s..e] {
                let gap = (forward(i as usize) - back).length_squared();
                if gap < best.0 {
                    best = (gap, Some(i as usize));
                }
            }
        }
        if let (_, Some(i)) = best {
            pairs.push((a.velocities[i], *v));
        }
    }
    (pairs.len() >= 20 && pairs.len() as f32 >= MOTION_PAIRED * tried as f32).then_some(pairs)
}

/// The free fall [`detect`] sees in the velocity pairs of particles `dt`
/// seconds apart: the fastest tenth's ([`fastest_tenth`]), or where their
/// accelerations scatter (a FLIP cache's particle velocities are noisy),
/// the largest group that accelerates the same way ([`falling_cone`]).
fn fall_of(pairs: &[(Vec3, Vec3)], dt: f32) -> Option<Gravity> {
    let mut acc = accelerations(pairs, dt);
    fastest_tenth(&mut acc).or_else(|| falling_cone(&acc))
}

/// The finite accelerations (m/s^2) of velocity pairs `dt` seconds apart.
fn accelerations(pairs: &[(Vec3, Vec3)], dt: f32) -> Vec<Vec3> {
    pairs
        .iter()
        .map(|(va, vb)| (*vb - *va) / dt)
        .filter(|x| x.is_finite())
        .collect()
}

/// Half-angle of the cones of [`falling_cone`]: 20 degrees.
const CONE_COS: f32 = 0.94;

/// The fall of the water whose accelerations (m/s^2, at least 1) point
/// within 20 degrees of -Y or -Z, the axis with more of them: their median
/// magnitude. Water in free fall (a jet, spray) accelerates the same way
/// however noisy the rest is; noise and impacts point every way, or up. The
/// axis must hold at least 20 such particles and at least twice as many as
/// the same cone about any other axis's either side (X, or the other of Y
/// and Z), and the median must be at least 2 m/s^2.
fn falling_cone(acc: &[Vec3]) -> Option<Gravity> {
    let directions = [
        Vec3::NEG_Y,
        Vec3::NEG_Z,
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::Z,
    ];
    let mut counts = [0usize; 6];
    for a in acc {
        let m = a.length();
        if m >= 1.0 {
            for (d, n) in directions.iter().zip(&mut counts) {
                *n += usize::from(a.dot(*d) >= CONE_COS * m);
            }
        }
    }
    let (axis, down, others) = if counts[0] >= counts[1] {
        (1, Vec3::NEG_Y, [counts[1], counts[2], counts[3], counts[5]])
    } else {
        (2, Vec3::NEG_Z, [counts[0], counts[2], counts[3], counts[4]])
    };
    let n = counts[axis - 1];
    if n < 20 || others.iter().any(|&o| 2 * o > n) {
        return None;
    }
    let mut along: Vec<f32> = acc
        .iter()
        .filter(|a| a.dot(down) >= CONE_COS * a.length() && a.length() >= 1.0)
        .map(|a| a.length())
        .collect();
    let mid = along.len() / 2;
    along.select_nth_unstable_by(mid, f32::total_cmp);
    let magnitude = along[mid];
    (magnitude >= 2.0).then_some(Gravity {
        axis,
        down_is_negative: true,
        magnitude,
        rate_checked: true,
    })
}

/// The fall of the fastest-accelerating tenth of `acc` (m/s^2), if they
/// accelerate together along -Y or -Z ([`detect`]'s rules).
fn fastest_tenth(acc: &mut [Vec3]) -> Option<Gravity> {
    if acc.len() < 10 {
        return None;
    }
    let top = acc.len() / 10;
    let cut = acc.len() - top;
    acc.select_nth_unstable_by(cut, |x, y| {
        x.length_squared().total_cmp(&y.length_squared())
    });
    let fastest = &acc[cut..];
    let mean = fastest.iter().fold(Vec3::ZERO, |s, x| s + *x) / fastest.len() as f32;
    let magnitude = mean.length();
    let spread = fastest.iter().map(|x| x.length()).sum::<f32>() / fastest.len() as f32;
    let together = magnitude > 0.0 && magnitude >= 0.5 * spread;
    if !(magnitude >= 2.0 || together && slip_of(magnitude).is_some()) {
        return None;
    }
    let abs = mean.abs();
    let axis = if abs.x >= abs.y && abs.x >= abs.z {
        0
    } else if abs.y >= abs.z {
        1
    } else {
        2
    };
    // Gravity is along -Y or -Z in any cache aerate reads (its up axes):
    // the fastest water accelerating along X, or upward, is a splash
    // against a wall (pressure), not a fall.
    if abs[axis] < 0.8 * magnitude || axis == 0 || mean[axis] > 0.0 {
        return None;
    }
    Some(Gravity {
        axis,
        down_is_negative: mean[axis] < 0.0,
        magnitude,
        rate_checked: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pool at rest and a column falling along `down`, velocities at
    /// time `t` (s).
    fn pour(down: Vec3, t: f32) -> Water {
        let mut w = Water::default();
        for i in 0..20 {
            for j in 0..20 {
                for k in 0..5 {
                    w.positions
                        .push(Vec3::new(i as f32, j as f32, k as f32) * 0.02);
                    w.velocities.push(Vec3::ZERO);
                }
            }
        }
        for i in 0..400 {
            w.positions.push(Vec3::splat(i as f32 * 0.01));
            w.velocities.push(down * G * t);
        }
        w
    }

    #[test]
    fn the_fall_gives_the_down_axis_and_the_frame_rate() {
        for (down, axis) in [(Vec3::NEG_Y, 1), (Vec3::NEG_Z, 2)] {
            for fps in [24.0f32, 48.0] {
                let (a, b) = (pour(down, 0.2), pour(down, 0.2 + 1.0 / fps));
                let g = detect(&a, &b, 1.0 / fps).unwrap();
                assert_eq!((g.axis, g.down_is_negative), (axis, true));
                assert!((g.magnitude - G).abs() < 0.01 * G, "{g:?}");
                // Read at half the true rate, the fall looks half as fast.
                let slow = detect(&a, &b, 2.0 / fps).unwrap();
                assert!((slow.plausible_fps(fps / 2.0) - fps).abs() < 0.02 * fps);
            }
        }
    }

    #[test]
    fn a_fall_a_power_of_ten_off_g_is_a_units_slip() {
        let g = |magnitude| Gravity {
            axis: 1,
            down_is_negative: true,
            magnitude,
            rate_checked: true,
        };
        assert_eq!(g(0.098).scale_slip(), Some(-2));
        assert_eq!(g(981.0).scale_slip(), Some(2));
        assert_eq!(g(9.4).scale_slip(), None);
        // Twice or half g is a frame rate, not units.
        assert_eq!(g(19.6).scale_slip(), None);
        assert_eq!(g(4.9).scale_slip(), None);
        assert_eq!(g(0.098).right_scale(0.01, -2), 1.0);
    }

    /// A FLIP-like cache at time `t` (s): a pool at rest on a 2 cm lattice
    /// and a column of 400 particles falling along -Z from 1 m/s, with no
    /// ids, `extra` more pool particles, and the order reversed.
    fn flip_pour(t: f32, extra: usize) -> Water {
        let mut w = pour(Vec3::ZERO, 0.0);
        w.positions.truncate(2000);
        w.velocities.truncate(2000);
        for i in 0..extra {
            w.positions.push(Vec3::new(i as f32 * 0.02, 0.5, 0.0));
            w.velocities.push(Vec3::ZERO);
        }
        for i in 0..400 {
            let start = Vec3::new(
                0.1 + (i % 4) as f32 * 0.02,
                0.1 + (i / 4 % 4) as f32 * 0.02,
                0.3 + (i / 16) as f32 * 0.02,
            );
            w.positions
                .push(start + Vec3::new(0.0, 0.0, -t - 0.5 * G * t * t));
            w.velocities.push(Vec3::new(0.0, 0.0, -1.0 - G * t));
        }
        w.positions.reverse();
        w.velocities.reverse();
        w
    }

    #[test]
    fn frames_with_no_ids_and_other_counts_are_followed_by_their_motion() {
        // Every 4th frame at 24 fps, and one with 7 more particles.
        let dt = 4.0 / 24.0;
        let (a, b) = (flip_pour(0.05, 0), flip_pour(0.05 + dt, 7));
        let g = detect(&a, &b, dt).unwrap();
        assert_eq!(
            (g.axis, g.down_is_negative, g.rate_checked),
            (2, true, false)
        );
        assert!((g.magnitude - G).abs() < 0.02 * G, "{g:?}");
        let near = detect(
            &flip_pour(0.05, 0),
            &flip_pour(0.05 + 1.0 / 24.0, 7),
            1.0 / 24.0,
        )
        .unwrap();
        assert_eq!((near.axis, near.rate_checked), (2, true));
        assert!((near.magnitude - G).abs() < 0.02 * G, "{near:?}");
        // The same frames taken as 1/24 s apart: the fall looks 4 times g,
        // so the frame rate is caught, not the axis lost.
        let fast = detect(&a, &b, 1.0 / 24.0);
        assert!(fast.is_none_or(|g| g.axis == 2), "{fast:?}");
        // Water that does not move as its velocities say is not followed.
        let mut scrambled = b.clone();
        for (k, p) in scrambled.positions.iter_mut().enumerate() {
            *p += Vec3::new(5.0 + (k % 7) as f32 * 0.11, 0.0, 0.0);
        }
        assert_eq!(detect(&a, &scrambled, dt), None);
        assert!(
            fall(&a, &scrambled, dt)
                .unwrap_err()
                .contains("cannot be followed")
        );
        // Read at the wrong rate the water is still followed: a fall along Z,
        // or no fall, never "cannot be followed".
        let fast = fall(&a, &b, 1.0 / 24.0);
        assert!(
            fast.map_or_else(|why| why.contains("no water falls"), |g| g.axis == 2),
            "{fast:?}"
        );
    }

    #[test]
    fn still_water_and_unpaired_frames_say_nothing() {
        let still = pour(Vec3::ZERO, 0.0);
        assert_eq!(detect(&still, &still, 1.0 / 24.0), None);
        // Water decelerating against a wall along X is no fall.
        let (a, b) = (pour(Vec3::NEG_X, 0.2), pour(Vec3::NEG_X, 0.25));
        assert_eq!(detect(&a, &b, 0.05), None);
        let mut other = still.clone();
        other.velocities.pop();
        other.positions.pop();
        assert_eq!(detect(&still, &other, 1.0 / 24.0), None);
    }
}
