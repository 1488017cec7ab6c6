//! `task2morph bench`: per-episode timings of the simulator testbeds (hand-built models with a
//! test loss: dL/du and dL/dS along 9 seeded directions), of every scenario's episodes (their
//! losses, dL/da and dL/dP through the morphology), of a Flip Box episode whose box is a
//! box-shaped convex hull (`--object`, the convex contact path) against the cuboid's, of the
//! README's Flip Box `design` command exactly as a user runs it and of every scenario's default
//! `design`; with `--task2morph` also Task2Morph's training and experiment commands as the README
//! types them. Per scenario it reports Newton iterations and
//! exact Jacobians per stage, and with `--instructions` the instructions per co-design episode
//! (callgrind, [`super::bench_instructions`]).
//!
//! Every timed call must succeed: a failing episode or run ends the bench with its error
//! instead of being timed as a fast call.

use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, Parser as _};
use serde_json::json;

use super::{Cli, Commands};
use crate::morph::NUM_PARAMS;
use crate::sim::benchmarks::{flip_episode, forward, forward_backward, median_ms, reach_episode};
use crate::task::{ControlInit, GradientMode, Scenario, Task};

/// The timed co-design: the README's example, without the progress bar and the report files.
pub(crate) const DESIGN_COMMAND: [&str; 10] = [
    "design",
    "--scenario",
    "flip-box",
    "--task",
    "15,0,5,5,5",
    "--method",
    "diffhand",
    "--quiet",
    "--no-report",
    "--out",
];

/// Options of `task2morph bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Timed repetitions per figure, after a 0.2 s warm-up (the median is reported).
    #[arg(long, default_value_t = 31)]
    pub reps: usize,
    /// Skip the co-design runs (the README's Flip Box design and every scenario's default design).
    #[arg(long)]
    pub skip_codesign: bool,
    /// Maximum L-BFGS-B iterations of every timed design run (`design --max-iter`), and with
    /// `--task2morph` of every co-design of its `train` and `experiment` commands (their
    /// `--max-iter`; the bundled-model check is then skipped); by default each runs its
    /// scenario's own budget.
    #[arg(long)]
    pub max_iter: Option<usize>,
    /// Timed runs of the co-design command (the median wall time is reported).
    #[arg(long, default_value_t = 3)]
    pub codesign_runs: usize,
    /// Also time Task2Morph's commands once each, as the README types them: `train` on 150 tasks
    /// of every scenario with a checkpoint after every task (each must reproduce its bundled
    /// model), `experiment curves` on 20 and
    /// `experiment scatter` on 100 Flip Box tasks; each training is the bundled recipe, `train` then `refit` on its log.
    #[arg(long)]
    pub task2morph: bool,
    /// Also count instructions per co-design episode of every scenario with valgrind's callgrind
    /// (`design --method diffhand`, the difference of `--max-iter 25` and `5` over their episode
    /// difference; needs `valgrind` on PATH; a few minutes). Instruction counts do not depend on
    /// the machine's load, unlike the times.
    #[arg(long)]
    pub instructions: bool,
    /// With `--task2morph`: this many tasks in every timed command instead of the README's (a
    /// smoke run; the bundled-model check is skipped).
    #[arg(long)]
    pub task2morph_tasks: Option<usize>,
}

/// Runs the benchmarks and prints the figures: one phase per group of figures, then the report.
pub(crate) fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let reps = args.reps.max(1);
    check_instruction_counting(args)?;
    let bar = progress_bar(args);
    let sim = simulator_testbeds(reps, &bar)?;
    let rows = scenario_episodes(args, reps, &bar)?;
    // The convex contact path against the cuboid's on the same task: Flip Box's box replaced by
    // a box-shaped hull, as `--object` with a cube OBJ does (docs/simulator.md §3).
    let object_episode = time_box_hull_episode(reps, &rows)?;
    bar.inc(1);
    let predictions = bundled_predictions(reps)?;
    let mut flip_codesign = serde_json::Value::Null;
    let mut designs = Vec::new();
    if !args.skip_codesign {
        bar.set_message("flip co-design (the README's design command)");
        flip_codesign = time_design(args)?;
        for s in Scenario::ALL {
            bar.set_message(format!("{s} default design"));
            designs.push(time_scenario_design(args, s)?);
        }
    }
    bar.inc(1);
    let mut task2morph = Vec::new();
    if args.task2morph {
        bar.set_message("Task2Morph's train and experiment commands");
        task2morph = time_task2morph(args)?;
    }
    bar.finish_and_clear();
    let report = json!({
        "simulator": sim,
        "episodes": rows,
        "object_episode": object_episode,
        "predictions": predictions,
        "flip_codesign": flip_codesign,
        "designs": designs,
        "task2morph": task2morph,
        "build_instruction_set": super::bench_instructions::build_instruction_set(),
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!(
            "{}",
            super::bench_report::episodes(&report, args.instructions)
        );
        print!("{}", super::bench_report::runs(&report));
    }
    Ok(())
}

// `--instructions` needs valgrind and a build whose instruction counts mean something.
fn check_instruction_counting(args: &BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        !args.instructions || super::bench_instructions::valgrind_available(),
        "--instructions needs valgrind on PATH (e.g. `apt-get install valgrind`)"
    );
    if args.instructions
        && let Some(why) = super::bench_instructions::uncountable_build_reason()
    {
        anyhow::bail!("--instructions: {why}");
    }
    Ok(())
}

// One step per timed figure: the 4 testbeds, 3 per scenario, the hull episode and the designs.
fn progress_bar(args: &BenchArgs) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(4 + 3 * Scenario::ALL.len() as u64 + 2);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}

// The median of `reps` timed calls of `f` (ms), shown on the bar as `name`.
fn timed(
    bar: &indicatif::ProgressBar,
    reps: usize,
    name: &str,
    f: &mut dyn FnMut() -> anyhow::Result<()>,
) -> anyhow::Result<f64> {
    bar.set_message(name.to_string());
    let ms = median_ms(reps, &mut *f).with_context(|| format!("timing {name}"))?;
    bar.inc(1);
    Ok(ms)
}

// The simulator testbeds (hand-built models, test loss): the Flip Box rollout and the 600-step
// reach rollout, forward and forward+backward.
fn simulator_testbeds(
    reps: usize,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<serde_json::Value> {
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
    let time = |name: &str, f: &mut dyn FnMut() -> anyhow::Result<()>| timed(bar, reps, name, f);
    Ok(json!({
        "testbed_flip_box_forward_ms": time("testbed flip box forward", &mut || Ok(forward(&flip).map(|_| ())?))?,
        "testbed_flip_box_forward_backward_dl_ds_ms": time("testbed flip box forward+backward (dL/du, dL/dS)", &mut || Ok(forward_backward(&flip).map(|_| ())?))?,
        "testbed_reach_forward_ms": time("testbed reach forward", &mut || Ok(forward(&reach).map(|_| ())?))?,
        "testbed_reach_forward_backward_dl_ds_ms": time("testbed reach forward+backward (dL/du, dL/dS)", &mut || Ok(forward_backward(&reach).map(|_| ())?))?,
        "testbed_flip_box_newton_iterations_per_stage": stats.newton_iterations as f64 / stats.stages as f64,
    }))
}

// Every scenario's episode on its default task at P = 1 (loss + dL/da + dL/dP through the
// morphology), one row per scenario of the registry.
pub(super) fn scenario_episodes(
    args: &BenchArgs,
    reps: usize,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<Vec<serde_json::Value>> {
    let mut rows = Vec::new();
    for s in Scenario::ALL {
        let task = Task::new(s, &s.default_task())?;
        let a = ControlInit::Uniform(1).generate(task.control_dim())?;
        let p = [1.0; NUM_PARAMS];
        let t = |mode: GradientMode, label: &str| -> anyhow::Result<f64> {
            let name = format!("a {s} episode ({label})");
            timed(bar, reps, &name, &mut || {
                Ok(task.episode(&a, &p, mode).map(|_| ())?)
            })
        };
        let forward = t(GradientMode::None, "forward")?;
        let controls = t(GradientMode::Controls, "forward+backward (dL/da)")?;
        let full = t(GradientMode::Full, "forward+backward (dL/da, dL/dP)")?;
        let newton = task.episode(&a, &p, GradientMode::Full)?.newton;
        let stages = newton.stages.max(1) as f64;
        let instructions = if args.instructions {
            bar.set_message(format!("{s} instructions per episode (callgrind)"));
            Some(super::bench_instructions::instructions_per_episode(s)?)
        } else {
            None
        };
        rows.push(json!({
            "scenario": s.name(),
            "forward_ms": forward,
            "forward_backward_dl_da_ms": controls,
            "forward_backward_dl_da_dl_dp_ms": full,
            "newton_iterations_per_stage": newton.newton_iterations as f64 / stages,
            "newton_jacobians_per_stage": newton.newton_jacobians as f64 / stages,
            "instructions_per_codesign_episode": instructions,
        }));
    }
    Ok(rows)
}

// The bundled mapping's prediction with its ensemble spread (what `design`, `eval --predict`
// and the studio's sliders compute on every task change), µs per call, for every scenario that
// ships a model.
pub(super) fn bundled_predictions(reps: usize) -> anyhow::Result<Vec<serde_json::Value>> {
    let mut predictions = Vec::new();
    for s in Scenario::ALL {
        let Some(net) = crate::net::bundled_model(s) else {
            continue;
        };
        let net = net?;
        let f = s.default_task();
        const CALLS: u32 = 2000;
        let ms = median_ms(reps, || {
            for _ in 0..CALLS {
                std::hint::black_box(net.predict_spread(std::hint::black_box(&f))?);
            }
            Ok::<(), crate::net::NetError>(())
        })
        .with_context(|| format!("timing the {s} prediction"))?;
        predictions.push(json!({
            "scenario": s.name(),
            "members": net.num_members(),
            "predict_with_spread_us": 1000.0 * ms / f64::from(CALLS),
        }));
    }
    Ok(predictions)
}

// Commands after `task2morph`, timed together; their bar in seconds; the scenario and file of
// the model the last one writes (compared with the bundled model).
type Timed = (Vec<Vec<String>>, f64, Option<(Scenario, String)>);

// Task2Morph's commands as the README types them, each run once through the CLI and timed
// (a failing command ends the bench); full-size trainings must reproduce the bundled models.
fn time_task2morph(args: &BenchArgs) -> anyhow::Result<Vec<serde_json::Value>> {
    let dir = std::env::temp_dir().join(format!("task2morph_bench_t2m_{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = |name: &str| dir.join(name).display().to_string();
    let mut commands = training_commands(args, &path);
    commands.extend(experiment_commands(args, &path));
    let mut rows = Vec::new();
    for (argvs, bar_s, model) in commands {
        rows.push(time_commands(args, argvs, bar_s, model)?);
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(rows)
}

// `train` then `refit` per scenario: the bundled recipe (docs/mapping.md), the paper's online
// training, then the offline ensemble refit on its log; 10 minutes per scenario is the bar.
// Each training task is capped at the scenario's design budget, at most the paper's 100
// iterations (assets/models/README.md).
fn training_commands(args: &BenchArgs, path: &dyn Fn(&str) -> String) -> Vec<Timed> {
    let n = args.task2morph_tasks.unwrap_or(150).to_string();
    let mut commands = Vec::new();
    for s in Scenario::ALL {
        let cap = s
            .max_iter()
            .min(100)
            .min(args.max_iter.unwrap_or(usize::MAX))
            .to_string();
        let out = path(&format!("{}.json", s.name()));
        let log = path(&format!("{}.train.csv", s.name()));
        let model = path(&format!("{}_ensemble.json", s.name()));
        let checkpoint = path(&format!("{}_ck", s.name()));
        let train = argv(&[
            "train",
            "--scenario",
            s.name(),
            "--tasks",
            &n,
            "--seed",
            "1",
            "--max-iter",
            &cap,
            "--out",
            &out,
            "--checkpoint",
            &checkpoint,
            "--quiet",
        ]);
        let refit = argv(&[
            "refit",
            "--scenario",
            s.name(),
            "--from",
            &log,
            "--seed",
            "1",
            "--out",
            &model,
        ]);
        match s.bundled_model().and_then(|m| m.objective) {
            None => commands.push((vec![train, refit], 600.0, Some((s, model)))),
            Some(ob) => {
                let (objective, out) = objective_command(args, s, &ob, &model, path);
                commands.push((vec![train, refit, objective], 1500.0, Some((s, out))));
            }
        }
    }
    commands
}

// `train --recipe objective` from the regression ensemble at `warm_start`, as the bundled
// model of `s` was made (its registry entry; assets/models/README.md); returns the command and
// the model file it writes. Its bar is issue 31's 15 minutes, on top of the regression's 10.
fn objective_command(
    args: &BenchArgs,
    s: Scenario,
    ob: &crate::task::ObjectiveRefinement,
    warm_start: &str,
    path: &dyn Fn(&str) -> String,
) -> (Vec<String>, String) {
    let out = path(&format!("{}_objective.json", s.name()));
    let checkpoint = path(&format!("{}_objective_ck", s.name()));
    let tasks = args.task2morph_tasks.unwrap_or(ob.tasks).to_string();
    let (judge_starts, passes) = (ob.judge_starts.to_string(), ob.passes.to_string());
    let mut words = vec![
        "train",
        "--scenario",
        s.name(),
        "--recipe",
        "objective",
        "--warm-start",
        warm_start,
        "--tasks",
        &tasks,
        "--judge-starts",
        &judge_starts,
        "--passes",
        &passes,
        "--seed",
        "1",
        "--out",
        &out,
        "--checkpoint",
        &checkpoint,
        "--quiet",
    ];
    let cap = args.max_iter.map(|m| m.to_string());
    if let Some(cap) = &cap {
        words.extend_from_slice(&["--max-iter", cap]);
    }
    (argv(&words), out)
}

// `experiment curves` on 20 and `experiment scatter` on 100 Flip Box tasks (README).
fn experiment_commands(args: &BenchArgs, path: &dyn Fn(&str) -> String) -> Vec<Timed> {
    let mut commands = Vec::new();
    for (kind, n, bar_s) in [("curves", 20, 300.0), ("scatter", 100, 300.0)] {
        let n = args.task2morph_tasks.unwrap_or(n).to_string();
        let out = path(kind);
        let mut words = vec![
            "experiment",
            kind,
            "--scenario",
            "flip-box",
            "--tasks",
            &n,
            "--seed",
            "1",
            "--out",
            &out,
            "--quiet",
        ];
        let cap = args.max_iter.map(|m| m.to_string());
        if let Some(cap) = &cap {
            words.extend_from_slice(&["--max-iter", cap]);
        }
        commands.push((vec![argv(&words)], bar_s, None));
    }
    commands
}

// `words` as owned arguments.
fn argv(words: &[&str]) -> Vec<String> {
    words.iter().map(|w| w.to_string()).collect()
}

// Runs the commands `argvs` one after the other through the CLI, timed together; a model the
// last one writes is compared with the bundled one (only the README's commands, every task in
// every scenario's own budget, can reproduce it; a scenario without one is not compared).
fn time_commands(
    args: &BenchArgs,
    argvs: Vec<Vec<String>>,
    bar_s: f64,
    model: Option<(Scenario, String)>,
) -> anyhow::Result<serde_json::Value> {
    let typed = argvs
        .iter()
        .map(|a| format!("task2morph {}", a.join(" ")))
        .collect::<Vec<_>>()
        .join(" && ");
    let start = Instant::now();
    for a in argvs {
        let one = format!("task2morph {}", a.join(" "));
        let cli = Cli::try_parse_from(std::iter::once("task2morph".to_string()).chain(a))
            .with_context(|| format!("parsing {one}"))?;
        super::run(cli).with_context(|| format!("the timed command failed: {one}"))?;
    }
    let wall = start.elapsed().as_secs_f64();
    let mut reproduces = serde_json::Value::Null;
    if let Some((s, out)) = model
        && args.task2morph_tasks.is_none()
        && args.max_iter.is_none()
        && let Some(bundled) = crate::net::bundled_model(s)
    {
        let trained = crate::net::MorphNet::load(std::path::Path::new(&out), Some(s))?;
        let bundled = bundled?;
        anyhow::ensure!(
            trained.mlp == bundled.mlp && trained.others == bundled.others,
            "{typed} did not reproduce the bundled {s} model"
        );
        reproduces = true.into();
    }
    Ok(json!({
        "command": typed,
        "wall_time_s": wall,
        "bar_s": bar_s,
        "reproduces_bundled_model": reproduces,
    }))
}

// The README's Flip Box design command (its budget, or `--max-iter`), timed.
fn time_design(args: &BenchArgs) -> anyhow::Result<serde_json::Value> {
    let max_iter = args
        .max_iter
        .unwrap_or(Scenario::FlipBox.max_iter())
        .to_string();
    let mut words: Vec<&str> = DESIGN_COMMAND.to_vec();
    words.extend_from_slice(&["FILE", "--max-iter", &max_iter]);
    time_design_command(args, &words)
}

// A Flip Box episode (default task, P = 1, controls `uniform:1`, dL/da and dL/dP) with the box
// replaced by a box-shaped convex hull read from a cube OBJ, as `design --object cube.obj` does,
// and its ratio to the cuboid episode of the same task (`rows`).
fn time_box_hull_episode(
    reps: usize,
    rows: &[serde_json::Value],
) -> anyhow::Result<serde_json::Value> {
    let dir = std::env::temp_dir().join(format!("task2morph_bench_obj_{}", std::process::id()));
    let cube = dir.join("cube.obj");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    // A 4-sided prism has its faces on the box's axes: the cube.
    let mesh = crate::task::prism_mesh(4)?;
    crate::morph::write_obj(&cube, &mesh, "a cube: the 4-sided prism")?;
    let s = Scenario::FlipBox;
    let scene = s.scene()?.with_object_mesh(&cube)?;
    let task = Task::with_scene(s, scene, &s.default_task())?;
    let _ = std::fs::remove_dir_all(&dir);
    let a = ControlInit::Uniform(1).generate(task.control_dim())?;
    let p = [1.0; NUM_PARAMS];
    let ms = median_ms(reps, || task.episode(&a, &p, GradientMode::Full))
        .context("timing a Flip Box episode on a box-shaped hull")?;
    let cuboid = rows
        .iter()
        .find(|r| r["scenario"].as_str() == Some(s.name()))
        .and_then(|r| r["forward_backward_dl_da_dl_dp_ms"].as_f64())
        .context("no Flip Box episode row")?;
    Ok(json!({
        "scenario": s.name(),
        "object": "a box-shaped convex hull (--object with a cube OBJ)",
        "forward_backward_dl_da_dl_dp_ms": ms,
        "cuboid_forward_backward_dl_da_dl_dp_ms": cuboid,
        "ratio_to_cuboid": ms / cuboid,
    }))
}

// `design --scenario S --method diffhand` on the scenario's default task in its own budget (or
// `--max-iter`), timed.
pub(super) fn time_scenario_design(
    args: &BenchArgs,
    s: Scenario,
) -> anyhow::Result<serde_json::Value> {
    let mut words = vec![
        "design",
        "--scenario",
        s.name(),
        "--method",
        "diffhand",
        "--quiet",
        "--no-report",
        "--out",
        "FILE",
    ];
    let max_iter = args.max_iter.map(|m| m.to_string());
    if let Some(m) = &max_iter {
        words.extend_from_slice(&["--max-iter", m]);
    }
    let mut row = time_design_command(args, &words)?;
    row["scenario"] = s.name().into();
    Ok(row)
}

// Runs the design command `words` (after `task2morph`; `FILE` stands for a temporary output)
// `codesign_runs` times — all must succeed and agree — and reports its median wall time and
// its result.
fn time_design_command(args: &BenchArgs, words: &[&str]) -> anyhow::Result<serde_json::Value> {
    let command = words.join(" ");
    let dir = std::env::temp_dir().join(format!("task2morph_bench_design_{}", std::process::id()));
    let out = dir.join("design.json");
    let out = out.to_str().context("temporary directory is not UTF-8")?;
    // each timed run replaces the previous one's files (`--force`).
    let argv = std::iter::once("task2morph")
        .chain(words.iter().map(|w| if *w == "FILE" { out } else { w }))
        .chain(["--force"]);
    let Some(Commands::Design(design)) = Cli::try_parse_from(argv)?.command else {
        anyhow::bail!("the bench's command {command} did not parse as `design`");
    };
    let mut times = Vec::new();
    let mut first: Option<crate::task::CodesignResult> = None;
    for _ in 0..args.codesign_runs.max(1) {
        let start = Instant::now();
        let outcome = super::design::execute(&design)
            .with_context(|| format!("the timed design run failed: {command}"))?;
        times.push(start.elapsed().as_secs_f64());
        let r = outcome.result;
        if let Some(f) = &first
            && (f.episode_losses != r.episode_losses || f.loss != r.loss)
        {
            anyhow::bail!("two runs of {command} differ: the bench is not timing one thing");
        }
        first.get_or_insert(r);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let r = first.context("no design run")?;
    times.sort_by(f64::total_cmp);
    Ok(json!({
        "command": command,
        "runs": times.len(),
        "median_wall_time_s": times[times.len() / 2],
        "episodes": r.episodes,
        "failed_episodes": r.failed_episodes,
        "iterations": r.iterations,
        "initial_loss": r.initial_loss,
        "loss": r.loss,
        "reduction": r.reduction(),
        "stop": r.stop_reason,
        "summary": format!(
            "loss {:.3} -> {:.3} ({:.1}% lower), {} episodes ({} failed), {} iterations, {}",
            r.initial_loss,
            r.loss,
            100.0 * r.reduction(),
            r.episodes,
            r.failed_episodes,
            r.iterations,
            r.stop_reason
        ),
    }))
}
