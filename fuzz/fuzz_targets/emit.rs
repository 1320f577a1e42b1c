//! Emission: one cloud of water (stepped twice), arbitrary parameters.
#![no_main]

use aerate_fuzz::{Knobs, Particle, run};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|input: (Knobs, Vec<Particle>)| {
    let (knobs, particles) = input;
    run(&knobs, &[particles.clone(), particles], 1.0 / 24.0);
});
