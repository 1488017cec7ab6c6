//! The offline refit (docs/mapping.md): an ensemble fitted from scratch on the experiences of
//! one or more training logs (`*.train.csv`, as `train` writes them), with a held-out split and
//! early stopping per member. It turns the results of any training run — the paper recipe's
//! online run included — into a mapping with its own uncertainty, at the cost of seconds.

use std::path::Path;

use super::error::TrainError;
use super::online::scenario_bounds;
use super::options::AdmissionRule;
use super::sampling::member_seeds;
use crate::morph::{NUM_PARAMS, PARAM_KEYS};
use crate::net::{FitOptions, FitPair, MemberFit, MorphNet, fit_ensemble};
use crate::task::Scenario;

/// One row of a training log as the refit reads it.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedResult {
    /// Task features.
    pub features: Vec<f64>,
    /// The task's optimised morphology.
    pub morph: [f64; NUM_PARAMS],
    /// Loss of the first episode.
    pub first_loss: f64,
    /// Final loss.
    pub final_loss: f64,
    /// The unweighted admission term at the end.
    pub task_term: f64,
}

/// Reads a training log CSV of `scenario` (the columns `train` writes, [`write_training_log`](super::write_training_log):
/// `scenario`, `task`, the feature names, `start_<key>`, `<key>` of each parameter, `first_loss`,
/// `final_loss`, `task_term`, …; an older log has no `scenario` column and its final morphology in
/// `p_0..p_8`); a log of another scenario is refused; errors name the file, the line and the
/// column.
pub fn read_training_log(path: &Path, scenario: Scenario) -> Result<Vec<LoggedResult>, TrainError> {
    let text = std::fs::read_to_string(path).map_err(|e| TrainError::io(path, e))?;
    parse_training_log(&text, &path.display().to_string(), scenario)
}

/// Parses the text of a training log CSV of `scenario` (format of [`read_training_log`]);
/// `file` names the source in errors.
pub fn parse_training_log(
    text: &str,
    file: &str,
    scenario: Scenario,
) -> Result<Vec<LoggedResult>, TrainError> {
    let file = file.to_string();
    let bad = |reason: String| TrainError::File {
        file: file.clone(),
        reason,
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| bad("the file is empty (no header line)".into()))?
        .split(',')
        .collect();
    check_logged_features(&header, scenario).map_err(&bad)?;
    let scenario_col = header.iter().position(|h| *h == "scenario");
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            bad(format!(
                "line 1: no column {name:?} (is it a {scenario} training log?)"
            ))
        })
    };
    let feature_cols = scenario
        .feature_names()
        .iter()
        .map(|n| col(n))
        .collect::<Result<Vec<_>, _>>()?;
    let p_cols = (0..NUM_PARAMS)
        .map(|k| {
            let old = format!("p_{k}");
            col(PARAM_KEYS[k]).or_else(|e| header.iter().position(|h| *h == old).ok_or(e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (first, fin, term) = (col("first_loss")?, col("final_loss")?, col("task_term")?);
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        if let Some(logged) = scenario_col.and_then(|c| cells.get(c))
            && *logged != scenario.name()
        {
            return Err(bad(format!(
                "line {}: a {logged} result, not {scenario} (a {logged} training log?)",
                i + 2
            )));
        }
        let num = |c: usize| -> Result<f64, TrainError> {
            let cell = cells.get(c).ok_or_else(|| {
                bad(format!(
                    "line {}: {} cells, want {}",
                    i + 2,
                    cells.len(),
                    header.len()
                ))
            })?;
            let v: f64 = cell.trim().parse().map_err(|_| {
                bad(format!(
                    "line {}, column {}: {cell:?} is not a number",
                    i + 2,
                    header[c]
                ))
            })?;
            Ok(v)
        };
        let features = feature_cols
            .iter()
            .map(|&c| num(c))
            .collect::<Result<Vec<_>, _>>()?;
        let mut morph = [0.0; NUM_PARAMS];
        for (m, &c) in morph.iter_mut().zip(&p_cols) {
            *m = num(c)?;
            if !m.is_finite() {
                return Err(bad(format!(
                    "line {}, column {}: a morphology must be finite",
                    i + 2,
                    header[c]
                )));
            }
        }
        if let Some(v) = features.iter().find(|v| !v.is_finite()) {
            return Err(bad(format!("line {}: feature {v} is not finite", i + 2)));
        }
        out.push(LoggedResult {
            features,
            morph,
            first_loss: num(first)?,
            final_loss: num(fin)?,
            task_term: num(term)?,
        });
    }
    Ok(out)
}

// the features a log's header names (the columns between `task` and the first start-design
// column, `start_<key>`, or `p0_0` in a log of an earlier version) must be
// `scenario`'s: a log of another scenario (an older one has no `scenario` column) is refused,
// naming the scenario whose features it has.
fn check_logged_features(header: &[&str], scenario: Scenario) -> Result<(), String> {
    let Some(task) = header.iter().position(|h| *h == "task") else {
        return Ok(()); // the missing column is reported by name
    };
    let logged: Vec<&str> = header[task + 1..]
        .iter()
        .take_while(|h| !h.starts_with("start_") && !h.starts_with("p0_"))
        .copied()
        .collect();
    let wanted = scenario.feature_names();
    if logged == wanted {
        return Ok(());
    }
    let owner = Scenario::ALL
        .into_iter()
        .find(|s| s.feature_names() == logged);
    let (got, want) = (logged.join(", "), wanted.join(", "));
    Err(match owner {
        Some(o) => format!("line 1: a {o} training log (features {got}), not {scenario} ({want})"),
        None => format!("line 1: features {got} are not {scenario}'s ({want})"),
    })
}

/// Whether a logged result passes `rule` (the scenario's threshold for [`AdmissionRule::Scenario`]).
pub fn admitted(rule: AdmissionRule, scenario: Scenario, r: &LoggedResult) -> bool {
    match rule {
        AdmissionRule::Scenario => r.task_term <= scenario.admission().1,
        AdmissionRule::All => true,
        AdmissionRule::Threshold(t) => r.task_term <= t,
        AdmissionRule::Relative(f) => r.final_loss <= f * r.first_loss,
    }
}

/// An ensemble of `members` networks (hidden sizes `hidden`) fitted from scratch on the admitted
/// results (`seed` draws the weights, splits and orders); returns it with one report per member
/// and the number of results admitted.
pub fn refit(
    scenario: Scenario,
    results: &[LoggedResult],
    rule: AdmissionRule,
    hidden: &[usize],
    members: usize,
    options: &FitOptions,
    seed: u64,
) -> Result<(MorphNet, Vec<MemberFit>, usize), TrainError> {
    let kept = admitted_results(scenario, results, rule)?;
    let base = MorphNet::new(scenario, scenario_bounds(scenario)?, hidden, seed)?;
    let (mut net, fits) = fit_ensemble(
        &base,
        &fit_pairs(&kept),
        &member_seeds(seed, members),
        false,
        options,
    )?;
    net.provenance.tasks = results.len();
    net.provenance.update = "refit".into();
    Ok((net, fits, kept.len()))
}

/// The same fit started warm (docs/mapping.md, "Warm refits"): member k starts from member k of
/// the model in `warm_start` (a model file of `scenario` within its scene's bounds, as `train
/// --warm-start` takes it), so the ensemble has the warm start's size and shape; `seed` draws
/// the splits and orders. The provenance names the warm start and its content hash.
pub fn refit_warm(
    scenario: Scenario,
    results: &[LoggedResult],
    rule: AdmissionRule,
    warm_start: &Path,
    options: &FitOptions,
    seed: u64,
) -> Result<(MorphNet, Vec<MemberFit>, usize), TrainError> {
    let kept = admitted_results(scenario, results, rule)?;
    let base = super::online::warm_start(scenario, Some(warm_start))?;
    let members = base.members().count();
    let (mut net, fits) = fit_ensemble(
        &base,
        &fit_pairs(&kept),
        &member_seeds(seed, members),
        true,
        options,
    )?;
    net.provenance.tasks = results.len();
    net.provenance.update = "refit (warm)".into();
    Ok((net, fits, kept.len()))
}

// the results the admission rule keeps; none kept is an error.
fn admitted_results(
    scenario: Scenario,
    results: &[LoggedResult],
    rule: AdmissionRule,
) -> Result<Vec<&LoggedResult>, TrainError> {
    let kept: Vec<&LoggedResult> = results
        .iter()
        .filter(|r| admitted(rule, scenario, r))
        .collect();
    if kept.is_empty() {
        return Err(TrainError::Invalid(format!(
            "none of the {} logged results passes the admission rule; nothing to fit",
            results.len()
        )));
    }
    Ok(kept)
}

// the fit's (features, morphology) pairs of the kept results.
fn fit_pairs<'a>(kept: &[&'a LoggedResult]) -> Vec<FitPair<'a>> {
    kept.iter()
        .map(|r| FitPair {
            features: &r.features,
            morph: &r.morph,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_of_another_scenario_is_refused() {
        let s = Scenario::FlipBox;
        let mut header = vec!["scenario".to_string(), "task".into()];
        header.extend(s.feature_names().iter().map(|n| n.to_string()));
        header.extend((0..NUM_PARAMS).map(|k| format!("p0_{k}")));
        header.extend((0..NUM_PARAMS).map(|k| format!("p_{k}")));
        header.extend(["first_loss", "final_loss", "task_term"].map(String::from));
        let row = |name: &str| {
            let mut cells = vec![name.to_string(), "0".into()];
            cells.extend(std::iter::repeat_n("1".to_string(), header.len() - 2));
            cells.join(",")
        };
        let text = format!("{}\n{}\n", header.join(","), row("flip-box"));
        assert_eq!(parse_training_log(&text, "ok.csv", s).unwrap().len(), 1);
        let text = format!(
            "{}\n{}\n{}\n",
            header.join(","),
            row("flip-box"),
            row("turn-wheel")
        );
        let e = parse_training_log(&text, "mixed.csv", s)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("mixed.csv") && e.contains("line 3") && e.contains("turn-wheel"),
            "{e}"
        );
    }
}
