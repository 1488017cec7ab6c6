//! Rerun recordings of design runs.
//!
//! A [`Recorder`] streams a co-design run to a Rerun viewer (spawned or connected to) or saves it
//! as an `.rrd` file, as its [`Sink`] says. Per episode ([`EpisodeEntry`]) it logs the deformed
//! finger meshes and
//! cages, the loss and each loss term, and the morphology parameters on the `episode` timeline;
//! for the best episode so far ([`RolloutRecord`]) it logs the rollout over the `sim_time`
//! timeline: link poses, object boxes, contact points with their force vectors, the fingertip
//! trail and the targets. Entity paths and timeline names are constants in [`paths`]; the viewer
//! layout is [`layout::default_blueprint`] (also written to `layouts/task2morph.rbl`). A whole
//! studio session is one [`SessionRecording`] on the `studio` timeline, its runs logged through
//! [`SessionRun`]s, laid out by [`layout::session_blueprint`].

pub mod convert;
pub mod display_mesh;
pub mod episode;
pub mod error;
pub mod from_sim;
pub mod layout;
pub mod paths;
pub mod recorder;
pub mod rollout;
pub mod run_observer;
pub mod session;
pub mod session_clock;
pub mod sink;

pub use episode::EpisodeEntry;
pub use error::RecordError;
pub use from_sim::rollout_record_from_sim;
pub use layout::{default_blueprint, write_layout};
pub use recorder::Recorder;
pub use rollout::{ContactSample, LinkVisual, ObjectBox, Pose, RolloutRecord};
pub use run_observer::RunRecorder;
pub use session::{SessionRecording, SessionRun, SweepShown, TaskShown};
pub use sink::Sink;

/// The Rerun application id of every task2morph recording (a layout applies to recordings of the
/// same application id).
pub const APP_ID: &str = "task2morph";
