//! Support for aerate's tests and benchmarks: seeded scene generators and the
//! dense-array reference implementation of the method (the `*_naive` oracle).

pub mod bgeo_reference;
pub mod invariants;
pub mod naive;
pub mod scenes;

/// Named seeds, so a failing case can be named and rerun.
pub mod seeds {
    /// The first seed of the suite.
    pub const SEED_1: u64 = 0x5eed_0001;
    /// A second, unrelated seed.
    pub const SEED_2: u64 = 0x5eed_0002;
}

/// The README's Rust examples, compiled and run as doctests.
#[doc = include_str!("../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
