//! `task2morph bench`: per-episode timings of the simulator benchmarks, of the three scenarios'
//! episodes, and of one Flip Box co-design run.

use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use serde_json::json;

use crate::morph::NUM_PARAMS;
use crate::sim::benchmarks::{flip_episode, forward, forward_backward, median_ms, reach_episode};
use crate::task::{
    CodesignOptions, ControlInit, GradientMode, Method, NoObserver, Scenario, Task, codesign,
};

/// Seeds of the flip co-design starts (`uniform:SEED` controls).
const CODESIGN_SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

/// Options of `task2morph bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Timed repetitions per figure, after a 0.2 s warm-up (the median is reported).
    #[arg(long, default_value_t = 31)]
    pub reps: usize,
    /// Skip the flip co-design runs.
    #[arg(long)]
    pub skip_codesign: bool,
    /// Maximum L-BFGS-B iterations of each flip co-design run.
    #[arg(long, default_value_t = 100)]
    pub max_iter: usize,
}

/// Runs the benchmarks and prints the figures.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let reps = args.reps.max(1);
    let bar = indicatif::ProgressBar::new(4 + 3 * Scenario::ALL.len() as u64 + 1);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    // Simulator benchmarks (issue: Flip Box rollout, 600-step reach rollout).
    let flip = flip_episode().context("building the Flip Box benchmark")?;
    let reach = reach_episode().context("building the reach benchmark")?;
    let n = flip.model.ndof;
    let stats = crate::sim::simulate(
        &flip.model,
        &vec![0.0; n],
        &vec![0.0; n],
        &flip.controls,
        crate::sim::RecordOptions::default(),
    )?
    .stats;
    let time = |name: &str, f: &mut dyn FnMut() -> anyhow::Result<()>| -> anyhow::Result<f64> {
        bar.set_message(name.to_string());
        f()?;
        let ms = median_ms(reps, || f().is_ok());
        bar.inc(1);
        Ok(ms)
    };
    let sim = json!({
        "flip_forward_ms": time("flip forward", &mut || Ok(forward(&flip).map(|_| ())?))?,
        "flip_forward_backward_ms": time("flip forward+backward", &mut || Ok(forward_backward(&flip).map(|_| ())?))?,
        "reach_forward_ms": time("reach forward", &mut || Ok(forward(&reach).map(|_| ())?))?,
        "reach_forward_backward_ms": time("reach forward+backward", &mut || Ok(forward_backward(&reach).map(|_| ())?))?,
        "flip_newton_iterations_per_stage": stats.newton_iterations as f64 / stats.stages as f64,
    });
    // Scenario episodes (loss + dL/da + dL/dP through the morphology).
    let mut rows = Vec::new();
    for s in Scenario::ALL {
        let task = Task::new(s, &s.default_task())?;
        let a = ControlInit::Uniform(1).generate(task.control_dim())?;
        let p = [1.0; NUM_PARAMS];
        let t = |mode: GradientMode, label: &str| -> anyhow::Result<f64> {
            bar.set_message(format!("{s} {label}"));
            let ms = median_ms(reps, || task.episode(&a, &p, mode).is_ok());
            bar.inc(1);
            Ok(ms)
        };
        let forward = t(GradientMode::None, "forward")?;
        let controls = t(GradientMode::Controls, "forward+backward (dL/da)")?;
        let full = t(GradientMode::Full, "forward+backward (dL/da, dL/dP)")?;
        rows.push(json!({
            "scenario": s.name(),
            "forward_ms": forward,
            "forward_backward_controls_ms": controls,
            "forward_backward_ms": full,
        }));
    }
    let mut flip_codesign = serde_json::Value::Null;
    if !args.skip_codesign {
        bar.set_message("flip co-design");
        let task = Task::new(Scenario::FlipBox, &Scenario::FlipBox.default_task())?;
        // The starts of the co-design test (zero controls sit on a plateau of the flip loss). The
        // optimisation path is chaotic (round-off can change one start's episode count by 30%), so
        // the figure is the median over five seeded starts; every run is listed.
        let mut runs = Vec::new();
        for seed in CODESIGN_SEEDS {
            let mut options = CodesignOptions::new(Method::DiffHand);
            options.lbfgsb.max_iter = args.max_iter;
            options.controls = ControlInit::Uniform(seed);
            let start = Instant::now();
            let r = codesign(&task, &options, &mut NoObserver)?;
            runs.push(json!({
                "controls": format!("uniform:{seed}"),
                "wall_time_s": start.elapsed().as_secs_f64(),
                "episodes": r.episodes,
                "iterations": r.iterations,
                "initial_loss": r.initial_loss,
                "loss": r.loss,
                "stop": r.stop_reason,
            }));
        }
        let median = |key: &str| {
            let mut v: Vec<f64> = runs.iter().filter_map(|r| r[key].as_f64()).collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        flip_codesign = json!({
            "median_wall_time_s": median("wall_time_s"),
            "median_episodes": median("episodes"),
            "runs": runs,
        });
    }
    bar.inc(1);
    bar.finish_and_clear();
    let report = json!({ "simulator": sim, "episodes": rows, "flip_codesign": flip_codesign });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("simulator (ms per episode; bars: flip fwd+bwd 6, reach fwd+bwd 10):");
        for (k, v) in sim.as_object().into_iter().flatten() {
            println!("  {k:34} {:10.2}", v.as_f64().unwrap_or(f64::NAN));
        }
        println!("scenario episodes (ms):");
        for r in &rows {
            println!(
                "  {:14} forward {:8.2}   +backward dL/da {:8.2}   +dL/dP {:8.2}",
                r["scenario"].as_str().unwrap_or("?"),
                r["forward_ms"].as_f64().unwrap_or(f64::NAN),
                r["forward_backward_controls_ms"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                r["forward_backward_ms"].as_f64().unwrap_or(f64::NAN)
            );
        }
        if !flip_codesign.is_null() {
            println!(
                "flip co-design (diffhand, maxiter {}; bar 1 s): median {:.3} s over seeds {CODESIGN_SEEDS:?}",
                args.max_iter,
                flip_codesign["median_wall_time_s"]
                    .as_f64()
                    .unwrap_or(f64::NAN)
            );
            for r in flip_codesign["runs"].as_array().into_iter().flatten() {
                println!("  {r}");
            }
        }
    }
    Ok(())
}
