//! `task2morph eval`: one episode's loss and exact gradient.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use serde_json::json;

use super::inputs::{load_task, parse_morph};
use crate::task::design_check::check_task_design;
use crate::task::{ControlInit, GradientMode};

/// Arguments of `eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Scenario: finger-reach, flip-box, rotate-plank or turn-wheel (`task2morph scenarios` lists them).
    #[arg(long)]
    pub scenario: String,
    /// Task features, comma separated (see `task2morph scenarios`); default: the fixed test task.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::inputs::number)]
    pub task: Option<Vec<f64>>,
    /// The 9 morphology parameters P, comma separated.
    /// (Default: all ones.)
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::inputs::number)]
    pub morph: Option<Vec<f64>>,
    /// Evaluate the network's prediction for the task instead of --morph (and print the
    /// ensemble's spread of each component).
    #[arg(long, conflicts_with = "morph")]
    pub predict: bool,
    /// The task-to-morphology model of --predict (default: the bundled one).
    #[arg(long, requires = "predict")]
    pub model: Option<PathBuf>,
    /// Controls a: zeros (the default), uniform:SEED, a JSON file holding an array of numbers,
    /// or a result file of `design --out` (its best_controls). `design` starts from uniform:1
    /// (its --seed 1): `--controls uniform:1` evaluates its start.
    #[arg(long, default_value = "zeros")]
    pub controls: String,
    /// A scene file replacing the embedded one.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// A convex OBJ mesh replacing the scene's movable object (as for `design --object`).
    #[arg(long, value_name = "FILE.obj")]
    pub object: Option<PathBuf>,
    /// Print JSON (loss, terms, controls, dl_dmorph, dl_dcontrols).
    #[arg(long)]
    pub json: bool,
}

/// Runs `eval`.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let task = load_task(&args.scenario, &args.task, &args.scene, &args.object)?;
    let (p, spread) = if args.predict {
        let (net, _) = crate::net::model_for(task.scenario, args.model.as_deref())?;
        let (p, spread) = net.predict_spread(&task.features)?;
        (p, Some((spread, net.num_members())))
    } else {
        let ones = vec![1.0; 9];
        (
            parse_morph("--morph", args.morph.as_deref().unwrap_or(&ones))?,
            None,
        )
    };
    let init: ControlInit = args.controls.parse()?;
    let a = init
        .generate(task.control_dim())
        .context("initialising the controls")?;
    let ep = task.episode(&a, &p, GradientMode::Full)?;
    let warnings: Vec<String> = check_task_design(&task, &p)?
        .iter()
        .map(ToString::to_string)
        .collect();
    if args.json {
        let terms: serde_json::Map<String, serde_json::Value> = ep
            .terms
            .iter()
            .map(|(n, v)| (n.to_string(), json!(v)))
            .collect();
        let out = json!({
            "loss": ep.loss,
            "terms": terms,
            "controls": a,
            "dl_dmorph": ep.dl_dp,
            "dl_dcontrols": ep.dl_da,
            "morph": p,
            "prediction_spread": spread.map(|(s, _)| s),
            "warnings": warnings,
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!("scenario {} task {:?}", task.scenario, task.features);
        if let Some((s, members)) = &spread {
            println!("{}", super::design::prediction_line(&p, s, *members));
        }
        println!("loss {:.6}", ep.loss);
        for (n, v) in &ep.terms {
            println!("  {n} = {v:.6}");
        }
        println!("dL/dP {:?}", ep.dl_dp);
        let gn = ep.dl_da.iter().map(|x| x * x).sum::<f64>().sqrt();
        println!("|dL/da| {gn:.6e} ({} controls)", ep.dl_da.len());
        for w in &warnings {
            println!("warning: {w}");
        }
    }
    Ok(())
}
