//! Shared inputs of aerate's benchmarks (the scene generators live in
//! `aerate-tests`, so tests and benches measure the same clouds).

use aerate_core::{Aabb, BubbleSim, Params, Vec3, WaterFrame};
use aerate_tests::scenes::Water;

/// Particle spacing of every generated bench scene (m).
pub const SPACING: f32 = 0.04;

/// A simulation on `water`, in a container around it, stepped `warm` times
/// so that its bubble population and buffers are warm.
#[must_use]
pub fn warmed(water: &Water, warm: usize) -> BubbleSim {
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for p in &water.positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let params = Params {
        bounds: Some(Aabb::new(lo - 0.1, hi + 0.1)),
        ..Params::from_spacing(SPACING).expect("valid spacing")
    };
    let mut sim = BubbleSim::new(params).expect("valid params");
    let frame = WaterFrame::try_new(&water.positions, &water.velocities).expect("same lengths");
    for _ in 0..warm {
        sim.step(&frame, 1.0 / 25.0).expect("valid dt");
    }
    sim
}
