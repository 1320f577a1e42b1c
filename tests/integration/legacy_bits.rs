//! The rules as of 0.1 keep their bits. New rules of the default model come
//! with switches; with them off (`legacy`), every bubble of every frame is
//! the same bits as before they existed, on real frames and on generated
//! scenes, for the paper's rules and for every option of 0.1. The hashes
//! below were recorded with the engine of 0.1, before the new rules.

use aerate::io;
use aerate::water::water_of;
use aerate_core::{
    Aabb, BubbleSim, Dimension, Motion, Params, Purity, RadiusDistribution, Shape, Vec3, WaterFrame,
};
use aerate_tests::scenes::{Water, splash_of};
use aerate_tests::seeds::SEED_1;

use crate::real_data::fixture_dir;

/// The parameters as 0.1 read them: the switches of later rules off.
fn legacy(p: Params) -> Params {
    Params {
        contact: false,
        escape: false,
        emission: aerate_core::Emission::Paper,
        surface: aerate_core::Surface::Paper,
        separate: false,
        ..p
    }
}

/// FNV-1a over every bubble's bits and the step's counts, frame by frame.
fn hash_run(params: Params, frames: &[Water], steps: usize, dt: f32) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |v: u64| {
        for b in v.to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    let mut sim = BubbleSim::new(legacy(params)).unwrap();
    let mut emitted = 0;
    for k in 0..steps {
        let w = &frames[k % frames.len()];
        let s = sim
            .step(
                &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                dt,
            )
            .unwrap();
        emitted += s.emitted;
        for v in [
            s.emitted,
            s.burst,
            s.culled_isolated,
            s.culled_out_of_bounds,
            s.merged,
            s.foamed,
            s.alive,
        ] {
            eat(v);
        }
        let mut bubbles: Vec<_> = sim.bubbles().iter().collect();
        bubbles.sort_by_key(|b| b.id);
        for b in bubbles {
            for f in b
                .position
                .to_array()
                .into_iter()
                .chain(b.velocity.to_array())
                .chain([b.radius, b.age])
            {
                eat(u64::from(f.to_bits()));
            }
            eat(b.id);
            eat(u64::from(b.foam));
        }
    }
    assert!(emitted > 10, "the scene makes bubbles ({emitted})");
    h
}

fn fixture_frames() -> Vec<Water> {
    [39, 40, 41]
        .iter()
        .map(|f| {
            let (_, c) =
                io::read(&fixture_dir().join(format!("ParticleData_Fluid_{f}.bgeo"))).unwrap();
            let w = water_of(&c, 1.0);
            Water {
                positions: w.positions,
                velocities: w.velocities,
            }
        })
        .collect()
}

/// `aerate run`'s defaults for sph-a (spacing 0.04 m, its tank).
fn sph_a_params() -> Params {
    Params {
        bounds: Some(Aabb::new(
            Vec3::new(-1.99, 0.0066, -0.747),
            Vec3::new(1.987, 2.935, 0.747),
        )),
        ..Params::from_spacing(0.04).unwrap()
    }
}

fn paper(p: Params) -> Params {
    Params {
        motion: Motion::Paper,
        walls_are_water: false,
        burst_in_surface_water: false,
        ..p
    }
}

fn everything(p: Params) -> Params {
    Params {
        merge: true,
        foam: true,
        interpolate_velocity: true,
        purity: Purity::Clean,
        radius_distribution: RadiusDistribution::log_normal_spanning(p.radius_min, p.radius_max),
        seed: 11,
        ..p
    }
}

#[test]
fn the_rules_of_0_1_keep_their_bits_on_real_frames() {
    let frames = fixture_frames();
    let got = [
        hash_run(sph_a_params(), &frames, 9, 0.04),
        hash_run(paper(sph_a_params()), &frames, 9, 0.04),
        hash_run(everything(sph_a_params()), &frames, 9, 0.04),
    ];
    assert_eq!(
        got,
        [0x1036ee38139113f, 0x43078fda08d4fd37, 0xe9ebb348da6c1f97],
        "{got:#x?}"
    );
}

#[test]
fn the_rules_of_0_1_keep_their_bits_on_generated_scenes() {
    // A splash falling into a shallow pool, moved a little each frame.
    let base = splash_of(SEED_1, 20_000, 0.02);
    let frames: Vec<Water> = (0..4)
        .map(|k| Water {
            positions: base
                .positions
                .iter()
                .map(|p| *p + Vec3::new(0.0, -0.004 * k as f32, 0.0))
                .collect(),
            velocities: base.velocities.clone(),
        })
        .collect();
    let p = Params {
        bounds: Aabb::of_finite(base.positions.iter().copied()),
        ..Params::from_spacing(0.02).unwrap()
    };
    let p_cyl = p.clone();
    let two_d = Params {
        bounds: p.bounds,
        ..Params::from_spacing(0.02)
            .unwrap()
            .for_dimension(Dimension::Two)
    };
    let got = [
        hash_run(p.clone(), &frames, 8, 1.0 / 24.0),
        hash_run(paper(p.clone()), &frames, 8, 1.0 / 24.0),
        hash_run(everything(p.clone()), &frames, 8, 1.0 / 24.0),
        hash_run(two_d, &frames, 8, 1.0 / 48.0),
        hash_run(
            Params {
                shape: Shape::Cylinder,
                ..p_cyl
            },
            &frames,
            8,
            1.0 / 24.0,
        ),
    ];
    assert_eq!(
        got,
        [
            0x4e0e4d74f91e836,
            0x9abd097b5fe1f829,
            0x31e5d56768824c42,
            0x90e21dac8be389f,
            0x4664763b5fb1d050,
        ],
        "{got:#x?}"
    );
}
