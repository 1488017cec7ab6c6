//! The live plots of a fine-tune: the loss, the best loss and each weighted loss term per episode
//! (log scale), and under them the morphology P per episode.

use egui_plot::{Legend, Line, Plot, PlotPoints};

use super::super::run_progress::RunProgress;
use crate::morph::{NUM_PARAMS, param_label};

/// Accessible heading of the loss plot.
pub const LOSS_PLOT: &str = "Loss per episode";
/// Accessible heading of the morphology plot.
pub const MORPH_PLOT: &str = "Morphology P per episode";

// draw the loss plot (log10) and the P plot, splitting the height between them.
/// Draws the loss plot and the morphology plot of `progress` into `ui`.
pub fn plots_panel_ui(ui: &mut egui::Ui, progress: &RunProgress) {
    let h = (ui.available_height() - 60.0).max(120.0);
    ui.label(LOSS_PLOT);
    let terms = progress.scenario.loss_terms();
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    Plot::new("loss_plot")
        .height(0.55 * h)
        .legend(Legend::default())
        .y_axis_label("log10 loss")
        .x_axis_label("episode")
        .show(ui, |plot| {
            let series = |f: &dyn Fn(&super::super::run_progress::EpisodePoint) -> f64| {
                PlotPoints::from_iter(progress.points.iter().map(|p| [p.index as f64, log(f(p))]))
            };
            plot.line(Line::new("loss", series(&|p| p.loss)));
            plot.line(Line::new("best loss", series(&|p| p.best_loss)));
            // a reopened result keeps no terms per episode: no empty series in the legend.
            let has_terms = progress.points.iter().any(|p| !p.weighted_terms.is_empty());
            for (k, t) in terms.iter().enumerate().filter(|_| has_terms) {
                let name = format!("{} × {}", t.weight, t.name);
                plot.line(Line::new(
                    name,
                    series(&|p| p.weighted_terms.get(k).copied().unwrap_or(f64::NAN)),
                ));
            }
        });
    ui.label(MORPH_PLOT);
    Plot::new("morph_plot")
        .height(0.45 * h)
        .legend(Legend::default())
        .x_axis_label("episode")
        .show(ui, |plot| {
            let has_morph = progress.points.iter().any(|p| p.morph[0].is_finite());
            for k in (0..NUM_PARAMS).filter(|_| has_morph) {
                let pts = PlotPoints::from_iter(
                    progress.points.iter().map(|p| [p.index as f64, p.morph[k]]),
                );
                plot.line(Line::new(param_label(k), pts));
            }
        });
}
