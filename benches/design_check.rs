//! The design check per design change (docs/scenarios.md §3.5): the parry3d shapes of the 13
//! deformed links and the objects, then the intersection tests at rest, on each scenario's
//! default task, cycling through designs whose meshes and models are already built (the studio
//! has them when the design changes). The bar is 2 ms per design change.
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use task2morph::morph::{ComponentLibrary, finger_geometry};
use task2morph::task::check_design;
use task2morph::task::{Scenario, Task};

/// Designs cycled through (P0 .. P8 scaled inside the default bounds).
const DESIGNS: usize = 8;

// time the check of a new design on every scenario.
fn bench_design_check(c: &mut Criterion) {
    let lib = ComponentLibrary::default_library().expect("the finger library loads");
    for s in Scenario::ALL {
        let task = Task::new(s, &s.default_task()).expect("the default task builds");
        let designs: Vec<_> = (0..DESIGNS)
            .map(|k| {
                let t = k as f64 / DESIGNS as f64;
                let p = [
                    0.6 + t,
                    1.4 - 0.5 * t,
                    1.0,
                    0.8 + 0.6 * t,
                    1.2,
                    0.9,
                    0.6 + 1.2 * t,
                    1.5 - 0.8 * t,
                    1.0 + t,
                ];
                let model = (task.model)
                    .with_params(task.sim_params(&p).expect("S of the design"))
                    .expect("the model of the design");
                let geometry = finger_geometry(&p, lib, &task.bounds).expect("the meshes");
                (model, geometry)
            })
            .collect();
        let mut k = 0usize;
        let name = format!("design_check/{}", s.name().replace('-', "_"));
        c.bench_function(&name, |b| {
            b.iter(|| {
                k = (k + 1) % DESIGNS;
                let (model, geometry) = &designs[k];
                let w = check_design(black_box(model), black_box(geometry))
                    .expect("the design check runs");
                black_box(w.len())
            })
        });
    }
}

criterion_group!(benches, bench_design_check);
criterion_main!(benches);
