//! The design check (docs/scenarios.md §3.5): warnings about a design before anything is
//! simulated, from parry3d intersection tests on the deformed meshes at the rest pose (all joints
//! at q = 0, as the studio shows it; [`check_shapes_at`] takes any pose):
//!
//! - two finger links whose meshes intersect, except the two links joined at each joint: those
//!   meet at their shared interface by construction (their meshes overlap there), so they are
//!   never reported; every other pair is tested without tolerance;
//! - a finger link that intersects an object (it starts inside or through it): the link's
//!   triangles against the object's sharp box or convex hull, so a link wholly inside counts.
//!
//! Mesh against mesh tests the surfaces, so a link wholly inside another is not reported; the
//! finger's links are tubes along one axis, where that cannot happen without the surfaces
//! crossing first. At rest the finger is straight and every link's mesh lies inside its cage,
//! the cages end to end, so no design within the bounds makes two links intersect there: the
//! link test speaks when the finger is posed (joints bent until links fold into each other).

use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::math::Pose;
use parry3d_f64::query::intersection_test;

use super::error::TaskError;
use super::instance::Task;
use super::link_shapes::{LinkShapes, parry_pose};
use crate::morph::{FingerGeometry, NUM_PARAMS, finger_geometry};
use crate::sim::Model;
use crate::sim::world_link_poses;

/// Something about a design that is probably not what its designer meant.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DesignWarning {
    /// Two finger links not joined to each other intersect at rest.
    LinksIntersect {
        /// The first link (model index) and its name.
        a: (usize, String),
        /// The second link and its name.
        b: (usize, String),
    },
    /// A finger link intersects an object at rest.
    FingerInObject {
        /// The finger link and its name.
        link: (usize, String),
        /// The object link and its name.
        object: (usize, String),
    },
}

impl std::fmt::Display for DesignWarning {
    // one line naming the links.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::LinksIntersect { a, b } => write!(
                f,
                "finger links {} ({}) and {} ({}) intersect at rest",
                a.0, a.1, b.0, b.1
            ),
            Self::FingerInObject { link, object } => write!(
                f,
                "finger link {} ({}) starts inside object {:?}",
                link.0, link.1, object.1
            ),
        }
    }
}

/// The warnings about the design of `shapes` (built for `model` at that design) at rest
/// ([`check_shapes_at`] with q = 0).
pub fn check_shapes(model: &Model, shapes: &LinkShapes) -> Vec<DesignWarning> {
    check_shapes_at(model, shapes, &vec![0.0; model.ndof])
}

/// The warnings about the design of `shapes` (built for `model` at that design) with the joints
/// at `q`: finger links that intersect (the pair joined at each joint excepted) and finger links
/// inside an object, in link order.
pub fn check_shapes_at(model: &Model, shapes: &LinkShapes, q: &[f64]) -> Vec<DesignWarning> {
    let poses: Vec<Pose> = world_link_poses(model, [q])
        .first()
        .map(|poses| poses.iter().map(|t| parry_pose(&t.rot, &t.pos)).collect())
        .unwrap_or_default();
    let name = |i: usize| (i, model.links[i].name.clone());
    let joined =
        |a: usize, b: usize| model.links[b].parent == Some(a) || model.links[a].parent == Some(b);
    // boxes first: a finger link's mesh is only built when its world box overlaps the other's
    // and its oriented box touches the other's (or the object itself).
    let hit = |a: usize, b: usize| {
        let (Some(pa), Some(pb)) = (poses.get(a), poses.get(b)) else {
            return false;
        };
        let (Some(ba), Some(bb)) = (shapes.world_aabb(a, pa), shapes.world_aabb(b, pb)) else {
            return false;
        };
        if !ba.intersects(&bb) {
            return false;
        }
        // oriented boxes (an object as itself) before a finger link's mesh is built.
        if !shapes.bounds_intersect(a, pa, b, pb) {
            return false;
        }
        match (shapes.shape(a), shapes.shape(b)) {
            (Ok(Some(sa)), Ok(Some(sb))) => {
                intersection_test(pa, &**sa, pb, &**sb).is_ok_and(|r| r.intersecting)
            }
            _ => false,
        }
    };
    let finger = shapes.finger_links().min(model.links.len());
    let mut out = Vec::new();
    for a in 0..finger {
        for b in a + 1..finger {
            if !joined(a, b) && hit(a, b) {
                out.push(DesignWarning::LinksIntersect {
                    a: name(a),
                    b: name(b),
                });
            }
        }
    }
    for link in 0..finger {
        for object in finger..model.links.len() {
            if hit(link, object) {
                out.push(DesignWarning::FingerInObject {
                    link: name(link),
                    object: name(object),
                });
            }
        }
    }
    out
}

/// The warnings about the design whose deformed finger is `geometry` and whose model (the
/// task's model at that design) is `model` ([`check_shapes`] on shapes built now).
pub fn check_design(
    model: &Model,
    geometry: &FingerGeometry,
) -> Result<Vec<DesignWarning>, TaskError> {
    let shapes = LinkShapes::new(model, geometry)?;
    Ok(check_shapes(model, &shapes))
}

/// The warnings about design `p` on `task` (its model and deformed finger at `p`, then
/// [`check_design`]); what `design` and `eval` print.
pub fn check_task_design(
    task: &Task,
    p: &[f64; NUM_PARAMS],
) -> Result<Vec<DesignWarning>, TaskError> {
    let model = task.model.with_params(task.sim_params(p)?)?;
    let geometry = finger_geometry(p, task.lib, &task.bounds)?;
    check_design(&model, &geometry)
}
