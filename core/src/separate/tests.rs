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
    // ones, voxels made coarse for large bubbles, 2D, no container.
    let cases = [
        (400, 0.1, true, None),
        (600, 0.2, true, None),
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
        let mut bs = cloud(n, seed as u64 + 1);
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
