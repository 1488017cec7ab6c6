//! The 9 morphology parameters P (docs/scenarios.md §4.2): their count, names and box bounds,
//! and the check that a design lies inside them.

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
