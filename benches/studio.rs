//! Studio frame benchmarks: one frame of the full studio (13 bodies, ~57k triangles) in a
//! headless egui_kittest harness (software, no GPU), including egui's tessellation.
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use egui_kittest::Harness;
use task2morph::studio::StudioApp;

// one frame: run the app, then tessellate what it painted (what a renderer would get).
fn frame(h: &mut Harness<'_, StudioApp>) -> usize {
    h.step();
    let shapes = h.output().shapes.clone();
    let ppp = h.output().pixels_per_point;
    h.ctx.tessellate(shapes, ppp).len()
}

// time idle frames, frames after a new design (slider drag) and frames after an orbit.
fn bench_frame(c: &mut Criterion) {
    let Ok(app) = StudioApp::new() else {
        return;
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(|_cc| app);
    h.run();
    c.bench_function("studio/frame_idle", |b| b.iter(|| black_box(frame(&mut h))));
    let mut k = 0u32;
    c.bench_function("studio/frame_new_design", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let t = f64::from(k % 100) / 100.0;
            let p = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.8 + t];
            let _ = h.state_mut().set_design(p);
            black_box(frame(&mut h))
        })
    });
    c.bench_function("studio/frame_orbit", |b| {
        b.iter(|| {
            h.state_mut().viewport_mut().camera_mut().orbit(3.0, 0.0);
            black_box(frame(&mut h))
        })
    });
}

criterion_group!(benches, bench_frame);
criterion_main!(benches);
