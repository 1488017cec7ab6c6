//! `task2morph export`: write a designed finger as OBJ meshes plus a URDF.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use crate::morph::{ComponentLibrary, DesignBounds, export::export_finger};

/// Arguments of `export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The 9 design parameters, comma separated: p0,...,p8.
    #[arg(long, value_delimiter = ',', num_args = 9, required = true)]
    pub morph: Vec<f64>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Component library directory (default: the embedded library).
    #[arg(long)]
    pub assets: Option<PathBuf>,
    /// Lower bound of every design parameter.
    #[arg(long, default_value_t = 0.5)]
    pub lower: f64,
    /// Upper bound of every design parameter.
    #[arg(long, default_value_t = 3.0)]
    pub upper: f64,
}

// load the library, export the design.
/// Exports the design `args.morph` into `args.out`.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let p: [f64; 9] = args
        .morph
        .as_slice()
        .try_into()
        .map_err(|_| anyhow::anyhow!("--morph needs 9 values, got {}", args.morph.len()))?;
    let owned;
    let lib = match &args.assets {
        Some(dir) => {
            owned = ComponentLibrary::load(dir)
                .with_context(|| format!("loading the component library from {}", dir.display()))?;
            &owned
        }
        None => ComponentLibrary::default_library()?,
    };
    let bounds = DesignBounds::uniform(args.lower, args.upper);
    let urdf = export_finger(&p, lib, &bounds, &args.out)
        .with_context(|| format!("exporting to {}", args.out.display()))?;
    println!("wrote {}", urdf.display());
    Ok(())
}
