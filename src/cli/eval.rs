//! `task2morph eval`: one episode's loss and exact gradient.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use serde_json::json;

use super::inputs::{load_task, parse_morph};
use super::result_file::ResultFile;
use crate::morph::NUM_PARAMS;
use crate::task::check_task_design;
use crate::task::{ControlInit, GradientMode, Scenario};

/// Arguments of `eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Scenario; default with `--controls RESULT`: the result's (the help lists the registry's names).
    #[arg(
        long,
        required_unless_present = "controls",
        help = super::registry_help::scenario(
            "`task2morph scenarios` lists them; default with `--controls RESULT`: the result's"
        )
    )]
    pub scenario: Option<String>,
    /// Task features, comma separated (see `task2morph scenarios`); default: the fixed test task
    /// (with `--controls RESULT`: the result's).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::inputs::number)]
    pub task: Option<Vec<f64>>,
    /// The 9 morphology parameters P, comma separated (default: all ones; with `--controls
    /// RESULT`: the result's best design).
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
    /// or a result file of `design --out` (its best_controls; its scenario, task, scene, object
    /// and best design are then the defaults). `design` starts from uniform:1 (its --seed 1):
    /// `--controls uniform:1` evaluates its start.
    #[arg(long)]
    pub controls: Option<String>,
    /// A scene file replacing the embedded one (with `--controls RESULT`: the result's).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// A convex OBJ mesh replacing the scene's movable object (as for `design --object`; with
    /// `--controls RESULT`: the result's).
    #[arg(long, value_name = "FILE.obj")]
    pub object: Option<PathBuf>,
    /// Print JSON (loss, terms, controls, dl_dmorph, dl_dcontrols).
    #[arg(long)]
    pub json: bool,
}

/// What `eval` evaluates: the task, the morphology P and where it came from, the controls and
/// the ensemble's spread (`--predict`).
struct Inputs {
    task: crate::task::Task,
    p: [f64; NUM_PARAMS],
    p_from: String,
    a: Vec<f64>,
    spread: Option<([f64; NUM_PARAMS], usize)>,
}

// the result file `--controls` names, if it names one (a JSON object, not an array).
fn controls_result(controls: &str) -> anyhow::Result<Option<(PathBuf, ResultFile)>> {
    let ControlInit::File(path) = controls.parse::<ControlInit>()? else {
        return Ok(None);
    };
    match std::fs::read_to_string(&path) {
        Ok(text) if text.trim_start().starts_with('{') => {
            let r = ResultFile::parse(&text, &path.display().to_string())?;
            Ok(Some((path, r)))
        }
        // a controls array, or a file that cannot be read: the controls' own errors say so.
        _ => Ok(None),
    }
}

// the task, P and controls of `args`: a result file given as --controls gives the defaults.
fn inputs(args: &EvalArgs) -> anyhow::Result<Inputs> {
    let controls = args.controls.as_deref().unwrap_or("zeros");
    let result = controls_result(controls)?;
    let (scenario, task_features, scene, object) = match &result {
        Some((path, r)) => {
            if let Some(s) = &args.scenario {
                let given = Scenario::from_name(s)?;
                anyhow::ensure!(
                    given.name() == r.scenario,
                    "--controls {} holds controls of a {} run, not of {given}: drop --scenario or give {given} controls",
                    path.display(),
                    r.scenario
                );
            }
            let scenario = Scenario::from_name(&r.scenario)
                .with_context(|| format!("result file {}", path.display()))?;
            let files = match &r.run {
                Some(run) if args.scene.is_none() || args.object.is_none() => {
                    Some(run.recorded_files(scenario, path)?)
                }
                _ => None,
            };
            let files = files.as_ref();
            (
                r.scenario.clone(),
                args.task.clone().or_else(|| Some(r.task.clone())),
                args.scene
                    .clone()
                    .or_else(|| files.and_then(|f| f.scene.clone())),
                args.object
                    .clone()
                    .or_else(|| files.and_then(|f| f.object.clone())),
            )
        }
        None => (
            args.scenario
                .clone()
                .context("--scenario is required (or --controls RESULT)")?,
            args.task.clone(),
            args.scene.clone(),
            args.object.clone(),
        ),
    };
    let task = load_task(&scenario, &task_features, &scene, &object)?;
    let (p, p_from, spread) = if args.predict {
        let (net, name) = crate::net::model_for(task.scenario, args.model.as_deref())?;
        let (p, spread) = net.predict_spread(&task.features)?;
        (
            p,
            format!("the prediction of {name}"),
            Some((spread, net.num_members())),
        )
    } else if let Some(m) = &args.morph {
        (parse_morph("--morph", m)?, "--morph".to_string(), None)
    } else if let Some((path, r)) = &result {
        (
            r.best_morph,
            format!("the best design of {}", path.display()),
            None,
        )
    } else {
        ([1.0; NUM_PARAMS], "all ones (no --morph)".to_string(), None)
    };
    let init: ControlInit = controls.parse()?;
    let a = init
        .generate(task.control_dim())
        .context("initialising the controls")?;
    Ok(Inputs {
        task,
        p,
        p_from,
        a,
        spread,
    })
}

/// Runs `eval`.
pub(crate) fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let Inputs {
        task,
        p,
        p_from,
        a,
        spread,
    } = inputs(args)?;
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
            "morph_from": p_from,
            "prediction_spread": spread.map(|(s, _)| s),
            "warnings": warnings,
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!("scenario {} task {:?}", task.scenario, task.features);
        if let Some((s, members)) = &spread {
            println!("{}", super::design::prediction_line(&p, s, *members));
        }
        println!("P from {p_from}: {p:?}");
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
