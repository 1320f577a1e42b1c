//! Bubble motion: rise speeds against published check points, and rise
//! speeds that do not depend on the step size.

use aerate_core::spec::terminal_speed;
use aerate_core::{Aabb, BubbleSim, Motion, Params, Purity, Vec3, WaterFrame};

fn within(got: f32, want: f32, tol: f32) -> bool {
    (got / want - 1.0).abs() <= tol
}

#[test]
fn rise_speeds_match_the_check_points_within_15_percent() {
    use Purity::{Clean, Contaminated};
    // (radius m, purity, expected m/s): Clift, Grace and Weber's curves for
    // air in water, as the issue lists them.
    let points = [
        (0.05e-3, Contaminated, 0.0055),
        (0.05e-3, Clean, 0.008),
        (0.5e-3, Contaminated, 0.11),
        (0.5e-3, Clean, 0.28),
        (1e-3, Clean, 0.28),
        (2e-3, Clean, 0.25),
        (5e-3, Clean, 0.25),
        (5e-3, Contaminated, 0.25),
        (10e-3, Clean, 0.31),
        (25e-3, Clean, 0.50),
    ];
    for (r, purity, want) in points {
        let got = terminal_speed(r, purity);
        assert!(
            within(got, want, 0.15),
            "r = {} mm, {purity:?}: {got} m/s, want {want}",
            r * 1e3
        );
    }
    // 1 to 5 mm: between 23 and 30 cm/s (15% slack on the ends).
    for i in 0..=40 {
        let r = 1e-3 + 4e-3 * i as f32 / 40.0;
        let got = terminal_speed(r, Purity::Clean);
        assert!((0.23 * 0.85..=0.30 * 1.15).contains(&got), "{r}: {got}");
    }
    // Small bubbles are faster in clean water; it never matters for big ones.
    assert!(terminal_speed(0.3e-3, Clean) > 1.5 * terminal_speed(0.3e-3, Contaminated));
    assert_eq!(
        terminal_speed(20e-3, Clean),
        terminal_speed(20e-3, Contaminated)
    );
}

/// A still pool of 1 cm voxels, 10 x 60 x 10, one particle per voxel, with
/// one empty voxel near the floor: it traps a bubble on the first step.
fn pool() -> (Params, Vec<Vec3>, Vec<Vec3>) {
    let h = 0.01;
    let mut x = Vec::new();
    for i in 0..10 {
        for j in 0..60 {
            for k in 0..10 {
                if (i, j, k) != (5, 3, 5) {
                    x.push(Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5) * h);
                }
            }
        }
    }
    let v = vec![Vec3::ZERO; x.len()];
    let p = Params {
        cell_size: h,
        radius_min: 2e-3,
        radius_max: 2e-3,
        bounds: Some(Aabb::new(Vec3::ZERO, Vec3::new(0.1, 0.6, 0.1))),
        max_bubbles: 1,
        emission: aerate_core::Emission::Paper,
        ..Params::default()
    };
    (p, x, v)
}

/// Height of bubble 0 at times 0.25 s and 0.75 s, stepping at `rate` steps/s.
fn heights(p: &Params, x: &[Vec3], v: &[Vec3], rate: u32) -> (f32, f32) {
    let mut sim = BubbleSim::new(p.clone()).unwrap();
    let water = WaterFrame::try_new(x, v).unwrap();
    let dt = 1.0 / rate as f32;
    let (mut a, mut b) = (f32::NAN, f32::NAN);
    for step in 1..=(rate * 3 / 4) {
        sim.step(&water, dt).unwrap();
        let y = sim.bubbles().iter().find(|b| b.id == 0).unwrap().position.y;
        if step == rate / 4 {
            a = y;
        }
        b = y;
    }
    (a, b)
}

#[test]
fn rise_speed_is_the_same_at_24_48_and_96_steps_per_second() {
    let (p, x, v) = pool();
    let u = terminal_speed(2e-3, p.purity);
    let speeds: Vec<f32> = [24, 48, 96]
        .iter()
        .map(|&rate| {
            let (a, b) = heights(&p, &x, &v, rate);
            (b - a) / 0.5
        })
        .collect();
    for s in &speeds {
        assert!(within(*s, speeds[0], 0.02), "{speeds:?}");
        // And it is the terminal speed of a 2 mm bubble.
        assert!(within(*s, u, 0.02), "{speeds:?} vs {u}");
    }
}

#[test]
fn the_papers_motion_is_still_there() {
    // buoyancy * radius: 10 /s * 2 mm = 2 cm/s, whatever the bubble's size
    // would say physically.
    let (mut p, x, v) = pool();
    p.motion = Motion::Paper;
    let (a, b) = heights(&p, &x, &v, 48);
    let s = (b - a) / 0.5;
    assert!(within(s, p.buoyancy * 2e-3, 0.02), "{s}");
}

#[test]
fn log_normal_radii_have_the_asked_median_and_spread() {
    use aerate_core::RadiusDistribution;
    use aerate_core::spec::CellKey;
    let p = Params {
        radius_min: 1e-4,
        radius_max: 1e-2,
        radius_distribution: RadiusDistribution::LogNormal {
            median: 1e-3,
            sigma: 0.6,
        },
        ..Params::default()
    };
    p.validate().unwrap();
    let mut logs: Vec<f64> = (0..20_000)
        .map(|i| {
            let [u, v] = aerate_core::spec::emission_units(3, 1, CellKey::new(i, -i, 7));
            f64::from(p.radius_from(u, v)).ln()
        })
        .collect();
    logs.sort_by(f64::total_cmp);
    let median = logs[logs.len() / 2].exp();
    let mean = logs.iter().sum::<f64>() / logs.len() as f64;
    let sd = (logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / logs.len() as f64).sqrt();
    assert!((median / 1e-3 - 1.0).abs() < 0.03, "median {median}");
    assert!((sd / 0.6 - 1.0).abs() < 0.03, "sigma {sd}");
    // Many small, few large: the mean radius is above the median.
    let mean_r = logs.iter().map(|l| l.exp()).sum::<f64>() / logs.len() as f64;
    assert!(mean_r > 1.1 * median);
    // A median outside the range is refused.
    let bad = Params {
        radius_distribution: RadiusDistribution::LogNormal {
            median: 1.0,
            sigma: 0.6,
        },
        ..p
    };
    assert!(bad.validate().is_err());
}
