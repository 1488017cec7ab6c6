//! Run reports a person would rather look at than read: the per-episode table of a co-design
//! run as CSV, and its loss curve (total, best so far, weighted terms) and morphology trajectory as
//! a PNG beside it.
//!
//! ```no_run
//! use task2morph::report::{EpisodeLog, write_loss_plot};
//! use task2morph::task::{CodesignOptions, Method, Scenario, Task, codesign};
//! let task = Task::new(Scenario::FlipBox, &Scenario::FlipBox.default_task()).unwrap();
//! let mut log = EpisodeLog::new(task.scenario);
//! codesign(&task, &CodesignOptions::new(Method::DiffHand), &mut log).unwrap();
//! log.write_csv("run.episodes.csv".as_ref()).unwrap();
//! write_loss_plot("run.loss.png".as_ref(), "flip-box diffhand", &log).unwrap();
//! ```

mod chart;
mod episode_log;
mod error;
mod loss_plot;

pub use chart::{Panel, Series, SeriesStyle, render_panels, write_panels};
pub use episode_log::{EpisodeLog, EpisodeRow};
pub use error::ReportError;
pub use loss_plot::{PARAM_COLORS, PLOT_SIZE, render_loss_plot, write_loss_plot};
