//! What the viewport shows while the Compare view is open (issue 35 §5): task2morph's and
//! diffhand's best rollouts so far side by side, each arm's finger, object, contacts and trail
//! staged as the studio stages its own scene (`Staging`), diffhand's set beside task2morph's
//! (behind it along +y, so the two stand one above the other from the studio's camera), both
//! played on one clock, and one camera framing both over their whole rollouts.
//!
//! The camera and the offset are computed when a new best rollout arrives, from every
//! `FRAMING_STRIDE`-th state of both rollouts (as the video frames a rollout), so the picture
//! does not jump while they play; the camera re-homes only when the rollouts left its framing
//! sphere or shrank well inside it, and not at all once the designer orbited or zoomed.

use super::camera::OrbitCamera;
use super::compare::{ARMS, Compare};
use super::geometry::union_bounds as union;
use super::playback::{Playback, Player};
use super::scene_view::SceneView;
use super::staging::Staging;
use super::viewport::{Viewport, framing_bounds};
use crate::task::{Scenario, Task};

/// Every how many states of a rollout the framing looks at.
pub(crate) const FRAMING_STRIDE: usize = 10;
/// Gap between the two arms' scenes along +y, as a fraction of their larger extent in x.
const GAP: f32 = 0.35;
/// Elevation of the compare camera (radians): steeper than the studio's 0.45, so that the arm
/// set behind the other is seen above it rather than hidden by it.
const PITCH: f32 = 0.8;

/// Short names of the arms for the labels in the viewport, in [`ARMS`] order.
pub(crate) const ARM_LABELS: [&str; 2] = ["task2morph", "diffhand"];

// one arm: its staged design and the rollout it plays.
struct ArmStage {
    staging: Staging,
    playback: Playback,
}

/// The side-by-side scene of a comparison, its camera and its clock.
pub struct CompareScene {
    task: Option<(TaskKey, Task)>,
    arms: [Option<ArmStage>; 2],
    // per arm: the offset added to its scene.
    offsets: [[f32; 3]; 2],
    /// The assembled frame: both arms, the second offset.
    pub view: SceneView,
    /// Counts assemblies (the viewport rebuilds its frame when it changes).
    pub revision: u64,
    /// Per arm (in `ARMS` order), the bounds of its scene in the frame shown (offset included;
    /// `None` until its first best rollout).
    pub arm_bounds: [Option<([f32; 3], [f32; 3])>; 2],
    /// Per arm, the bounds of its scene over its whole rollout (offset included).
    pub rollout_bounds: [Option<([f32; 3], [f32; 3])>; 2],
    /// The viewport showing it (its own camera: the studio's stays as the designer left it).
    pub viewport: Viewport,
    player: Player,
}

// the task a comparison runs on: scenario, features and object file.
type TaskKey = (Scenario, Vec<f64>, Option<std::path::PathBuf>);

impl Default for CompareScene {
    fn default() -> Self {
        Self {
            task: None,
            arms: [None, None],
            offsets: [[0.0; 3]; 2],
            view: SceneView::default(),
            revision: 0,
            arm_bounds: [None, None],
            rollout_bounds: [None, None],
            viewport: Viewport::new(&SceneView::default()),
            player: Player::default(),
        }
    }
}

impl CompareScene {
    // new bests staged, the clock advanced by dt, both arms assembled.
    /// Brings the scene up to `compare`'s best rollouts and advances the clock by `dt` wall
    /// seconds; whether there is anything to show (a best rollout of either arm).
    pub fn update(&mut self, compare: &Compare, dt: f64) -> bool {
        let key: TaskKey = (
            compare.scenario,
            compare.features.clone(),
            compare.object.clone(),
        );
        if self.task.as_ref().is_none_or(|(k, _)| *k != key) {
            *self = Self {
                viewport: self.viewport.clone(),
                ..Self::default()
            };
            self.viewport.reset_view();
            self.task = compare_task(&key).map(|t| (key, t));
        }
        let Some((_, task)) = &self.task else {
            return false;
        };
        let mut restaged = false;
        for (arm, best) in self.arms.iter_mut().zip(&compare.best) {
            let Some(pb) = best else { continue };
            if arm
                .as_ref()
                .is_some_and(|a| (a.playback.episode, a.playback.morph) == (pb.episode, pb.morph))
            {
                continue;
            }
            if let Ok(staging) = super::video::stage(task, &pb.morph) {
                *arm = Some(ArmStage {
                    staging,
                    playback: pb.clone(),
                });
                restaged = true;
            }
        }
        if self.arms.iter().all(Option::is_none) {
            return false;
        }
        let scenario = compare.scenario;
        if restaged {
            self.frame(scenario);
        }
        let duration = (self.arms.iter().flatten())
            .map(|a| a.playback.duration())
            .fold(0.0, f64::max);
        self.player.advance(dt, duration);
        self.assemble(scenario);
        true
    }

    // the offsets and the home camera from both rollouts' bounds.
    fn frame(&mut self, scenario: Scenario) {
        let mut own: [Option<([f32; 3], [f32; 3])>; 2] = [None, None];
        for (arm, b) in self.arms.iter_mut().zip(&mut own) {
            let Some(arm) = arm else { continue };
            let pb = &arm.playback;
            let states = (0..pb.num_states()).step_by(FRAMING_STRIDE);
            for t in states.chain([pb.num_states().saturating_sub(1)]) {
                let time = t as f64 * pb.h;
                arm.staging.assemble(scenario, Some((pb, time)));
                *b = Some(union(*b, arm.staging.view.bounds));
            }
        }
        // the second arm behind the first, a gap between them.
        self.offsets = [[0.0; 3]; 2];
        if let [Some((lo0, hi0)), Some((lo1, hi1))] = own {
            let long = (hi0[0] - lo0[0]).max(hi1[0] - lo1[0]);
            self.offsets[1] = [0.0, hi0[1] - lo1[1] + GAP * long, 0.0];
        }
        let offsets = self.offsets;
        for ((out, b), offset) in self.rollout_bounds.iter_mut().zip(own).zip(offsets) {
            *out = b.map(|(lo, hi)| shifted(lo, hi, offset));
        }
        let all = (self.rollout_bounds.iter().flatten()).fold(None, |u, b| Some(union(u, *b)));
        if let Some((lo, hi)) = all
            && self.needs_framing(lo, hi)
        {
            let mut home = framing_bounds(lo, hi);
            home.pitch = PITCH;
            self.viewport.set_home(home);
        }
    }

    // whether lo..hi left the home camera's framing sphere or shrank well inside it.
    fn needs_framing(&self, lo: [f32; 3], hi: [f32; 3]) -> bool {
        let home = framing_bounds(lo, hi);
        let cam = self.viewport.camera();
        let current = self.revision > 0;
        let r = |c: &OrbitCamera| c.distance * (0.5 * c.fov_y).sin() / 1.15;
        let d = (0..3)
            .map(|k| (home.target[k] - cam.target[k]).powi(2))
            .sum::<f32>()
            .sqrt();
        !current || d + r(&home) > 1.05 * r(cam) || r(&home) < 0.7 * r(cam)
    }

    // both arms at the clock's time, the second offset, into one frame.
    fn assemble(&mut self, scenario: Scenario) {
        self.view = SceneView::default();
        for k in 0..2 {
            let Some(arm) = &mut self.arms[k] else {
                self.arm_bounds[k] = None;
                continue;
            };
            let pb = &arm.playback;
            let time = self.player.time.min(pb.duration());
            arm.staging.assemble(scenario, Some((pb, time)));
            let (lo, hi) = arm.staging.view.bounds;
            self.arm_bounds[k] = Some(shifted(lo, hi, self.offsets[k]));
            append(&mut self.view, &arm.staging.view, self.offsets[k], k == 0);
        }
        self.revision += 1;
    }

    /// Where to write each arm's label on screen (above its rollout's bounds, left), in
    /// `ARMS` order, for the viewport's rectangle `rect`.
    pub fn label_anchors(&self, rect: egui::Rect) -> [Option<egui::Pos2>; 2] {
        let proj = self.viewport.camera().projector(rect);
        self.rollout_bounds.map(|b| {
            let (lo, hi) = b?;
            let at = [lo[0], 0.5 * (lo[1] + hi[1]), hi[2]];
            proj.project(at).map(|p| p.pos)
        })
    }
}

/// The names of the arms as the viewport labels them, with their full names ([`ARMS`]).
pub(crate) fn arm_label(k: usize) -> String {
    let full = ARMS[k];
    let how = full.split_once(' ').map_or("", |(_, rest)| rest);
    format!("{}: best rollout {how}", ARM_LABELS[k])
}

// the task of a comparison, as its workers built it.
fn compare_task((scenario, features, object): &TaskKey) -> Option<Task> {
    let mut scene = scenario.scene().ok()?;
    if let Some(path) = object {
        scene = scene.with_object_mesh(path).ok()?;
    }
    Task::with_scene(*scenario, scene, features).ok()
}

// a box moved by `offset`.
fn shifted(lo: [f32; 3], hi: [f32; 3], offset: [f32; 3]) -> ([f32; 3], [f32; 3]) {
    (
        [0, 1, 2].map(|k| lo[k] + offset[k]),
        [0, 1, 2].map(|k| hi[k] + offset[k]),
    )
}

// appends `other` moved by `offset` to `view`; the first part's finger triangles count as the
// frame's finger (the viewport's statistics), and its ground grid is the only one drawn.
fn append(view: &mut SceneView, other: &SceneView, offset: [f32; 3], first: bool) {
    let mv = |p: &[f32; 3]| [0, 1, 2].map(|k| p[k] + offset[k]);
    let base = view.positions.len() as u32;
    let tri0 = view.triangles.len();
    view.positions.extend(other.positions.iter().map(mv));
    view.normals.extend_from_slice(&other.normals);
    view.colours.extend_from_slice(&other.colours);
    (view.triangles).extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    view.handles.extend(other.handles.iter().map(mv));
    let line = |l: &super::scene_view::Line3| super::scene_view::Line3 {
        ends: l.ends.map(|e| mv(&e)),
        ..*l
    };
    // one ground grid: the first part's (it reaches under both).
    if first {
        view.ground.extend(other.ground.iter().map(line));
    }
    view.lines.extend(other.lines.iter().map(line));
    view.dots
        .extend(other.dots.iter().map(|d| super::scene_view::Dot3 {
            at: mv(&d.at),
            ..*d
        }));
    view.targets.extend(other.targets.iter().map(mv));
    view.object_triangles
        .extend((other.object_triangles.iter()).map(|r| (r.start + tri0)..(r.end + tri0)));
    if first {
        view.finger_triangles = other.finger_triangles;
        view.finger_centroid = mv(&other.finger_centroid);
        view.finger_bounds = shifted(other.finger_bounds.0, other.finger_bounds.1, offset);
        view.bounds = shifted(other.bounds.0, other.bounds.1, offset);
    } else {
        let b = shifted(other.bounds.0, other.bounds.1, offset);
        view.bounds = union(Some(view.bounds), b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appending_moves_the_second_part_and_reindexes_its_triangles() {
        let a = SceneView {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            colours: vec![[1.0; 3]; 3],
            triangles: vec![[0, 1, 2]],
            finger_triangles: 1,
            bounds: ([0.0; 3], [1.0, 1.0, 0.0]),
            ..Default::default()
        };
        let mut view = SceneView::default();
        append(&mut view, &a, [0.0; 3], true);
        append(&mut view, &a, [0.0, 5.0, 0.0], false);
        assert_eq!(view.positions.len(), 6);
        assert_eq!(view.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(view.positions[4], [1.0, 5.0, 0.0]);
        assert_eq!(view.finger_triangles, 1);
        assert_eq!(view.bounds, ([0.0; 3], [1.0, 6.0, 0.0]));
    }

    #[test]
    fn the_labels_name_both_methods() {
        assert_eq!(
            arm_label(0),
            "task2morph: best rollout (from the prediction)"
        );
        assert_eq!(arm_label(1), "diffhand: best rollout (from P = 1)");
    }
}
