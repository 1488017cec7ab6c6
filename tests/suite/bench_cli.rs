//! The README's `task2morph bench --json` with short budgets (one repetition, 2-iteration
//! co-designs, one task per Task2Morph command): every figure is there, finite and positive, and
//! the Task2Morph commands are the README's with those budgets, run and timed.

use crate::common::words;

#[test]
fn bench_json_reports_every_figure_and_times_the_task2morph_commands() {
    let out = crate::common::bin()
        .args(words("bench --json --reps 1 --codesign-runs 1 --max-iter 2 --task2morph --task2morph-tasks 1"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("bench --json is JSON");
    let positive = |x: &serde_json::Value, what: &str| {
        let f = x
            .as_f64()
            .unwrap_or_else(|| panic!("{what} is not a number: {x}"));
        assert!(f.is_finite() && f > 0.0, "{what} = {f}");
    };
    for (k, x) in v["simulator"].as_object().unwrap() {
        positive(x, k);
    }
    let episodes = v["episodes"].as_array().unwrap();
    let scenarios = task2morph::task::Scenario::ALL;
    assert_eq!(episodes.len(), scenarios.len());
    for e in episodes {
        positive(&e["forward_backward_dl_da_dl_dp_ms"], "episode");
        // A BDF2 stage takes at least one Newton iteration; instructions only with --instructions.
        let its = e["newton_iterations_per_stage"].as_f64().unwrap();
        assert!((1.0..100.0).contains(&its), "{its}");
        assert!(e["newton_jacobians_per_stage"].as_f64().unwrap() >= 0.0);
        assert!(e["instructions_per_codesign_episode"].is_null());
    }
    // The convex path's episode on a box-shaped hull, against the cuboid's.
    let hull = &v["object_episode"];
    positive(&hull["forward_backward_dl_da_dl_dp_ms"], "hull episode");
    positive(&hull["ratio_to_cuboid"], "hull ratio");
    positive(&v["flip_codesign"]["median_wall_time_s"], "design");
    assert_eq!(v["flip_codesign"]["iterations"].as_u64().unwrap(), 2);
    // Every scenario's default design, in the --max-iter budget.
    let designs = v["designs"].as_array().unwrap();
    assert_eq!(designs.len(), scenarios.len());
    for (d, s) in designs.iter().zip(scenarios) {
        assert_eq!(d["scenario"].as_str(), Some(s.name()));
        assert!(
            d["command"]
                .as_str()
                .unwrap()
                .starts_with(&format!("design --scenario {} --method diffhand", s.name()))
        );
        positive(&d["median_wall_time_s"], "scenario design");
        assert!(d["iterations"].as_u64().unwrap() <= 2);
    }
    let t2m = v["task2morph"].as_array().unwrap();
    let commands: Vec<&str> = t2m.iter().map(|t| t["command"].as_str().unwrap()).collect();
    assert_eq!(commands.len(), scenarios.len() + 2, "{commands:?}");
    for (c, s) in commands.iter().zip(scenarios) {
        assert!(
            c.starts_with(&format!(
                "task2morph train --scenario {} --tasks 1",
                s.name()
            )),
            "{c}"
        );
    }
    let flip = commands
        .iter()
        .find(|c| c.starts_with("task2morph train --scenario flip-box --tasks 1 --seed 1"))
        .expect("the Flip Box training");
    // `--max-iter` caps the Task2Morph commands' co-designs too.
    assert!(flip.contains("--max-iter 2 "), "{flip}");
    assert!(flip.contains("&& task2morph refit --scenario flip-box --from"));
    for p in v["predictions"].as_array().unwrap() {
        positive(&p["predict_with_spread_us"], "prediction");
        assert_eq!(p["members"].as_u64(), Some(5));
    }
    let n = scenarios.len();
    assert!(commands[n].starts_with("task2morph experiment curves --scenario flip-box --tasks 1"));
    assert!(
        commands[n + 1].starts_with("task2morph experiment scatter --scenario flip-box --tasks 1")
    );
    for c in &commands[n..] {
        assert!(c.ends_with("--quiet --max-iter 2"), "{c}");
    }
    for t in t2m {
        positive(&t["wall_time_s"], t["command"].as_str().unwrap());
        positive(&t["bar_s"], "bar");
        // A smoke run does not claim to reproduce the bundled models.
        assert!(t["reproduces_bundled_model"].is_null());
    }
}
