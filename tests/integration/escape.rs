//! Bubbles live in water (`Params::escape`): one with no water within its
//! radius plus half a voxel has escaped to the air and leaves, foam too,
//! even where the container's walls would keep it from being isolated.

use aerate_core::{Aabb, Bubble, BubbleSim, Params, Vec3, WaterFrame};

/// A pool in the far corner of a 1 m box (cell 0.1 m), and a bubble (or a
/// foam point) restored at `at`; returns whether it is still there after
/// one step.
fn survives(escape: bool, at: Vec3, foam: bool) -> bool {
    survives_with(escape, at, foam, 0.02)
}

/// [`survives`] for a bubble of radius `radius` (m).
fn survives_with(escape: bool, at: Vec3, foam: bool, radius: f32) -> bool {
    let params = Params {
        bounds: Some(Aabb::new(Vec3::ZERO, Vec3::ONE)),
        escape,
        foam: true,
        ..Params::from_spacing(0.05).unwrap()
    };
    let mut p = Vec::new();
    for i in 12..20 {
        for j in 0..8 {
            for k in 12..20 {
                p.push(Vec3::new(i as f32, j as f32, k as f32) * 0.05);
            }
        }
    }
    let v = vec![Vec3::ZERO; p.len()];
    let mut sim = BubbleSim::new(params).unwrap();
    let bubble = Bubble {
        position: at,
        velocity: Vec3::ZERO,
        radius,
        age: 0.5,
        id: 7,
        foam,
    };
    sim.restore(1, 8, [bubble]).unwrap();
    sim.step(&WaterFrame::try_new(&p, &v).unwrap(), 1.0 / 24.0)
        .unwrap();
    sim.bubbles().ids().contains(&7)
}

#[test]
fn a_bubble_in_the_air_by_the_walls_leaves() {
    // In the floor corner, 0.3 m from the pool: the floor and the two walls
    // fill 19 of its 27 voxels, so the paper's isolation rule keeps it.
    let corner = Vec3::splat(0.04);
    assert!(survives(false, corner, false), "the paper's rule keeps it");
    assert!(!survives(true, corner, false), "it escaped to the air");
    assert!(!survives(true, corner, true), "foam in the air leaves too");
}

#[test]
fn a_bubble_touching_the_water_stays() {
    // Beside the pool's face (x = 0.6 m): within half a voxel of its water.
    let beside = Vec3::new(0.57, 0.2, 0.75);
    assert!(survives(true, beside, false));
}

#[test]
fn big_bubbles_and_foam_escape_too() {
    // A radius of 0.06 m: its reach (radius + half a voxel) is more than a
    // voxel, so the block around it is not enough to tell.
    let corner = Vec3::new(0.05, 0.95, 0.05);
    for foam in [false, true] {
        assert!(
            !survives_with(true, corner, foam, 0.06),
            "foam {foam}: hovers in the corner"
        );
        assert!(
            survives_with(false, corner, foam, 0.06),
            "foam {foam}: the paper's rule keeps it"
        );
    }
    // Just over the pool (water within its reach), it stays.
    assert!(survives_with(
        true,
        Vec3::new(0.75, 0.45, 0.75),
        false,
        0.06
    ));
}
