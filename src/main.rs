//! The `task2morph` command-line program.
use std::process::ExitCode;

use clap::Parser as _;

// run the command line; print the error chain (without a backtrace) on failure.
fn main() -> ExitCode {
    match task2morph::cli::run(task2morph::cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", task2morph::cli::error_chain(&e));
            ExitCode::FAILURE
        }
    }
}
