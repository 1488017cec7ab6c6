//! The README's Task2Morph command lines, run as a person types them (a task vector that starts
//! with a negative number, the bundled model by default), with short budgets.

use crate::common::{bin, ok, words};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch_dir(&format!("t2mcli_{name}"))
}

#[test]
fn design_task2morph_starts_from_the_bundled_prediction() {
    let dir = tmp("design");
    let out = dir.join("t2m.json");
    ok(bin()
        .args(words("design --scenario flip-box --task -19.744,2.779,7.346,3.785,5.468 --method task2morph --max-iter 3 --quiet --no-report --out"))
        .arg(&out));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["method"], "task2morph");
    assert!(v["model"].as_str().unwrap().starts_with("bundled:"), "{v}");
    let net = task2morph::net::bundled_model(task2morph::task::Scenario::FlipBox)
        .unwrap()
        .unwrap();
    let p0 = net.predict(&[-19.744, 2.779, 7.346, 3.785, 5.468]).unwrap();
    let init: Vec<f64> = serde_json::from_value(v["init_morph"].clone()).unwrap();
    assert_eq!(init, p0.to_vec());
    // two starts side by side, the lower kept, and the ensemble's spread recorded.
    assert_eq!(v["starts"].as_array().unwrap().len(), 2, "{v}");
    let kept: Vec<&serde_json::Value> = v["starts"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["kept"] == true)
        .collect();
    assert_eq!(kept.len(), 1);
    assert!(kept[0]["loss"].as_f64().unwrap() <= v["starts"][1]["loss"].as_f64().unwrap());
    assert_eq!(v["prediction_spread"].as_array().unwrap().len(), 9);
    // task2morph-f keeps the prediction frozen.
    let outf = dir.join("t2mf.json");
    ok(bin()
        .args(words("design --scenario flip-box --task -19.744,2.779,7.346,3.785,5.468 --method task2morph-f --max-iter 2 --quiet --no-report --out"))
        .arg(&outf));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&outf).unwrap()).unwrap();
    let morph: Vec<f64> = serde_json::from_value(v["morph"].clone()).unwrap();
    assert_eq!(morph, p0.to_vec());
    // --init-morph with a network method is refused in one line.
    let bad = bin()
        .args(words(
            "design --scenario flip-box --method task2morph --init-morph 1,1,1,1,1,1,1,1,1 --out",
        ))
        .arg(dir.join("x.json"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--init-morph cannot be combined"));
}

#[test]
fn sharded_experiment_curves_merge_like_the_readme_says() {
    let dir = tmp("curves");
    let run = |extra: &[&str], out: &str| {
        ok(bin()
            .args(words("experiment curves --scenario flip-box --tasks 2 --seed 2 --max-iter 2 --quiet --out"))
            .arg(dir.join(out))
            .args(extra));
    };
    run(&["--shard", "0/2"], "part0");
    run(&["--shard", "1/2"], "part1");
    ok(bin()
        .args(["experiment", "merge"])
        .arg(dir.join("part0"))
        .arg(dir.join("part1"))
        .arg("--out")
        .arg(dir.join("curves")));
    run(&[], "whole");
    let summary = |d: &str| -> serde_json::Value {
        let mut v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(d).join("summary.json")).unwrap(),
        )
        .unwrap();
        for m in v["methods"].as_object_mut().unwrap().values_mut() {
            m["mean_wall_time_s"] = serde_json::Value::Null;
        }
        v
    };
    assert_eq!(summary("curves"), summary("whole"));
    // the scatter (Fig. 5) made of a curves experiment's runs, as the README types it.
    ok(bin()
        .args(["experiment", "merge"])
        .arg(dir.join("curves"))
        .args(["--scatter", "--out"])
        .arg(dir.join("scatter")));
    let s = summary("scatter");
    assert_eq!(s["kind"], "scatter");
    assert_eq!(s["pairs"][0]["a"], "task2morph-f");
    assert_eq!(s["seed_role"], "validation");
    for f in ["curves.png", "curves.csv", "results.json"] {
        assert!(dir.join("curves").join(f).exists(), "{f}");
    }
    // A bad shard is one readable line.
    let out = bin()
        .args(words(
            "experiment scatter --scenario flip-box --shard 2/2 --out",
        ))
        .arg(dir.join("bad"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("need 0 <= I < N"));
}

#[test]
fn experiment_paper_writes_every_figure_and_the_summary_table() {
    let dir = tmp("paper");
    ok(bin()
        .args(words(
            "experiment paper --curves-tasks 1 --max-iter 1 --quiet --out",
        ))
        .arg(&dir));
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    for s in ["finger-reach", "flip-box", "rotate-plank"] {
        assert!(md.contains(&format!("## {s} curves: 1 task,")), "{md}");
        assert!(dir.join(s).join("scatter").join("scatter.png").exists());
    }
}

#[test]
fn experiment_mapping_sweeps_one_feature() {
    let dir = tmp("mapping");
    ok(bin()
        .args(words(
            "experiment mapping --scenario flip-box --feature c --out",
        ))
        .arg(&dir));
    let csv = std::fs::read_to_string(dir.join("mapping.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 61);
    assert!(rows[0].starts_with("c,joint_1_width,"), "{}", rows[0]);
    assert!(
        rows[1].starts_with("2,") && rows[60].starts_with("9,"),
        "{} .. {}",
        rows[1],
        rows[60]
    );
    assert!(dir.join("mapping.png").exists() && dir.join("mapping.svg").exists());
    let out = bin()
        .args(words(
            "experiment mapping --scenario flip-box --feature zz --out",
        ))
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no feature \"zz\""));
}

#[test]
fn design_extrapolates_outside_the_training_ranges_with_a_warning() {
    let dir = tmp("extrapolate");
    let out = ok(bin()
        .args(words("design --scenario flip-box --task 27,0,5,5,5 --method task2morph-f --max-iter 1 --quiet --no-report --out"))
        .arg(dir.join("x.json")));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: task feature x = 27 lies outside the training range [-25, 25]"),
        "{err}"
    );
    // Non-finite features are still errors.
    let bad = bin()
        .args(["eval", "--scenario", "flip-box", "--task", "NaN,0,5,5,5"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("not a finite number"));
}

#[test]
fn experiment_resumes_after_kill_9_with_the_same_results() {
    let dir = tmp("expkill");
    let cmd = |out: &std::path::Path| {
        let mut c = bin();
        c.args(words("experiment scatter --scenario rotate-plank --tasks 6 --seed 4 --max-iter 3 --quiet --out"))
        .arg(out);
        c
    };
    ok(&mut cmd(&dir.join("whole")));
    let cut = dir.join("cut");
    let mut child = cmd(&cut).spawn().unwrap();
    let partial = cut.join("results.partial.json");
    let start = std::time::Instant::now();
    while !partial.exists() && start.elapsed() < std::time::Duration::from_secs(120) {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let _ = child.kill(); // SIGKILL on Unix
    let _ = child.wait();
    ok(cmd(&cut).arg("--resume"));
    let results = |d: &std::path::Path| -> serde_json::Value {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("results.json")).unwrap())
                .unwrap();
        for o in v["outcomes"].as_array_mut().unwrap() {
            for r in o["runs"].as_array_mut().unwrap() {
                r["wall_time_s"] = serde_json::Value::Null;
            }
        }
        v
    };
    assert_eq!(results(&dir.join("whole")), results(&cut));
    assert!(
        !partial.exists(),
        "the partial file is removed once the run is complete"
    );
}

#[test]
fn a_zero_iteration_cap_is_an_error_not_a_panic() {
    let out = bin()
        .args(words(
            "design --scenario flip-box --max-iter 0 --quiet --no-report --out",
        ))
        .arg(tmp("maxiter0").join("x.json"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("max_iter must be at least 1, got 0"));
}

#[test]
fn refit_and_eval_predict_run_as_the_readme_types_them() {
    let dir = tmp("refit");
    let model = dir.join("ensemble.json");
    let log = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/models/flip_box.online.train.csv");
    let out = ok(bin()
        .args(["refit", "--scenario", "flip-box", "--from"])
        .arg(&log)
        .args(["--max-epochs", "30", "--out"])
        .arg(&model));
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(text.contains("fitted 5 members on 150 of 150"), "{text}");
    let net = task2morph::net::MorphNet::load(&model, None).unwrap();
    assert_eq!(net.num_members(), 5);
    assert!(net.provenance.command.starts_with("task2morph train"));
    assert!(net.provenance.command.contains("&& task2morph refit"));
    // eval --predict evaluates the ensemble's mean and prints its spread.
    let out = ok(bin().args(words("eval --scenario flip-box --task -19.744,2.779,7.346,3.785,5.468 --predict --controls uniform:1 --json")));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let bundled = task2morph::net::bundled_model(task2morph::task::Scenario::FlipBox)
        .unwrap()
        .unwrap();
    let (mean, spread) = bundled
        .predict_spread(&[-19.744, 2.779, 7.346, 3.785, 5.468])
        .unwrap();
    let morph: Vec<f64> = serde_json::from_value(v["morph"].clone()).unwrap();
    let s: Vec<f64> = serde_json::from_value(v["prediction_spread"].clone()).unwrap();
    assert_eq!((morph, s), (mean.to_vec(), spread.to_vec()));
    // --predict and --morph together are refused.
    let bad = bin()
        .args(words(
            "eval --scenario flip-box --predict --morph 1,1,1,1,1,1,1,1,1",
        ))
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("cannot be used with"));
}

#[test]
fn train_with_the_scale_recipe_runs_as_the_readme_types_it() {
    let dir = tmp("scale");
    let out = dir.join("scale.json");
    ok(bin()
        .args(words("train --scenario flip-box --recipe scale --tasks 2 --round 2 --starts 1 --members 2 --max-iter 2 --quiet --out"))
        .arg(&out)
        .arg("--checkpoint")
        .arg(dir.join("ck2")));
    let net = task2morph::net::MorphNet::load(&out, None).unwrap();
    assert_eq!(net.num_members(), 2);
    assert_eq!(net.provenance.update, "scale");
    assert!(out.with_extension("train.csv").exists());
    // the scale recipe's settings belong to it.
    let bad = bin()
        .args(["train", "--scenario", "flip-box", "--round", "3", "--out"])
        .arg(dir.join("x.json"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--recipe scale"));
}
