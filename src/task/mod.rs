//! Tasks: the scenario registry ([`Scenario`]: Finger Reach, Flip Box, Rotate Plank, Turn Wheel;
//! one file each under `task/scenarios/`), scene description files ([`Scene`]) and the model they
//! build, control parameterisation, episodes (loss and exact gradients), co-design runs
//! ([`codesign`]) and their observers ([`EpisodeObserver`]), the links' parry3d shapes
//! ([`LinkShapes`]) and the design check on them ([`check_design`]).
//!
//! ```no_run
//! use task2morph::task::{GradientMode, Scenario, Task};
//! let task = Task::new(Scenario::FlipBox, &[15.0, 0.0, 5.0, 5.0, 5.0]).unwrap();
//! let a = vec![0.0; task.control_dim()];
//! let ep = task.episode(&a, &[1.0; 9], GradientMode::Full).unwrap();
//! println!("loss {} dL/dP {:?}", ep.loss, ep.dl_dp);
//! ```

// Every `pub` item is re-exported below or marked `pub(crate)` (scripts/check_unused_pub.py).
#![deny(unreachable_pub)]

mod codesign;
mod codesign_phases;
mod controls;
mod design_check;
mod episode;
mod error;
mod instance;
mod link_shapes;
mod multistart;
mod object;
mod observer;
mod scenarios;
mod scene;
mod scene_model;
mod start_episodes;

pub use codesign::{
    CANCELLED, CodesignOptions, CodesignResult, Method, TASK2MORPH_CONTROL_PHASE,
    TASK2MORPH_MORPH_SCALE, TASK2MORPH_PROTECTED_ITERS, TASK2MORPH_TWO_STARTS, codesign,
    default_max_iter,
};
pub use controls::{ControlInit, parse_controls};
pub use design_check::{
    DesignWarning, check_design, check_shapes, check_shapes_at, check_task_design,
};
pub use episode::{Episode, GradientMode};
pub use error::TaskError;
pub use instance::Task;
pub use link_shapes::{LinkShapes, parry_pose};
pub use multistart::{
    StartOutcome, codesign_run, combine_cross_starts, combine_starts, controls_only_method,
};
pub use object::{ObjectMesh, ShapeSpec, prism_mesh};
pub use observer::{CONTINUE, CancelFlag, EpisodeObserver, EpisodeRecord, FanOut, NoObserver};
pub use scenarios::{
    Admission, BundledModel, Feature, LossEval, LossTerm, ObjectiveRefinement, Scenario,
    ScenarioDef, StudioHandle, TaskLossFn,
};
pub use scene::{
    ContactPair, ContactSpec, CuboidSpec, EndEffector, Expr, Expr3, FingerScene, GroundScene,
    IntegratorSpec, JointSpec, LinExpr, ObjectScene, PointSide, Scene, Surface, VariableScene,
};
pub use start_episodes::{StartEpisode, StartEpisodes};
