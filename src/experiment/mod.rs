//! The paper's experiments on test tasks (never training tasks: a separate seed stream):
//! `curves` (Fig. 3: the four methods' loss per episode), `scatter` (Fig. 5: controls only from
//! the predicted P vs from P = 1), `mapping` (each predicted P along one feature), `ceiling` (the
//! best fixed P per validation task against P = 1; its search, [`frozen_search`], is also the
//! mapping's ground truth), their outputs (results, CSV, PNG and SVG
//! figures, summary), shards and merging; a frozen method's run from several control starts
//! ([`control_starts`]).

pub mod ceiling;
pub mod ceiling_outputs;
pub mod control_starts;
pub mod figures;
pub mod frozen_search;
pub mod mapping;
mod mapping_truth;
pub mod out_dir;
pub mod outputs;
pub mod results;
pub mod run;
pub mod stats;

pub use mapping::{MappingSweep, sweep_feature, write_mapping};
pub use out_dir::{DirLock, describe, differing_identity};
pub use outputs::{
    MethodSummary, PairSummary, Summary, seed_role, summarize, summary_markdown, write_outputs,
};
pub use results::{ExperimentKind, ExperimentResults, MethodRun, TaskOutcome};
pub use run::{
    ExperimentSpec, check_control_starts, check_spec, merge, partial_path, results_header,
    results_path, run_experiment, run_experiment_until, run_task, scatter_of,
};
pub use stats::{Interval, bootstrap_mean, wilson};
