//! The `task2morph` command-line program.
use clap::Parser as _;

fn main() -> anyhow::Result<()> {
    task2morph::cli::run(task2morph::cli::Cli::parse())
}
