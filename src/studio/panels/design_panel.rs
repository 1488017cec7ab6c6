//! The design panel: one slider per design parameter and a "Reset design" button.

use crate::morph::DesignBounds;
use crate::morph::design::{NUM_PARAMS, PARAM_NAMES};

/// Label of the button that restores the default design.
pub const RESET_DESIGN: &str = "Reset design";

/// What the user did in the design panel this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DesignPanelOutput {
    /// A slider moved (P was changed in place).
    pub changed: bool,
    /// "Reset design" was clicked.
    pub reset: bool,
}

// draw the 9 design sliders (labelled with PARAM_NAMES, ranges from the bounds) and the reset button.
/// Draws the design sliders into `ui`, editing `p` in place within `bounds`, and a
/// "Reset design" button (the caller performs the reset).
pub fn design_panel_ui(
    ui: &mut egui::Ui,
    p: &mut [f64; NUM_PARAMS],
    bounds: &DesignBounds,
) -> DesignPanelOutput {
    let mut out = DesignPanelOutput::default();
    ui.heading("Design");
    ui.label("Finger morphology parameters P (scale factors of the rest cages).");
    ui.separator();
    for (i, name) in PARAM_NAMES.iter().enumerate() {
        let (lo, hi) = (bounds.lower[i], bounds.upper[i]);
        let slider = egui::Slider::new(&mut p[i], lo..=hi)
            .text(*name)
            .fixed_decimals(2)
            .clamping(egui::SliderClamping::Always);
        out.changed |= ui.add(slider).changed();
    }
    ui.separator();
    out.reset = ui.button(RESET_DESIGN).clicked();
    out
}
