//! `task2morph export`: write a designed finger as OBJ meshes plus a URDF.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use super::inputs::parse_morph;
use super::result_file::ResultFile;
use crate::morph::{ComponentLibrary, DesignBounds, export_finger};
use crate::task::Scenario;
use crate::train::scenario_bounds;

/// Arguments of `export`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("design").required(true).args(["morph", "from"])))]
pub struct ExportArgs {
    /// The 9 morphology parameters P, comma separated: p0,...,p8 (or --from a result file).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_parser = super::inputs::number
    )]
    pub morph: Vec<f64>,
    /// The scenario whose morphology bounds P must lie in (the help lists the registry's names:
    /// `registry_help`).
    #[arg(
        long,
        conflicts_with_all = ["lower", "upper"],
        help = super::registry_help::scenario(
            "the bounds P must lie in, `task2morph scenarios` lists each scenario's; default: [--lower, --upper]"
        )
    )]
    pub scenario: Option<String>,
    /// A result file of `design --out`: exports its best_morph within its scenario's bounds.
    #[arg(long, value_name = "RESULT", conflicts_with_all = ["morph", "scenario", "lower", "upper"])]
    pub from: Option<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite a previous export in --out.
    #[arg(long)]
    pub force: bool,
    /// Component library directory (default: the embedded library).
    #[arg(long)]
    pub assets: Option<PathBuf>,
    /// Lower bound of every morphology parameter (without --scenario).
    #[arg(long, default_value_t = 0.5)]
    pub lower: f64,
    /// Upper bound of every morphology parameter (without --scenario).
    #[arg(long, default_value_t = 3.0)]
    pub upper: f64,
}

/// Exports the design `args.morph` (or the best design of `args.from`) into `args.out`.
pub(crate) fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let (p, bounds) = match &args.from {
        Some(path) => {
            let r = ResultFile::read(path)?;
            let s = Scenario::from_name(&r.scenario)
                .with_context(|| format!("result file {}", path.display()))?;
            (r.best_morph, scenario_bounds(s)?)
        }
        None => {
            let p = parse_morph("--morph", &args.morph)?;
            let bounds = match &args.scenario {
                Some(name) => scenario_bounds(Scenario::from_name(name)?)?,
                None => DesignBounds::uniform(args.lower, args.upper),
            };
            (p, bounds)
        }
    };
    super::overwrite::check_output_dir("--out", &args.out, &["finger.urdf"], args.force)?;
    let owned;
    let lib = match &args.assets {
        Some(dir) => {
            owned = ComponentLibrary::load(dir)
                .with_context(|| format!("loading the component library from {}", dir.display()))?;
            &owned
        }
        None => ComponentLibrary::default_library()?,
    };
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
            // the first export above wrote into the same directory.
            "--force",
        ];
        // --assets must be read: shrink the tip mesh of the generated library by 10% about its
        // centre (still inside its cage); the exported tip then differs from the embedded
        // library's and equals the export of the library loaded from that folder.
        let tip_obj = assets.join("meshes/tip.obj");
        let tip = crate::morph::load_obj(&tip_obj).unwrap();
        let (lo, hi) = tip.bounds();
        let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let shrunk = crate::morph::TriMesh::new(
            "tip",
            tip.positions
                .iter()
                .map(|p| std::array::from_fn(|k| centre[k] + 0.9 * (p[k] - centre[k])))
                .collect(),
            tip.triangles.clone(),
        )
        .unwrap();
        crate::morph::write_obj(&tip_obj, &shrunk, "shrunk tip").unwrap();
        let embedded = dir.join("embedded");
        crate::morph::export_finger(
            &[1.0; 9],
            crate::morph::ComponentLibrary::default_library().unwrap(),
            &crate::morph::DesignBounds::default(),
            &embedded,
        )
        .unwrap();
        let embedded_tip = std::fs::read_to_string(embedded.join("meshes/body12_tip.obj")).unwrap();
        run(Cli::try_parse_from(with_assets).unwrap()).unwrap();
        let cli_tip = std::fs::read_to_string(out.join("meshes/body12_tip.obj")).unwrap();
        assert_ne!(cli_tip, embedded_tip, "--assets was ignored");
        let lib = crate::morph::ComponentLibrary::load(&assets).unwrap();
        let expected = dir.join("expected");
        crate::morph::export_finger(
            &[1.0; 9],
            &lib,
            &crate::morph::DesignBounds::default(),
            &expected,
        )
        .unwrap();
        let expected_tip = std::fs::read_to_string(expected.join("meshes/body12_tip.obj")).unwrap();
        assert_eq!(cli_tip, expected_tip);
        std::fs::remove_dir_all(dir).unwrap();
    }
}
