//! The README's co-design example, run as a user types it: it must lower the Flip Box loss by at
//! least 50% (from design's default start, the seeded controls `uniform:1`).

fn tmp(name: &str) -> std::path::PathBuf {
    crate::common::scratch_file("readme", name)
}

// run `task2morph design ... --out OUT` and read its JSON result.
fn design(args: &[&str], out: &std::path::Path) -> serde_json::Value {
    let o = crate::common::bin()
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

// the README command line, up to `--out`.
const README: [&str; 7] = [
    "design",
    "--scenario",
    "flip-box",
    "--task",
    "15,0,5,5,5",
    "--method",
    "diffhand",
];

#[test]
fn readme_design_example_halves_the_flip_box_loss() {
    let out = tmp("result.json");
    let v = design(&README, &out);
    let (l0, l) = (
        v["initial_loss"].as_f64().unwrap(),
        v["loss"].as_f64().unwrap(),
    );
    eprintln!(
        "README design: loss {l0} -> {l} in {} episodes ({} failed), {}",
        v["episodes"], v["failed_episodes"], v["stop_reason"]
    );
    assert!(
        l <= 0.5 * l0,
        "loss {l0} -> {l} is not a 50% reduction ({})",
        v["stop_message"]
    );
    assert_eq!(v["failed_episodes"].as_u64(), Some(0));
    // the report files the README promises beside the JSON.
    assert!(tmp("result.episodes.csv").is_file());
    assert!(tmp("result.loss.png").is_file());
}
