//! Builds a [`RolloutRecord`] from a simulator [`Model`] and [`Rollout`].

use crate::morph::{FingerGeometry, Pose};
use crate::sim::Transform;
use crate::sim::world_link_poses;
use crate::sim::{Model, Rollout};

use super::{ContactSample, LinkVisual, ObjectBox, RecordError, RolloutRecord};

/// Length (scene units) of the arrow drawn for the largest contact force of a rollout.
pub const DEFAULT_MAX_ARROW: f64 = 5.0;

/// Converts a simulator transform to a [`Pose`].
pub(crate) fn pose_of(t: &Transform<f64>) -> Pose {
    let r = &t.rot;
    Pose::new(
        [t.pos.x, t.pos.y, t.pos.z],
        [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
    )
}

/// World poses of every link body frame at each state of `rollout` ([`Rollout::link_poses`]).
pub fn link_poses<const K: usize>(model: &Model, rollout: &Rollout<K>) -> Vec<Vec<Pose>> {
    rollout
        .link_poses(model)
        .iter()
        .map(|poses| poses.iter().map(pose_of).collect())
        .collect()
}

/// World poses of every link body frame at positions `q` ([`world_link_poses`]).
pub fn poses_at(model: &Model, q: &[f64]) -> Vec<Pose> {
    world_link_poses(model, [q])
        .first()
        .map(|poses| poses.iter().map(pose_of).collect())
        .unwrap_or_default()
}

/// Index of the fingertip variable: the one named `fingertip` or `tip`, else the first.
pub(crate) fn fingertip_variable(model: &Model) -> Option<usize> {
    model
        .variables
        .iter()
        .position(|v| v.name == "fingertip" || v.name == "tip")
        .or(if model.variables.is_empty() {
            None
        } else {
            Some(0)
        })
}

/// The active contacts of every step of `rollout` as drawn: point and force (world frame).
pub fn contact_samples<const K: usize>(rollout: &Rollout<K>) -> Vec<Vec<ContactSample>> {
    rollout
        .contacts
        .iter()
        .map(|step| {
            step.iter()
                .map(|c| ContactSample {
                    point: c.point,
                    force: c.force,
                })
                .collect()
        })
        .collect()
}

/// The fingertip's world position at every state of `rollout` (empty without a fingertip
/// variable: the one named `fingertip` or `tip`, else the first).
pub fn fingertip_trail<const K: usize>(model: &Model, rollout: &Rollout<K>) -> Vec<[f64; 3]> {
    match fingertip_variable(model) {
        Some(v) => rollout
            .states
            .iter()
            .filter_map(|s| s.variables.get(v).copied())
            .collect(),
        None => Vec::new(),
    }
}

/// Converts a rollout into a [`RolloutRecord`]: links that are the cuboid of a cuboid contact
/// become [`ObjectBox`]es, all other links are drawn by their cuboid (if any) and contact points;
/// contacts come from `rollout.contacts` (record with `RecordOptions { contacts: true }`), the
/// fingertip from the `fingertip` variable, and `targets` are passed through.
pub fn rollout_record_from_sim<const K: usize>(
    model: &Model,
    rollout: &Rollout<K>,
    targets: &[[f64; 3]],
) -> Result<RolloutRecord, RecordError> {
    if rollout.states.is_empty() {
        return Err(RecordError::Invalid("the rollout has no states".into()));
    }
    let poses = link_poses(model, rollout);
    let is_object: Vec<bool> = (0..model.links.len())
        .map(|i| {
            model.links[i].cuboid.is_some() && model.cuboid_contacts.iter().any(|c| c.box_link == i)
        })
        .collect();
    let mut links = Vec::new();
    let mut objects = Vec::new();
    let mut link_index = Vec::new();
    for (i, link) in model.links.iter().enumerate() {
        if is_object[i] {
            objects.push(ObjectBox {
                name: link.name.clone(),
                size: link.cuboid.unwrap_or([1.0; 3]),
                poses: poses.iter().map(|p| p[i]).collect(),
            });
        } else {
            link_index.push(i);
            // A convex object is drawn by its hull's triangles (body frame).
            let mesh = link.convex.as_ref().and_then(|h| {
                crate::morph::TriMesh::new(&link.name, h.triangle_points(), h.triangles().to_vec())
                    .ok()
            });
            links.push(LinkVisual {
                name: link.name.clone(),
                mesh,
                box_size: link.cuboid,
                points: model.params.contact_points[i]
                    .iter()
                    .map(|v| [v.x, v.y, v.z])
                    .collect(),
            });
        }
    }
    let link_poses = poses
        .iter()
        .map(|p| link_index.iter().map(|&i| p[i]).collect())
        .collect();
    let contacts = contact_samples(rollout);
    let fingertip = fingertip_trail(model, rollout);
    let force_scale = RolloutRecord::auto_force_scale(&contacts, DEFAULT_MAX_ARROW);
    let ground = model.ground.as_ref().map(|g| {
        (
            [g.origin.x, g.origin.y, g.origin.z],
            [g.normal.x, g.normal.y, g.normal.z],
        )
    });
    Ok(RolloutRecord {
        h: model.options.h,
        links,
        link_poses,
        objects,
        contacts,
        fingertip,
        targets: targets.to_vec(),
        force_scale,
        ground,
    })
}

/// Draws the first finger links with the deformed meshes of `geometry` (body frames), in order:
/// link `k` of the record gets body `k`'s mesh. Returns how many links received a mesh.
pub fn attach_finger_meshes(record: &mut RolloutRecord, geometry: &FingerGeometry) -> usize {
    let n = record.links.len().min(geometry.bodies.len());
    for (link, body) in record.links.iter_mut().zip(&geometry.bodies) {
        link.mesh = Some(body.mesh_in_body_frame());
    }
    n
}
