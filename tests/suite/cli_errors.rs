//! The command line as a user types it: number lists that start with a minus sign, and every
//! flag with a bad value ending with exit code 1 and one readable line on stderr.

use crate::common::bin;
use std::path::PathBuf;
use std::process::Output;
use std::time::{Duration, Instant};

/// The Flip Box task of issue 12: the box left of the finger (a negative first feature).
const LEFT_TASK: &str = "-19.744,2.779,7.346,3.785,5.468";

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch_file("cli_errors", name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

// the one stderr line of a failed run (exit code 1 and exactly one non-empty line).
fn one_error_line(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got {lines:#?}");
    assert!(lines[0].starts_with("error: "), "{}", lines[0]);
    lines[0].to_string()
}

// a short design run on Flip Box writing only the JSON; `extra` goes before `--out`.
fn design(extra: &[&str], out: &std::path::Path) -> Output {
    let mut args = vec![
        "design",
        "--scenario",
        "flip-box",
        "--max-iter",
        "1",
        "--quiet",
        "--no-report",
    ];
    args.extend_from_slice(extra);
    args.push("--out");
    bin().args(&args).arg(out).output().unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn eval_reads_a_task_that_starts_with_a_minus_sign() {
    let spaced = json(&run(&[
        "eval",
        "--scenario",
        "flip-box",
        "--task",
        LEFT_TASK,
        "--json",
    ]));
    let joined = json(&run(&[
        "eval",
        "--scenario",
        "flip-box",
        &format!("--task={LEFT_TASK}"),
        "--json",
    ]));
    assert!(spaced["loss"].as_f64().unwrap().is_finite());
    assert_eq!(spaced["loss"], joined["loss"]);
    // a different task (the box on the right) gives a different loss: the task was read.
    let right = json(&run(&[
        "eval",
        "--scenario",
        "flip-box",
        "--task",
        "19.744,2.779,7.346,3.785,5.468",
        "--json",
    ]));
    assert_ne!(spaced["loss"], right["loss"]);
}

#[test]
fn eval_reads_a_morphology_that_starts_with_a_minus_sign() {
    // -1 is read as a number (and rejected as out of bounds), not as an unknown flag.
    let line = one_error_line(&run(&[
        "eval",
        "--scenario",
        "flip-box",
        "--morph",
        "-1,1,1,1,1,1,1,1,1",
    ]));
    assert!(line.contains("P0 = -1"), "{line}");
}

#[test]
fn design_reads_negative_task_and_initial_morphology() {
    let out = tmp("left.json");
    let o = design(
        &["--task", LEFT_TASK, "--init-morph", "-1,1,1,1,1,1,1,1,1"],
        &out,
    );
    // -1 is read as a number, not a flag, and refused as out of bounds, as `eval --morph` does
    // (issue 19: it was projected onto the bound silently).
    let line = one_error_line(&o);
    assert!(
        line.contains("--init-morph") && line.contains("P0 = -1"),
        "{line}"
    );
    let o = design(
        &["--task", LEFT_TASK, "--init-morph", "0.5,1,1,1,1,1,1,1,1"],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["task"][0].as_f64(), Some(-19.744));
    assert_eq!(v["init_morph"][0].as_f64(), Some(0.5));
}

#[test]
fn unknown_method_is_one_line() {
    let line = one_error_line(&design(&["--method", "newton"], &tmp("m.json")));
    assert!(line.contains("unknown method \"newton\""), "{line}");
    assert!(!tmp("m.json").exists());
}

#[test]
fn malformed_init_morph_is_one_line() {
    let line = one_error_line(&design(&["--init-morph", "1,2"], &tmp("i.json")));
    assert!(
        line.contains("--init-morph needs 9 values, got 2"),
        "{line}"
    );
    let line = one_error_line(&design(&["--init-morph", "1,x,1"], &tmp("i.json")));
    assert!(
        line.contains("'x'") && line.contains("--init-morph"),
        "{line}"
    );
    let line = one_error_line(&design(
        &["--init-morph", "1,1,1,1,NaN,1,1,1,1"],
        &tmp("i.json"),
    ));
    assert!(line.contains("not finite"), "{line}");
}

#[test]
fn malformed_task_is_one_line() {
    let line = one_error_line(&design(&["--task", "-1,x"], &tmp("t.json")));
    assert!(line.contains("'x'") && line.contains("--task"), "{line}");
    let line = one_error_line(&design(&["--task", "1,2"], &tmp("t.json")));
    assert!(line.contains("takes 5 task features"), "{line}");
}

#[test]
fn controls_uniform_without_a_seed_is_one_line() {
    let line = one_error_line(&design(&["--controls", "uniform:abc"], &tmp("c.json")));
    assert!(
        line.contains("uniform:SEED needs an integer seed, got \"abc\""),
        "{line}"
    );
    let line = one_error_line(&run(&[
        "eval",
        "--scenario",
        "flip-box",
        "--controls",
        "uniform:abc",
    ]));
    assert!(line.contains("\"abc\""), "{line}");
}

#[test]
fn an_out_under_a_file_fails_before_the_run() {
    let file = tmp("plain_file");
    std::fs::write(&file, b"not a directory").unwrap();
    let out = file.join("result.json");
    let start = Instant::now();
    // max-iter 100: the run would take many seconds; the check comes first.
    let o = bin()
        .args(["design", "--scenario", "flip-box", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let line = one_error_line(&o);
    assert!(
        line.contains("cannot write --out") && line.contains("plain_file"),
        "{line}"
    );
    assert!(start.elapsed() < Duration::from_secs(20));
}

#[test]
fn connect_to_an_address_without_a_viewer_fails_fast() {
    // a port that was free a moment ago: nothing listens there.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let start = Instant::now();
    let line = one_error_line(&design(&["--connect", &addr], &tmp("v.json")));
    assert!(start.elapsed() < Duration::from_secs(20));
    assert!(
        line.contains(&format!("no Rerun viewer listening at {addr}")),
        "{line}"
    );
    assert!(!tmp("v.json").exists());
}

#[test]
fn unknown_scenario_and_flag_are_one_line() {
    let line = one_error_line(&run(&["eval", "--scenario", "juggle"]));
    assert!(line.contains("unknown scenario \"juggle\""), "{line}");
    let line = one_error_line(&run(&["eval", "--scenario", "flip-box", "--fast"]));
    assert!(line.contains("--fast"), "{line}");
}

#[test]
fn experiment_start_protection_and_method_filter_errors_name_the_flag() {
    let dir = tmp("exp_flags");
    let dir = dir.to_str().unwrap();
    let base = [
        "experiment",
        "curves",
        "--scenario",
        "flip-box",
        "--tasks",
        "1",
    ];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--out", dir, "--quiet"]);
        one_error_line(&run(&a))
    };
    let e = with(&["--protect-iters", "lots"]);
    assert!(e.contains("--protect-iters") && e.contains("none"), "{e}");
    let e = with(&["--methods", "task2morph,bogus"]);
    assert!(
        e.contains("--methods") && e.contains("unknown method"),
        "{e}"
    );
    let mut a = vec![
        "experiment",
        "scatter",
        "--scenario",
        "flip-box",
        "--tasks",
        "1",
    ];
    // scatter takes no --methods (issue 19: its help offered it).
    a.extend_from_slice(&["--methods", "task2morph-f", "--out", dir, "--quiet"]);
    let e = one_error_line(&run(&a));
    assert!(e.contains("unexpected argument '--methods'"), "{e}");
}

#[test]
fn every_scenario_flag_names_every_registered_scenario() {
    // The `--scenario` help is a doc comment; a scenario added to the registry must be named there.
    for cmd in [
        &["design"][..],
        &["eval"],
        &["train"],
        &["refit"],
        &["experiment", "curves"],
        &["experiment", "scatter"],
        &["experiment", "mapping"],
    ] {
        let mut args = cmd.to_vec();
        args.push("--help");
        let out = run(&args);
        assert!(out.status.success(), "{cmd:?} --help failed");
        let help = String::from_utf8_lossy(&out.stdout);
        let line = help
            .lines()
            .skip_while(|l| !l.trim_start().starts_with("--scenario"))
            .take(2)
            .collect::<String>();
        for s in task2morph::task::Scenario::ALL {
            assert!(
                line.contains(s.name()),
                "{cmd:?}: the --scenario help does not name {}: {line}",
                s.name()
            );
        }
    }
}

#[test]
fn a_closed_stdout_ends_the_program_without_a_panic() {
    // `task2morph eval --json | head -c 1`: the reader goes away before the JSON is written.
    use std::io::Read as _;
    use std::process::Stdio;
    let mut child = bin()
        .args(["eval", "--scenario", "flip-box", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "stderr: {err}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt as _;
        assert_eq!(
            status.signal(),
            Some(libc::SIGPIPE),
            "status {status:?}, stderr: {err}"
        );
    }
}
