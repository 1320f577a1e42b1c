//! Property 7: NaN, infinite and absurd inputs never panic and are counted;
//! they have no effect on the result.

use aerate_core::{BubbleSim, FrameError, Params, StepError, Vec3, WaterFrame};
use aerate_tests::scenes::{Water, splash_of};
use proptest::prelude::*;

use crate::common::bits;

const BAD: [f32; 6] = [
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    1e30,
    -1e30,
    3e38,
];

#[test]
fn bad_particles_are_counted_and_change_nothing() {
    let clean = splash_of(aerate_tests::seeds::SEED_1, 5000, 0.04);
    let mut dirty = clean.clone();
    let (mut non_finite, mut out_of_range) = (0, 0);
    for (i, &bad) in BAD.iter().cycle().take(60).enumerate() {
        let mut p = clean.positions[i * 7];
        let mut v = clean.velocities[i * 7];
        match i % 3 {
            0 => p[i % 3] = bad,
            1 => v[i % 3] = bad,
            _ => {
                p = Vec3::splat(bad);
                v = Vec3::splat(bad);
            }
        }
        if bad.is_finite() {
            out_of_range += 1;
        } else {
            non_finite += 1;
        }
        dirty.positions.insert(i * 11, p);
        dirty.velocities.insert(i * 11, v);
    }
    let params = Params {
        emission: aerate_core::Emission::Paper,
        ..Params::from_spacing(0.04).unwrap()
    };
    let mut a = BubbleSim::new(params.clone()).unwrap();
    let mut b = BubbleSim::new(params).unwrap();
    for _ in 0..3 {
        a.step(
            &WaterFrame::try_new(&clean.positions, &clean.velocities).unwrap(),
            0.04,
        )
        .unwrap();
        let s = b
            .step(
                &WaterFrame::try_new(&dirty.positions, &dirty.velocities).unwrap(),
                0.04,
            )
            .unwrap();
        assert_eq!(s.skipped_non_finite, non_finite);
        assert_eq!(s.skipped_out_of_range, out_of_range);
        assert_eq!(s.water_particles, dirty.len() as u64);
    }
    assert!(!a.bubbles().is_empty());
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn bad_time_steps_and_lengths_are_errors() {
    let w = splash_of(1, 500, 0.04);
    let mut sim = BubbleSim::new(Params::from_spacing(0.04).unwrap()).unwrap();
    let frame = WaterFrame::try_new(&w.positions, &w.velocities).unwrap();
    for dt in [f32::NAN, -0.1, f32::INFINITY, 2e6] {
        assert!(matches!(sim.step(&frame, dt), Err(StepError::InvalidDt(_))));
    }
    assert_eq!(sim.frame(), 0, "a refused step changes nothing");
    assert!(matches!(
        WaterFrame::try_new(&w.positions, &w.velocities[1..]),
        Err(FrameError::LengthMismatch { .. })
    ));
    assert!(frame.with_ids(&[1, 2, 3]).is_err());
    assert!(sim.step(&frame, 0.0).is_ok());
}

#[test]
fn absurd_parameters_are_refused_not_panicked_on() {
    for (p, field) in [
        (
            Params {
                cell_size: 1e-30,
                ..Params::default()
            },
            "cell_size",
        ),
        (
            Params {
                cell_size: 1e30,
                ..Params::default()
            },
            "cell_size",
        ),
        (
            Params {
                radius_max: 2e38,
                ..Params::default()
            },
            "radius_max",
        ),
        (
            Params {
                buoyancy: f32::INFINITY,
                ..Params::default()
            },
            "buoyancy",
        ),
        (
            Params {
                burst_rate: f32::NAN,
                ..Params::default()
            },
            "burst_rate",
        ),
    ] {
        let e = BubbleSim::new(p).expect_err(field);
        assert_eq!(e.field, field);
    }
}

#[test]
fn empty_frames_are_fine() {
    let mut sim = BubbleSim::new(Params::default()).unwrap();
    let s = sim
        .step(&WaterFrame::try_new(&[], &[]).unwrap(), 0.04)
        .unwrap();
    assert_eq!((s.alive, s.emitted, s.water_cells), (0, 0, 0));
}

fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => -5.0f32..5.0,
        1 => any::<u32>().prop_map(f32::from_bits),
        1 => prop::sample::select(BAD.to_vec()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_floats_never_panic(
        raw in prop::collection::vec((any_f32(), any_f32(), any_f32(), any_f32(), any_f32(), any_f32()), 0..300),
        cell in prop::sample::select(vec![1e-9f32, 1e-6, 0.1, 7.0, 1e9]),
        dt in prop::sample::select(vec![0.0f32, 0.04, 1e6]),
    ) {
        let w = Water {
            positions: raw.iter().map(|r| Vec3::new(r.0, r.1, r.2)).collect(),
            velocities: raw.iter().map(|r| Vec3::new(r.3, r.4, r.5)).collect(),
        };
        let params = Params { cell_size: cell, ..Params::default() };
        let mut sim = BubbleSim::new(params).unwrap();
        for _ in 0..3 {
            let s = sim.step(&WaterFrame::try_new(&w.positions, &w.velocities).unwrap(), dt).unwrap();
            let bad = w.positions.iter().zip(&w.velocities).filter(|(p, v)| !(p.is_finite() && v.is_finite())).count();
            prop_assert_eq!(s.skipped_non_finite, bad as u64);
            prop_assert!(s.skipped_out_of_range + s.skipped_non_finite <= w.len() as u64);
            for b in sim.bubbles().iter() {
                prop_assert!(b.position.is_finite());
            }
        }
    }
}
