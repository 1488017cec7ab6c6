//! Control parameterisation (docs/scenarios.md §5): pre-tanh values a ∈ [−1, 1], one per actuated
//! input per control step, u = tanh(a) held for `sub_steps` simulation steps.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::TaskError;

/// How to initialise the control vector a.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlInit {
    /// All zeros.
    Zeros,
    /// Uniform in [−0.5, 0.5] from a ChaCha8 generator with this seed.
    Uniform(u64),
    /// A JSON array of numbers (the `controls` of `eval --json`) or a result file of `design
    /// --out` (its `best_controls`).
    File(PathBuf),
}

impl FromStr for ControlInit {
    type Err = TaskError;
    // "zeros" | "uniform:SEED" | a file path.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "zeros" {
            return Ok(ControlInit::Zeros);
        }
        if s == "uniform" {
            return Err(TaskError::Controls(
                "uniform needs a seed: uniform:SEED (e.g. uniform:1)".into(),
            ));
        }
        if let Some(seed) = s.strip_prefix("uniform:") {
            return seed.parse().map(ControlInit::Uniform).map_err(|_| {
                TaskError::Controls(format!("uniform:SEED needs an integer seed, got {seed:?}"))
            });
        }
        Ok(ControlInit::File(PathBuf::from(s)))
    }
}

impl ControlInit {
    /// The control vector of length `n`.
    pub fn generate(&self, n: usize) -> Result<Vec<f64>, TaskError> {
        match self {
            ControlInit::Zeros => Ok(vec![0.0; n]),
            ControlInit::Uniform(seed) => {
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                Ok((0..n).map(|_| rng.random_range(-0.5..0.5)).collect())
            }
            ControlInit::File(path) => read_controls(path, n),
        }
    }
}

/// Reads a JSON array of `n` finite numbers in [−1, 1] (or a result file's `best_controls`).
pub(crate) fn read_controls(path: &Path, n: usize) -> Result<Vec<f64>, TaskError> {
    let text = std::fs::read_to_string(path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            TaskError::Controls(format!(
                "no file {} (the controls are zeros, uniform:SEED, a JSON array of numbers or a \
                 result file)",
                path.display()
            ))
        } else {
            TaskError::Io {
                path: path.to_path_buf(),
                source,
            }
        }
    })?;
    parse_controls(path, &text, n)
}

/// Parses the text of a controls file (a JSON array of `n` finite numbers in [−1, 1], or a
/// result file of `design --out`, whose `best_controls` are used); `path` names the file in
/// errors.
pub fn parse_controls(path: &Path, text: &str, n: usize) -> Result<Vec<f64>, TaskError> {
    // a result file: only its best controls are read.
    #[derive(serde::Deserialize)]
    struct ResultControls {
        best_controls: Vec<f64>,
    }
    let fail = |what: &str, e: serde_json::Error| {
        TaskError::Controls(format!(
            "{} (line {}, column {}): expected {what}: {}",
            path.display(),
            e.line(),
            e.column(),
            crate::one_line::json_error_message(&e)
        ))
    };
    let a = if text.trim_start().starts_with('{') {
        serde_json::from_str::<ResultControls>(text)
            .map_err(|e| fail("a result file with best_controls", e))?
            .best_controls
    } else {
        serde_json::from_str::<Vec<f64>>(text).map_err(|e| fail("a JSON array of numbers", e))?
    };
    check_controls(&a, n).map_err(|e| TaskError::Controls(format!("{}: {e}", path.display())))?;
    Ok(a)
}

/// Checks length, finiteness and the [−1, 1] bounds.
pub(crate) fn check_controls(a: &[f64], n: usize) -> Result<(), String> {
    if a.len() != n {
        return Err(format!("expected {n} control values, got {}", a.len()));
    }
    for (i, &x) in a.iter().enumerate() {
        if !x.is_finite() || x.abs() > 1.0 {
            return Err(format!("control a[{i}] = {x} is not a number in [-1, 1]"));
        }
    }
    Ok(())
}
