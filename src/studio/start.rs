//! Where the studio opens: a scenario, its task and an object given on the command line
//! (`task2morph studio --scenario --task --object`) on top of the remembered state.

use super::memory::StudioMemory;
use crate::task::Scenario;

/// Where the studio opens (`task2morph studio --scenario --task --object`); `None` keeps what
/// the studio was left on.
#[derive(Clone, Debug, Default)]
pub struct StudioStart {
    /// The scenario shown first.
    pub scenario: Option<Scenario>,
    /// Its task features (checked against the scenario's ranges by the caller).
    pub features: Option<Vec<f64>>,
    /// A convex OBJ in place of the scenario's movable object ("Load object...").
    pub object: Option<std::path::PathBuf>,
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
}
