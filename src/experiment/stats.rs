//! Interval estimates for experiment summaries (docs/evidence.md): the paired mean difference of
//! two methods' final losses with a 95% percentile-bootstrap interval over tasks, and a win rate
//! with its 95% Wilson score interval.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Bootstrap resamples of every paired-difference interval.
pub(crate) const BOOTSTRAP_RESAMPLES: usize = 10_000;

/// The seed of every bootstrap (fixed, so a summary is reproducible).
pub(crate) const BOOTSTRAP_SEED: u64 = 0x5EED_B007;

// z of a two-sided 95% normal interval.
const Z95: f64 = 1.959_963_984_540_054;

/// A point estimate with its 95% interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Interval {
    /// The estimate.
    pub value: f64,
    /// Lower end of the 95% interval.
    pub lo: f64,
    /// Upper end of the 95% interval.
    pub hi: f64,
}

impl Interval {
    /// Whether the whole interval lies below zero.
    pub fn below_zero(&self) -> bool {
        self.hi < 0.0
    }
}

// the q-quantile of sorted values (linear interpolation between order statistics).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos.fract());
    if i + 1 < sorted.len() {
        sorted[i] + frac * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

/// The mean of `diffs` with its 95% percentile-bootstrap interval (`resamples` resamples of the
/// tasks with replacement, generator seeded with `seed`); NaN for an empty list.
pub(crate) fn bootstrap_mean(diffs: &[f64], resamples: usize, seed: u64) -> Interval {
    let n = diffs.len();
    if n == 0 {
        return Interval {
            value: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let mean = diffs.iter().sum::<f64>() / n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..resamples.max(1))
        .map(|_| (0..n).map(|_| diffs[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    Interval {
        value: mean,
        lo: quantile(&means, 0.025),
        hi: quantile(&means, 0.975),
    }
}

// p̂ ± z √(p̂(1−p̂)/n + z²/4n²), centred at (p̂ + z²/2n), all over (1 + z²/n) (Wilson 1927).
/// The share `wins / n` with its 95% Wilson score interval; NaN for `n = 0`.
pub(crate) fn wilson(wins: usize, n: usize) -> Interval {
    if n == 0 {
        return Interval {
            value: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let (nf, p) = (n as f64, wins as f64 / n as f64);
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / nf;
    let centre = (p + z2 / (2.0 * nf)) / denom;
    let half = Z95 * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / denom;
    // At p̂ = 0 or 1 one end equals p̂ exactly; round-off must not put p̂ outside.
    Interval {
        value: p,
        lo: (centre - half).clamp(0.0, p),
        hi: (centre + half).clamp(p, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_the_textbook_values() {
        // 80 of 100: the Wilson interval is [0.7112, 0.8666] (Newcombe 1998, method 3).
        let w = wilson(80, 100);
        assert!((w.value - 0.8).abs() < 1e-12);
        assert!((w.lo - 0.7112).abs() < 1e-3, "{w:?}");
        assert!((w.hi - 0.8666).abs() < 1e-3, "{w:?}");
        // 0 of 10 keeps a nonzero upper end, 10 of 10 a lower end below 1.
        assert_eq!(wilson(0, 10).lo, 0.0);
        assert!(wilson(0, 10).hi > 0.2);
        assert!(wilson(10, 10).lo < 0.8);
        assert!(wilson(3, 0).value.is_nan());
    }

    #[test]
    fn the_bootstrap_interval_covers_the_mean_and_shrinks_with_more_tasks() {
        // differences of N(−1, 1)-like values from a fixed generator.
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let draw = |rng: &mut ChaCha8Rng, n: usize| -> Vec<f64> {
            (0..n)
                .map(|_| -1.0 + (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0)
                .collect()
        };
        let small = bootstrap_mean(&draw(&mut rng, 20), 4000, 1);
        let large = bootstrap_mean(&draw(&mut rng, 500), 4000, 1);
        for i in [small, large] {
            assert!(i.lo < i.value && i.value < i.hi, "{i:?}");
        }
        assert!(large.hi - large.lo < 0.5 * (small.hi - small.lo));
        // ±1.96 σ/√n: σ = 1, n = 500 gives a width of about 0.175.
        assert!((large.hi - large.lo - 0.175).abs() < 0.03, "{large:?}");
        assert!(large.below_zero());
        // the same seed gives the same interval.
        assert_eq!(
            bootstrap_mean(&[1.0, 2.0, 5.0], 100, 9),
            bootstrap_mean(&[1.0, 2.0, 5.0], 100, 9)
        );
        assert!(bootstrap_mean(&[], 100, 9).value.is_nan());
    }
}
