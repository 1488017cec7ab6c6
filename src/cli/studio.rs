//! `task2morph studio`: open the design studio (also what `task2morph` with no subcommand does).

/// Arguments of `task2morph studio` (none yet).
#[derive(Debug, Default, clap::Args)]
pub struct StudioArgs {}

// open the studio window and block until it closes.
/// Opens the studio window and blocks until it is closed.
pub fn run(_args: &StudioArgs) -> anyhow::Result<()> {
    crate::studio::run_native()?;
    Ok(())
}
