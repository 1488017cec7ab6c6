//! `refit --warm-start`: the ensemble fitted on a training log from a model's members instead of
//! fresh weights (docs/mapping.md, "Warm refits").

use std::path::{Path, PathBuf};

use task2morph::net::{FitOptions, MorphNet};
use task2morph::task::Scenario;
use task2morph::train::{AdmissionRule, read_training_log, refit_warm};

use crate::common::{bin, ok, scratch_dir, words};

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/models")
        .join(name)
}

// the mean squared difference in P of a model's predictions and the log's targets.
fn target_mse(net: &MorphNet, rows: &[task2morph::train::LoggedResult]) -> f64 {
    let sum: f64 = rows
        .iter()
        .map(|r| {
            let p = net.predict(&r.features).unwrap();
            p.iter()
                .zip(&r.morph)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                / 9.0
        })
        .sum();
    sum / rows.len() as f64
}

#[test]
fn a_warm_refit_starts_at_its_model_and_descends_on_the_targets() {
    let rows = read_training_log(&asset("turn_wheel.train.csv"), Scenario::TurnWheel).unwrap();
    let warm_file = asset("turn_wheel.regression.json");
    let warm = MorphNet::load(&warm_file, Some(Scenario::TurnWheel)).unwrap();
    let fit = |lr: f64, max_epochs: usize| FitOptions {
        lr,
        max_epochs,
        holdout: 0.0,
        ..FitOptions::default()
    };
    // a vanishing step leaves every member where the warm start has it.
    let (still, _, kept) = refit_warm(
        Scenario::TurnWheel,
        &rows,
        AdmissionRule::All,
        &warm_file,
        &fit(1e-12, 1),
        1,
    )
    .unwrap();
    assert_eq!(kept, rows.len());
    assert_eq!(still.num_members(), warm.num_members());
    for r in rows.iter().take(10) {
        let (a, b) = (
            still.predict(&r.features).unwrap(),
            warm.predict(&r.features).unwrap(),
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-8, "{a:?} vs {b:?}");
        }
    }
    // real steps on every target (nothing held out) fit them better than the warm start does.
    let (moved, fits, _) = refit_warm(
        Scenario::TurnWheel,
        &rows,
        AdmissionRule::All,
        &warm_file,
        &fit(3e-3, 30),
        1,
    )
    .unwrap();
    assert!(
        fits.iter().all(|f| f.held_out == 0 && f.epochs == 30),
        "{fits:?}"
    );
    let (before, after) = (target_mse(&warm, &rows), target_mse(&moved, &rows));
    assert!(after < 0.8 * before, "target MSE {before} -> {after}");
    let provenance = &moved.provenance;
    assert_eq!(provenance.update, "refit (warm)");
    let named = provenance.warm_start.as_deref().unwrap_or("");
    assert!(
        named.contains("turn_wheel.regression.json (fnv1a64:"),
        "{named}"
    );
}

#[test]
fn refit_warm_start_from_the_cli_and_its_refusals() {
    let dir = scratch_dir("refit_warm_cli");
    let out = dir.join("warm.json");
    let refit = |warm: &Path, extra: &str| {
        let mut c = bin();
        c.args(words("refit --scenario turn-wheel --from"))
            .arg(asset("turn_wheel.train.csv"))
            .arg("--warm-start")
            .arg(warm)
            .args(words(extra))
            .arg("--out")
            .arg(&out);
        c
    };
    ok(&mut refit(
        &asset("turn_wheel.regression.json"),
        "--holdout 0 --max-epochs 2 --force",
    ));
    let model = MorphNet::load(&out, Some(Scenario::TurnWheel)).unwrap();
    assert_eq!(model.provenance.update, "refit (warm)");
    assert!(
        model.provenance.command.contains("--warm-start"),
        "{}",
        model.provenance.command
    );
    // the ensemble's shape is the warm start's: --members and --hidden are refused beside it.
    let o = refit(&asset("turn_wheel.regression.json"), "--members 3 --force")
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--members") && e.contains("--warm-start"), "{e}");
    // another scenario's model is refused in one line naming it.
    let o = refit(&asset("flip_box.json"), "--force").output().unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("flip_box.json") || e.contains("flip-box"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
}
