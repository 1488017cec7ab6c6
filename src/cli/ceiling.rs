//! `task2morph experiment ceiling`: the best fixed P per validation task against P = 1 under
//! Fig. 5's protocol (docs/mapping.md, "The ceiling of a fixed-P mapping").

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::experiment::{CeilingResults, CeilingSpec, ROWS_FILE, rows_path, run_ceiling};
use crate::experiment::{CeilingSummary, Comparison, write_ceiling};
use crate::task::Scenario;

/// Arguments of `ceiling`.
#[derive(Debug, Args)]
pub struct CeilingArgs {
    /// Scenario (the help lists the registry's names).
    #[arg(long, help = super::registry_help::scenario("`task2morph scenarios` lists them"))]
    pub scenario: String,
    /// Number of validation tasks.
    #[arg(long, default_value_t = 30)]
    pub tasks: usize,
    /// Seed of the task stream: 1 or 2 (validation; 3, the held-out test stream, is refused).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// P starts of the search: 1 is P = 1 alone, 2 adds the bundled prediction, more add
    /// random points of the box.
    #[arg(long, default_value_t = 3)]
    pub starts: usize,
    /// Trial steps of each start's descent (each a controls-only run).
    #[arg(long, default_value_t = 4)]
    pub steps: usize,
    /// Control starts over which the best P and P = 1 are judged (the first is Fig. 5's).
    #[arg(long, default_value_t = 4)]
    pub control_starts: usize,
    /// L-BFGS-B iteration cap of every controls-only run (default: the scenario's design budget).
    #[arg(long)]
    pub max_iter: Option<usize>,
    /// The task-to-morphology model of the prediction start (default: the bundled one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Continue a killed run in the same directory (skips the tasks already done).
    #[arg(long)]
    pub resume: bool,
    /// Overwrite a previous run's files in --out.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

// the spec of a command line, checked.
fn spec_of(a: &CeilingArgs) -> anyhow::Result<CeilingSpec> {
    let scenario = Scenario::from_name(&a.scenario)?;
    let mut spec = CeilingSpec::new(scenario, a.tasks, a.seed);
    spec.max_iter = a.max_iter.unwrap_or(spec.max_iter);
    spec.starts = a.starts;
    spec.steps = a.steps;
    spec.control_starts = a.control_starts;
    spec.check()?;
    Ok(spec)
}

// "62% [44, 77] of 30 tasks, mean difference −12.3 [−20.1, −5.2]".
fn comparison_words(c: &Comparison) -> String {
    format!(
        "{:.0}% [{:.0}, {:.0}] of {} tasks, mean difference {:.1} [{:.1}, {:.1}], mean gain {:.1}%",
        100.0 * c.beats_p1.value,
        100.0 * c.beats_p1.lo,
        100.0 * c.beats_p1.hi,
        c.tasks,
        c.mean_difference.value,
        c.mean_difference.lo,
        c.mean_difference.hi,
        100.0 * c.mean_relative_gain
    )
}

// print the headline figures and files.
fn report(s: &CeilingSummary, files: &[PathBuf]) {
    let mut text = format!(
        "{} ceiling on {} of seed {} ({}):\n  best fixed P beats P = 1 (one control start): {}",
        s.scenario,
        super::inputs::count(s.tasks, "task"),
        s.seed,
        s.seed_role,
        comparison_words(&s.best_one_start)
    );
    let lines = [
        (
            "bundled prediction (one control start)",
            &s.predicted_one_start,
        ),
        (
            "best fixed P, mean of the control starts",
            &s.best_mean_of_starts,
        ),
        (
            "best fixed P, mean of the unseen starts",
            &s.best_mean_of_unseen_starts,
        ),
    ];
    for (what, c) in lines {
        if let Some(c) = c {
            let _ = write!(text, "\n  {what}: {}", comparison_words(c));
        }
    }
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    eprintln!("{text}\nwrote {}", names.join(", "));
}

/// Runs `experiment ceiling`.
pub(crate) fn run(a: &CeilingArgs) -> anyhow::Result<()> {
    let spec = spec_of(a)?;
    let (net, name) = crate::net::model_for(spec.scenario, a.model.as_deref())?;
    crate::fs::check_dir_writable(&a.out)
        .with_context(|| format!("cannot write --out {}", a.out.display()))?;
    let _lock = crate::experiment::DirLock::acquire(&a.out)?;
    if !a.resume {
        super::overwrite::refuse_previous_run(
            &a.out,
            &[ROWS_FILE, "ceiling.csv", "ceiling.json"],
            a.force,
            true,
        )?;
    }
    let cancel = crate::task::CancelFlag::from_shared(super::interrupt::install()?);
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(spec.tasks as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} tasks {msg}")
            .context("progress bar template")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("{} ceiling", spec.scenario));
    if a.resume && rows_path(&a.out).exists() {
        let done = CeilingResults::load(&rows_path(&a.out))?;
        bar.set_position(done.rows.len() as u64);
    }
    let results = run_ceiling(
        &spec,
        (&net, &name),
        &a.out,
        a.resume,
        &|_| bar.inc(1),
        &cancel,
    )?;
    bar.finish_and_clear();
    let (summary, files) = write_ceiling(&a.out, &results)?;
    if results.rows.len() < spec.tasks {
        return Err(super::interrupt::Interrupted {
            what: format!(
                "stopped after {} of {} tasks; wrote {} and the summary of those ({}) — `--resume` continues",
                results.rows.len(),
                spec.tasks,
                rows_path(&a.out).display(),
                files[1].display()
            ),
        }
        .into());
    }
    report(&summary, &files);
    Ok(())
}
