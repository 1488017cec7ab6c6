//! The `task2morph` command line: one subcommand per file.

// Every `pub` item is re-exported below or marked `pub(crate)` (scripts/check_unused_pub.py).
#![deny(unreachable_pub)]

use clap::{Parser, Subcommand};

mod bench;
mod bench_instructions;
mod bench_report;
mod ceiling;
mod design;
mod eval;
mod experiment;
mod export;
mod gen_assets;
mod inputs;
mod interrupt;
mod mapping;
mod overwrite;
mod refit;
mod registry_help;
mod result_file;
// The test-only scenario's tests (`task::scenarios::probe`) render `task2morph scenarios`.
pub(crate) mod scenarios;
#[cfg(feature = "studio")]
mod studio;
mod train;

pub use bench::BenchArgs;
pub use ceiling::CeilingArgs;
pub use design::{DesignArgs, Prepared, prepare_design};
pub use eval::EvalArgs;
pub use experiment::{
    CurvesArgs, ExperimentArgs, MergeArgs, PaperArgs, RunArgs, ScatterArgs, ScheduleArgs, Which,
    experiment_spec,
};
pub use export::ExportArgs;
pub use gen_assets::GenAssetsArgs;
pub use inputs::{load_task_quiet, parse_morph};
pub use interrupt::{EXIT_INTERRUPTED, Interrupted};
pub use mapping::MappingArgs;
pub use overwrite::check_output_dir;
pub use refit::RefitArgs;
pub use registry_help::scenario_commands;
pub use result_file::{RecordedFiles, ResultFile, RunSpec, SceneSpec};
pub use scenarios::{ScenariosArgs, scenario_json};
#[cfg(feature = "studio")]
pub use studio::StudioArgs;
pub use train::TrainArgs;

/// Task-inspired robot morphology: simulator, finger morphology and co-design.
#[derive(Debug, Parser)]
#[command(name = "task2morph", version, about)]
pub struct Cli {
    /// The subcommand to run; none opens the studio.
    #[command(subcommand)]
    pub command: Option<Commands>,
}

/// The subcommands.
// Parsed once per process: the size of the largest argument struct costs nothing, and boxing it
// would only add noise to every `match` on the commands.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Commands {
    /// Time the simulator and the co-design: testbeds, every scenario's episode and design.
    Bench(bench::BenchArgs),
    /// Generate the finger component library (OBJ meshes, cages, contacts).
    GenAssets(gen_assets::GenAssetsArgs),
    /// Export a designed finger as OBJ meshes plus a URDF.
    Export(export::ExportArgs),
    /// One episode: the loss and its exact gradient for a task, controls and morphology.
    Eval(eval::EvalArgs),
    /// A co-design run (task2morph, task2morph-f, diffhand, diffhand-f or schedule-p1) written to a
    /// JSON file.
    Design(design::DesignArgs),
    /// List the scenarios, their task features and loss terms.
    Scenarios(scenarios::ScenariosArgs),
    /// The paper's experiments on test tasks (curves, scatter, paper, merge, mapping, ceiling).
    Experiment(experiment::ExperimentArgs),
    /// Train the Task2Morph task-to-morphology network online over seeded tasks.
    Train(train::TrainArgs),
    /// Fit a task-to-morphology ensemble offline on the results of training logs.
    Refit(refit::RefitArgs),
    /// Open the design studio (the default when no subcommand is given).
    #[cfg(feature = "studio")]
    Studio(studio::StudioArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Commands::GenAssets(args)) => gen_assets::run(&args),
        Some(Commands::Export(args)) => export::run(&args),
        Some(Commands::Eval(args)) => eval::run(&args),
        Some(Commands::Design(args)) => design::run(&args),
        Some(Commands::Scenarios(args)) => scenarios::run(&args),
        Some(Commands::Bench(args)) => bench::run(&args),
        #[cfg(feature = "studio")]
        Some(Commands::Studio(args)) => studio::run(&args),
        Some(Commands::Train(args)) => train::run(&args),
        Some(Commands::Refit(args)) => refit::run(&args),
        Some(Commands::Experiment(args)) => experiment::run(&args),
        #[cfg(feature = "studio")]
        None => studio::run(&studio::StudioArgs::default()),
        #[cfg(not(feature = "studio"))]
        None => anyhow::bail!(
            "this build has no studio (built without the `studio` feature); see `task2morph --help`"
        ),
    }
}

/// The message of `e` followed by its chain of causes, joined by `": "`. A cause whose text is
/// already part of the message so far is left out: the library's errors name their cause in
/// their own text (for the studio, which shows `to_string()`) and also expose it as `source()`.
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if msg.is_empty() {
            msg = text;
        } else if !msg.contains(&text) {
            msg.push_str(": ");
            msg.push_str(&text);
        }
    }
    msg
}

/// A command-line usage error as one line: clap's message (`error: invalid value 'x' for
/// '--task <TASK>': invalid float literal`) with its multi-line parts joined by spaces and the
/// usage and `--help` hints left out, followed by `(see --help)`.
pub fn usage_error_line(e: &clap::Error) -> String {
    let rendered = e.render().to_string();
    let mut parts: Vec<&str> = Vec::new();
    for line in rendered.lines().map(str::trim) {
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if !line.is_empty() {
            parts.push(line);
        }
    }
    let mut line = parts.join(" ");
    if !line.starts_with("error:") {
        line = format!("error: {line}");
    }
    format!("{line} (see --help)")
}

#[cfg(test)]
mod tests {
    use clap::Parser as _;

    use super::{Cli, error_chain, usage_error_line};

    #[test]
    fn usage_errors_are_one_line() {
        let e = Cli::try_parse_from(["task2morph", "eval", "--task", "1,2"]).unwrap_err();
        let line = usage_error_line(&e);
        assert!(!line.contains('\n'), "{line}");
        assert!(
            line.starts_with("error: ") && line.contains("--scenario"),
            "{line}"
        );
        let e = Cli::try_parse_from([
            "task2morph",
            "eval",
            "--scenario",
            "flip-box",
            "--task",
            "1,x",
        ])
        .unwrap_err();
        let line = usage_error_line(&e);
        assert!(
            !line.contains('\n') && line.contains("'x'") && line.contains("--task"),
            "{line}"
        );
    }

    #[test]
    fn error_chain_names_each_cause_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let task = crate::task::TaskError::Io {
            path: "/x/c.json".into(),
            source: io,
        };
        let e = anyhow::Error::new(task).context("initialising the controls");
        assert_eq!(
            error_chain(&e),
            "initialising the controls: I/O error on /x/c.json: no such file"
        );
        let plain = anyhow::anyhow!("outer").context("context");
        assert_eq!(error_chain(&plain), "context: outer");
    }
}
