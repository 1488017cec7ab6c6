//! `task2morph train`: Task2Morph's online training of the task-to-morphology network over
//! seeded tasks, with a checkpoint after every task, `--resume`, and the training log (CSV, PNG and SVG)
//! beside the model.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::report::Formats;
use crate::task::Scenario;
use crate::train::{
    AdmissionRule, StartProtection, TrainOptions, Trainer, UpdateMode, checkpoint_settings,
    load_checkpoint, save_run_checkpoint, write_training_log,
};

/// Arguments of `train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Scenario (with --resume: the checkpoint's; the help lists the registry's names).
    #[arg(
        long,
        required_unless_present = "resume",
        help = super::registry_help::scenario("with --resume: the checkpoint's")
    )]
    pub scenario: Option<String>,
    /// Training recipe: paper (the default; Algorithm 1: online SGD, FIFO buffer of 100), scale
    /// (rounds co-designed on both cores, two starts per task, an ensemble refitted with early
    /// stopping) or objective (the bundled ensemble trained on its controls-only outcome: judged
    /// trust-region steps along the envelope gradient dL/dP; docs/mapping.md).
    #[arg(long)]
    pub recipe: Option<String>,
    /// Number of training tasks (default: 150 paper, 1000 scale, 150 objective).
    #[arg(long)]
    pub tasks: Option<usize>,
    /// Ensemble members (scale and objective recipes; default: 5).
    #[arg(long)]
    pub members: Option<usize>,
    /// Tasks co-designed at once from the same ensemble (scale recipe; default: 50; objective:
    /// tasks judged at once, 25).
    #[arg(long)]
    pub round: Option<usize>,
    /// The objective recipe's step length in the network's pre-sigmoid output space (default:
    /// 0.5; 0 judges only the prediction and P = 1).
    #[arg(long)]
    pub trust: Option<f64>,
    /// The objective recipe's control starts per candidate: each judged by the mean of its K
    /// controls-only runs, the envelope gradient averaged over them (default: 1).
    #[arg(long, value_name = "K")]
    pub judge_starts: Option<usize>,
    /// The objective recipe's passes over the training tasks: each later pass judges every task
    /// again from the refitted network and keeps the task's best target (default: 1).
    #[arg(long, value_name = "N")]
    pub passes: Option<usize>,
    /// The objective recipe's warm start: a model file of the scenario (default: its bundled
    /// model).
    #[arg(long, value_name = "FILE")]
    pub warm_start: Option<PathBuf>,
    /// Co-design starts per training task (scale recipe; default: 2).
    #[arg(long)]
    pub starts: Option<usize>,
    /// Seed of the task stream, control starts, weight init and minibatches (default: 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The trained model file (JSON, written atomically); the log goes beside it (with
    /// --resume: the checkpoint's).
    #[arg(long, required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Write a checkpoint after every task into this directory.
    #[arg(long, value_name = "DIR")]
    pub checkpoint: Option<PathBuf>,
    /// Continue the run checkpointed in DIR, checkpointing there: its settings and --out come
    /// from the checkpoint (a flag given must agree with it).
    #[arg(long, value_name = "DIR", conflicts_with = "checkpoint")]
    pub resume: Option<PathBuf>,
    /// The training figure's formats beside the model: png, svg or both (png,svg); PDF: convert
    /// the SVG.
    #[arg(long, value_name = "png,svg", default_value = "png,svg")]
    pub format: Formats,
    /// Overwrite an existing model file and its log, and start a new run even though the
    /// checkpoint directory (--checkpoint DIR, or OUT.checkpoint of an interrupted run) already
    /// holds one (it is overwritten).
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Update rule: regress (the default, the paper's), envelope (descend the control-optimal
    /// loss) or both.
    #[arg(long)]
    pub update: Option<String>,
    /// SGD learning rate of the regression steps (default: 0.05).
    #[arg(long)]
    pub lr: Option<f64>,
    /// SGD weight decay (default: 0.0005).
    #[arg(long)]
    pub weight_decay: Option<f64>,
    /// Warm-up tasks at P = 1 before predictions are used (default: 0).
    #[arg(long)]
    pub warmup: Option<usize>,
    /// Weight of the current iterate in the regression loss (default: 0.3).
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Replay minibatch size (default: 10).
    #[arg(long)]
    pub batch: Option<usize>,
    /// Experience buffer capacity (default: 100 paper; scale: every task).
    #[arg(long)]
    pub capacity: Option<usize>,
    /// Hidden layer sizes, comma separated (default: 32,32).
    #[arg(long, value_delimiter = ',')]
    pub hidden: Option<Vec<usize>>,
    /// L-BFGS-B iteration cap per task (default: 100, every scenario).
    #[arg(long)]
    pub max_iter: Option<usize>,
    /// SGD learning rate of the envelope steps (default: 0.05).
    #[arg(long)]
    pub envelope_lr: Option<f64>,
    /// Controls-only iterations before the joint phase of runs from a prediction (default: 0).
    #[arg(long)]
    pub control_phase: Option<usize>,
    /// Morphology scale of the joint phase of runs from a prediction (default: 1, unscaled).
    #[arg(long)]
    pub morph_scale: Option<f64>,
    /// Which results enter the buffer: `scenario` (its threshold on the task term), `all`, a
    /// threshold number on the scenario's task term, or `relative:F` (final loss at most F ×
    /// first-episode loss) (default: scenario; scale: every result under half its first-episode
    /// loss).
    #[arg(long, allow_hyphen_values = true)]
    pub admission: Option<String>,
    /// After the last task, this many epochs of minibatch SGD over the experience buffer
    /// (default: 0, none).
    #[arg(long)]
    pub consolidate: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl TrainArgs {
    /// The training settings these arguments give (defaults per scenario).
    pub fn options(&self) -> anyhow::Result<TrainOptions> {
        let name = self
            .scenario
            .as_deref()
            .context("--scenario is required (or --resume DIR)")?;
        let scenario = Scenario::from_name(name)?;
        let recipe = TrainOptions::recipe(scenario, self.recipe.as_deref().unwrap_or("paper"))?;
        self.apply(recipe, true)
    }

    /// The settings of a resumed run: the checkpoint's `saved` ones with the flags given on
    /// top (a flag that differs from the checkpoint is refused when the checkpoint is loaded).
    pub fn resumed_options(&self, saved: &TrainOptions) -> anyhow::Result<TrainOptions> {
        let mut o = saved.clone();
        if let Some(name) = &self.scenario {
            o.scenario = Scenario::from_name(name)?.name().to_string();
        }
        if let Some(r) = &self.recipe {
            let given = TrainOptions::recipe(o.scenario()?, r)?;
            anyhow::ensure!(
                given.recipe_name() == saved.recipe_name(),
                "`recipe` {} given, {} in the checkpoint",
                given.recipe_name(),
                saved.recipe_name()
            );
        }
        self.apply(o, false)
    }

    // the flags given on top of `o` (a recipe for a new run, a checkpoint's settings for a
    // resumed one, where only the flags given count).
    fn apply(&self, mut o: TrainOptions, fresh: bool) -> anyhow::Result<TrainOptions> {
        o.tasks = self.tasks.unwrap_or(o.tasks);
        if let Some(sc) = &mut o.scale {
            sc.members = self.members.unwrap_or(sc.members);
            sc.round = self.round.unwrap_or(sc.round);
            sc.starts = self.starts.unwrap_or(sc.starts);
            // every admitted result is kept: the buffer grows with the tasks.
            if fresh || self.tasks.is_some() {
                o.capacity = o.tasks;
            }
        } else if let Some(ob) = &mut o.objective {
            ob.members = self.members.unwrap_or(ob.members);
            ob.round = self.round.unwrap_or(ob.round);
            ob.trust = self.trust.unwrap_or(ob.trust);
            ob.judge_starts = self.judge_starts.unwrap_or(ob.judge_starts);
            ob.passes = self.passes.unwrap_or(ob.passes);
            if let Some(file) = &self.warm_start {
                o.warm_start = Some(
                    std::path::absolute(file)
                        .with_context(|| format!("--warm-start {}", file.display()))?,
                );
            }
            anyhow::ensure!(self.starts.is_none(), "--starts belongs to --recipe scale");
            // every task's target is kept: the buffer grows with the tasks.
            if fresh || self.tasks.is_some() {
                o.capacity = o.tasks;
            }
        } else if self.members.is_some() || self.round.is_some() || self.starts.is_some() {
            anyhow::bail!(
                "--members and --round belong to --recipe scale or objective, --starts to scale"
            );
        }
        if o.objective.is_none()
            && (self.trust.is_some()
                || self.judge_starts.is_some()
                || self.passes.is_some()
                || self.warm_start.is_some())
        {
            anyhow::bail!(
                "--trust, --judge-starts, --passes and --warm-start belong to --recipe objective"
            );
        }
        o.seed = self.seed.unwrap_or(o.seed);
        if let Some(u) = &self.update {
            o.update = u.parse::<UpdateMode>()?;
        }
        o.lr = self.lr.unwrap_or(o.lr);
        o.weight_decay = self.weight_decay.unwrap_or(o.weight_decay);
        o.warmup = self.warmup.unwrap_or(o.warmup);
        o.alpha = self.alpha.unwrap_or(o.alpha);
        o.batch = self.batch.unwrap_or(o.batch);
        o.capacity = self.capacity.unwrap_or(o.capacity);
        o.hidden = self.hidden.clone().unwrap_or(o.hidden);
        o.max_iter = self.max_iter.unwrap_or(o.max_iter);
        o.envelope_lr = self.envelope_lr.unwrap_or(o.envelope_lr);
        // a new run's co-designs are unprotected unless asked (training explores P).
        let base = if fresh {
            StartProtection::none()
        } else {
            o.start
        };
        o.start = StartProtection {
            control_phase_iters: self.control_phase.unwrap_or(base.control_phase_iters),
            morph_scale: self.morph_scale.unwrap_or(base.morph_scale),
            ..base
        };
        if let Some(a) = &self.admission {
            o.admission = a.parse::<AdmissionRule>()?;
        }
        o.consolidate_epochs = self.consolidate.unwrap_or(o.consolidate_epochs);
        o.check()?;
        Ok(o)
    }
}

/// Where a run without `--checkpoint` writes its checkpoint when Ctrl-C stops it:
/// `OUT.checkpoint` beside the model file.
pub(crate) fn interrupt_checkpoint_dir(out: &Path) -> PathBuf {
    out.with_extension("checkpoint")
}

// the settings, model file and trainer of a run: a new one, or the one checkpointed in
// --resume DIR (its settings and --out unless given, and then they must agree).
fn start(args: &TrainArgs) -> anyhow::Result<(TrainOptions, PathBuf, Trainer)> {
    let Some(dir) = &args.resume else {
        let out = args
            .out
            .clone()
            .context("--out is required (or --resume DIR)")?;
        let options = args.options()?;
        return Ok((options.clone(), out, Trainer::new(options)?));
    };
    let resuming = || format!("resuming from {}", dir.display());
    let (saved, saved_out) = checkpoint_settings(dir).with_context(resuming)?;
    let out = match (&args.out, saved_out) {
        (Some(given), Some(saved)) => {
            let abs =
                std::path::absolute(given).with_context(|| format!("--out {}", given.display()))?;
            anyhow::ensure!(
                abs == saved,
                "resuming from {}: `--out` {} given, {} in the checkpoint",
                dir.display(),
                given.display(),
                saved.display()
            );
            given.clone()
        }
        (Some(given), None) => given.clone(),
        (None, Some(saved)) => saved,
        (None, None) => anyhow::bail!(
            "resuming from {}: its checkpoint does not record the model file; give --out",
            dir.display()
        ),
    };
    let options = args.resumed_options(&saved).with_context(resuming)?;
    let trainer = load_checkpoint(dir, Some(&options)).with_context(resuming)?;
    Ok((options, out, trainer))
}

/// Runs `train`.
pub(crate) fn run(args: &TrainArgs) -> anyhow::Result<()> {
    let (options, out, mut trainer) = start(args)?;
    let scenario = options.scenario()?;
    let command = super::result_file::command_line();
    let interrupt_dir = interrupt_checkpoint_dir(&out);
    check_outputs(args, &out, &interrupt_dir)?;
    let dir = args.checkpoint.clone().or_else(|| args.resume.clone());
    super::interrupt::install()?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(options.judged_tasks() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] task {pos}/{len} {msg}")
            .context("progress bar template")?
            .progress_chars("=> "),
    );
    bar.set_position(trainer.next_task as u64);
    while !trainer.is_done() {
        let row = trainer.step()?;
        let (buffer_len, last_loss) = (row.buffer_len, row.final_loss);
        let msg = progress_message(&trainer, &options, buffer_len, last_loss);
        if let Some(dir) = &dir {
            save_run_checkpoint(dir, &trainer, Some(&out))
                .with_context(|| format!("checkpointing into {}", dir.display()))?;
        }
        bar.set_message(msg);
        bar.set_position(trainer.next_task as u64);
        if super::interrupt::requested() && !trainer.is_done() {
            bar.finish_and_clear();
            return Err(interrupted(
                &trainer,
                dir.as_deref(),
                &interrupt_dir,
                &out,
                (scenario, args.format),
            ));
        }
    }
    bar.finish_and_clear();
    if let Some(mse) = trainer.consolidate()?
        && options.consolidate_epochs > 0
    {
        eprintln!(
            "consolidated over {} buffered designs ({} epochs): buffer MSE {mse:.4}",
            trainer.buffer.len(),
            options.consolidate_epochs
        );
    }
    let net = trainer.finished_net(&command);
    net.save(&out)?;
    let (csv, figures) = write_training_log(&out, scenario, &trainer.log, args.format, false)?;
    let admitted = trainer.log.iter().filter(|r| r.admitted).count();
    eprintln!(
        "{scenario}: trained on {} ({admitted} admitted, mean final loss {:.4}); wrote {}, {}{}",
        super::inputs::count(trainer.log.len(), "task"),
        trainer.log.iter().map(|r| r.final_loss).sum::<f64>() / trainer.log.len().max(1) as f64,
        out.display(),
        csv.display(),
        and_files(&figures)
    );
    Ok(())
}

// Fails now, not after the training, when a checkpoint would be replaced without `--force`, or
// the model, its log or a checkpoint cannot be written, or would replace a previous run's (a
// resumed run writes its own).
fn check_outputs(args: &TrainArgs, out: &Path, interrupt_dir: &Path) -> anyhow::Result<()> {
    let new_dir = match (&args.resume, &args.checkpoint) {
        (Some(_), _) => None,
        (None, Some(dir)) => Some(dir.as_path()),
        (None, None) => Some(interrupt_dir),
    };
    if let Some(dir) = new_dir
        && !args.force
        && crate::train::checkpoint_path(dir).exists()
    {
        anyhow::bail!(
            "{} already holds a checkpoint: --resume {} continues it, --force starts over",
            dir.display(),
            dir.display()
        );
    }
    let (csv, png) = crate::train::log_paths(out);
    let plots = args.format.paths(&png);
    let mut outputs = vec![("--out", out), ("the training log", csv.as_path())];
    outputs.extend(plots.iter().map(|p| ("the training plot", p.as_path())));
    super::overwrite::check_outputs(&outputs, args.force || args.resume.is_some())?;
    if let Some(dir) = args.checkpoint.as_ref().or(args.resume.as_ref()) {
        crate::fs::check_dir_writable(dir)
            .with_context(|| format!("cannot write checkpoints into {}", dir.display()))?;
    }
    Ok(())
}

// The progress bar's message after a task: the buffer, the last and mean final losses and the
// last fit's held-out error.
fn progress_message(
    trainer: &Trainer,
    options: &TrainOptions,
    buffer_len: usize,
    last_loss: f64,
) -> String {
    let mean_loss =
        trainer.log.iter().map(|r| r.final_loss).sum::<f64>() / trainer.log.len() as f64;
    let mut msg = format!(
        "buffer {buffer_len}/{} last loss {last_loss:.4} mean {mean_loss:.4}",
        options.capacity,
    );
    if let Some(fit) = trainer.fits.last() {
        let held: Vec<f64> = fit.iter().filter_map(|m| m.holdout_mse).collect();
        msg.push_str(&format!(
            " held-out MSE {:.4}",
            held.iter().sum::<f64>() / held.len().max(1) as f64
        ));
    }
    msg
}

// what a run stopped by Ctrl-C writes: the checkpoint (into its checkpoint directory, or
// `fallback` when it has none) and the log so far; the message says how to continue.
fn interrupted(
    trainer: &Trainer,
    dir: Option<&Path>,
    fallback: &Path,
    out: &Path,
    (scenario, format): (Scenario, Formats),
) -> anyhow::Error {
    let dir = dir.unwrap_or(fallback);
    if let Err(e) = save_run_checkpoint(dir, trainer, Some(out)) {
        return anyhow::Error::new(e).context(format!("checkpointing into {}", dir.display()));
    }
    let (csv, figures) = match write_training_log(out, scenario, &trainer.log, format, true) {
        Ok(paths) => paths,
        Err(e) => return anyhow::Error::new(e).context("writing the training log"),
    };
    super::interrupt::Interrupted {
        what: format!(
            "stopped after task {} of {}; wrote {} (`task2morph train --resume {}` continues), \
             {}{}",
            trainer.next_task,
            trainer.options.judged_tasks(),
            crate::train::checkpoint_path(dir).display(),
            dir.display(),
            csv.display(),
            and_files(&figures)
        ),
    }
    .into()
}

// ", a and b" or " and a" for the figure files after a first file.
fn and_files(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    match names.split_last() {
        None => String::new(),
        Some((last, [])) => format!(" and {last}"),
        Some((last, rest)) => format!(", {} and {last}", rest.join(", ")),
    }
}
