//! aerate's integration tests: one binary, a module per topic.

mod alloc_free;
mod bad_input;
mod common;
mod contact;
mod crowd;
mod determinism;
mod entrain;
mod escape;
mod far_origin;
mod interop;
mod io_bad_input;
mod io_roundtrip;
mod legacy_bits;
mod motion;
mod oracle;
mod parallel;
mod properties;
mod real_data;
mod regressions;
mod store;
mod surface;
mod trapped;
