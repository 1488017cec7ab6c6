//! `task2morph bench`: per-episode timings of the three scenarios and one flip co-design run.

use std::time::Instant;

use clap::Args;
use serde_json::json;

use crate::task::{
    CodesignOptions, ControlInit, GradientMode, Method, NoObserver, Scenario, Task, codesign,
};

/// Arguments of `bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Episodes timed per scenario and mode (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub reps: usize,
    /// Skip the flip co-design run.
    #[arg(long)]
    pub skip_codesign: bool,
    /// Maximum iterations of the flip co-design run.
    #[arg(long, default_value_t = 100)]
    pub max_iter: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn median_ms(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs `bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let reps = args.reps.max(1);
    let mut rows = Vec::new();
    for s in Scenario::ALL {
        let task = Task::new(s, &s.default_task())?;
        let a = ControlInit::Uniform(1).generate(task.control_dim())?;
        let p = [1.0; 9];
        let time = |mode| -> anyhow::Result<f64> {
            let mut t = Vec::with_capacity(reps);
            for _ in 0..reps {
                let start = Instant::now();
                task.episode(&a, &p, mode)?;
                t.push(start.elapsed().as_secs_f64() * 1e3);
            }
            Ok(median_ms(t))
        };
        let forward = time(GradientMode::None)?;
        let controls = time(GradientMode::Controls)?;
        let full = time(GradientMode::Full)?;
        if !args.json {
            println!(
                "{s}: forward {forward:.2} ms, forward+backward {controls:.2} ms (dL/da), {full:.2} ms (dL/da, dL/dP)"
            );
        }
        rows.push(json!({
            "scenario": s.name(),
            "forward_ms": forward,
            "forward_backward_controls_ms": controls,
            "forward_backward_ms": full,
        }));
    }
    let mut flip = serde_json::Value::Null;
    if !args.skip_codesign {
        let task = Task::new(Scenario::FlipBox, &Scenario::FlipBox.default_task())?;
        let mut options = CodesignOptions::new(Method::DiffHand);
        options.lbfgsb.max_iter = args.max_iter;
        let r = codesign(&task, &options, &mut NoObserver)?;
        if !args.json {
            println!(
                "flip-box diffhand co-design: {:.2} s, {} episodes, {} iterations, loss {:.3} -> {:.3}",
                r.wall_time_s, r.episodes, r.iterations, r.initial_loss, r.loss
            );
        }
        flip = json!({
            "wall_time_s": r.wall_time_s,
            "episodes": r.episodes,
            "iterations": r.iterations,
            "initial_loss": r.initial_loss,
            "loss": r.loss,
        });
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"episodes": rows, "flip_codesign": flip}))?
        );
    }
    Ok(())
}
