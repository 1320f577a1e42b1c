//! Where bubbles are born (`Emission::Trapped`, the default): only where
//! water cuts air off from the open air, once, holding that air's volume.
//! Each scene is also run under the paper's rule (`Emission::Paper`), which
//! these tests show failing.

use aerate_core::{Aabb, BubbleSim, Emission, Params, Vec3, WaterFrame};
use aerate_tests::scenes::{
    Cavity, Sampling, Water, boxes, cavity_pool, drop_over_pool, sampled_pool,
};

const SPACING: f32 = 0.02;

/// Runs `frames` with `emission`; returns per frame (emitted, volume of
/// the bubbles emitted in m^3).
fn births(params: &Params, emission: Emission, frames: &[Water], dt: f32) -> Vec<(u64, f64)> {
    let mut sim = BubbleSim::new(Params {
        emission,
        ..params.clone()
    })
    .unwrap();
    frames
        .iter()
        .map(|w| {
            let s = sim
                .step(
                    &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                    dt,
                )
                .unwrap();
            let radii = sim.bubbles().radii();
            let new = &radii[radii.len() - s.emitted as usize..];
            let volume = new
                .iter()
                .map(|&r| 4.0 / 3.0 * std::f64::consts::PI * f64::from(r).powi(3))
                .sum();
            (s.emitted, volume)
        })
        .collect()
}

fn total(b: &[(u64, f64)]) -> (u64, f64) {
    b.iter().fold((0, 0.0), |(n, v), &(a, b)| (n + a, v + b))
}

/// A container `size` on the floor at y = 0. The grid's voxels do not line
/// up with it: the lowest layer of voxels reaches 5 mm over the floor, a
/// thin slice under the lowest particles.
fn params_in(size: Vec3) -> Params {
    let p = Params::from_spacing(SPACING).unwrap();
    Params {
        bounds: Some(Aabb::new(Vec3::ZERO, size)),
        grid_origin: Vec3::new(0.013, 0.005, 0.017),
        ..p
    }
}

#[test]
fn still_pools_trap_no_air_however_they_are_sampled() {
    let size = Vec3::new(0.6, 0.3, 0.4);
    for sampling in [Sampling::Lattice, Sampling::Flip, Sampling::Settled] {
        let w = sampled_pool(3, size, SPACING, sampling);
        let frames = vec![w; 5];
        // The default voxel (two spacings), and one of a spacing (what a
        // spacing measured too small gives), where sampling holes abound.
        let mut paper_births = 0;
        for cell in [2.0 * SPACING, SPACING] {
            let params = Params {
                cell_size: cell,
                ..params_in(Vec3::new(0.6, 0.5, 0.4))
            };
            let ours = total(&births(&params, Emission::Trapped, &frames, 1.0 / 24.0));
            let paper = total(&births(&params, Emission::Paper, &frames, 1.0 / 24.0));
            assert_eq!(
                ours.0, 0,
                "{sampling:?}, cell {cell}: births in still water"
            );
            eprintln!(
                "{sampling:?}, cell {cell}: the paper's rule {} births",
                paper.0
            );
            paper_births += paper.0;
        }
        if sampling != Sampling::Lattice {
            assert!(
                paper_births > 0,
                "{sampling:?}: the paper's rule finds holes"
            );
        }
    }
}

#[test]
fn air_under_a_falling_drop_or_a_sheet_or_an_overhang_is_open() {
    let params = params_in(Vec3::new(0.8, 0.8, 0.8));
    // A drop falling toward the pool, frames at 24 fps, not touching it.
    let drop: Vec<Water> = (0..6)
        .map(|k| {
            let y = 0.6 - 0.05 * k as f32;
            drop_over_pool(Vec3::new(0.4, y, 0.4), 0.08, 1.2, 0.8, 0.2, SPACING)
        })
        .collect();
    // A sheet over open air: a slab above the pool, open on all sides.
    let sheet = boxes(
        &[
            (Vec3::ZERO, Vec3::new(0.8, 0.2, 0.8)),
            (Vec3::new(0.1, 0.4, 0.1), Vec3::new(0.7, 0.46, 0.7)),
        ],
        SPACING,
    );
    // An overhang: a slab from one wall over an air gap, open on the far side.
    let overhang = boxes(
        &[
            (Vec3::ZERO, Vec3::new(0.8, 0.2, 0.8)),
            (Vec3::new(0.0, 0.4, 0.0), Vec3::new(0.5, 0.5, 0.8)),
        ],
        SPACING,
    );
    for (name, frames) in [
        ("drop", drop),
        ("sheet", vec![sheet; 4]),
        ("overhang", vec![overhang; 4]),
    ] {
        let ours = total(&births(&params, Emission::Trapped, &frames, 1.0 / 24.0));
        let paper = total(&births(&params, Emission::Paper, &frames, 1.0 / 24.0));
        assert_eq!(ours.0, 0, "{name}: births in open air");
        assert!(paper.0 > 0, "{name}: the paper's rule births under it");
    }
}

#[test]
fn air_under_water_that_spans_the_container_is_trapped_however_high_it_is() {
    // A lid of water from wall to wall, lifted off the floor: the air under
    // it cannot leave without passing through water. With a gap at one
    // wall it can.
    let size = Vec3::new(0.4, 0.6, 0.4);
    let params = params_in(size);
    for lift in [0.06, 0.2, 0.3] {
        let lid = boxes(
            &[(Vec3::new(0.0, lift, 0.0), Vec3::new(0.4, lift + 0.1, 0.4))],
            SPACING,
        );
        let (n, v) = total(&births(&params, Emission::Trapped, &[lid], 1.0 / 24.0));
        let under = f64::from(size.x * size.z * lift);
        assert!(n > 0, "lift {lift}: no air trapped under the lid");
        assert!(
            v > 0.5 * under && v < 1.2 * under,
            "lift {lift}: {v} m^3 trapped of {under} under the lid"
        );
        let gap = boxes(
            &[(Vec3::new(0.0, lift, 0.0), Vec3::new(0.3, lift + 0.1, 0.4))],
            SPACING,
        );
        let (n, _) = total(&births(&params, Emission::Trapped, &[gap], 1.0 / 24.0));
        assert_eq!(
            n, 0,
            "lift {lift}: air trapped under a lid open at one wall"
        );
    }
}

fn cavity(close: f32) -> Cavity {
    Cavity {
        centre: Vec3::new(0.3, 0.2, 0.3),
        radius: 0.14,
        chimney: 0.05,
        close,
        collapse: 0.6,
    }
}

fn cavity_run(fps: f32, drift: Vec3, c: Cavity) -> (u64, f64, Vec<u64>) {
    let size = Vec3::new(0.6, 0.4, 0.6);
    let params = params_in(Vec3::new(0.6, 0.6, 0.6));
    let frames: Vec<Water> = (0..(fps as usize))
        .map(|k| cavity_pool(size, SPACING, drift, &[c], k as f32 / fps))
        .collect();
    let b = births(&params, Emission::Trapped, &frames, 1.0 / fps);
    let (n, v) = total(&b);
    let at: Vec<u64> = b
        .iter()
        .enumerate()
        .filter(|(_, x)| x.0 > 0)
        .map(|(k, _)| k as u64)
        .collect();
    (n, v, at)
}

#[test]
fn a_cavity_that_closes_traps_its_air_once_and_one_left_open_traps_none() {
    let (n, v, at) = cavity_run(24.0, Vec3::ZERO, cavity(0.2));
    // Births at one frame only: the first at or after 0.2 s.
    assert_eq!(at, vec![5], "births at frames {at:?}");
    let sphere = 4.0 / 3.0 * std::f64::consts::PI * 0.14f64.powi(3);
    // The air the particles' spheres leave free: smaller than the sphere.
    assert!(v > 0.3 * sphere && v < sphere, "{v} m^3 of {sphere}");
    assert!(n > 50, "{n} bubbles");
    let (open, ..) = cavity_run(24.0, Vec3::ZERO, cavity(10.0));
    assert_eq!(open, 0, "a cavity open to the air traps nothing");
}

#[test]
fn a_stray_particle_far_above_the_container_changes_nothing() {
    // SPH caches often hold a few particles flung far away. One a kilometre
    // above the glass must not grow the air test's box past its limit (the
    // frame would be skipped, and the cavity would trap nothing).
    let params = params_in(Vec3::new(0.6, 0.6, 0.6));
    let size = Vec3::new(0.6, 0.4, 0.6);
    let clean: Vec<Water> = (0..24)
        .map(|k| cavity_pool(size, SPACING, Vec3::ZERO, &[cavity(0.2)], k as f32 / 24.0))
        .collect();
    let stray: Vec<Water> = clean
        .iter()
        .map(|w| {
            let mut w = w.clone();
            w.positions.push(Vec3::new(0.3, 1000.0, 0.3));
            w.velocities.push(Vec3::ZERO);
            w
        })
        .collect();
    let a = births(&params, Emission::Trapped, &clean, 1.0 / 24.0);
    let b = births(&params, Emission::Trapped, &stray, 1.0 / 24.0);
    assert!(total(&a).0 > 50, "{:?}", total(&a));
    assert_eq!(a, b);
}

#[test]
fn the_air_trapped_by_one_pocket_is_the_same_at_24_48_and_96_fps() {
    let drift = Vec3::new(0.15, 0.0, 0.05);
    let runs: Vec<_> = [24.0, 48.0, 96.0]
        .iter()
        .map(|&fps| cavity_run(fps, drift, cavity(0.21)))
        .collect();
    let (n0, v0, _) = runs[0];
    for (fps, (n, v, at)) in [24, 48, 96].iter().zip(&runs) {
        eprintln!("{fps} fps: {n} bubbles, {v:.3e} m^3, at frames {at:?}");
        assert!(
            (v / v0 - 1.0).abs() < 0.05,
            "{fps} fps: volume {v} against {v0}"
        );
        let dn = (*n as f64 / n0 as f64 - 1.0).abs();
        assert!(dn < 0.05, "{fps} fps: {n} bubbles against {n0}");
    }
}

/// Pairs of bubbles (not foam) whose spheres overlap by more than `frac` of
/// the smaller radius, and the worst overlap (of the smaller radius), by
/// brute force.
fn overlapping_pairs(sim: &BubbleSim, frac: f32) -> (usize, f32) {
    let bs: Vec<_> = sim.bubbles().iter().filter(|b| !b.foam).collect();
    let (mut n, mut worst) = (0, 0.0f32);
    for (i, a) in bs.iter().enumerate() {
        for b in &bs[i + 1..] {
            let overlap =
                (a.radius + b.radius - a.position.distance(b.position)) / a.radius.min(b.radius);
            n += usize::from(overlap > frac);
            worst = worst.max(overlap);
        }
    }
    (n, worst)
}

#[test]
fn bubbles_from_a_pocket_do_not_pass_through_each_other() {
    // A pocket's air fills its voxels, so its bubbles are born packed at
    // their own volume, more than spheres apart can fill. Pushed apart (the
    // default), those born wholly inside others join them, the rest spread
    // within a few steps, and stay apart in the raft they make under the
    // surface: from the fourth frame after birth, no pair overlaps by more
    // than a third of the smaller radius and at most one pair in 40 by more
    // than 5% in any frame (a step pressed together may stop with pairs
    // up to a quarter of a radius deep); left alone (the paper's),
    // thousands overlap at every frame.
    let size = Vec3::new(0.6, 0.4, 0.6);
    let fps = 24.0;
    let frames: Vec<Water> = (0..72)
        .map(|k| cavity_pool(size, SPACING, Vec3::ZERO, &[cavity(0.2)], k as f32 / fps))
        .collect();
    let run = |separate: bool| {
        let mut sim = BubbleSim::new(Params {
            separate,
            ..params_in(Vec3::new(0.6, 0.6, 0.6))
        })
        .unwrap();
        frames
            .iter()
            .map(|w| {
                sim.step(
                    &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                    1.0 / fps,
                )
                .unwrap();
                let (pairs, worst) = overlapping_pairs(&sim, 0.05 + 1e-4);
                (pairs, worst, sim.bubbles().len())
            })
            .collect::<Vec<_>>()
    };
    let apart = run(true);
    let together = run(false);
    let show = |v: &[(usize, f32, usize)]| {
        v.iter()
            .map(|&(p, w, n)| format!("{p}/{n} {:.0}%", 100.0 * w))
            .collect::<Vec<_>>()
            .join(", ")
    };
    eprintln!(
        "pairs over 5% / bubbles, worst overlap, per frame, pushed apart: {}",
        show(&apart)
    );
    eprintln!("left alone: {}", show(&together));
    // Births at frame 5 (0.2 s).
    assert_eq!(apart[4].2, 0);
    assert!(apart[5].2 > 500, "{:?}", apart[5]);
    for (k, &(pairs, worst, n)) in apart.iter().enumerate().skip(9) {
        assert!(
            40 * pairs <= n && worst <= 1.0 / 3.0,
            "frame {k}: {pairs} pairs of {n} bubbles overlap by over 5%, the worst by {worst}"
        );
    }
    let sum = |v: &[(usize, f32, usize)]| v[6..].iter().map(|x| x.0).sum::<usize>();
    assert!(
        50 * sum(&apart) <= sum(&together),
        "{} pairs over the run against {}",
        sum(&apart),
        sum(&together)
    );
}

#[test]
fn a_pocket_at_physical_sizes_is_born_whole_or_counted_where_the_budget_bites() {
    // The same pocket with the spacing's radii and with the spectrum's
    // (0.1 to 5 mm): a 4 cm voxel's air then needs about 16,000 bubbles,
    // and the pocket's about 10^5. They are born, so long as the budget
    // allows; past it, the air not born is counted as dropped, and born
    // plus dropped is the pocket's air either way.
    let size = Vec3::new(0.6, 0.4, 0.6);
    let small_pocket = Cavity {
        radius: 0.06,
        ..cavity(0.2)
    };
    let frames = |c: Cavity| -> Vec<Water> {
        (0..8)
            .map(|k| cavity_pool(size, SPACING, Vec3::ZERO, &[c], k as f32 / 24.0))
            .collect()
    };
    let air = |params: Params, frames: &[Water]| {
        let mut sim = BubbleSim::new(params).unwrap();
        let (mut born, mut dropped, mut most) = (0.0, 0.0, 0);
        for w in frames {
            let s = sim
                .step(
                    &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                    1.0 / 24.0,
                )
                .unwrap();
            born += s.air_pockets;
            dropped += s.air_capped;
            most = most.max(s.emitted);
        }
        (born, dropped, most)
    };
    let base = Params {
        separate: false,
        ..params_in(Vec3::new(0.6, 0.6, 0.6))
    };
    let (small, small_frames) = (frames(small_pocket), frames(cavity(0.2)));
    let (born, dropped, _) = air(base.clone(), &small_frames);
    assert!(born > 1e-3 && dropped < 1e-3 * born, "{born} {dropped}");
    // A roomy budget: every bubble born, many per voxel.
    let (whole, none, most) = air(base.clone().with_physical_sizes(), &small);
    let (coarse, _, _) = air(base.clone(), &small);
    assert!(none < 1e-4 * whole, "{whole} born, {none} dropped");
    assert!(
        (whole / coarse - 1.0).abs() < 1e-3,
        "{whole} against {coarse}"
    );
    assert!(most > 20_000, "{most} bubbles in one frame");
    // A tight one: most of the large pocket's air is dropped, and counted.
    let tight = Params {
        max_bubbles: 20_000,
        ..base.with_physical_sizes()
    };
    let (some, lost, _) = air(tight, &small_frames);
    assert!(lost > 0.5 * born, "{some} born, {lost} dropped of {born}");
    assert!(
        ((some + lost) / (born + dropped) - 1.0).abs() < 1e-4,
        "{some} + {lost} against {born}"
    );
}

/// A still pool with a pocket the cache keeps closed for `seconds`: per
/// step, the heights at which bubbles left, and at the end the bubbles
/// still in the pocket and the bubbles born.
fn kept_pocket(separate: bool, seconds: f32) -> (Vec<f32>, usize, u64) {
    let size = Vec3::new(0.6, 0.4, 0.6);
    let c = Cavity::closed(Vec3::new(0.3, 0.2, 0.3), 0.06);
    let params = Params {
        separate,
        ..params_in(Vec3::new(0.6, 0.6, 0.6))
    };
    let mut sim = BubbleSim::new(params).unwrap();
    let w = cavity_pool(size, SPACING, Vec3::ZERO, &[c], 0.0);
    let frame = WaterFrame::try_new(&w.positions, &w.velocities).unwrap();
    let mut last: std::collections::HashMap<u64, f32> = Default::default();
    let (mut left_at, mut born) = (Vec::new(), 0);
    for _ in 0..(seconds * 24.0) as usize {
        let s = sim.step(&frame, 1.0 / 24.0).unwrap();
        born += s.emitted;
        let b = sim.bubbles();
        let now: std::collections::HashMap<u64, f32> = b
            .ids()
            .iter()
            .zip(b.positions())
            .map(|(&i, p)| (i, p.y))
            .collect();
        left_at.extend(
            last.iter()
                .filter(|(i, _)| !now.contains_key(i))
                .map(|(_, &y)| y),
        );
        last = now;
    }
    let inside = sim
        .bubbles()
        .positions()
        .iter()
        .filter(|p| (**p - c.centre).length() < c.radius + 0.04)
        .count();
    (left_at, inside, born)
}

#[test]
fn bubbles_leave_a_pocket_the_cache_keeps_by_rising_and_burst_only_at_the_surface() {
    for separate in [true, false] {
        let (left_at, inside, born) = kept_pocket(separate, 4.0);
        assert!(born > 20, "separate {separate}: {born} born");
        // None bursts under water: every bubble that left was at the top.
        let deep: Vec<&f32> = left_at.iter().filter(|&&y| y < 0.4 - 0.06).collect();
        assert!(deep.is_empty(), "separate {separate}: left at {deep:?}");
        assert!(
            !left_at.is_empty(),
            "separate {separate}: none of {born} burst"
        );
        // None sits still in the pocket.
        assert_eq!(
            inside, 0,
            "separate {separate}: {inside} of {born} still in the pocket"
        );
    }
}
