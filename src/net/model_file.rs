//! Model files: a [`MorphNet`] as JSON with everything needed to use it safely — format version,
//! scenario, feature names and ranges, morphology bounds, hidden sizes, weights and provenance.
//! Loading checks all of it and names the file in every error.

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::error::NetError;
use super::mlp::{Layer, Mlp};
use super::morph_net::{MorphNet, Provenance};
use crate::morph::{DesignBounds, NUM_PARAMS};
use crate::task::Scenario;

/// The `format` field of every model file.
pub const MODEL_FORMAT: &str = "task2morph-morphnet";

/// The model file format version this build writes (version 2 added the ensemble's other
/// members, `others`; version 1 files, a single network, still load).
pub const MODEL_FORMAT_VERSION: u32 = 2;

/// One feature as recorded in a model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureRecord {
    /// Feature name.
    pub name: String,
    /// Lower end of its range.
    pub lo: f64,
    /// Upper end of its range.
    pub hi: f64,
}

/// One layer as recorded in a model file: weight rows and biases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerRecord {
    /// `(n_out, n_in)` weights, one row per output.
    pub weight: Vec<Vec<f64>>,
    /// `(n_out,)` biases.
    pub bias: Vec<f64>,
}

/// The serialised form of a [`MorphNet`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Always [`MODEL_FORMAT`].
    pub format: String,
    /// [`MODEL_FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// Scenario name.
    pub scenario: String,
    /// The input features in order, with the ranges that normalise them.
    pub features: Vec<FeatureRecord>,
    /// Lower morphology bounds (9).
    pub morph_lower: Vec<f64>,
    /// Upper morphology bounds (9).
    pub morph_upper: Vec<f64>,
    /// Hidden layer sizes.
    pub hidden: Vec<usize>,
    /// Output mapping: always `sigmoid-into-bounds`.
    pub output: String,
    /// The layers of the (first) network, input side first.
    pub layers: Vec<LayerRecord>,
    /// The layers of the ensemble's other members (version 2; empty for a single network).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub others: Vec<Vec<LayerRecord>>,
    /// How the network was made.
    pub provenance: Provenance,
}

// the output mapping this build implements.
const OUTPUT_MAPPING: &str = "sigmoid-into-bounds";

// the file form of one MLP's layers.
fn layer_records(mlp: &Mlp) -> Vec<LayerRecord> {
    mlp.layers
        .iter()
        .map(|l| LayerRecord {
            weight: l
                .weight
                .row_iter()
                .map(|r| r.iter().copied().collect())
                .collect(),
            bias: l.bias.iter().copied().collect(),
        })
        .collect()
}

// the MLP of a member's layer records, checked; `what` names the member in errors.
fn mlp_of(records: &[LayerRecord], what: &str) -> Result<Mlp, String> {
    let mut layers = Vec::with_capacity(records.len());
    for (l, rec) in records.iter().enumerate() {
        let n_out = rec.weight.len();
        let n_in = rec.weight.first().map_or(0, Vec::len);
        if n_out == 0 || n_in == 0 {
            return Err(format!("{what}layer {l} has an empty weight matrix"));
        }
        if let Some(r) = rec.weight.iter().position(|row| row.len() != n_in) {
            return Err(format!(
                "{what}layer {l} weight row {r} has {} values, row 0 has {n_in}",
                rec.weight[r].len()
            ));
        }
        layers.push(Layer {
            weight: DMatrix::from_fn(n_out, n_in, |i, j| rec.weight[i][j]),
            bias: DVector::from_vec(rec.bias.clone()),
        });
    }
    let mlp = Mlp { layers };
    mlp.check().map_err(|e| format!("{what}{e}"))?;
    Ok(mlp)
}

impl ModelFile {
    /// The file form of `net`.
    pub fn from_net(net: &MorphNet) -> ModelFile {
        let feats = net.scenario.features();
        ModelFile {
            format: MODEL_FORMAT.into(),
            format_version: MODEL_FORMAT_VERSION,
            scenario: net.scenario.name().into(),
            features: feats
                .iter()
                .zip(&net.feature_ranges)
                .map(|(f, r)| FeatureRecord {
                    name: f.name.into(),
                    lo: r.0,
                    hi: r.1,
                })
                .collect(),
            morph_lower: net.bounds.lower.to_vec(),
            morph_upper: net.bounds.upper.to_vec(),
            hidden: net.hidden(),
            output: OUTPUT_MAPPING.into(),
            layers: layer_records(&net.mlp),
            others: net.others.iter().map(layer_records).collect(),
            provenance: net.provenance.clone(),
        }
    }

    /// The network of this file, checked against `expected` (when given); `file` names the
    /// source in errors.
    pub fn into_net(self, file: &str, expected: Option<Scenario>) -> Result<MorphNet, NetError> {
        let bad = |reason: String| NetError::ModelFile {
            file: file.to_string(),
            reason,
        };
        let scenario = self.check_header(expected).map_err(bad)?;
        self.check_features(scenario).map_err(bad)?;
        let bounds = self.bounds().map_err(bad)?;
        let (mlp, others) = self.networks(scenario).map_err(bad)?;
        Ok(MorphNet {
            scenario,
            feature_ranges: self.features.iter().map(|f| (f.lo, f.hi)).collect(),
            bounds,
            mlp,
            others,
            provenance: self.provenance,
        })
    }

    // The format, its version, the scenario (`expected`, when given) and the output mapping;
    // the scenario.
    fn check_header(&self, expected: Option<Scenario>) -> Result<Scenario, String> {
        if self.format != MODEL_FORMAT {
            return Err(format!(
                "format {:?} is not a task2morph model ({MODEL_FORMAT:?})",
                self.format
            ));
        }
        if !(1..=MODEL_FORMAT_VERSION).contains(&self.format_version) {
            return Err(format!(
                "format version {} (this build reads versions 1 to {MODEL_FORMAT_VERSION})",
                self.format_version
            ));
        }
        if self.format_version == 1 && !self.others.is_empty() {
            return Err("a version 1 file holds one network, but this one lists `others`".into());
        }
        let scenario = Scenario::from_name(&self.scenario).map_err(|e| e.to_string())?;
        if let Some(want) = expected
            && want != scenario
        {
            return Err(format!("it is a model for {scenario}, not for {want}"));
        }
        if self.output != OUTPUT_MAPPING {
            return Err(format!(
                "output mapping {:?} (this build has {OUTPUT_MAPPING:?})",
                self.output
            ));
        }
        Ok(scenario)
    }

    // The features: the scenario's, in order, with its ranges.
    fn check_features(&self, scenario: Scenario) -> Result<(), String> {
        let names: Vec<&str> = self.features.iter().map(|f| f.name.as_str()).collect();
        if names != scenario.feature_names() {
            return Err(format!(
                "features {names:?} are not the features of {scenario} ({:?})",
                scenario.feature_names()
            ));
        }
        for (f, spec) in self.features.iter().zip(scenario.features()) {
            if !(f.lo.is_finite() && f.hi.is_finite() && f.lo < f.hi) {
                return Err(format!(
                    "feature {} has the range [{}, {}]",
                    f.name, f.lo, f.hi
                ));
            }
            if (f.lo, f.hi) != spec.range {
                return Err(format!(
                    "feature {} range [{}, {}] differs from the scenario's [{}, {}]",
                    f.name, f.lo, f.hi, spec.range.0, spec.range.1
                ));
            }
        }
        Ok(())
    }

    // The P bounds: 9 values each, every one an interval.
    fn bounds(&self) -> Result<DesignBounds, String> {
        let bound = |v: &[f64], which: &str| -> Result<[f64; NUM_PARAMS], String> {
            v.try_into()
                .map_err(|_| format!("morph_{which} has {} values, not {NUM_PARAMS}", v.len()))
        };
        let lower = bound(&self.morph_lower, "lower")?;
        let upper = bound(&self.morph_upper, "upper")?;
        for i in 0..NUM_PARAMS {
            if !(lower[i].is_finite() && upper[i].is_finite() && lower[i] < upper[i]) {
                return Err(format!(
                    "bounds of P{i} [{}, {}] are not an interval",
                    lower[i], upper[i]
                ));
            }
        }
        Ok(DesignBounds { lower, upper })
    }

    // The first network and the other members, each with the layer sizes of the scenario's
    // features, the hidden layers and the 9 outputs.
    fn networks(&self, scenario: Scenario) -> Result<(Mlp, Vec<Mlp>), String> {
        let mlp = mlp_of(&self.layers, "")?;
        let others = self
            .others
            .iter()
            .enumerate()
            .map(|(k, m)| mlp_of(m, &format!("member {}: ", k + 1)))
            .collect::<Result<Vec<_>, _>>()?;
        let features = scenario.features().len();
        let mut want = vec![features];
        want.extend_from_slice(&self.hidden);
        want.push(NUM_PARAMS);
        for (k, m) in std::iter::once(&mlp).chain(&others).enumerate() {
            if m.sizes() != want {
                return Err(format!(
                    "member {k}: layer sizes {:?} do not match {features} features, hidden {:?} and {NUM_PARAMS} outputs",
                    m.sizes(),
                    self.hidden
                ));
            }
        }
        Ok((mlp, others))
    }
}

impl MorphNet {
    /// The model file text (JSON; floats round-trip bit-exactly).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&ModelFile::from_net(self))
            .expect("a model file always serialises")
    }

    /// A network from model file text; `file` names the source in errors, `expected` (when
    /// given) is the scenario it must be for.
    pub fn from_json(
        text: &str,
        file: &str,
        expected: Option<Scenario>,
    ) -> Result<MorphNet, NetError> {
        let mf: ModelFile = serde_json::from_str(text).map_err(|e| NetError::ModelFile {
            file: file.to_string(),
            reason: crate::one_line::json_error_reason(&e),
        })?;
        mf.into_net(file, expected)
    }

    /// Saves the model file to `path` atomically.
    pub fn save(&self, path: &Path) -> Result<(), NetError> {
        crate::fs::write_atomic(path, self.to_json().as_bytes()).map_err(|source| NetError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Loads a model file, checked against `expected` when given.
    pub fn load(path: &Path, expected: Option<Scenario>) -> Result<MorphNet, NetError> {
        let text = std::fs::read_to_string(path).map_err(|source| NetError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&text, &path.display().to_string(), expected)
    }
}
