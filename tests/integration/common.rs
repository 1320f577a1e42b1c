//! Strategies and checks shared by the topic modules.

use aerate_core::{
    Aabb, BubbleSim, Dimension, Motion, Params, RadiusDistribution, Shape, UpAxis, Vec3, WaterFrame,
};
use aerate_tests::scenes::{Water, random_cloud};
use proptest::prelude::*;

/// A random scenario: parameters and a few frames of water.
#[derive(Clone, Debug)]
pub struct Case {
    pub params: Params,
    pub frames: Vec<Water>,
    pub dt: f32,
}

/// Random parameters and water clouds, in 2D and 3D, y-up and z-up, with and
/// without a container.
pub fn case() -> impl Strategy<Value = Case> {
    (
        any::<u64>(),
        any::<bool>(),
        any::<bool>(),
        0u8..3,
        3u32..9,
        0.3f32..0.95,
        1usize..5,
        prop::sample::select(vec![0.1f32, 0.25, 0.05]),
        prop::sample::select(vec![1.0f32 / 24.0, 1.0 / 60.0, 0.2]),
    )
        .prop_map(|(seed, two_d, z_up, bounds, n, fill, frames, cell, dt)| {
            let dim = if two_d {
                Dimension::Two
            } else {
                Dimension::Three
            };
            let mut params = Params {
                cell_size: cell,
                up: if z_up { UpAxis::Z } else { UpAxis::Y },
                radius_min: 0.1 * cell,
                radius_max: 0.5 * cell,
                burst_rate: 20.0,
                seed,
                ..Params::default()
            }
            .for_dimension(dim);
            // Both wall rules: the default and the paper's.
            params.walls_are_water = seed % 3 != 0;
            params.burst_in_surface_water = seed % 5 != 0;
            // Both container shapes (a cylinder only matters in 3D with bounds).
            params.shape = if seed % 7 < 3 {
                Shape::Cylinder
            } else {
                Shape::Box
            };
            // Every model: merging, interpolation, both motions, both radius laws.
            params.merge = seed % 11 < 5;
            params.interpolate_velocity = seed % 13 < 6;
            params.foam = seed % 23 < 10;
            params.foam_lifetime = 0.05;
            if seed % 17 < 5 {
                params.motion = Motion::Paper;
            }
            if seed % 19 < 8 {
                params.radius_distribution = RadiusDistribution::LogNormal {
                    median: 0.25 * cell,
                    sigma: 0.5,
                };
            }
            let size = n as f32 * cell;
            params.bounds = match bounds {
                0 => None,
                1 => Some(Aabb::new(
                    Vec3::splat(-0.5 * cell),
                    Vec3::splat(size + 0.5 * cell),
                )),
                // A box that cuts the cloud: bubbles get pushed against its walls.
                _ => Some(Aabb::new(
                    Vec3::splat(1.3 * cell),
                    Vec3::splat(size - 1.7 * cell),
                )),
            };
            let frames = (0..frames)
                .map(|f| {
                    random_cloud(
                        seed.wrapping_add(f as u64 * 7919),
                        n,
                        cell,
                        fill,
                        1.5 * cell / dt,
                    )
                })
                .collect();
            Case { params, frames, dt }
        })
}

/// Runs a case, calling `check` after every step with the simulation, the
/// step's statistics and the frame's water.
pub fn run_case(case: &Case, mut check: impl FnMut(&BubbleSim, &aerate_core::StepStats, &Water)) {
    let mut sim = BubbleSim::new(case.params.clone()).expect("valid params");
    for w in &case.frames {
        let frame = WaterFrame::try_new(&w.positions, &w.velocities).unwrap();
        let stats = sim.step(&frame, case.dt).unwrap();
        check(&sim, &stats, w);
    }
}

/// One bubble as exact bits: id, position, velocity, radius, age.
pub type BubbleBits = (u64, [u32; 3], [u32; 3], u32, u32);

/// Every bubble as exact bits, sorted by id: for comparing runs whose store
/// orders may differ (the dense path sorts the store in space, the hash path
/// does not).
pub fn bits_by_id(sim: &BubbleSim) -> Vec<BubbleBits> {
    let mut b = bits(sim);
    b.sort_by_key(|x| x.0);
    b
}

/// Every bubble as exact bits, in store order, for bit-identity comparisons.
pub fn bits(sim: &BubbleSim) -> Vec<BubbleBits> {
    sim.bubbles()
        .iter()
        .map(|b| {
            (
                b.id,
                b.position.to_array().map(f32::to_bits),
                b.velocity.to_array().map(f32::to_bits),
                b.radius.to_bits(),
                b.age.to_bits(),
            )
        })
        .collect()
}
