//! One axis of a figure: its range, linear or logarithmic, and the ticks and tick labels it
//! draws. plotters' own logarithmic axis puts ticks only at powers of ten, so a range inside one
//! decade (losses 2604 to 5434) has none, and its linear axis ticks an axis of tasks at 1.2;
//! this axis always has at least two labelled ticks (docs/figures.md).

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, KeyPointWeight, Ranged};

/// An axis: linear or logarithmic over `[lo, hi]`, its major ticks (labelled, with a grid line)
/// and minor ticks (a light grid line).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    ticks: Vec<f64>,
    labels: Vec<String>,
    minor: Vec<f64>,
}

// the 1-2-5 step at least `raw`.
fn nice_step(raw: f64) -> f64 {
    let e = 10f64.powf(raw.log10().floor());
    let f = raw / e;
    let m = if f <= 1.0 + 1e-9 {
        1.0
    } else if f <= 2.0 + 1e-9 {
        2.0
    } else if f <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    m * e
}

// the multiples of `step` in [lo, hi] (an end within a millionth of a step counts).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-6).ceil() as i64;
    let last = (hi / step + 1e-6).floor() as i64;
    (first..=last)
        .map(|i| {
            let v = i as f64 * step;
            // no "-0", and 0.30000000000000004 printed as 0.3 by the label's precision.
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect()
}

// ticks at multiples of a 1-2-5 step, at most about `max` of them, at least two; on an integer
// axis the step is a whole number.
fn linear_ticks(lo: f64, hi: f64, max: usize, integer: bool) -> (Vec<f64>, f64) {
    let mut step = nice_step((hi - lo) / (max.max(2) - 1) as f64);
    if integer {
        step = step.max(1.0).round();
    }
    let mut ticks = multiples(lo, hi, step);
    while ticks.len() < 2 && !(integer && step <= 1.0) {
        step = nice_step(step / 2.5);
        ticks = multiples(lo, hi, step);
    }
    (ticks, step)
}

// a label with as many decimals as `step` needs, scientific for magnitudes of 1e5 and more or
// under 1e-2.
fn format_label(v: f64, step: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-2..1e5).contains(&a) {
        let digits = (a.log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
        return format!("{v:.digits$e}");
    }
    let decimals = (-(step.log10() + 1e-9).floor()).clamp(0.0, 9.0) as usize;
    format!("{v:.decimals$}")
}

// the 1-2-5 (or 1, or 1 every `stride` decades) ticks of a log axis over [lo, hi], and the
// minor ticks (2..9 times each power of ten) when every decade is ticked.
fn log_ticks(lo: f64, hi: f64, max: usize) -> (Vec<f64>, Vec<f64>) {
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let powers: Vec<i32> = (d0..=d1).filter(|p| inside(&10f64.powi(*p))).collect();
    let mantissas: &[f64] = if powers.len() * 3 <= max {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let stride = powers.len().div_ceil(max.max(2)).max(1) as i32;
    let ticks: Vec<f64> = (d0..=d1)
        .filter(|p| (p - d0) % stride == 0)
        .flat_map(|p| mantissas.iter().map(move |m| m * 10f64.powi(p)))
        .filter(inside)
        .collect();
    let minor = if stride == 1 {
        (d0..=d1)
            .flat_map(|p| (1..10).map(move |m| m as f64 * 10f64.powi(p)))
            .filter(inside)
            .collect()
    } else {
        Vec::new()
    };
    (ticks, minor)
}

impl Axis {
    /// A linear axis over `[lo, hi]` with about `max` labelled ticks (at least two); `integer`:
    /// ticks at whole numbers only (tasks, episodes). A degenerate range is widened.
    pub fn linear(lo: f64, hi: f64, max: usize, integer: bool) -> Self {
        let (mut lo, mut hi) = ordered(lo, hi);
        if integer && hi - lo < 2.0 {
            let mid = ((lo + hi) / 2.0).round();
            (lo, hi) = (lo.min(mid - 1.0), hi.max(mid + 1.0));
        } else if hi - lo <= 1e-12 * lo.abs().max(1.0) {
            let pad = (0.05 * lo.abs()).max(0.05);
            (lo, hi) = (lo - pad, hi + pad);
        }
        let (ticks, step) = linear_ticks(lo, hi, max, integer);
        let labels = ticks.iter().map(|t| format_label(*t, step)).collect();
        let minor = if integer && step <= 1.0 {
            Vec::new()
        } else {
            linear_ticks(lo, hi, max * 2, integer).0
        };
        Axis {
            lo,
            hi,
            log: false,
            ticks,
            labels,
            minor,
        }
    }

    /// A logarithmic axis over `[lo, hi]` (both positive; a degenerate range is widened) with at
    /// most about `max` labelled ticks, at least two: at 1, 2 and 5 times powers of ten when they
    /// fit, at every k-th power of ten over many decades, at a linear 1-2-5 step inside a decade.
    pub fn log(lo: f64, hi: f64, max: usize) -> Self {
        let (mut lo, mut hi) = ordered(lo, hi);
        if !(lo > 0.0 && lo.is_finite()) {
            (lo, hi) = (0.1, 10.0);
        } else if hi / lo < 1.0 + 1e-9 {
            (lo, hi) = (lo / 1.2, hi * 1.2);
        }
        let (mut ticks, mut minor) = log_ticks(lo, hi, max);
        let labels;
        if ticks.len() < 3 && hi / lo < 10.0 {
            let step;
            (ticks, step) = linear_ticks(lo, hi, max.min(6), false);
            ticks.retain(|t| *t > 0.0);
            labels = ticks.iter().map(|t| format_label(*t, step)).collect();
            minor = linear_ticks(lo, hi, max.min(6) * 4, false).0;
            minor.retain(|t| *t > 0.0);
        } else {
            labels = ticks.iter().map(|t| format_label(*t, *t)).collect();
        }
        Axis {
            lo,
            hi,
            log: true,
            ticks,
            labels,
            minor,
        }
    }

    /// The labelled ticks.
    pub fn ticks(&self) -> &[f64] {
        &self.ticks
    }

    /// The range drawn.
    pub fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// The label of the tick at `v` (empty away from a tick).
    pub fn label(&self, v: f64) -> String {
        let tol = 1e-9 * (self.hi - self.lo).abs().max(self.hi.abs());
        self.ticks
            .iter()
            .position(|t| (t - v).abs() <= tol)
            .map(|i| self.labels[i].clone())
            .unwrap_or_default()
    }

    // the position of `v` in [0, 1] along the axis.
    fn fraction(&self, v: f64) -> f64 {
        if self.log {
            (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }
}

// (lo, hi) in order.
fn ordered(a: f64, b: f64) -> (f64, f64) {
    if a <= b { (a, b) } else { (b, a) }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let f = self.fraction(*value);
        let px = limit.0 as f64 + f * (limit.1 - limit.0) as f64;
        px.clamp(-1e7, 1e7).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        match hint.weight() {
            KeyPointWeight::Bold => self.ticks.clone(),
            KeyPointWeight::Any => self.minor.clone(),
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(a: &Axis) -> Vec<String> {
        a.ticks().iter().map(|t| a.label(*t)).collect()
    }

    #[test]
    fn a_log_axis_inside_one_decade_gets_linear_ticks() {
        // The scatter of losses 2604-5434 (with its margin) had no tick at all.
        let a = Axis::log(2604.0 / 1.5, 5434.0 * 1.5, 8);
        assert_eq!(labels(&a), ["2000", "4000", "6000", "8000"]);
    }

    #[test]
    fn a_log_axis_over_six_decades_ticks_every_other_power() {
        let a = Axis::log(1e-3, 1e3, 6);
        assert_eq!(labels(&a), ["1e-3", "0.1", "10", "1000"]);
        let b = Axis::log(0.5, 60.0, 12);
        assert_eq!(labels(&b), ["0.5", "1", "2", "5", "10", "20", "50"]);
    }

    #[test]
    fn an_integer_axis_ticks_whole_numbers_and_keeps_its_last_tick() {
        let a = Axis::linear(1.0, 3.0, 8, true);
        assert_eq!(labels(&a), ["1", "2", "3"]);
        let one = Axis::linear(1.0, 1.0, 8, true);
        assert_eq!(labels(&one), ["0", "1", "2"]);
    }

    #[test]
    fn equal_values_get_a_range_and_distinct_labels() {
        let a = Axis::linear(1234.5, 1234.5, 6, false);
        let l = labels(&a);
        assert!(l.len() >= 2, "{l:?}");
        let mut d = l.clone();
        d.dedup();
        assert_eq!(d, l);
        let z = Axis::linear(0.0, 0.0, 6, false);
        assert!(labels(&z).contains(&"0".to_string()), "{:?}", labels(&z));
        let g = Axis::log(3.0, 3.0, 6);
        assert!(g.ticks().len() >= 2, "{:?}", labels(&g));
    }
}
