//! Task2Morph's online training end to end on a few short tasks: it learns (the buffer fills,
//! the network moves), the same seed gives the same model file bit for bit, a checkpointed run
//! resumed after a kill -9 of the real process ends with the same model as an uninterrupted run,
//! and bad settings or checkpoints are clear errors.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::common::{bin, model_without_command, words};
use task2morph::task::Scenario;
use task2morph::train::{
    AdmissionRule, TaskStream, TrainOptions, Trainer, UpdateMode, load_checkpoint, sample_task,
    save_checkpoint, save_run_checkpoint,
};

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch_dir(&format!("train_{name}"))
}

// a short flip-box run: 4 tasks of at most 4 L-BFGS-B iterations.
fn short(update: UpdateMode) -> TrainOptions {
    let mut o = TrainOptions::new(Scenario::FlipBox);
    o.tasks = 4;
    o.seed = 7;
    o.max_iter = 4;
    o.update = update;
    o
}

fn run(o: &TrainOptions) -> Trainer {
    let mut t = Trainer::new(o.clone()).unwrap();
    while !t.is_done() {
        t.step().unwrap();
    }
    t
}

#[test]
fn training_moves_the_network_and_is_bit_reproducible() {
    let o = short(UpdateMode::Regress);
    let a = run(&o);
    let b = run(&o);
    assert_eq!(a.log.len(), 4);
    assert_eq!(
        a.net.to_json(),
        b.net.to_json(),
        "same seed, same model file"
    );
    let fresh = Trainer::new(o.clone()).unwrap();
    assert_ne!(
        a.net.mlp.params(),
        fresh.net.mlp.params(),
        "the SGD steps changed the weights"
    );
    for r in &a.log {
        assert!(
            r.final_loss <= r.first_loss,
            "task {}: {} -> {}",
            r.task,
            r.first_loss,
            r.final_loss
        );
        assert_eq!(
            r.features,
            sample_task(Scenario::FlipBox, 7, TaskStream::Train, r.task)
        );
    }
    let mut other = o.clone();
    other.seed = 8;
    assert_ne!(run(&other).net.to_json(), a.net.to_json());
}

#[test]
fn the_envelope_update_descends_the_control_optimal_loss() {
    let a = run(&short(UpdateMode::Envelope));
    let fresh = Trainer::new(short(UpdateMode::Envelope)).unwrap();
    assert_ne!(a.net.mlp.params(), fresh.net.mlp.params());
    // The morphology of an envelope row is the prediction itself.
    assert!(a.log.iter().all(|r| r.p0 == r.morph && !r.admitted));
}

#[test]
fn test_tasks_are_never_training_tasks() {
    for s in Scenario::ALL {
        let train: Vec<Vec<f64>> = (0..200)
            .map(|i| sample_task(s, 1, TaskStream::Train, i))
            .collect();
        for i in 0..200 {
            let t = sample_task(s, 1, TaskStream::Test, i);
            assert!(!train.contains(&t), "{s}: test task {i} is a training task");
            s.check_features(&t).unwrap();
        }
    }
}

#[test]
fn a_resumed_checkpoint_ends_with_the_same_model() {
    let o = short(UpdateMode::Regress);
    let whole = run(&o);
    let dir = tmp("resume");
    let mut t = Trainer::new(o.clone()).unwrap();
    t.step().unwrap();
    t.step().unwrap();
    save_checkpoint(&dir, &t).unwrap();
    drop(t);
    let mut back = load_checkpoint(&dir, Some(&o)).unwrap();
    assert_eq!(back.next_task, 2);
    while !back.is_done() {
        back.step().unwrap();
    }
    assert_eq!(back.net.to_json(), whole.net.to_json());
    assert_eq!(back.log, whole.log);
    // A checkpoint of other settings is refused, naming the file.
    let mut other = o.clone();
    other.lr *= 2.0;
    let e = load_checkpoint(&dir, Some(&other)).unwrap_err().to_string();
    assert!(
        e.contains("checkpoint.json") && e.contains("another run"),
        "{e}"
    );
    std::fs::write(dir.join("checkpoint.json"), "{\"format\": 1").unwrap();
    let e = load_checkpoint(&dir, Some(&o)).unwrap_err().to_string();
    assert!(e.contains("checkpoint.json") && e.contains("line 1"), "{e}");
}

fn train_cmd(out: &Path) -> Command {
    let mut c = bin();
    c.args(words(
        "train --scenario flip-box --tasks 5 --seed 3 --max-iter 4 --quiet --out",
    ))
    .arg(out);
    c
}

#[test]
fn train_resumes_after_kill_9_with_the_same_model() {
    let dir = tmp("kill");
    let whole = dir.join("whole.json");
    let st = train_cmd(&whole).status().unwrap();
    assert!(st.success());
    let ck = dir.join("ck");
    let cut = dir.join("cut.json");
    let mut child = train_cmd(&cut)
        .arg("--checkpoint")
        .arg(&ck)
        .spawn()
        .unwrap();
    // Kill it once at least one task is checkpointed (or let it finish if it is quicker).
    let start = Instant::now();
    let ckfile = ck.join("checkpoint.json");
    while !ckfile.exists() && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill(); // SIGKILL on Unix
    let _ = child.wait();
    assert!(ckfile.exists(), "no checkpoint was written");
    let st = train_cmd(&cut).arg("--resume").arg(&ck).status().unwrap();
    assert!(st.success());
    let a = std::fs::read_to_string(&whole).unwrap();
    let b = std::fs::read_to_string(&cut).unwrap();
    // The provenance's command differs (--checkpoint/--resume); everything else is identical.
    let strip = |s: &str| -> serde_json::Value {
        let mut v: serde_json::Value = serde_json::from_str(s).unwrap();
        v["provenance"]["command"] = serde_json::Value::Null;
        v
    };
    assert_eq!(strip(&a), strip(&b));
    assert!(dir.join("whole.train.csv").exists() && dir.join("whole.train.png").exists());
    // A malformed setting is one readable line and exit code 1.
    let out = bin()
        .args(["train", "--scenario", "flip-box", "--alpha", "2", "--out"])
        .arg(dir.join("x.json"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--alpha = 2"), "{err}");
}

// a model file with its provenance's command left out (it differs between a whole run and a
// run `train ARGS` expecting failure; returns its one-line error.
fn train_fails(args: &[&std::ffi::OsStr]) -> String {
    let out = bin().arg("train").args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    err
}

#[test]
fn resume_alone_takes_the_checkpoints_settings_and_a_differing_flag_is_named() {
    let dir = tmp("resume_alone");
    let whole = dir.join("whole.json");
    assert!(train_cmd(&whole).status().unwrap().success());
    // The same run (train_cmd's settings) stopped after 2 of its 5 tasks, as its checkpoint.
    let mut o = TrainOptions::new(Scenario::FlipBox);
    o.tasks = 5;
    o.seed = 3;
    o.max_iter = 4;
    let mut t = Trainer::new(o).unwrap();
    t.step().unwrap();
    t.step().unwrap();
    let (ck, cut) = (dir.join("ck"), dir.join("cut.json"));
    save_run_checkpoint(&ck, &t, Some(&cut)).unwrap();
    let (resume, ck_os) = (std::ffi::OsStr::new("--resume"), ck.as_os_str());
    let e = train_fails(&[resume, ck_os, "--seed".as_ref(), "4".as_ref()]);
    assert!(e.contains("`seed` 4 given, 3 in the checkpoint"), "{e}");
    let e = train_fails(&[resume, ck_os, "--recipe".as_ref(), "scale".as_ref()]);
    assert!(
        e.contains("`recipe` scale given, paper in the checkpoint"),
        "{e}"
    );
    let other = dir.join("other.json");
    let e = train_fails(&[resume, ck_os, "--out".as_ref(), other.as_os_str()]);
    assert!(e.contains("`--out`") && e.contains("cut.json"), "{e}");
    assert!(!cut.exists() && !other.exists());
    // Only --resume DIR: the settings and the model file come from the checkpoint.
    let st = bin()
        .args(["train", "--quiet", "--resume"])
        .arg(&ck)
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(model_without_command(&whole), model_without_command(&cut));
    assert!(dir.join("cut.train.csv").exists());
}

#[test]
fn the_admission_override_decides_what_enters_the_buffer() {
    let mut all = short(UpdateMode::Regress);
    all.admission = AdmissionRule::All;
    let a = run(&all);
    assert!(a.log.iter().all(|r| r.admitted), "inf admits every result");
    assert_eq!(a.buffer.len(), 4);
    let mut none = short(UpdateMode::Regress);
    none.admission = AdmissionRule::Threshold(0.0);
    let b = run(&none);
    assert!(b.log.iter().all(|r| r.admitted == (r.task_term <= 0.0)));
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let mut o = short(UpdateMode::Regress);
        o.admission = AdmissionRule::Threshold(bad);
        let e = Trainer::new(o).unwrap_err().to_string();
        assert!(e.contains("--admission"), "{e}");
    }
}

#[test]
fn consolidation_fits_the_buffer_and_is_reproducible() {
    let mut o = short(UpdateMode::Regress);
    o.admission = AdmissionRule::All;
    let trained = run(&o);
    let mse = |t: &Trainer| -> f64 {
        t.buffer
            .rows()
            .map(|e| t.net.mse_and_grad(&e.features, &e.morph).unwrap().0)
            .sum::<f64>()
            / t.buffer.len() as f64
    };
    let before = mse(&trained);
    let mut zero = trained.clone();
    assert!((zero.consolidate().unwrap().unwrap() - before).abs() < 1e-15);
    assert_eq!(
        zero.net.to_json(),
        trained.net.to_json(),
        "0 epochs: unchanged"
    );
    let mut a = trained.clone();
    a.options.consolidate_epochs = 200;
    let after = a.consolidate().unwrap().unwrap();
    assert!(after < 0.9 * before, "buffer MSE {before} -> {after}");
    assert!((after - mse(&a)).abs() < 1e-12);
    let mut b = trained.clone();
    b.options.consolidate_epochs = 200;
    b.consolidate().unwrap();
    assert_eq!(a.net.to_json(), b.net.to_json(), "same seed, same passes");
    let mut empty = Trainer::new(o.clone()).unwrap();
    empty.options.consolidate_epochs = 5;
    assert_eq!(empty.consolidate().unwrap(), None);
}

#[test]
fn admission_rules_parse_as_typed_on_the_command_line() {
    assert_eq!(
        "scenario".parse::<AdmissionRule>().unwrap(),
        AdmissionRule::Scenario
    );
    assert_eq!("all".parse::<AdmissionRule>().unwrap(), AdmissionRule::All);
    assert_eq!(
        "12.5".parse::<AdmissionRule>().unwrap(),
        AdmissionRule::Threshold(12.5)
    );
    let e = "most".parse::<AdmissionRule>().unwrap_err().to_string();
    assert!(e.contains("most") && e.contains("--admission"), "{e}");
    let mut o = short(UpdateMode::Regress);
    o.admission = "-1".parse().unwrap();
    assert!(o.check().unwrap_err().to_string().contains("--admission"));
    assert_eq!(o.scenario().unwrap(), Scenario::FlipBox);
    o.admission = AdmissionRule::Scenario;
    assert_eq!(
        o.admission_threshold().unwrap(),
        Scenario::FlipBox.admission().1
    );
}

// a short scale-recipe run: 6 flip-box tasks in rounds of 3, 2 starts of 3 iterations, a
// 3-network ensemble with short fits.
fn short_scale() -> TrainOptions {
    let mut o = TrainOptions::scale(Scenario::FlipBox);
    o.tasks = 6;
    o.capacity = 6;
    o.seed = 11;
    o.max_iter = 3;
    o.admission = AdmissionRule::All;
    let sc = o.scale.as_mut().unwrap();
    sc.round = 3;
    sc.members = 3;
    sc.round_epochs = 5;
    sc.fit.max_epochs = 40;
    sc.fit.patience = 10;
    o
}

#[test]
fn the_scale_recipe_fits_an_ensemble_reproducibly_and_resumes_at_a_round() {
    let o = short_scale();
    let a = run(&o);
    assert_eq!(a.log.len(), 6);
    assert_eq!(a.buffer.len(), 6, "every result kept (admission all)");
    assert_eq!(a.net.num_members(), 3);
    assert_eq!(a.fits.len(), 2, "one refit per round");
    // the members differ, so the spread is positive, and the prediction is their mean.
    let f = sample_task(Scenario::FlipBox, 3, TaskStream::Test, 0);
    let (mean, spread) = a.net.predict_spread(&f).unwrap();
    assert!(spread.iter().any(|s| *s > 1e-6), "{spread:?}");
    assert_eq!(a.net.predict(&f).unwrap(), mean);
    // the same seed gives the same model file, threads or not.
    let b = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(&o));
    assert_eq!(
        a.net.to_json(),
        b.net.to_json(),
        "same seed, same model file"
    );
    // a run checkpointed after its first round resumes to the same model.
    let dir = tmp("scale_resume");
    let mut t = Trainer::new(o.clone()).unwrap();
    t.step().unwrap();
    assert_eq!(t.next_task, 3);
    save_checkpoint(&dir, &t).unwrap();
    let mut back = load_checkpoint(&dir, Some(&o)).unwrap();
    while !back.is_done() {
        back.step().unwrap();
    }
    assert_eq!(back.net.to_json(), a.net.to_json());
    assert_eq!(back.fits, a.fits);
    // the model file holds every member and loads back as the same ensemble.
    let text = a.net.to_json();
    let loaded = task2morph::net::MorphNet::from_json(&text, "m.json", None).unwrap();
    assert_eq!(loaded, a.net);
}

#[test]
fn the_relative_admission_rule_admits_by_loss_reduction() {
    assert_eq!(
        "relative:0.5".parse::<AdmissionRule>().unwrap(),
        AdmissionRule::Relative(0.5)
    );
    assert!("relative:x".parse::<AdmissionRule>().is_err());
    let mut o = short_scale();
    o.admission = AdmissionRule::Relative(0.5);
    assert!(o.admits(1e9, 4.0, 10.0).unwrap());
    assert!(!o.admits(0.0, 6.0, 10.0).unwrap());
    o.admission = AdmissionRule::Relative(0.0);
    assert!(o.check().is_err());
}

#[test]
fn a_refit_of_a_training_log_is_a_reproducible_ensemble_and_bad_logs_name_the_line() {
    use task2morph::net::FitOptions;
    use task2morph::train::{read_training_log, refit};
    let log = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/flip_box.online.train.csv");
    let rows = read_training_log(&log, Scenario::FlipBox).unwrap();
    assert_eq!(rows.len(), 150);
    let fit = FitOptions {
        max_epochs: 60,
        patience: 10,
        ..FitOptions::default()
    };
    let (a, fits, kept) = refit(
        Scenario::FlipBox,
        &rows,
        AdmissionRule::All,
        &[32, 32],
        3,
        &fit,
        1,
    )
    .unwrap();
    let (b, _, _) = refit(
        Scenario::FlipBox,
        &rows,
        AdmissionRule::All,
        &[32, 32],
        3,
        &fit,
        1,
    )
    .unwrap();
    assert_eq!(kept, 150);
    assert_eq!(a.to_json(), b.to_json(), "same seed, same ensemble");
    assert_eq!(a.num_members(), 3);
    // each member held out its own 20% and stopped on it; the fit beats predicting P = 1.
    let ones_mse = rows
        .iter()
        .map(|r| r.morph.iter().map(|p| (p - 1.0) * (p - 1.0)).sum::<f64>() / 9.0)
        .sum::<f64>()
        / rows.len() as f64;
    for f in &fits {
        assert_eq!(f.held_out, 30);
        assert!(f.holdout_mse.unwrap() < ones_mse, "{f:?} vs {ones_mse}");
    }
    // the scenario's admission test keeps fewer results.
    let (_, _, admitted) = refit(
        Scenario::FlipBox,
        &rows,
        AdmissionRule::Scenario,
        &[8],
        1,
        &fit,
        1,
    )
    .unwrap();
    assert!(admitted < 150);
    // a malformed log is an error naming the file, the line and the column.
    let dir = tmp("bad_log");
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Spoil the first feature's cell (a column the refit reads) on line 4.
    let x = lines[0].split(',').position(|h| h == "x").unwrap();
    let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
    cells[x] = format!("x{}", cells[x]);
    lines[3] = cells.join(",");
    let bad = dir.join("bad.train.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let e = read_training_log(&bad, Scenario::FlipBox)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.train.csv") && e.contains("line 4") && e.contains("column x"),
        "{e}"
    );
    let e = read_training_log(&log, Scenario::FingerReach)
        .unwrap_err()
        .to_string();
    assert!(e.contains("a flip-box training log"), "{e}");
}
