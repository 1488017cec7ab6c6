//! Rerun recordings of design runs.
//!
//! A [`Recorder`] streams a co-design run to a Rerun viewer (spawned or connected to) or saves it
//! as an `.rrd` file, as its [`Sink`] says. Per episode ([`EpisodeEntry`]) it logs the deformed
//! finger meshes and cages, the loss and each loss term, and the morphology parameters on the
//! `episode` timeline; for the best episode so far ([`RolloutRecord`]) it logs the rollout over
//! the `sim_time` timeline: link poses, object boxes, contact points with their force vectors,
//! the fingertip trail and the targets. Entity paths and timeline names are constants in
//! [`paths`]; the viewer layout is the one [`write_layout`] writes (`layouts/task2morph.rbl`). A
//! whole studio session is one [`SessionRecording`] on the `studio` timeline, its runs logged
//! through [`SessionRun`]s, with a layout of its own.

// Every `pub` item is re-exported below or marked `pub(crate)` (scripts/check_unused_pub.py).
#![deny(unreachable_pub)]

mod convert;
mod display_mesh;
mod episode;
mod error;
mod from_sim;
mod layout;
pub mod paths;
mod recorder;
mod rollout;
mod run_observer;
mod session;
mod session_clock;
mod sink;

pub use episode::EpisodeEntry;
pub use error::RecordError;
pub use from_sim::{
    DEFAULT_MAX_ARROW, attach_finger_meshes, contact_samples, fingertip_trail, link_poses,
    poses_at, rollout_record_from_sim,
};
pub use layout::write_layout;
pub use recorder::Recorder;
pub use rollout::{ContactSample, LinkVisual, ObjectBox, RolloutRecord};
pub use run_observer::RunRecorder;
pub use session::{SessionRecording, SessionRun, SweepShown, TaskShown};
pub use sink::Sink;

/// The Rerun application id of every task2morph recording (a layout applies to recordings of the
/// same application id).
pub(crate) const APP_ID: &str = "task2morph";
