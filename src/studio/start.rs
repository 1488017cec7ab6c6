//! Where the studio opens: a scenario, its task and an object given on the command line
//! (`task2morph studio --scenario --task --object`), or a result file to reopen (`--from`), on
//! top of the remembered state; a session recorded from the start (`--record`) and the signal
//! that closes the window.

use super::app::StudioApp;
use super::error::StudioError;
use super::memory::StudioMemory;
use crate::task::Scenario;

/// Where the studio opens (`task2morph studio --scenario --task --object`, `--from`); `None`
/// keeps what the studio was left on.
#[derive(Clone, Debug, Default)]
pub struct StudioStart {
    /// The scenario shown first.
    pub scenario: Option<Scenario>,
    /// Its task features (checked against the scenario's ranges by the caller).
    pub features: Option<Vec<f64>>,
    /// A convex OBJ in place of the scenario's movable object ("Load object...").
    pub object: Option<std::path::PathBuf>,
    /// A result file to reopen ("Reopen result"): its scenario, task, object and best design.
    pub from: Option<std::path::PathBuf>,
    /// Start the demo tour at once (`studio --demo`, the "Demo tour" button).
    pub demo: bool,
    /// Record the session into this `.rrd` from the start (`studio --record`).
    pub record: Option<std::path::PathBuf>,
    /// Replace an existing [`StudioStart::record`] file (`--force`).
    pub force: bool,
    /// Raised by a signal (Ctrl-C): the window closes as its close button does.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl StudioStart {
    /// The remembered studio state with this start's scenario and task in it.
    pub fn applied_to(&self, mut memory: StudioMemory) -> StudioMemory {
        if let Some(s) = self.scenario {
            memory.scenario = s.name().to_string();
            if let Some(f) = &self.features {
                memory.tasks.insert(s.name().to_string(), f.clone());
            }
        }
        memory
    }

    // the remembered studio with this start applied: scenario and task, object, result file.
    /// The studio as it was left (`memory`) with this start applied: its scenario and task, its
    /// object loaded and its result file reopened (a failure of either is the studio's status
    /// line, as for the buttons).
    pub fn open(&self, memory: StudioMemory) -> Result<StudioApp, StudioError> {
        let mut app = StudioApp::with_memory(&self.applied_to(memory))?;
        if let Some(path) = &self.object {
            app.load_object(path);
        }
        if let Some(path) = &self.from {
            app.reopen_result(path);
        }
        if let Some(path) = &self.record {
            app.start_recording(path, self.force)?;
        }
        if self.demo {
            app.start_demo();
        }
        Ok(app)
    }
}

/// Closes the window of `ctx` (as its close button: the studio's `on_exit` runs) once `stop` is
/// raised; a thread that looks ten times a second, since a signal handler cannot wake egui.
pub(crate) fn close_on(stop: std::sync::Arc<std::sync::atomic::AtomicBool>, ctx: egui::Context) {
    let watch = move || {
        while !stop.load(std::sync::atomic::Ordering::Relaxed) {
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        ctx.request_repaint();
    };
    let _ = std::thread::Builder::new()
        .name("close-on-signal".into())
        .spawn(watch);
}
