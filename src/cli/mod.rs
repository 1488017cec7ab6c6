//! The `task2morph` command line: one subcommand per file.

use clap::{Parser, Subcommand};

pub mod bench;
pub mod export;
pub mod gen_assets;

/// Task-inspired robot morphology: simulator, finger morphology and co-design.
#[derive(Debug, Parser)]
#[command(name = "task2morph", version, about)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Commands,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Commands {
    /// Time the simulator benchmarks (Flip Box and reach episodes).
    Bench(bench::BenchArgs),
    /// Generate the finger component library (OBJ meshes, cages, contacts).
    GenAssets(gen_assets::GenAssetsArgs),
    /// Export a designed finger as OBJ meshes plus a URDF.
    Export(export::ExportArgs),
}

// dispatch a parsed command line.
/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Commands::Bench(args) => bench::run(&args),
        Commands::GenAssets(args) => gen_assets::run(&args),
        Commands::Export(args) => export::run(&args),
    }
}
