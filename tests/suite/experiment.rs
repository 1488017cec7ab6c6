//! The experiments on a few short test tasks: every method runs from the same control start,
//! sharded runs merge into exactly the unsharded experiment, a resumed run skips finished tasks,
//! and the outputs (results, CSV, PNG, summary) are written and consistent.

use std::path::PathBuf;

use crate::common::words;
use task2morph::experiment::{
    ExperimentKind, ExperimentResults, ExperimentSpec, merge, run_experiment, summarize,
    write_outputs,
};
use task2morph::net::MorphNet;
use task2morph::report::Formats;
use task2morph::task::{Method, Scenario};

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch_dir(&format!("exp_{name}"))
}

// a rotate-plank network whose predictions differ from P = 1.
fn net() -> MorphNet {
    crate::common::rotate_plank_net()
}

fn spec(kind: ExperimentKind, shard: Option<(usize, usize)>) -> ExperimentSpec {
    ExperimentSpec {
        shard,
        max_iter: 6,
        ..ExperimentSpec::new(kind, Scenario::RotatePlank, 3, 5)
    }
}

// equal up to wall times.
fn same(a: &ExperimentResults, b: &ExperimentResults) -> bool {
    let strip = |r: &ExperimentResults| {
        let mut r = r.clone();
        r.outcomes
            .iter_mut()
            .flat_map(|o| o.runs.iter_mut())
            .for_each(|m| m.wall_time_s = 0.0);
        r
    };
    strip(a) == strip(b)
}

#[test]
fn shards_merge_into_the_whole_experiment() {
    let n = net();
    let dir = tmp("whole");
    let whole = run_experiment(
        &spec(ExperimentKind::Scatter, None),
        &n,
        "test-net",
        &dir,
        false,
        &|_| {},
    )
    .unwrap();
    assert_eq!(whole.outcomes.len(), 3);
    for o in &whole.outcomes {
        let (t, d) = (&o.runs[0], &o.runs[1]);
        assert_eq!(t.method, "task2morph-f");
        assert_eq!(d.p0, [1.0; 9]);
        assert_eq!(t.p0, n.predict(&o.features).unwrap());
        assert!(t.final_loss <= t.initial_loss && d.final_loss <= d.initial_loss);
    }
    let parts: Vec<ExperimentResults> = (0..2)
        .map(|i| {
            let d = tmp(&format!("shard{i}"));
            run_experiment(
                &spec(ExperimentKind::Scatter, Some((i, 2))),
                &n,
                "test-net",
                &d,
                false,
                &|_| {},
            )
            .unwrap()
        })
        .collect();
    assert_eq!(parts[0].outcomes.len(), 2);
    assert_eq!(parts[1].outcomes.len(), 1);
    let merged = merge(parts.clone()).unwrap();
    let mut w = whole.clone();
    w.shard = None;
    assert!(same(&merged, &w), "merged shards differ from the whole run");
    // A shard twice is an error.
    assert!(merge(vec![parts[0].clone(), parts[0].clone()]).is_err());
    // Outputs.
    let (summary, files) = write_outputs(&dir, &whole, Formats::default()).unwrap();
    assert_eq!(summary, summarize(&whole));
    for f in &files {
        assert!(f.exists(), "{}", f.display());
    }
    let csv = std::fs::read_to_string(dir.join("scatter.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
    let wins = whole
        .outcomes
        .iter()
        .filter(|o| o.runs[0].final_loss < o.runs[1].final_loss)
        .count();
    assert_eq!(summary.task2morph_f_wins, Some(wins as f64 / 3.0));
    let back = ExperimentResults::load(&dir.join("results.json")).unwrap();
    assert_eq!(back, whole);
}

#[test]
fn a_resumed_experiment_skips_finished_tasks() {
    let n = net();
    let dir = tmp("resume");
    let s = spec(ExperimentKind::Scatter, Some((0, 3)));
    let first = run_experiment(&s, &n, "test-net", &dir, false, &|_| {}).unwrap();
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let again = run_experiment(&s, &n, "test-net", &dir, true, &|_| {
        ran.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    })
    .unwrap();
    assert_eq!(ran.into_inner(), 0, "a finished task ran again");
    assert_eq!(again, first);
    // Another model's partial results are refused.
    let e = run_experiment(&s, &n, "other-net", &dir, true, &|_| {}).unwrap_err();
    assert!(e.to_string().contains("another experiment"), "{e}");
}

#[test]
fn a_method_filter_runs_the_chosen_methods_as_the_full_experiment_does() {
    let n = net();
    let full = run_experiment(
        &spec(ExperimentKind::Curves, Some((0, 3))),
        &n,
        "test-net",
        &tmp("full"),
        false,
        &|_| {},
    )
    .unwrap();
    let mut s = spec(ExperimentKind::Curves, Some((0, 3)));
    // Given out of order: the runs keep the experiment's order.
    s.methods = Some(vec![Method::DiffHand, Method::Task2Morph]);
    let dir = tmp("filtered");
    let some = run_experiment(&s, &n, "test-net", &dir, false, &|_| {}).unwrap();
    assert_eq!(some.method_names(), ["task2morph", "diffhand"]);
    for (a, b) in some.outcomes.iter().zip(&full.outcomes) {
        let names: Vec<&str> = a.runs.iter().map(|r| r.method.as_str()).collect();
        assert_eq!(names, ["task2morph", "diffhand"]);
        for run in &a.runs {
            let same_run = b.runs.iter().find(|r| r.method == run.method).unwrap();
            assert_eq!(run.losses, same_run.losses, "{}", run.method);
        }
    }
    let summary = summarize(&some);
    assert!(summary.task2morph_wins.is_some());
    assert_eq!(summary.task2morph_f_wins, None);
    assert_eq!(summary.methods.len(), 2);
    some.save(&dir.join("results.json")).unwrap();
    assert_eq!(
        ExperimentResults::load(&dir.join("results.json")).unwrap(),
        some
    );
    // Resuming with other methods is refused; a scatter always runs both of its methods.
    s.methods = Some(vec![Method::Task2Morph]);
    let e = run_experiment(&s, &n, "test-net", &dir, true, &|_| {}).unwrap_err();
    assert!(e.to_string().contains("another experiment"), "{e}");
    let mut sc = spec(ExperimentKind::Scatter, None);
    sc.methods = Some(vec![Method::Task2MorphF]);
    let e = run_experiment(&sc, &n, "test-net", &tmp("sc"), false, &|_| {}).unwrap_err();
    assert!(e.to_string().contains("both of its methods"), "{e}");
    let mut bad = spec(ExperimentKind::Curves, None);
    bad.methods = Some(vec![]);
    assert!(run_experiment(&bad, &n, "test-net", &tmp("none"), false, &|_| {}).is_err());
}

#[test]
fn two_start_runs_never_end_above_their_controls_only_start_and_the_scatter_is_inside_the_curves() {
    let n = net();
    let dir = tmp("two_starts");
    let curves = run_experiment(
        &spec(ExperimentKind::Curves, None),
        &n,
        "test-net",
        &dir,
        false,
        &|_| {},
    )
    .unwrap();
    let names = curves.method_names();
    assert_eq!(
        names,
        [
            "task2morph",
            "task2morph-f",
            "diffhand",
            "diffhand-f",
            "schedule-p1"
        ]
    );
    for o in &curves.outcomes {
        let run = |m: &str| &o.runs[names.iter().position(|n| *n == m).unwrap()];
        // the guarantee: a two-start run ends at most at its controls-only start's loss, and
        // it holds both starts' episodes.
        for (two, f) in [
            ("task2morph", "task2morph-f"),
            ("schedule-p1", "diffhand-f"),
        ] {
            let (two, f) = (run(two), run(f));
            assert!(
                two.final_loss <= f.final_loss,
                "{} > {}",
                two.final_loss,
                f.final_loss
            );
            assert!(two.losses.len() > f.losses.len());
            assert!(two.kept_start.is_some());
            assert_eq!(two.p0, f.p0);
        }
        assert_eq!(run("schedule-p1").p0, [1.0; 9]);
        assert_eq!(run("task2morph").p0, n.predict(&o.features).unwrap());
    }
    // the summary: every pair with a paired interval around its mean and a win rate interval.
    let s = summarize(&curves);
    assert_eq!(s.pairs.len(), 10);
    assert_eq!(s.seed_role, "other");
    for p in &s.pairs {
        let d = &p.mean_difference;
        assert!(d.lo <= d.value && d.value <= d.hi, "{p:?}");
        assert!(p.a_wins.lo <= p.a_wins.value && p.a_wins.value <= p.a_wins.hi);
    }
    let p = s.pair("task2morph", "task2morph-f").unwrap();
    assert!(p.mean_difference.hi <= 0.0, "{p:?}");
    assert!(p.mean_difference_equal_episodes.is_some());
    let (_, files) = write_outputs(&dir, &curves, Formats::default()).unwrap();
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(md.contains("task2morph vs diffhand |"), "{md}");
    assert!(files.iter().any(|f| f.ends_with("summary.md")));
    // the scatter's runs are the curves' task2morph-f and diffhand-f runs.
    let scatter = run_experiment(
        &spec(ExperimentKind::Scatter, None),
        &n,
        "test-net",
        &tmp("two_starts_scatter"),
        false,
        &|_| {},
    )
    .unwrap();
    assert!(same(
        &task2morph::experiment::scatter_of(&curves).unwrap(),
        &scatter
    ));
}

/// The README's `experiment --object` line, up to `--out`, typed in the repository.
const README_OBJECT: [&str; 11] = [
    "experiment",
    "curves",
    "--scenario",
    "flip-box",
    "--tasks",
    "2",
    "--max-iter",
    "3",
    "--object",
    "assets/objects/hex_prism.obj",
    "--out",
];

#[test]
fn experiment_object_runs_every_task_on_the_hull_and_records_it() {
    use task2morph::experiment::run_task;
    let dir = tmp("object");
    let o = crate::common::bin()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(README_OBJECT)
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("object assets/objects/hex_prism.obj"), "{err}");
    let results = ExperimentResults::load(&dir.join("results.json")).unwrap();
    assert_eq!(
        results.object.as_deref(),
        Some("assets/objects/hex_prism.obj")
    );
    assert_eq!(results.outcomes.len(), 2);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["object"], "assets/objects/hex_prism.obj");
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        md.contains("convex hull of `assets/objects/hex_prism.obj`"),
        "{md}"
    );
    // the runs are the hull's: the same task without --object starts elsewhere, with it exactly
    // where the command's run did.
    let net = task2morph::net::bundled_model(Scenario::FlipBox)
        .unwrap()
        .unwrap();
    let mut s = ExperimentSpec::new(ExperimentKind::Curves, Scenario::FlipBox, 2, 3);
    s.max_iter = 3;
    s.methods = Some(vec![Method::DiffHand]);
    let plain = run_task(&s, &net, 0).unwrap();
    s.object =
        Some(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/objects/hex_prism.obj"));
    let hull = run_task(&s, &net, 0).unwrap();
    let dh = results
        .method_names()
        .iter()
        .position(|m| *m == "diffhand")
        .unwrap();
    assert_eq!(hull.runs[0].losses, results.outcomes[0].runs[dh].losses);
    assert_ne!(plain.runs[0].initial_loss, hull.runs[0].initial_loss);
    // a missing file and a scenario with no movable object are refused before any run.
    for (scenario, object, want) in [
        ("flip-box", "no_such.obj", "no_such.obj"),
        (
            "finger-reach",
            "assets/objects/hex_prism.obj",
            "no movable object",
        ),
    ] {
        let o = crate::common::bin()
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args([
                "experiment",
                "curves",
                "--scenario",
                scenario,
                "--tasks",
                "1",
            ])
            .args(["--object", object, "--out"])
            .arg(tmp("object_bad"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(err.contains(want), "{err}");
    }
}

#[test]
fn mapping_object_puts_the_ground_truth_on_the_hull() {
    use task2morph::experiment::FrozenSearch;
    use task2morph::experiment::{TRUTH_COLUMNS, truth_points, truth_points_in};
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tmp("mapping_object");
    let run = |extra: &[&str], dir: &std::path::Path| {
        crate::common::bin()
            .current_dir(root)
            .args(words("experiment mapping --scenario flip-box --feature c"))
            .args(["--points", "2", "--object", "assets/objects/hex_prism.obj"])
            .args(extra)
            .arg("--out")
            .arg(dir)
            .output()
            .unwrap()
    };
    let o = run(
        &["--truth", "2", "--truth-iters", "1", "--truth-steps", "1"],
        &dir,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("on the convex hull of assets/objects/hex_prism.obj"),
        "{err}"
    );
    // a row per value: the best frozen P, its loss never above the predicted P's or P = 1's.
    let csv = std::fs::read_to_string(dir.join("mapping_truth.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    let header = &rows[0];
    assert_eq!(header.len(), 1 + 9 + TRUTH_COLUMNS.len());
    assert_eq!((header[0], header[1]), ("c", "joint_1_width"));
    assert_eq!(header[10..], TRUTH_COLUMNS);
    assert_eq!(rows.len(), 3);
    for row in &rows[1..] {
        let num = |k: usize| row[k].parse::<f64>().unwrap();
        let (best, predicted, p1) = (num(10), num(11), num(12));
        assert!(best <= predicted && best <= p1, "{row:?}");
        assert!(["p1", "predicted"].contains(&row[13]), "{row:?}");
        assert!(num(14) >= 4.0, "episodes {row:?}");
    }
    assert!(err.contains("best frozen P at 2 values"), "{err}");
    // without --truth the object would change nothing: refused.
    // (into a fresh directory: the first run's files would be refused first, without --force)
    let o = run(&[], &tmp("mapping_object_no_truth"));
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--object changes only the ground truth"));
    // the hull's ground truth is not the box's.
    let net = task2morph::net::bundled_model(Scenario::FlipBox)
        .unwrap()
        .unwrap();
    let task = Scenario::FlipBox.default_task();
    let hull_scene = Scenario::FlipBox
        .scene()
        .unwrap()
        .with_object_mesh(&std::path::Path::new(root).join("assets/objects/hex_prism.obj"))
        .unwrap();
    let search = FrozenSearch {
        starts: 2,
        steps: 0,
        max_iter: 1,
    };
    let on_box = truth_points(&net, &task, 4, 2, &search).unwrap();
    let on_hull = truth_points_in(&net, &hull_scene, &task, 4, 2, &search).unwrap();
    assert_ne!(on_box[0].loss, on_hull[0].loss);
}

// docs/mapping.md, "A controls optimisation less dependent on its start".
#[test]
fn several_control_starts_keep_the_lowest_and_count_every_episode() {
    let n = net();
    let one = ExperimentSpec {
        tasks: 2,
        ..spec(ExperimentKind::Scatter, None)
    };
    let k1 = run_experiment(&one, &n, "test-net", &tmp("starts1"), false, &|_| {}).unwrap();
    // K = 1 is Fig. 5's protocol: no record of starts, nothing new in the file.
    let text = serde_json::to_string(&k1).unwrap();
    assert!(!text.contains("control_starts") && !text.contains("split_budget"));
    assert!(
        k1.outcomes
            .iter()
            .flat_map(|o| &o.runs)
            .all(|r| r.control_starts.is_none())
    );
    let two = ExperimentSpec {
        control_starts: 2,
        ..one.clone()
    };
    let k2 = run_experiment(&two, &n, "test-net", &tmp("starts2"), false, &|_| {}).unwrap();
    assert_eq!(k2.control_starts, 2);
    for (a, b) in k1.outcomes.iter().zip(&k2.outcomes) {
        for (r1, r2) in a.runs.iter().zip(&b.runs) {
            let s = r2.control_starts.as_ref().expect("a record of both starts");
            assert_eq!(s.losses.len(), 2);
            assert_eq!(s.max_iter, one.max_iter);
            // start 0 is the single-start run itself, bit for bit.
            assert_eq!(s.losses[0], r1.final_loss);
            assert_eq!(s.episodes[0], r1.losses.len() + r1.failed_episodes);
            assert_ne!(
                s.losses[0], s.losses[1],
                "the second start is another start"
            );
            let lowest = s.losses[0].min(s.losses[1]);
            assert_eq!(r2.final_loss, lowest);
            assert_eq!(s.losses[s.kept], lowest);
            assert_eq!(
                r2.losses.len() + r2.failed_episodes,
                s.episodes.iter().sum::<usize>(),
                "every start's episodes counted"
            );
            assert_eq!(&r2.losses[..r1.losses.len()], &r1.losses[..]);
        }
    }
    // the CSV says every start's loss, the start kept and the episodes; the summary says K.
    let dir = tmp("starts2_out");
    let (summary, _) = write_outputs(&dir, &k2, Formats::default()).unwrap();
    assert_eq!((summary.control_starts, summary.split_budget), (2, false));
    let csv = std::fs::read_to_string(dir.join("scatter.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with(
            "prediction_better,predicted_start0,predicted_start1,predicted_kept_start,\
             predicted_episodes,p_ones_start0,p_ones_start1,p_ones_kept_start,p_ones_episodes"
        ),
        "{header}"
    );
    let (s0, first) = (
        k2.outcomes[0].runs[0].control_starts.as_ref().unwrap(),
        csv.lines().nth(1).unwrap(),
    );
    assert!(
        first.contains(&format!(",{},{},{},", s0.losses[0], s0.losses[1], s0.kept)),
        "{first}"
    );
    // a split budget gives each start half the iterations.
    let split = ExperimentSpec {
        split_budget: true,
        ..two
    };
    let ks = run_experiment(&split, &n, "test-net", &tmp("starts2s"), false, &|_| {}).unwrap();
    assert!(ks.split_budget);
    let s = ks.outcomes[0].runs[1].control_starts.as_ref().unwrap();
    assert_eq!(s.max_iter, one.max_iter / 2);
    assert!(ks.outcomes[0].runs[1].iterations <= one.max_iter);
}

#[test]
fn bad_control_starts_are_refused_in_one_line() {
    for (flags, want) in [
        ("--control-starts 0", "--control-starts must be at least 1"),
        (
            "--control-starts 4 --split-budget --max-iter 3",
            "leaves none per start",
        ),
    ] {
        let out = tmp("bad_starts");
        let o = crate::common::bin()
            .args(words(&format!(
                "experiment scatter --scenario flip-box --tasks 1 --seed 1 --quiet {flags} --out {}",
                out.display()
            )))
            .output()
            .unwrap();
        assert!(!o.status.success(), "{flags}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(want), "{flags}: {err}");
    }
}
