//! `task2morph export`: write a designed finger as OBJ meshes plus a URDF.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use super::inputs::parse_morph;
use crate::morph::{ComponentLibrary, DesignBounds, export::export_finger};

/// Arguments of `export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The 9 design parameters, comma separated: p0,...,p8.
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_negative_numbers = true
    )]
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

/// Exports the design `args.morph` into `args.out`.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let p = parse_morph(&args.morph)?;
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

#[cfg(test)]
mod tests {
    use clap::Parser as _;

    use crate::cli::{Cli, run};

    #[test]
    fn export_and_gen_assets_from_the_command_line() {
        let dir = std::env::temp_dir().join(format!("morph_cli_{}", std::process::id()));
        let out = dir.join("export");
        let cli = Cli::try_parse_from([
            "task2morph",
            "export",
            "--morph",
            "1,1.2,0.9,1,1,1,2,1,0.7",
            "--out",
            out.to_str().unwrap(),
        ])
        .unwrap();
        run(cli).unwrap();
        assert!(out.join("finger.urdf").is_file());
        assert!(out.join("meshes/body12_tip.obj").is_file());
        let bad =
            Cli::try_parse_from(["task2morph", "export", "--morph", "1,1", "--out", "x"]).unwrap();
        assert!(run(bad).unwrap_err().to_string().contains("9 values"));
        let oob = [
            "task2morph",
            "export",
            "--morph",
            "1,1,1,1,1,1,1,1,-1",
            "--out",
            "x",
        ];
        let e = run(Cli::try_parse_from(oob).unwrap()).unwrap_err();
        assert!(format!("{e:#}").contains("P8"), "{e:#}");
        let assets = dir.join("assets");
        let gen_cli = [
            "task2morph",
            "gen-assets",
            "--out",
            assets.to_str().unwrap(),
        ];
        run(Cli::try_parse_from(gen_cli).unwrap()).unwrap();
        assert!(assets.join("meshes/phalanx.obj").is_file());
        let with_assets = [
            "task2morph",
            "export",
            "--morph",
            "1,1,1,1,1,1,1,1,1",
            "--out",
            out.to_str().unwrap(),
            "--assets",
            assets.to_str().unwrap(),
        ];
        run(Cli::try_parse_from(with_assets).unwrap()).unwrap();
        std::fs::remove_dir_all(dir).unwrap();
    }
}
