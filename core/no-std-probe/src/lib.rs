//! A `#![no_std]` user of aerate-core (see Cargo.toml for why it exists).
#![no_std]

extern crate alloc;

use aerate_core::{BubbleSim, Params, Vec3, WaterFrame};

/// Steps a tiny scene; exported so the code is not optimised away.
#[unsafe(no_mangle)]
pub extern "C" fn aerate_probe_step() -> u64 {
    let p = [Vec3::ZERO, Vec3::new(0.0, 0.3, 0.0)];
    let v = [Vec3::ZERO; 2];
    let Ok(mut sim) = BubbleSim::new(Params::default()) else {
        return 0;
    };
    let Ok(frame) = WaterFrame::try_new(&p, &v) else {
        return 0;
    };
    sim.step(&frame, 0.04).map(|s| s.alive).unwrap_or(0)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}

/// A bump allocator over a static arena: enough for the probe, never frees.
struct Bump;

const ARENA: usize = 1 << 20;
struct Arena(core::cell::UnsafeCell<[u8; ARENA]>);
// SAFETY: the arena is only handed out in disjoint pieces (atomic bump).
unsafe impl Sync for Arena {}
static MEMORY: Arena = Arena(core::cell::UnsafeCell::new([0; ARENA]));
static NEXT: core::sync::atomic::AtomicUsize = core::sync::atomic::AtomicUsize::new(0);

// SAFETY: returns disjoint, aligned pieces of the arena, or null when full.
unsafe impl core::alloc::GlobalAlloc for Bump {
    unsafe fn alloc(&self, layout: core::alloc::Layout) -> *mut u8 {
        use core::sync::atomic::Ordering;
        let base = MEMORY.0.get() as usize;
        let mut cur = NEXT.load(Ordering::Relaxed);
        loop {
            let start = (base + cur).next_multiple_of(layout.align()) - base;
            let end = start + layout.size();
            if end > ARENA {
                return core::ptr::null_mut();
            }
            match NEXT.compare_exchange(cur, end, Ordering::Relaxed, Ordering::Relaxed) {
                Ok(_) => return (base + start) as *mut u8,
                Err(now) => cur = now,
            }
        }
    }
    unsafe fn dealloc(&self, _: *mut u8, _: core::alloc::Layout) {}
}

#[global_allocator]
static ALLOCATOR: Bump = Bump;
