//! `task2morph refit`: an ensemble fitted offline on the results of training logs, with a
//! held-out split and early stopping per member, from fresh weights or warm from a model
//! (docs/mapping.md).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;

use crate::net::FitOptions;
use crate::task::Scenario;
use crate::train::{AdmissionRule, read_training_log, refit, refit_warm};

/// Arguments of `refit`.
#[derive(Debug, Args)]
pub struct RefitArgs {
    /// Scenario (the help lists the registry's names).
    #[arg(long, help = super::registry_help::scenario("`task2morph scenarios` lists them"))]
    pub scenario: String,
    /// Training logs (`*.train.csv`, as `train` writes them); repeat for several.
    #[arg(long = "from", required = true)]
    pub from: Vec<PathBuf>,
    /// Which results to fit: `all` (default), `scenario`, a threshold number or `relative:F`
    /// (final loss at most F × first-episode loss).
    #[arg(long, default_value = "all", allow_hyphen_values = true)]
    pub admission: String,
    /// Ensemble members.
    #[arg(long, default_value_t = 5)]
    pub members: usize,
    /// Hidden layer sizes, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "32,32")]
    pub hidden: Vec<usize>,
    /// Start each member from this model's member (a model file of the scenario; its members
    /// and hidden sizes are the ensemble's) instead of fresh weights: a warm refit
    /// (docs/mapping.md, "Warm refits").
    #[arg(long, value_name = "MODEL.json", conflicts_with_all = ["members", "hidden"])]
    pub warm_start: Option<PathBuf>,
    /// Seed of the weights, the held-out splits and the minibatch orders.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Adam step size.
    #[arg(long, default_value_t = FitOptions::default().lr)]
    pub lr: f64,
    /// Epoch cap of each member.
    #[arg(long, default_value_t = FitOptions::default().max_epochs)]
    pub max_epochs: usize,
    /// Early stopping: epochs without a better held-out loss.
    #[arg(long, default_value_t = FitOptions::default().patience)]
    pub patience: usize,
    /// Share of the results each member holds out.
    #[arg(long, default_value_t = FitOptions::default().holdout)]
    pub holdout: f64,
    /// The model file to write (JSON, atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing --out file.
    #[arg(long)]
    pub force: bool,
}

/// Runs `refit`.
pub(crate) fn run(args: &RefitArgs) -> anyhow::Result<()> {
    let scenario = Scenario::from_name(&args.scenario)?;
    let rule: AdmissionRule = args.admission.parse()?;
    super::overwrite::check_outputs(&[("--out", &args.out)], args.force)?;
    let mut results = Vec::new();
    for f in &args.from {
        results.extend(read_training_log(f, scenario)?);
    }
    let options = FitOptions {
        lr: args.lr,
        max_epochs: args.max_epochs,
        patience: args.patience,
        holdout: args.holdout,
        ..FitOptions::default()
    };
    let (mut net, fits, kept) = match &args.warm_start {
        Some(file) => refit_warm(scenario, &results, rule, file, &options, args.seed)?,
        None => refit(
            scenario,
            &results,
            rule,
            &args.hidden,
            args.members,
            &options,
            args.seed,
        )?,
    };
    // The provenance: the training commands of the logs (from the model file beside each log,
    // when there is one), then this command.
    let mut commands = Vec::new();
    for f in &args.from {
        let name = f.display().to_string();
        if let Some(stem) = name.strip_suffix(".train.csv") {
            let model = PathBuf::from(format!("{stem}.json"));
            if let Ok(trained) = crate::net::MorphNet::load(&model, Some(scenario)) {
                net.provenance.seed = trained.provenance.seed;
                commands.push(trained.provenance.command);
            }
        }
    }
    net.provenance.logs = args
        .from
        .iter()
        .map(|f| logged_source(f))
        .collect::<anyhow::Result<_>>()?;
    commands.push(super::result_file::command_line());
    net.provenance.command = commands.join(" && ");
    net.save(&args.out)?;
    let held: Vec<String> = fits
        .iter()
        .map(|f| match f.holdout_mse {
            Some(m) => format!("{m:.4} (epoch {})", f.best_epoch),
            None => format!("none held out (epoch {})", f.best_epoch),
        })
        .collect();
    eprintln!(
        "{scenario}: fitted {} members on {kept} of {} logged results; held-out MSE in P per member: {}; wrote {}",
        fits.len(),
        results.len(),
        held.join(", "),
        args.out.display()
    );
    Ok(())
}

// a training log as the model's provenance names it: its absolute path and content hash.
fn logged_source(log: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(log).with_context(|| format!("reading {}", log.display()))?;
    let abs = std::path::absolute(log).unwrap_or_else(|_| log.to_path_buf());
    Ok(format!(
        "{} ({})",
        abs.display(),
        super::result_file::content_hash(&bytes)
    ))
}
