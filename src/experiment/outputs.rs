//! What an experiment writes: `results.json`, a CSV of every curve or point, the figure (PNG)
//! and `summary.json` (mean and median final loss per method, per-task wins, episodes and wall
//! time; for the scatter the share of tasks where the prediction is better and the mean loss
//! reduction).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::results::{ExperimentKind, ExperimentResults};
use crate::report::{Panel, Series, write_panels};
use crate::train::TrainError;

/// Per-method figures of an experiment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodSummary {
    /// Mean final loss.
    pub mean_final_loss: f64,
    /// Median final loss.
    pub median_final_loss: f64,
    /// Mean number of episodes.
    pub mean_episodes: f64,
    /// Mean wall time per task run in seconds.
    pub mean_wall_time_s: f64,
}

/// The `summary.json` of an experiment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Which experiment.
    pub kind: String,
    /// Scenario.
    pub scenario: String,
    /// Number of test tasks.
    pub tasks: usize,
    /// Seed of the test-task stream (disjoint from every training stream).
    pub test_seed: u64,
    /// The model used and how it was made.
    pub model: String,
    /// Its provenance.
    pub model_provenance: String,
    /// Figures per method.
    pub methods: BTreeMap<String, MethodSummary>,
    /// Share of tasks where task2morph ends lower than diffhand (curves).
    pub task2morph_wins: Option<f64>,
    /// Share of tasks where task2morph-f ends lower than diffhand-f (both experiments, unless
    /// `--methods` left one out).
    pub task2morph_f_wins: Option<f64>,
    /// Mean of `1 − loss(task2morph-f) / loss(diffhand-f)` over tasks.
    pub mean_loss_reduction_f: Option<f64>,
}

// the median of a list.
fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

// the final losses of method `m` over tasks.
fn finals(r: &ExperimentResults, m: usize) -> Vec<f64> {
    r.outcomes.iter().map(|o| o.runs[m].final_loss).collect()
}

// the index of a method in the experiment's order.
fn method_index(r: &ExperimentResults, name: &str) -> Option<usize> {
    r.method_names().iter().position(|m| *m == name)
}

// the share of tasks where method a ends strictly lower than method b.
fn wins(r: &ExperimentResults, a: usize, b: usize) -> f64 {
    let n = r.outcomes.len().max(1) as f64;
    r.outcomes
        .iter()
        .filter(|o| o.runs[a].final_loss < o.runs[b].final_loss)
        .count() as f64
        / n
}

/// The summary of a (merged) experiment.
pub fn summarize(r: &ExperimentResults) -> Summary {
    let mut methods = BTreeMap::new();
    for (k, name) in r.method_names().iter().enumerate() {
        let f = finals(r, k);
        let n = f.len().max(1) as f64;
        methods.insert(
            (*name).to_string(),
            MethodSummary {
                mean_final_loss: f.iter().sum::<f64>() / n,
                median_final_loss: median(f.clone()),
                mean_episodes: r
                    .outcomes
                    .iter()
                    .map(|o| o.runs[k].losses.len() as f64)
                    .sum::<f64>()
                    / n,
                mean_wall_time_s: r
                    .outcomes
                    .iter()
                    .map(|o| o.runs[k].wall_time_s)
                    .sum::<f64>()
                    / n,
            },
        );
    }
    let t2m = method_index(r, "task2morph");
    let dh = method_index(r, "diffhand");
    let t2mf = method_index(r, "task2morph-f");
    let dhf = method_index(r, "diffhand-f");
    let n = r.outcomes.len().max(1) as f64;
    Summary {
        kind: r.kind.name().into(),
        scenario: r.scenario.clone(),
        tasks: r.outcomes.len(),
        test_seed: r.seed,
        model: r.model.clone(),
        model_provenance: r.model_provenance.clone(),
        methods,
        task2morph_wins: t2m.zip(dh).map(|(a, b)| wins(r, a, b)),
        task2morph_f_wins: t2mf.zip(dhf).map(|(a, b)| wins(r, a, b)),
        mean_loss_reduction_f: t2mf.zip(dhf).map(|(a, b)| {
            r.outcomes
                .iter()
                .map(|o| 1.0 - o.runs[a].final_loss / o.runs[b].final_loss)
                .sum::<f64>()
                / n
        }),
    }
}

/// Colours of the four methods in figures.
pub fn method_color(name: &str) -> (u8, u8, u8) {
    match name {
        "task2morph" => (200, 40, 40),
        "task2morph-f" => (240, 140, 40),
        "diffhand" => (30, 80, 180),
        _ => (90, 160, 220),
    }
}

// mean ± std of the best-so-far curves of method k, each held at its final value to the
// longest run's length.
fn mean_std_curve(r: &ExperimentResults, k: usize) -> Vec<(f64, f64, f64)> {
    let curves: Vec<Vec<f64>> = r.outcomes.iter().map(|o| o.runs[k].best_curve()).collect();
    let len = curves.iter().map(Vec::len).max().unwrap_or(0);
    (0..len)
        .map(|e| {
            let vals: Vec<f64> = curves
                .iter()
                .filter_map(|c| c.get(e).or(c.last()).copied())
                .collect();
            let n = vals.len().max(1) as f64;
            let mean = vals.iter().sum::<f64>() / n;
            let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
            (e as f64 + 1.0, mean, var.sqrt())
        })
        .collect()
}

/// Writes `results.json`, the CSV, the PNG and `summary.json` of a whole experiment into
/// `dir`; returns the summary and the files written.
pub fn write_outputs(
    dir: &Path,
    r: &ExperimentResults,
) -> Result<(Summary, Vec<PathBuf>), TrainError> {
    let mut written = Vec::new();
    let results = dir.join("results.json");
    r.save(&results)?;
    written.push(results);
    let summary = summarize(r);
    let title = format!(
        "{} {}: {} test tasks (seed {}), model {}",
        r.scenario,
        r.kind.name(),
        r.outcomes.len(),
        r.seed,
        r.model
    );
    let mut csv = String::new();
    match r.kind {
        ExperimentKind::Curves => {
            csv.push_str("task,method,episode,loss,best_loss\n");
            for o in &r.outcomes {
                for run in &o.runs {
                    for (e, (l, b)) in run.losses.iter().zip(run.best_curve()).enumerate() {
                        let _ = writeln!(csv, "{},{},{},{l},{b}", o.index, run.method, e + 1);
                    }
                }
            }
            let series = r
                .method_names()
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    let ms = mean_std_curve(r, k);
                    let mut s =
                        Series::line(*m, method_color(m), ms.iter().map(|p| (p.0, p.1)).collect());
                    s.band = ms
                        .iter()
                        .map(|p| (p.0, (p.1 - p.2).max(p.1 * 0.05), p.1 + p.2))
                        .collect();
                    s
                })
                .collect();
            let panel = Panel {
                caption: "best loss so far per episode: mean ± std over tasks".into(),
                x_label: "episode".into(),
                y_label: "loss (log scale)".into(),
                log_y: true,
                diagonal: false,
                series,
            };
            let png = dir.join("curves.png");
            write_panels(&png, &title, &[panel], (960, 620))?;
            written.push(png);
        }
        ExperimentKind::Scatter => {
            csv.push_str("task");
            for f in crate::task::Scenario::from_name(&r.scenario)?.features() {
                let _ = write!(csv, ",{}", f.name);
            }
            csv.push_str(",loss_predicted_p,loss_p_ones,prediction_better\n");
            let mut better = Vec::new();
            let mut worse = Vec::new();
            for o in &r.outcomes {
                let (lp, l1) = (o.runs[0].final_loss, o.runs[1].final_loss);
                let _ = write!(csv, "{}", o.index);
                for v in &o.features {
                    let _ = write!(csv, ",{v}");
                }
                let _ = writeln!(csv, ",{lp},{l1},{}", u8::from(lp < l1));
                if lp < l1 {
                    better.push((l1, lp))
                } else {
                    worse.push((l1, lp))
                }
            }
            let panel = Panel {
                caption: format!(
                    "controls only: predicted P better on {:.0}% of tasks, mean loss reduction {:.1}%",
                    100.0 * summary.task2morph_f_wins.unwrap_or(f64::NAN),
                    100.0 * summary.mean_loss_reduction_f.unwrap_or(f64::NAN)
                ),
                x_label: "final loss from P = 1 (diffhand-f)".into(),
                y_label: "final loss from predicted P (task2morph-f)".into(),
                log_y: true,
                diagonal: true,
                series: vec![
                    Series::points("prediction better", (200, 40, 40), better),
                    Series::points("P = 1 better", (30, 80, 180), worse),
                ],
            };
            let png = dir.join("scatter.png");
            write_panels(&png, &title, &[panel], (820, 780))?;
            written.push(png);
        }
    }
    let csv_path = dir.join(format!("{}.csv", r.kind.name()));
    crate::fs::write_atomic(&csv_path, csv.as_bytes()).map_err(|e| TrainError::io(&csv_path, e))?;
    written.push(csv_path);
    let sp = dir.join("summary.json");
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| TrainError::Invalid(e.to_string()))?;
    crate::fs::write_atomic(&sp, text.as_bytes()).map_err(|e| TrainError::io(&sp, e))?;
    written.push(sp);
    Ok((summary, written))
}
