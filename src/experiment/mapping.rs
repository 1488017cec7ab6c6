//! The task-to-morphology mapping along one feature: each predicted P as one task feature sweeps
//! its range with the others held (does a bigger box ask for a longer finger?). The studio's
//! mapping view and `experiment mapping` (CSV + PNG) share it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::morph::design::PARAM_NAMES;
use crate::net::MorphNet;
use crate::report::{PARAM_COLORS, Panel, Series, write_panels};
use crate::train::TrainError;

/// A sweep: the feature values and the prediction at each.
#[derive(Clone, Debug, PartialEq)]
pub struct MappingSweep {
    /// Index of the swept feature.
    pub feature: usize,
    /// The swept values.
    pub values: Vec<f64>,
    /// The prediction at each value.
    pub morphs: Vec<[f64; 9]>,
}

/// Sweeps feature `feature` of `task` over its range in `points` steps (at least 2) and predicts
/// P at each.
pub fn sweep_feature(
    net: &MorphNet,
    task: &[f64],
    feature: usize,
    points: usize,
) -> Result<MappingSweep, TrainError> {
    let Some(&(lo, hi)) = net.feature_ranges.get(feature) else {
        return Err(TrainError::Invalid(format!(
            "feature index {feature}: {} has {} features",
            net.scenario,
            net.feature_ranges.len()
        )));
    };
    let n = points.max(2);
    let mut f = task.to_vec();
    let mut values = Vec::with_capacity(n);
    let mut morphs = Vec::with_capacity(n);
    for k in 0..n {
        let v = lo + (hi - lo) * k as f64 / (n - 1) as f64;
        let last = f.len().saturating_sub(1);
        f[feature.min(last)] = v;
        morphs.push(net.predict(&f)?);
        values.push(v);
    }
    Ok(MappingSweep {
        feature,
        values,
        morphs,
    })
}

/// Writes `mapping.csv` and `mapping.png` of a sweep into `dir` (the held task value marked);
/// returns their paths.
pub fn write_mapping(
    dir: &Path,
    net: &MorphNet,
    task: &[f64],
    sweep: &MappingSweep,
) -> Result<(PathBuf, PathBuf), TrainError> {
    let feat = net.scenario.features()[sweep.feature];
    let mut csv = String::from(feat.name);
    for k in 0..9 {
        let _ = write!(csv, ",p_{k}");
    }
    csv.push('\n');
    for (v, p) in sweep.values.iter().zip(&sweep.morphs) {
        let _ = write!(csv, "{v}");
        for x in p {
            let _ = write!(csv, ",{x}");
        }
        csv.push('\n');
    }
    let csv_path = dir.join("mapping.csv");
    crate::fs::write_atomic(&csv_path, csv.as_bytes()).map_err(|e| TrainError::io(&csv_path, e))?;
    let mut series: Vec<Series> = (0..9)
        .map(|k| {
            let (r, g, b) = PARAM_COLORS[k];
            Series::line(
                format!("P{k} {}", PARAM_NAMES[k]),
                (r, g, b),
                sweep
                    .values
                    .iter()
                    .zip(&sweep.morphs)
                    .map(|(v, p)| (*v, p[k]))
                    .collect(),
            )
        })
        .collect();
    let here = task[sweep.feature];
    let at = net.predict(task)?;
    series.push(Series::points(
        format!("this task ({} = {here})", feat.name),
        (0, 0, 0),
        at.iter().map(|p| (here, *p)).collect(),
    ));
    let panel = Panel {
        caption: format!(
            "predicted P as {} sweeps [{}, {}] {}",
            feat.description, feat.range.0, feat.range.1, feat.unit
        ),
        x_label: format!("{} ({})", feat.name, feat.unit),
        y_label: "predicted P".into(),
        log_y: false,
        diagonal: false,
        series,
    };
    let png_path = dir.join("mapping.png");
    let title = format!(
        "{}: the task-to-morphology mapping along {}",
        net.scenario, feat.description
    );
    write_panels(&png_path, &title, &[panel], (960, 640))?;
    Ok((csv_path, png_path))
}
