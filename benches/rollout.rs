//! Rollout benchmarks.
fn main() {}
