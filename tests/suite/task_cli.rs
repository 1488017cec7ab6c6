//! The `eval`, `design` and `scenarios` commands.

use crate::common::{bin, words};

fn tmp(name: &str) -> std::path::PathBuf {
    crate::common::scratch_file("cli", name)
}

#[test]
fn eval_json_has_loss_terms_and_gradients() {
    let out = bin()
        .args(words("eval --scenario flip-box --task 15,0,5,5,5 --morph 1,1,1,1,1,1,1,1,1 --controls uniform:3 --json"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["loss"].as_f64().unwrap() > 0.0);
    for t in ["f_u", "f_touch", "f_flip"] {
        assert!(v["terms"][t].is_number(), "{v}");
    }
    assert_eq!(v["dl_dmorph"].as_array().unwrap().len(), 9);
    let controls = v["controls"].as_array().unwrap();
    assert_eq!(controls.len(), 210);
    assert_eq!(v["dl_dcontrols"].as_array().unwrap().len(), 210);
    // --controls FILE reads the echoed controls back and gives the same loss.
    let path = tmp("controls.json");
    std::fs::write(&path, serde_json::to_string(&v["controls"]).unwrap()).unwrap();
    let out2 = bin()
        .args(["eval", "--scenario", "flip-box", "--controls"])
        .arg(&path)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out2.status.success(),
        "{}",
        String::from_utf8_lossy(&out2.stderr)
    );
    let v2: serde_json::Value = serde_json::from_slice(&out2.stdout).unwrap();
    assert_eq!(v2["loss"], v["loss"]);
}

#[test]
fn eval_rejects_bad_features() {
    let out = bin()
        .args(["eval", "--scenario", "flip-box", "--task", "15,0,5,5,NaN"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("feature c"), "{err}");
}

#[test]
fn design_is_reproducible() {
    let run = |out: &std::path::Path| {
        let o = bin()
            .args(words("design --scenario finger-reach --method diffhand --max-iter 2 --seed 5 --quiet --out"))
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap();
        assert!(v["wall_time_s"].as_f64().unwrap() > 0.0);
        v.as_object_mut().unwrap().remove("wall_time_s");
        // The recorded command names its own --out.
        v["run"].as_object_mut().unwrap().remove("command");
        v
    };
    let a = run(&tmp("a.json"));
    let b = run(&tmp("b.json"));
    assert_eq!(a, b);
    // Beside the JSON: the per-episode table (one row per episode, the same losses) and the plot.
    let csv = std::fs::read_to_string(tmp("a.episodes.csv")).unwrap();
    let losses: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    let json_losses: Vec<f64> = a["episode_losses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(losses, json_losses);
    let png = std::fs::read(tmp("a.loss.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // and the same plot as SVG, for a paper: 7 in wide, its labels as text.
    let svg = std::fs::read_to_string(tmp("a.loss.svg")).unwrap();
    assert!(svg.contains("width=\"7.00in\""), "{}", &svg[..200]);
    let texts: Vec<&str> = svg.split("<text").skip(1).collect();
    assert!(
        texts.iter().any(|t| t.contains(">\nbest so far\n</text>")),
        "no legend text"
    );
    assert!(
        texts.iter().any(|t| t.contains(">\nepisode\n</text>")),
        "no axis text"
    );
    assert_eq!(a["morph"].as_array().unwrap().len(), 9);
    assert_eq!(a["controls"].as_array().unwrap().len(), 120);
    assert_eq!(
        a["episodes"].as_u64().unwrap() as usize,
        a["episode_losses"].as_array().unwrap().len()
    );
    assert!(a["stop_reason"].is_string());
}

#[test]
fn scenarios_lists_names_and_features() {
    let out = bin().args(["scenarios"]).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    for name in [
        "finger-reach",
        "flip-box",
        "rotate-plank",
        "t3z",
        "stake x",
        "box height",
        "P0 joint 1 width",
        "P8 phalanx 2 length",
        "phalanx_2_length",
    ] {
        assert!(s.contains(name), "{name} missing from\n{s}");
    }
    // --json: every scenario's parameters, 0-based, named as in the CSV columns.
    let out = bin().args(["scenarios", "--json"]).output().unwrap();
    let all: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for s in all.as_array().unwrap() {
        let p = s["morph_params"].as_array().unwrap();
        assert_eq!(p.len(), 9);
        assert_eq!(p[0]["index"], 0);
        assert_eq!(p[0]["key"], "joint_1_width");
        assert_eq!(p[8]["label"], "P8 phalanx 2 length");
    }
}

#[test]
fn design_no_report_writes_only_the_json() {
    let out = tmp("bare.json");
    let o = bin()
        .args(words(
            "design --scenario finger-reach --max-iter 1 --quiet --no-report --out",
        ))
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
    assert!(!tmp("bare.episodes.csv").exists());
    assert!(!tmp("bare.loss.png").exists() && !tmp("bare.loss.svg").exists());
}
