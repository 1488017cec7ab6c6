//! `task2morph studio`: open the design studio (also what `task2morph` with no subcommand does),
//! optionally on a given scenario, task and object (`--scenario`, `--task`, `--object`) or on a
//! result file reopened (`--from`): what a demo or a screenshot script starts from; `--record`
//! records the whole session into one `.rrd` (closing the window or Ctrl-C closes it validly).

use std::path::PathBuf;

use crate::studio::StudioStart;
use crate::studio::result_file::SavedResult;
use crate::task::Scenario;

/// Arguments of `task2morph studio`.
#[derive(Debug, Default, clap::Args)]
pub struct StudioArgs {
    /// Open on this scenario (default: the one the studio was left on).
    #[arg(long, help = super::registry_help::scenario("default: the one the studio was left on"))]
    pub scenario: Option<String>,
    /// Open on these task features, comma separated (needs --scenario).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = super::inputs::number, requires = "scenario")]
    pub task: Option<Vec<f64>>,
    /// A convex OBJ mesh in place of the scenario's movable object, as `design --object` (what
    /// the studio's "Load object..." does).
    #[arg(long, value_name = "FILE.obj")]
    pub object: Option<PathBuf>,
    /// Reopen this result file (of "Save result JSON" or `design --out`): its scenario, task,
    /// object and best design, its loss curve in Plots and its best rollout playing.
    #[arg(long, value_name = "RESULT", conflicts_with_all = ["scenario", "task", "object"])]
    pub from: Option<PathBuf>,
    /// Run the demo tour (for live demos, unattended): every scenario in turn, the task walking
    /// its range, a fine-tune, its best rollout, a comparison; any input hands control to you,
    /// and the tour resumes after a minute without input.
    #[arg(long)]
    pub demo: bool,
    /// Record the whole session into this .rrd (what "Record session" does): every task change
    /// with its predicted cage, mesh and spread, every fine-tune and compare, the Mapping view's
    /// sweeps and ground truth, with the layout; closing the window or Ctrl-C closes it.
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<PathBuf>,
    /// Replace an existing --record file.
    #[arg(long, requires = "record")]
    pub force: bool,
}

/// Checks the start options (an unknown scenario, features out of range, a bad OBJ, a missing
/// or bad result file: one line, before a window opens) and the studio start they describe.
pub(crate) fn start_of(args: &StudioArgs) -> anyhow::Result<StudioStart> {
    let scenario = args
        .scenario
        .as_deref()
        .map(Scenario::from_name)
        .transpose()?;
    if let (Some(s), Some(f)) = (scenario, &args.task) {
        s.check_features(f)?;
    }
    if let Some(path) = &args.object {
        let s = scenario.unwrap_or(Scenario::FlipBox);
        s.scene()?.with_object_mesh(path)?;
    }
    if let Some(path) = &args.from {
        SavedResult::read(path)?.checked_task(path)?;
    }
    if let Some(path) = &args.record {
        super::overwrite::check_outputs(&[("--record", path)], args.force)?;
    }
    Ok(StudioStart {
        scenario,
        features: args.task.clone(),
        object: args.object.clone(),
        from: args.from.clone(),
        demo: args.demo,
        record: args.record.clone(),
        force: args.force,
        stop: None,
    })
}

/// Opens the studio window and blocks until it is closed.
/// Ctrl-C (or SIGTERM) closes the window as its close button does (a session recorded is
/// closed validly) and ends with the interrupted exit code; a second one ends at once.
pub(crate) fn run(args: &StudioArgs) -> anyhow::Result<()> {
    let mut start = start_of(args)?;
    check_display()?;
    start.stop = Some(super::interrupt::install()?);
    crate::studio::run_native(start)?;
    if super::interrupt::requested() {
        let what = match &args.record {
            Some(path) => format!(
                "closed the studio and wrote the session to {}",
                path.display()
            ),
            None => "closed the studio".to_string(),
        };
        return Err(super::interrupt::Interrupted { what }.into());
    }
    Ok(())
}

// Refuses, in the program's words rather than the windowing library's, to open a window where
// there is no display (X11 or Wayland), and names what works without one.
fn check_display() -> anyhow::Result<()> {
    #[cfg(all(unix, not(target_os = "macos")))]
    {
        let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
        anyhow::ensure!(
            set("DISPLAY") || set("WAYLAND_DISPLAY"),
            "cannot open the studio window: the studio needs a display (neither DISPLAY nor \
             WAYLAND_DISPLAY is set); the headless commands need none: scenarios, eval, design, \
             train, refit, experiment, export (task2morph --help)"
        );
    }
    Ok(())
}
