//! Direct manipulation of the task in the viewport: which drawn things carry task features (the
//! box or convex object, the stake and plank, the reach targets, the box's face handles),
//! picking what is under the mouse, and turning a drag into new feature values.
//!
//! Picking casts the mouse ray with parry3d against the shapes drawn ([`PickScene`]: the finger's
//! deformed link meshes as triangle meshes, each object's cuboid or convex hull, the reach
//! targets as small balls), posed like the frame shown; the face handles, rings drawn over the
//! meshes, are picked by their screen distance. What the ray hits first among the objects and
//! the finger links wins, so a link in front of the box is what a click there selects. The shapes
//! are the headless core's [`LinkShapes`] (also what the design check tests), made once per
//! design change, a finger link's triangle mesh only when a ray first enters its bounding box;
//! parry3d is a dependency of the core already (convex contact), so the studio adds no build
//! time for it.

use egui::Pos2;
use parry3d_f64::math::{Pose as PPose, Vector as PVec};
use parry3d_f64::query::{Ray as PRay, RayCast};
use parry3d_f64::shape::Ball;

use super::camera::Projector;
use super::geometry::{Ray, dot, normalize, sub};
use super::scene_view::SceneView;
use crate::morph::Pose;
use crate::task::{LinkShapes, parry_pose};
use crate::task::{Scenario, StudioHandle};

/// Screen radius (points) within which a point handle is picked.
pub(crate) const POINT_PICK_RADIUS: f32 = 10.0;
/// Radius (scene units, cm) of the ball a reach target is picked by.
pub(crate) const TARGET_PICK_RADIUS: f64 = 0.8;

/// What dragging a handle changes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HandleAction {
    /// Moves something in the horizontal plane: the features of its world x and y.
    Move {
        /// Feature of world x.
        x: usize,
        /// Feature of world y.
        y: usize,
    },
    /// Moves a box face along its outward normal: `feature += gain * displacement`.
    Resize {
        /// The feature changed.
        feature: usize,
        /// Feature change per unit face displacement.
        gain: f64,
    },
}

/// Where a handle is: a drawn object (picked by a ray), a reach target (a ray against a small
/// ball) or a point (picked on screen).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HandleShape {
    /// A drawn object of the scene ([`SceneView::boxes`] index).
    Box(usize),
    /// A reach target ([`SceneView::targets`] index).
    Target(usize),
    /// A point in the world, with the outward normal of the face it sits on (zero for none).
    Point {
        /// Position.
        at: [f32; 3],
        /// Outward face normal (unit), or zero.
        normal: [f32; 3],
    },
}

/// A draggable thing of the task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskHandle {
    /// Where it is.
    pub shape: HandleShape,
    /// What dragging it does.
    pub action: HandleAction,
}

// the handles of a scenario's task in the scene as assembled, from the scenario's handle table.
/// The task handles of `scenario` in `view`, from its table ([`Scenario::studio_handles`]) with
/// the feature names resolved: Flip Box's box (move: hinge x, y) and its face handles (+x: size
/// along x, ±y: size along y, top: height); Rotate Plank's stake and plank (move the stake);
/// Finger Reach's four targets (move in the horizontal plane).
pub(crate) fn task_handles(scenario: Scenario, view: &SceneView) -> Vec<TaskHandle> {
    let index = |name: &str| scenario.feature_index(name);
    let mut out = Vec::new();
    for def in scenario.studio_handles() {
        match *def {
            StudioHandle::MoveBoxes { movable_only, x, y } => {
                let (Some(x), Some(y)) = (index(x), index(y)) else {
                    continue;
                };
                for (i, _) in view
                    .boxes
                    .iter()
                    .enumerate()
                    .filter(|(_, b)| !(movable_only && b.fixed))
                {
                    out.push(TaskHandle {
                        shape: HandleShape::Box(i),
                        action: HandleAction::Move { x, y },
                    });
                }
            }
            StudioHandle::BoxFace {
                axis,
                sign,
                feature,
                gain,
            } => {
                let Some(feature) = index(feature) else {
                    continue;
                };
                for b in view.boxes.iter().filter(|b| !b.fixed) {
                    let normal = [0, 1, 2].map(|r| sign as f32 * b.rotation[r][axis]);
                    let at = [0, 1, 2].map(|r| b.centre[r] + b.half[axis] * normal[r]);
                    out.push(TaskHandle {
                        shape: HandleShape::Point { at, normal },
                        action: HandleAction::Resize { feature, gain },
                    });
                }
            }
            StudioHandle::MoveTargets => {
                for (k, [x, y, _]) in (0..view.targets.len()).zip(scenario.target_indices()) {
                    out.push(TaskHandle {
                        shape: HandleShape::Target(k),
                        action: HandleAction::Move { x, y },
                    });
                }
            }
        }
    }
    out
}

/// The parry3d shapes picking casts against: the links' shapes (per design change) posed like
/// the frame shown.
#[derive(Clone, Debug, Default)]
pub struct PickScene {
    /// The links' shapes in their body frames (`None` until staged, or when they failed).
    pub shapes: Option<LinkShapes>,
    poses: Vec<PPose>,
}

impl PickScene {
    /// Poses the shapes like a frame: one pose per model link.
    pub fn set_poses(&mut self, poses: &[Pose]) {
        self.poses.clear();
        self.poses.extend(poses.iter().map(|p| {
            let r = nalgebra::Matrix3::from_fn(|i, j| p.rotation[i][j]);
            parry_pose(&r, &nalgebra::Vector3::from(p.translation))
        }));
    }

    // the nearest link the ray enters, among those `only` accepts.
    /// The nearest link `ray` enters and the distance, among the links `only` accepts.
    pub fn cast(&self, ray: &Ray, only: impl Fn(usize) -> bool) -> Option<(usize, f32)> {
        let shapes = self.shapes.as_ref()?;
        let (o, d) = (ray.origin.map(f64::from), ray.dir.map(f64::from));
        (shapes.cast_ray(&self.poses, o, d, only)).map(|(link, t)| (link, t as f32))
    }

    /// Whether `link` is a finger link (the first links).
    pub fn is_finger(&self, link: usize) -> bool {
        self.shapes
            .as_ref()
            .is_some_and(|s| link < s.finger_links())
    }
}

/// What is under the mouse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Picked {
    /// A task handle (index into the handles) and the world point grabbed.
    Handle(usize, [f32; 3]),
    /// A finger link (model link index).
    Link(usize),
}

// the ray's distance to a target ball, if it hits it.
fn cast_target(ray: &Ray, at: [f32; 3]) -> Option<f32> {
    let r = PRay::new(
        PVec::new(
            ray.origin[0].into(),
            ray.origin[1].into(),
            ray.origin[2].into(),
        ),
        PVec::new(ray.dir[0].into(), ray.dir[1].into(), ray.dir[2].into()),
    );
    let pose = PPose::from_translation(PVec::new(at[0].into(), at[1].into(), at[2].into()));
    Ball::new(TARGET_PICK_RADIUS)
        .cast_ray(&pose, &r, f64::MAX, true)
        .map(|t| t as f32)
}

// pick: face handles on screen, then targets, then the nearest object or finger link hit.
/// What is under screen position `pos`: a face handle within [`POINT_PICK_RADIUS`] points
/// (nearest first; drawn over the meshes), else the nearest reach target ball the ray hits (drawn
/// over the meshes too), else the nearest of the objects carrying a handle and the finger links
/// the ray enters (parry3d ray casts on `scene`).
pub(crate) fn pick(
    handles: &[TaskHandle],
    view: &SceneView,
    scene: &PickScene,
    proj: &Projector,
    pos: Pos2,
) -> Option<Picked> {
    let mut best_point: Option<(usize, f32, [f32; 3])> = None;
    for (i, h) in handles.iter().enumerate() {
        if let HandleShape::Point { at, .. } = h.shape
            && let Some(q) = proj.project(at)
        {
            let d = (q.pos - pos).length();
            if d <= POINT_PICK_RADIUS && best_point.is_none_or(|b| d < b.1) {
                best_point = Some((i, d, at));
            }
        }
    }
    if let Some((i, _, at)) = best_point {
        return Some(Picked::Handle(i, at));
    }
    let ray = proj.ray(pos);
    let mut best_target: Option<(usize, f32)> = None;
    for (i, h) in handles.iter().enumerate() {
        if let HandleShape::Target(k) = h.shape
            && let Some(&at) = view.targets.get(k)
            && let Some(t) = cast_target(&ray, at)
            && best_target.is_none_or(|(_, bt)| t < bt)
        {
            best_target = Some((i, t));
        }
    }
    if let Some((i, _)) = best_target {
        let HandleShape::Target(k) = handles[i].shape else {
            return None;
        };
        return Some(Picked::Handle(i, view.targets[k]));
    }
    // the objects' handles by link, and every finger link.
    let handle_of_link = |link: usize| {
        handles.iter().position(|h| {
            matches!(h.shape, HandleShape::Box(k) if view.boxes.get(k).is_some_and(|b| b.link == link))
        })
    };
    let (link, t) = scene.cast(&ray, |l| scene.is_finger(l) || handle_of_link(l).is_some())?;
    if scene.is_finger(link) {
        return Some(Picked::Link(link));
    }
    handle_of_link(link).map(|i| Picked::Handle(i, ray.at(t)))
}

/// A drag in progress: the handle, the plane the mouse moves on and the task when it started.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TaskDrag {
    /// The handle dragged.
    pub handle: TaskHandle,
    /// The grabbed point (world).
    pub grab: [f32; 3],
    /// Normal of the drag plane through `grab`.
    pub plane_normal: [f32; 3],
    /// The features when the drag started.
    pub start: Vec<f64>,
}

impl TaskDrag {
    // the drag plane: horizontal, except for faces that move vertically (a plane facing the eye).
    /// Starts dragging `handle` grabbed at `grab`, seen along `view_dir`, from `features`.
    pub fn new(handle: TaskHandle, grab: [f32; 3], view_dir: [f32; 3], features: &[f64]) -> Self {
        let up = [0.0, 0.0, 1.0];
        let plane_normal = match (handle.action, handle.shape) {
            (HandleAction::Resize { .. }, HandleShape::Point { normal, .. })
                if normal[2].abs() > 0.7 =>
            {
                // a vertical plane containing the face normal, turned towards the eye.
                let h = normalize([view_dir[0], view_dir[1], 0.0]);
                if dot(h, h) > 0.5 { h } else { [1.0, 0.0, 0.0] }
            }
            _ => up,
        };
        Self {
            handle,
            grab,
            plane_normal,
            start: features.to_vec(),
        }
    }

    // new features for the mouse ray: the plane displacement mapped by the handle's action.
    /// The features for the mouse at `ray` (unclamped; `None` when the ray misses the plane).
    pub fn features(&self, ray: &Ray) -> Option<Vec<f64>> {
        let p = ray.hit_plane(self.grab, self.plane_normal)?;
        let d = sub(p, self.grab);
        let mut f = self.start.clone();
        match self.handle.action {
            HandleAction::Move { x, y } => {
                *f.get_mut(x)? += f64::from(d[0]);
                *f.get_mut(y)? += f64::from(d[1]);
            }
            HandleAction::Resize { feature, gain } => {
                let HandleShape::Point { normal, .. } = self.handle.shape else {
                    return None;
                };
                *f.get_mut(feature)? += gain * f64::from(dot(d, normal));
            }
        }
        Some(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dragging_maps_plane_motion_to_features() {
        let grab = [2.0, 1.0, -5.0];
        let ray_to = |p: [f32; 3]| {
            let origin = [p[0] - 10.0, p[1] - 10.0, p[2] + 20.0];
            Ray {
                origin,
                dir: normalize(sub(p, origin)),
            }
        };
        let mv = TaskDrag::new(
            TaskHandle {
                shape: HandleShape::Box(0),
                action: HandleAction::Move { x: 0, y: 1 },
            },
            grab,
            [1.0, 1.0, -2.0],
            &[15.0, 0.0, 5.0],
        );
        let f = mv.features(&ray_to([5.0, -1.0, -5.0])).unwrap();
        assert!(
            (f[0] - 18.0).abs() < 1e-4 && (f[1] + 2.0).abs() < 1e-4,
            "{f:?}"
        );
        assert_eq!(f[2], 5.0);
        // the top face moves vertically on a plane facing the eye: height += dz.
        let top = TaskDrag::new(
            TaskHandle {
                shape: HandleShape::Point {
                    at: grab,
                    normal: [0.0, 0.0, 1.0],
                },
                action: HandleAction::Resize {
                    feature: 2,
                    gain: 1.0,
                },
            },
            grab,
            [1.0, 1.0, -2.0],
            &[15.0, 0.0, 5.0],
        );
        let f = top.features(&ray_to([2.0, 1.0, -3.5])).unwrap();
        assert!((f[2] - 6.5).abs() < 1e-4, "{f:?}");
        assert_eq!(&f[..2], &[15.0, 0.0]);
    }
}
