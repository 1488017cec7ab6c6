//! The text report of `task2morph bench` (what it prints without `--json`), from its JSON report.

// The text report's episode figures: the testbeds, the scenario episodes, the hull episode and
// the predictions.
pub(super) fn episodes(report: &serde_json::Value, instructions: bool) -> String {
    use std::fmt::Write as _;
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let mut text = String::from(
        "simulator testbeds (hand-built models, test loss; backward = dL/du and dL/dS along 9 seeded directions; ms per episode):\n",
    );
    for (k, v) in report["simulator"].as_object().into_iter().flatten() {
        let _ = writeln!(text, "  {k:44} {:10.2}", num(v));
    }
    text.push_str(
        "scenario episodes (the scenario's loss, dL/da, dL/dP through the morphology; ms):\n",
    );
    for r in report["episodes"].as_array().into_iter().flatten() {
        let _ = writeln!(
            text,
            "  {:14} forward {:8.2}   +backward dL/da {:8.2}   +dL/dP {:8.2}   Newton {:.2} iterations, {:.3} Jacobians per stage{}",
            r["scenario"].as_str().unwrap_or("?"),
            num(&r["forward_ms"]),
            num(&r["forward_backward_dl_da_ms"]),
            num(&r["forward_backward_dl_da_dl_dp_ms"]),
            num(&r["newton_iterations_per_stage"]),
            num(&r["newton_jacobians_per_stage"]),
            match r["instructions_per_codesign_episode"].as_f64() {
                Some(i) => format!("; {:.1} M instructions per co-design episode", i / 1e6),
                None => String::new(),
            }
        );
    }
    if instructions {
        let _ = writeln!(
            text,
            "  instructions counted by callgrind on this build, compiled for {}",
            report["build_instruction_set"].as_str().unwrap_or("?")
        );
    }
    let object = &report["object_episode"];
    let _ = writeln!(
        text,
        "  {:14} +dL/dP {:8.2} with the box as a box-shaped convex hull (--object), {:.2}x the cuboid's",
        object["scenario"].as_str().unwrap_or("?"),
        num(&object["forward_backward_dl_da_dl_dp_ms"]),
        num(&object["ratio_to_cuboid"]),
    );
    for p in report["predictions"].as_array().into_iter().flatten() {
        let _ = writeln!(
            text,
            "  {:14} prediction with the spread of its {} networks {:8.2} µs",
            p["scenario"].as_str().unwrap_or("?"),
            p["members"].as_u64().unwrap_or(0),
            num(&p["predict_with_spread_us"])
        );
    }
    text
}

// The text report's timed commands: the README's Flip Box design, every scenario's default
// design and Task2Morph's commands.
pub(super) fn runs(report: &serde_json::Value) -> String {
    use std::fmt::Write as _;
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let mut text = String::new();
    let flip = &report["flip_codesign"];
    if !flip.is_null() {
        let _ = writeln!(
            text,
            "co-design: task2morph {}: median {:.3} s over {} runs; {}",
            flip["command"].as_str().unwrap_or("?"),
            num(&flip["median_wall_time_s"]),
            flip["runs"].as_u64().unwrap_or(0),
            flip["summary"].as_str().unwrap_or("?"),
        );
    }
    for d in report["designs"].as_array().into_iter().flatten() {
        let _ = writeln!(
            text,
            "design: task2morph {}: median {:.3} s; {}",
            d["command"].as_str().unwrap_or("?"),
            num(&d["median_wall_time_s"]),
            d["summary"].as_str().unwrap_or("?"),
        );
    }
    for t in report["task2morph"].as_array().into_iter().flatten() {
        let _ = writeln!(
            text,
            "{:96} {:8.1} s (bar {:.0} s){}",
            t["command"].as_str().unwrap_or("?"),
            num(&t["wall_time_s"]),
            num(&t["bar_s"]),
            if t["reproduces_bundled_model"].as_bool() == Some(true) {
                "; the bundled model bit for bit"
            } else {
                ""
            }
        );
    }
    text
}

#[cfg(test)]
mod tests {
    use crate::cli::bench::{
        BenchArgs, bundled_predictions, scenario_episodes, time_scenario_design,
    };
    use crate::task::Scenario;

    #[test]
    fn bench_times_every_scenario_of_the_registry_and_predicts_where_a_model_ships() {
        let args = BenchArgs {
            json: true,
            reps: 1,
            skip_codesign: false,
            max_iter: Some(2),
            codesign_runs: 1,
            task2morph: false,
            instructions: false,
            task2morph_tasks: None,
        };
        let bar = indicatif::ProgressBar::hidden();
        let rows = scenario_episodes(&args, 1, &bar).unwrap();
        let names: Vec<&str> = rows.iter().filter_map(|r| r["scenario"].as_str()).collect();
        let all: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names, all);
        assert!(names.contains(&"probe"));
        for r in &rows {
            assert!(
                r["forward_backward_dl_da_dl_dp_ms"].as_f64().unwrap() > 0.0,
                "{r}"
            );
        }
        // the probe ships no model: no prediction row, the others each have one.
        let predictions = bundled_predictions(1).unwrap();
        let predicted: Vec<&str> = predictions
            .iter()
            .filter_map(|r| r["scenario"].as_str())
            .collect();
        assert_eq!(predicted, &all[..all.len() - 1]);
        let design = time_scenario_design(&args, Scenario::Probe).unwrap();
        assert_eq!(design["scenario"], "probe");
        assert!(design["iterations"].as_u64().unwrap() <= 2, "{design}");
        let report = serde_json::json!({
            "simulator": {},
            "episodes": rows,
            "object_episode": {"scenario": "flip-box"},
            "predictions": predictions,
            "designs": [design],
        });
        let text = format!(
            "{}{}",
            super::episodes(&report, false),
            super::runs(&report)
        );
        assert!(text.contains("\n  probe          forward"), "{text}");
        assert!(
            text.contains("design --scenario probe --method diffhand"),
            "{text}"
        );
    }
}
