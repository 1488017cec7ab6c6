//! The 9 morphology parameters P (docs/scenarios.md §4.2): their count, names and box bounds,
//! and the check that a design lies inside them. This is the one place their names come from:
//! parameter k (0-based, P0..P8) is labelled [`param_label`] ("P0 joint 1 width") in figures,
//! sliders and messages, and named [`PARAM_KEYS`] (`joint_1_width`) in CSV columns, Rerun entity
//! paths and `scenarios --json`.

use super::MorphError;

/// Number of design parameters.
pub const NUM_PARAMS: usize = 9;

/// Human-readable names of the 9 design parameters (for sliders and messages).
pub const PARAM_NAMES: [&str; NUM_PARAMS] = [
    "joint 1 width",
    "joint 2 width",
    "tip base height",
    "tip base width",
    "tip end height",
    "tip end width",
    "phalanx 0 length",
    "phalanx 1 length",
    "phalanx 2 length",
];

/// The names of the 9 design parameters in files and paths: [`PARAM_NAMES`] with underscores
/// (CSV columns, Rerun entity paths `morph/p/<key>`, `scenarios --json`).
pub const PARAM_KEYS: [&str; NUM_PARAMS] = [
    "joint_1_width",
    "joint_2_width",
    "tip_base_height",
    "tip_base_width",
    "tip_end_height",
    "tip_end_width",
    "phalanx_0_length",
    "phalanx_1_length",
    "phalanx_2_length",
];

/// The label of design parameter `k` (0-based) in figures, sliders and messages: its index and
/// name, e.g. `P0 joint 1 width`; `P?` for an index past the last.
pub fn param_label(k: usize) -> String {
    match PARAM_NAMES.get(k) {
        Some(name) => format!("P{k} {name}"),
        None => format!("P{k}?"),
    }
}

/// The 9 parameters as `scenarios --json` (and Python's `scenarios()`) lists them: per
/// parameter its `index` (0-based), `key` ([`PARAM_KEYS`]), `name` ([`PARAM_NAMES`]) and `label`
/// ([`param_label`]).
pub fn param_table() -> Vec<serde_json::Value> {
    (0..NUM_PARAMS)
        .map(|k| {
            serde_json::json!({
                "index": k, "key": PARAM_KEYS[k], "name": PARAM_NAMES[k], "label": param_label(k),
            })
        })
        .collect()
}

/// Box bounds on the design parameters (default [0.5, 3] for all 9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignBounds {
    /// Lower bounds.
    pub lower: [f64; NUM_PARAMS],
    /// Upper bounds.
    pub upper: [f64; NUM_PARAMS],
}

impl Default for DesignBounds {
    // the default bounds [0.5, 3] of docs/scenarios.md §4.2 / §12.8 (T2M training).
    fn default() -> Self {
        Self::uniform(0.5, 3.0)
    }
}

impl DesignBounds {
    /// The same bounds `[lo, hi]` for every parameter.
    pub fn uniform(lo: f64, hi: f64) -> Self {
        Self {
            lower: [lo; NUM_PARAMS],
            upper: [hi; NUM_PARAMS],
        }
    }

    /// Checks that every parameter is finite and inside its bounds; the error names the first
    /// offending index and value.
    pub fn check(&self, p: &[f64; NUM_PARAMS]) -> Result<(), MorphError> {
        for (i, &v) in p.iter().enumerate() {
            if !v.is_finite() {
                return Err(MorphError::InvalidParameter {
                    index: i,
                    value: v,
                    reason: format!("{} is not finite", PARAM_NAMES[i]),
                });
            }
            if v < self.lower[i] || v > self.upper[i] {
                return Err(MorphError::InvalidParameter {
                    index: i,
                    value: v,
                    reason: format!(
                        "{} is outside its bounds [{}, {}]",
                        PARAM_NAMES[i], self.lower[i], self.upper[i]
                    ),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_labels_are_the_names() {
        for k in 0..NUM_PARAMS {
            assert_eq!(PARAM_KEYS[k], PARAM_NAMES[k].replace(' ', "_"));
        }
        assert_eq!(param_label(0), "P0 joint 1 width");
        assert_eq!(param_label(8), "P8 phalanx 2 length");
    }
}
