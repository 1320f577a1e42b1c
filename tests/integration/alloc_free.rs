//! After warm-up, a step allocates nothing: a counting global allocator
//! (counting per thread, so parallel tests do not disturb each other).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use aerate_core::{Aabb, BubbleSim, Params, Vec3, WaterFrame};
use aerate_tests::scenes::splash_of;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    /// Bytes live on this thread, and the most that were.
    static LIVE: Cell<i64> = const { Cell::new(0) };
    static PEAK: Cell<i64> = const { Cell::new(0) };
}

fn grow(bytes: i64) {
    LIVE.with(|l| {
        l.set(l.get() + bytes);
        PEAK.with(|p| p.set(p.get().max(l.get())));
    });
}

// SAFETY: forwards to the system allocator; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        grow(layout.size() as i64);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        grow(-(layout.size() as i64));
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        grow(new_size as i64 - layout.size() as i64);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn steps_after_warm_up_do_not_allocate() {
    let frames: Vec<_> = (0..4)
        .map(|i| splash_of(aerate_tests::seeds::SEED_1 + i, 20_000, 0.04))
        .collect();
    // The paper's emission (it emits in every frame of this splash); the
    // trapped-air path has its own test below.
    let params = Params {
        bounds: Some(Aabb::new(Vec3::splat(-0.1), Vec3::new(1.6, 2.0, 1.6))),
        emission: aerate_core::Emission::Paper,
        ..Params::from_spacing(0.04).unwrap()
    };
    let mut sim = BubbleSim::new(params).unwrap();
    let step = |sim: &mut BubbleSim, i: usize| {
        let w = &frames[i % frames.len()];
        sim.step(
            &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
            0.04,
        )
        .unwrap()
    };
    // Warm-up: one pass over 60 frames. Then the same pass again from
    // frame 0: it needs exactly the memory the first one grew.
    let mut first = Vec::new();
    for i in 0..60 {
        first.push(step(&mut sim, i));
    }
    sim.reset();
    let mut second = Vec::with_capacity(60);
    let before = allocations();
    for i in 0..60 {
        second.push(step(&mut sim, i));
    }
    let during = allocations() - before;
    assert_eq!(first, second, "a reset rerun must repeat the first pass");
    assert!(
        second.iter().map(|s| s.emitted).sum::<u64>() > 1000,
        "the scene must keep emitting"
    );
    assert!(
        second.iter().map(|s| s.burst).sum::<u64>() > 100,
        "and bursting"
    );
    assert_eq!(during, 0, "{during} allocations in 60 warm steps");
}

#[test]
fn memory_stays_within_64_bytes_a_bubble_and_48_a_particle() {
    // The memory budget: at most 64 B per bubble and 48 B of transient
    // memory per water particle. Measured as the engine's peak heap over a
    // step, on this thread, beyond what the caller's water takes.
    use aerate_core::Bubble;
    let water = aerate_tests::scenes::pool_of(aerate_tests::seeds::SEED_1, 200_000, 0.04);
    let params = Params {
        bounds: Some(Aabb::new(Vec3::splat(-1.0), Vec3::splat(5.0))),
        ..Params::from_spacing(0.04).unwrap()
    };
    let frame = WaterFrame::try_new(&water.positions, &water.velocities).unwrap();
    // The engine per bubble: a simulation holding 50k bubbles in the water
    // (the store, and the scratch of the spatial sort), after a step,
    // beyond the same simulation without them.
    let mut rng = aerate_tests::scenes::SplitMix::new(7);
    let inside = |rng: &mut aerate_tests::scenes::SplitMix| {
        Vec3::new(
            rng.range(0.2, 3.4),
            rng.range(0.2, 1.4),
            rng.range(0.2, 1.6),
        )
    };
    let bubbles: Vec<Bubble> = (0..50_000u64)
        .map(|i| Bubble {
            position: inside(&mut rng),
            velocity: Vec3::ZERO,
            radius: 0.01,
            age: 0.0,
            id: i,
            foam: false,
        })
        .collect();
    let before = LIVE.with(Cell::get);
    let mut empty = BubbleSim::new(params.clone()).unwrap();
    empty.step(&frame, 0.04).unwrap();
    let without = LIVE.with(Cell::get) - before;
    drop(empty);
    let before = LIVE.with(Cell::get);
    let mut full = BubbleSim::new(params.clone()).unwrap();
    full.restore(0, 50_000, bubbles.iter().copied()).unwrap();
    full.step(&frame, 0.04).unwrap();
    let with = LIVE.with(Cell::get) - before;
    assert!(
        full.bubbles().len() > 45_000,
        "the bubbles stay in the water"
    );
    assert!(full.uses_dense_index(), "the sort runs on the dense path");
    drop(full);
    let per_bubble = (with - without) as f64 / 50_000.0;
    assert!(per_bubble <= 64.0, "{per_bubble} B per bubble");
    // Guard against a vacuous measurement: a bubble's fields are 41 B.
    assert!(per_bubble >= 41.0, "{per_bubble} B per bubble");
    // The engine over one step on 200k particles.
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let mut sim = BubbleSim::new(params).unwrap();
    sim.step(&frame, 0.04).unwrap();
    let peak = PEAK.with(Cell::get) - base;
    let per_particle = peak as f64 / water.len() as f64;
    assert!(
        per_particle <= 48.0,
        "{per_particle} B per water particle (peak {peak} B)"
    );
    // Guard against a vacuous measurement: the engine did allocate.
    assert!(per_particle > 4.0, "{per_particle}");
    eprintln!("memory: {per_bubble:.1} B per bubble, {per_particle:.1} B per water particle");
}
