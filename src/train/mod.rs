//! Task2Morph's online training of the task-to-morphology network (docs/scenarios.md §9) and the
//! pieces the experiments share with it: seeded task streams ([`TaskStream`], [`sample_task`]),
//! the FIFO experience buffer ([`ExperienceBuffer`]), the training loop ([`Trainer`]) (admission
//! thresholds: [`Scenario::admission`](crate::task::Scenario::admission)), checkpoints
//! ([`Checkpoint`]) and the training log ([`write_training_log`]).

// Every `pub` item is re-exported below or marked `pub(crate)` (scripts/check_unused_pub.py).
#![deny(unreachable_pub)]

mod buffer;
mod checkpoint;
mod error;
mod log;
mod objective;
mod online;
mod options;
mod refit;
mod sampling;
mod scale;

pub use buffer::{Experience, ExperienceBuffer};
pub use checkpoint::{
    CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Checkpoint, checkpoint_path, checkpoint_settings,
    load_checkpoint, parse_checkpoint, save_checkpoint, save_run_checkpoint,
};
pub use error::TrainError;
pub use log::{log_paths, write_training_log};
pub use objective::judging_starts;
pub use online::{TrainRow, Trainer, run_options, scenario_bounds};
pub use options::{
    AdmissionRule, CROSS, ObjectiveOptions, ScaleOptions, StartProtection, TWO_STARTS,
    TrainOptions, UpdateMode, two_start_schedule,
};
pub use refit::{LoggedResult, admitted, parse_training_log, read_training_log, refit, refit_warm};
pub use sampling::{TaskStream, control_start, derive_seed, nth_control_start, sample_task};
