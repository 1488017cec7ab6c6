//! The `task2morph` command-line program.
use std::process::ExitCode;

use clap::Parser as _;

// parse and run the command line; a usage error or a failure prints one line and exits with 1,
// a run stopped by Ctrl-C with 130.
fn main() -> ExitCode {
    restore_default_sigpipe();
    let cli = match task2morph::cli::Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version print to stdout and succeed.
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{}", task2morph::cli::usage_error_line(&e));
            return ExitCode::FAILURE;
        }
    };
    match task2morph::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // Stopped by Ctrl-C after writing the best so far: one line saying what was written.
        Err(e) if e.is::<task2morph::cli::Interrupted>() => {
            eprintln!("{e}");
            ExitCode::from(task2morph::cli::EXIT_INTERRUPTED)
        }
        Err(e) => {
            eprintln!("error: {}", task2morph::cli::error_chain(&e));
            ExitCode::FAILURE
        }
    }
}

// Rust's runtime ignores SIGPIPE, so writing to a closed pipe (`task2morph eval --json | head`)
// makes `println!` panic; the default action ends the program quietly, as for any Unix filter.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any other thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
