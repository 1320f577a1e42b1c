//! Regression tests, named after what broke. The raw fuzz inputs are kept in
//! `fuzz/regressions/<target>/` and replayed by CI.

use aerate_core::{Aabb, BubbleSim, Dimension, Params, Shape, UpAxis, Vec3, WaterFrame};
use aerate_tests::invariants::check_step;
use aerate_tests::scenes::closing_cavity_of;

/// fuzz/regressions/emit/crash-ba48...: in 2D z-up with a cell of 1.16 m, a
/// particle at z = -5.4e8 m made the voxel below it an emission site, but an
/// f32 cannot hold that voxel's centre: the bubble landed in another voxel,
/// one with no water above.
#[test]
fn fuzz_emit_far_voxel_centre_rounded_into_another_voxel() {
    let params = Params {
        cell_size: 1.159_375,
        up: UpAxis::Z,
        emission: aerate_core::Emission::Paper,
        ..Params::default().for_dimension(Dimension::Two)
    };
    let mut params = params;
    params.emit_water_above_min = 1;
    params.isolated_dry_min = 9;
    let p = [
        Vec3::new(20.58, 0.0, 12.75),
        Vec3::new(0.0, 0.0, -540_314_400.0),
    ];
    let v = [Vec3::ZERO; 2];
    let mut sim = BubbleSim::new(params).unwrap();
    for _ in 0..2 {
        let s = sim
            .step(&WaterFrame::try_new(&p, &v).unwrap(), 1.0 / 24.0)
            .unwrap();
        check_step(&sim, &s, &p, &v).unwrap();
    }
    // The near particle still makes bubbles: only the unresolvable site is skipped.
    assert!(!sim.bubbles().is_empty());
}

/// fuzz emit, second finding: a bubble radius of 2.4e38 m with buoyancy
/// 44 /s gave an infinite velocity. Such radii are now refused.
#[test]
fn fuzz_emit_huge_radius_overflowed_the_velocity() {
    let p = Params {
        radius_min: 1.9e38,
        radius_max: 2.4e38,
        buoyancy: 44.0,
        ..Params::default()
    };
    assert_eq!(BubbleSim::new(p).unwrap_err().field, "radius_max");
}

/// fuzz emit, CI 2026-12 (knobs in the test): trapped air in a voxel whose
/// corner a glass's wall cuts. The bubble's place in the voxel, pulled in
/// so its sphere clears the wall, left the voxel; the fallback then put
/// only its centre inside, on the wall, with the sphere 0.1 m into it. The
/// fallback is now the voxel's centre pulled in the same way.
#[test]
fn fuzz_emit_trapped_bubble_by_a_glass_wall_reached_into_it() {
    let cell = 4.034_375f32;
    let params = Params {
        cell_size: cell,
        up: UpAxis::Z,
        bounds: Some(Aabb::new(
            Vec3::new(9.077_344, -87.747_66, -67.575_78),
            Vec3::new(266.268_74, 166.417_97, 189.615_63),
        )),
        shape: Shape::Cylinder,
        radius_min: 0.0,
        radius_max: 0.158_210_8,
        particle_radius: 0.822_696_15,
        seed: u64::MAX,
        ..Params::default()
    };
    let mut sim = BubbleSim::new(params).unwrap();
    let mut emitted = 0;
    for k in 0..2 {
        // The fuzz lib's closing cavity, at half a voxel's spacing.
        let w = closing_cavity_of(0.5 * cell, k as f32 / 24.0);
        let frame = WaterFrame::try_new(&w.positions, &w.velocities).unwrap();
        let s = sim.step(&frame, 1.0 / 24.0).unwrap();
        emitted += s.emitted;
        check_step(&sim, &s, &w.positions, &w.velocities).unwrap();
    }
    assert!(emitted > 0, "the scene traps air");
}
