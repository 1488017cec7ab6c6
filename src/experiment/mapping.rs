//! The task-to-morphology mapping along one feature: each predicted P as one task feature sweeps
//! its range with the others held (does a bigger box ask for a longer finger?), with the
//! ensemble's spread around it, and the ground truth it should follow: co-design optima at a few
//! values of the feature ([`truth_point`]). The studio's mapping view and `experiment mapping`
//! (CSV + PNG) share it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::morph::{NUM_PARAMS, PARAM_KEYS, param_label};
use crate::net::MorphNet;
use crate::report::{Formats, PARAM_COLORS, Panel, Series, write_panels};
use crate::task::{
    CodesignOptions, CodesignResult, ControlInit, EpisodeObserver, Method, NoObserver, Task,
    codesign,
};
use crate::train::TrainError;

/// A sweep: the feature values and the prediction at each.
#[derive(Clone, Debug, PartialEq)]
pub struct MappingSweep {
    /// Index of the swept feature.
    pub feature: usize,
    /// The swept values.
    pub values: Vec<f64>,
    /// The prediction (the ensemble's mean) at each value.
    pub morphs: Vec<[f64; NUM_PARAMS]>,
    /// The ensemble's spread (standard deviation over its members) of each component at each
    /// value; zeros for a single network.
    pub spreads: Vec<[f64; NUM_PARAMS]>,
}

impl MappingSweep {
    /// Whether any component has a non-zero spread (an ensemble whose members disagree).
    pub fn has_spread(&self) -> bool {
        self.spreads.iter().flatten().any(|s| *s > 0.0)
    }
}

/// The prediction for `features` and its spread over the ensemble's members: exactly
/// [`MorphNet::predict`] and zeros for a single network, [`MorphNet::predict_spread`] otherwise.
pub fn predict_with_spread(
    net: &MorphNet,
    features: &[f64],
) -> Result<([f64; NUM_PARAMS], [f64; NUM_PARAMS]), TrainError> {
    if net.num_members() == 1 {
        Ok((net.predict(features)?, [0.0; NUM_PARAMS]))
    } else {
        Ok(net.predict_spread(features)?)
    }
}

// the feature's range, after checking the index and the task's length.
fn checked_range(net: &MorphNet, task: &[f64], feature: usize) -> Result<(f64, f64), TrainError> {
    let Some(&(lo, hi)) = net.feature_ranges.get(feature) else {
        return Err(TrainError::Invalid(format!(
            "feature index {feature}: {} has {} features",
            net.scenario,
            net.feature_ranges.len()
        )));
    };
    if task.len() != net.feature_ranges.len() {
        return Err(TrainError::Invalid(format!(
            "{} takes {} task features, got {}",
            net.scenario,
            net.feature_ranges.len(),
            task.len()
        )));
    }
    Ok((lo, hi))
}

/// Sweeps feature `feature` of `task` over its range in `points` steps (at least 2) and predicts
/// P at each.
pub fn sweep_feature(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
    points: usize,
) -> Result<MappingSweep, TrainError> {
    let (lo, hi) = checked_range(net, task, feature)?;
    let n = points.max(2);
    let mut f = task.to_vec();
    let mut values = Vec::with_capacity(n);
    let mut morphs = Vec::with_capacity(n);
    let mut spreads = Vec::with_capacity(n);
    for k in 0..n {
        let v = lo + (hi - lo) * k as f64 / (n - 1) as f64;
        f[feature] = v;
        let (m, s) = predict_with_spread(net, &f)?;
        morphs.push(m);
        spreads.push(s);
        values.push(v);
    }
    Ok(MappingSweep {
        feature,
        values,
        morphs,
        spreads,
    })
}

/// Where a ground-truth point's co-design started: the network's prediction.
pub const FROM_PREDICTION: &str = "prediction";
/// Where a ground-truth point's co-design started: P = 1 (DiffHand's start).
pub const FROM_ONES: &str = "ones";

/// L-BFGS-B iterations of each co-design of a ground-truth point by default (training's cap).
pub const TRUTH_MAX_ITER: usize = crate::train::TRAIN_MAX_ITER;

/// The ground truth of the mapping at one value of the swept feature: the co-design optimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TruthPoint {
    /// The swept feature's value (the other features held at the task).
    pub value: f64,
    /// The optimised morphology P (the final iterate of the lower run).
    pub morph: [f64; NUM_PARAMS],
    /// Its final loss.
    pub loss: f64,
    /// Which start gave it: [`FROM_PREDICTION`] or [`FROM_ONES`].
    pub from: &'static str,
}

/// `n` evenly spaced values of `range`, both ends included (its middle for `n = 1`).
pub fn truth_values(range: (f64, f64), n: usize) -> Vec<f64> {
    let (lo, hi) = range;
    match n {
        0 => Vec::new(),
        1 => vec![0.5 * (lo + hi)],
        _ => (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect(),
    }
}

// one diffhand-style co-design of `task` from `init` (None: P = 1), seen by `observer`.
fn truth_run(
    task: &Task,
    init: Option<[f64; NUM_PARAMS]>,
    max_iter: usize,
    observer: &mut dyn EpisodeObserver,
) -> Result<CodesignResult, TrainError> {
    let mut options = CodesignOptions::new(Method::DiffHand);
    options.init_morph = init;
    options.controls = ControlInit::Uniform(1);
    options.lbfgsb.max_iter = max_iter.max(1);
    Ok(codesign(task, &options, observer)?)
}

// P_truth(v) = P* of argmin over s in {net(T_v), 1} of J(codesign from s), T_v = task with
// feature := v.
/// The ground truth at `value` of feature `feature`, the other features held at `task`: two
/// single-start `diffhand`-style co-designs with the same seeded control start (`uniform:1`)
/// and at most `max_iter` L-BFGS-B iterations each ([`TRUTH_MAX_ITER`] by default), one from
/// the network's prediction and one from P = 1; the lower final loss's P (the prediction's on
/// ties).
pub fn truth_point(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
    value: f64,
    max_iter: usize,
) -> Result<TruthPoint, TrainError> {
    truth_point_observed(net, task, feature, value, max_iter, &mut NoObserver)
}

/// [`truth_point`] with both co-designs seen by `observer` (e.g. a [`crate::task::CancelFlag`]
/// that stops them; a stopped point is no optimum, the caller discards it).
pub fn truth_point_observed(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
    value: f64,
    max_iter: usize,
    observer: &mut dyn EpisodeObserver,
) -> Result<TruthPoint, TrainError> {
    let scene = net.scenario.scene()?;
    truth_point_in(net, &scene, task, feature, value, max_iter, observer)
}

/// [`truth_point_observed`] in `scene` (the scenario's scene, or one with an OBJ hull in place
/// of its movable object: `experiment mapping --object`).
pub fn truth_point_in(
    net: &MorphNet,
    scene: &crate::task::Scene,
    task: &[f64],
    feature: usize,
    value: f64,
    max_iter: usize,
    observer: &mut dyn EpisodeObserver,
) -> Result<TruthPoint, TrainError> {
    checked_range(net, task, feature)?;
    let mut f = task.to_vec();
    f[feature] = value;
    let t = Task::with_scene(net.scenario, scene.clone(), &f)?;
    let predicted = net.predict(&f)?;
    let a = truth_run(&t, Some(predicted), max_iter, observer)?;
    let b = truth_run(&t, None, max_iter, observer)?;
    let (r, from) = if b.loss < a.loss || !a.loss.is_finite() {
        (b, FROM_ONES)
    } else {
        (a, FROM_PREDICTION)
    };
    Ok(TruthPoint {
        value,
        morph: r.morph,
        loss: r.loss,
        from,
    })
}

/// The ground truth at `n` evenly spaced values of feature `feature` ([`truth_values`]), the
/// other features held at `task`, each point a [`truth_point`] (the points run in parallel).
pub fn truth_points(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
    n: usize,
    max_iter: usize,
) -> Result<Vec<TruthPoint>, TrainError> {
    truth_points_in(net, &net.scenario.scene()?, task, feature, n, max_iter)
}

/// [`truth_points`] in `scene` (as [`truth_point_in`]).
pub fn truth_points_in(
    net: &MorphNet,
    scene: &crate::task::Scene,
    task: &[f64],
    feature: usize,
    n: usize,
    max_iter: usize,
) -> Result<Vec<TruthPoint>, TrainError> {
    let range = checked_range(net, task, feature)?;
    truth_values(range, n)
        .into_par_iter()
        .map(|v| truth_point_in(net, scene, task, feature, v, max_iter, &mut NoObserver))
        .collect()
}

/// Size of the mapping figure in logical pixels (1/96 in): the width of both columns of a
/// two-column paper, 7 × 3.6 in (4.2 in with ground truth, whose legend needs the room).
pub const MAPPING_SIZE: (u32, u32) = (672, 346);

/// Writes `mapping.csv` and the figure `mapping.png` and/or `mapping.svg` (`formats`) of a sweep
/// into `dir` (the held task value marked; the ensemble's band mean ± spread around each
/// predicted curve, and `spread_<key>` columns in the CSV, when its members disagree; each
/// ground-truth point of `truth` as a marker per P component); returns the CSV's path and the
/// figure's.
pub fn write_mapping(
    dir: &Path,
    net: &MorphNet,
    task: &[f64],
    sweep: &MappingSweep,
    truth: &[TruthPoint],
    formats: Formats,
) -> Result<(PathBuf, Vec<PathBuf>), TrainError> {
    let feat = net.scenario.features()[sweep.feature];
    let csv = mapping_csv(feat.name, sweep);
    let csv_path = dir.join("mapping.csv");
    crate::fs::write_atomic(&csv_path, csv.as_bytes()).map_err(|e| TrainError::io(&csv_path, e))?;
    let panel = mapping_panel(net, task, sweep, truth)?;
    let png_path = dir.join("mapping.png");
    let title = format!(
        "{}: the task-to-morphology mapping along {}",
        net.scenario, feat.description
    );
    let size = if truth.is_empty() {
        MAPPING_SIZE
    } else {
        (MAPPING_SIZE.0, MAPPING_SIZE.1 * 7 / 6)
    };
    let figures = write_panels(&png_path, formats, &title, &[panel], size)?;
    Ok((csv_path, figures))
}

// the text of mapping.csv: the swept feature `name`, each parameter by its key, and with an
// ensemble's spread its `spread_<key>` columns.
fn mapping_csv(name: &str, sweep: &MappingSweep) -> String {
    let spread = sweep.has_spread();
    let mut csv = String::from(name);
    for key in PARAM_KEYS {
        let _ = write!(csv, ",{key}");
    }
    if spread {
        for key in PARAM_KEYS {
            let _ = write!(csv, ",spread_{key}");
        }
    }
    csv.push('\n');
    for ((v, p), sd) in sweep.values.iter().zip(&sweep.morphs).zip(&sweep.spreads) {
        let _ = write!(csv, "{v}");
        for x in p {
            let _ = write!(csv, ",{x}");
        }
        if spread {
            for x in sd {
                let _ = write!(csv, ",{x}");
            }
        }
        csv.push('\n');
    }
    csv
}

// the mapping figure's panel: a line per parameter (with its band when the members disagree),
// the held task's prediction, the ground-truth optima as dots.
fn mapping_panel(
    net: &MorphNet,
    task: &[f64],
    sweep: &MappingSweep,
    truth: &[TruthPoint],
) -> Result<Panel, TrainError> {
    let feat = net.scenario.features()[sweep.feature];
    let spread = sweep.has_spread();
    let b = &net.bounds;
    let mut series: Vec<Series> = (0..9)
        .map(|k| {
            let (r, g, bl) = PARAM_COLORS[k];
            let mut line = Series::line(
                param_label(k),
                (r, g, bl),
                sweep
                    .values
                    .iter()
                    .zip(&sweep.morphs)
                    .map(|(v, p)| (*v, p[k]))
                    .collect(),
            );
            if spread {
                line.band = sweep
                    .values
                    .iter()
                    .zip(sweep.morphs.iter().zip(&sweep.spreads))
                    .map(|(v, (p, sd))| {
                        let (lo, hi) = (b.lower[k], b.upper[k]);
                        (*v, (p[k] - sd[k]).max(lo), (p[k] + sd[k]).min(hi))
                    })
                    .collect();
            }
            line
        })
        .collect();
    let here = task[sweep.feature];
    let at = net.predict(task)?;
    series.push(Series::points(
        format!("this task ({} = {here})", feat.name),
        (0, 0, 0),
        at.iter().map(|p| (here, *p)).collect(),
    ));
    if !truth.is_empty() {
        series.extend((0..9).map(|k| {
            Series::points(
                format!("{} optimum", param_label(k)),
                PARAM_COLORS[k],
                truth.iter().map(|t| (t.value, t.morph[k])).collect(),
            )
        }));
    }
    let mut caption = format!(
        "predicted P as {} sweeps [{}, {}] {}",
        feat.description, feat.range.0, feat.range.1, feat.unit
    );
    if spread {
        let _ = write!(
            caption,
            "; bands: mean ± spread of {} members",
            net.num_members()
        );
    }
    if !truth.is_empty() {
        let _ = write!(
            caption,
            "; dots: co-design optima at {} values",
            truth.len()
        );
    }
    Ok(Panel {
        caption,
        x_label: format!("{} ({})", feat.name, feat.unit),
        y_label: if truth.is_empty() {
            "predicted P".into()
        } else {
            "P (lines: predicted, dots: co-design optimum)".into()
        },
        log_y: false,
        diagonal: false,
        x_integer: false,
        series,
    })
}

/// Writes the ground-truth points as `mapping_truth.csv` into `dir` (columns: the swept feature's
/// value, the parameters by `PARAM_KEYS`, `loss`, `from`); returns its path.
pub fn write_truth_csv(
    dir: &Path,
    net: &MorphNet,
    feature: usize,
    truth: &[TruthPoint],
) -> Result<PathBuf, TrainError> {
    let name = net
        .scenario
        .features()
        .get(feature)
        .map_or("value", |f| f.name);
    let mut csv = String::from(name);
    for key in PARAM_KEYS {
        let _ = write!(csv, ",{key}");
    }
    csv.push_str(",loss,from\n");
    for t in truth {
        let _ = write!(csv, "{}", t.value);
        for x in &t.morph {
            let _ = write!(csv, ",{x}");
        }
        let _ = writeln!(csv, ",{},{}", t.loss, t.from);
    }
    let path = dir.join("mapping_truth.csv");
    crate::fs::write_atomic(&path, csv.as_bytes()).map_err(|e| TrainError::io(&path, e))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::morph::DesignBounds;
    use crate::task::Scenario;

    // a small untrained network for `s` whose prediction is not P = 1.
    fn net(s: Scenario) -> MorphNet {
        let b = Scenario::scene(s).unwrap().morph_bounds;
        let mut net = MorphNet::new(s, DesignBounds::uniform(b.0, b.1), &[8], 3).unwrap();
        if let Some(last) = net.mlp.layers.last_mut() {
            for (i, v) in last.bias.iter_mut().enumerate() {
                *v = if i % 2 == 0 { 0.4 } else { -0.4 };
            }
        }
        net
    }

    #[test]
    fn truth_values_are_evenly_spaced_with_both_ends() {
        assert_eq!(truth_values((2.0, 9.0), 8).len(), 8);
        assert_eq!(truth_values((0.0, 1.0), 3), vec![0.0, 0.5, 1.0]);
        assert_eq!(truth_values((0.0, 1.0), 1), vec![0.5]);
        assert!(truth_values((0.0, 1.0), 0).is_empty());
    }

    #[test]
    fn a_truth_point_is_inside_the_bounds_and_not_above_the_codesign_from_one() {
        let s = Scenario::FlipBox;
        let net = net(s);
        let task = s.default_task();
        let (feature, value, iters) = (4, 7.0, 3);
        let t = truth_point(&net, &task, feature, value, iters).unwrap();
        assert_eq!(t.value, value);
        assert!(
            t.from == FROM_PREDICTION || t.from == FROM_ONES,
            "{}",
            t.from
        );
        for (k, p) in t.morph.iter().enumerate() {
            assert!(
                (net.bounds.lower[k]..=net.bounds.upper[k]).contains(p),
                "P{k} = {p}"
            );
        }
        // the co-design from P = 1 alone, the same start and budget.
        let mut f = task.clone();
        f[feature] = value;
        let one = truth_run(&Task::new(s, &f).unwrap(), None, iters, &mut NoObserver).unwrap();
        assert!(
            t.loss.is_finite() && t.loss <= one.loss,
            "{} vs {}",
            t.loss,
            one.loss
        );
        if t.from == FROM_ONES {
            assert_eq!(t.morph, one.morph);
        }
        // a bad feature index is an error naming it.
        let e = truth_point(&net, &task, 9, 1.0, iters).unwrap_err();
        assert!(e.to_string().contains("feature index 9"), "{e}");
    }

    #[test]
    fn the_mapping_files_hold_the_spread_and_the_truth_points() {
        let s = Scenario::FlipBox;
        let mut ens = net(s);
        ens.others.push(net(s).mlp);
        ens.others[0].layers[0].bias[0] += 1.5;
        let task = s.default_task();
        let sweep = sweep_feature(&ens, &task, 2, 5).unwrap();
        assert!(sweep.has_spread());
        assert_eq!(
            sweep.morphs[1],
            ens.predict(&{
                let mut f = task.clone();
                f[2] = sweep.values[1];
                f
            })
            .unwrap()
        );
        let single = sweep_feature(&net(s), &task, 2, 5).unwrap();
        assert!(!single.has_spread());
        let dir = std::env::temp_dir().join(format!("t2m_mapping_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let truth = vec![
            TruthPoint {
                value: 2.0,
                morph: [1.0; 9],
                loss: 10.0,
                from: FROM_ONES,
            },
            TruthPoint {
                value: 9.0,
                morph: [1.5; 9],
                loss: 5.0,
                from: FROM_PREDICTION,
            },
        ];
        let (csv, figures) =
            write_mapping(&dir, &ens, &task, &sweep, &truth, Formats::default()).unwrap();
        let text = std::fs::read_to_string(csv).unwrap();
        let header = text.lines().next().unwrap();
        assert!(
            header.starts_with("a,joint_1_width,") && header.ends_with(",spread_phalanx_2_length")
        );
        assert_eq!(figures, [dir.join("mapping.png"), dir.join("mapping.svg")]);
        assert!(figures.iter().all(|f| f.exists()));
        let t = std::fs::read_to_string(write_truth_csv(&dir, &ens, 2, &truth).unwrap()).unwrap();
        let rows: Vec<&str> = t.lines().collect();
        assert_eq!(rows.len(), 3);
        assert!(rows[0].starts_with("a,joint_1_width,") && rows[0].ends_with(",loss,from"));
        assert!(rows[2].starts_with("9,1.5") && rows[2].ends_with(",5,prediction"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
