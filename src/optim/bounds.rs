//! Box bounds: validation, projection and the projected gradient.

use super::error::OptimError;

// Checks that the bounds fit x0, are ordered and admit a finite value, and that x0 is finite.
pub(crate) fn validate<E>(x0: &[f64], lower: &[f64], upper: &[f64]) -> Result<(), OptimError<E>> {
    if x0.is_empty() {
        return Err(OptimError::EmptyStart);
    }
    for (side, bounds) in [("lower", lower), ("upper", upper)] {
        if bounds.len() != x0.len() {
            return Err(OptimError::BoundsLength {
                side,
                expected: x0.len(),
                found: bounds.len(),
            });
        }
    }
    for (index, (&lo, &hi)) in lower.iter().zip(upper).enumerate() {
        if lo.is_nan() || hi.is_nan() || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(OptimError::InvalidBound {
                index,
                lower: lo,
                upper: hi,
            });
        }
        if lo > hi {
            return Err(OptimError::InvertedBounds {
                index,
                lower: lo,
                upper: hi,
            });
        }
    }
    if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(OptimError::NonFiniteStart { index, value });
    }
    Ok(())
}

// Returns x clamped component-wise into [lower, upper].
pub(crate) fn project(x: &[f64], lower: &[f64], upper: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(lower.iter().zip(upper))
        .map(|(&xi, (&lo, &hi))| xi.max(lo).min(hi))
        .collect()
}

// Infinity norm of the projected gradient, as L-BFGS-B's `projgr` (and scipy's gtol) defines it.
pub(crate) fn projected_gradient_norm(x: &[f64], g: &[f64], lower: &[f64], upper: &[f64]) -> f64 {
    let mut norm = 0.0_f64;
    for i in 0..x.len() {
        let mut gi = g[i];
        if gi < 0.0 {
            if upper[i].is_finite() {
                gi = gi.max(x[i] - upper[i]);
            }
        } else if lower[i].is_finite() {
            gi = gi.min(x[i] - lower[i]);
        }
        norm = norm.max(gi.abs());
    }
    norm
}
