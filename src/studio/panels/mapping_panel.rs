//! The mapping view: pick a task feature, and a plot shows each predicted P component as that
//! feature sweeps its range with the others held at the current task, the current value marked
//! (the studio's side of `experiment mapping`): for an ensemble, a band of its members' spread
//! around each curve; and as dots the ground truth, co-design optima at a few values of the
//! feature, appearing one by one as the background worker finishes them.

use egui_plot::{FilledArea, Legend, Line, MarkerShape, Plot, PlotPoints, Points, VLine};

use super::super::truth::TruthEntry;
use crate::experiment::MappingSweep;
use crate::morph::DesignBounds;
use crate::morph::{NUM_PARAMS, param_label};
use crate::report::PARAM_COLORS;
use crate::task::Scenario;

/// Accessible label of the feature picker.
pub const MAPPING_FEATURE: &str = "mapping feature";
/// How the ground-truth status line begins.
pub const TRUTH_STATUS: &str = "ground truth:";

/// The plot's heading for a feature (also its accessible label).
pub fn mapping_heading(description: &str) -> String {
    format!("Predicted P along {description}")
}

/// What the ground-truth worker is doing for the sweep shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TruthState {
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
pub struct TruthView<'a> {
    /// The points computed so far, if any.
    pub entry: Option<&'a TruthEntry>,
    /// What the worker does.
    pub state: TruthState,
    /// Feature values a complete sweep has.
    pub points: usize,
    /// L-BFGS-B iterations of each co-design.
    pub max_iter: usize,
}

impl TruthView<'_> {
    // "ground truth: 3 of 8 co-design optima (2 runs of ≤ 100 iterations each) · computing".
    /// The status line (also its accessible text), starting with [`TRUTH_STATUS`].
    pub fn status(&self) -> Option<String> {
        let n = self.entry.map_or(self.points, |e| e.values.len());
        let done = self.entry.map_or(0, TruthEntry::count);
        let how = format!("2 runs of ≤ {} iterations each", self.max_iter);
        let error = self.entry.and_then(|e| e.error.as_ref());
        let line = match (self.state, done) {
            (TruthState::Off, 0) if error.is_none() => return None,
            (TruthState::Pending, 0) => {
                format!("{TRUTH_STATUS} {n} co-design optima ({how}) start in a moment")
            }
            (state, d) if d < n => format!(
                "{TRUTH_STATUS} {d} of {n} co-design optima (dots; {how}){}",
                if state == TruthState::Running {
                    " · computing"
                } else {
                    ""
                }
            ),
            _ => {
                let ones = self.entry.map_or(0, |e| {
                    e.done()
                        .filter(|p| p.from == crate::experiment::mapping::FROM_ONES)
                        .count()
                });
                format!(
                    "{TRUTH_STATUS} {done} co-design optima (dots; {how}; {ones} of them from \
                     P = 1, the rest from the prediction)"
                )
            }
        };
        Some(match error {
            Some(e) => format!("{line} · failed {e}"),
            None => line,
        })
    }
}
// the feature picker, the heading, the status and the nine P lines with their bands and dots.
/// Draws the mapping view of `scenario` at task `features`: the picker (editing `feature`) and
/// the plot of `sweep` (with the design bounds: a band of mean ± spread, kept inside them, when
/// its ensemble disagrees) with the ground truth of `truth` as dots, or `message` when there is
/// no sweep (no trained model).
pub fn mapping_panel_ui(
    ui: &mut egui::Ui,
    scenario: Scenario,
    features: &[f64],
    feature: &mut usize,
    sweep: Option<(&MappingSweep, &DesignBounds)>,
    truth: &TruthView<'_>,
    message: &str,
) {
    let feats = scenario.features();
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
    if sweep.has_spread() {
        ui.weak("bands: the ensemble's spread (mean ± one standard deviation)");
    }
    if let Some(status) = truth.status() {
        // no spinner: its endless repaints would keep idle frames coming for minutes.
        ui.weak(status);
    }
    let spread = sweep.has_spread();
    Plot::new("mapping_plot")
        .height((ui.available_height() - 10.0).max(120.0))
        .legend(Legend::default())
        .x_axis_label(format!("{} [{}]", f.description, f.unit))
        .y_axis_label("P")
        .show(ui, |plot| {
            for k in 0..NUM_PARAMS {
                let name = param_label(k);
                let (r, g, b) = PARAM_COLORS[k];
                let colour = egui::Color32::from_rgb(r, g, b);
                // the band, the line and the dots share the name: one legend entry each.
                if spread {
                    let (lo, hi) = (bounds.lower[k], bounds.upper[k]);
                    let (mins, maxs): (Vec<f64>, Vec<f64>) = sweep
                        .morphs
                        .iter()
                        .zip(&sweep.spreads)
                        .map(|(m, s)| ((m[k] - s[k]).max(lo), (m[k] + s[k]).min(hi)))
                        .unzip();
                    plot.add(
                        FilledArea::new(name.as_str(), &sweep.values, &mins, &maxs)
                            .fill_color(colour.gamma_multiply(0.18))
                            .allow_hover(false),
                    );
                }
                let pts = PlotPoints::from_iter(
                    sweep
                        .values
                        .iter()
                        .zip(&sweep.morphs)
                        .map(|(v, m)| [*v, m[k]]),
                );
                plot.line(Line::new(name.as_str(), pts).color(colour));
                if let Some(entry) = truth.entry {
                    let dots = PlotPoints::from_iter(entry.done().map(|t| [t.value, t.morph[k]]));
                    plot.points(
                        Points::new(name.as_str(), dots)
                            .color(colour)
                            .shape(MarkerShape::Circle)
                            .filled(true)
                            .radius(3.5),
                    );
                }
            }
            plot.vline(VLine::new("current value", current));
        });
}
