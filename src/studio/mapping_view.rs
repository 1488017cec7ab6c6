//! The mapping view's state: the feature it sweeps, the cached sweep of the predicted P along
//! that feature (the rest of the task held), and its ground truth (the best frozen P) computed in
//! the background while the view is shown.

use super::design_state::DesignState;
use super::panels::{TruthState, TruthView, mapping_panel_ui};
use super::truth::{MappingTruth, TruthEntry, TruthKey};
use super::workers::Workers;
use crate::experiment::MappingSweep;
use crate::task::Task;

/// Number of feature values a mapping sweep predicts at.
pub const MAPPING_POINTS: usize = 61;

/// The mapping view: its feature, cached sweep and ground truth.
pub(crate) struct MappingView {
    /// The feature swept (an index into the scenario's features; see [`MappingView::feature`]).
    pub feature: usize,
    /// The parameter drawn in full (its band and ground truth; the others dimmed).
    pub param: usize,
    sweep: Option<(TruthKey, MappingSweep)>,
    /// The ground truth: its cache and worker.
    pub truth: MappingTruth,
}

impl MappingView {
    /// The view sweeping feature `feature`, nothing computed yet; its ground truth runs on
    /// threads of `workers`.
    pub fn new(feature: usize, workers: &Workers) -> Self {
        Self {
            feature,
            param: 0,
            sweep: None,
            truth: MappingTruth::new().with_workers(workers),
        }
    }

    /// The feature swept for `task` (the remembered one, within the scenario's features).
    pub fn feature(&self, task: &Task) -> usize {
        self.feature
            .min(task.scenario.features().len().saturating_sub(1))
    }

    /// What the sweep and ground truth depend on: the scenario, the feature and the other
    /// features of `task`.
    pub fn key(&self, task: &Task) -> TruthKey {
        TruthKey::new(task.scenario, &task.features, self.feature(task))
    }

    /// Forgets the cached sweep and ground truth (a new predictor).
    pub fn forget(&mut self) {
        self.sweep = None;
        self.truth.clear();
    }

    // the sweep of the current key, computed when the key changed.
    /// The predicted P at [`MAPPING_POINTS`] values of the feature, with the other features held
    /// at the current task, and its ensemble spread; `None` without a trained model. Cached until
    /// the key changes.
    pub fn sweep(&mut self, design: &mut DesignState) -> Option<&MappingSweep> {
        let key = self.key(design.task());
        if self.sweep.as_ref().is_none_or(|(k, _)| *k != key) {
            let (net, features) = design.network_and_task()?;
            let sweep =
                crate::experiment::sweep_feature(net, features, key.feature, MAPPING_POINTS)
                    .ok()?;
            self.sweep = Some((key, sweep));
        }
        self.sweep.as_ref().map(|(_, s)| s)
    }

    // keep the ground truth of the shown sweep coming (or cancel it when hidden).
    /// Keeps the ground truth of the current key coming while `shown` (at UI time `now`,
    /// waking `repaint`); hidden or without a model, it is cancelled.
    pub fn update_truth(
        &mut self,
        design: &mut DesignState,
        shown: bool,
        now: f64,
        repaint: Option<&egui::Context>,
    ) {
        let key = self.key(design.task());
        let want = if shown {
            design
                .network_and_task()
                .map(|(net, features)| (key, net, features))
        } else {
            None
        };
        self.truth.update(want, now, repaint);
    }

    /// The ground truth computed so far for the current key (the tests' accessor,
    /// `StudioQueries::mapping_truth_entry`).
    #[cfg(any(test, feature = "testbeds"))]
    pub fn truth_entry(&self, task: &Task) -> Option<&TruthEntry> {
        self.truth.entry(&self.key(task))
    }

    // the panel: feature picker, sweep plots and the ground truth's state.
    /// Draws the mapping view of `design`'s task (the feature picker may change the feature).
    pub fn ui(&mut self, ui: &mut egui::Ui, design: &mut DesignState) {
        let message = design.source().message();
        let key = self.key(design.task());
        let state = if self.truth.running_key() == Some(&key) {
            TruthState::Running
        } else if self.truth.is_pending() {
            TruthState::Pending
        } else if self.truth.entry(&key).is_some_and(TruthEntry::is_complete) {
            TruthState::Done
        } else {
            TruthState::Off
        };
        let mut feature = self.feature(design.task());
        self.sweep(design);
        let bounds = *design.bounds();
        let sweep = self
            .sweep
            .as_ref()
            .filter(|(k, _)| *k == key)
            .map(|(_, s)| (s, &bounds));
        let truth = TruthView {
            entry: self.truth.entry(&key),
            state,
            points: self.truth.points,
            search: self.truth.search(key.scenario),
        };
        let task = design.task();
        mapping_panel_ui(
            ui,
            task.scenario,
            &task.features,
            (&mut feature, &mut self.param),
            sweep,
            &truth,
            &message,
        );
        self.feature = feature;
    }
}
