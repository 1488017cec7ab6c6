//! The design panel: one slider per design parameter with its change from the predicted design
//! and, for an ensemble model, the members' spread around the prediction ("± 0.12" beside the
//! slider and a band on its rail), the "Keep manual design" toggle and a "Reset design" button.
//! The sliders of the parameters that move a finger link clicked in the viewport are highlighted
//! (a tinted row, the name in bold), with a line naming the link.

use crate::morph::DesignBounds;
use crate::morph::{NUM_PARAMS, param_label};

/// Label of the button that restores the predicted design.
pub(crate) const RESET_DESIGN: &str = "Reset design";
/// Label of the toggle that keeps a manual design when the task changes.
pub(crate) const KEEP_MANUAL: &str = "Keep manual design";

/// Colour of a delta that increases a parameter.
const UP: egui::Color32 = egui::Color32::from_rgb(110, 200, 120);
/// Colour of a delta that decreases a parameter.
const DOWN: egui::Color32 = egui::Color32::from_rgb(230, 120, 90);
/// Width of a design slider's rail when the spread is shown beside it (egui's default is 100).
const SPREAD_SLIDER_WIDTH: f32 = 60.0;
/// Tint behind a highlighted slider's row.
const HIGHLIGHT: egui::Color32 = egui::Color32::from_rgba_premultiplied(90, 70, 20, 90);
/// Colour of a highlighted slider's name.
const HIGHLIGHT_TEXT: egui::Color32 = egui::Color32::from_rgb(250, 200, 90);
/// Colour of the spread band on a slider's rail.
const BAND: egui::Color32 = egui::Color32::from_rgba_premultiplied(60, 110, 170, 110);

/// The text beside a slider for the ensemble's spread `s` around the prediction.
pub fn spread_text(s: f64) -> String {
    format!("± {s:.2}")
}

/// The line above the sliders for a clicked finger link `link` whose cage the parameters
/// `params` move.
pub fn selection_text(link: &str, params: &[usize]) -> String {
    if params.is_empty() {
        format!("{link}: no design parameter changes it")
    } else {
        let names: Vec<String> = params
            .iter()
            .filter(|&&i| i < NUM_PARAMS)
            .map(|&i| param_label(i))
            .collect();
        format!("{link}: moved by {}", names.join(", "))
    }
}

/// What the user did in the design panel this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct DesignPanelOutput {
    /// A slider moved (P was changed in place).
    pub changed: bool,
    /// "Reset design" was clicked.
    pub reset: bool,
    /// "Keep manual design" was toggled.
    pub manual_toggled: bool,
}

// the band [m − s, m + s] (clamped to the range) and a tick at m, painted on a horizontal
// slider's rail with egui's geometry: the rail is `slider_width` wide from the widget's left
// edge, and a value's position is inset by the circle handle's radius (height / 2.5).
fn band_shape(
    ui: &egui::Ui,
    widget: egui::Rect,
    range: (f64, f64),
    mean: f64,
    spread: f64,
) -> egui::Shape {
    let height = ui
        .text_style_height(&egui::TextStyle::Body)
        .max(ui.spacing().interact_size.y);
    let left = widget.left();
    let inset = height / 2.5;
    let (x0, x1) = (left + inset, left + ui.spacing().slider_width - inset);
    let (lo, hi) = range;
    let at = |v: f64| {
        let t = if hi > lo {
            ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        x0 + (x1 - x0) * t as f32
    };
    let cy = widget.center().y;
    let (a, b) = (at(mean - spread), at(mean + spread));
    let half = 0.3 * height;
    let band = egui::Rect::from_min_max(
        egui::pos2(a.min(b - 2.0), cy - half),
        egui::pos2(b.max(a + 2.0), cy + half),
    );
    let m = at(mean);
    egui::Shape::Vec(vec![
        egui::Shape::rect_filled(band, 2.0, BAND),
        egui::Shape::line_segment(
            [egui::pos2(m, cy - half), egui::pos2(m, cy + half)],
            egui::Stroke::new(1.5, BAND.to_opaque()),
        ),
    ])
}

// draw the 9 design sliders (labelled with `param_label`, ranges from the bounds), each with its
// delta from `reference` and the ensemble's spread, the manual toggle and the reset button.
/// Draws the design sliders into `ui`, editing `p` in place within `bounds`; beside each slider
/// the ensemble's spread around the prediction (`spread`: the per-component standard deviation
/// over its members, `None` for a single network; also a band on the rail around `predicted`)
/// and its change from `reference` (the predicted or start design); the "Keep manual design"
/// toggle (`manual`) and a "Reset design" button (the caller performs the reset). The sliders
/// of `highlight` (parameter indices) are highlighted for the clicked link `selected` (its name).
#[allow(clippy::too_many_arguments)]
pub(crate) fn design_panel_ui(
    ui: &mut egui::Ui,
    p: &mut [f64; NUM_PARAMS],
    reference: &[f64; NUM_PARAMS],
    predicted: &[f64; NUM_PARAMS],
    spread: Option<&[f64; NUM_PARAMS]>,
    manual: &mut bool,
    bounds: &DesignBounds,
    (selected, highlight): (Option<&str>, &[usize]),
) -> DesignPanelOutput {
    let mut out = DesignPanelOutput::default();
    ui.heading("Design");
    ui.label("Finger morphology parameters P (scale factors of the rest cages).");
    if let Some(link) = selected {
        ui.colored_label(HIGHLIGHT_TEXT, selection_text(link, highlight));
    }
    for i in 0..NUM_PARAMS {
        let name = param_label(i);
        let (lo, hi) = (bounds.lower[i], bounds.upper[i]);
        let lit = highlight.contains(&i);
        ui.horizontal(|ui| {
            if spread.is_some() {
                // room for the spread and the delta beside the slider in the panel.
                ui.spacing_mut().slider_width = SPREAD_SLIDER_WIDTH;
            }
            // painted under the slider once its place is known.
            let band = ui.painter().add(egui::Shape::Noop);
            let tint = ui.painter().add(egui::Shape::Noop);
            let text = if lit {
                egui::RichText::new(&name).strong().color(HIGHLIGHT_TEXT)
            } else {
                egui::RichText::new(&name)
            };
            let slider = egui::Slider::new(&mut p[i], lo..=hi)
                .text(text)
                // shown rounded, kept exact (fixed decimals would round the value every frame).
                .custom_formatter(|v, _| format!("{v:.2}"))
                .clamping(egui::SliderClamping::Always);
            let response = ui.add(slider);
            out.changed |= response.changed();
            if lit {
                let row = response.rect.expand(2.0);
                ui.painter()
                    .set(tint, egui::Shape::rect_filled(row, 3.0, HIGHLIGHT));
            }
            if let Some(s) = spread.map(|s| s[i]) {
                ui.painter().set(
                    band,
                    band_shape(ui, response.rect, (lo, hi), predicted[i], s),
                );
                ui.label(egui::RichText::new(spread_text(s)).small().weak())
                    .on_hover_text(
                        "spread of the ensemble's members around the prediction (one standard \
                     deviation; the band on the slider)",
                    );
            }
            let d = p[i] - reference[i];
            if d.abs() >= 0.005 {
                let colour = if d > 0.0 { UP } else { DOWN };
                ui.colored_label(colour, format!("{d:+.2}"));
            }
        });
    }
    out.manual_toggled = ui.checkbox(manual, KEEP_MANUAL).changed();
    out.reset = ui.button(RESET_DESIGN).clicked();
    out
}
