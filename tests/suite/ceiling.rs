//! `experiment ceiling` from outside, as a person types it: a tiny run (2 tasks, 3 iterations,
//! the P = 1 start alone) writes its CSV with the promised columns, never reports a best P above
//! P = 1 (the search starts there and keeps only improvements), refuses the test seed, refuses
//! to overwrite, and a `--resume` of the finished run changes nothing.

use crate::common::{bin, ok, scratch_dir, words};

const TINY: &str = "experiment ceiling --scenario rotate-plank --tasks 2 --seed 1 --max-iter 3 \
                    --starts 1 --steps 2 --control-starts 2 --quiet";

// the named column of every data row of a CSV text.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_tiny_ceiling_run_never_ends_above_p1_and_resumes_to_the_same_files() {
    let dir = scratch_dir("ceiling_tiny");
    let out = dir.to_str().unwrap();
    ok(bin().args(words(TINY)).args(["--out", out]));
    let csv = std::fs::read_to_string(dir.join("ceiling.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "task",
        "x",
        "y",
        "loss_p1",
        "best_loss",
        "best_p0",
        "best_p8",
        "p1_mean_of_starts",
        "best_mean_of_starts",
        "episodes_search",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "{col} missing: {header}"
        );
    }
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let (p1, best) = (column(&csv, "loss_p1"), column(&csv, "best_loss"));
    assert!(p1.iter().zip(&best).all(|(a, b)| b <= a), "{p1:?} {best:?}");
    assert!(column(&csv, "episodes_search").iter().all(|&e| e >= 3.0));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ceiling.json")).unwrap()).unwrap();
    assert_eq!(json["tasks"], 2);
    assert!(
        json["best_one_start"]["beats_p1"]["value"]
            .as_f64()
            .unwrap()
            >= 0.0
    );
    assert!(dir.join("ceiling.png").exists());
    // a second run into the same directory is refused; --resume changes nothing.
    let again = bin()
        .args(words(TINY))
        .args(["--out", out])
        .output()
        .unwrap();
    assert!(!again.status.success());
    let e = String::from_utf8_lossy(&again.stderr);
    assert!(e.contains("--force") && e.contains("--resume"), "{e}");
    let files = ["ceiling.csv", "ceiling.json", "ceiling.rows.json"];
    let before: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect();
    ok(bin().args(words(TINY)).args(["--out", out, "--resume"]));
    for (f, b) in files.iter().zip(&before) {
        assert_eq!(&std::fs::read(dir.join(f)).unwrap(), b, "{f} changed");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_ceiling_refuses_the_test_seed() {
    let dir = scratch_dir("ceiling_seed3");
    let o = bin()
        .args(words(
            "experiment ceiling --scenario flip-box --seed 3 --tasks 1",
        ))
        .args(["--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(e.contains("--seed 3") && e.contains("validation"), "{e}");
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}
