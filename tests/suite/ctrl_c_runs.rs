//! Ctrl-C in `train` and `experiment` (real child processes): the first SIGINT stops at the next
//! task boundary, writes what exists (train: a checkpoint `--resume` continues and the log;
//! experiment: the finished tasks' results and a summary marked partial) and exits 130 with one
//! line naming the files; each file opens, and the resumed run ends as an uninterrupted one.

#![cfg(unix)]

use std::io::BufReader;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::{bin, model_without_command, words};
use task2morph::experiment::ExperimentResults;
use task2morph::train::load_checkpoint;

// send SIGINT to process `pid`.
fn sigint(pid: u32) {
    let s = Command::new("kill")
        .args(["-INT", &pid.to_string()])
        .status()
        .unwrap();
    assert!(s.success(), "kill -INT {pid}");
}

// wait (at most two minutes) until `file` exists.
fn wait_for(file: &Path) {
    let start = Instant::now();
    while !file.exists() && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(file.exists(), "{} was never written", file.display());
}

// the one line of a run stopped by SIGINT, checked: exit 130, "interrupted:", every file named.
fn interrupted_line(o: &Output, files: &[&Path]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    assert!(err.starts_with("interrupted: stopped after"), "{err}");
    for f in files {
        assert!(
            err.contains(&*f.to_string_lossy()),
            "{err} does not name {}",
            f.display()
        );
    }
    err
}

// `train` on 12 short flip-box tasks into `out`.
fn train(out: &Path) -> Command {
    let mut c = bin();
    c.args(words("train --scenario flip-box --tasks 12 --seed 5"))
        .args(["--max-iter", "3", "--quiet", "--out"])
        .arg(out);
    c
}

#[test]
fn ctrl_c_during_train_writes_a_checkpoint_that_resume_continues() {
    let dir = crate::common::scratch_dir("ctrl_c_train");
    let whole = dir.join("whole.json");
    assert!(train(&whole).status().unwrap().success());
    let (out, ck) = (dir.join("cut.json"), dir.join("ck"));
    let child = train(&out)
        .arg("--checkpoint")
        .arg(&ck)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let ckfile = ck.join("checkpoint.json");
    wait_for(&ckfile);
    sigint(child.id());
    let o = child.wait_with_output().unwrap();
    let (csv, png) = (dir.join("cut.train.csv"), dir.join("cut.train.png"));
    let err = interrupted_line(&o, &[&ckfile, &csv, &png]);
    assert!(err.contains("--resume"), "{err}");
    assert!(!out.exists(), "an unfinished run wrote its model file");
    // Every file opens: the checkpoint, one CSV row per finished task, the PNG.
    let t = load_checkpoint(&ck, None).unwrap();
    assert!(t.next_task >= 1 && t.next_task < 12, "{}", t.next_task);
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, t.next_task + 1, "CSV rows (with its header)");
    let decoder = png::Decoder::new(BufReader::new(std::fs::File::open(&png).unwrap()));
    assert!(decoder.read_info().unwrap().info().width > 0);
    // --resume DIR alone finishes it, with the uninterrupted run's model.
    let st = bin()
        .args(["train", "--quiet", "--resume"])
        .arg(&ck)
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(model_without_command(&whole), model_without_command(&out));
    eprintln!("{err}");
}

#[test]
fn ctrl_c_during_train_without_a_checkpoint_directory_writes_one_beside_the_model() {
    let dir = crate::common::scratch_dir("ctrl_c_train_fallback");
    let out = dir.join("m.json");
    let mut c = bin();
    c.args(words("train --scenario flip-box --tasks 500 --max-iter 3"))
        .args(["--quiet", "--out"])
        .arg(&out);
    let child = c.stderr(Stdio::piped()).spawn().unwrap();
    // the log is written only at the end or on Ctrl-C: give the run time to start its tasks.
    std::thread::sleep(Duration::from_secs(3));
    sigint(child.id());
    let o = child.wait_with_output().unwrap();
    let ck = dir.join("m.checkpoint");
    interrupted_line(&o, &[&ck.join("checkpoint.json"), &dir.join("m.train.csv")]);
    let t = load_checkpoint(&ck, None).unwrap();
    assert!(t.next_task < 500);
    // a new run into the same model file does not replace that checkpoint silently.
    let o = bin()
        .args(["train", "--scenario", "flip-box", "--tasks", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("m.checkpoint") && e.contains("--force"), "{e}");
}

// a curves experiment of 16 tasks (diffhand, 2 iterations each) into `out`.
fn curves(out: &Path) -> Command {
    let mut c = bin();
    c.args(words("experiment curves --scenario flip-box --tasks 16"))
        .args(words("--max-iter 2 --methods diffhand --quiet --out"))
        .arg(out);
    c
}

// the final losses of an experiment's runs, by task.
fn final_losses(path: &Path) -> Vec<(usize, f64)> {
    let r = ExperimentResults::load(path).unwrap();
    r.outcomes
        .iter()
        .map(|o| (o.index, o.runs[0].final_loss))
        .collect()
}

#[test]
fn ctrl_c_during_an_experiment_keeps_the_finished_tasks_and_a_partial_summary() {
    let dir = crate::common::scratch_dir("ctrl_c_experiment");
    let whole = dir.join("whole");
    assert!(curves(&whole).status().unwrap().success());
    let out = dir.join("cut");
    let child = curves(&out).stderr(Stdio::piped()).spawn().unwrap();
    let partial = out.join("results.partial.json");
    wait_for(&partial);
    sigint(child.id());
    let o = child.wait_with_output().unwrap();
    let (sjson, smd) = (
        out.join("summary.partial.json"),
        out.join("summary.partial.md"),
    );
    let err = interrupted_line(&o, &[&partial, &sjson, &smd]);
    assert!(err.contains("--resume"), "{err}");
    assert!(!out.join("results.json").exists());
    assert!(!out.join(task2morph::experiment::LOCK_FILE).exists());
    // Every file opens: the finished tasks, their summary marked partial.
    let done = final_losses(&partial);
    assert!(!done.is_empty() && done.len() < 16, "{}", done.len());
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sjson).unwrap()).unwrap();
    assert_eq!(s["partial"], true);
    assert_eq!(s["tasks_done"], done.len());
    assert_eq!(s["summary"]["tasks"], done.len());
    let md = std::fs::read_to_string(&smd).unwrap();
    assert!(md.starts_with("**Partial**"), "{md}");
    // --resume finishes it with the uninterrupted run's results and clears the partial files.
    assert!(curves(&out).arg("--resume").status().unwrap().success());
    let all = final_losses(&out.join("results.json"));
    assert_eq!(all, final_losses(&whole.join("results.json")));
    for (i, l) in &done {
        assert!(all.contains(&(*i, *l)), "task {i} changed on resume");
    }
    assert!(!sjson.exists() && !smd.exists() && !partial.exists());
    eprintln!("{err}");
}
