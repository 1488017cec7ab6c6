//! `task2morph gen-assets`: write the procedurally generated finger component library.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use crate::morph::ComponentLibrary;

/// Arguments of `gen-assets`.
#[derive(Debug, Args)]
pub struct GenAssetsArgs {
    /// Output directory (gets `meshes/`, `cages/` and `contacts/`).
    #[arg(long, default_value = "assets/finger")]
    pub out: PathBuf,
}

/// Generates the component library, validates it and writes it into `args.out`.
pub(crate) fn run(args: &GenAssetsArgs) -> anyhow::Result<()> {
    let lib = ComponentLibrary::generated().context("generating the component library")?;
    lib.write(&args.out)
        .with_context(|| format!("writing the component library to {}", args.out.display()))?;
    for c in lib.components() {
        println!(
            "{:<15} {:>5} vertices {:>5} triangles {:>3} contacts",
            c.name,
            c.mesh.num_vertices(),
            c.mesh.triangles.len(),
            c.contacts.len()
        );
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
