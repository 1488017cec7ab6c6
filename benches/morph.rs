//! Morphology benchmarks.
fn main() {}
