//! Writes the task2morph viewer layout (blueprint) to `layouts/task2morph.rbl` or the given path.
//!
//! `cargo run --example write_layout -- layouts/task2morph.rbl`

// Write the default blueprint to the path given on the command line.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "layouts/task2morph.rbl".to_string());
    task2morph::record::write_layout(std::path::Path::new(&path))?;
    println!("wrote {path}");
    Ok(())
}
