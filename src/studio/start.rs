//! Where the studio opens: a scenario, its task and an object given on the command line
//! (`task2morph studio --scenario --task --object`), or a result file to reopen (`--from`), on
//! top of the remembered state.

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
        if self.demo {
            app.start_demo();
        }
        Ok(app)
    }
}
