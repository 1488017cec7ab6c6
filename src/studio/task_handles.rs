//! Direct manipulation of the task in the viewport: which drawn things carry task features (the
//! box, the stake and plank, the reach targets, the box's face handles), picking them with a ray
//! from the mouse, and turning a drag into new feature values.
//!
//! Picking is a hand-written ray/oriented-box slab test ([`super::geometry::ray_box`]) and a screen-distance test for point
//! handles. The card names parry3d for it, but the shapes here are a handful of boxes and points
//! and parry3d 0.31 (with glam/glamx and its own math stack) would add minutes to every clean
//! build of the dev and release profiles on the 2-core build machine for two 20-line tests.

use egui::Pos2;

use super::camera::Projector;
use super::geometry::{Ray, dot, normalize, ray_box, sub};
use super::scene_view::SceneView;
use crate::task::{Scenario, StudioHandle};

/// Screen radius (points) within which a point handle is picked.
pub const POINT_PICK_RADIUS: f32 = 10.0;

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

/// Where a handle is: a drawn box (picked by a ray) or a point (picked on screen).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HandleShape {
    /// A drawn box of the scene ([`SceneView::boxes`] index).
    Box(usize),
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
pub fn task_handles(scenario: Scenario, view: &SceneView) -> Vec<TaskHandle> {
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
                for (d, [x, y, _]) in view.targets.iter().zip(scenario.target_indices()) {
                    out.push(TaskHandle {
                        shape: HandleShape::Point {
                            at: *d,
                            normal: [0.0; 3],
                        },
                        action: HandleAction::Move { x, y },
                    });
                }
            }
        }
    }
    out
}

// pick: point handles within POINT_PICK_RADIUS first (nearest on screen), then the nearest box.
/// The handle under screen position `pos` and the world point grabbed: point handles within
/// [`POINT_PICK_RADIUS`] points win (nearest first), then the nearest box the ray enters.
pub fn pick(
    handles: &[TaskHandle],
    view: &SceneView,
    proj: &Projector,
    pos: Pos2,
) -> Option<(usize, [f32; 3])> {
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
        return Some((i, at));
    }
    let ray = proj.ray(pos);
    let mut best: Option<(usize, f32)> = None;
    for (i, h) in handles.iter().enumerate() {
        if let HandleShape::Box(k) = h.shape
            && let Some(b) = view.boxes.get(k)
            && let Some((t, _, _)) = ray_box(&ray, b.centre, &b.rotation, b.half)
            && best.is_none_or(|(_, bt)| t < bt)
        {
            best = Some((i, t));
        }
    }
    best.map(|(i, t)| (i, ray.at(t)))
}

/// A drag in progress: the handle, the plane the mouse moves on and the task when it started.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskDrag {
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
