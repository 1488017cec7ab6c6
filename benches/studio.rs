//! Studio frame benchmarks: one frame of the full studio (Flip Box: 13 bodies, ~57k triangles,
//! the box, the ground grid) in a headless egui_kittest harness (software, no GPU), including
//! egui's tessellation; a task change (new task, prediction, deformation, scene) to its frame;
//! frames while a fine-tune streams to an .rrd file (median and slowest printed); frames of the
//! mapping view while its ground truth (co-design optima) runs on its worker (median and slowest
//! printed); and the time from pressing Fine-tune to the first frame that shows an improvement.
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use egui_kittest::Harness;
use task2morph::studio::StudioApp;
use task2morph::studio::StudioQueries;
use task2morph::studio::app::RightView;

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
    // a task slider moves: new task, prediction, deformed meshes, posed scene and the frame.
    let mut j = 0u32;
    c.bench_function("studio/task_change_to_frame", |b| {
        b.iter(|| {
            j = j.wrapping_add(1);
            let x = -20.0 + f64::from(j % 40);
            let _ = h.state_mut().set_features(&[x, 0.0, 5.0, 5.0, 5.0]);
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

// frames while a Flip Box fine-tune runs on the worker and streams to an .rrd file (restarted
// when it ends); prints the median and the slowest frame, the budget's two numbers.
fn bench_frame_during_fine_tune(c: &mut Criterion) {
    let Ok(app) = StudioApp::new() else {
        return;
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(|_cc| app);
    h.run();
    let rrd = std::env::temp_dir().join(format!("task2morph_bench_{}.rrd", std::process::id()));
    {
        let s = h.state_mut().settings_mut();
        s.max_iter = 1000;
        s.stream = true;
        s.rrd_path = rrd.display().to_string();
    }
    let mut times = Vec::new();
    c.bench_function("studio/frame_during_fine_tune", |b| {
        b.iter_custom(|n| {
            let mut total = std::time::Duration::ZERO;
            for _ in 0..n {
                if !h.state().progress().is_running() {
                    h.state_mut().start_fine_tune();
                }
                let t0 = std::time::Instant::now();
                black_box(frame(&mut h));
                let dt = t0.elapsed();
                times.push(dt);
                total += dt;
            }
            total
        })
    });
    h.state_mut().cancel_fine_tune();
    report(
        "studio/frame_during_fine_tune (streaming to .rrd)",
        &mut times,
    );
    std::fs::remove_file(&rrd).ok();
}

// frames of the mapping view (Flip Box along the box hinge x) while its ground truth runs on
// the worker, 100 L-BFGS-B iterations per co-design (a new held task when a sweep completes);
// prints the median and the slowest frame.
fn bench_frame_during_mapping_truth(c: &mut Criterion) {
    let Ok(app) = StudioApp::new() else {
        return;
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(|_cc| app);
    h.state_mut().set_right_view(RightView::Mapping);
    h.state_mut().mapping_truth_mut().delay = 0.0;
    for _ in 0..3 {
        frame(&mut h);
    }
    let mut times = Vec::new();
    let mut k = 0u32;
    let mut points = 0;
    c.bench_function("studio/frame_during_mapping_truth", |b| {
        b.iter_custom(|n| {
            let mut total = std::time::Duration::ZERO;
            for _ in 0..n {
                if !h.state().mapping_truth().is_running() {
                    k = k.wrapping_add(1);
                    let height = 2.0 + f64::from(k % 70) / 10.0;
                    let _ = h.state_mut().set_features(&[15.0, 0.0, 5.0, 5.0, height]);
                }
                let t0 = std::time::Instant::now();
                black_box(frame(&mut h));
                let dt = t0.elapsed();
                times.push(dt);
                total += dt;
            }
            points = h.state().mapping_truth_entry().map_or(0, |e| e.count());
            total
        })
    });
    h.state_mut().set_right_view(RightView::Plots);
    frame(&mut h);
    eprintln!(
        "studio/frame_during_mapping_truth: {} truth runs started, {points} points of the last \
         sweep in",
        h.state().mapping_truth().runs_started
    );
    report("studio/frame_during_mapping_truth", &mut times);
}

// prints the count, median and slowest of `times`.
fn report(name: &str, times: &mut [std::time::Duration]) {
    times.sort();
    if let Some(max) = times.last() {
        eprintln!(
            "{name}: {} samples, median {:.2} ms, slowest {:.2} ms",
            times.len(),
            times[times.len() / 2].as_secs_f64() * 1e3,
            max.as_secs_f64() * 1e3
        );
    }
}

// from pressing Fine-tune (Flip Box, from the predicted design) to the first frame that shows an
// improvement: a best episode below the first episode's loss, the finger morphed to it.
fn bench_first_improvement(c: &mut Criterion) {
    let Ok(app) = StudioApp::new() else {
        return;
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(|_cc| app);
    h.run();
    let mut times = Vec::new();
    let mut group = c.benchmark_group("studio");
    group.sample_size(10);
    group.bench_function("fine_tune_first_improvement", |b| {
        b.iter_custom(|n| {
            let mut total = std::time::Duration::ZERO;
            for _ in 0..n {
                h.state_mut().reset_design();
                frame(&mut h);
                let t0 = std::time::Instant::now();
                h.state_mut().start_fine_tune();
                loop {
                    frame(&mut h);
                    let app = h.state();
                    let pr = app.progress();
                    let improved = match (pr.initial_loss(), pr.best) {
                        (Some(first), Some((best, p))) => best < first && app.design() == &p,
                        _ => false,
                    };
                    if improved || !pr.is_running() || t0.elapsed().as_secs() > 30 {
                        break;
                    }
                }
                let dt = t0.elapsed();
                times.push(dt);
                total += dt;
                h.state_mut().cancel_fine_tune();
                while h.state().progress().is_running() {
                    frame(&mut h);
                }
            }
            total
        })
    });
    group.finish();
    report("studio/fine_tune_first_improvement", &mut times);
}

criterion_group!(
    benches,
    bench_frame,
    bench_frame_during_fine_tune,
    bench_frame_during_mapping_truth,
    bench_first_improvement
);
criterion_main!(benches);
