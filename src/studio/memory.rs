//! What the studio remembers between launches ([`StudioMemory`], kept by eframe's storage as
//! RON) and the right panel's view ([`RightView`]), which is part of it.

use std::collections::HashMap;
use std::path::PathBuf;

use super::panels::FineTuneSettings;
use crate::task::Scenario;

/// What the right panel shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum RightView {
    /// The fine-tune's loss and morphology plots.
    #[default]
    Plots,
    /// The task-to-morphology mapping along one feature.
    Mapping,
    /// task2morph vs diffhand on the current task.
    Compare,
}

impl RightView {
    /// All views, in tab order.
    pub const ALL: [RightView; 3] = [RightView::Plots, RightView::Mapping, RightView::Compare];

    /// The tab's label (also its accessible name).
    pub fn label(self) -> &'static str {
        match self {
            RightView::Plots => "Plots",
            RightView::Mapping => "Mapping",
            RightView::Compare => "Compare",
        }
    }
}

/// What the studio remembers between launches.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct StudioMemory {
    /// The scenario's CLI name.
    pub scenario: String,
    /// Task features per scenario name.
    pub tasks: HashMap<String, Vec<f64>>,
    /// The fine-tune settings.
    pub fine_tune: FineTuneSettings,
    /// Camera yaw, pitch and distance.
    pub view: Option<[f32; 3]>,
    /// What the right panel shows.
    pub right_view: RightView,
    /// The feature the mapping view sweeps.
    pub mapping_feature: usize,
    /// The OBJ file loaded in place of the movable object, per scenario name ("Load object...").
    pub objects: HashMap<String, PathBuf>,
}

impl StudioMemory {
    /// The key the memory is stored under in eframe's storage.
    pub const KEY: &'static str = eframe::APP_KEY;

    /// The memory as RON text (what eframe's storage keeps).
    pub fn to_ron(&self) -> String {
        ron::to_string(self).unwrap_or_default()
    }

    // parse stored text; anything unreadable is the default memory.
    /// The memory stored as `text` ([`StudioMemory::to_ron`]); unreadable text gives the
    /// defaults (values that parse but make no sense are checked by [`super::StudioApp::with_memory`]).
    pub fn from_ron(text: &str) -> Self {
        ron::from_str(text).unwrap_or_default()
    }

    /// The memory in eframe's `storage` (the defaults without storage or a stored memory).
    pub fn from_storage(storage: Option<&dyn eframe::Storage>) -> Self {
        storage
            .and_then(|s| s.get_string(Self::KEY))
            .map(|text| Self::from_ron(&text))
            .unwrap_or_default()
    }
}

impl Default for StudioMemory {
    fn default() -> Self {
        Self {
            scenario: Scenario::FlipBox.name().to_string(),
            tasks: HashMap::new(),
            fine_tune: FineTuneSettings::default(),
            view: None,
            right_view: RightView::Plots,
            mapping_feature: 0,
            objects: HashMap::new(),
        }
    }
}
