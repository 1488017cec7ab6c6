//! Run reports a person would rather look at than read: the per-episode table of a co-design
//! run as CSV, and its loss curve (total, best so far, weighted terms) and morphology trajectory as
//! a PNG and an SVG beside it; the chart panels of training logs and experiments
//! (docs/figures.md: sizes, fonts, ticks, legends).
//!
//! ```no_run
//! use task2morph::report::{EpisodeLog, Formats, write_loss_plot};
//! use task2morph::task::{CodesignOptions, Method, Scenario, Task, codesign};
//! let task = Task::new(Scenario::FlipBox, &Scenario::FlipBox.default_task()).unwrap();
//! let mut log = EpisodeLog::new(task.scenario);
//! codesign(&task, &CodesignOptions::new(Method::DiffHand), &mut log).unwrap();
//! log.write_csv("run.episodes.csv".as_ref()).unwrap();
//! write_loss_plot("run.loss.png".as_ref(), Formats::default(), "flip-box diffhand", &log).unwrap();
//! ```

mod axis;
mod chart;
mod episode_log;
mod error;
mod figure;
mod layout;
mod loss_plot;

pub use chart::{Panel, Series, SeriesStyle, write_panels, write_panels_shared};
pub use episode_log::{EpisodeLog, EpisodeRow};
pub use error::ReportError;
pub use figure::Formats;
pub use loss_plot::{
    PARAM_COLORS, PLOT_SIZE, render_loss_plot, render_loss_plot_svg, write_loss_plot,
};
