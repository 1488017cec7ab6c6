//! The design studio: an eframe app with a design panel and a software-rendered 3D viewport.
//!
//! [`StudioApp`] (in [`app`]) holds the design P, the deformed finger geometry and the viewport;
//! each side panel lives in its own file under [`panels`]; [`viewport`] projects, culls, lights and
//! depth-sorts the deformed meshes for egui's painter (no GPU needed), seen through the orbit
//! [`camera`]. [`run_native`] opens the studio window.

pub mod app;
pub mod camera;
pub mod error;
pub mod panels;
pub mod viewport;

pub use app::StudioApp;
pub use camera::OrbitCamera;
pub use error::StudioError;
pub use viewport::{FrameStats, Viewport};

/// Title of the studio window.
pub const WINDOW_TITLE: &str = "task2morph studio";

// open the studio in a native window and block until it is closed.
/// Opens the studio in a native window (glow renderer; works on Mesa llvmpipe) and blocks until
/// the window is closed.
pub fn run_native() -> Result<(), StudioError> {
    let app = StudioApp::new()?;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(WINDOW_TITLE)
            .with_inner_size([1280.0, 800.0])
            .with_transparent(false),
        ..Default::default()
    };
    eframe::run_native(
        WINDOW_TITLE,
        options,
        Box::new(move |_cc| Ok(Box::new(app) as Box<dyn eframe::App>)),
    )
    .map_err(|e| StudioError::Window(e.to_string()))
}
