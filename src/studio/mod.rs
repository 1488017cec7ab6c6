//! The design studio: an eframe app where a designer picks a scenario, edits its task, sees the
//! predicted finger in the scenario's scene, fine-tunes it on a worker thread with live plots,
//! and plays back the best rollout; undo and redo, and a saved result reopened.
//!
//! [`StudioApp`] (in [`app`]) composes the parts and lays them out: [`design_state`] holds the
//! task, the prediction and the design (no egui), `staging` the scene built from them,
//! `run_slot` one worker run (the fine-tune, each compare arm), [`memory`] what is remembered
//! between launches, `mapping_view` the mapping view's sweep and ground truth; each panel
//! lives in its own file under [`panels`] (the object panel loads an OBJ hull in place of the
//! movable object); `staging` also holds the links' parry3d shapes and the design check's
//! warnings; [`prediction`] proposes a design for a task;
//! [`geometry`] holds the vector helpers and the picking ray; [`scene_view`] poses
//! the deformed finger and the objects in world coordinates; [`viewport`] projects, culls, lights
//! and depth-sorts them for egui's painter (no GPU needed), seen through the orbit [`camera`];
//! [`task_handles`] picks what is under the mouse with parry3d ray casts (the finger's links, the
//! box, stake, plank or convex object, the targets; face handles on screen) and turns a drag into
//! new task features, a click on a finger link into the design parameters highlighted;
//! `worker` runs co-design on its own thread ([`workers`] counts and joins every worker
//! thread) and [`run_progress`] folds its events into what the plots show; [`compare`] runs
//! task2morph and diffhand side by side; [`demo`] schedules the demo tour; [`truth`] computes the mapping view's ground truth (the best frozen P) in the
//! background; [`playback`] replays the best rollout; [`video`] writes it as an animated GIF
//! (drawn by `raster`); [`history`] keeps the undo steps; [`result_file`] writes a result and reads
//! one back to reopen it. [`run_native`] opens the studio window (its state persisted by eframe).

pub mod app;
pub mod camera;
pub mod compare;
pub mod compare_scene;
pub mod demo;
pub mod design_state;
pub mod error;
pub mod geometry;
pub mod history;
pub(crate) mod mapping_view;
pub mod memory;
pub mod panels;
pub mod playback;
pub mod prediction;
pub(crate) mod raster;
pub mod result_file;
pub mod run_progress;
pub(crate) mod run_slot;
pub mod scene_view;
pub(crate) mod staging;
pub mod start;
pub mod task_handles;
pub mod truth;
pub mod video;
pub mod viewport;
pub(crate) mod worker;
pub mod workers;

pub use app::StudioApp;
#[cfg(any(test, feature = "testbeds"))]
pub use app::StudioQueries;
pub use camera::OrbitCamera;
pub use error::StudioError;
pub use memory::{RightView, StudioMemory};
pub use prediction::Predictor;
pub use start::StudioStart;

/// Title of the studio window.
pub(crate) const WINDOW_TITLE: &str = "task2morph studio";

// open the studio in a native window and block until it is closed.
/// Opens the studio in a native window (glow renderer; works on Mesa llvmpipe) and blocks until
/// the window is closed. The studio comes back as it was left (scenario, task features, view,
/// fine-tune settings and the window: eframe persistence); stored values that no longer make
/// sense fall back to the defaults. It says on stderr what it is doing until the studio is ready
/// (opening the window, then loading the model and staging the first scene, with the seconds
/// each took), since a first start on a cold machine can take a while before the window shows.
pub fn run_native(start: StudioStart) -> Result<(), StudioError> {
    let t0 = std::time::Instant::now();
    eprintln!("task2morph studio: opening the window (OpenGL through eframe/glow) ...");
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(WINDOW_TITLE)
            .with_inner_size([1400.0, 860.0])
            .with_transparent(false),
        ..Default::default()
    };
    eframe::run_native(
        WINDOW_TITLE,
        options,
        Box::new(move |cc| {
            let window = t0.elapsed().as_secs_f64();
            eprintln!(
                "task2morph studio: window open after {window:.1} s; loading the model and \
                 staging the first scene ..."
            );
            let mut app = start.open(StudioMemory::from_storage(cc.storage))?;
            eprintln!(
                "task2morph studio: ready after {:.1} s (model and scene {:.1} s)",
                t0.elapsed().as_secs_f64(),
                t0.elapsed().as_secs_f64() - window
            );
            app.set_repaint_context(cc.egui_ctx.clone());
            if let Some(stop) = start.stop.clone() {
                start::close_on(stop, cc.egui_ctx.clone());
            }
            Ok(Box::new(app) as Box<dyn eframe::App>)
        }),
    )
    .map_err(|e| StudioError::Window(e.to_string()))
}
