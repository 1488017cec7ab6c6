//! `task2morph train`: Task2Morph's online training of the task-to-morphology network over
//! seeded tasks, with a checkpoint after every task, `--resume`, and the training log (CSV, PNG)
//! beside the model.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::task::Scenario;
use crate::train::{
    AdmissionRule, StartProtection, TrainOptions, Trainer, UpdateMode, load_checkpoint,
    save_checkpoint, write_training_log,
};

/// Arguments of `train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Scenario: finger-reach, flip-box or rotate-plank.
    #[arg(long)]
    pub scenario: String,
    /// Training recipe: paper (Algorithm 1: online SGD, FIFO buffer of 100) or scale (rounds
    /// co-designed on both cores, two starts per task, an ensemble refitted with early stopping;
    /// docs/mapping.md).
    #[arg(long, default_value = "paper")]
    pub recipe: String,
    /// Number of training tasks (default: 150 paper, 1000 scale).
    #[arg(long)]
    pub tasks: Option<usize>,
    /// Ensemble members (scale recipe; default: 5).
    #[arg(long)]
    pub members: Option<usize>,
    /// Tasks co-designed at once from the same ensemble (scale recipe; default: 50).
    #[arg(long)]
    pub round: Option<usize>,
    /// Co-design starts per training task (scale recipe; default: 2).
    #[arg(long)]
    pub starts: Option<usize>,
    /// Seed of the task stream, control starts, weight init and minibatches.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The trained model file (JSON, written atomically); the log goes beside it.
    #[arg(long)]
    pub out: PathBuf,
    /// Write a checkpoint after every task into this directory.
    #[arg(long, value_name = "DIR")]
    pub checkpoint: Option<PathBuf>,
    /// Continue the run checkpointed in DIR (same settings), checkpointing there.
    #[arg(long, value_name = "DIR", conflicts_with = "checkpoint")]
    pub resume: Option<PathBuf>,
    /// Start a new run even though --checkpoint DIR already holds one (it is overwritten).
    #[arg(long, requires = "checkpoint")]
    pub force: bool,
    /// Update rule: regress (the paper), envelope (descend the control-optimal loss) or both.
    #[arg(long, default_value = "regress")]
    pub update: String,
    /// SGD learning rate of the regression steps (default: 0.05).
    #[arg(long)]
    pub lr: Option<f64>,
    /// SGD weight decay (default: 0.0005).
    #[arg(long)]
    pub weight_decay: Option<f64>,
    /// Warm-up tasks at P0 = 1 before predictions are used (default: 0).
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
    /// Which results enter the buffer: `scenario` (its threshold on the task term), `all`, or
    /// a threshold number on the scenario's task term (default: scenario; scale: every result
    /// under half its first-episode loss).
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
        let scenario = Scenario::from_name(&self.scenario)?;
        let mut o = TrainOptions::recipe(scenario, &self.recipe)?;
        o.tasks = self.tasks.unwrap_or(o.tasks);
        if let Some(sc) = &mut o.scale {
            sc.members = self.members.unwrap_or(sc.members);
            sc.round = self.round.unwrap_or(sc.round);
            sc.starts = self.starts.unwrap_or(sc.starts);
            // every admitted result is kept: the buffer grows with the tasks.
            o.capacity = o.tasks;
        } else if self.members.is_some() || self.round.is_some() || self.starts.is_some() {
            anyhow::bail!("--members, --round and --starts belong to --recipe scale");
        }
        o.seed = self.seed;
        o.update = self.update.parse::<UpdateMode>()?;
        o.lr = self.lr.unwrap_or(o.lr);
        o.weight_decay = self.weight_decay.unwrap_or(o.weight_decay);
        o.warmup = self.warmup.unwrap_or(o.warmup);
        o.alpha = self.alpha.unwrap_or(o.alpha);
        o.batch = self.batch.unwrap_or(o.batch);
        o.capacity = self.capacity.unwrap_or(o.capacity);
        o.hidden = self.hidden.clone().unwrap_or(o.hidden);
        o.max_iter = self.max_iter.unwrap_or(o.max_iter);
        o.envelope_lr = self.envelope_lr.unwrap_or(o.envelope_lr);
        let d = StartProtection::none();
        o.start = StartProtection {
            control_phase_iters: self.control_phase.unwrap_or(d.control_phase_iters),
            morph_scale: self.morph_scale.unwrap_or(d.morph_scale),
            protected_iters: d.protected_iters,
            two_starts: false,
        };
        if let Some(a) = &self.admission {
            o.admission = a.parse::<AdmissionRule>()?;
        }
        o.consolidate_epochs = self.consolidate.unwrap_or(o.consolidate_epochs);
        o.check()?;
        Ok(o)
    }
}

/// Runs `train`.
pub fn run(args: &TrainArgs) -> anyhow::Result<()> {
    let options = args.options()?;
    let scenario = options.scenario()?;
    let command = std::env::args()
        .map(|a| if a.contains(' ') { format!("{a:?}") } else { a })
        .collect::<Vec<_>>()
        .join(" ");
    // Fail now, not after the training, when the model, its log or a checkpoint cannot be
    // written.
    let (csv, png) = crate::train::log_paths(&args.out);
    for path in [&args.out, &csv, &png] {
        crate::fs::check_writable(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(dir) = &args.checkpoint
        && !args.force
        && crate::train::checkpoint_path(dir).exists()
    {
        anyhow::bail!(
            "{} already holds a checkpoint: --resume {} continues it, --force starts over",
            dir.display(),
            dir.display()
        );
    }
    if let Some(dir) = args.checkpoint.as_ref().or(args.resume.as_ref()) {
        crate::fs::check_dir_writable(dir)
            .with_context(|| format!("cannot write checkpoints into {}", dir.display()))?;
    }
    let (mut trainer, dir) = match &args.resume {
        Some(dir) => (
            load_checkpoint(dir, Some(&options))
                .with_context(|| format!("resuming from {}", dir.display()))?,
            Some(dir.clone()),
        ),
        None => (Trainer::new(options.clone())?, args.checkpoint.clone()),
    };
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(options.tasks as u64)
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
        if let Some(dir) = &dir {
            save_checkpoint(dir, &trainer)
                .with_context(|| format!("checkpointing into {}", dir.display()))?;
        }
        bar.set_message(msg);
        bar.set_position(trainer.next_task as u64);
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
    net.save(&args.out)?;
    let (csv, png) = write_training_log(&args.out, scenario, &trainer.log)?;
    let admitted = trainer.log.iter().filter(|r| r.admitted).count();
    eprintln!(
        "{scenario}: trained on {} ({admitted} admitted, mean final loss {:.4}); wrote {}, {} and {}",
        super::inputs::count(trainer.log.len(), "task"),
        trainer.log.iter().map(|r| r.final_loss).sum::<f64>() / trainer.log.len().max(1) as f64,
        args.out.display(),
        csv.display(),
        png.display()
    );
    Ok(())
}
