//! The files of a run say what really happened (issue 33, §1), as a user types the commands:
//! a two-start design's episode table holds both starts (a `start` and a `kept` column, as many
//! rows as the result's `episodes`); `refit` refuses a training log of another scenario and
//! records the log it fitted on; `eval --controls RESULT` evaluates the result's best design
//! (its scenario, task and P) and says which P; a result made with `--object` finds its mesh
//! from anywhere and refuses a changed one.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{bin, ok, scratch_dir, words};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

// the one-line error of a command that must fail.
fn refused(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    err
}

#[test]
fn a_two_start_design_logs_both_starts_as_many_rows_as_episodes() {
    let dir = scratch_dir("run_files_two_starts");
    let out = dir.join("t.json");
    ok(bin()
        .args(words(
            "design --scenario flip-box --method task2morph --max-iter 3 --quiet --out",
        ))
        .arg(&out));
    let r = json(&out);
    let episodes = r["episodes"].as_u64().unwrap() as usize;
    let losses = r["episode_losses"].as_array().unwrap();
    assert_eq!(losses.len(), episodes);
    let starts = r["starts"].as_array().unwrap();
    assert_eq!(starts.len(), 2);
    let own = |s: &serde_json::Value| s["episode_losses"].as_array().unwrap().clone();
    assert_eq!(own(&starts[0]).len() + own(&starts[1]).len(), episodes);
    let csv = std::fs::read_to_string(dir.join("t.episodes.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..5],
        ["episode", "start", "kept", "loss", "best_loss"]
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), episodes, "one row per episode of the run");
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], i.to_string());
        // the JSON's episode_losses are the rows' losses, in the rows' order.
        assert_eq!(row[3].parse::<f64>().unwrap(), losses[i].as_f64().unwrap());
    }
    for s in starts {
        let name = s["name"].as_str().unwrap();
        let mine: Vec<f64> = rows
            .iter()
            .filter(|row| row[1] == name)
            .map(|row| row[3].parse().unwrap())
            .collect();
        let logged: Vec<f64> = own(s).iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(mine, logged, "{name}: its rows are its episodes, in order");
        let kept = if s["kept"].as_bool().unwrap() {
            "1"
        } else {
            "0"
        };
        assert!(
            rows.iter()
                .filter(|row| row[1] == name)
                .all(|row| row[2] == kept)
        );
    }
    assert!(dir.join("t.loss.png").is_file());
}

#[test]
fn refit_refuses_a_log_of_another_scenario_and_records_the_log() {
    let dir = scratch_dir("run_files_refit");
    let flip_log = repo("assets/models/flip_box.online.train.csv");
    let model = dir.join("plank.json");
    let o = bin()
        .args(["refit", "--scenario", "rotate-plank", "--from"])
        .arg(&flip_log)
        .arg("--out")
        .arg(&model)
        .output()
        .unwrap();
    let e = refused(&o);
    assert!(
        e.contains("flip_box.online.train.csv") && e.contains("a flip-box training log"),
        "{e}"
    );
    assert!(!model.exists());
    // a log `train` writes names its scenario in every row; the refit's model records the log.
    let trained = dir.join("m.json");
    ok(bin()
        .args(words(
            "train --scenario flip-box --tasks 2 --max-iter 1 --quiet --out",
        ))
        .arg(&trained));
    let log = dir.join("m.train.csv");
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(
        text.starts_with("scenario,task,x,y,a,b,c,start_joint_1_width"),
        "{text}"
    );
    assert!(text.lines().skip(1).all(|l| l.starts_with("flip-box,")));
    let refit = dir.join("refit.json");
    ok(bin()
        .args(["refit", "--scenario", "flip-box", "--from"])
        .arg(&log)
        .args(words("--members 1 --max-epochs 2 --hidden 4 --out"))
        .arg(&refit));
    let logs = json(&refit)["provenance"]["logs"].clone();
    let logs = logs.as_array().unwrap();
    assert_eq!(logs.len(), 1);
    let entry = logs[0].as_str().unwrap();
    assert!(
        entry.starts_with(&*std::path::absolute(&log).unwrap().to_string_lossy())
            && entry.contains("fnv1a64:"),
        "{entry}"
    );
}

#[test]
fn eval_of_a_result_file_gives_its_best_loss_and_names_the_p() {
    let dir = scratch_dir("run_files_eval");
    let out = dir.join("r.json");
    ok(bin()
        .args(words(
            "design --scenario flip-box --task 10,1,4,5,6 --max-iter 3",
        ))
        .args(words("--quiet --no-report --out"))
        .arg(&out));
    let r = json(&out);
    let o = ok(bin().arg("eval").arg("--controls").arg(&out).arg("--json"));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["loss"], r["best_loss"], "the result's best episode again");
    assert_eq!(e["morph"], r["best_morph"]);
    assert!(
        e["morph_from"].as_str().unwrap().contains("best design of"),
        "{e}"
    );
    // the text output says which P too; --morph overrides the result's.
    let o = ok(bin()
        .arg("eval")
        .arg("--controls")
        .arg(&out)
        .args(words("--morph 1,1,1,1,1,1,1,1,1")));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("P from --morph"), "{text}");
    assert!(text.contains("task [10.0, 1.0, 4.0, 5.0, 6.0]"), "{text}");
    // another scenario is refused naming the result's.
    let o = bin()
        .args(words("eval --scenario rotate-plank --controls"))
        .arg(&out)
        .output()
        .unwrap();
    let e = refused(&o);
    assert!(e.contains("flip-box") && e.contains("--scenario"), "{e}");
}

#[test]
fn a_result_with_an_object_finds_it_from_elsewhere_and_refuses_a_changed_one() {
    let dir = scratch_dir("run_files_object");
    std::fs::copy(repo("assets/objects/hex_prism.obj"), dir.join("hex.obj")).unwrap();
    std::fs::create_dir_all(dir.join("runs")).unwrap();
    let design = |cwd: &Path, args: &str| {
        let mut c = bin();
        c.current_dir(cwd)
            .args(words(args))
            .args(words("--quiet --no-report"));
        c.output().unwrap()
    };
    let o = design(
        &dir,
        "design --scenario flip-box --object hex.obj --max-iter 1 --out runs/hex.json",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let result = dir.join("runs/hex.json");
    let run = json(&result)["run"].clone();
    assert!(Path::new(run["object_file"].as_str().unwrap()).is_absolute());
    assert!(run["object_hash"].as_str().unwrap().starts_with("fnv1a64:"));
    // from another directory.
    let elsewhere = dir.join("runs");
    let o = design(&elsewhere, "design --from hex.json --out again.json");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // an older result file (the path as given, no hash): found beside the result file.
    let mut old = json(&result);
    old["run"]["object_file"] = "../hex.obj".into();
    old["run"].as_object_mut().unwrap().remove("object_hash");
    std::fs::write(elsewhere.join("old.json"), old.to_string()).unwrap();
    let o = design(
        &repo("."),
        &format!(
            "design --from {}/old.json --out {}/o2.json",
            elsewhere.display(),
            elsewhere.display()
        ),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // a changed mesh is refused, naming it and the result file.
    let mut text = std::fs::read_to_string(dir.join("hex.obj")).unwrap();
    text.push_str("# edited\n");
    std::fs::write(dir.join("hex.obj"), text).unwrap();
    let o = design(&elsewhere, "design --from hex.json --out third.json");
    let e = refused(&o);
    assert!(
        e.contains("hex.obj") && e.contains("hex.json") && e.contains("changed"),
        "{e}"
    );
    assert!(!elsewhere.join("third.json").exists());
}

#[test]
fn a_task2morph_design_records_its_schedule_and_design_from_reruns_it() {
    let dir = scratch_dir("run_files_schedule");
    let design = |args: &str| {
        let o = bin()
            .current_dir(&dir)
            .args(words(args))
            .args(words("--quiet --no-report"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let starts = |r: &serde_json::Value| -> Vec<String> {
        r["starts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["name"].as_str().unwrap().into())
            .collect()
    };
    // Flip Box's own schedule is cross; --schedule two-starts overrides it.
    design("design --scenario flip-box --method task2morph --max-iter 2 --out cross.json");
    design(
        "design --scenario flip-box --method task2morph --max-iter 2 --schedule two-starts --out two.json",
    );
    let (cross, two) = (json(&dir.join("cross.json")), json(&dir.join("two.json")));
    assert_eq!(cross["run"]["schedule"], "cross");
    assert_eq!(starts(&cross), ["joint-from-p1", "controls-only"]);
    assert_eq!(two["run"]["schedule"], "two-starts");
    assert_eq!(starts(&two), ["joint", "controls-only"]);
    // `design --from` reruns each with its own schedule, also a file written before the schedule
    // was recorded (its starts' names tell it).
    let mut old = two.clone();
    old["run"].as_object_mut().unwrap().remove("schedule");
    std::fs::write(dir.join("old.json"), old.to_string()).unwrap();
    for (from, again) in [("cross.json", "cross2.json"), ("old.json", "old2.json")] {
        design(&format!("design --from {from} --out {again}"));
        let (a, b) = (json(&dir.join(from)), json(&dir.join(again)));
        assert_eq!(a["episode_losses"], b["episode_losses"], "{from}");
        assert_eq!(starts(&a), starts(&b), "{from}");
    }
    // a schedule for a method without one is refused in one line.
    let o = bin()
        .current_dir(&dir)
        .args(words(
            "design --scenario flip-box --method diffhand --schedule cross --out d.json",
        ))
        .output()
        .unwrap();
    let e = refused(&o);
    let unknown = bin()
        .current_dir(&dir)
        .args(words(
            "design --scenario flip-box --method task2morph --schedule nope --out n.json",
        ))
        .output()
        .unwrap();
    let u = refused(&unknown);
    assert!(
        u.contains("--schedule \"nope\": want two-starts or cross"),
        "{u}"
    );
    assert!(
        e.contains("--schedule applies to --method task2morph or schedule-p1"),
        "{e}"
    );
}
