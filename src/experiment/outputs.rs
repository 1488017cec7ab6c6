//! What an experiment writes: `results.json`, a CSV of every curve or point, the figure (PNG, SVG)
//! and `summary.json` + `summary.md` (per method: mean and median final loss, episodes, failures,
//! wall time; per pair of methods: the paired mean difference and the win rate with 95% intervals,
//! docs/evidence.md; for the scatter also the share of tasks where the prediction is better and
//! the mean loss reduction).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::figures::{CURVES_SIZE, SCATTER_SIZE, curves_panel, scatter_panel};
use super::results::{ExperimentKind, ExperimentResults};
use super::stats::{BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, Interval, bootstrap_mean, wilson};
use crate::report::{Formats, write_panels};
use crate::train::TrainError;

/// Per-method figures of an experiment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodSummary {
    /// Mean final loss.
    pub mean_final_loss: f64,
    /// Median final loss.
    pub median_final_loss: f64,
    /// Mean number of episodes (both starts of a run with two).
    pub mean_episodes: f64,
    /// Mean number of failed episodes.
    pub mean_failed_episodes: f64,
    /// Mean wall time per task run in seconds (the longer start of a run with two, which run
    /// side by side).
    pub mean_wall_time_s: f64,
    /// For a method with two starts: the share of tasks whose controls-only start was kept.
    pub controls_only_kept: Option<f64>,
}

/// One pair of methods compared task by task (docs/evidence.md).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairSummary {
    /// The first method.
    pub a: String,
    /// The second method.
    pub b: String,
    /// Mean over tasks of `final loss(a) − final loss(b)`, with its 95% bootstrap interval.
    pub mean_difference: Interval,
    /// Share of tasks where `a` ends strictly lower, with its 95% Wilson interval.
    pub a_wins: Interval,
    /// Tasks where both end at the same loss.
    pub ties: usize,
    /// When `a` spends more episodes than `b`: the mean difference of the best loss of `a`
    /// within `b`'s episode count and the best loss of `b` (equal episodes), with its interval.
    pub mean_difference_equal_episodes: Option<Interval>,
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
    /// The L-BFGS-B iteration cap of every run (`--max-iter`).
    pub max_iter: usize,
    /// Seed of the test-task stream (disjoint from every training stream).
    pub test_seed: u64,
    /// What the seed is for: `validation` (seeds 1 and 2: choices are made there), `test` (seed
    /// 3: reported once the method is fixed) or `other`.
    pub seed_role: String,
    /// The model used and how it was made.
    pub model: String,
    /// Its provenance.
    pub model_provenance: String,
    /// The OBJ file whose convex hull replaced the scene's movable object (`--object`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
    /// Control starts of each frozen method's run, the lowest final loss kept (1: Fig. 5's
    /// protocol; docs/mapping.md, "A controls optimisation less dependent on its start").
    pub control_starts: usize,
    /// Whether those runs shared the iteration budget (`max_iter / control_starts` each).
    pub split_budget: bool,
    /// The schedule of its task2morph and schedule-p1 runs, when any ran
    /// ([`crate::train::StartProtection::describe`]: `cross`, `two-starts`, …).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<String>,
    /// Figures per method.
    pub methods: BTreeMap<String, MethodSummary>,
    /// Every pair of methods (a before b in the experiment's order), task by task.
    pub pairs: Vec<PairSummary>,
    /// Share of tasks where task2morph ends lower than diffhand (curves).
    pub task2morph_wins: Option<f64>,
    /// Share of tasks where task2morph-f ends lower than diffhand-f (both experiments, unless
    /// `--methods` left one out).
    pub task2morph_f_wins: Option<f64>,
    /// Mean of `1 − loss(task2morph-f) / loss(diffhand-f)` over tasks.
    pub mean_loss_reduction_f: Option<f64>,
}

impl Summary {
    /// The comparison of methods `a` and `b`, if both ran.
    pub fn pair(&self, a: &str, b: &str) -> Option<&PairSummary> {
        self.pairs.iter().find(|p| p.a == a && p.b == b)
    }
}

/// The role of a test-stream seed: seeds 1 and 2 validate (choices are made there), seed 3 is
/// the reported test (docs/evidence.md).
pub fn seed_role(seed: u64) -> &'static str {
    match seed {
        1 | 2 => "validation",
        3 => "test",
        _ => "other",
    }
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

// the mean of a list (NaN when empty).
fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

// the comparison of methods a and b over the tasks.
fn pair_summary(r: &ExperimentResults, a: usize, b: usize) -> PairSummary {
    let names = r.method_names();
    let diffs: Vec<f64> = r
        .outcomes
        .iter()
        .map(|o| o.runs[a].final_loss - o.runs[b].final_loss)
        .collect();
    let a_wins = diffs.iter().filter(|d| **d < 0.0).count();
    let ties = diffs.iter().filter(|d| **d == 0.0).count();
    let more_episodes = r
        .outcomes
        .iter()
        .any(|o| o.runs[a].losses.len() > o.runs[b].losses.len());
    let equal_episodes = more_episodes.then(|| {
        let d: Vec<f64> = r
            .outcomes
            .iter()
            .map(|o| {
                let (ra, rb) = (&o.runs[a], &o.runs[b]);
                let best = |l: &[f64]| l.iter().copied().fold(f64::INFINITY, f64::min);
                best(&ra.losses[..rb.losses.len().min(ra.losses.len())]) - best(&rb.losses)
            })
            .collect();
        bootstrap_mean(&d, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED)
    });
    PairSummary {
        a: names[a].to_string(),
        b: names[b].to_string(),
        mean_difference: bootstrap_mean(&diffs, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED),
        a_wins: wilson(a_wins, diffs.len()),
        ties,
        mean_difference_equal_episodes: equal_episodes,
    }
}

/// The summary of a (merged) experiment.
pub fn summarize(r: &ExperimentResults) -> Summary {
    let mut methods = BTreeMap::new();
    let names = r.method_names();
    for (k, name) in names.iter().enumerate() {
        let f = finals(r, k);
        let runs = || r.outcomes.iter().map(move |o| &o.runs[k]);
        let two_starts = runs().any(|run| run.kept_start.is_some());
        methods.insert(
            (*name).to_string(),
            MethodSummary {
                mean_final_loss: mean(f.iter().copied()),
                median_final_loss: median(f.clone()),
                mean_episodes: mean(runs().map(|run| run.losses.len() as f64)),
                mean_failed_episodes: mean(runs().map(|run| run.failed_episodes as f64)),
                mean_wall_time_s: mean(runs().map(|run| run.wall_time_s)),
                controls_only_kept: two_starts.then(|| {
                    mean(runs().map(|run| {
                        f64::from(u8::from(run.kept_start.as_deref() == Some("controls-only")))
                    }))
                }),
            },
        );
    }
    let mut pairs = Vec::new();
    for a in 0..names.len() {
        for b in a + 1..names.len() {
            pairs.push(pair_summary(r, a, b));
        }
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
        max_iter: r.max_iter,
        test_seed: r.seed,
        seed_role: seed_role(r.seed).into(),
        model: r.model.clone(),
        model_provenance: r.model_provenance.clone(),
        object: r.object.clone(),
        control_starts: r.control_starts,
        split_budget: r.split_budget,
        schedule: r.follows_schedule().then(|| r.start.describe()),
        methods,
        pairs,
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

// "1 task", "20 tasks".
pub(crate) fn tasks(n: usize) -> String {
    if n == 1 {
        "1 task".into()
    } else {
        format!("{n} tasks")
    }
}

/// The summary as Markdown: one row per method, one per pair, with intervals.
pub fn summary_markdown(s: &Summary) -> String {
    let mut object = match &s.object {
        Some(o) => format!("The movable object is the convex hull of `{o}` (`--object`).\n\n"),
        None => String::new(),
    };
    if s.control_starts > 1 {
        let split = if s.split_budget {
            format!(
                " (`--split-budget`: {} iterations each)",
                s.max_iter / s.control_starts
            )
        } else {
            String::new()
        };
        let _ = write!(
            object,
            "Each frozen method ran from {} control starts, the lowest final loss kept{split}.\n\n",
            s.control_starts
        );
    }
    if let Some(schedule) = &s.schedule {
        let _ = write!(
            object,
            "task2morph and schedule-p1 ran the schedule `{schedule}` (docs/mapping.md).\n\n"
        );
    }
    let mut md = format!(
        "## {} {}: {}, test stream of seed {} ({}), max_iter {}\n\n{object}\
         | method | mean final loss | median | mean episodes | failed episodes | wall time (s) | controls-only start kept |\n\
         |---|---|---|---|---|---|---|\n",
        s.scenario,
        s.kind,
        tasks(s.tasks),
        s.test_seed,
        s.seed_role,
        s.max_iter
    );
    for (m, f) in &s.methods {
        let _ = writeln!(
            md,
            "| {m} | {:.1} | {:.1} | {:.0} | {:.2} | {:.2} | {} |",
            f.mean_final_loss,
            f.median_final_loss,
            f.mean_episodes,
            f.mean_failed_episodes,
            f.mean_wall_time_s,
            f.controls_only_kept
                .map_or("—".into(), |k| format!("{:.0}%", 100.0 * k))
        );
    }
    md.push_str(
        "\n| a vs b | mean(a − b) [95% bootstrap] | a lower on [95% Wilson] | ties | mean(a − b) at b's episodes |\n|---|---|---|---|---|\n",
    );
    for p in &s.pairs {
        let _ = writeln!(
            md,
            "| {} vs {} | {:.1} [{:.1}, {:.1}] | {:.0}% [{:.0}, {:.0}] | {} | {} |",
            p.a,
            p.b,
            p.mean_difference.value,
            p.mean_difference.lo,
            p.mean_difference.hi,
            100.0 * p.a_wins.value,
            100.0 * p.a_wins.lo,
            100.0 * p.a_wins.hi,
            p.ties,
            p.mean_difference_equal_episodes
                .map_or("—".into(), |i| format!(
                    "{:.1} [{:.1}, {:.1}]",
                    i.value, i.lo, i.hi
                ))
        );
    }
    md
}

/// Colours of the four methods in figures.
pub(crate) fn method_color(name: &str) -> (u8, u8, u8) {
    match name {
        "task2morph" => (200, 40, 40),
        "task2morph-f" => (240, 140, 40),
        "diffhand" => (30, 80, 180),
        "schedule-p1" => (120, 120, 120),
        _ => (90, 160, 220),
    }
}

// ", 4 control starts kept best (budget split)" for a run from several control starts, else "".
fn control_starts_words(r: &ExperimentResults) -> String {
    if r.control_starts <= 1 {
        return String::new();
    }
    let split = if r.split_budget {
        format!(
            ", budget split: {} iterations each",
            r.max_iter / r.control_starts
        )
    } else {
        String::new()
    };
    format!(", best of {} control starts{split}", r.control_starts)
}

// the scatter CSV's columns of a run from `k` > 1 control starts: per method (`predicted`, the
// task2morph-f run; `p_ones`, diffhand-f) each start's final loss, the start kept and the
// episodes of all starts; none for one start (Fig. 5's columns only).
fn control_starts_header(k: usize) -> String {
    if k <= 1 {
        return String::new();
    }
    let mut h = String::new();
    for m in ["predicted", "p_ones"] {
        for s in 0..k {
            let _ = write!(h, ",{m}_start{s}");
        }
        let _ = write!(h, ",{m}_kept_start,{m}_episodes");
    }
    h
}

// the cells of `control_starts_header(k)` for one run (a run without its starts' record gives
// its final loss as start 0's, the other starts empty).
fn control_starts_cells(run: &super::results::MethodRun, k: usize) -> String {
    let (losses, kept) = match &run.control_starts {
        Some(s) => (s.losses.clone(), s.kept),
        None => (vec![run.final_loss], 0),
    };
    let mut c = String::new();
    for s in 0..k {
        match losses.get(s) {
            Some(l) => {
                let _ = write!(c, ",{l}");
            }
            None => c.push(','),
        }
    }
    let episodes = run.losses.len() + run.failed_episodes;
    let _ = write!(c, ",{kept},{episodes}");
    c
}

/// Writes `results.json`, the CSV, the figure (`formats`: PNG and/or SVG) and `summary.json` of
/// a whole experiment into `dir`; returns the summary and the files written.
pub fn write_outputs(
    dir: &Path,
    r: &ExperimentResults,
    formats: Formats,
) -> Result<(Summary, Vec<PathBuf>), TrainError> {
    let mut written = Vec::new();
    let results = dir.join("results.json");
    r.save(&results)?;
    written.push(results);
    let summary = summarize(r);
    let title = format!(
        "{} {}: {} of the test stream of seed {} ({}), model {}{}",
        r.scenario,
        r.kind.name(),
        tasks(r.outcomes.len()),
        r.seed,
        seed_role(r.seed),
        r.model,
        control_starts_words(r)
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
            let png = dir.join("curves.png");
            written.extend(write_panels(
                &png,
                formats,
                &title,
                &[curves_panel(r)],
                CURVES_SIZE,
            )?);
        }
        ExperimentKind::Scatter => {
            csv.push_str("task");
            for f in crate::task::Scenario::from_name(&r.scenario)?.features() {
                let _ = write!(csv, ",{}", f.name);
            }
            csv.push_str(",loss_predicted_p,loss_p_ones,prediction_better");
            csv.push_str(&control_starts_header(r.control_starts));
            csv.push('\n');
            for o in &r.outcomes {
                let (lp, l1) = (o.runs[0].final_loss, o.runs[1].final_loss);
                let _ = write!(csv, "{}", o.index);
                for v in &o.features {
                    let _ = write!(csv, ",{v}");
                }
                let _ = write!(csv, ",{lp},{l1},{}", u8::from(lp < l1));
                if r.control_starts > 1 {
                    for run in &o.runs[..2] {
                        csv.push_str(&control_starts_cells(run, r.control_starts));
                    }
                }
                csv.push('\n');
            }
            let png = dir.join("scatter.png");
            let panel = scatter_panel(r, &summary);
            written.extend(write_panels(&png, formats, &title, &[panel], SCATTER_SIZE)?);
        }
    }
    let csv_path = dir.join(format!("{}.csv", r.kind.name()));
    crate::fs::write_atomic(&csv_path, csv.as_bytes()).map_err(|e| TrainError::io(&csv_path, e))?;
    written.push(csv_path);
    let sp = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).map_err(|source| TrainError::Serialise {
        what: "the summary",
        source,
    })?;
    crate::fs::write_atomic(&sp, text.as_bytes()).map_err(|e| TrainError::io(&sp, e))?;
    written.push(sp);
    let md = dir.join("summary.md");
    crate::fs::write_atomic(&md, summary_markdown(&summary).as_bytes())
        .map_err(|e| TrainError::io(&md, e))?;
    written.push(md);
    Ok((summary, written))
}
