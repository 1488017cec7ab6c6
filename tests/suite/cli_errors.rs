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
    let commands = task2morph::cli::scenario_commands();
    assert!(commands.iter().any(|c| c == &["design"]), "{commands:?}");
    for cmd in &commands {
        let mut args: Vec<&str> = cmd.iter().map(String::as_str).collect();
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

// the one error line of `task2morph LINE` (split at whitespace).
fn error_of(line: &str) -> String {
    one_error_line(&run(&crate::common::words(line).collect::<Vec<_>>()))
}

// the help text of `task2morph LINE --help`.
fn help_of(line: &str) -> String {
    let mut args: Vec<&str> = crate::common::words(line).collect();
    args.push("--help");
    let out = run(&args);
    assert!(out.status.success(), "{line} --help failed");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn without_a_display_the_studio_names_the_headless_commands() {
    let out = bin()
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let line = one_error_line(&out);
    assert!(
        line.contains("the studio needs a display") && line.contains("design, train"),
        "{line}"
    );
    assert!(!line.contains("WAYLAND_DISPLAY nor"), "{line}");
}

#[test]
fn an_impossible_task_feature_is_one_line_naming_the_feature() {
    // a box of size -5: the feature first, and no "extrapolating" warning before the error.
    let line = error_of("eval --scenario flip-box --task 15,0,-5,5,5");
    assert!(line.contains("task feature a = -5 lies outside"), "{line}");
    let line = error_of("eval --scenario flip-box --task 15,0,5,5,inf");
    assert!(
        line.contains("task feature c = inf is invalid: not a finite number"),
        "{line}"
    );
}

#[test]
fn controls_that_are_no_spelling_and_no_file_say_what_controls_are() {
    let line = error_of("eval --scenario flip-box --controls uniform");
    assert!(
        line.contains("uniform needs a seed: uniform:SEED"),
        "{line}"
    );
    let missing = tmp("no_such_controls.json");
    let line = error_of(&format!(
        "eval --scenario flip-box --controls {}",
        missing.display()
    ));
    assert!(
        line.contains("no file") && line.contains("zeros, uniform:SEED") && !line.contains("I/O"),
        "{line}"
    );
    // a JSON error names its position once
    let bad = tmp("bad_controls.json");
    std::fs::write(&bad, "[0.1,\n x]").unwrap();
    let line = error_of(&format!(
        "eval --scenario flip-box --controls {}",
        bad.display()
    ));
    assert!(
        line.contains("(line 2, column 2)") && !line.contains(" at line "),
        "{line}"
    );
}

#[test]
fn an_open_object_mesh_is_named_once_and_its_edge_by_position() {
    // a tetrahedron without its bottom face
    let obj = tmp("open_tetra.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 4\nf 2 3 4\nf 3 1 4\n",
    )
    .unwrap();
    let line = error_of(&format!(
        "eval --scenario flip-box --object {}",
        obj.display()
    ));
    assert_eq!(line.matches("open_tetra.obj").count(), 1, "{line}");
    assert!(
        line.contains("has only one triangle") && line.contains("(0, 0, 0)"),
        "{line}"
    );
}

#[test]
fn a_scene_of_another_scenario_is_refused_by_its_name_first() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/flip_box.ron");
    let line = error_of(&format!("eval --scenario rotate-plank --scene {scene}"));
    assert!(line.contains("the scenario needs a scene named"), "{line}");
    assert!(!line.contains("unknown name"), "{line}");
}

#[test]
fn budget_and_setting_errors_share_one_prefix() {
    let line = error_of(&format!(
        "design --scenario flip-box --max-iter 0 --quiet --no-report --out {}",
        tmp("zero_iter.json").display()
    ));
    assert!(
        line.contains("invalid argument: max_iter must be at least 1, got 0")
            && !line.contains("max_evals"),
        "{line}"
    );
    let out = tmp("zero_iter_model.json");
    let line = error_of(&format!(
        "train --scenario flip-box --tasks 1 --max-iter 0 --quiet --out {}",
        out.display()
    ));
    assert!(line.starts_with("error: invalid argument: "), "{line}");
}

#[test]
fn export_without_a_design_names_both_ways_to_give_one() {
    let line = error_of(&format!("export --out {}", tmp("export_none").display()));
    assert!(
        line.contains("--morph") && line.contains("--from"),
        "{line}"
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_in_design_is_recorded_as_ctrl_c() {
    let out = tmp("ctrl_c_design.json");
    let child = bin()
        .args(crate::common::words(
            "design --scenario finger-reach --max-iter 500 --quiet --no-report --out",
        ))
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // (the handler is installed within milliseconds; 500 iterations take far longer than this)
    std::thread::sleep(Duration::from_secs(2));
    let s = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(s.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(
        r["stop_message"], "interrupted by Ctrl-C at an episode boundary",
        "{r}"
    );
}

#[test]
fn a_one_task_experiment_says_task_and_its_summary_names_max_iter() {
    let dir = crate::common::scratch_dir("cli_errors_one_task");
    let o = bin()
        .args(crate::common::words(
            "experiment curves --scenario flip-box --tasks 1 --max-iter 2 --methods diffhand-f --quiet --out",
        ))
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    let head = md.lines().next().unwrap();
    assert!(
        head.contains(": 1 task,") && head.contains("max_iter 2"),
        "{head}"
    );
}

#[test]
fn help_texts_agree() {
    // scenarios shows each default task (as --json has it)
    let text = String::from_utf8_lossy(&run(&["scenarios"]).stdout).into_owned();
    assert!(text.contains("  default task: --task 15,0,5,5,5"), "{text}");
    assert!(help_of("eval").contains("uniform:1"));
    let scatter = help_of("experiment scatter");
    for only_curves in [
        "--schedule",
        "--control-phase",
        "--protect-iters",
        "for curves",
    ] {
        assert!(
            !scatter.contains(only_curves),
            "scatter --help: {only_curves}"
        );
    }
    assert!(scatter.contains("[default: 100]"), "{scatter}");
    let curves = help_of("experiment curves");
    assert!(curves.contains("--schedule") && curves.contains("[default: 20]"));
    assert!(help_of("studio").contains("--object <FILE.obj>"));
    let export = help_of("export");
    assert!(!export.contains("design parameter") && export.contains("morphology parameters"));
    assert!(help_of("train").contains("relative:F"));
    assert!(!help_of("experiment").contains("all three"));
}

#[test]
fn a_recipes_own_flags_are_refused_beside_another_recipe_in_one_line() {
    let out = tmp("recipe_flags");
    let out = out.to_str().unwrap();
    for (flag, recipe) in [
        ("--trust 0.1", "paper"),
        ("--judge-starts 2", "scale"),
        ("--passes 2", "paper"),
        ("--warm-start assets/models/flip_box.json", "paper"),
    ] {
        let line = error_of(&format!(
            "train --scenario flip-box --recipe {recipe} --tasks 1 {flag} --out {out}"
        ));
        assert!(
            line.contains("belong to --recipe objective"),
            "{flag}: {line}"
        );
        assert!(
            line.contains(flag.split(' ').next().unwrap()),
            "{flag}: {line}"
        );
    }
    let line = error_of(&format!(
        "train --scenario flip-box --recipe paper --tasks 1 --members 2 --out {out}"
    ));
    assert!(
        line.contains("--members and --round belong to --recipe scale or objective"),
        "{line}"
    );
    let line = error_of(&format!(
        "train --scenario flip-box --recipe objective --tasks 1 --starts 2 --out {out}"
    ));
    assert!(
        line.contains("--starts belongs to --recipe scale"),
        "{line}"
    );
    assert!(
        !std::path::Path::new(out).exists(),
        "a refused run wrote {out}"
    );
}
