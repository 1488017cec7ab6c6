//! The training log beside a trained model: a CSV of every task (features, start P, final P,
//! first and final loss, admission, network MSE) and a figure (PNG, SVG) of the per-task final
//! loss (with its running mean) and the network's MSE over training.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::error::TrainError;
use super::online::TrainRow;
use crate::morph::PARAM_KEYS;
use crate::report::{Formats, Panel, Series, write_panels};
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
/// first column of every row (`refit` refuses a log of another scenario), then `task`, the
/// feature names, the start morphology `start_<key>` and the final one `<key>` of each parameter
/// ([`PARAM_KEYS`]), `first_loss`, `final_loss`, `task_term`, `admitted`, `net_mse`,
/// `buffer_len`, `episodes`.
pub(crate) fn log_csv(scenario: Scenario, rows: &[TrainRow]) -> String {
    let mut s = String::from("scenario,task");
    for f in scenario.features() {
        let _ = write!(s, ",{}", f.name);
    }
    for key in PARAM_KEYS {
        let _ = write!(s, ",start_{key}");
    }
    for key in PARAM_KEYS {
        let _ = write!(s, ",{key}");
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

/// Size of the training figure in logical pixels (1/96 in): one column of a two-column paper,
/// 3.4 × 4.8 in (docs/figures.md).
pub(crate) const TRAINING_FIGURE_SIZE: (u32, u32) = (326, 461);

/// Writes the training CSV and the figure (`formats`: the PNG and/or the SVG beside it) beside
/// `model` (see [`log_paths`]); `stopped`: the run was interrupted, and the figure's title says
/// so. Returns the CSV's path and the figure's.
pub fn write_training_log(
    model: &Path,
    scenario: Scenario,
    rows: &[TrainRow],
    formats: Formats,
    stopped: bool,
) -> Result<(PathBuf, Vec<PathBuf>), TrainError> {
    let (csv, png) = log_paths(model);
    crate::fs::write_atomic(&csv, log_csv(scenario, rows).as_bytes())
        .map_err(|e| TrainError::io(&csv, e))?;
    let mut title = format!("{scenario}: Task2Morph training over {} tasks", rows.len());
    if stopped {
        title.push_str(" (interrupted: stopped by Ctrl-C)");
    }
    let figures = write_panels(
        &png,
        formats,
        &title,
        &training_panels(rows),
        TRAINING_FIGURE_SIZE,
    )?;
    Ok((csv, figures))
}

/// The panels of the training figure: the final loss of each task with its running mean (log
/// axis), and the network's MSE with its running mean, against the task (1-based).
pub(crate) fn training_panels(rows: &[TrainRow]) -> Vec<Panel> {
    let losses: Vec<f64> = rows.iter().map(|r| r.final_loss).collect();
    let x = |i: usize| rows[i].task as f64 + 1.0;
    let pts =
        |v: &[f64]| -> Vec<(f64, f64)> { v.iter().enumerate().map(|(i, y)| (x(i), *y)).collect() };
    let mse: Vec<f64> = rows.iter().map(|r| r.net_mse).collect();
    vec![
        Panel {
            caption: "final loss of each training task".into(),
            x_label: "task".into(),
            y_label: "loss (log scale)".into(),
            log_y: true,
            diagonal: false,
            x_integer: true,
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
            x_integer: true,
            series: vec![
                Series::points("MSE", (220, 110, 20), pts(&mse)),
                Series::line("running mean", (190, 40, 60), pts(&running_mean(&mse))),
            ],
        },
    ]
}
