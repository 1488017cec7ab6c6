//! `task2morph experiment mapping`: each predicted P as one task feature sweeps its range, the
//! others held (CSV + PNG/SVG), and with `--truth N` the ground truth beside it: the best frozen
//! P at N values of the feature (docs/mapping.md, "The Mapping view's ground truth").

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use crate::experiment::FrozenSearch;
use crate::experiment::{
    TRUTH_NAME, TruthSweep, check_truth_search, search_words, truth_points_in, truth_search,
};
use crate::net::MorphNet;
use crate::report::Formats;
use crate::task::{Scenario, Scene};

/// Arguments of `mapping`.
#[derive(Debug, Args)]
pub struct MappingArgs {
    /// Scenario (the help lists the registry's names).
    #[arg(long, help = super::registry_help::scenario("`task2morph scenarios` lists them"))]
    pub scenario: String,
    /// The swept feature, by name (see `task2morph scenarios`).
    #[arg(long)]
    pub feature: String,
    /// The held task features, comma separated; default: the fixed test task.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::inputs::number)]
    pub task: Option<Vec<f64>>,
    /// Points of the sweep (at least 2).
    #[arg(long, default_value_t = 60)]
    pub points: usize,
    /// The task-to-morphology model (default: the bundled one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Ground truth at N evenly spaced feature values: the best frozen P at each (the search of
    /// `experiment ceiling`: controls-only runs, P descended from P = 1 and from the prediction),
    /// its loss beside the predicted P's and P = 1's, written to mapping_truth.csv and drawn as
    /// markers and a loss panel (0: none).
    #[arg(long, default_value_t = 0)]
    pub truth: usize,
    /// P starts of the ground-truth search: 2 is P = 1 and the prediction, more add random points
    /// of the box (as `experiment ceiling --starts`; default: the studio's, 2).
    #[arg(long)]
    pub truth_starts: Option<usize>,
    /// Trial steps of each start's descent, each a controls-only run (as `experiment ceiling
    /// --steps`; default: the studio's, 1).
    #[arg(long)]
    pub truth_steps: Option<usize>,
    /// L-BFGS-B iteration cap of every ground-truth run (as `experiment ceiling --max-iter`;
    /// default: the scenario's design budget, the task2morph-f protocol).
    #[arg(long)]
    pub truth_iters: Option<usize>,
    /// A convex OBJ mesh replacing the scene's movable object in the ground-truth runs
    /// (as `design --object`; needs `--truth`: the network's sweep does not see the object).
    #[arg(long, value_name = "FILE.obj")]
    pub object: Option<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite a previous sweep's files in --out.
    #[arg(long)]
    pub force: bool,
}

// the ground-truth search of the command line: the studio's sizes unless given, checked.
fn truth_search_of(a: &MappingArgs, scenario: Scenario) -> anyhow::Result<FrozenSearch> {
    let studio = truth_search(scenario);
    let search = FrozenSearch {
        starts: a.truth_starts.unwrap_or(studio.starts),
        steps: a.truth_steps.unwrap_or(studio.steps),
        max_iter: a.truth_iters.unwrap_or(studio.max_iter),
    };
    check_truth_search(&search)?;
    Ok(search)
}

// the ground truth at `a.truth` values of `feature` in `scene`, with what it is and how near
// the prediction is to it said on stderr.
fn truth_sweep(
    a: &MappingArgs,
    (net, scene): (&MorphNet, &Scene),
    task: &[f64],
    feature: usize,
    search: FrozenSearch,
) -> anyhow::Result<TruthSweep> {
    let on = (a.object.as_ref()).map_or(String::new(), |p| {
        format!(" on the convex hull of {}", p.display())
    });
    eprintln!(
        "ground truth: {TRUTH_NAME} at {} ({}){on}",
        super::inputs::count(a.truth, "value"),
        search_words(&search)
    );
    let points = truth_points_in(net, scene, task, feature, a.truth, &search)?;
    let gap: Vec<String> = points
        .iter()
        .map(|t| {
            format!(
                "{:.0}%",
                100.0 * (t.loss_predicted - t.loss) / t.loss.abs().max(1e-12)
            )
        })
        .collect();
    eprintln!(
        "predicted P's loss above the {TRUTH_NAME}'s, per value: {}",
        gap.join(", ")
    );
    Ok(TruthSweep { points, search })
}

/// Runs `experiment mapping` (figures in `format`).
pub(crate) fn run(a: &MappingArgs, format: Formats) -> anyhow::Result<()> {
    let scenario = Scenario::from_name(&a.scenario)?;
    let feature = scenario
        .features()
        .iter()
        .position(|f| f.name == a.feature)
        .with_context(|| {
            format!(
                "{scenario} has no feature {:?} (its features: {})",
                a.feature,
                scenario.feature_names().join(", ")
            )
        })?;
    anyhow::ensure!(
        a.points >= 2,
        "--points must be at least 2 (the two ends of the range), got {}",
        a.points
    );
    let task = a.task.clone().unwrap_or_else(|| scenario.default_task());
    scenario.check_features(&task)?;
    let (net, _) = crate::net::model_for(scenario, a.model.as_deref())?;
    crate::fs::check_dir_writable(&a.out)
        .with_context(|| format!("cannot write --out {}", a.out.display()))?;
    super::overwrite::refuse_previous_run(
        &a.out,
        &[
            "mapping.csv",
            "mapping.png",
            "mapping.svg",
            "mapping_truth.csv",
        ],
        a.force,
        false,
    )?;
    let search = truth_search_of(a, scenario)?;
    let sweep = crate::experiment::sweep_feature(&net, &task, feature, a.points)?;
    anyhow::ensure!(
        a.object.is_none() || a.truth > 0,
        "--object changes only the ground truth (--truth N): the network's sweep does not see the object"
    );
    let mut scene = scenario.scene()?;
    if let Some(p) = &a.object {
        scene = scene.with_object_mesh(p)?;
    }
    let truth = if a.truth > 0 {
        Some(truth_sweep(a, (&net, &scene), &task, feature, search)?)
    } else {
        None
    };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let (csv, figures) =
        crate::experiment::write_mapping(&a.out, &net, &task, &sweep, truth.as_ref(), format)?;
    let mut files = vec![csv];
    if let Some(t) = &truth {
        files.push(crate::experiment::write_truth_csv(
            &a.out, &net, feature, &t.points,
        )?);
    }
    files.extend(figures);
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    eprintln!("wrote {}", names.join(", "));
    Ok(())
}
