//! The compare view: start task2morph and diffhand on the current task side by side, each arm's
//! current start and phase (and which start task2morph kept), both loss curves in one plot (log
//! scale), and which design ends lower.

use egui_plot::{Legend, Line, Plot, PlotPoints};

use super::super::compare::{ARMS, Compare};

/// Label of the button that starts a comparison.
pub const START_COMPARE: &str = "Start compare";
/// Label of the button that cancels a comparison.
pub const CANCEL_COMPARE: &str = "Cancel compare";
/// Accessible heading of the comparison plot.
pub const COMPARE_PLOT: &str = "Best loss per episode: task2morph vs diffhand";

/// What the user did in the compare view this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ComparePanelOutput {
    /// "Start compare" was clicked.
    pub start: bool,
    /// "Cancel compare" was clicked.
    pub cancel: bool,
}

// the buttons, the verdict and the loss and best-loss curves of both arms.
/// Draws the compare view of `compare` (none started yet when `None`); `max_iter` is the
/// iteration cap each arm will get.
pub fn compare_panel_ui(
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
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    Plot::new("compare_plot")
        .height((ui.available_height() - 10.0).max(120.0))
        .legend(Legend::default())
        .y_axis_label("log10 loss")
        .x_axis_label("episode")
        .show(ui, |plot| {
            for (slot, name) in c.runs.iter().zip(ARMS) {
                let progress = &slot.progress;
                let best = PlotPoints::from_iter(
                    progress
                        .points
                        .iter()
                        .map(|p| [p.index as f64, log(p.best_loss)]),
                );
                plot.line(Line::new(format!("{name}: best loss"), best).width(2.0));
                let loss = PlotPoints::from_iter(
                    progress
                        .points
                        .iter()
                        .map(|p| [p.index as f64, log(p.loss)]),
                );
                plot.line(Line::new(format!("{name}: loss"), loss).width(0.7));
            }
        });
    out
}
