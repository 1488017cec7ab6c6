//! Task2Morph's online training of the task-to-morphology network (docs/scenarios.md §9) and the
//! pieces the experiments share with it: seeded task streams ([`sampling`]), the FIFO experience
//! buffer ([`buffer`]), the training loop ([`online`]) (admission thresholds:
//! [`Scenario::admission`](crate::task::Scenario::admission)),
//! checkpoints ([`checkpoint`]) and the training log ([`log`]).

pub mod buffer;
pub mod checkpoint;
pub mod error;
pub mod log;
mod objective;
pub mod online;
pub mod options;
pub mod refit;
pub mod sampling;
pub mod scale;

pub use buffer::{Experience, ExperienceBuffer};
pub use checkpoint::{
    Checkpoint, checkpoint_path, checkpoint_settings, load_checkpoint, parse_checkpoint,
    save_checkpoint, save_run_checkpoint,
};
pub use error::TrainError;
pub use log::{TRAINING_FIGURE_SIZE, log_csv, log_paths, training_panels, write_training_log};
pub use objective::judging_starts;
pub use online::{TrainRow, Trainer, run_options, scenario_bounds};
pub use options::{
    AdmissionRule, ObjectiveOptions, ScaleOptions, StartProtection, TRAIN_MAX_ITER, TrainOptions,
    UpdateMode,
};
pub use refit::{LoggedResult, admitted, parse_training_log, read_training_log, refit};
pub use sampling::{TaskStream, control_start, derive_seed, nth_control_start, sample_task};
