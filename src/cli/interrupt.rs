//! Ctrl-C (SIGINT) and SIGTERM during a long command: the first signal asks the command to stop
//! at its next episode boundary and write what it has; a second one ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use anyhow::Context as _;

/// The exit code of a command stopped by a signal (128 + SIGINT, as a shell reports it).
pub const EXIT_INTERRUPTED: u8 = 130;

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Installs the handlers (once per process) and returns the flag the first signal raises. A
/// second signal, with the flag already raised, exits the process with [`EXIT_INTERRUPTED`].
pub(crate) fn install() -> anyhow::Result<Arc<AtomicBool>> {
    if let Some(f) = FLAG.get() {
        return Ok(f.clone());
    }
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // The order matters: the shutdown handler sees the flag before this signal raises it.
        signal_hook::flag::register_conditional_shutdown(
            sig,
            i32::from(EXIT_INTERRUPTED),
            flag.clone(),
        )
        .context("installing the Ctrl-C handler")?;
        signal_hook::flag::register(sig, flag.clone()).context("installing the Ctrl-C handler")?;
    }
    Ok(FLAG.get_or_init(|| flag).clone())
}

/// Whether a signal has asked the command to stop.
pub(crate) fn requested() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::Relaxed))
}

/// What a command returns when it stopped on a signal after writing its outputs; the program
/// prints it as its one line and exits with [`EXIT_INTERRUPTED`].
#[derive(Debug, thiserror::Error)]
#[error("interrupted: {what}")]
pub struct Interrupted {
    /// Where the command stopped and what it wrote, as one readable clause.
    pub what: String,
}

impl Interrupted {
    /// A co-design run stopped at an episode boundary after writing `written` (a readable list).
    pub fn best_so_far(written: &str) -> Self {
        Self {
            what: format!("stopped at an episode boundary and wrote the best so far to {written}"),
        }
    }
}
