use super::*;
use crate::bubbles::Bubble;
use crate::params::{Params, Purity};
use crate::rise::RiseTable;

/// Parting at the rise speeds of contaminated water (the `no_std` crate has
/// no lazy static: each test's table, 3 kB, lives to the process's end).
pub(super) fn parting() -> Parting<'static> {
    Parting::Physical(alloc::boxed::Box::leak(alloc::boxed::Box::new(
        RiseTable::new(Purity::Contaminated),
    )))
}

/// Bubbles at random in the middle of the unit box (the voxels' tests
/// use them too).
pub(super) fn cloud(n: u64, seed: u64) -> Vec<Bubble> {
    let mut next = crate::math::test_units(seed);
    (0..n)
        .map(|id| Bubble {
            position: Vec3::new(next(), next(), next()) * 0.6 + 0.2,
            velocity: Vec3::ZERO,
            radius: 0.01 + 0.03 * next(),
            age: 0.0,
            id: id * 7 + 3,
            foam: false,
        })
        .collect()
}

/// A broad spread of sizes, as at physical sizes: radii of 4 to 8 mm and
/// one in 80 of 3 cm, packed in the middle of the unit box (about a
/// fifth of its volume filled).
pub(super) fn broad_cloud(n: u64, seed: u64) -> Vec<Bubble> {
    let mut next = crate::math::test_units(seed ^ 0x5eed);
    cloud(n, seed)
        .into_iter()
        .map(|b| Bubble {
            position: (b.position - 0.5) * 0.25 + 0.5,
            radius: if b.id % 80 == 3 {
                0.03
            } else {
                0.004 + 0.004 * next()
            },
            ..b
        })
        .collect()
}

/// Every overlapping pair, by brute force: (worst overlap of the smaller
/// radius, pairs overlapping by more than `MAX_OVERLAP`).
fn overlaps(bs: &[Bubble]) -> (f32, usize) {
    let mut worst = 0.0f32;
    let mut over = 0;
    for (i, a) in bs.iter().enumerate() {
        for b in &bs[i + 1..] {
            let o =
                (a.radius + b.radius - a.position.distance(b.position)) / a.radius.min(b.radius);
            worst = worst.max(o);
            over += usize::from(o > MAX_OVERLAP + 1e-4);
        }
    }
    (worst, over)
}

fn run(bs: &[Bubble], rounds: usize) -> Vec<Bubble> {
    run_in(bs, rounds, 0.1)
}

fn run_in(bs: &[Bubble], rounds: usize, cell_size: f32) -> Vec<Bubble> {
    let p = Params {
        cell_size,
        bounds: Some(crate::Aabb::new(Vec3::ZERO, Vec3::ONE)),
        ..Params::default()
    };
    let container = p.container();
    let mut store: Bubbles = bs.iter().copied().collect();
    let mut s = SeparateScratch::default();
    for _ in 0..rounds {
        separate(
            &mut store,
            &Separation {
                mapping: &CellMapping::new(&p),
                contact: container.as_ref(),
                flat: None,
                up: 1,
                dt: 1.0,
                parting: parting(),
                radius_max: 0.0,
                fresh: 0,
            },
            &mut s,
            &mut Vec::new(),
        );
        // The step after: each bubble moves by its velocity over 1 s.
        store = store
            .iter()
            .map(|b| Bubble {
                position: b.position + b.velocity,
                velocity: Vec3::ZERO,
                ..b
            })
            .collect();
    }
    let mut out: Vec<Bubble> = store.iter().collect();
    out.sort_by_key(|b| b.id);
    out
}

/// Every field of every bubble, in store order, as bits.
fn bits(store: &Bubbles) -> Vec<[u64; 9]> {
    store
        .iter()
        .map(|b| {
            let [px, py, pz] = b.position.to_array().map(|c| u64::from(c.to_bits()));
            let [vx, vy, vz] = b.velocity.to_array().map(|c| u64::from(c.to_bits()));
            let (r, a) = (u64::from(b.radius.to_bits()), u64::from(b.age.to_bits()));
            [px, py, pz, vx, vy, vz, r, a, b.id ^ u64::from(b.foam) << 63]
        })
        .collect()
}

#[test]
fn the_quick_paths_push_as_the_plain_ones_bit_for_bit() {
    // The full sweep by voxels with next positions held, and the rounds
    // that pass over pairs no push has moved, against every pair through
    // `Push::pair`: the same velocities, store order and rounds, step
    // after step. Sparse voxels (of one bubble or a few), crowded
    // ones, voxels made coarse for large bubbles and fine for small ones
    // (a broad spread of sizes, whose few large ones meet bubbles voxels
    // away), 2D, no container.
    let cases = [
        (400, 0.1, true, None),
        (600, 0.2, true, None),
        (800, 0.5, true, None),
        (800, 0.5, true, None),
        (300, 0.012, true, None),
        (500, 0.1, false, None),
        (400, 0.1, true, Some(2)),
    ];
    let mut later_rounds = 0;
    for (seed, &(n, cell_size, walls, flat)) in cases.iter().enumerate() {
        let p = Params {
            cell_size,
            bounds: Some(crate::Aabb::new(Vec3::ZERO, Vec3::ONE)),
            ..Params::default()
        };
        let container = if walls { p.container() } else { None };
        let mapping = CellMapping::new(&p);
        let mut next = crate::math::test_units(seed as u64 + 50);
        // The fourth case: a broad spread of sizes.
        let mut bs = if seed == 3 {
            broad_cloud(n, 9)
        } else {
            cloud(n, seed as u64 + 1)
        };
        for b in &mut bs {
            b.velocity = Vec3::new(next(), next(), next()) - 0.5;
            if let Some(axis) = flat {
                b.position[axis] = 0.5;
                b.velocity[axis] = 0.0;
            }
        }
        let mut store: Bubbles = bs.iter().copied().collect();
        let (mut s1, mut s2) = (SeparateScratch::default(), SeparateScratch::default());
        let (mut d1, mut d2) = (Vec::new(), Vec::new());
        for step in 0..6 {
            let mut plain = store.clone();
            let dt = 0.04;
            let sep = Separation {
                mapping: &mapping,
                contact: container.as_ref(),
                flat,
                up: 1,
                dt,
                parting: parting(),
                radius_max: 0.0,
                fresh: 0,
            };
            let quick = separate_in::<true>(&mut store, &sep, &mut s1, &mut d1);
            let slow = separate_in::<false>(&mut plain, &sep, &mut s2, &mut d2);
            assert_eq!(quick, slow, "case {seed}, step {step}: rounds");
            assert!(bits(&store) == bits(&plain), "case {seed}, step {step}");
            later_rounds += quick.saturating_sub(3);
            store = store
                .iter()
                .map(|b| Bubble {
                    position: b.position + b.velocity * dt,
                    ..b
                })
                .collect();
        }
    }
    // Rounds over the near list after the first (where pairs are passed
    // over) ran.
    assert!(later_rounds > 20, "{later_rounds}");
}

#[test]
fn bubbles_larger_than_half_a_voxel_are_pushed_apart_too() {
    // Radii up to 0.04 in voxels of 0.03, 0.05 and 0.012: two bubbles
    // can touch across a voxel, so the sort's voxels must be larger
    // than the water's.
    for (seed, cell) in [(1, 0.03), (2, 0.05), (3, 0.012), (4, 0.05)] {
        let bs = cloud(300, seed);
        assert!(bs.iter().any(|b| b.radius > cell / 2.0));
        let after = run_in(&bs, 4, cell);
        let (worst, over) = overlaps(&after);
        assert_eq!(over, 0, "seed {seed}, voxel {cell}: worst {worst}");
        let mut rev = bs.clone();
        rev.reverse();
        assert_eq!(run_in(&rev, 4, cell), after, "seed {seed}");
    }
}

#[test]
fn a_broad_spread_of_sizes_is_pushed_apart_too() {
    // Voxels fit the small bubbles; the large ones (3 cm among 4 to 8 mm)
    // meet bubbles several voxels away.
    for seed in 1..4 {
        let bs = broad_cloud(800, seed);
        let radii: Vec<f32> = bs.iter().map(|b| b.radius).collect();
        let mapping = CellMapping::new(&Params {
            cell_size: 0.5,
            ..Params::default()
        });
        let Scale::Fine(_, reach) = sort_scale(&radii, 0.0, &mapping) else {
            panic!("fine voxels");
        };
        assert!(reach > 1, "seed {seed}: large bubbles");
        let (before, _) = overlaps(&bs);
        assert!(before > 0.5, "seed {seed}: {before}");
        let after = run_in(&bs, 4, 0.5);
        let (worst, over) = overlaps(&after);
        assert_eq!(over, 0, "seed {seed}: worst {worst}");
        let mut rev = bs.clone();
        rev.reverse();
        assert_eq!(run_in(&rev, 4, 0.5), after, "seed {seed}");
    }
}

#[test]
fn one_step_leaves_a_broad_spread_of_sizes_apart() {
    // The sweeps after the first meet the pairs of the bubbles that moved
    // far, the large ones' beyond the neighbouring voxels too: one step
    // ends with no pair overlapping by more than MAX_OVERLAP.
    let mut stepped = 0;
    for seed in 1..13 {
        let mut bs = broad_cloud(500, seed);
        for b in &mut bs {
            // Looser than the packs above: a step resolves it.
            b.position = (b.position - 0.5) * 1.6 + 0.5;
        }
        let after = run_in(&bs, 1, 0.5);
        let (worst, over) = overlaps(&after);
        assert_eq!(over, 0, "seed {seed}: worst {worst}");
        stepped += usize::from(overlaps(&bs).1 > 20);
    }
    assert!(stepped > 6, "{stepped} clouds overlapped at first");
}

#[test]
fn pushing_apart_leaves_small_overlaps_and_ignores_store_order() {
    for seed in 1..6 {
        let bs = cloud(400, seed);
        let (before, _) = overlaps(&bs);
        assert!(before > 0.5, "seed {seed}: {before}");
        // A few steps' worth of rounds resolve a random pack.
        let after = run(&bs, 4);
        let (worst, over) = overlaps(&after);
        assert_eq!(over, 0, "seed {seed}: worst {worst}");
        for b in &after {
            assert!(b.position.cmpge(Vec3::splat(b.radius - 1e-6)).all());
            assert!(b.position.cmple(Vec3::splat(1.0 - b.radius + 1e-6)).all());
        }
        let mut rev = bs.clone();
        rev.reverse();
        assert_eq!(run(&rev, 4), after, "seed {seed}");
    }
}

#[test]
fn the_sort_voxels_fit_the_bubbles() {
    let mapping = CellMapping::new(&Params {
        cell_size: 0.08,
        ..Params::default()
    });
    // Spacing-scaled radii (up to half a voxel) keep the water's voxels.
    assert_eq!(sort_scale(&[0.01, 0.04], 0.04, &mapping), Scale::Water);
    assert_eq!(sort_scale(&[0.01], 0.04, &mapping), Scale::Water);
    // Larger ones coarsen them, up to 16 times.
    assert_eq!(sort_scale(&[0.05], 0.04, &mapping), Scale::Coarse(2));
    assert_eq!(sort_scale(&[10.0], 0.04, &mapping), Scale::Coarse(16));
    // Bubbles of one size at physical sizes: voxels as wide as they are,
    // and none large.
    let Scale::Fine(edge, reach) = sort_scale(&[3e-3; 100], 5e-3, &mapping) else {
        panic!("fine voxels");
    };
    assert!((6e-3..6e-3 * 1.2).contains(&edge), "{edge}");
    assert_eq!(reach, 0);
    // A broad spectrum: voxels fit all but one in 64, at least the
    // largest across over 4; the few large ones reach a few voxels.
    let mut radii = alloc::vec![2e-4f32; 1000];
    radii[..10].fill(5e-3);
    let Scale::Fine(edge, reach) = sort_scale(&radii, 5e-3, &mapping) else {
        panic!("fine voxels");
    };
    assert!((edge - 2.5e-3).abs() < 1e-9, "{edge}");
    assert_eq!(reach, 5);
    let (fine, wide) = Scale::Fine(edge, reach).of(&mapping);
    assert!((fine.cell_size() - edge).abs() < 1e-15);
    assert!(wide.is_large(5e-3) && !wide.is_large(1.25e-3) && f64::from(wide.large) <= 0.5 * edge);
    // A merge's rounding takes a bubble a hair over radius_max: the voxels
    // still fit the spectrum (the water's 2 cm voxels would hold hundreds
    // of sub-millimetre bubbles each).
    let demo = CellMapping::new(&Params {
        cell_size: 0.02,
        ..Params::default()
    });
    radii[0] = f32::from_bits(5e-3f32.to_bits() + 3);
    assert!(matches!(sort_scale(&radii, 5e-3, &demo), Scale::Fine(..)));
    // Tiny bubbles: a voxel at most 64 times smaller than the water's.
    let Scale::Fine(edge, _) = sort_scale(&[1e-6; 10], 1e-6, &mapping) else {
        panic!("fine voxels");
    };
    assert!((edge - 0.08 / 64.0).abs() < 1e-9, "{edge}");
}

#[test]
fn a_bubble_wholly_inside_another_joins_it_and_keeps_the_air() {
    // A 4 mm bubble inside a 2 cm one, and one apart: joined where the
    // summed volume fits `radius_max` (the outer keeps its id, age and
    // position), pushed apart where it does not.
    let p = Params {
        cell_size: 0.1,
        bounds: Some(crate::Aabb::new(Vec3::ZERO, Vec3::ONE)),
        ..Params::default()
    };
    let container = p.container();
    let big = Bubble {
        position: Vec3::splat(0.5),
        velocity: Vec3::ZERO,
        radius: 0.02,
        age: 1.0,
        id: 9,
        foam: false,
    };
    let small = Bubble {
        position: big.position + Vec3::new(0.01, 0.0, 0.0),
        radius: 0.004,
        age: 0.5,
        id: 4,
        ..big
    };
    let apart = Bubble {
        position: Vec3::splat(0.8),
        radius: 0.004,
        id: 5,
        ..big
    };
    let dt = 1.0 / 24.0;
    let volume = |r: f32| r * r * r;
    for radius_max in [0.05, 0.02] {
        let mut store: Bubbles = [big, small, apart].into_iter().collect();
        let mut s = SeparateScratch::default();
        separate(
            &mut store,
            &Separation {
                mapping: &CellMapping::new(&p),
                contact: container.as_ref(),
                flat: None,
                up: 1,
                dt,
                parting: parting(),
                radius_max,
                fresh: 0,
            },
            &mut s,
            &mut Vec::new(),
        );
        let out: Vec<Bubble> = store.iter().collect();
        let by = |id: u64| out.iter().find(|b| b.id == id).copied();
        let outer = by(9).unwrap();
        assert_eq!(by(5).map(|b| b.position), Some(apart.position));
        if radius_max == 0.05 {
            assert_eq!((out.len(), s.joined()), (2, 1));
            let air = volume(big.radius) + volume(small.radius);
            assert!(
                (volume(outer.radius) - air).abs() <= 1e-6 * air,
                "{outer:?}"
            );
            assert_eq!((outer.position, outer.age), (big.position, big.age));
        } else {
            assert_eq!((out.len(), s.joined()), (3, 0));
            let inner = by(4).unwrap();
            let next = |b: Bubble| b.position + b.velocity * dt;
            assert!(
                next(inner).distance(next(outer)) > 0.01,
                "{inner:?} {outer:?}"
            );
            assert_eq!(outer.radius, big.radius);
        }
    }
}
