//! `task2morph design`: a co-design run (any of the five methods) written to a JSON file, with
//! its per-episode table (CSV) and loss plot (PNG) beside it.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::inputs::{load_task, parse_morph};
use super::result_file::{
    ResultFile, RunSpec, absolute, command_line, file_hash, recorded_control_spec, scene_spec,
};
use crate::morph::NUM_PARAMS;
use crate::report::{EpisodeLog, Formats, write_loss_plot};
use crate::task::check_task_design;
use crate::task::{
    CancelFlag, CodesignOptions, CodesignResult, ControlInit, EpisodeObserver, EpisodeRecord,
    FanOut, Method, Task, codesign_run,
};

/// The default `--seed`: the seeded uniform start `uniform:1` (see `--seed`).
pub(crate) const DEFAULT_SEED: u64 = 1;

/// Arguments of `design`.
#[derive(Clone, Debug, Args)]
pub struct DesignArgs {
    /// Scenario (the help lists the registry's names: `registry_help`).
    #[arg(long, required_unless_present = "from", help = super::registry_help::scenario("`task2morph scenarios` lists them"))]
    pub scenario: Option<String>,
    /// Re-run the run recorded in this result file of `design --out` (its scenario, task, scene,
    /// method, control start, budget and seed); the scene must be unchanged.
    #[arg(
        long,
        value_name = "RESULT",
        conflicts_with_all = ["scenario", "task", "method", "model", "init_morph", "max_iter", "seed", "controls", "scene", "object"]
    )]
    pub from: Option<PathBuf>,
    /// Task features, comma separated; default: the fixed test task.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::inputs::number)]
    pub task: Option<Vec<f64>>,
    /// task2morph (co-design from the network's prediction: a protected joint start and a
    /// controls-only start side by side, the lower kept), task2morph-f (controls only, P frozen
    /// at the prediction), diffhand (co-design from P = 1), diffhand-f (P frozen at 1) or
    /// schedule-p1 (task2morph's schedule from P = 1).
    #[arg(long, default_value = "diffhand")]
    pub method: String,
    /// The schedule of a task2morph or schedule-p1 run: two-starts (both starts at the
    /// prediction) or cross (the joint start from P = 1, the controls-only start at the
    /// prediction). Default: the scenario's (`task2morph scenarios` lists it).
    #[arg(long)]
    pub schedule: Option<String>,
    /// The task-to-morphology model of the task2morph methods (default: the bundled one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Initial (diffhand) or frozen (diffhand-f) morphology, 9 values; default all ones.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::inputs::number)]
    pub init_morph: Option<Vec<f64>>,
    /// Maximum L-BFGS-B iterations (default: the scenario's design budget).
    #[arg(long, help = super::registry_help::max_iter("Maximum L-BFGS-B iterations"))]
    pub max_iter: Option<usize>,
    /// Control initialisation seed: 0 = zeros, otherwise uniform in [-0.5, 0.5]. The default
    /// is 1, not zeros: from zero controls the Flip Box finger starts on a plateau (the flip
    /// term has no gradient until the finger touches the box).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Controls a (overrides --seed): zeros, uniform:SEED or a JSON file.
    #[arg(long)]
    pub controls: Option<String>,
    /// A scene file replacing the embedded one.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// A convex OBJ mesh replacing the scene's movable object (Flip Box's box) on the same
    /// joint, fitted into the object's box (the task's size features); it must be closed,
    /// outward oriented and convex.
    #[arg(long, value_name = "FILE.obj")]
    pub object: Option<PathBuf>,
    /// Output JSON file (written atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite the files of a previous run (--out, its report files, the --save recording, the
    /// --video).
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Skip the per-episode table (`<out>.episodes.csv`) and the loss plot (`<out>.loss.png`,
    /// `<out>.loss.svg`) written beside the JSON file.
    #[arg(long)]
    pub no_report: bool,
    /// The loss plot's formats: png, svg or both (png,svg); PDF: convert the SVG.
    #[arg(long, value_name = "png,svg", default_value = "png,svg")]
    pub format: Formats,
    /// Save a Rerun recording of the run to this `.rrd` file.
    #[cfg(feature = "rerun")]
    #[arg(long, conflicts_with_all = ["spawn", "connect"])]
    pub save: Option<PathBuf>,
    /// Also write the best rollout as a looping animated GIF to this file, for slides: the
    /// studio's view of it (finger, objects, contacts with forces, fingertip trail), one camera
    /// framing the whole rollout, in real time.
    #[cfg(feature = "studio")]
    #[arg(long, value_name = "FILE.gif")]
    pub video: Option<PathBuf>,
    /// The video's size in pixels.
    #[cfg(feature = "studio")]
    #[arg(long, value_name = "WIDTHxHEIGHT", default_value_t = crate::studio::video::DEFAULT_VIDEO_SIZE, requires = "video")]
    pub video_size: crate::studio::video::VideoSize,
    /// Stream the run to a newly spawned Rerun viewer (`rerun` on PATH).
    #[cfg(feature = "rerun")]
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// Stream the run to a running Rerun viewer at ADDR (`host:port` or a `rerun+http://` URL).
    #[cfg(feature = "rerun")]
    #[arg(long, value_name = "ADDR")]
    pub connect: Option<String>,
}

// the progress bar observer.
struct Progress {
    bar: ProgressBar,
    best: f64,
}

impl EpisodeObserver for Progress {
    fn on_episode(&mut self, _task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.best = self.best.min(ep.loss);
        self.bar.set_message(format!(
            "episode {} loss {:.4} best {:.4}",
            ep.index + 1,
            ep.loss,
            self.best
        ));
        ControlFlow::Continue(())
    }
    fn on_iteration(&mut self, iteration: usize, _loss: f64, _episodes: usize) -> ControlFlow<()> {
        self.bar.set_position(iteration as u64);
        ControlFlow::Continue(())
    }
}

/// What a `design` run produced.
#[derive(Debug)]
pub(crate) struct DesignOutcome {
    /// The co-design result (also written to `--out`).
    pub result: CodesignResult,
    /// The files written, as a readable list.
    pub written: String,
    /// The design check's warnings on the best design (also the result file's `warnings`).
    pub warnings: Vec<String>,
}

/// Runs `design` and prints its one-line summary.
pub(crate) fn run(args: &DesignArgs) -> anyhow::Result<()> {
    let DesignOutcome {
        result,
        written,
        warnings,
    } = execute(args)?;
    let failed = match result.failed_episodes {
        0 => String::new(),
        n => format!(" ({n} failed, backed off)"),
    };
    eprintln!(
        "{} {}: loss {:.4} -> {:.4} ({:.1}% lower), {} episodes{failed}, {} iterations, {} ({:.2} s); wrote {}",
        result.scenario,
        result.method,
        result.initial_loss,
        result.loss,
        100.0 * result.reduction(),
        result.episodes,
        result.iterations,
        result.stop_message,
        result.wall_time_s,
        written
    );
    for w in &warnings {
        eprintln!("warning: the best design: {w}");
    }
    Ok(())
}

/// A `design` run set up from its arguments and checked, before it runs: the task, the
/// co-design options, the network's prediction (task2morph methods) and the run description of
/// the result file. The `design` command adds the progress bar, the report files, the Rerun recorder and
/// Ctrl-C; a language binding adds its own observer ([`Prepared::run`]).
#[derive(Debug)]
pub struct Prepared {
    /// The task.
    pub task: Task,
    /// The co-design options (method, P_start, controls, budget).
    pub options: CodesignOptions,
    /// The model that gave P_pred (task2morph methods): its file or bundled name.
    pub model: Option<String>,
    /// The prediction P_pred ± spread and the ensemble's size (task2morph methods).
    pub prediction: Option<([f64; NUM_PARAMS], [f64; NUM_PARAMS], usize)>,
    /// How the run was made (the result file's `run`).
    pub run: RunSpec,
}

/// Sets up the run of `args` (resolving `--from`), checking every input; writes nothing.
pub fn prepare_design(args: &DesignArgs) -> anyhow::Result<Prepared> {
    let resolved;
    let args = match &args.from {
        Some(path) => {
            resolved = from_result(args, path)?;
            &resolved
        }
        None => args,
    };
    let scenario = args
        .scenario
        .as_deref()
        .context("--scenario is required (or --from RESULT)")?;
    let task = load_task(scenario, &args.task, &args.scene, &args.object)?;
    let scene = scene_spec(task.scenario, args.scene.as_deref())?;
    let method: Method = args.method.parse()?;
    let mut options = CodesignOptions::for_scenario(method, task.scenario);
    if let Some(name) = &args.schedule {
        options.joint_from_one = design_schedule(name, method)?;
    }
    options.init_morph = args
        .init_morph
        .as_deref()
        .map(|v| parse_morph("--init-morph", v))
        .transpose()?;
    if let Some(p) = &options.init_morph {
        // Out of bounds is an error, as for `eval --morph`, not silently projected.
        task.bounds
            .check(p)
            .with_context(|| format!("--init-morph for {}", task.scenario))?;
    }
    let mut model = None;
    let mut prediction = None;
    if method.uses_network() {
        if options.init_morph.is_some() {
            anyhow::bail!(
                "--init-morph cannot be combined with --method {}: the network gives the start (P_pred)",
                method.name()
            );
        }
        let (net, name) = crate::net::model_for(task.scenario, args.model.as_deref())?;
        let (p, spread) = net.predict_spread(&task.features)?;
        options.init_morph = Some(p);
        prediction = Some((p, spread, net.num_members()));
        model = Some(name);
    } else if args.model.is_some() {
        anyhow::bail!(
            "--model is used by the task2morph methods only, not by {}",
            method.name()
        );
    }
    let max_iter = args
        .max_iter
        .unwrap_or_else(|| crate::task::default_max_iter(task.scenario));
    options.lbfgsb.max_iter = max_iter;
    options.controls = match &args.controls {
        Some(c) => c.parse()?,
        None if args.seed == 0 => ControlInit::Zeros,
        None => ControlInit::Uniform(args.seed),
    };
    let run = RunSpec {
        command: command_line(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene,
        controls: recorded_control_spec(&options.controls)?,
        seed: args.seed,
        max_iter,
        init_morph: args
            .init_morph
            .as_deref()
            .map(|v| parse_morph("--init-morph", v))
            .transpose()?,
        model_file: args.model.as_deref().map(absolute).transpose()?,
        object_file: args.object.as_deref().map(absolute).transpose()?,
        object_hash: args.object.as_deref().map(file_hash).transpose()?,
        schedule: options
            .two_starts
            .then(|| crate::train::two_start_schedule(options.joint_from_one).to_string()),
    };
    Ok(Prepared {
        task,
        options,
        model,
        prediction,
        run,
    })
}

impl Prepared {
    /// Runs the co-design ([`codesign_run`]) with `observer` watching; the result names the
    /// model and the prediction's spread.
    pub fn run(&self, observer: &mut dyn EpisodeObserver) -> anyhow::Result<CodesignResult> {
        let mut result = codesign_run(&self.task, &self.options, observer)?;
        result.model = self.model.clone();
        result.prediction_spread = self.prediction.map(|(_, s, _)| s);
        Ok(result)
    }

    /// The text of the result file (`design --out`) of `result`: its fields, the design
    /// check's `warnings` on its best design and, under `run`, how to make it again.
    pub fn result_json(&self, result: &CodesignResult) -> anyhow::Result<String> {
        Ok(serde_json::to_string_pretty(&ResultOut {
            result,
            warnings: self.warnings(&result.best_morph)?,
            run: &self.run,
        })?)
    }

    /// The design check's warnings on design `p` of the task, one line each.
    pub fn warnings(&self, p: &[f64; NUM_PARAMS]) -> anyhow::Result<Vec<String>> {
        Ok(check_task_design(&self.task, p)
            .context("the design check")?
            .iter()
            .map(ToString::to_string)
            .collect())
    }
}

/// Runs `design` without printing: the co-design run, its JSON file and (unless
/// `--no-report`) the per-episode table and loss plot. `task2morph bench` times this.
pub(crate) fn execute(args: &DesignArgs) -> anyhow::Result<DesignOutcome> {
    let prepared = prepare_design(args)?;
    if let Some((p, spread, members)) = &prepared.prediction {
        eprintln!("{}", prediction_line(p, spread, *members));
    }
    let task = &prepared.task;
    let max_iter = prepared.run.max_iter;
    let start = prepared.options.init_morph.unwrap_or([1.0; NUM_PARAMS]);
    for w in prepared.warnings(&start)? {
        eprintln!("warning: the start design: {w}");
    }
    // Fail now, not after the run, when the result cannot be written or would replace a
    // previous run's.
    let outputs = output_files(args);
    let outputs: Vec<(&str, &Path)> = outputs.iter().map(|(n, p)| (*n, p.as_path())).collect();
    super::overwrite::check_outputs(&outputs, args.force)?;
    let mut progress = Progress {
        bar: progress_bar(args.quiet, max_iter)?,
        best: f64::INFINITY,
    };
    let mut log = (!args.no_report).then(|| EpisodeLog::new(task.scenario));
    #[cfg(feature = "rerun")]
    let mut recorder = open_recorder(args)?.map(crate::record::RunRecorder::new);
    // Ctrl-C stops the run at the next episode; the best so far is written below.
    let mut cancel = CancelFlag::from_shared(super::interrupt::install()?);
    let mut observers = FanOut::new().with(&mut progress).with(&mut cancel);
    if let Some(l) = &mut log {
        observers.push(l);
    }
    #[cfg(feature = "rerun")]
    if let Some(r) = &mut recorder {
        observers.push(r);
    }
    let mut result = prepared.run(&mut observers)?;
    drop(observers);
    if super::interrupt::requested() {
        // (the run's own words name an observer: here it was Ctrl-C)
        result.stop_message = "interrupted by Ctrl-C at an episode boundary".into();
    }
    progress.bar.finish_and_clear();
    #[cfg(feature = "rerun")]
    if let Some(r) = recorder {
        r.finish(task).context("writing the Rerun recording")?;
    }
    let text = prepared.result_json(&result)?;
    crate::fs::write_atomic(&args.out, text.as_bytes())
        .with_context(|| format!("writing {}", args.out.display()))?;
    let written = write_reports(args, task, &result, log.as_ref())?;
    if super::interrupt::requested() {
        return Err(super::interrupt::Interrupted::best_so_far(&written).into());
    }
    let warnings = prepared.warnings(&result.best_morph)?;
    Ok(DesignOutcome {
        result,
        written,
        warnings,
    })
}

// The iteration bar of a run of `max_iter` iterations (hidden with `--quiet`).
fn progress_bar(quiet: bool, max_iter: usize) -> anyhow::Result<ProgressBar> {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(max_iter as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} it {msg}")
            .context("progress bar template")?
            .progress_chars("=> "),
    );
    Ok(bar)
}

// The files beside the result (the per-episode table and loss plot, the video) written, and
// what was written as words: the result file first.
fn write_reports(
    args: &DesignArgs,
    task: &Task,
    result: &CodesignResult,
    log: Option<&EpisodeLog>,
) -> anyhow::Result<String> {
    // (the task draws the video, a studio feature)
    #[cfg(not(feature = "studio"))]
    let _ = task;
    let mut written = args.out.display().to_string();
    if let Some(log) = log {
        let (csv, png) = report_paths(&args.out);
        log.write_csv(&csv)?;
        let mut title = plot_title(result);
        if super::interrupt::requested() {
            title.push_str(" (interrupted: stopped by Ctrl-C)");
        }
        written = format!("{written}, {}", csv.display());
        for f in write_loss_plot(&png, args.format, &title, log)? {
            written = format!("{written}, {}", f.display());
        }
    }
    #[cfg(feature = "rerun")]
    if let Some(rrd) = &args.save {
        written = format!("{written}, and the recording {}", rrd.display());
    }
    #[cfg(feature = "studio")]
    if let Some(video) = &args.video {
        let v = crate::studio::video::write_rollout_video(
            video,
            task,
            &result.best_controls,
            &result.best_morph,
            args.video_size,
        )?;
        written = format!(
            "{written}, the video {} ({} frames, {:.2} s, {})",
            v.path.display(),
            v.frames,
            v.seconds,
            v.size
        );
    }
    Ok(written)
}

// the result file: the co-design result and, under `run`, how to make it again.
#[derive(serde::Serialize)]
struct ResultOut<'a> {
    #[serde(flatten)]
    result: &'a CodesignResult,
    warnings: Vec<String>,
    run: &'a RunSpec,
}

// `--schedule NAME` for `method`: whether its joint start begins from P = 1 (`cross`).
fn design_schedule(name: &str, method: Method) -> anyhow::Result<bool> {
    use crate::train::{CROSS, TWO_STARTS};
    anyhow::ensure!(
        method.uses_schedule(),
        "--schedule applies to --method task2morph or schedule-p1, not {}",
        method.name()
    );
    match name.trim().to_ascii_lowercase().as_str() {
        TWO_STARTS => Ok(false),
        CROSS => Ok(true),
        _ => anyhow::bail!("--schedule {name:?}: want {TWO_STARTS} or {CROSS}"),
    }
}

// the arguments of the run recorded in the result file `path`, writing to `args`' outputs.
fn from_result(args: &DesignArgs, path: &Path) -> anyhow::Result<DesignArgs> {
    let r = ResultFile::read(path)?;
    let recorded_schedule = r.recorded_schedule();
    let run = r.run.with_context(|| {
        format!(
            "{} records no run settings (written by an older version); re-run it with its flags",
            path.display()
        )
    })?;
    let scenario = crate::task::Scenario::from_name(&r.scenario)
        .with_context(|| format!("result file {}", path.display()))?;
    let files = run.recorded_files(scenario, path)?;
    let schedule = run.schedule.clone().or(recorded_schedule);
    Ok(DesignArgs {
        scenario: Some(r.scenario),
        task: Some(r.task),
        method: r.method,
        model: files.model,
        init_morph: run.init_morph.map(|p| p.to_vec()),
        max_iter: Some(run.max_iter),
        seed: run.seed,
        controls: Some(files.controls),
        scene: files.scene,
        object: files.object,
        schedule,
        from: None,
        ..args.clone()
    })
}

// the loss plot's title: the run's losses and episodes (and, for two starts, which was kept;
// the plot dims the other).
fn plot_title(r: &CodesignResult) -> String {
    let kept = match r.starts.iter().find(|s| s.kept) {
        Some(s) => format!(" of {} starts, {} kept", r.starts.len(), s.name),
        None => String::new(),
    };
    format!(
        "{} {}: loss {:.4} -> {:.4} in {} episodes{kept}",
        r.scenario, r.method, r.initial_loss, r.loss, r.episodes
    )
}

/// The prediction as one line: each component with the ensemble's spread ("P0 = 1.234 ±
/// 0.056, …"), or without it for a single network.
pub(crate) fn prediction_line(p: &[f64; 9], spread: &[f64; 9], members: usize) -> String {
    let parts: Vec<String> = p
        .iter()
        .zip(spread)
        .map(|(v, s)| {
            if members > 1 {
                format!("{v:.3} ± {s:.3}")
            } else {
                format!("{v:.3}")
            }
        })
        .collect();
    let what = if members > 1 {
        format!("ensemble of {members}, mean ± spread")
    } else {
        "one network, no spread".to_string()
    };
    format!("predicted P ({what}): {}", parts.join(", "))
}

// the Rerun recorder of `--save`, `--spawn` or `--connect`, if one was asked for.
#[cfg(feature = "rerun")]
fn open_recorder(args: &DesignArgs) -> anyhow::Result<Option<crate::record::Recorder>> {
    // the recording's folder is made as --out's is (checked before the run).
    if let Some(dir) = args.save.as_deref().and_then(Path::parent)
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let sink =
        crate::record::Sink::from_options(args.save.clone(), args.spawn, args.connect.clone());
    sink.map(|sink| crate::record::Recorder::open(&sink).with_context(|| sink.to_string()))
        .transpose()
}

// the files a run writes, each with what names it: --out, its report files (unless
// --no-report), the --save recording.
fn output_files(args: &DesignArgs) -> Vec<(&'static str, PathBuf)> {
    let mut files = vec![("--out", args.out.clone())];
    if !args.no_report {
        let (csv, png) = report_paths(&args.out);
        files.push(("the episode table", csv));
        files.extend(
            args.format
                .paths(&png)
                .into_iter()
                .map(|p| ("the loss plot", p)),
        );
    }
    #[cfg(feature = "rerun")]
    files.extend(args.save.clone().map(|p| ("--save", p)));
    #[cfg(feature = "studio")]
    files.extend(args.video.clone().map(|p| ("--video", p)));
    files
}

/// The per-episode CSV and the loss plot beside a result file: `run.json` gives
/// `run.episodes.csv` and `run.loss.png`.
pub(crate) fn report_paths(out: &Path) -> (PathBuf, PathBuf) {
    (
        out.with_extension("episodes.csv"),
        out.with_extension("loss.png"),
    )
}
