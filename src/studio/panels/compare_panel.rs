//! The compare view: start task2morph and diffhand on the current task side by side, each arm's
//! current start and phase (and which start task2morph kept), both loss curves in one plot (log
//! scale), and which design ends lower.

use egui_plot::{Line, Plot, PlotPoints};

use super::super::compare::{ARMS, Compare};
use super::plot_style::{LegendEntry, Mark, legend_ui, nice_ticks};

/// The short name of each arm in the plot's legend ([`ARMS`] order; the viewport's labels say
/// where each started).
pub(crate) const ARM_NAMES: [&str; 2] = ["task2morph", "diffhand"];
/// The colour of each arm's curves ([`ARMS`] order): task2morph orange, diffhand blue.
pub(crate) const ARM_COLORS: [egui::Color32; 2] = [
    egui::Color32::from_rgb(255, 160, 50),
    egui::Color32::from_rgb(110, 170, 240),
];

/// Label of the button that starts a comparison.
pub(crate) const START_COMPARE: &str = "Start compare";
/// Label of the button that cancels a comparison.
pub(crate) const CANCEL_COMPARE: &str = "Cancel compare";
/// Accessible heading of the comparison plot.
pub(crate) const COMPARE_PLOT: &str = "Best loss per episode: task2morph vs diffhand";

/// What the user did in the compare view this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct ComparePanelOutput {
    /// "Start compare" was clicked.
    pub start: bool,
    /// "Cancel compare" was clicked.
    pub cancel: bool,
}

// the buttons, the verdict and the loss and best-loss curves of both arms.
/// Draws the compare view of `compare` (none started yet when `None`); `max_iter` is the
/// iteration cap each arm will get.
pub(crate) fn compare_panel_ui(
    ui: &mut egui::Ui,
    compare: Option<&Compare>,
    max_iter: usize,
) -> ComparePanelOutput {
    let mut out = ComparePanelOutput::default();
    let running = compare.is_some_and(Compare::is_running);
    ui.horizontal(|ui| {
        out.start = ui
            .add_enabled(!running, egui::Button::new(START_COMPARE))
            .on_hover_text(format!(
                "co-design the current task from the predicted P and from P = 1, {max_iter} iterations each"
            ))
            .clicked();
        out.cancel = ui
            .add_enabled(running, egui::Button::new(CANCEL_COMPARE))
            .clicked();
        if running {
            ui.spinner();
        }
    });
    let Some(c) = compare else {
        ui.weak("task2morph and diffhand on this task, same control start, side by side.");
        return out;
    };
    ui.label(c.verdict());
    for (slot, name) in c.runs.iter().zip(ARMS) {
        let progress = &slot.progress;
        if let Some(line) = progress.phase_line() {
            let short = name.split(' ').next().unwrap_or(name);
            ui.weak(format!("{short}: {line}"));
        }
    }
    ui.label(COMPARE_PLOT);
    // per arm: its best loss (thick) and each episode's loss (thin, fainter), same colour.
    let entries: Vec<[LegendEntry; 2]> = (ARM_NAMES.iter().zip(ARM_COLORS))
        .map(|(name, colour)| {
            [
                LegendEntry::new(format!("{name} best loss"), colour, Mark::Line),
                LegendEntry::new(
                    format!("{name} loss"),
                    colour.gamma_multiply(0.55),
                    Mark::ThinLine,
                ),
            ]
        })
        .collect();
    legend_ui(ui, entries.as_flattened());
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    Plot::new("compare_plot")
        .height((ui.available_height() - 10.0).max(120.0))
        .y_axis_label("log10 loss")
        .x_axis_label("episode")
        .x_grid_spacer(nice_ticks(4))
        .show(ui, |plot| {
            for (slot, [best_e, loss_e]) in c.runs.iter().zip(&entries) {
                let progress = &slot.progress;
                let loss = PlotPoints::from_iter(
                    progress
                        .points
                        .iter()
                        .map(|p| [p.index as f64, log(p.loss)]),
                );
                let thin = Line::new(loss_e.name.as_str(), loss).color(loss_e.colour);
                plot.line(thin.width(0.8));
                let best = PlotPoints::from_iter(
                    progress
                        .points
                        .iter()
                        .map(|p| [p.index as f64, log(p.best_loss)]),
                );
                let thick = Line::new(best_e.name.as_str(), best).color(best_e.colour);
                plot.line(thick.width(2.0));
            }
        });
    out
}
