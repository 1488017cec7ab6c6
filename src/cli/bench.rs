//! `task2morph bench`: per-episode timings of the simulator benchmarks.

use anyhow::Context as _;
use clap::Args;
use serde::Serialize;

use crate::sim::benchmarks::{flip_episode, forward, forward_backward, median_ms, reach_episode};

/// Options of `task2morph bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Timed repetitions per figure (the median is reported).
    #[arg(long, default_value_t = 15)]
    pub reps: usize,
}

/// The measured figures, in milliseconds per episode.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    /// Flip Box rollout (150 BDF2 steps, 363 contact points), forward only.
    pub flip_forward_ms: f64,
    /// Flip Box rollout, forward + backward with dL/dS along 9 design directions.
    pub flip_forward_backward_ms: f64,
    /// Contact-free 600-step reach rollout, forward only.
    pub reach_forward_ms: f64,
    /// Contact-free 600-step reach rollout, forward + backward.
    pub reach_forward_backward_ms: f64,
    /// Newton iterations per stage in the Flip Box rollout.
    pub flip_newton_iterations_per_stage: f64,
}

/// Runs the benchmarks and prints the figures.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let flip = flip_episode().context("building the Flip Box benchmark")?;
    let reach = reach_episode().context("building the reach benchmark")?;
    let bar = indicatif::ProgressBar::new(4);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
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
        let ms = median_ms(args.reps, || f().is_ok());
        bar.inc(1);
        Ok(ms)
    };
    let report = BenchReport {
        flip_forward_ms: time("flip forward", &mut || Ok(forward(&flip).map(|_| ())?))?,
        flip_forward_backward_ms: time("flip forward+backward", &mut || {
            Ok(forward_backward(&flip).map(|_| ())?)
        })?,
        reach_forward_ms: time("reach forward", &mut || Ok(forward(&reach).map(|_| ())?))?,
        reach_forward_backward_ms: time("reach forward+backward", &mut || {
            Ok(forward_backward(&reach).map(|_| ())?)
        })?,
        flip_newton_iterations_per_stage: stats.newton_iterations as f64 / stats.stages as f64,
    };
    bar.finish_and_clear();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "flip box   forward            {:8.2} ms",
            report.flip_forward_ms
        );
        println!(
            "flip box   forward+backward   {:8.2} ms   (bar 6 ms; DiffHand 600-670 ms)",
            report.flip_forward_backward_ms
        );
        println!(
            "reach      forward            {:8.2} ms",
            report.reach_forward_ms
        );
        println!(
            "reach      forward+backward   {:8.2} ms   (bar 10 ms)",
            report.reach_forward_backward_ms
        );
        println!(
            "flip Newton iterations/stage  {:8.2}",
            report.flip_newton_iterations_per_stage
        );
    }
    Ok(())
}
