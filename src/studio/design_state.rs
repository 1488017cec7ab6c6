//! What the studio designs, without egui: the scene of every scenario and the task features last
//! used in each, the current task, the predictor and its prediction (with spread and source), the
//! design P (the prediction, or manual), its deformed finger geometry and simulator model, the
//! object file loaded in place of a scenario's movable object, and what the last change cost
//! ([`UpdateTiming`]). A change that fails leaves everything as it was.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::error::StudioError;
use super::prediction::{PredictionSource, Predictor};
use crate::morph::NUM_PARAMS;
use crate::morph::{ComponentLibrary, DesignBounds, FingerGeometry, finger_geometry};
use crate::net::MorphNet;
use crate::sim::Model;
use crate::task::{Scenario, Scene, Task, TaskError};

/// Time taken by the last task or design update (prediction, deformation, posing), in ms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateTiming {
    /// Building the task (model) for new features.
    pub task_ms: f64,
    /// The prediction.
    pub predict_ms: f64,
    /// Deforming the meshes and cages.
    pub deform_ms: f64,
    /// Posing the finger and assembling the scene.
    pub scene_ms: f64,
}

impl UpdateTiming {
    /// The whole update.
    pub fn total_ms(&self) -> f64 {
        self.task_ms + self.predict_ms + self.deform_ms + self.scene_ms
    }
}

/// The task, the prediction and the design of the studio.
pub struct DesignState {
    lib: &'static ComponentLibrary,
    scenes: HashMap<Scenario, Scene>,
    objects: HashMap<Scenario, PathBuf>,
    features: HashMap<Scenario, Vec<f64>>,
    task: Task,
    bounds: DesignBounds,
    p: [f64; NUM_PARAMS],
    predicted: [f64; NUM_PARAMS],
    spread: Option<[f64; NUM_PARAMS]>,
    source: PredictionSource,
    /// The design is set by hand: a new task keeps it instead of taking the prediction.
    pub manual: bool,
    predictor: Predictor,
    geometry: FingerGeometry,
    model: Model,
    timing: UpdateTiming,
}

impl DesignState {
    // every scenario's scene and task (remembered ones when they check), `scenario` current.
    /// The state on `scenario` at the predicted design; `tasks` holds remembered task features
    /// by scenario name (ones that fail their scenario's checks give way to the default task).
    pub fn new(scenario: Scenario, tasks: &HashMap<String, Vec<f64>>) -> Result<Self, StudioError> {
        let lib = ComponentLibrary::default_library()?;
        let mut scenes = HashMap::new();
        let mut features = HashMap::new();
        for s in Scenario::ALL {
            scenes.insert(s, s.scene()?);
            let f = tasks
                .get(s.name())
                .filter(|f| s.check_features(f).is_ok())
                .cloned()
                .unwrap_or_else(|| s.default_task());
            features.insert(s, f);
        }
        let task = Task::with_scene(scenario, scenes[&scenario].clone(), &features[&scenario])?;
        let bounds = task.bounds;
        let mut predictor = Predictor::new();
        let (p, source, spread) = predictor.predict_with_spread(scenario, &task.features, &bounds);
        let geometry = finger_geometry(&p, lib, &bounds)?;
        let model = design_model(&task, &p)?;
        Ok(Self {
            lib,
            scenes,
            objects: HashMap::new(),
            features,
            task,
            bounds,
            p,
            predicted: p,
            spread,
            source,
            manual: false,
            predictor,
            geometry,
            model,
            timing: UpdateTiming::default(),
        })
    }

    // build the task and prediction of (scenario, features); on error nothing changes.
    /// Makes `features` of `scenario` the task (checked against the scenario's ranges) and
    /// predicts for it; unless the design is manual, the design becomes the prediction.
    pub fn set_task(&mut self, scenario: Scenario, features: Vec<f64>) -> Result<(), StudioError> {
        let t0 = Instant::now();
        let task = Task::with_scene(scenario, self.scenes[&scenario].clone(), &features)?;
        let t1 = Instant::now();
        let (predicted, source, spread) =
            self.predictor
                .predict_with_spread(scenario, &task.features, &task.bounds);
        let t2 = Instant::now();
        let p = if self.manual { self.p } else { predicted };
        let mut geometry = self.geometry.clone();
        geometry.update(&p, self.lib, &task.bounds)?;
        let t3 = Instant::now();
        self.model = design_model(&task, &p)?;
        self.task = task;
        self.p = p;
        self.geometry = geometry;
        self.bounds = self.task.bounds;
        self.predicted = predicted;
        self.spread = spread;
        self.source = source;
        self.features.insert(scenario, features);
        self.timing = UpdateTiming {
            task_ms: ms(t1 - t0),
            predict_ms: ms(t2 - t1),
            deform_ms: ms(t3 - t2),
            scene_ms: self.timing.scene_ms,
        };
        Ok(())
    }

    // re-deform for a new design; on error P and the geometry stay as they were.
    /// Sets the design P and re-deforms the finger; an out-of-bounds or non-finite P is an error
    /// and changes nothing.
    pub fn set_design(&mut self, p: [f64; NUM_PARAMS]) -> Result<(), StudioError> {
        let t0 = Instant::now();
        self.geometry.update(&p, self.lib, &self.bounds)?;
        let t1 = Instant::now();
        match design_model(&self.task, &p) {
            Ok(model) => self.model = model,
            Err(e) => {
                let _ = self.geometry.update(&self.p, self.lib, &self.bounds);
                return Err(e);
            }
        }
        self.p = p;
        self.timing = UpdateTiming {
            task_ms: 0.0,
            predict_ms: 0.0,
            deform_ms: ms(t1 - t0),
            scene_ms: self.timing.scene_ms,
        };
        Ok(())
    }

    // the scene with the OBJ hull in place of the movable object, as `design --object` builds it.
    /// Replaces the current scenario's movable object (Flip Box's box) by the convex hull of the
    /// OBJ file `path`, on the same joint and fitted into the task's box, exactly as `design
    /// --object` does ([`Scene::with_object_mesh`]), and rebuilds the task. A bad file (missing,
    /// open, flipped, not convex, NaN) is an error and changes nothing.
    pub fn load_object(&mut self, path: &Path) -> Result<(), StudioError> {
        self.load_object_into(self.task.scenario, path)
    }

    // the OBJ hull in `scenario`'s scene; the task is rebuilt when it is the current one.
    /// Replaces the movable object of `scenario` (current or not) by the convex hull of the OBJ
    /// file `path`, like [`Self::load_object`]; the current task is rebuilt when `scenario` is
    /// its scenario, the others take the hull when they are chosen. A bad file is an error and
    /// changes nothing.
    pub fn load_object_into(&mut self, scenario: Scenario, path: &Path) -> Result<(), StudioError> {
        let scene = (self.scenes[&scenario].clone()).with_object_mesh(path)?;
        self.replace_scene(scenario, scene)?;
        self.objects.insert(scenario, path.to_owned());
        Ok(())
    }

    // `scene` for `scenario`, the task rebuilt on it when current; on error the old scene stays.
    fn replace_scene(&mut self, scenario: Scenario, scene: Scene) -> Result<(), StudioError> {
        let previous = self.scenes.insert(scenario, scene);
        if scenario == self.task.scenario {
            let features = self.task.features.clone();
            if let Err(e) = self.set_task(scenario, features) {
                if let Some(old) = previous {
                    self.scenes.insert(scenario, old);
                }
                return Err(e);
            }
        }
        Ok(())
    }

    /// Puts the current scenario's own movable object back (its scene as shipped) and rebuilds
    /// the task; on error nothing changes.
    pub fn unload_object(&mut self) -> Result<(), StudioError> {
        self.unload_object_of(self.task.scenario)
    }

    /// Puts the own movable object of `scenario` (current or not) back, like
    /// [`Self::unload_object`]; on error nothing changes.
    pub fn unload_object_of(&mut self, scenario: Scenario) -> Result<(), StudioError> {
        let scene = scenario.scene()?;
        self.replace_scene(scenario, scene)?;
        self.objects.remove(&scenario);
        Ok(())
    }

    /// The OBJ files loaded in place of the movable objects, by scenario.
    pub fn object_files(&self) -> &HashMap<Scenario, PathBuf> {
        &self.objects
    }

    /// The OBJ file loaded in place of the current scenario's movable object, if any.
    pub fn object_file(&self) -> Option<&Path> {
        self.objects.get(&self.task.scenario).map(PathBuf::as_path)
    }

    /// Whether the current scenario's scene has a movable object an OBJ file can replace.
    pub fn has_movable_object(&self) -> bool {
        self.task
            .scene
            .objects
            .iter()
            .any(|o| !matches!(o.joint, crate::task::JointSpec::Fixed))
    }

    /// Predicts with `predictor` from now on and re-predicts the current task.
    pub fn set_predictor(&mut self, predictor: Predictor) -> Result<(), StudioError> {
        self.predictor = predictor;
        self.set_task(self.task.scenario, self.task.features.clone())
    }

    /// Records how long posing the finger and assembling the scene took.
    pub fn set_scene_ms(&mut self, scene_ms: f64) {
        self.timing.scene_ms = scene_ms;
    }

    /// The current task (scenario and features).
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The task features last used for `scenario`.
    pub fn features_of(&self, scenario: Scenario) -> &[f64] {
        &self.features[&scenario]
    }

    /// The task features last used per scenario.
    pub fn all_features(&self) -> &HashMap<Scenario, Vec<f64>> {
        &self.features
    }

    /// The current design P.
    pub fn design(&self) -> &[f64; NUM_PARAMS] {
        &self.p
    }

    /// The design the predictor proposed for the current task.
    pub fn predicted(&self) -> &[f64; NUM_PARAMS] {
        &self.predicted
    }

    /// The ensemble's spread around the prediction (`None` for a single network or none).
    pub fn spread(&self) -> Option<&[f64; NUM_PARAMS]> {
        self.spread.as_ref()
    }

    /// Where the prediction came from.
    pub fn source(&self) -> &PredictionSource {
        &self.source
    }

    /// The design bounds of the current task.
    pub fn bounds(&self) -> &DesignBounds {
        &self.bounds
    }

    /// The deformed geometry of the current design.
    pub fn geometry(&self) -> &FingerGeometry {
        &self.geometry
    }

    /// The simulator model of the current task at the current design.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The finger library designs are built from.
    pub fn lib(&self) -> &'static ComponentLibrary {
        self.lib
    }

    /// How long the last change took.
    pub fn timing(&self) -> UpdateTiming {
        self.timing
    }

    /// The current scenario's network (if there is one) and the current task features.
    pub fn network_and_task(&mut self) -> Option<(&MorphNet, &[f64])> {
        let features = &self.task.features[..];
        self.predictor
            .network(self.task.scenario)
            .map(|net| (net, features))
    }
}

// the simulator model of `task` at design `p`.
pub(super) fn design_model(task: &Task, p: &[f64; NUM_PARAMS]) -> Result<Model, StudioError> {
    let design = task.sim_params(p)?;
    Ok(task.model.with_params(design).map_err(TaskError::from)?)
}

// milliseconds of a duration.
pub(super) fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}
