//! Task2Morph network benchmarks: one prediction (task features -> P, the 5-network ensemble's
//! mean) with each bundled model, the prediction with the ensemble's spread (what `design`, `eval
//! --predict` and the studio's sliders show), and a prediction followed by the predicted morphology's meshes, cages and S with dS/dP (what
//! the studio does on every task change).
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use task2morph::morph::{ComponentLibrary, finger_geometry, sim_params_with_jacobian};
use task2morph::net::bundled_model;
use task2morph::task::Scenario;

// fails loudly: a benchmark of a model that does not load would time nothing.
fn bench_net(c: &mut Criterion) {
    let lib = ComponentLibrary::default_library().expect("the component library loads");
    for s in Scenario::ALL {
        let net = bundled_model(s)
            .expect("every scenario bundles a model")
            .expect("the bundled model loads");
        let mut f = s.default_task();
        let mut k = 0u32;
        c.bench_function(&format!("net/predict_{}", s.name()), |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                f[0] = s.features()[0].range.0 + f64::from(k % 97) * 0.1;
                black_box(net.predict(black_box(&f)).expect("a prediction"))
            })
        });
        c.bench_function(&format!("net/predict_with_spread_{}", s.name()), |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                f[0] = s.features()[0].range.0 + f64::from(k % 97) * 0.1;
                black_box(net.predict_spread(black_box(&f)).expect("a prediction"))
            })
        });
        c.bench_function(
            &format!("net/predict_meshes_s_jacobian_{}", s.name()),
            |b| {
                b.iter(|| {
                    k = k.wrapping_add(1);
                    f[0] = s.features()[0].range.0 + f64::from(k % 97) * 0.1;
                    let p = net.predict(black_box(&f)).expect("a prediction");
                    let g = finger_geometry(&p, lib, &net.bounds).expect("meshes and cages");
                    let sp = sim_params_with_jacobian(&p, lib, &net.bounds).expect("S and dS/dP");
                    black_box((g, sp))
                })
            },
        );
    }
}

criterion_group!(benches, bench_net);
criterion_main!(benches);
