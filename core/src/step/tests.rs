use super::*;
use crate::math::Vec3;
use crate::params::Aabb;

/// Water with an overhang, moving a little each frame, with a few bad
/// particles; `sparse` adds a copy 1 km away, so the key box is too
/// big for the dense index and the hash path runs.
fn frames(sparse: bool) -> Vec<(Vec<Vec3>, Vec<Vec3>)> {
    (0..4)
        .map(|f| {
            let mut p = Vec::new();
            let mut v = Vec::new();
            for copy in 0..1 + usize::from(sparse) {
                for i in 0..20 {
                    for k in 0..20 {
                        for j in (0..4).chain(12..20) {
                            let x = i as f32 * 0.05 + 0.003 * f as f32 + copy as f32 * 1000.0;
                            p.push(Vec3::new(x, j as f32 * 0.05, k as f32 * 0.05));
                            v.push(Vec3::new(0.1 * (i % 3) as f32, -0.2, 0.01 * k as f32));
                        }
                    }
                }
            }
            p[17] = Vec3::NAN;
            v[40] = Vec3::splat(f32::INFINITY);
            p[99] = Vec3::splat(1e30);
            (p, v)
        })
        .collect()
}

fn run(sparse: bool, split: Option<Split>) -> (Vec<StepStats>, Vec<[u32; 8]>) {
    let params = Params {
        bounds: Some(Aabb::new(Vec3::splat(-1.0), Vec3::splat(1100.0))),
        // The paper's emission: this scene emits at every frame under it.
        emission: crate::Emission::Paper,
        ..Params::from_spacing(0.05).unwrap()
    };
    let mut sim = BubbleSim::new(params).unwrap();
    let mut stats = Vec::new();
    for (p, v) in frames(sparse) {
        let w = WaterFrame::try_new(&p, &v).unwrap();
        stats.push(match split {
            None => sim.step(&w, 0.04).unwrap(),
            // The jobs run in reverse order: order must not matter.
            Some(s) => sim
                .step_in_parts(&w, 0.04, s, |jobs| {
                    jobs.iter_mut().rev().for_each(PartJob::run)
                })
                .unwrap(),
        });
        assert_eq!(sim.uses_dense_index(), !sparse, "the path under test");
    }
    let bits = sim
        .bubbles()
        .iter()
        .map(|b| {
            let [x, y, z] = b.position.to_array().map(f32::to_bits);
            let [a, c, d] = b.velocity.to_array().map(f32::to_bits);
            [x, y, z, a, c, d, b.radius.to_bits(), b.id as u32]
        })
        .collect();
    (stats, bits)
}

#[test]
fn a_step_in_parts_is_bit_identical_to_a_step() {
    for sparse in [false, true] {
        let whole = run(sparse, None);
        assert!(
            whole.0.iter().any(|s| s.emitted > 0),
            "the scene emits: {:?}",
            whole.0
        );
        for workers in [1, 2, 3, 5] {
            for chunk in [1, 7, 1000] {
                let split = Split {
                    workers,
                    dense_min_chunk: chunk,
                    hash_min_chunk: chunk,
                    bubble_min_chunk: chunk,
                };
                assert_eq!(run(sparse, Some(split)), whole, "{sparse} {split:?}");
            }
        }
    }
}

/// Trapped air (a job of its own on several workers) with a store restored
/// in random order, so that the first step's sort re-sorts: with no more
/// bubbles than water voxels the advance and the sort are one job beside
/// the air's, with more they are chunks and a sort after them; both give
/// the bits of a plain step, store order included (without pushing apart,
/// whose own sort would hide the sort stage's order).
#[test]
fn the_sort_beside_trapped_air_is_the_plain_steps_sort() {
    let run = |n: u64, split: Option<Split>| {
        let params = Params {
            bounds: Some(Aabb::new(Vec3::splat(-1.0), Vec3::splat(2.0))),
            // Pushing apart sorts the store again, by (voxel, id): without
            // it, the store's order at the end of a step is the sort stage's.
            separate: false,
            ..Params::from_spacing(0.05).unwrap()
        };
        assert_eq!(params.emission, crate::Emission::Trapped);
        let mut sim = BubbleSim::new(params).unwrap();
        let mut next = crate::math::test_units(31);
        let bubbles: Vec<crate::Bubble> = (0..n)
            .map(|id| crate::Bubble {
                position: Vec3::new(next(), next(), next()),
                velocity: Vec3::new(next() - 0.5, next(), next() - 0.5) * 0.1,
                radius: 0.01 + 0.02 * next(),
                age: 0.0,
                id,
                foam: false,
            })
            .collect();
        sim.restore(0, n, bubbles).unwrap();
        let mut out = Vec::new();
        for (p, v) in frames(false) {
            let w = WaterFrame::try_new(&p, &v).unwrap();
            let stats = match split {
                None => sim.step(&w, 0.04).unwrap(),
                Some(s) => sim
                    .step_in_parts(&w, 0.04, s, |jobs| {
                        jobs.iter_mut().rev().for_each(PartJob::run)
                    })
                    .unwrap(),
            };
            let order: Vec<u64> = sim.bubbles().ids().to_vec();
            let bits: Vec<[u32; 7]> = sim
                .bubbles()
                .iter()
                .map(|b| {
                    let [x, y, z] = b.position.to_array().map(f32::to_bits);
                    let [a, c, d] = b.velocity.to_array().map(f32::to_bits);
                    [x, y, z, a, c, d, b.radius.to_bits()]
                })
                .collect();
            out.push((stats, order, bits));
        }
        (out, sim.grid.water_cell_count())
    };
    for n in [300, 3000] {
        let (whole, water) = run(n, None);
        // The first step's store was out of row order, and sorted.
        let first = &whole[0].1;
        assert!(
            first.windows(2).any(|w| w[0] > w[1]),
            "not left in id order"
        );
        assert_eq!(
            n <= 500,
            (n as usize) <= water,
            "{n} bubbles, {water} voxels"
        );
        for workers in [2, 3] {
            let split = Split {
                workers,
                dense_min_chunk: 64,
                hash_min_chunk: 64,
                bubble_min_chunk: 16,
            };
            assert_eq!(run(n, Some(split)).0, whole, "{n} bubbles, {split:?}");
        }
    }
}
