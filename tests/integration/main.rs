//! aerate's integration tests: one binary, a module per topic.

mod alloc_free;
mod bad_input;
mod common;
mod determinism;
mod far_origin;
mod oracle;
mod properties;
mod regressions;
mod store;
