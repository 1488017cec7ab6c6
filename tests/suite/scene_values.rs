//! Bad scene values are errors when the file is loaded (`Scene::parse`), each naming the file,
//! the field and its line: not failures deep in a rollout.

use task2morph::task::{Scenario, Scene};

const FILE: &str = "my_flip.ron";

// the error of the Flip Box scene with `from` replaced by `to` (which must occur in it).
fn error_of(from: &str, to: &str) -> String {
    let s = Scenario::FlipBox;
    let text = s.scene_text();
    assert!(text.contains(from), "{from:?} is not in the scene");
    let bad = text.replacen(from, to, 1);
    match Scene::parse(&bad, FILE, &s.feature_names()) {
        Ok(_) => panic!("{to:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

// the 1-based line of the first line of the Flip Box scene holding `needle`.
fn line_of(needle: &str) -> usize {
    1 + Scenario::FlipBox
        .scene_text()
        .lines()
        .position(|l| l.contains(needle))
        .unwrap()
}

// asserts that `e` names the file, `field` and the line of `needle`.
fn assert_names(e: &str, field: &str, needle: &str) {
    assert!(e.contains(FILE), "{e}");
    assert!(e.contains(field), "{field} missing: {e}");
    let line = format!("(line {}", line_of(needle));
    assert!(e.contains(&line), "{line} missing: {e}");
}

#[test]
fn time_step_must_be_positive() {
    for h in ["0.0", "-0.005", "NaN", "inf"] {
        let e = error_of("h: 0.005", &format!("h: {h}"));
        assert_names(&e, "h: ", "h: 0.005");
    }
}

#[test]
fn horizon_and_sub_steps_must_be_positive() {
    let e = error_of("horizon: 150", "horizon: 0");
    assert_names(&e, "horizon", "horizon: 150");
    let e = error_of("sub_steps: 5", "sub_steps: 0");
    assert_names(&e, "sub_steps", "sub_steps: 5");
    let e = error_of("horizon: 150", "horizon: 1000000000");
    assert_names(&e, "horizon", "horizon: 150");
    let e = error_of("newton_max_iter: Some(160)", "newton_max_iter: Some(0)");
    assert_names(&e, "newton_max_iter", "newton_max_iter");
}

#[test]
fn damping_and_density_must_not_be_negative() {
    let e = error_of("root_damping: 1e4", "root_damping: -1e4");
    assert_names(&e, "finger.root_damping", "root_damping");
    let e = error_of("joint_damping: 1e5", "joint_damping: NaN");
    assert_names(&e, "finger.joint_damping", "joint_damping");
    let e = error_of("            damping: 1e4,", "            damping: -1.0,");
    assert_names(&e, "objects[0].damping", "            damping: 1e4,");
    let e = error_of("density: 1.0", "density: -1.0");
    assert_names(&e, "objects[0].cuboid.density", "density");
    let e = error_of("density: 1.0", "density: 0.0");
    assert!(e.contains("is not a finite number > 0"), "{e}");
}

#[test]
fn contact_stiffness_must_be_positive() {
    // the second pair (finger against the box) names its own line.
    let e = error_of("kn: 5e5", "kn: 0.0");
    assert_names(&e, "contacts[1].params.kn", "kn: 5e5");
    let e = error_of("kn: 1e6", "kn: -1e6");
    assert_names(&e, "contacts[0].params.kn", "kn: 1e6");
    let e = error_of("mu: 0.8", "mu: -0.8");
    assert_names(&e, "contacts[2].params.mu", "mu: 0.8");
}

#[test]
fn axes_motors_and_constant_sizes_are_checked() {
    let e = error_of("axis: (0.0, -1.0, 0.0)", "axis: (0.0, 0.0, 0.0)");
    assert_names(&e, "objects[0].joint.axis", "axis:");
    let e = error_of("flexion_motor: 1e6", "flexion_motor: 0.0");
    assert_names(&e, "finger.flexion_motor", "flexion_motor");
    let e = error_of("size: (\"a\", \"b\", \"c\")", "size: (\"a\", -1.0, \"c\")");
    assert_names(&e, "objects[0].cuboid.size", "size:");
    let e = error_of("gravity: (0.0, 0.0, -980.0)", "gravity: (0.0, NaN, -980.0)");
    assert_names(&e, "gravity", "gravity");
}

#[test]
fn unknown_names_are_errors_at_load() {
    let e = error_of(
        "translation: (\"x\", \"y\", -10.0)",
        "translation: (\"x\", \"w\", -10.0)",
    );
    assert!(e.contains("unknown name \"w\"") && e.contains(FILE), "{e}");
    let e = error_of("integrator: Bdf2", "integrator: Bdf3");
    assert!(e.contains(FILE) && e.contains("Bdf3"), "{e}");
    let e = error_of("object: \"box\"", "object: \"crate\"");
    assert!(e.contains("unknown object \"crate\""), "{e}");
    let e = Scenario::from_name("flip-crate").unwrap_err().to_string();
    assert!(e.contains("unknown scenario \"flip-crate\""), "{e}");
}

#[test]
fn the_embedded_scenes_pass() {
    for s in Scenario::ALL {
        s.scene().unwrap();
    }
}
