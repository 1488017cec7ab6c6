//! Turn Wheel, the scenario on a convex object (docs/scenarios.md §3.4): `design` in its default
//! budget lowers the loss by at least 50%, and the wheel is a hull in the model.

use crate::common::words;

#[test]
fn design_turns_the_wheel_in_its_default_budget() {
    let out = crate::common::scratch_file("wheel", "wheel.json");
    let o = crate::common::bin()
        .args(words(
            "design --scenario turn-wheel --quiet --no-report --out",
        ))
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let (l0, l) = (
        v["initial_loss"].as_f64().unwrap(),
        v["loss"].as_f64().unwrap(),
    );
    eprintln!(
        "turn-wheel: loss {l0} -> {l} in {} episodes, P {}",
        v["episodes"], v["best_morph"]
    );
    assert!(l <= 0.5 * l0, "loss {l0} -> {l} is not a 50% reduction");
    assert_eq!(v["run"]["max_iter"].as_u64(), Some(40));
    assert_eq!(v["failed_episodes"].as_u64(), Some(0));
}
