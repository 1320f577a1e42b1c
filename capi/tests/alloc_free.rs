//! Through the C ABI too, a step allocates nothing after warm-up (a
//! counting global allocator, per thread).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use aerate_capi::*;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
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

#[test]
fn steps_through_the_c_abi_allocate_nothing_after_warm_up() {
    // A pool 30 x 10 x 30 particles with a pocket under its surface, on a
    // lattice of 2 cm, still.
    let mut water = Vec::new();
    for i in 0..30 {
        for j in 0..10 {
            for k in 0..30 {
                let p = [i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5].map(|x| x * 0.02);
                let d = [p[0] - 0.3, p[1] - 0.1, p[2] - 0.3];
                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 0.06 * 0.06 {
                    water.extend_from_slice(&p);
                }
            }
        }
    }
    let velocities = vec![0.0f32; water.len()];
    let n = water.len() / 3;
    unsafe {
        let params = aerate_params_new(0.02);
        let (lo, hi) = ([0.0f32; 3], [0.6f32, 0.4, 0.6]);
        assert_eq!(
            aerate_params_set_bounds(params, lo.as_ptr(), hi.as_ptr()),
            AerateStatus::Ok
        );
        let mut sim = std::ptr::null_mut();
        assert_eq!(aerate_sim_new(params, &mut sim), AerateStatus::Ok);
        aerate_params_free(params);
        // One step of the still water; its stats.
        let step = || {
            let mut st = AerateStepStats::default();
            assert_eq!(
                aerate_sim_step(
                    sim,
                    water.as_ptr(),
                    velocities.as_ptr(),
                    n,
                    1.0 / 24.0,
                    &mut st
                ),
                AerateStatus::Ok
            );
            st
        };
        let mut born = 0;
        for _ in 0..20 {
            born += step().emitted;
        }
        assert!(born > 10, "the pocket trapped air: {born}");
        let before = ALLOCATIONS.with(Cell::get);
        for _ in 0..10 {
            step();
            let count = aerate_sim_bubble_count(sim);
            assert!(!aerate_sim_positions(sim).is_null() || count == 0);
        }
        assert_eq!(
            ALLOCATIONS.with(Cell::get) - before,
            0,
            "allocations in 10 steps"
        );
        aerate_sim_free(sim);
    }
}
