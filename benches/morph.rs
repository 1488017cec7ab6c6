//! Morphology benchmarks: a new design P → all 13 deformed meshes + S + dS/dP.
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use task2morph::morph::{
    ComponentLibrary, DesignBounds, finger_geometry, finger_sim_params, sim_params_with_jacobian,
};

// time the full design update and its parts.
fn bench_design(c: &mut Criterion) {
    let Ok(lib) = ComponentLibrary::default_library() else {
        return;
    };
    let bounds = DesignBounds::default();
    let mut k = 0u32;
    let mut next_p = || {
        k = k.wrapping_add(1);
        let t = f64::from(k % 100) / 100.0;
        [
            0.5 + 2.0 * t,
            1.0,
            1.2 - 0.5 * t,
            0.9,
            1.1,
            0.8 + t,
            1.5,
            2.0 - t,
            1.3,
        ]
    };
    c.bench_function("morph/new_p_meshes_s_jacobian", |b| {
        b.iter(|| {
            let p = next_p();
            let g = finger_geometry(black_box(&p), lib, &bounds);
            let s = sim_params_with_jacobian(black_box(&p), lib, &bounds);
            black_box((g.is_ok(), s.is_ok()))
        })
    });
    let p = [1.2, 0.9, 1.1, 0.8, 1.3, 1.0, 1.5, 2.0, 1.3];
    if let Ok(mut g) = finger_geometry(&p, lib, &bounds) {
        c.bench_function("morph/new_p_in_place_meshes_s_jacobian", |b| {
            b.iter(|| {
                let p = next_p();
                let u = g.update(black_box(&p), lib, &bounds);
                let s = sim_params_with_jacobian(black_box(&p), lib, &bounds);
                black_box((u.is_ok(), s.is_ok()))
            })
        });
    }
    c.bench_function("morph/deformed_meshes", |b| {
        b.iter(|| black_box(finger_geometry(black_box(&p), lib, &bounds).is_ok()))
    });
    c.bench_function("morph/sim_params_f64", |b| {
        b.iter(|| black_box(finger_sim_params(black_box(&p), lib, &bounds).is_ok()))
    });
    c.bench_function("morph/sim_params_with_jacobian", |b| {
        b.iter(|| black_box(sim_params_with_jacobian(black_box(&p), lib, &bounds).is_ok()))
    });
}

criterion_group!(benches, bench_design);
criterion_main!(benches);
