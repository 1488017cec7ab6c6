//! The `task2morph` command-line program.
fn main() -> anyhow::Result<()> {
    Ok(())
}
