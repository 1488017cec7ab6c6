//! The training log beside a trained model: a CSV of every task (features, P0, final P, first and
//! final loss, admission, network MSE) and a PNG of the per-task final loss (with its running
//! mean) and the network's MSE over training.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::error::TrainError;
use super::online::TrainRow;
use crate::report::{Panel, Series, write_panels};
use crate::task::Scenario;

/// The training CSV and PNG beside a model file: `model.json` gives `model.train.csv` and
/// `model.train.png`.
pub fn log_paths(model: &Path) -> (PathBuf, PathBuf) {
    (
        model.with_extension("train.csv"),
        model.with_extension("train.png"),
    )
}

/// The training log as CSV text (header, then one row per task): the scenario's name in the
/// first column of every row (`refit` refuses a log of another scenario), then the task, its
/// features under their names, P0, the final P and the task's results.
pub fn log_csv(scenario: Scenario, rows: &[TrainRow]) -> String {
    let mut s = String::from("scenario,task");
    for f in scenario.features() {
        let _ = write!(s, ",{}", f.name);
    }
    for k in 0..9 {
        let _ = write!(s, ",p0_{k}");
    }
    for k in 0..9 {
        let _ = write!(s, ",p_{k}");
    }
    s.push_str(",first_loss,final_loss,task_term,admitted,net_mse,buffer_len,episodes\n");
    for r in rows {
        let _ = write!(s, "{},{}", scenario.name(), r.task);
        for v in r.features.iter().chain(&r.p0).chain(&r.morph) {
            let _ = write!(s, ",{v}");
        }
        let _ = writeln!(
            s,
            ",{},{},{},{},{},{},{}",
            r.first_loss,
            r.final_loss,
            r.task_term,
            u8::from(r.admitted),
            r.net_mse,
            r.buffer_len,
            r.episodes
        );
    }
    s
}

// the running mean of a series.
fn running_mean(v: &[f64]) -> Vec<f64> {
    let mut sum = 0.0;
    v.iter()
        .enumerate()
        .map(|(i, x)| {
            sum += x;
            sum / (i + 1) as f64
        })
        .collect()
}

/// Writes the training CSV and PNG beside `model` (see [`log_paths`]); returns their paths.
pub fn write_training_log(
    model: &Path,
    scenario: Scenario,
    rows: &[TrainRow],
) -> Result<(PathBuf, PathBuf), TrainError> {
    let (csv, png) = log_paths(model);
    crate::fs::write_atomic(&csv, log_csv(scenario, rows).as_bytes())
        .map_err(|e| TrainError::io(&csv, e))?;
    let losses: Vec<f64> = rows.iter().map(|r| r.final_loss).collect();
    let x = |i: usize| rows[i].task as f64 + 1.0;
    let pts =
        |v: &[f64]| -> Vec<(f64, f64)> { v.iter().enumerate().map(|(i, y)| (x(i), *y)).collect() };
    let mse: Vec<f64> = rows.iter().map(|r| r.net_mse).collect();
    let panels = [
        Panel {
            caption: "final loss of each training task".into(),
            x_label: "task".into(),
            y_label: "loss (log scale)".into(),
            log_y: true,
            diagonal: false,
            series: vec![
                Series::points("final loss", (150, 180, 230), pts(&losses)),
                Series::line("running mean", (20, 50, 160), pts(&running_mean(&losses))),
            ],
        },
        Panel {
            caption: "network MSE: prediction before the task vs the optimised P".into(),
            x_label: "task".into(),
            y_label: "MSE".into(),
            log_y: false,
            diagonal: false,
            series: vec![
                Series::points("MSE", (220, 110, 20), pts(&mse)),
                Series::line("running mean", (190, 40, 60), pts(&running_mean(&mse))),
            ],
        },
    ];
    let title = format!("{scenario}: Task2Morph training over {} tasks", rows.len());
    write_panels(&png, &title, &panels, (960, 760))?;
    Ok((csv, png))
}
