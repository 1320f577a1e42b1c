//! After warm-up, a step allocates nothing: a counting global allocator
//! (counting per thread, so parallel tests do not disturb each other).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use aerate_core::{Aabb, BubbleSim, Params, Vec3, WaterFrame};
use aerate_tests::scenes::splash_of;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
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
    let params = Params {
        bounds: Some(Aabb::new(Vec3::splat(-0.1), Vec3::new(1.6, 2.0, 1.6))),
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
