//! The live plots of a fine-tune: the loss, the best loss and each weighted loss term per episode
//! (log scale), and under them the morphology P per episode; each with its legend above it
//! ([`super::plot_style`]: the legend covers no curve).

use egui_plot::{Line, Plot, PlotPoints};

use super::super::run_progress::{EpisodePoint, RunProgress};
use super::plot_style::{LegendEntry, Mark, legend_ui, loss_colour, nice_ticks, param_colour};
use crate::morph::{NUM_PARAMS, param_label};

/// Accessible heading of the loss plot.
pub(crate) const LOSS_PLOT: &str = "Loss per episode";
/// Accessible heading of the morphology plot.
pub(crate) const MORPH_PLOT: &str = "Morphology P per episode";
// points kept for the two headings and the two legends (at most two and four rows).
const TEXT_ROOM: f32 = 170.0;

// the loss curves' legend: loss, best loss, then the weighted terms when the run has them.
fn loss_entries(progress: &RunProgress, has_terms: bool) -> Vec<LegendEntry> {
    let terms = progress.scenario.loss_terms();
    let mut entries = vec![
        LegendEntry::new("loss", loss_colour(0), Mark::ThinLine),
        LegendEntry::new("best loss", loss_colour(1), Mark::Line),
    ];
    for (k, t) in terms.iter().enumerate().filter(|_| has_terms) {
        let name = format!("{} × {}", t.weight, t.name);
        entries.push(LegendEntry::new(name, loss_colour(k + 2), Mark::Line));
    }
    entries
}

// draw the loss plot (log10) and the P plot, splitting the height between them.
/// Draws the loss plot and the morphology plot of `progress` into `ui`.
pub(crate) fn plots_panel_ui(ui: &mut egui::Ui, progress: &RunProgress) {
    let h = (ui.available_height() - TEXT_ROOM).max(160.0);
    ui.label(LOSS_PLOT);
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    // a reopened result keeps no terms per episode: no empty series in the legend; before the
    // first episode the terms are listed, so the legend does not grow a row under way.
    let has_terms = progress.points.is_empty()
        || (progress.points.iter()).any(|p| !p.weighted_terms.is_empty());
    let entries = loss_entries(progress, has_terms);
    legend_ui(ui, &entries);
    let series = |f: &dyn Fn(&EpisodePoint) -> f64| {
        PlotPoints::from_iter(progress.points.iter().map(|p| [p.index as f64, log(f(p))]))
    };
    Plot::new("loss_plot")
        .height(0.55 * h)
        .y_axis_label("log10 loss")
        .x_axis_label("episode")
        .x_grid_spacer(nice_ticks(4))
        .show(ui, |plot| {
            for (k, e) in entries.iter().enumerate() {
                let pts = match k {
                    0 => series(&|p| p.loss),
                    1 => series(&|p| p.best_loss),
                    _ => series(&|p| p.weighted_terms.get(k - 2).copied().unwrap_or(f64::NAN)),
                };
                let width = if e.mark == Mark::ThinLine { 1.0 } else { 2.0 };
                plot.line(Line::new(e.name.as_str(), pts).color(e.colour).width(width));
            }
        });
    ui.label(MORPH_PLOT);
    let has_morph = progress.points.iter().any(|p| p.morph[0].is_finite());
    let entries: Vec<LegendEntry> = (0..NUM_PARAMS)
        .map(|k| LegendEntry::new(param_label(k), param_colour(k), Mark::Line))
        .collect();
    legend_ui(ui, &entries);
    Plot::new("morph_plot")
        .height(0.45 * h)
        .x_axis_label("episode")
        .x_grid_spacer(nice_ticks(4))
        .show(ui, |plot| {
            for (k, e) in entries.iter().enumerate().filter(|_| has_morph) {
                let pts = PlotPoints::from_iter(
                    progress.points.iter().map(|p| [p.index as f64, p.morph[k]]),
                );
                plot.line(Line::new(e.name.as_str(), pts).color(e.colour).width(1.5));
            }
        });
}
