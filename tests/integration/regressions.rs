//! Regression tests, named after what broke. The raw fuzz inputs are kept in
//! `fuzz/regressions/<target>/` and replayed by CI.

use aerate_core::{BubbleSim, Dimension, Params, UpAxis, Vec3, WaterFrame};
use aerate_tests::invariants::check_step;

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
