//! The rollout data a [`crate::record::Recorder`] logs over sim time, independent of the simulator.

use crate::morph::{Pose, TriMesh};

/// How a finger link is drawn, in its body frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkVisual {
    /// Link name (becomes part of the entity path).
    pub name: String,
    /// A mesh in the body frame (e.g. [`crate::morph::BodyGeometry::mesh_in_body_frame`]).
    pub mesh: Option<TriMesh>,
    /// A box of these side lengths centred at the body origin, drawn when there is no mesh.
    pub box_size: Option<[f64; 3]>,
    /// Contact points in the body frame, drawn as small points.
    pub points: Vec<[f64; 3]>,
}

/// A box-shaped object (the flipped box, the plank) with its pose at every step.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectBox {
    /// Object name (becomes part of the entity path).
    pub name: String,
    /// Full side lengths, centred at the body origin.
    pub size: [f64; 3],
    /// Pose at every step `0..=T`.
    pub poses: Vec<Pose>,
}

/// One contact point with the force on the point's link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSample {
    /// World position of the contact point.
    pub point: [f64; 3],
    /// World force.
    pub force: [f64; 3],
}

/// A rollout to show over the `sim_time` timeline: step `t` is at time `t * h`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RolloutRecord {
    /// Time step in seconds.
    pub h: f64,
    /// How each finger link is drawn (index = link).
    pub links: Vec<LinkVisual>,
    /// Link poses per step: `link_poses[t][link]`, steps `0..=T`.
    pub link_poses: Vec<Vec<Pose>>,
    /// Objects with their poses per step.
    pub objects: Vec<ObjectBox>,
    /// Active contacts per step (may be empty or shorter than the steps).
    pub contacts: Vec<Vec<ContactSample>>,
    /// Fingertip position per step (may be empty).
    pub fingertip: Vec<[f64; 3]>,
    /// Task targets (world frame).
    pub targets: Vec<[f64; 3]>,
    /// Length of a drawn force arrow per unit force.
    pub force_scale: f64,
    /// The ground plane `(origin, normal)`, drawn as a square outline.
    pub ground: Option<([f64; 3], [f64; 3])>,
}

impl RolloutRecord {
    /// The number of recorded states (`T + 1`).
    pub fn num_states(&self) -> usize {
        self.link_poses.len()
    }

    /// Checks that per-step arrays agree with the number of states and links.
    pub fn validate(&self) -> Result<(), super::RecordError> {
        let n = self.num_states();
        let bad = |m: String| Err(super::RecordError::Invalid(m));
        if !(self.h.is_finite() && self.h > 0.0) {
            return bad(format!("time step h = {} must be positive", self.h));
        }
        if let Some(t) = self
            .link_poses
            .iter()
            .position(|p| p.len() != self.links.len())
        {
            return bad(format!(
                "step {t} has {} link poses for {} links",
                self.link_poses[t].len(),
                self.links.len()
            ));
        }
        for o in &self.objects {
            if o.poses.len() != n {
                return bad(format!(
                    "object {} has {} poses for {n} states",
                    o.name,
                    o.poses.len()
                ));
            }
        }
        if self.contacts.len() > n || self.fingertip.len() > n {
            return bad(format!(
                "{} contact steps / {} fingertip points for {n} states",
                self.contacts.len(),
                self.fingertip.len()
            ));
        }
        Ok(())
    }

    /// The rollout at every `k`-th state from the first, `k` the smallest stride that leaves at
    /// most `max_states` states (`0`: all of them), its time step `k` times as long: what a
    /// viewer needs to play it (a studio session's runs: docs/studio.md, "Recording a session").
    pub fn decimated(&self, max_states: usize) -> RolloutRecord {
        let n = self.num_states();
        if max_states == 0 || n <= max_states {
            return self.clone();
        }
        // states 0, k, 2k, ... <= n - 1: (n - 1) / k + 1 <= max_states of them.
        let k = (n - 1).div_ceil(max_states.saturating_sub(1).max(1));
        let every = |len: usize| (0..len).step_by(k);
        RolloutRecord {
            h: self.h * k as f64,
            links: self.links.clone(),
            link_poses: every(n).map(|t| self.link_poses[t].clone()).collect(),
            objects: (self.objects.iter())
                .map(|o| ObjectBox {
                    name: o.name.clone(),
                    size: o.size,
                    poses: every(o.poses.len()).map(|t| o.poses[t]).collect(),
                })
                .collect(),
            contacts: every(self.contacts.len())
                .map(|t| self.contacts[t].clone())
                .collect(),
            fingertip: every(self.fingertip.len())
                .map(|t| self.fingertip[t])
                .collect(),
            targets: self.targets.clone(),
            force_scale: self.force_scale,
            ground: self.ground,
        }
    }

    /// A force scale that draws the largest contact force `length` long (1 if there is none).
    pub fn auto_force_scale(contacts: &[Vec<ContactSample>], length: f64) -> f64 {
        let max = contacts
            .iter()
            .flatten()
            .map(|c| c.force.iter().map(|f| f * f).sum::<f64>().sqrt())
            .fold(0.0f64, f64::max);
        if max > 0.0 { length / max } else { 1.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_decimated_rollout_keeps_every_kth_state_at_most_the_states_asked_for() {
        let n = 601;
        let pose = |t: usize| Pose::new([t as f64, 0.0, 0.0], Pose::IDENTITY.rotation);
        let r = RolloutRecord {
            h: 0.005,
            links: vec![LinkVisual::default()],
            link_poses: (0..n).map(|t| vec![pose(t)]).collect(),
            objects: vec![ObjectBox {
                name: "box".into(),
                size: [1.0; 3],
                poses: (0..n).map(pose).collect(),
            }],
            fingertip: (0..n).map(|t| [t as f64, 0.0, 0.0]).collect(),
            ..RolloutRecord::default()
        };
        let d = r.decimated(100);
        assert!(d.validate().is_ok());
        // a stride of 6 would leave 101 states: 7 leaves states 0, 7, ..., 595.
        assert_eq!(d.num_states(), 86);
        assert!((d.h - 7.0 * 0.005).abs() < 1e-15);
        // state t of the decimated rollout is state 7t of the whole, at the same time t * h.
        assert_eq!(d.link_poses[6][0].translation[0], 42.0);
        assert_eq!(d.objects[0].poses[6].translation[0], 42.0);
        assert_eq!(d.fingertip[6][0], 42.0);
        assert_eq!(r.decimated(0), r);
        assert_eq!(r.decimated(n), r);
    }
}
