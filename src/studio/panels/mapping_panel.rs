//! The mapping view: pick a task feature, and a plot shows each predicted P component as that
//! feature sweeps its range with the others held at the current task, the current value marked
//! (the studio's side of `experiment mapping`): for an ensemble, a band of its members' spread
//! around each curve; and as dots the ground truth, the best frozen P (the ceiling's
//! controls-only search) at a few values of the feature, appearing one by one as the background
//! worker finishes them, with a small plot under it of the three controls-only losses per value:
//! the best frozen P's, the predicted P's and P = 1's.

use egui_plot::{FilledArea, Line, MarkerShape, Plot, PlotPoints, Points, VLine};

use super::super::truth::TruthEntry;
use crate::experiment::FrozenSearch;
use crate::experiment::MappingSweep;
use crate::experiment::{LOSS_LEGEND, TRUTH_NAME, search_words};
use crate::morph::DesignBounds;
use crate::morph::{NUM_PARAMS, param_label};
use crate::task::{Feature, Scenario};

use super::plot_style::{LegendEntry, Mark, legend_ui, nice_ticks, param_colour};

/// Accessible label of the feature picker.
pub(crate) const MAPPING_FEATURE: &str = "mapping feature";
/// Accessible label of the parameter picker (the parameter drawn in full, the others dimmed).
pub const MAPPING_PARAM: &str = "parameter shown";
/// The legend's name of the dimmed curves.
pub const OTHER_PARAMS: &str = "the other parameters";
/// The colour of the current value's line and its legend entry.
const CURRENT_COLOUR: egui::Color32 = egui::Color32::from_rgb(230, 80, 70);
/// How the ground-truth status line begins.
pub(crate) const TRUTH_STATUS: &str = "ground truth:";
/// The heading of the ground truth's loss plot (also its accessible label).
pub(crate) const TRUTH_LOSS_HEADING: &str = "controls-only loss per value";

/// The plot's heading for a feature (also its accessible label).
pub(crate) fn mapping_heading(description: &str) -> String {
    format!("Predicted P along {description}")
}

/// What the ground-truth worker is doing for the sweep shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum TruthState {
    /// Not computed, and not about to be (no model).
    #[default]
    Off,
    /// Starting shortly (the task changed a moment ago).
    Pending,
    /// The worker is computing the missing points.
    Running,
    /// Every point is in (or one failed).
    Done,
}

/// The ground truth the mapping view shows.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TruthView<'a> {
    /// The points computed so far, if any.
    pub entry: Option<&'a TruthEntry>,
    /// What the worker does.
    pub state: TruthState,
    /// Feature values a complete sweep has.
    pub points: usize,
    /// The search of every point.
    pub search: FrozenSearch,
}

impl TruthView<'_> {
    // "ground truth: best frozen P at 3 of 8 values (dots; controls-only search: 2 P starts ×
    // 1 trial step, ≤ 100 iterations per run) · computing".
    /// The status line (also its accessible text), starting with [`TRUTH_STATUS`].
    pub fn status(&self) -> Option<String> {
        let n = self.entry.map_or(self.points, |e| e.values.len());
        let done = self.entry.map_or(0, TruthEntry::count);
        let how = search_words(&self.search);
        let error = self.entry.and_then(|e| e.error.as_ref());
        let line = match (self.state, done) {
            (TruthState::Off, 0) if error.is_none() => return None,
            (TruthState::Pending, 0) => {
                format!("{TRUTH_STATUS} {TRUTH_NAME} at {n} values ({how}) starts in a moment")
            }
            (state, d) if d < n => format!(
                "{TRUTH_STATUS} {TRUTH_NAME} at {d} of {n} values (dots; {how}){}",
                if state == TruthState::Running {
                    " · computing"
                } else {
                    ""
                }
            ),
            _ => format!(
                "{TRUTH_STATUS} {TRUTH_NAME} at {done} values (dots; {how}); {}",
                self.near_words()
            ),
        };
        Some(match error {
            Some(e) => format!("{line} · failed {e}"),
            None => line,
        })
    }

    // "the predicted P is within 5% of it at 3 of 8 values (P = 1 at 1)".
    fn near_words(&self) -> String {
        let points: Vec<_> = self.entry.map(|e| e.done().collect()).unwrap_or_default();
        let near = |loss: f64, best: f64| loss <= best + NEAR * best.abs();
        let predicted = points
            .iter()
            .filter(|t| near(t.loss_predicted, t.loss))
            .count();
        let ones = points.iter().filter(|t| near(t.loss_p1, t.loss)).count();
        format!(
            "the predicted P's loss is within {:.0}% of it at {predicted} of {} values (P = 1's \
             at {ones})",
            100.0 * NEAR,
            points.len()
        )
    }
}

// the legend name of the ensemble's band around the parameter shown.
const BAND_NAME: &str = "ensemble mean ± spread";

// a loss within this fraction of the best frozen P's counts as near its ceiling.
const NEAR: f64 = 0.05;

// the pickers, the heading, the status and the nine P lines, the chosen one with its band and
// dots.
/// Draws the mapping view of `scenario` at task `features`: the pickers (editing `pick`: the
/// feature swept and the parameter shown) and the plot of `sweep` (with the design bounds): the
/// parameter shown as a line, a band of mean ± spread (kept inside the bounds) when the ensemble
/// disagrees, and the ground truth of `truth` as dots, all in its colour, the other eight as thin
/// dimmed lines; or `message` when there is no sweep (no trained model).
pub(crate) fn mapping_panel_ui(
    ui: &mut egui::Ui,
    scenario: Scenario,
    features: &[f64],
    pick: (&mut usize, &mut usize),
    sweep: Option<(&MappingSweep, &DesignBounds)>,
    truth: &TruthView<'_>,
    message: &str,
) {
    let (feature, param) = pick;
    let feats = scenario.features();
    pickers_ui(ui, feats, feature, param);
    let f = &feats[*feature];
    ui.label(mapping_heading(f.description));
    let current = features.get(*feature).copied().unwrap_or(f64::NAN);
    ui.weak(format!(
        "others held at the current task; {} = {current:.1} {} (marked)",
        f.name, f.unit
    ));
    let Some((sweep, bounds)) = sweep else {
        ui.weak(message);
        return;
    };
    if let Some(status) = truth.status() {
        // no spinner: its endless repaints would keep idle frames coming for minutes.
        ui.weak(status);
    }
    let entries = mapping_entries(*param, sweep.has_spread(), truth.entry.is_some());
    legend_ui(ui, &entries);
    let losses = truth.entry.filter(|e| e.count() > 0);
    let room = (ui.available_height() - 10.0).max(120.0);
    // the loss plot's room is kept from the start, so the P plot does not shrink when it comes.
    let height = if truth.state == TruthState::Off && losses.is_none() {
        room
    } else {
        (room * 0.62).max(120.0)
    };
    Plot::new("mapping_plot")
        .height(height)
        .x_axis_label(format!("{} [{}]", f.description, f.unit))
        .y_axis_label("P")
        .x_grid_spacer(nice_ticks(4))
        .y_grid_spacer(nice_ticks(5))
        .show(ui, |plot| {
            sweep_lines(plot, sweep, bounds, *param, truth, current)
        });
    if let Some(entry) = losses {
        truth_loss_plot(ui, entry, f);
    }
}

// the feature and parameter pickers (each index clamped to its range first).
fn pickers_ui(ui: &mut egui::Ui, feats: &[Feature], feature: &mut usize, param: &mut usize) {
    *feature = (*feature).min(feats.len().saturating_sub(1));
    ui.horizontal(|ui| {
        let label = ui.label(MAPPING_FEATURE);
        egui::ComboBox::from_id_salt(MAPPING_FEATURE)
            .selected_text(feats[*feature].description)
            .show_ui(ui, |ui| {
                for (k, f) in feats.iter().enumerate() {
                    ui.selectable_value(feature, k, f.description);
                }
            })
            .response
            .labelled_by(label.id);
    });
    *param = (*param).min(NUM_PARAMS - 1);
    ui.horizontal(|ui| {
        let label = ui.label(MAPPING_PARAM);
        egui::ComboBox::from_id_salt(MAPPING_PARAM)
            .selected_text(param_label(*param))
            .show_ui(ui, |ui| {
                for k in 0..NUM_PARAMS {
                    ui.selectable_value(param, k, param_label(k));
                }
            })
            .response
            .labelled_by(label.id);
    });
}

// the sweep's lines in the plot: the eight parameters not shown dimmed, then parameter `param`
// with its band (inside the bounds) and the truth's dots, and the current value's marker.
fn sweep_lines(
    plot: &mut egui_plot::PlotUi<'_>,
    sweep: &MappingSweep,
    bounds: &DesignBounds,
    param: usize,
    truth: &TruthView<'_>,
    current: f64,
) {
    // the dimmed ones first, under the one shown.
    for k in (0..NUM_PARAMS).filter(|&k| k != param) {
        let dim = param_colour(k).gamma_multiply(0.3);
        plot.line(
            Line::new(OTHER_PARAMS, sweep_line(sweep, k))
                .color(dim)
                .width(1.0),
        );
    }
    let k = param;
    let colour = param_colour(k);
    if sweep.has_spread() {
        let (lo, hi) = (bounds.lower[k], bounds.upper[k]);
        let (mins, maxs): (Vec<f64>, Vec<f64>) = sweep
            .morphs
            .iter()
            .zip(&sweep.spreads)
            .map(|(m, s)| ((m[k] - s[k]).max(lo), (m[k] + s[k]).min(hi)))
            .unzip();
        plot.add(
            FilledArea::new(BAND_NAME, &sweep.values, &mins, &maxs)
                .fill_color(colour.gamma_multiply(0.25))
                .allow_hover(false),
        );
    }
    plot.line(
        Line::new(param_label(k), sweep_line(sweep, k))
            .color(colour)
            .width(2.5),
    );
    if let Some(entry) = truth.entry {
        let dots = PlotPoints::from_iter(entry.done().map(|t| [t.value, t.morph[k]]));
        plot.points(
            Points::new(TRUTH_NAME, dots)
                .color(colour)
                .shape(MarkerShape::Circle)
                .filled(true)
                .radius(4.0),
        );
    }
    plot.vline(VLine::new("current value", current).color(CURRENT_COLOUR));
}

// the legend of the mapping plot: the parameter shown, its band and dots, the others, the
// current value.
fn mapping_entries(param: usize, spread: bool, truth: bool) -> Vec<LegendEntry> {
    let colour = param_colour(param);
    let mut entries = vec![LegendEntry::new(param_label(param), colour, Mark::Line)];
    if spread {
        let band = colour.gamma_multiply(0.5);
        entries.push(LegendEntry::new(BAND_NAME, band, Mark::Band));
    }
    if truth {
        let name = format!("ground truth ({TRUTH_NAME})");
        entries.push(LegendEntry::new(name, colour, Mark::Dot));
    }
    let dim = egui::Color32::from_gray(110);
    entries.push(LegendEntry::new(OTHER_PARAMS, dim, Mark::ThinLine));
    entries.push(LegendEntry::new(
        "current value",
        CURRENT_COLOUR,
        Mark::ThinLine,
    ));
    entries
}

// the sweep's predicted P component k along the feature.
fn sweep_line(sweep: &MappingSweep, k: usize) -> PlotPoints<'static> {
    PlotPoints::from_iter(
        sweep
            .values
            .iter()
            .zip(&sweep.morphs)
            .map(|(v, m)| [*v, m[k]]),
    )
}

// the three controls-only losses of each computed point: the best frozen P's as dots, the
// predicted P's and P = 1's as lines with dots.
fn truth_loss_plot(ui: &mut egui::Ui, entry: &TruthEntry, f: &crate::task::Feature) {
    let (description, unit) = (f.description, f.unit);
    ui.label(TRUTH_LOSS_HEADING);
    let colours = [
        egui::Color32::from_rgb(230, 80, 70),
        egui::Color32::from_rgb(110, 170, 240),
        egui::Color32::from_gray(170),
    ];
    let entries: Vec<LegendEntry> = (LOSS_LEGEND.iter().zip(colours).enumerate())
        .map(|(k, (name, c))| {
            LegendEntry::new(*name, c, if k == 0 { Mark::Dot } else { Mark::Line })
        })
        .collect();
    legend_ui(ui, &entries);
    Plot::new("mapping_truth_losses")
        .height((ui.available_height() - 10.0).max(80.0))
        .x_axis_label(format!("{description} [{unit}]"))
        // the feature's whole range from the first point on, as the P plot above shows it.
        .include_x(f.range.0)
        .include_x(f.range.1)
        .x_grid_spacer(nice_ticks(4))
        .y_grid_spacer(nice_ticks(3))
        .y_axis_label("final loss")
        .show(ui, |plot| {
            // the best drawn last: on top where it equals another loss.
            for (k, (name, colour)) in LOSS_LEGEND.iter().zip(colours).enumerate().rev() {
                let at = |t: &crate::experiment::TruthPoint| {
                    [t.value, [t.loss, t.loss_predicted, t.loss_p1][k]]
                };
                if k > 0 {
                    let pts = PlotPoints::from_iter(entry.done().map(at));
                    plot.line(Line::new(*name, pts).color(colour));
                }
                let dots = PlotPoints::from_iter(entry.done().map(at));
                plot.points(
                    Points::new(*name, dots)
                        .color(colour)
                        .shape(MarkerShape::Circle)
                        .filled(true)
                        .radius(if k == 0 { 3.5 } else { 2.0 }),
                );
            }
        });
}
