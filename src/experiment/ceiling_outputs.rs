//! What a ceiling run writes (docs/mapping.md, "The ceiling of a fixed-P mapping"):
//! `ceiling.csv` (one row per task), `ceiling.json` (how often the best fixed P beats P = 1,
//! with its 95% Wilson interval, and the paired mean difference with its 95% bootstrap interval;
//! the same over the mean of the control starts and over the further starts alone, which the
//! search never saw; the spread the control start alone causes) and `ceiling.png`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::ceiling::{CeilingResults, CeilingRow};
use super::stats::{BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, Interval, bootstrap_mean, wilson};
use crate::report::{Formats, Panel, Series, write_panels};
use crate::train::TrainError;

/// One fixed P against P = 1 over the tasks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Tasks compared.
    pub tasks: usize,
    /// Share of tasks where it is strictly lower than P = 1 (95% Wilson interval).
    pub beats_p1: Interval,
    /// Mean of (its loss − the loss at P = 1) (95% bootstrap interval).
    pub mean_difference: Interval,
    /// Mean over tasks of 1 − its loss / the loss at P = 1.
    pub mean_relative_gain: f64,
}

/// How much the control start alone moves the controls-only outcome at a fixed P.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartSpread {
    /// Median over tasks of (max − min) of the final losses over the control starts.
    pub median_range: f64,
    /// Median over tasks of that range over the mean of the starts.
    pub median_relative_range: f64,
    /// Share of tasks where that range exceeds |best − P = 1| of the first start (the start
    /// moves the outcome more than the best fixed P does).
    pub range_exceeds_gain: f64,
}

/// The summary of a ceiling run (`ceiling.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CeilingSummary {
    /// Scenario name.
    pub scenario: String,
    /// Seed of the task stream.
    pub seed: u64,
    /// Its role (validation).
    pub seed_role: &'static str,
    /// Tasks finished.
    pub tasks: usize,
    /// Tasks planned.
    pub tasks_planned: usize,
    /// L-BFGS-B iteration cap of every controls-only run.
    pub max_iter: usize,
    /// P starts of the search.
    pub starts: usize,
    /// Trial steps per start.
    pub steps: usize,
    /// Control starts of the judgement.
    pub control_starts: usize,
    /// The model of the prediction start.
    pub model: String,
    /// The best fixed P against P = 1 from the first control start (Fig. 5's protocol: no
    /// mapping judged so can beat P = 1 more often than this).
    pub best_one_start: Comparison,
    /// The bundled prediction against P = 1 from the first control start (Fig. 5 on these
    /// tasks), when the prediction was a start.
    pub predicted_one_start: Option<Comparison>,
    /// The best fixed P against P = 1, both on the mean over all control starts (the first
    /// included, on which the best P was chosen).
    pub best_mean_of_starts: Option<Comparison>,
    /// The same on the mean over the further control starts alone (not seen by the search).
    pub best_mean_of_unseen_starts: Option<Comparison>,
    /// The spread over control starts at P = 1.
    pub spread_at_p1: Option<StartSpread>,
    /// The spread over control starts at the best P.
    pub spread_at_best: Option<StartSpread>,
    /// Mean episodes of the search per task.
    pub episodes_search_per_task: f64,
    /// Mean episodes of the further control starts per task.
    pub episodes_eval_per_task: f64,
    /// Mean wall time per task in seconds.
    pub wall_time_s_per_task: f64,
}

// the mean of a list (NaN when empty).
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

// the median of a list (NaN when empty).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Compares `(candidate, p1)` loss pairs over tasks.
pub(crate) fn compare(pairs: &[(f64, f64)]) -> Comparison {
    let wins = pairs.iter().filter(|(a, b)| a < b).count();
    let diffs: Vec<f64> = pairs.iter().map(|(a, b)| a - b).collect();
    let gains: Vec<f64> = pairs.iter().map(|(a, b)| 1.0 - a / b).collect();
    Comparison {
        tasks: pairs.len(),
        beats_p1: wilson(wins, pairs.len()),
        mean_difference: bootstrap_mean(&diffs, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED),
        mean_relative_gain: mean(&gains),
    }
}

// (max − min, mean) of a row's losses over control starts.
fn range_and_mean(losses: &[f64]) -> (f64, f64) {
    let max = losses.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = losses.iter().copied().fold(f64::INFINITY, f64::min);
    (max - min, mean(losses))
}

// the spread over control starts of `by_start(row)`; `None` with one start.
fn spread(rows: &[CeilingRow], by_start: fn(&CeilingRow) -> &[f64]) -> Option<StartSpread> {
    if rows.is_empty() || rows.iter().any(|r| by_start(r).len() < 2) {
        return None;
    }
    let ranges: Vec<(f64, f64)> = rows.iter().map(|r| range_and_mean(by_start(r))).collect();
    let exceeds = rows
        .iter()
        .zip(&ranges)
        .filter(|(r, (range, _))| *range > (r.loss_p1 - r.best_loss).abs())
        .count();
    Some(StartSpread {
        median_range: median(ranges.iter().map(|r| r.0).collect()),
        median_relative_range: median(ranges.iter().map(|r| r.0 / r.1).collect()),
        range_exceeds_gain: exceeds as f64 / rows.len() as f64,
    })
}

// the (best, P = 1) pairs of the mean over control starts `from..`; `None` with none there.
fn mean_pairs(rows: &[CeilingRow], from: usize) -> Option<Vec<(f64, f64)>> {
    let ok = rows
        .iter()
        .all(|r| r.best_by_start.len() > from && r.p1_by_start.len() > from);
    (ok && !rows.is_empty()).then(|| {
        rows.iter()
            .map(|r| (mean(&r.best_by_start[from..]), mean(&r.p1_by_start[from..])))
            .collect()
    })
}

/// The summary of the finished rows of a ceiling run.
pub(crate) fn summarize_ceiling(r: &CeilingResults) -> CeilingSummary {
    let rows = &r.rows;
    let per_task = |f: fn(&CeilingRow) -> f64| mean(&rows.iter().map(f).collect::<Vec<_>>());
    let best: Vec<(f64, f64)> = rows.iter().map(|x| (x.best_loss, x.loss_p1)).collect();
    let predicted: Option<Vec<(f64, f64)>> = rows
        .iter()
        .map(|x| x.loss_predicted.map(|l| (l, x.loss_p1)))
        .collect();
    CeilingSummary {
        scenario: r.spec.scenario.name().into(),
        seed: r.spec.seed,
        seed_role: super::seed_role(r.spec.seed),
        tasks: rows.len(),
        tasks_planned: r.spec.tasks,
        max_iter: r.spec.max_iter,
        starts: r.spec.starts,
        steps: r.spec.steps,
        control_starts: r.spec.control_starts,
        model: r.model.clone(),
        best_one_start: compare(&best),
        predicted_one_start: predicted.filter(|p| !p.is_empty()).map(|p| compare(&p)),
        best_mean_of_starts: mean_pairs(rows, 0)
            .filter(|_| r.spec.control_starts > 1)
            .map(|p| compare(&p)),
        best_mean_of_unseen_starts: mean_pairs(rows, 1).map(|p| compare(&p)),
        spread_at_p1: spread(rows, |x| &x.p1_by_start),
        spread_at_best: spread(rows, |x| &x.best_by_start),
        episodes_search_per_task: per_task(|x| x.episodes_search as f64),
        episodes_eval_per_task: per_task(|x| x.episodes_eval as f64),
        wall_time_s_per_task: per_task(|x| x.wall_time_s),
    }
}

/// The header of `ceiling.csv` for a scenario with these feature names.
pub(crate) fn csv_header(features: &[&str]) -> String {
    let mut h = String::from("task");
    for f in features {
        let _ = write!(h, ",{f}");
    }
    h.push_str(",loss_p1,loss_predicted,best_loss,best_from,accepted_steps");
    for i in 0..crate::morph::NUM_PARAMS {
        let _ = write!(h, ",best_p{i}");
    }
    h.push_str(",p1_mean_of_starts,best_mean_of_starts,p1_range_of_starts,best_range_of_starts");
    h.push_str(",episodes_search,episodes_eval,wall_time_s");
    h
}

// one CSV line of a row.
fn csv_line(r: &CeilingRow) -> String {
    let mut l = r.index.to_string();
    for v in &r.features {
        let _ = write!(l, ",{v}");
    }
    let predicted = r.loss_predicted.map_or(String::new(), |v| v.to_string());
    let _ = write!(
        l,
        ",{},{predicted},{},{},{}",
        r.loss_p1, r.best_loss, r.best_from, r.accepted_steps
    );
    for v in &r.best_p {
        let _ = write!(l, ",{v}");
    }
    let (p1_range, p1_mean) = range_and_mean(&r.p1_by_start);
    let (best_range, best_mean) = range_and_mean(&r.best_by_start);
    let _ = write!(
        l,
        ",{p1_mean},{best_mean},{p1_range},{best_range},{},{},{:.3}",
        r.episodes_search, r.episodes_eval, r.wall_time_s
    );
    l
}

// the figure: the best fixed P (and the prediction) against P = 1 from the first control
// start, and both on the mean over the control starts.
fn figure(r: &CeilingResults, s: &CeilingSummary) -> Vec<Panel> {
    let pct = |c: &Comparison| 100.0 * c.beats_p1.value;
    let mut first = vec![Series::points(
        "best fixed P",
        (200, 40, 40),
        r.rows.iter().map(|x| (x.loss_p1, x.best_loss)).collect(),
    )];
    if let Some(c) = &s.predicted_one_start {
        let pts = r
            .rows
            .iter()
            .filter_map(|x| x.loss_predicted.map(|l| (x.loss_p1, l)));
        first.push(Series::points(
            format!("bundled prediction ({:.0}%)", pct(c)),
            (120, 120, 120),
            pts.collect(),
        ));
    }
    let mut panels = vec![Panel {
        caption: format!(
            "one control start (Fig. 5's): the best fixed P beats P = 1 on {:.0}% of tasks",
            pct(&s.best_one_start)
        ),
        x_label: "final loss at P = 1 (diffhand-f)".into(),
        y_label: "final loss at the fixed P".into(),
        log_y: true,
        diagonal: true,
        x_integer: false,
        series: first,
    }];
    if let Some(c) = &s.best_mean_of_starts {
        let pts = r
            .rows
            .iter()
            .map(|x| (mean(&x.p1_by_start), mean(&x.best_by_start)));
        panels.push(Panel {
            caption: format!(
                "mean over {} control starts: the best fixed P beats P = 1 on {:.0}% of tasks",
                s.control_starts,
                pct(c)
            ),
            x_label: "mean final loss at P = 1".into(),
            y_label: "mean final loss at the best fixed P".into(),
            log_y: true,
            diagonal: true,
            x_integer: false,
            series: vec![Series::points("best fixed P", (200, 40, 40), pts.collect())],
        });
    }
    panels
}

// the figure's width and height per panel, in CSS pixels (1/96 in: one column of a two-column
// paper, as the scatter's; docs/figures.md).
const CEILING_WIDTH: u32 = 326;
const CEILING_PANEL_HEIGHT: u32 = 330;

/// Writes `ceiling.csv`, `ceiling.json` and the figure (`ceiling.png` and `ceiling.svg`, one
/// column of a two-column paper per panel) of the finished rows into `dir`; returns the summary
/// and the files written.
pub fn write_ceiling(
    dir: &Path,
    r: &CeilingResults,
) -> Result<(CeilingSummary, Vec<PathBuf>), TrainError> {
    let summary = summarize_ceiling(r);
    let mut csv = csv_header(&r.spec.scenario.feature_names());
    csv.push('\n');
    for row in &r.rows {
        csv.push_str(&csv_line(row));
        csv.push('\n');
    }
    let (csv_path, json_path, png_path) = (
        dir.join("ceiling.csv"),
        dir.join("ceiling.json"),
        dir.join("ceiling.png"),
    );
    crate::fs::write_atomic(&csv_path, csv.as_bytes()).map_err(|e| TrainError::io(&csv_path, e))?;
    let text = serde_json::to_string_pretty(&summary).map_err(|source| TrainError::Serialise {
        what: "the ceiling summary",
        source,
    })?;
    crate::fs::write_atomic(&json_path, text.as_bytes())
        .map_err(|e| TrainError::io(&json_path, e))?;
    let title = format!(
        "{} ceiling: {} tasks of the stream of seed {} ({}), {} P starts × {} steps, {} iterations",
        summary.scenario,
        summary.tasks,
        summary.seed,
        summary.seed_role,
        summary.starts,
        summary.steps,
        summary.max_iter
    );
    let panels = figure(r, &summary);
    let height = CEILING_PANEL_HEIGHT * panels.len() as u32;
    let figures = write_panels(
        &png_path,
        Formats::default(),
        &title,
        &panels,
        (CEILING_WIDTH, height),
    )?;
    let mut files = vec![csv_path, json_path];
    files.extend(figures);
    Ok((summary, files))
}
