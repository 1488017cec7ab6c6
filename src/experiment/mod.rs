//! The paper's experiments on test tasks (never training tasks: a separate seed stream):
//! `curves` (Fig. 3: the four methods' loss per episode), `scatter` (Fig. 5: controls only from
//! the predicted P vs from P = 1), `mapping` (each predicted P along one feature), `ceiling` (the
//! best fixed P per validation task against P = 1; its search, [`FrozenSearch`], is also the
//! mapping's ground truth), their outputs (results, CSV, PNG and SVG figures, summary), shards
//! and merging; a frozen method's run from several control starts (`scatter --control-starts K`).

// Every `pub` item is re-exported below or marked `pub(crate)` (scripts/check_unused_pub.py).
#![deny(unreachable_pub)]

mod ceiling;
mod ceiling_outputs;
mod control_starts;
mod figures;
mod frozen_search;
mod mapping;
mod mapping_truth;
mod out_dir;
mod outputs;
mod results;
mod run;
mod stats;

pub use ceiling::{
    CEILING_FORMAT, CeilingResults, CeilingRow, CeilingSpec, ROWS_FILE, rows_path, run_ceiling,
};
pub use ceiling_outputs::{CeilingSummary, Comparison, StartSpread, write_ceiling};
pub use control_starts::ControlStartsRun;
pub use frozen_search::FrozenSearch;
pub use mapping::{MappingSweep, sweep_feature, write_mapping};
pub use mapping_truth::{
    LOSS_LEGEND, TRUTH_COLUMNS, TRUTH_NAME, TruthPoint, TruthSweep, check_truth_search,
    search_words, truth_point, truth_points, truth_points_in, truth_search, truth_values,
    write_truth_csv,
};
pub use out_dir::{DirLock, LOCK_FILE, describe, differing_identity};
pub use outputs::{
    MethodSummary, PairSummary, Summary, seed_role, summarize, summary_markdown, write_outputs,
};
pub use results::{ExperimentKind, ExperimentResults, MethodRun, RESULTS_FORMAT, TaskOutcome};
pub use run::{
    ExperimentSpec, check_control_starts, check_spec, merge, partial_path, results_header,
    results_path, run_experiment, run_experiment_until, run_task, scatter_of,
};
pub use stats::Interval;
