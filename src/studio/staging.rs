//! The scene the viewport shows for the design state: the finger's body-frame parts, the
//! scenario's objects, targets and goal ghost ([`Stage`]), the rest poses, and the scene
//! assembled at the rest pose or at one step of the best rollout, with its task handles; and per
//! design change the parry3d shapes of the links (what picking ray-casts, posed like the frame
//! shown) and the design check's warnings.

use std::time::Instant;

use super::design_state::{DesignState, ms};
use super::playback::Playback;
use super::scene_view::{FingerParts, Overlay, SceneView, Stage};
use super::task_handles::{PickScene, TaskHandle, task_handles};
use crate::morph::FingerGeometry;
use crate::morph::Pose;
use crate::record::poses_at;
use crate::sim::Model;
use crate::task::LinkShapes;
use crate::task::{DesignWarning, check_shapes};
use crate::task::{Scenario, Task};

/// The staged scene of the current task and design.
#[derive(Default)]
pub(crate) struct Staging {
    parts: FingerParts,
    stage: Stage,
    rest_poses: Vec<Pose>,
    /// The assembled scene.
    pub view: SceneView,
    /// The task handles in the assembled scene.
    pub handles: Vec<TaskHandle>,
    /// Counts assemblies (the viewport rebuilds its frame when it changes).
    pub revision: u64,
    /// The rollout step shown (`None`: the rest pose).
    pub step: Option<usize>,
    /// The links' parry3d shapes, posed like the frame shown (what picking ray-casts).
    pub pick: PickScene,
    /// The design check's warnings for the current task and design.
    pub warnings: Vec<DesignWarning>,
    /// Why the links' shapes could not be built, if they could not (picking then finds nothing).
    pub shape_error: Option<String>,
}

impl Staging {
    // body-frame parts, rest poses and stage of the design state; returns the time it took (ms).
    /// Rebuilds the parts, rest poses and stage of `design` (the goal ghost is the scene's last
    /// joint at the scenario's goal angle; the targets are the scenario's); assemble next.
    pub fn restage(&mut self, design: &DesignState) -> f64 {
        self.restage_from(design.task(), design.model(), design.geometry())
    }

    /// [`Staging::restage`] from a task, its design's model and deformed finger (what
    /// [`super::video`] stages for a run's best design, in the run's own scene).
    pub fn restage_from(&mut self, task: &Task, model: &Model, geometry: &FingerGeometry) -> f64 {
        let t0 = Instant::now();
        let mut q = vec![0.0; model.ndof];
        self.rest_poses = poses_at(model, &q);
        let ghost = task.scenario.goal_angle().and_then(|angle| {
            *q.last_mut()? = angle;
            let poses = poses_at(model, &q);
            poses.last().map(|pose| (poses.len() - 1, *pose))
        });
        let targets = task.scenario.targets(&task.features);
        self.stage = Stage::new(model, targets, ghost);
        self.parts = FingerParts::new(geometry);
        match LinkShapes::new(model, geometry) {
            Ok(shapes) => {
                self.warnings = check_shapes(model, &shapes);
                self.pick.shapes = Some(shapes);
                self.shape_error = None;
            }
            Err(e) => {
                self.warnings.clear();
                self.pick.shapes = None;
                self.shape_error = Some(e.to_string());
            }
        }
        self.step = None;
        ms(t0.elapsed())
    }

    // the scene at the rest pose or at a step of `frame` (a playback and its sim time).
    /// Assembles the scene at the rest pose, or at the step of `frame`'s playback at its time,
    /// and the task handles of `scenario` in it.
    pub fn assemble(&mut self, scenario: Scenario, frame: Option<(&Playback, f64)>) {
        let step = frame.map(|(pb, time)| (pb.step_at(time), pb));
        match step {
            Some((t, pb)) if pb.poses.get(t).is_some() => {
                let overlay = Overlay {
                    contacts: pb.contacts_at(t),
                    force_scale: pb.force_scale,
                    trail: &pb.tip[..(t + 1).min(pb.tip.len())],
                };
                self.view
                    .assemble(&self.parts, &self.stage, &pb.poses[t], &overlay);
                self.pick.set_poses(&pb.poses[t]);
                self.step = Some(t);
            }
            _ => {
                self.view.assemble(
                    &self.parts,
                    &self.stage,
                    &self.rest_poses,
                    &Overlay::default(),
                );
                self.pick.set_poses(&self.rest_poses);
                self.step = None;
            }
        }
        self.handles = task_handles(scenario, &self.view);
        self.revision += 1;
    }
}
