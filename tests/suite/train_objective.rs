//! The objective recipe (`train --recipe objective`, docs/mapping.md "The objective recipe"):
//! every task's target is judged by the controls-only outcome it is trained for, so no target is
//! worse than the prediction it replaces or than P = 1 on that task; a seed gives one model bit
//! for bit, threads or not, and a run resumes at a round boundary to the same model.

use task2morph::task::{
    CodesignOptions, ControlInit, Method, NoObserver, Scenario, Task, codesign,
};
use task2morph::train::{
    TaskStream, TrainOptions, Trainer, control_start, judging_starts, load_checkpoint, sample_task,
    save_checkpoint,
};

// 4 flip-box tasks in rounds of 2, controls-only runs of 3 iterations, short refits.
fn short_objective() -> TrainOptions {
    let mut o = TrainOptions::objective(Scenario::FlipBox);
    o.tasks = 4;
    o.capacity = 4;
    o.seed = 5;
    o.max_iter = 3;
    let ob = o.objective.as_mut().unwrap();
    ob.round = 2;
    ob.round_epochs = 5;
    ob.fit.max_epochs = 30;
    ob.fit.patience = 10;
    o
}

fn run(o: &TrainOptions) -> Trainer {
    finish(Trainer::new(o.clone()).unwrap())
}

fn finish(mut t: Trainer) -> Trainer {
    while !t.is_done() {
        t.step().unwrap();
    }
    t
}

// `t` checkpointed into scratch directory `name`, loaded back with the settings `o` and run to
// its end.
fn resumed(name: &str, t: &Trainer, o: &TrainOptions) -> Trainer {
    let dir = crate::common::scratch_dir(name);
    save_checkpoint(&dir, t).unwrap();
    finish(load_checkpoint(&dir, Some(o)).unwrap())
}

// the controls-only outcome at P = 1 of training task `i` (what `diffhand-f` reaches there).
fn outcome_at_p1(o: &TrainOptions, i: usize) -> f64 {
    let features = sample_task(Scenario::FlipBox, o.seed, TaskStream::Train, i);
    let task = Task::new(Scenario::FlipBox, &features).unwrap();
    let mut c = CodesignOptions::new(Method::DiffHandF);
    c.controls = control_start(o.seed, TaskStream::Train, i);
    c.lbfgsb.max_iter = o.max_iter;
    codesign(&task, &c, &mut NoObserver).unwrap().loss
}

#[test]
fn objective_targets_never_lose_to_the_prediction_or_p1_and_the_run_reproduces() {
    let o = short_objective();
    let bundled = task2morph::net::bundled_model(Scenario::FlipBox)
        .unwrap()
        .unwrap();
    let a = run(&o);
    assert_eq!(a.log.len(), 4);
    assert_eq!(a.fits.len(), 2, "one refit per round");
    for row in &a.log {
        assert!(
            row.final_loss <= row.first_loss,
            "task {}: target {} above its prediction's {}",
            row.task,
            row.final_loss,
            row.first_loss
        );
        let p1 = outcome_at_p1(&o, row.task);
        assert!(
            row.final_loss <= p1,
            "task {}: target {} above P = 1's {p1}",
            row.task,
            row.final_loss
        );
    }
    // the warm start moved, and the predictions before each task were the network's.
    assert_ne!(a.net.to_json(), bundled.to_json());
    let f0 = sample_task(Scenario::FlipBox, o.seed, TaskStream::Train, 0);
    assert_eq!(a.log[0].p0, bundled.predict(&f0).unwrap());
    // one thread or two: the same model file.
    let b = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(&o));
    assert_eq!(a.net.to_json(), b.net.to_json(), "same seed, same model");
    // checkpointed after its first round, it resumes to the same model.
    let mut t = Trainer::new(o.clone()).unwrap();
    t.step().unwrap();
    assert_eq!(t.next_task, 2);
    let back = resumed("train_objective_resume", &t, &o);
    assert_eq!(back.net.to_json(), a.net.to_json());
    assert_eq!(back.log, a.log);
}

#[test]
fn objective_settings_are_checked_and_named() {
    let mut o = short_objective();
    o.objective.as_mut().unwrap().trust = f64::NAN;
    assert!(o.check().unwrap_err().to_string().contains("--trust"));
    let mut o = short_objective();
    o.objective.as_mut().unwrap().round = 0;
    assert!(o.check().unwrap_err().to_string().contains("--round"));
    assert_eq!(short_objective().recipe_name(), "objective");
    assert_eq!(
        TrainOptions::recipe(Scenario::FlipBox, "objective").unwrap(),
        TrainOptions::objective(Scenario::FlipBox)
    );
}

// the controls-only final loss of training task `i` at `p` from `controls`.
fn outcome_at(o: &TrainOptions, i: usize, p: [f64; 9], controls: ControlInit) -> f64 {
    let features = sample_task(Scenario::FlipBox, o.seed, TaskStream::Train, i);
    let task = Task::new(Scenario::FlipBox, &features).unwrap();
    let mut c = CodesignOptions::new(Method::Task2MorphF);
    c.init_morph = Some(p);
    c.controls = controls;
    c.lbfgsb.max_iter = o.max_iter;
    codesign(&task, &c, &mut NoObserver).unwrap().loss
}

// docs/mapping.md, "Targets judged over several control starts".
#[test]
fn judged_over_several_starts_a_candidate_is_the_mean_of_its_runs() {
    let mut o = short_objective();
    o.tasks = 2;
    o.capacity = 2;
    let starts = judging_starts(o.seed, 0, 1);
    assert_eq!(starts, vec![control_start(o.seed, TaskStream::Train, 0)]);
    let one = run(&o);
    let p0 = one.log[0].p0;
    // one start: the prediction's loss is its run from the task's own control start.
    assert_eq!(
        one.log[0].first_loss,
        outcome_at(&o, 0, p0, starts[0].clone())
    );
    o.objective.as_mut().unwrap().judge_starts = 2;
    let two = run(&o);
    let starts = judging_starts(o.seed, 0, 2);
    assert_eq!(starts.len(), 2);
    assert_ne!(starts[0], starts[1]);
    let mean =
        0.5 * (outcome_at(&o, 0, p0, starts[0].clone()) + outcome_at(&o, 0, p0, starts[1].clone()));
    assert_eq!(two.log[0].p0, p0);
    assert!(
        (two.log[0].first_loss - mean).abs() <= 1e-12 * mean.abs(),
        "{} vs {mean}",
        two.log[0].first_loss
    );
    for row in &two.log {
        assert!(row.final_loss <= row.first_loss, "task {}", row.task);
        assert!(
            row.episodes > one.log[row.task].episodes,
            "both starts' episodes counted"
        );
    }
    o.objective.as_mut().unwrap().judge_starts = 0;
    assert!(
        o.check()
            .unwrap_err()
            .to_string()
            .contains("--judge-starts")
    );
}

// docs/mapping.md, "Several passes": a later pass judges every task again from the refitted
// network and keeps the task's best target, so a task's target never rises from pass to pass.
#[test]
fn a_later_pass_rejudges_every_task_and_keeps_its_best_target() {
    let one = short_objective();
    let mut o = one.clone();
    o.objective.as_mut().unwrap().passes = 2;
    assert_eq!(o.judged_tasks(), 8);
    let a = run(&o);
    assert_eq!(a.log.len(), 8);
    assert_eq!(
        a.fits.len(),
        4,
        "one refit per round, rounds never span passes"
    );
    // the first pass is the one-pass run's, row for row, and its model after the pass.
    let first_pass = run(&one);
    assert_eq!(a.log[..4], first_pass.log[..]);
    assert_eq!(a.fits[..2], first_pass.fits[..]);
    for (k, row) in a.log.iter().enumerate().skip(4) {
        let before = &a.log[k - 4];
        assert_eq!(row.task, before.task, "pass 2 visits the tasks in order");
        assert!(row.final_loss <= before.final_loss, "task {}", row.task);
        assert!(row.final_loss <= row.first_loss, "task {}", row.task);
    }
    // the buffer holds each task once, at its best target.
    let rows: Vec<_> = a.buffer.rows().collect();
    assert_eq!(rows.len(), 4);
    for (i, e) in rows.iter().enumerate() {
        assert_eq!(e.morph, a.log[i + 4].morph, "task {i}");
    }
    // stopped inside the second pass, it resumes to the same model.
    let mut t = Trainer::new(o.clone()).unwrap();
    for _ in 0..3 {
        t.step().unwrap();
    }
    assert_eq!(t.next_task, 6);
    let back = resumed("train_objective_passes_resume", &t, &o);
    assert_eq!(back.net.to_json(), a.net.to_json());
    assert_eq!(back.log, a.log);
    // a finished one-pass run goes on for a second pass, to the same model.
    let dir = crate::common::scratch_dir("train_objective_more_passes");
    save_checkpoint(&dir, &run(&one)).unwrap();
    let more = load_checkpoint(&dir, Some(&o)).unwrap();
    assert_eq!(more.options, o);
    let more = finish(more);
    assert_eq!(more.net.to_json(), a.net.to_json());
    // but not with other settings changed beside it.
    let mut other = o.clone();
    other.objective.as_mut().unwrap().trust = 0.25;
    let err = load_checkpoint(&dir, Some(&other)).unwrap_err().to_string();
    assert!(err.contains("another run"), "{err}");
    // several passes need a buffer holding every task; no pass is refused.
    let mut small = o.clone();
    small.capacity = 3;
    assert!(small.check().unwrap_err().to_string().contains("--passes"));
    o.objective.as_mut().unwrap().passes = 0;
    assert!(o.check().unwrap_err().to_string().contains("--passes"));
}

// `train --warm-start FILE`: the objective recipe starts from a model file instead of the
// bundled model, and the trained model names the file it started from.
#[test]
fn the_objective_recipe_starts_from_the_model_file_it_is_given() {
    let mut o = short_objective();
    o.tasks = 2;
    o.capacity = 2;
    let bundled = run(&o);
    let warm = bundled
        .net
        .provenance
        .warm_start
        .clone()
        .expect("the warm start is named");
    assert!(
        warm.starts_with("bundled:flip_box.json (fnv1a64:"),
        "{warm}"
    );
    // a model file (here: the run's own result) is a different start, so a different model.
    let dir = crate::common::scratch_dir("train_objective_warm_start");
    let file = dir.join("start.json");
    bundled.net.save(&file).unwrap();
    o.warm_start = Some(file.clone());
    let from_file = run(&o);
    let f0 = sample_task(Scenario::FlipBox, o.seed, TaskStream::Train, 0);
    assert_eq!(from_file.log[0].p0, bundled.net.predict(&f0).unwrap());
    let named = from_file.net.provenance.warm_start.clone().unwrap();
    assert!(named.starts_with(&file.display().to_string()), "{named}");
    assert!(from_file.net.provenance.logs.is_empty());
    // a missing file or another scenario's model is one clear error.
    o.warm_start = Some(dir.join("missing.json"));
    let err = Trainer::new(o.clone()).unwrap_err().to_string();
    assert!(err.contains("missing.json"), "{err}");
    let mut wrong = o.clone();
    wrong.scenario = Scenario::TurnWheel.name().to_string();
    wrong.warm_start = Some(file.clone());
    let err = Trainer::new(wrong).unwrap_err().to_string();
    assert!(err.contains("start.json"), "{err}");
    // the other recipes have no warm start.
    let mut paper = TrainOptions::paper(Scenario::FlipBox);
    paper.warm_start = Some(file);
    assert!(
        paper
            .check()
            .unwrap_err()
            .to_string()
            .contains("--warm-start")
    );
}
