//! How the studio's plots look (issue 35 §5): a legend drawn above the plot instead of over it
//! (egui_plot's own legend floats over the curves), the colours the entries are drawn in, and
//! axis ticks at "nice" steps (1, 2 or 5 × 10^k) about five to an axis, however narrow the plot.
//!
//! A legend lists the same entries in the same order every frame for the same run, so the plot
//! under it keeps its place (kittest clicks by position depend on it).

use egui::{Color32, Stroke, Vec2};
use egui_plot::{GridInput, GridMark};

/// How a legend entry is drawn beside its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mark {
    /// A line (a curve).
    Line,
    /// A thin line (a secondary curve: each episode's loss, a dimmed parameter).
    ThinLine,
    /// A filled dot (points).
    Dot,
    /// A filled rectangle (a band).
    Band,
}

/// One legend entry: its name, its colour and its mark.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LegendEntry {
    /// The name shown (also its accessible label).
    pub name: String,
    /// The colour of its curve, band or dots.
    pub colour: Color32,
    /// How it is drawn.
    pub mark: Mark,
}

impl LegendEntry {
    /// An entry named `name` drawn as `mark` in `colour`.
    pub fn new(name: impl Into<String>, colour: Color32, mark: Mark) -> Self {
        Self {
            name: name.into(),
            colour,
            mark,
        }
    }
}

/// Colours of a run's loss curves: the loss, the best loss, then the weighted terms in order
/// (matplotlib's tab10 after its blue and red).
pub(crate) const LOSS_COLORS: [Color32; 8] = [
    Color32::from_rgb(120, 160, 220),
    Color32::from_rgb(230, 80, 70),
    Color32::from_rgb(80, 190, 80),
    Color32::from_rgb(190, 140, 230),
    Color32::from_rgb(255, 160, 50),
    Color32::from_rgb(200, 130, 110),
    Color32::from_rgb(240, 140, 210),
    Color32::from_rgb(190, 190, 60),
];

/// The colour of entry `k` of [`LOSS_COLORS`] (repeating past its end).
pub(crate) fn loss_colour(k: usize) -> Color32 {
    LOSS_COLORS[k % LOSS_COLORS.len()]
}

/// The colour of morphology parameter `k` (the report's plots use the same,
/// [`crate::report::PARAM_COLORS`]).
pub(crate) fn param_colour(k: usize) -> Color32 {
    let (r, g, b) = crate::report::PARAM_COLORS[k % crate::report::PARAM_COLORS.len()];
    Color32::from_rgb(r, g, b)
}

// the width of a mark beside its name, and the gaps after a mark and after an entry (points).
const MARK_WIDTH: f32 = 16.0;
const MARK_GAP: f32 = 3.0;
const ENTRY_GAP: f32 = 10.0;

// rows of entries that fit in the panel's width, each whole, measured before drawing.
/// Draws `entries` as a legend: each its mark and its name (small text, never broken), as many
/// to a row as fit in the width of `ui`, the same rows every frame for the same entries.
pub(crate) fn legend_ui(ui: &mut egui::Ui, entries: &[LegendEntry]) {
    let width = ui.available_width();
    let font = egui::TextStyle::Small.resolve(ui.style());
    let widths: Vec<f32> = (entries.iter())
        .map(|e| {
            let galley = ui
                .painter()
                .layout_no_wrap(e.name.clone(), font.clone(), e.colour);
            MARK_WIDTH + MARK_GAP + galley.size().x
        })
        .collect();
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = f32::INFINITY;
    for (k, w) in widths.iter().enumerate() {
        if used + ENTRY_GAP + w > width {
            rows.push(Vec::new());
            used = -ENTRY_GAP;
        }
        used += ENTRY_GAP + w;
        rows.last_mut().expect("a row was pushed").push(k);
    }
    for row in rows {
        ui.horizontal(|ui| {
            ui.spacing_mut().item_spacing = egui::vec2(MARK_GAP, 1.0);
            for (i, &k) in row.iter().enumerate() {
                if i > 0 {
                    ui.add_space(ENTRY_GAP - MARK_GAP);
                }
                mark_ui(ui, &entries[k]);
                let text = egui::RichText::new(&entries[k].name).small();
                ui.add(egui::Label::new(text).extend());
            }
        });
    }
}

// the mark of one entry.
fn mark_ui(ui: &mut egui::Ui, e: &LegendEntry) {
    let (rect, _) = ui.allocate_exact_size(Vec2::new(MARK_WIDTH, 10.0), egui::Sense::hover());
    let painter = ui.painter();
    let c = rect.center();
    match e.mark {
        Mark::Line | Mark::ThinLine => {
            let w = if e.mark == Mark::Line { 2.5 } else { 1.0 };
            let ends = [c - egui::vec2(7.0, 0.0), c + egui::vec2(7.0, 0.0)];
            painter.line_segment(ends, Stroke::new(w, e.colour));
        }
        Mark::Dot => {
            painter.circle_filled(c, 3.5, e.colour);
        }
        Mark::Band => {
            painter.rect_filled(rect.shrink2(egui::vec2(1.0, 1.0)), 1.0, e.colour);
        }
    }
}

// 1, 2 or 5 × 10^k: the smallest such step at least `x`.
fn nice_step(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= x * (1.0 - 1e-9))
        .unwrap_or(10.0 * p)
}

/// A grid spacer with about `n` labelled ticks across the visible range, at a "nice" step, and
/// fainter lines at a fifth of it; the step never goes below egui_plot's smallest readable one.
pub(crate) fn nice_ticks(n: usize) -> impl Fn(GridInput) -> Vec<GridMark> {
    move |input: GridInput| {
        let (lo, hi) = input.bounds;
        let range = hi - lo;
        if !(range.is_finite() && range > 0.0) {
            return Vec::new();
        }
        let major = nice_step((range / n.max(1) as f64).max(input.base_step_size));
        let minor = major / 5.0;
        let first = (lo / minor).ceil() as i64;
        let last = (hi / minor).floor() as i64;
        (first..=last)
            .map(|i| {
                let value = i as f64 * minor;
                let on_major = i.rem_euclid(5) == 0;
                GridMark {
                    value,
                    step_size: if on_major { major } else { minor },
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(1.0), 1.0);
        assert_eq!(nice_step(1.3), 2.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert!((nice_step(0.031) - 0.05).abs() < 1e-12);
        assert_eq!(nice_step(f64::NAN), 1.0);
    }

    #[test]
    fn a_range_gets_about_n_labelled_ticks() {
        // 24 / 5 = 4.8: a step of 5.
        let ticks = nice_ticks(5)(GridInput {
            bounds: (-3.0, 21.0),
            base_step_size: 0.01,
        });
        let major: Vec<f64> = ticks
            .iter()
            .filter(|m| m.step_size == 5.0)
            .map(|m| m.value)
            .collect();
        assert_eq!(major, vec![0.0, 5.0, 10.0, 15.0, 20.0]);
        assert!(ticks.iter().all(|m| (-3.0..=21.0).contains(&m.value)));
    }
}
