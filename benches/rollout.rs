//! Simulator benchmarks: the Flip Box rollout (forward, forward + backward with dL/dS along 9
//! design directions) and the 600-step contact-free reach rollout.

use criterion::{Criterion, criterion_group, criterion_main};
use task2morph::sim::benchmarks::{flip_episode, forward, forward_backward, reach_episode};

fn rollouts(c: &mut Criterion) {
    let flip = flip_episode().expect("flip episode");
    let reach = reach_episode().expect("reach episode");
    let mut g = c.benchmark_group("rollout");
    g.sample_size(20);
    g.bench_function("flip_forward", |b| {
        b.iter(|| forward(&flip).expect("forward"))
    });
    g.bench_function("flip_forward_backward", |b| {
        b.iter(|| forward_backward(&flip).expect("backward"))
    });
    g.bench_function("reach_forward_backward", |b| {
        b.iter(|| forward_backward(&reach).expect("backward"))
    });
    g.finish();
}

criterion_group!(benches, rollouts);
criterion_main!(benches);
