//! `task2morph experiment`: the paper's figures on test tasks — `curves` (Fig. 3), `scatter`
//! (Fig. 5), `paper` (both for every scenario, with a `summary.md` table), `merge` (shards into
//! one experiment), `mapping` (src/cli/mapping.rs) and `ceiling` (src/cli/ceiling.rs).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use crate::experiment::{
    ExperimentKind, ExperimentResults, ExperimentSpec, Summary, merge, results_path,
    run_experiment_until, write_outputs,
};
use crate::report::Formats;
use crate::task::Scenario;

/// Arguments of `experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Which experiment.
    #[command(subcommand)]
    pub which: Which,
    /// The figures' formats: png, svg or both (png,svg); PDF: convert the SVG.
    #[arg(long, global = true, value_name = "png,svg", default_value = "png,svg")]
    pub format: Formats,
}

/// The experiments.
#[derive(Debug, Subcommand)]
pub enum Which {
    /// Fig. 3: the four methods' (and the schedule control's) loss per episode on test tasks.
    Curves(CurvesArgs),
    /// Fig. 5: controls only from the predicted P vs from P = 1 on test tasks.
    Scatter(ScatterArgs),
    /// Every figure for every scenario (the scatter from the curves' runs) and summary.md.
    Paper(PaperArgs),
    /// Merge shard directories into one experiment.
    Merge(MergeArgs),
    /// Each predicted P as one task feature sweeps its range, the others held (CSV + PNG).
    Mapping(super::mapping::MappingArgs),
    /// The best fixed P per validation task against P = 1 under Fig. 5's protocol (the ceiling
    /// of any mapping; CSV, JSON, PNG).
    Ceiling(super::ceiling::CeilingArgs),
}

/// Arguments of `curves`: those shared with `scatter`, task2morph's schedule and `--methods`.
#[derive(Debug, Args)]
pub struct CurvesArgs {
    /// The settings shared with `scatter`.
    #[command(flatten)]
    pub run: RunArgs,
    /// Number of test tasks.
    #[arg(long, default_value_t = 20)]
    pub tasks: usize,
    /// The schedule of the task2morph runs.
    #[command(flatten)]
    pub schedule: ScheduleArgs,
    /// Only these methods, comma separated (default: all five), e.g. a task2morph variant
    /// against a baseline run once.
    #[arg(long, value_delimiter = ',')]
    pub methods: Option<Vec<String>>,
}

/// Arguments of `scatter`: those shared with `curves` (its runs are task2morph-f and
/// diffhand-f, which keep P frozen: no schedule).
#[derive(Debug, Args)]
pub struct ScatterArgs {
    /// The settings shared with `curves`.
    #[command(flatten)]
    pub run: RunArgs,
    /// Number of test tasks.
    #[arg(long, default_value_t = 100)]
    pub tasks: usize,
    /// Control starts of each method's controls-only run, the lowest final loss kept (1: Fig.
    /// 5's protocol; start 0 is its control start, the others `experiment ceiling`'s).
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub control_starts: usize,
    /// Give each of the K runs the budget / K iterations (about the episodes of one start).
    #[arg(long)]
    pub split_budget: bool,
}

/// The schedule of `curves`' task2morph and schedule-p1 runs.
#[derive(Debug, Args)]
pub struct ScheduleArgs {
    /// The schedule of task2morph and schedule-p1 runs: two-starts (the protected joint start
    /// and a controls-only start side by side, the lower kept), cross (the controls-only start at
    /// P_pred and the protected joint start from P = 1, the lower kept), protected (the joint
    /// start alone) or plain (the paper's: the joint run from P_pred, unprotected). Default: the
    /// scenario's (cross for finger-reach and flip-box, two-starts otherwise; `task2morph
    /// scenarios` lists it).
    #[arg(long)]
    pub schedule: Option<String>,
    /// Controls-only iterations before the joint phase of task2morph runs.
    #[arg(long)]
    pub control_phase: Option<usize>,
    /// Morphology scale of the joint phase of task2morph runs.
    #[arg(long)]
    pub morph_scale: Option<f64>,
    /// Joint-phase iterations of task2morph runs at the morphology scale before L-BFGS-B
    /// restarts with P unscaled (default 50; "none": scaled throughout).
    #[arg(long, value_name = "N|none")]
    pub protect_iters: Option<String>,
}

/// Arguments of `curves` and `scatter`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario (the help lists the registry's names).
    #[arg(long, help = super::registry_help::scenario("`task2morph scenarios` lists them"))]
    pub scenario: String,
    /// Seed of the test-task stream (separate from every training stream): 1 and 2 validate
    /// (choose there), 3 is the reported test.
    #[arg(long, default_value_t = 3)]
    pub seed: u64,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// The task-to-morphology model (default: the bundled one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Run only shard I of N (tasks with index % N == I); combine with `experiment merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// L-BFGS-B iteration cap of every run (default: the scenario's design budget).
    #[arg(long, help = super::registry_help::max_iter("L-BFGS-B iteration cap of every run"))]
    pub max_iter: Option<usize>,
    /// A convex OBJ mesh replacing the scene's movable object (Flip Box's box) in every task, on
    /// the same joint and fitted into the task's box, as `design --object`; recorded in
    /// results.json and the summary.
    #[arg(long, value_name = "FILE.obj")]
    pub object: Option<PathBuf>,
    /// Continue a killed run in the same directory (skips the tasks already done).
    #[arg(long)]
    pub resume: bool,
    /// Overwrite a previous run's files in --out (another experiment's or shard's too).
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Arguments of `paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output directory (one subdirectory per scenario and figure).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the test-task stream: 3, the reported test (1 and 2 validate).
    #[arg(long, default_value_t = 3)]
    pub seed: u64,
    /// Test tasks of each curves figure.
    #[arg(long, default_value_t = 100)]
    pub curves_tasks: usize,
    /// Other task counts per scenario, e.g. `finger-reach=20` (its 500-iteration runs cost
    /// about five times the others'), comma separated.
    #[arg(long, value_delimiter = ',', value_name = "SCENARIO=N")]
    pub scenario_tasks: Vec<String>,
    /// L-BFGS-B iteration cap of every run (default: the scenario's design budget).
    #[arg(long, help = super::registry_help::max_iter("L-BFGS-B iteration cap of every run"))]
    pub max_iter: Option<usize>,
    /// Continue a killed run (every figure resumes where it stopped; a finished figure whose
    /// results.json holds the same experiment is not run again).
    #[arg(long)]
    pub resume: bool,
    /// Overwrite a previous run's files in --out.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// Arguments of `merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard output directories (each holding a results.json).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory of the merged experiment.
    #[arg(long)]
    pub out: PathBuf,
    /// Write the scatter (Fig. 5) made of the merged curves experiment's task2morph-f and
    /// diffhand-f runs instead of the curves.
    #[arg(long)]
    pub scatter: bool,
    /// Overwrite a previous experiment's files in --out.
    #[arg(long)]
    pub force: bool,
}

// "I/N" -> (I, N).
fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .with_context(|| format!("--shard {s:?}: expected I/N, e.g. 0/2"))?;
    let (i, n): (usize, usize) = (
        i.trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: I is not a number"))?,
        n.trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: N is not a number"))?,
    );
    anyhow::ensure!(n > 0 && i < n, "--shard {s:?}: need 0 <= I < N");
    Ok((i, n))
}

// refuse an output directory holding another run's results: another experiment or shard
// (unless --force), or a previous run of this one (unless --resume or --force).
fn check_out_dir(
    dir: &Path,
    ours: &ExperimentResults,
    resume: bool,
    force: bool,
) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    for path in [results_path(dir), crate::experiment::partial_path(dir)] {
        if !path.exists() {
            continue;
        }
        let there = ExperimentResults::load(&path)
            .with_context(|| format!("{} is in the way (--force overwrites it)", path.display()))?;
        let differ = crate::experiment::differing_identity(&there, ours);
        anyhow::ensure!(
            differ.is_empty(),
            "{} holds {}, not {} (they differ in: {}): give each shard and each experiment its own \
             --out, or --force overwrites it",
            path.display(),
            crate::experiment::describe(&there),
            crate::experiment::describe(ours),
            differ.join(", ")
        );
        anyhow::ensure!(
            resume,
            "{} holds a previous run of this experiment: --resume continues it, --force \
             overwrites it",
            path.display()
        );
    }
    Ok(())
}

// run one experiment into `dir`, with a progress bar; writes the outputs unless sharded. Ctrl-C
// stops it after the tasks running (their results and a partial summary are written).
fn run_one(
    spec: &ExperimentSpec,
    dir: &Path,
    model: Option<&Path>,
    (resume, force): (bool, bool),
    quiet: bool,
    format: Formats,
) -> anyhow::Result<Option<Summary>> {
    let (kind, scenario, tasks, shard) = (spec.kind, spec.scenario, spec.tasks, spec.shard);
    let (net, name) = crate::net::model_for(scenario, model)?;
    crate::fs::check_dir_writable(dir)
        .with_context(|| format!("cannot write --out {}", dir.display()))?;
    let _lock = crate::experiment::DirLock::acquire(dir)?;
    check_out_dir(
        dir,
        &crate::experiment::results_header(spec, &net, &name),
        resume,
        force,
    )?;
    let cancel = crate::task::CancelFlag::from_shared(super::interrupt::install()?);
    let mine = (0..tasks)
        .filter(|i| shard.is_none_or(|(k, n)| i % n == k))
        .count();
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(mine as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} tasks {msg}")
            .context("progress bar template")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("{scenario} {}", kind.name()));
    let results = run_experiment_until(spec, &net, &name, dir, resume, &|_| bar.inc(1), &cancel)?;
    bar.finish_and_clear();
    if results.outcomes.len() < mine {
        return Err(interrupted(dir, &results, mine)?.into());
    }
    for stale in [PARTIAL_SUMMARY_JSON, PARTIAL_SUMMARY_MD] {
        let _ = std::fs::remove_file(dir.join(stale));
    }
    let summary = if shard.is_some() {
        results.save(&results_path(dir))?;
        let (k, n) = shard.unwrap_or((0, 1));
        eprintln!(
            "{scenario} {} shard {} of {n}: {}; wrote {}",
            kind.name(),
            k + 1,
            super::inputs::count(results.outcomes.len(), "task"),
            results_path(dir).display()
        );
        None
    } else {
        let (summary, files) = write_outputs(dir, &results, format)?;
        report(&summary, &files);
        Some(summary)
    };
    let _ = std::fs::remove_file(crate::experiment::partial_path(dir));
    Ok(summary)
}

/// The partial summary (JSON) of an experiment stopped by Ctrl-C, beside `results.partial.json`.
pub(crate) const PARTIAL_SUMMARY_JSON: &str = "summary.partial.json";

/// The partial summary (Markdown) of an experiment stopped by Ctrl-C.
pub(crate) const PARTIAL_SUMMARY_MD: &str = "summary.partial.md";

// what an experiment stopped by Ctrl-C writes besides results.partial.json (already written
// after every task): a summary of the finished tasks marked partial; the message says how to go on.
fn interrupted(
    dir: &Path,
    results: &ExperimentResults,
    mine: usize,
) -> anyhow::Result<super::interrupt::Interrupted> {
    let done = results.outcomes.len();
    let partial = crate::experiment::partial_path(dir);
    if done == 0 {
        return Ok(super::interrupt::Interrupted {
            what: format!(
                "stopped before any of {} finished; wrote nothing",
                super::inputs::count(mine, "task")
            ),
        });
    }
    let summary = crate::experiment::summarize(results);
    let json = serde_json::json!({
        "partial": true,
        "tasks_done": done,
        "tasks_planned": mine,
        "results": partial.file_name().map(|n| n.to_string_lossy().to_string()),
        "summary": summary,
    });
    let (jpath, mpath) = (dir.join(PARTIAL_SUMMARY_JSON), dir.join(PARTIAL_SUMMARY_MD));
    crate::fs::write_atomic(&jpath, serde_json::to_string_pretty(&json)?.as_bytes())
        .with_context(|| format!("writing {}", jpath.display()))?;
    let md = format!(
        "**Partial**: {done} of {mine} tasks finished (stopped by Ctrl-C; `--resume` continues \
         the run).\n\n{}",
        crate::experiment::summary_markdown(&summary)
    );
    crate::fs::write_atomic(&mpath, md.as_bytes())
        .with_context(|| format!("writing {}", mpath.display()))?;
    Ok(super::interrupt::Interrupted {
        what: format!(
            "stopped after {done} of {mine} tasks; wrote {}, {} and {} (`--resume` continues)",
            partial.display(),
            jpath.display(),
            mpath.display()
        ),
    })
}

// print an experiment's headline figures and files.
fn report(s: &Summary, files: &[PathBuf]) {
    let object = (s.object.as_ref()).map_or(String::new(), |o| format!(", object {o}"));
    let mut line = format!(
        "{} {} on {} of the test stream of seed {} ({}{object}):",
        s.scenario,
        s.kind,
        super::inputs::count(s.tasks, "task"),
        s.test_seed,
        s.seed_role
    );
    for (m, f) in &s.methods {
        let _ = write!(
            line,
            " {m} mean {:.4} median {:.4};",
            f.mean_final_loss, f.median_final_loss
        );
    }
    for (a, b) in [
        ("task2morph", "diffhand"),
        ("task2morph", "schedule-p1"),
        ("task2morph", "task2morph-f"),
        ("task2morph-f", "diffhand-f"),
    ] {
        if let Some(p) = s.pair(a, b) {
            let _ = write!(
                line,
                "\n  {a} − {b}: mean {:.1} [{:.1}, {:.1}], lower on {:.0}% [{:.0}, {:.0}] of tasks",
                p.mean_difference.value,
                p.mean_difference.lo,
                p.mean_difference.hi,
                100.0 * p.a_wins.value,
                100.0 * p.a_wins.lo,
                100.0 * p.a_wins.hi
            );
        }
    }
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    eprintln!("{line}\nwrote {}", names.join(", "));
}

/// The experiment a `curves` or `scatter` command line asks for, checked (scenario, task count,
/// shard, schedule, methods); `None` for the other experiments. Runs nothing.
pub fn experiment_spec(which: &Which) -> anyhow::Result<Option<ExperimentSpec>> {
    let (kind, tasks, schedule, methods, a) = match which {
        Which::Curves(c) => (
            ExperimentKind::Curves,
            c.tasks,
            Some(&c.schedule),
            c.methods.as_ref(),
            &c.run,
        ),
        Which::Scatter(s) => (ExperimentKind::Scatter, s.tasks, None, None, &s.run),
        _ => return Ok(None),
    };
    let scenario = Scenario::from_name(&a.scenario)?;
    anyhow::ensure!(tasks > 0, "--tasks must be at least 1, got 0");
    let mut spec = ExperimentSpec::new(kind, scenario, tasks, a.seed);
    spec.shard = a.shard.as_deref().map(parse_shard).transpose()?;
    spec.max_iter = a.max_iter.unwrap_or(spec.max_iter);
    spec.object = a.object.clone();
    if let Which::Scatter(sc) = which {
        spec.control_starts = sc.control_starts;
        spec.split_budget = sc.split_budget;
        crate::experiment::check_control_starts(&spec)?;
    }
    if let Some(sc) = schedule {
        if let Some(name) = &sc.schedule {
            spec.start = crate::train::StartProtection::from_schedule(name)?;
        }
        spec.start.control_phase_iters = sc.control_phase.unwrap_or(spec.start.control_phase_iters);
        spec.start.morph_scale = sc.morph_scale.unwrap_or(spec.start.morph_scale);
        if let Some(k) = &sc.protect_iters {
            spec.start.protected_iters = parse_protect_iters(k)?;
        }
    }
    if let Some(names) = methods {
        spec.methods = Some(
            names
                .iter()
                .map(|n| n.trim().parse::<crate::task::Method>())
                .collect::<Result<Vec<_>, _>>()
                .context("--methods")?,
        );
    }
    Ok(Some(spec))
}

/// Runs `experiment`.
pub(crate) fn run(args: &ExperimentArgs) -> anyhow::Result<()> {
    match &args.which {
        Which::Curves(CurvesArgs { run: a, .. }) | Which::Scatter(ScatterArgs { run: a, .. }) => {
            let spec = experiment_spec(&args.which)?.context("curves and scatter have a spec")?;
            run_one(
                &spec,
                &a.out,
                a.model.as_deref(),
                (a.resume, a.force),
                a.quiet,
                args.format,
            )?;
            Ok(())
        }
        Which::Paper(a) => paper(a, args.format),
        Which::Ceiling(a) => super::ceiling::run(a),
        Which::Mapping(a) => super::mapping::run(a, args.format),
        Which::Merge(a) => {
            let parts = a
                .dirs
                .iter()
                .map(|d| ExperimentResults::load(&results_path(d)))
                .collect::<Result<Vec<_>, _>>()?;
            super::overwrite::refuse_previous_run(
                &a.out,
                &["results.json", "summary.json"],
                a.force,
                false,
            )?;
            let mut all = merge(parts)?;
            if a.scatter {
                all = crate::experiment::scatter_of(&all)?;
            }
            anyhow::ensure!(
                all.outcomes.len() == all.tasks,
                "the shards hold {} of the experiment's {} tasks",
                all.outcomes.len(),
                all.tasks
            );
            let (summary, files) = write_outputs(&a.out, &all, args.format)?;
            report(&summary, &files);
            Ok(())
        }
    }
}

// every figure for every scenario, then summary.md.
fn paper(a: &PaperArgs, format: Formats) -> anyhow::Result<()> {
    let mut md = format!(
        "# Task2Morph vs DiffHand on the test stream of seed {} ({})\n\n\
         Each scenario: the curves experiment (Fig. 3); the scatter (Fig. 5) is made of the same \
         tasks' task2morph-f and diffhand-f runs (the very runs a scatter experiment runs). \
         Intervals: 95% percentile bootstrap over tasks (paired differences) and 95% Wilson (win \
         rates); docs/evidence.md.\n\n",
        a.seed,
        crate::experiment::seed_role(a.seed),
    );
    let mut models = String::new();
    let mut counts = std::collections::HashMap::new();
    for st in &a.scenario_tasks {
        let (name, n) = st
            .split_once('=')
            .with_context(|| format!("--scenario-tasks {st:?}: want SCENARIO=N"))?;
        let n: usize = n
            .trim()
            .parse()
            .with_context(|| format!("--scenario-tasks {st:?}: N is not a number"))?;
        anyhow::ensure!(n > 0, "--scenario-tasks {st:?}: need at least 1 task");
        counts.insert(Scenario::from_name(name.trim())?, n);
    }
    anyhow::ensure!(a.curves_tasks > 0, "--curves-tasks must be at least 1");
    crate::fs::check_dir_writable(&a.out)
        .with_context(|| format!("cannot write --out {}", a.out.display()))?;
    super::overwrite::refuse_previous_run(&a.out, &["summary.md"], a.force || a.resume, true)?;
    for scenario in Scenario::ALL {
        let dir = a.out.join(scenario.name()).join("curves");
        let tasks = counts.get(&scenario).copied().unwrap_or(a.curves_tasks);
        let mut spec = ExperimentSpec::new(ExperimentKind::Curves, scenario, tasks, a.seed);
        spec.max_iter = a.max_iter.unwrap_or(spec.max_iter);
        let finished = a
            .resume
            .then(|| ExperimentResults::load(&results_path(&dir)).ok())
            .flatten()
            .filter(|r| {
                (
                    r.kind,
                    r.scenario.as_str(),
                    r.seed,
                    r.tasks,
                    r.max_iter,
                    r.start,
                    r.outcomes.len(),
                ) == (
                    spec.kind,
                    scenario.name(),
                    spec.seed,
                    tasks,
                    spec.max_iter,
                    spec.start,
                    tasks,
                ) && r.methods.is_none()
            });
        let s = match finished {
            Some(r) => crate::experiment::summarize(&r),
            None => run_one(&spec, &dir, None, (a.resume, a.force), a.quiet, format)?
                .expect("an unsharded run has a summary"),
        };
        let curves = ExperimentResults::load(&results_path(&dir))?;
        let scatter = crate::experiment::scatter_of(&curves)?;
        let sdir = a.out.join(scenario.name()).join("scatter");
        std::fs::create_dir_all(&sdir).with_context(|| format!("creating {}", sdir.display()))?;
        let (ss, files) = write_outputs(&sdir, &scatter, format)?;
        report(&ss, &files);
        md.push_str(&crate::experiment::summary_markdown(&s));
        md.push('\n');
        let _ = writeln!(
            models,
            "- {scenario}: `{}` — {}",
            s.model, s.model_provenance
        );
    }
    let _ = write!(md, "Models:\n{models}");
    let path = a.out.join("summary.md");
    crate::fs::write_atomic(&path, md.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

// `--protect-iters N|none`.
fn parse_protect_iters(text: &str) -> anyhow::Result<Option<usize>> {
    if text == "none" {
        return Ok(None);
    }
    text.parse::<usize>().map(Some).map_err(|_| {
        anyhow::anyhow!("--protect-iters {text:?}: want a number of iterations or \"none\"")
    })
}
