//! Issue 19 ("nothing lost, nothing silently wrong"): exports within a scenario's bounds, result
//! files that reproduce themselves, outputs checked before the work, edge cases of the flags.

use std::path::PathBuf;
use std::process::Command;

use crate::common::{bin, ok, words};
use serde_json::Value;

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch_file("reliability", name)
}

// run a command that must fail with a one-line error; returns that line.
fn fails(c: &mut Command) -> String {
    let o = c.output().unwrap();
    assert!(!o.status.success(), "{c:?} succeeded");
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(err.lines().count(), 1, "{c:?}: not one line: {err}");
    err
}

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

// P as a --morph value.
fn morph_arg(v: &Value) -> String {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap().to_string())
        .collect::<Vec<_>>()
        .join(",")
}

// ---- item 4: export within a scenario's bounds, or from a result file ----

#[test]
fn export_takes_a_scenario_or_a_result_file() {
    let reach = "1.2,0.8,1.1,0.9,0.7,1.3,3.28,0.9,2.0";
    // Outside the default [0.5, 3]: refused, naming P6.
    let e = fails(
        bin()
            .args(["export", "--morph", reach, "--out"])
            .arg(tmp("x")),
    );
    assert!(e.contains("P6"), "{e}");
    // Finger Reach allows up to 4.
    let out = tmp("reach_export");
    ok(bin()
        .args([
            "export",
            "--scenario",
            "finger-reach",
            "--morph",
            reach,
            "--out",
        ])
        .arg(&out));
    assert!(out.join("finger.urdf").is_file());
    // Flip Box does not.
    let e = fails(
        bin()
            .args([
                "export",
                "--scenario",
                "flip-box",
                "--morph",
                reach,
                "--out",
            ])
            .arg(tmp("y")),
    );
    assert!(e.contains("P6"), "{e}");
    // A result file: its best_morph within its scenario's bounds, the same URDF.
    let result = tmp("reach_result.json");
    let p: Vec<f64> = reach.split(',').map(|x| x.parse().unwrap()).collect();
    let r = serde_json::json!({
        "scenario": "finger-reach", "task": [0.0], "method": "diffhand",
        "best_loss": 1.0, "best_morph": p, "best_controls": [],
    });
    std::fs::write(&result, r.to_string()).unwrap();
    let from = tmp("reach_from");
    ok(bin()
        .args(["export", "--from"])
        .arg(&result)
        .arg("--out")
        .arg(&from));
    assert_eq!(
        std::fs::read_to_string(from.join("finger.urdf")).unwrap(),
        std::fs::read_to_string(out.join("finger.urdf")).unwrap()
    );
    let e = fails(
        bin()
            .args(["export", "--from"])
            .arg(tmp("missing.json"))
            .arg("--out")
            .arg(tmp("z")),
    );
    assert!(e.contains("missing.json"), "{e}");
}

// ---- item 5: self-describing results ----

const FLIP: [&str; 9] = [
    "--scenario",
    "flip-box",
    "--task",
    "15,0,5,5,5",
    "--method",
    "diffhand",
    "--max-iter",
    "3",
    "--quiet",
];

#[test]
fn a_result_file_reproduces_itself() {
    let first = tmp("first.json");
    ok(bin().arg("design").args(FLIP).arg("--out").arg(&first));
    let a = read_json(&first);
    let run = &a["run"];
    assert!(run["command"].as_str().unwrap().contains("design"), "{run}");
    assert_eq!(run["version"], env!("CARGO_PKG_VERSION"));
    assert!(run["scene"]["name"].as_str().is_some(), "{run}");
    assert!(
        run["scene"]["hash"]
            .as_str()
            .unwrap()
            .starts_with("fnv1a64:"),
        "{run}"
    );
    assert_eq!(run["controls"], "uniform:1");
    assert_eq!(run["seed"], 1);
    assert_eq!(run["max_iter"], 3);
    assert_eq!(a["scenario"], "flip-box");
    assert_eq!(a["method"], "diffhand");

    // design --from re-runs it: the same losses.
    let again = tmp("again.json");
    ok(bin()
        .args(["design", "--quiet", "--no-report", "--from"])
        .arg(&first)
        .arg("--out")
        .arg(&again));
    let b = read_json(&again);
    for k in [
        "loss",
        "best_loss",
        "episode_losses",
        "best_morph",
        "initial_loss",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }
    assert_eq!(a["run"]["scene"], b["run"]["scene"]);

    // eval --controls result.json --morph <best_morph> gives best_loss.
    let o = ok(bin()
        .args(words("eval --scenario flip-box --task 15,0,5,5,5 --json"))
        .arg("--controls")
        .arg(&first)
        .arg("--morph")
        .arg(morph_arg(&a["best_morph"])));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        e["loss"], a["best_loss"],
        "eval {} vs best_loss {}",
        e["loss"], a["best_loss"]
    );

    // --from with a flag it would override is refused.
    let e = fails(
        bin()
            .args(["design", "--scenario", "flip-box", "--from"])
            .arg(&first)
            .arg("--out")
            .arg(tmp("c.json")),
    );
    assert!(e.contains("--from"), "{e}");
}

// ---- item 6: outputs are checked before the work starts ----

// a path that cannot be written (its parent is a regular file; the tests may run as root).
fn unwritable(name: &str) -> PathBuf {
    let file = tmp("a_regular_file");
    std::fs::write(&file, "not a directory").unwrap();
    file.join(name)
}

#[test]
fn unwritable_outputs_fail_at_once_with_one_line() {
    let model = unwritable("m.json");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            [
                "train",
                "--scenario",
                "flip-box",
                "--tasks",
                "1",
                "--quiet",
                "--out",
            ]
            .map(String::from)
            .to_vec(),
            "m.json",
        ),
        (
            ["design", "--scenario", "flip-box", "--quiet", "--out"]
                .map(String::from)
                .to_vec(),
            "m.json",
        ),
        (
            [
                "experiment",
                "curves",
                "--scenario",
                "flip-box",
                "--tasks",
                "1",
                "--quiet",
                "--out",
            ]
            .map(String::from)
            .to_vec(),
            "m.json",
        ),
        (
            [
                "experiment",
                "mapping",
                "--scenario",
                "flip-box",
                "--feature",
                "c",
                "--out",
            ]
            .map(String::from)
            .to_vec(),
            "m.json",
        ),
        (
            [
                "experiment",
                "paper",
                "--curves-tasks",
                "1",
                "--quiet",
                "--out",
            ]
            .map(String::from)
            .to_vec(),
            "m.json",
        ),
    ];
    for (args, name) in cases {
        let start = std::time::Instant::now();
        let e = fails(bin().args(&args).arg(&model));
        let secs = start.elapsed().as_secs_f64();
        assert!(
            e.contains("cannot write") && e.contains(name),
            "{args:?}: {e}"
        );
        assert!(secs < 30.0, "{args:?}: failed only after {secs:.1} s");
    }
    // A checkpoint directory that cannot be written.
    let e = fails(
        bin()
            .args(words("train --scenario flip-box --tasks 1 --quiet --out"))
            .arg(tmp("ok_model.json"))
            .arg("--checkpoint")
            .arg(unwritable("ck")),
    );
    assert!(e.contains("cannot write checkpoints"), "{e}");
    assert!(!tmp("ok_model.json").exists());
    // refit checks its --out before it reads the logs.
    let e = fails(
        bin()
            .args(["refit", "--scenario", "flip-box", "--from"])
            .arg(tmp("no_such.train.csv"))
            .arg("--out")
            .arg(&model),
    );
    assert!(e.contains("cannot write"), "{e}");
}

// ---- item 8: edges ----

#[test]
fn edge_values_are_errors_or_accepted_as_typed() {
    let e = fails(
        bin()
            .args(words(
                "experiment curves --scenario flip-box --tasks 0 --out",
            ))
            .arg(tmp("zero_tasks")),
    );
    assert!(e.contains("--tasks"), "{e}");
    assert!(!tmp("zero_tasks").join("summary.json").exists());
    for points in ["0", "1"] {
        let e = fails(
            bin()
                .args(words("experiment mapping --scenario flip-box --feature c"))
                .args(["--points", points, "--out"])
                .arg(tmp("mapping_points")),
        );
        assert!(e.contains("--points"), "{e}");
    }
    // --init-morph out of bounds is refused as eval --morph is.
    let e = fails(
        bin()
            .args(["design", "--scenario", "flip-box", "--quiet"])
            .args(["--init-morph", "5,1,1,1,1,1,1,1,1", "--out"])
            .arg(tmp("init_morph.json")),
    );
    assert!(e.contains("--init-morph") && e.contains("P0"), "{e}");
    let e = fails(bin().args(words(
        "eval --scenario flip-box --morph 3.5,1,1,1,1,1,1,1,1",
    )));
    assert!(e.contains("P0"), "{e}");
    // Spaces after the commas.
    let spaced = ok(bin().args([
        "eval",
        "--scenario",
        "flip-box",
        "--task",
        "15, 0, 5, 5, 5",
        "--json",
    ]));
    let plain = ok(bin().args(words("eval --scenario flip-box --task 15,0,5,5,5 --json")));
    assert_eq!(spaced.stdout, plain.stdout);
    // Method names in any case, like scenario names; "1 task" and "shard 1 of 2".
    let o = ok(bin()
        .args(words("experiment curves --scenario Flip-Box --tasks 1"))
        .args(words(
            "--methods DiffHand-F --max-iter 1 --quiet --shard 0/2 --out",
        ))
        .arg(tmp("shard")));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("shard 1 of 2: 1 task;"), "{err}");
    assert!(!err.contains("Some("), "{err}");
}

// ---- item 9: help text ----

fn help(args: &[&str]) -> String {
    String::from_utf8(ok(bin().args(args).arg("--help")).stdout).unwrap()
}

#[test]
fn help_text_lists_what_the_commands_take() {
    let design = help(&["design"]);
    for m in task2morph::task::Method::ALL {
        assert!(
            design.contains(m.name()),
            "design --help lacks {}",
            m.name()
        );
    }
    assert!(design.contains("--from"), "{design}");
    assert!(help(&["experiment"]).contains("mapping"));
    assert!(!help(&["experiment", "scatter"]).contains("--methods"));
    assert!(help(&["experiment", "curves"]).contains("--methods"));
    assert!(!help(&["eval"]).contains("NUM_PARAMS"));
    let train = help(&["train"]);
    let o = task2morph::train::TrainOptions::paper(task2morph::task::Scenario::FlipBox);
    for (flag, value) in [
        ("--lr", o.lr.to_string()),
        ("--weight-decay", o.weight_decay.to_string()),
        ("--warmup", o.warmup.to_string()),
        ("--alpha", o.alpha.to_string()),
        ("--batch", o.batch.to_string()),
        ("--capacity", o.capacity.to_string()),
        ("--envelope-lr", o.envelope_lr.to_string()),
    ] {
        let line = train
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{flag} ")))
            .unwrap_or_else(|| panic!("train --help has no {flag}"));
        assert!(line.contains(&format!("(default: {value}")), "{line}");
    }
}

// ---- item 2: Ctrl-C keeps the work ----

// send `sig` (INT, TERM) to process `pid`.
#[cfg(unix)]
fn signal(pid: u32, sig: &str) {
    let s = Command::new("kill")
        .args([&format!("-{sig}"), &pid.to_string()])
        .status()
        .unwrap();
    assert!(s.success(), "kill -{sig} {pid}");
}

#[cfg(all(unix, feature = "rerun"))]
#[test]
fn ctrl_c_during_design_writes_the_best_so_far_and_a_valid_recording() {
    use std::io::BufReader;
    let (out, rrd) = (tmp("sigint.json"), tmp("sigint.rrd"));
    let (csv, png) = (tmp("sigint.episodes.csv"), tmp("sigint.loss.png"));
    for f in [&out, &rrd, &csv, &png] {
        let _ = std::fs::remove_file(f);
    }
    let child = bin()
        .args(["design", "--scenario", "finger-reach", "--quiet", "--out"])
        .arg(&out)
        .arg("--save")
        .arg(&rrd)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(3));
    signal(child.id(), "INT");
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("interrupted:"), "{err}");
    for f in [&out, &csv, &png, &rrd] {
        assert!(
            err.contains(&*f.to_string_lossy()),
            "{err} does not name {}",
            f.display()
        );
    }
    // Every file opens: the JSON of the best so far, one CSV row per episode, the PNG, and the
    // recording decodes to its end.
    let r = read_json(&out);
    assert_eq!(r["stop_reason"], "Cancelled");
    let episodes = r["episodes"].as_u64().unwrap() as usize;
    assert!(episodes >= 1);
    assert!(r["best_loss"].as_f64().unwrap().is_finite());
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, episodes + 1, "CSV rows (with its header)");
    let decoder = png::Decoder::new(BufReader::new(std::fs::File::open(&png).unwrap()));
    assert!(decoder.read_info().unwrap().info().width > 0);
    let mut messages = 0;
    for msg in
        re_log_encoding::DecoderApp::decode_lazy(BufReader::new(std::fs::File::open(&rrd).unwrap()))
    {
        let _msg = msg.expect("the recording decodes to its end");
        messages += 1;
    }
    assert!(messages > 0);
    eprintln!("SIGINT after 3 s: {episodes} episodes, {messages} recording messages; {err}");
}

#[cfg(unix)]
#[test]
fn a_second_ctrl_c_ends_at_once() {
    let child = bin()
        .args(["design", "--scenario", "finger-reach", "--quiet", "--out"])
        .arg(tmp("twice.json"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(2));
    signal(child.id(), "INT");
    signal(child.id(), "INT");
    let start = std::time::Instant::now();
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(start.elapsed().as_secs_f64() < 5.0);
}

// ---- item 7: resume ----

#[test]
fn a_new_run_keeps_an_existing_checkpoint_and_a_mismatch_names_the_setting() {
    let dir = crate::common::scratch_dir("reliability_resume");
    let ck = dir.join("ck");
    let train = |extra: &[&str]| {
        let mut c = bin();
        c.args(words("train --scenario flip-box --tasks 1 --max-iter 1"))
            .args(["--quiet", "--out"])
            .arg(dir.join("m.json"))
            .args(extra);
        c
    };
    let ck_arg = ck.to_str().unwrap();
    ok(&mut train(&["--checkpoint", ck_arg]));
    let e = fails(&mut train(&["--checkpoint", ck_arg]));
    assert!(
        e.contains("already holds a checkpoint") && e.contains("--force"),
        "{e}"
    );
    let e = fails(&mut train(&["--resume", ck_arg, "--lr", "0.1"]));
    assert!(e.contains("`lr` 0.1 given, 0.05 in the checkpoint"), "{e}");
    ok(&mut train(&["--checkpoint", ck_arg, "--force"]));
}
