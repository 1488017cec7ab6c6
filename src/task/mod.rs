//! Tasks: the scenario registry (Finger Reach, Flip Box, Rotate Plank, Turn Wheel; one file
//! each under [`scenarios`]), scene description files and the model they build
//! ([`scene_model`]), control parameterisation, episodes (loss and exact gradients), co-design
//! runs and their observers ([`observer`]), the links' parry3d shapes ([`link_shapes`]) and the
//! design check on them ([`design_check`]).
//!
//! ```no_run
//! use task2morph::task::{GradientMode, Scenario, Task};
//! let task = Task::new(Scenario::FlipBox, &[15.0, 0.0, 5.0, 5.0, 5.0]).unwrap();
//! let a = vec![0.0; task.control_dim()];
//! let ep = task.episode(&a, &[1.0; 9], GradientMode::Full).unwrap();
//! println!("loss {} dL/dP {:?}", ep.loss, ep.dl_dp);
//! ```

pub mod codesign;
mod codesign_phases;
pub mod controls;
pub mod design_check;
pub mod episode;
pub mod error;
pub mod instance;
pub mod link_shapes;
pub mod multistart;
pub mod object;
pub mod observer;
pub mod scenarios;
pub mod scene;
pub mod scene_model;
pub mod start_episodes;

pub use codesign::{
    CANCELLED, CodesignOptions, CodesignResult, Method, codesign, default_max_iter,
};
pub use controls::ControlInit;
pub use episode::{Episode, GradientMode};
pub use error::TaskError;
pub use instance::Task;
pub use multistart::{
    StartOutcome, codesign_run, combine_starts, controls_only_method, controls_only_options,
};
pub use observer::{CancelFlag, EpisodeObserver, EpisodeRecord, FanOut, NoObserver};
pub use scenarios::{
    Admission, BundledModel, Feature, LossEval, LossTerm, ObjectiveRefinement, Scenario,
    ScenarioDef, StudioHandle,
};
pub use scene::Scene;
pub use start_episodes::{StartEpisode, StartEpisodes};
