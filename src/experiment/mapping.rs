//! The task-to-morphology mapping along one feature: each predicted P as one task feature sweeps
//! its range with the others held (does a bigger box ask for a longer finger?), with the
//! ensemble's spread around it, and the ground truth it should follow: the best frozen P at a
//! few values of the feature ([`truth_point`], in `mapping_truth.rs`). The studio's mapping view
//! and `experiment mapping` (CSV + PNG) share it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::mapping_truth::{TRUTH_HOW, TRUTH_NAME, TruthPoint, TruthSweep, truth_loss_panel};
use crate::morph::{NUM_PARAMS, PARAM_KEYS, param_label};
use crate::net::MorphNet;
use crate::report::{Formats, PARAM_COLORS, Panel, Series, write_panels, write_panels_shared};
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

// the feature's range, after checking the index and the task's length.
pub(super) fn checked_range(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
) -> Result<(f64, f64), TrainError> {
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
        let (m, s) = net.predict_with_spread(&f)?;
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

/// Size of the mapping figure in logical pixels (1/96 in): the width of both columns of a
/// two-column paper, 7 × 3.6 in (6.7 in with ground truth: its legend needs the room, and the
/// loss panel takes the bottom 2/7).
pub(crate) const MAPPING_SIZE: (u32, u32) = (672, 346);

/// Height of the mapping figure with ground truth, in logical pixels.
pub(crate) const MAPPING_TRUTH_HEIGHT: u32 = 640;

/// Writes `mapping.csv` and the figure `mapping.png` and/or `mapping.svg` (`formats`) of a sweep
/// into `dir` (the held task value marked; the ensemble's band mean ± spread around each
/// predicted curve, and `spread_<key>` columns in the CSV, when its members disagree; with
/// `truth`, each point's best frozen P as a marker per P component, and under it a small panel
/// of the three controls-only losses per point); returns the CSV's path and the figure's.
pub fn write_mapping(
    dir: &Path,
    net: &MorphNet,
    task: &[f64],
    sweep: &MappingSweep,
    truth: Option<&TruthSweep>,
    formats: Formats,
) -> Result<(PathBuf, Vec<PathBuf>), TrainError> {
    let feat = net.scenario.features()[sweep.feature];
    let csv = mapping_csv(feat.name, sweep);
    let csv_path = dir.join("mapping.csv");
    crate::fs::write_atomic(&csv_path, csv.as_bytes()).map_err(|e| TrainError::io(&csv_path, e))?;
    let points = truth.map_or(&[][..], |t| &t.points[..]);
    let mut panels = vec![mapping_panel(net, task, sweep, points)?];
    let png_path = dir.join("mapping.png");
    let title = format!(
        "{}: the task-to-morphology mapping along {}",
        net.scenario, feat.description
    );
    let figures = match truth.filter(|t| !t.points.is_empty()) {
        None => write_panels(&png_path, formats, &title, &panels, MAPPING_SIZE)?,
        Some(t) => {
            let x_label = panels[0].x_label.clone();
            panels.push(truth_loss_panel(&x_label, &t.points, &t.search));
            let size = (MAPPING_SIZE.0, MAPPING_TRUTH_HEIGHT);
            write_panels_shared(&png_path, formats, &title, (&panels, &[2.5, 1.0]), size)?
        }
    };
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
// the held task's prediction, the ground truth's best frozen P as dots.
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
                format!("{}, {TRUTH_NAME}", param_label(k)),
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
            "; dots: the {TRUTH_NAME} ({TRUTH_HOW}) at {}, lines the prediction",
            if truth.len() == 1 {
                "1 value".to_string()
            } else {
                format!("{} values", truth.len())
            }
        );
    }
    Ok(Panel {
        caption,
        x_label: format!("{} ({})", feat.name, feat.unit),
        y_label: if truth.is_empty() {
            "predicted P".into()
        } else {
            "P".into()
        },
        log_y: false,
        diagonal: false,
        x_integer: false,
        series,
    })
}

#[cfg(test)]
mod tests {
    use super::super::mapping_truth::{
        LOSS_LEGEND, TRUTH_CONTROL_SEED, truth_point, truth_search, write_truth_csv,
    };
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

    // the controls-only final loss at P (None: 1) from uniform:1, run as `design --method
    // diffhand-f --init-morph P` runs it.
    fn frozen_loss(task: &crate::task::Task, p: Option<[f64; NUM_PARAMS]>, iters: usize) -> f64 {
        use crate::task::{CodesignOptions, ControlInit, Method, NoObserver, codesign};
        let mut options = CodesignOptions::new(Method::DiffHandF);
        options.init_morph = p;
        options.controls = ControlInit::Uniform(TRUTH_CONTROL_SEED);
        options.lbfgsb.max_iter = iters;
        codesign(task, &options, &mut NoObserver).unwrap().loss
    }

    #[test]
    fn a_truth_point_is_inside_the_bounds_and_never_above_the_prediction_or_p1() {
        use crate::experiment::frozen_search::{FROM_P1, FROM_PREDICTED, FrozenSearch};
        use crate::task::{CancelFlag, Task};
        let s = Scenario::FlipBox;
        let net = net(s);
        let task = s.default_task();
        let (feature, value) = (4, 7.0);
        let search = FrozenSearch {
            starts: 2,
            steps: 2,
            max_iter: 3,
        };
        let cancel = CancelFlag::new();
        let t = truth_point(&net, &task, feature, value, &search, &cancel).unwrap();
        assert_eq!(t.value, value);
        assert!(t.from == FROM_PREDICTED || t.from == FROM_P1, "{}", t.from);
        for (k, p) in t.morph.iter().enumerate() {
            assert!(
                (net.bounds.lower[k]..=net.bounds.upper[k]).contains(p),
                "P{k} = {p}"
            );
        }
        // the two starts' losses are the diffhand-f runs at P = 1 and at the prediction.
        let mut f = task.clone();
        f[feature] = value;
        let at = Task::new(s, &f).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        let p1 = frozen_loss(&at, None, 3);
        let predicted = frozen_loss(&at, Some(net.predict(&f).unwrap()), 3);
        assert!(close(t.loss_p1, p1), "{} vs {p1}", t.loss_p1);
        assert!(
            close(t.loss_predicted, predicted),
            "{} vs {predicted}",
            t.loss_predicted
        );
        assert!(t.loss.is_finite() && t.loss <= t.loss_p1 && t.loss <= t.loss_predicted);
        // 4 runs of at most 3 iterations and 2 gradient episodes at least.
        assert!(t.episodes >= 4 * 3 + 2, "{}", t.episodes);
        // a bad feature index is an error naming it; so is a search without the prediction.
        let e = truth_point(&net, &task, 9, 1.0, &search, &cancel).unwrap_err();
        assert!(e.to_string().contains("feature index 9"), "{e}");
        let alone = FrozenSearch {
            starts: 1,
            ..search
        };
        let e = truth_point(&net, &task, feature, value, &alone, &cancel).unwrap_err();
        assert!(e.to_string().contains("--truth-starts 1"), "{e}");
        // a raised flag stops the search: an error, no point.
        cancel.cancel();
        assert!(truth_point(&net, &task, feature, value, &search, &cancel).is_err());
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
        let point = |value: f64, p: f64, loss: f64, from: &str| TruthPoint {
            value,
            morph: [p; 9],
            loss,
            loss_predicted: loss + 3.0,
            loss_p1: loss + 7.0,
            from: from.into(),
            episodes: 40,
        };
        let truth = TruthSweep {
            points: vec![
                point(2.0, 1.0, 10.0, "p1"),
                point(9.0, 1.5, 5.0, "predicted"),
            ],
            search: truth_search(s),
        };
        let (csv, figures) =
            write_mapping(&dir, &ens, &task, &sweep, Some(&truth), Formats::default()).unwrap();
        let text = std::fs::read_to_string(csv).unwrap();
        let header = text.lines().next().unwrap();
        assert!(
            header.starts_with("a,joint_1_width,") && header.ends_with(",spread_phalanx_2_length")
        );
        assert_eq!(figures, [dir.join("mapping.png"), dir.join("mapping.svg")]);
        assert!(figures.iter().all(|f| f.exists()));
        // the figure's loss panel: its legend names the three losses.
        let svg = std::fs::read_to_string(&figures[1]).unwrap();
        for label in LOSS_LEGEND {
            assert!(svg.contains(label), "{label} missing from the figure");
        }
        assert!(svg.contains("final loss") && svg.contains(TRUTH_NAME));
        let path = write_truth_csv(&dir, &ens, 2, &truth.points).unwrap();
        let t = std::fs::read_to_string(path).unwrap();
        let rows: Vec<&str> = t.lines().collect();
        assert_eq!(rows.len(), 3);
        let keys = PARAM_KEYS.join(",");
        let want = format!("a,{keys},best_loss,loss_predicted,loss_p1,best_from,episodes");
        assert_eq!(rows[0], want);
        assert!(rows[2].starts_with("9,1.5") && rows[2].ends_with(",5,8,12,predicted,40"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
