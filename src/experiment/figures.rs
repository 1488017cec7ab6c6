//! The figures of the experiments, as chart panels: `curves` (Fig. 3, the best loss so far of
//! each method, mean over tasks with its 95% band) and `scatter` (Fig. 5, the final loss from the
//! predicted P against the one from P = 1, per task), with their sizes for a two-column paper
//! (docs/figures.md).

use super::outputs::{Summary, method_color};
use super::results::ExperimentResults;
use crate::report::{Panel, Series};

/// Size of the curves figure in logical pixels (1/96 in): one column of a two-column paper,
/// 3.4 × 3.6 in.
pub(crate) const CURVES_SIZE: (u32, u32) = (326, 346);

/// Size of the scatter figure in logical pixels: one column, 3.4 × 3.7 in.
pub(crate) const SCATTER_SIZE: (u32, u32) = (326, 355);

// mean and the half width of its 95% normal interval (1.96 s/√n) of the best-so-far curves of
// method k, each held at its final value to the longest run's length.
fn mean_ci_curve(r: &ExperimentResults, k: usize) -> Vec<(f64, f64, f64)> {
    let curves: Vec<Vec<f64>> = r.outcomes.iter().map(|o| o.runs[k].best_curve()).collect();
    let len = curves.iter().map(Vec::len).max().unwrap_or(0);
    (0..len)
        .map(|e| {
            let vals: Vec<f64> = curves
                .iter()
                .filter_map(|c| c.get(e).or(c.last()).copied())
                .collect();
            let n = vals.len().max(1) as f64;
            let mean = vals.iter().sum::<f64>() / n;
            let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
            (e as f64 + 1.0, mean, 1.96 * (var / n).sqrt())
        })
        .collect()
}

/// The curves panel of `r`: each method's best loss so far, mean over tasks, with the band of
/// the 95% interval of the mean (held above 5% of the mean on the log axis).
pub(crate) fn curves_panel(r: &ExperimentResults) -> Panel {
    let series = r
        .method_names()
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let ms = mean_ci_curve(r, k);
            let mut s = Series::line(*m, method_color(m), ms.iter().map(|p| (p.0, p.1)).collect());
            s.band = ms
                .iter()
                .map(|p| (p.0, (p.1 - p.2).max(p.1 * 0.05), p.1 + p.2))
                .collect();
            s
        })
        .collect();
    Panel {
        caption: "best loss so far: mean over tasks, band = 95% interval of the mean \
                  (±1.96 s/√n); two-start runs count both starts' episodes"
            .into(),
        x_label: "episodes".into(),
        y_label: "loss (log scale)".into(),
        log_y: true,
        diagonal: false,
        x_integer: true,
        series,
    }
}

/// The scatter panel of `r` (summarised in `summary`): per task, the final loss from P = 1
/// (x) against the one from the predicted P (y), both controls only, on equal log axes with the
/// diagonal.
pub(crate) fn scatter_panel(r: &ExperimentResults, summary: &Summary) -> Panel {
    let (mut better, mut worse) = (Vec::new(), Vec::new());
    for o in &r.outcomes {
        let (lp, l1) = (o.runs[0].final_loss, o.runs[1].final_loss);
        if lp < l1 {
            better.push((l1, lp))
        } else {
            worse.push((l1, lp))
        }
    }
    Panel {
        caption: format!(
            "controls only: predicted P better on {:.0}% of tasks, mean loss reduction {:.1}%",
            100.0 * summary.task2morph_f_wins.unwrap_or(f64::NAN),
            100.0 * summary.mean_loss_reduction_f.unwrap_or(f64::NAN)
        ),
        x_label: "final loss from P = 1 (diffhand-f)".into(),
        y_label: "final loss from predicted P (task2morph-f)".into(),
        log_y: true,
        diagonal: true,
        x_integer: false,
        series: vec![
            Series::points("prediction better", (200, 40, 40), better),
            Series::points("P = 1 better", (30, 80, 180), worse),
        ],
    }
}
