//! The best rollout so far, ready to play back in the viewport: every link's pose at every step,
//! the active contacts with their forces, and the fingertip path; the player's clock; and what
//! the viewport shows of it (`PlaybackState`).

use crate::morph::Pose;
use crate::record::{ContactSample, RolloutRecord};
use crate::record::{DEFAULT_MAX_ARROW, contact_samples, fingertip_trail, link_poses};
use crate::task::{Task, TaskError};

/// A replayable rollout of one episode (controls a, morphology P).
#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    /// The episode it replays.
    pub episode: usize,
    /// Its loss.
    pub loss: f64,
    /// Its morphology P.
    pub morph: [f64; 9],
    /// Time step in seconds.
    pub h: f64,
    /// World pose of every model link at every state: `poses[t][link]`, `t = 0..=T`.
    pub poses: Vec<Vec<Pose>>,
    /// Active contacts at the end of every step.
    pub contacts: Vec<Vec<ContactSample>>,
    /// The fingertip at every state.
    pub tip: Vec<[f64; 3]>,
    /// Arrow length per unit force (the largest force is drawn [`DEFAULT_MAX_ARROW`] long).
    pub force_scale: f64,
}

impl Playback {
    // simulate (a, P) with contacts recorded and keep the poses the viewport needs.
    /// Replays controls `a` with morphology `p` on `task` (a forward simulation, no tape).
    pub fn simulate(
        task: &Task,
        a: &[f64],
        p: &[f64; 9],
        episode: usize,
        loss: f64,
    ) -> Result<Self, TaskError> {
        let rollout = task.rollout(a, p)?;
        let model = task.model.with_params(task.sim_params(p)?)?;
        let poses = link_poses(&model, &rollout);
        let contacts = contact_samples(&rollout);
        let tip = fingertip_trail(&model, &rollout);
        let force_scale = RolloutRecord::auto_force_scale(&contacts, DEFAULT_MAX_ARROW);
        Ok(Self {
            episode,
            loss,
            morph: *p,
            h: model.options.h,
            poses,
            contacts,
            tip,
            force_scale,
        })
    }

    /// The number of states (`T + 1`).
    pub fn num_states(&self) -> usize {
        self.poses.len()
    }

    /// The simulated duration in seconds.
    pub fn duration(&self) -> f64 {
        self.num_states().saturating_sub(1) as f64 * self.h
    }

    /// The state index shown at sim time `t` (clamped to the rollout).
    pub fn step_at(&self, t: f64) -> usize {
        let last = self.num_states().saturating_sub(1);
        if !(t.is_finite() && self.h > 0.0) {
            return 0;
        }
        ((t / self.h).round().max(0.0) as usize).min(last)
    }

    /// The contacts at state `step` (those at the end of the step that led to it).
    pub fn contacts_at(&self, step: usize) -> &[ContactSample] {
        step.checked_sub(1)
            .and_then(|s| self.contacts.get(s))
            .map_or(&[], Vec::as_slice)
    }
}

/// The playback clock: sim time, playing or paused, looping at the end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Player {
    /// Playing (else paused).
    pub playing: bool,
    /// Current sim time in seconds.
    pub time: f64,
    /// Sim seconds per wall second.
    pub speed: f64,
}

impl Default for Player {
    fn default() -> Self {
        Self {
            playing: true,
            time: 0.0,
            speed: 0.5,
        }
    }
}

impl Player {
    // advance the clock by dt wall seconds, looping over `duration`.
    /// Advances by `dt` wall seconds when playing, looping over `duration` sim seconds.
    pub fn advance(&mut self, dt: f64, duration: f64) {
        if !(self.playing && dt.is_finite() && dt > 0.0) || duration <= 0.0 {
            return;
        }
        self.time += dt * self.speed;
        if self.time > duration {
            self.time = 0.0;
        }
    }
}

/// The best rollout so far, whether the viewport shows it (else the rest pose), and the clock.
#[derive(Clone, Debug, Default)]
pub(crate) struct PlaybackState {
    /// The best rollout so far.
    pub best: Option<Playback>,
    /// Show it instead of the rest pose.
    pub show: bool,
    /// The playback clock.
    pub player: Player,
}

impl PlaybackState {
    /// Takes a new best rollout; the first one is shown, from the start.
    pub fn offer(&mut self, playback: Playback) {
        self.best = Some(playback);
        if !self.show {
            self.show = true;
            self.player = Player::default();
        }
    }

    /// The rollout and the sim time to show (`None`: the rest pose).
    pub fn frame(&self) -> Option<(&Playback, f64)> {
        self.best
            .as_ref()
            .filter(|_| self.show)
            .map(|pb| (pb, self.player.time))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::Scenario;

    #[test]
    fn a_flip_box_playback_has_poses_contacts_and_a_trail() {
        let s = Scenario::FlipBox;
        let task = Task::new(s, &s.default_task()).unwrap();
        let a = vec![0.3; task.control_dim()];
        let pb = Playback::simulate(&task, &a, &[1.0; 9], 0, 1.0).unwrap();
        assert_eq!(pb.num_states(), task.scene.horizon + 1);
        assert!(pb.poses.iter().all(|p| p.len() == task.model.links.len()));
        assert_eq!(pb.tip.len(), pb.num_states());
        assert!((pb.duration() - 150.0 * 0.005).abs() < 1e-12);
        assert_eq!(pb.step_at(pb.duration() + 1.0), pb.num_states() - 1);
        assert_eq!(pb.step_at(f64::NAN), 0);
        assert!(pb.contacts.iter().any(|c| !c.is_empty()), "no contacts");
        let mut player = Player::default();
        player.advance(1.0, pb.duration());
        assert!(player.time > 0.0 && player.time <= pb.duration());
        player.advance(100.0, pb.duration());
        assert_eq!(player.time, 0.0, "loops at the end");
    }
}
