//! Culling: several different frames of water in a row, so bubbles emitted
//! in one frame meet other water in the next; arbitrary parameters and steps.
#![no_main]

use aerate_fuzz::{Knobs, Particle, run};
use libfuzzer_sys::fuzz_target;

const DTS: [f32; 5] = [0.0, 1.0 / 96.0, 1.0 / 24.0, 0.5, 1e6];

fuzz_target!(|input: (Knobs, u8, Vec<Vec<Particle>>)| {
    let (knobs, dt, frames) = input;
    let frames = &frames[..frames.len().min(8)];
    run(&knobs, frames, DTS[usize::from(dt) % DTS.len()]);
});
