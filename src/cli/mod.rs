//! The `task2morph` command line: one subcommand per file.

use clap::{Parser, Subcommand};

pub mod export;
pub mod gen_assets;
pub mod studio;

/// Task-inspired robot morphology: simulator, finger morphology and co-design.
#[derive(Debug, Parser)]
#[command(name = "task2morph", version, about)]
pub struct Cli {
    /// The subcommand to run; none opens the studio.
    #[command(subcommand)]
    pub command: Option<Commands>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Commands {
    /// Generate the finger component library (OBJ meshes, cages, contacts).
    GenAssets(gen_assets::GenAssetsArgs),
    /// Export a designed finger as OBJ meshes plus a URDF.
    Export(export::ExportArgs),
    /// Open the design studio (the default when no subcommand is given).
    Studio(studio::StudioArgs),
}

// dispatch a parsed command line.
/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Commands::GenAssets(args)) => gen_assets::run(&args),
        Some(Commands::Export(args)) => export::run(&args),
        Some(Commands::Studio(args)) => studio::run(&args),
        None => studio::run(&studio::StudioArgs::default()),
    }
}
