//! The studio app: design P, its deformed finger geometry and the viewport, as an `eframe::App`.

use super::StudioError;
use super::panels::design_panel_ui;
use super::viewport::{FrameStats, Viewport};
use crate::morph::design::NUM_PARAMS;
use crate::morph::{ComponentLibrary, DesignBounds, FingerGeometry, finger_geometry};

/// Width of the design panel in points.
const PANEL_WIDTH: f32 = 300.0;

/// The studio: the design P, the deformed geometry (kept in step with P) and the 3D viewport.
///
/// Build it with [`StudioApp::new`] and run it with `eframe` (see [`super::run_native`]) or in a
/// test harness; [`StudioApp::show`] draws the whole UI into any [`egui::Ui`].
pub struct StudioApp {
    lib: &'static ComponentLibrary,
    bounds: DesignBounds,
    p: [f64; NUM_PARAMS],
    initial_p: [f64; NUM_PARAMS],
    geometry: FingerGeometry,
    revision: u64,
    viewport: Viewport,
    error: Option<String>,
}

impl StudioApp {
    // the studio on the default component library, default bounds and P = 1.
    /// The studio on the built-in finger library with default bounds and P = 1.
    pub fn new() -> Result<Self, StudioError> {
        let lib = ComponentLibrary::default_library()?;
        Self::with_design(lib, DesignBounds::default(), [1.0; NUM_PARAMS])
    }

    // the studio on a given library, bounds and initial design (restored by "Reset design").
    /// The studio on `lib` with `bounds`, starting from (and resetting to) design `p`.
    pub fn with_design(
        lib: &'static ComponentLibrary,
        bounds: DesignBounds,
        p: [f64; NUM_PARAMS],
    ) -> Result<Self, StudioError> {
        let geometry = finger_geometry(&p, lib, &bounds)?;
        let viewport = Viewport::new(&geometry);
        Ok(Self {
            lib,
            bounds,
            p,
            initial_p: p,
            geometry,
            revision: 0,
            viewport,
            error: None,
        })
    }

    /// The current design P.
    pub fn design(&self) -> &[f64; NUM_PARAMS] {
        &self.p
    }

    /// The design bounds the sliders use.
    pub fn bounds(&self) -> &DesignBounds {
        &self.bounds
    }

    /// The deformed geometry of the current design.
    pub fn geometry(&self) -> &FingerGeometry {
        &self.geometry
    }

    // re-deform for a new design; on error P and the geometry stay as they were.
    /// Sets the design P and re-deforms the finger; an out-of-bounds or non-finite P is an error
    /// and leaves the studio unchanged.
    pub fn set_design(&mut self, p: [f64; NUM_PARAMS]) -> Result<(), StudioError> {
        self.geometry.update(&p, self.lib, &self.bounds)?;
        self.p = p;
        self.revision += 1;
        self.error = None;
        Ok(())
    }

    // restore the initial design.
    /// Restores the initial design (what "Reset design" does).
    pub fn reset_design(&mut self) {
        let p = self.initial_p;
        if let Err(e) = self.set_design(p) {
            self.error = Some(e.to_string());
        }
    }

    /// The viewport (camera and last-frame statistics).
    pub fn viewport(&self) -> &Viewport {
        &self.viewport
    }

    /// The viewport, to move the camera programmatically.
    pub fn viewport_mut(&mut self) -> &mut Viewport {
        &mut self.viewport
    }

    /// What the viewport drew in the last frame.
    pub fn last_frame_stats(&self) -> &FrameStats {
        self.viewport.stats()
    }

    // screen positions of the cage handles drawn in the last frame.
    /// Screen positions (points) of the cage handles drawn in the last frame (see
    /// [`FrameStats::handles`]).
    pub fn drawn_handles(&self) -> Vec<[f32; 2]> {
        self.viewport.stats().handles.clone()
    }

    // draw the design panel and the viewport, applying slider changes to the geometry.
    /// Draws the whole studio into `ui`: the design panel on the left, the viewport in the rest.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let mut p = self.p;
        let out = egui::Panel::left("design_panel")
            .resizable(false)
            .exact_size(PANEL_WIDTH)
            .show(ui, |ui| {
                let out = design_panel_ui(ui, &mut p, &self.bounds);
                if let Some(e) = &self.error {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                ui.separator();
                let st = self.viewport.stats();
                ui.weak(format!(
                    "{} bodies · {} of {} triangles drawn",
                    self.geometry.bodies.len(),
                    st.triangles_drawn,
                    st.triangles_total
                ));
                out
            })
            .inner;
        if out.reset {
            self.reset_design();
        } else if out.changed
            && p != self.p
            && let Err(e) = self.set_design(p)
        {
            self.error = Some(e.to_string());
        }
        egui::CentralPanel::no_frame().show(ui, |ui| {
            self.viewport.ui(ui, &self.geometry, self.revision);
        });
    }
}

impl eframe::App for StudioApp {
    // one frame of the studio.
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}
