//! Pushing apart keeps time: an overlap parts at a physical speed, so a
//! packed cluster, a stream and a pocket's air do in seconds what they do
//! whatever the frame rate.

use std::collections::HashMap;

use aerate_core::spec::terminal_speed;
use aerate_core::{Aabb, Bubble, BubbleSim, Params, Vec3, WaterFrame};
use aerate_tests::scenes::{Cavity, SplitMix, cavity_pool};

/// A still pool of 1 cm voxels, `n` voxels a side across and `tall` high,
/// one particle at each voxel's centre: no air is trapped in it.
fn still_pool(n: u32, tall: u32) -> (Params, Vec<Vec3>) {
    let h = 0.01;
    let mut x = Vec::new();
    for i in 0..n {
        for j in 0..tall {
            for k in 0..n {
                x.push(Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5) * h);
            }
        }
    }
    let size = Vec3::new(n as f32, tall as f32, n as f32) * h;
    let p = Params {
        cell_size: h,
        bounds: Some(Aabb::new(Vec3::ZERO, size)),
        ..Params::default()
    };
    (p, x)
}

/// `n` bubbles of radius `r` packed at random in a 1 cm cube at `at`.
fn packed(n: u64, r: f32, at: Vec3) -> Vec<Bubble> {
    let mut s = SplitMix::new(3);
    (0..n)
        .map(|id| Bubble {
            position: at + (Vec3::new(s.unit(), s.unit(), s.unit()) - 0.5) * 0.01,
            velocity: Vec3::ZERO,
            radius: r,
            age: 0.0,
            id,
            foam: false,
        })
        .collect()
}

/// Root-mean-square distance of the bubbles from their mean (m).
fn spread(bs: &[Bubble]) -> f32 {
    let m = bs.iter().fold(Vec3::ZERO, |a, b| a + b.position) / bs.len() as f32;
    let s = bs
        .iter()
        .map(|b| (b.position - m).length_squared())
        .sum::<f32>();
    (s / bs.len() as f32).sqrt()
}

/// A cluster of 60 bubbles of 4 mm packed in a 1 cm cube mid-water,
/// stepped at `fps` for 0.25 s: the bubbles after each step.
fn cluster(fps: u32) -> Vec<Vec<Bubble>> {
    let (p, x) = still_pool(30, 30);
    let v = vec![Vec3::ZERO; x.len()];
    let bs = packed(60, 4e-3, Vec3::new(0.15, 0.06, 0.15));
    let mut sim = BubbleSim::new(Params {
        radius_min: 4e-3,
        radius_max: 4e-3,
        ..p
    })
    .unwrap();
    sim.restore(0, 60, bs).unwrap();
    let water = WaterFrame::try_new(&x, &v).unwrap();
    (0..fps / 4)
        .map(|_| {
            sim.step(&water, 1.0 / fps as f32).unwrap();
            sim.bubbles().iter().collect()
        })
        .collect()
}

#[test]
fn two_overlapping_bubbles_part_at_their_rise_speed_at_any_frame_rate() {
    // Two bubbles of 8 mm a millimetre apart, side by side mid-water: they
    // part at the rise speed, the same distance in the same seconds at 24,
    // 48 and 96 fps, until they no longer overlap. (Pushed apart by the whole
    // overlap at once, they were apart after one step, however short.)
    let r = 8e-3;
    let u = terminal_speed(r, Params::default().purity);
    let (p, x) = still_pool(30, 30);
    let v = vec![Vec3::ZERO; x.len()];
    for fps in [24, 48, 96] {
        let mut sim = BubbleSim::new(Params {
            radius_min: r,
            radius_max: r,
            ..p.clone()
        })
        .unwrap();
        let pair = |id: u64, dx: f32| Bubble {
            position: Vec3::new(0.15 + dx, 0.06, 0.15),
            velocity: Vec3::ZERO,
            radius: r,
            age: 0.0,
            id,
            foam: false,
        };
        sim.restore(0, 2, vec![pair(0, -5e-4), pair(1, 5e-4)])
            .unwrap();
        let water = WaterFrame::try_new(&x, &v).unwrap();
        let distance = |sim: &BubbleSim| {
            let b = sim.bubbles().positions();
            b[0].distance(b[1])
        };
        // The pushes of a step are in its velocities: the move of the next
        // step makes them.
        sim.step(&water, 1.0 / fps as f32).unwrap();
        let d0 = distance(&sim);
        let mut checked = 0;
        for k in 1..=fps / 4 {
            sim.step(&water, 1.0 / fps as f32).unwrap();
            let want = d0 + u * k as f32 / fps as f32;
            if want <= 2.0 * r {
                let got = distance(&sim);
                assert!(
                    (got - want).abs() < 0.02 * want,
                    "{fps} fps, step {k}: {got} m apart, want {want}"
                );
                checked += 1;
            }
        }
        assert!(checked >= fps / 24, "{fps} fps: {checked} steps checked");
        assert!(distance(&sim) >= 2.0 * r, "{fps} fps: still overlapping");
    }
}

#[test]
fn a_packed_cluster_spreads_alike_at_24_48_and_96_fps() {
    // The spread at 1/8 s and 1/4 s. Pushes made at a high frame rate carry
    // a little further (a pushed bubble keeps some of its push into the next
    // step, as its inertia says), so the cluster ends a little larger: within
    // 15% (pushes by the whole overlap at once made it 61% larger at 96 fps).
    let at = |fps: u32| {
        let steps = cluster(fps);
        [
            spread(&steps[fps as usize / 8 - 1]),
            spread(&steps[fps as usize / 4 - 1]),
        ]
    };
    let base = at(24);
    assert!(base[0] > 2.5 * 0.0049, "it spreads: {base:?}");
    for fps in [48, 96] {
        let s = at(fps);
        for (a, b) in s.iter().zip(&base) {
            assert!(
                (a / b - 1.0).abs() < 0.15,
                "{fps} fps: {s:?} against {base:?} at 24 fps"
            );
        }
    }
}

/// Mean rise speed (m/s) between ages 0.25 s and 0.75 s of a stream of
/// bubbles of 6 mm put at one site near the floor of a still pool, 24 a
/// second, stepped at `fps`: at 24 a second they are closer than their
/// diameter at their rise speed, so each pushes the one above it.
fn stream_speed(fps: u32) -> f32 {
    let r = 6e-3;
    let (p, x) = still_pool(10, 80);
    let v = vec![Vec3::ZERO; x.len()];
    let mut sim = BubbleSim::new(Params {
        radius_min: r,
        radius_max: r,
        ..p
    })
    .unwrap();
    let water = WaterFrame::try_new(&x, &v).unwrap();
    let mut heights: HashMap<u64, (f32, f32)> = HashMap::new();
    let mut next_id = 0;
    for step in 0..fps * 2 {
        let due = u64::from(step * 24 / fps) + 1;
        let mut bs: Vec<Bubble> = sim.bubbles().iter().collect();
        while next_id < due {
            bs.push(Bubble {
                position: Vec3::new(0.05, 0.03, 0.05),
                velocity: Vec3::ZERO,
                radius: r,
                age: 0.0,
                id: next_id,
                foam: false,
            });
            next_id += 1;
        }
        sim.restore(u64::from(step), next_id, bs).unwrap();
        sim.step(&water, 1.0 / fps as f32).unwrap();
        for b in sim.bubbles().iter() {
            let e = heights.entry(b.id).or_insert((f32::NAN, f32::NAN));
            if b.age >= 0.25 && e.0.is_nan() {
                e.0 = b.position.y;
            }
            if b.age >= 0.75 && e.1.is_nan() {
                e.1 = b.position.y;
            }
        }
    }
    let speeds: Vec<f32> = heights
        .values()
        .filter(|h| h.1.is_finite())
        .map(|h| (h.1 - h.0) / 0.5)
        .collect();
    assert!(speeds.len() > 20, "{fps} fps: {} bubbles", speeds.len());
    speeds.iter().sum::<f32>() / speeds.len() as f32
}

#[test]
fn a_stream_from_one_site_rises_alike_at_24_48_and_96_fps() {
    let speeds: Vec<f32> = [24, 48, 96].into_iter().map(stream_speed).collect();
    let u = terminal_speed(6e-3, Params::default().purity);
    for s in &speeds {
        assert!((s / speeds[0] - 1.0).abs() < 0.05, "{speeds:?}");
        // Pushed by the ones below, the stream rises at least as fast as
        // one bubble alone.
        assert!(*s > 0.98 * u, "{speeds:?} against {u}");
    }
}

/// Seconds from the birth of a closed pocket's air (bubbles of 4 to 8 mm)
/// until half its bubbles have left it, stepping at `fps` (interpolated
/// between steps).
fn pocket_half_life(fps: u32) -> f32 {
    let c = Cavity::closed(Vec3::new(0.3, 0.2, 0.3), 0.06);
    let params = Params {
        radius_min: 4e-3,
        radius_max: 8e-3,
        bounds: Some(Aabb::new(Vec3::ZERO, Vec3::splat(0.6))),
        grid_origin: Vec3::new(0.013, 0.005, 0.017),
        ..Params::from_spacing(0.02).unwrap()
    };
    let mut sim = BubbleSim::new(params).unwrap();
    let w = cavity_pool(Vec3::new(0.6, 0.4, 0.6), 0.02, Vec3::ZERO, &[c], 0.0);
    let frame = WaterFrame::try_new(&w.positions, &w.velocities).unwrap();
    let inside = |sim: &BubbleSim| {
        let near = |p: &&Vec3| (**p - c.centre).length() < c.radius + 0.02;
        sim.bubbles().positions().iter().filter(near).count() as f32
    };
    sim.step(&frame, 1.0 / fps as f32).unwrap();
    let (born, mut last) = (inside(&sim), inside(&sim));
    assert!(born > 200.0, "{born} born");
    for k in 1..fps {
        sim.step(&frame, 1.0 / fps as f32).unwrap();
        let n = inside(&sim);
        if n < born / 2.0 {
            let f = (last - born / 2.0) / (last - n);
            return (k as f32 - 1.0 + f) / fps as f32;
        }
        last = n;
    }
    panic!("{fps} fps: the pocket kept half its bubbles for a second");
}

#[test]
fn a_pocket_empties_alike_at_24_48_and_96_fps() {
    let t: Vec<f32> = [24, 48, 96].into_iter().map(pocket_half_life).collect();
    for s in &t {
        assert!((s / t[0] - 1.0).abs() < 0.1, "half-lives {t:?} s");
    }
}
