//! The `cross` schedule (docs/mapping.md, "The cross schedule"): a `task2morph` run's joint start
//! begins from P = 1 while its controls-only start stays at the prediction. In an experiment its
//! run is exactly schedule-p1's joint start beside `task2morph-f`'s run, episode for episode (what
//! `docs/results/validation/race_starts.py` simulates it from); a design run starts its joint start
//! at P = 1 and never ends above its controls-only start; and the registry names the scenarios
//! that use it.

use std::ops::ControlFlow;

use task2morph::experiment::{
    ExperimentKind, ExperimentSpec, differing_identity, run_experiment, summarize, summary_markdown,
};
use task2morph::net::MorphNet;
use task2morph::task::{
    CONTINUE, CodesignOptions, ControlInit, EpisodeObserver, EpisodeRecord, Method, Scenario,
    StartEpisodes, Task, codesign_run,
};
use task2morph::train::StartProtection;

// a rotate-plank network whose predictions differ from P = 1.
fn net() -> MorphNet {
    crate::common::rotate_plank_net()
}

fn spec(schedule: &str, methods: &[Method]) -> ExperimentSpec {
    ExperimentSpec {
        max_iter: 6,
        start: StartProtection::from_schedule(schedule).unwrap(),
        methods: Some(methods.to_vec()),
        ..ExperimentSpec::new(ExperimentKind::Curves, Scenario::RotatePlank, 2, 5)
    }
}

// a0, b0, a1, b1, … (two starts side by side).
fn interleave(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 0..a.len().max(b.len()) {
        out.extend(a.get(i));
        out.extend(b.get(i));
    }
    out
}

#[test]
fn a_cross_run_is_schedule_p1s_joint_start_beside_task2morph_f_episode_for_episode() {
    let n = net();
    let dir = crate::common::scratch_dir("cross_schedule_experiment");
    let run = |spec: &ExperimentSpec, name: &str| {
        run_experiment(spec, &n, "test-net", &dir.join(name), false, &|_| {}).unwrap()
    };
    let cross = run(
        &spec("cross", &[Method::Task2Morph, Method::Task2MorphF]),
        "cross",
    );
    // schedule-p1's joint start alone: the protected schedule's schedule-p1 run.
    let joint = run(&spec("protected", &[Method::ScheduleP1]), "joint");
    for (o, j) in cross.outcomes.iter().zip(&joint.outcomes) {
        let (t2m, frozen, joint) = (&o.runs[0], &o.runs[1], &j.runs[0]);
        assert_eq!(
            (t2m.method.as_str(), frozen.method.as_str()),
            ("task2morph", "task2morph-f")
        );
        assert_eq!(t2m.losses, interleave(&joint.losses, &frozen.losses));
        assert_eq!(t2m.final_loss, joint.final_loss.min(frozen.final_loss));
        let kept = if frozen.final_loss < joint.final_loss {
            "controls-only"
        } else {
            "joint-from-p1"
        };
        assert_eq!(t2m.kept_start.as_deref(), Some(kept));
        // the run's P_start is the prediction, where its controls-only start is held.
        assert_eq!(t2m.p0, n.predict(&o.features).unwrap());
        assert_eq!(joint.p0, [1.0; 9]);
    }
    // an output directory of another schedule is another experiment; for frozen methods alone,
    // which follow no schedule, it is the same one.
    let mut other = cross.clone();
    other.start = StartProtection::from_schedule("two-starts").unwrap();
    assert_eq!(differing_identity(&other, &cross), ["schedule"]);
    let frozen = run(&spec("cross", &[Method::Task2MorphF]), "frozen");
    let mut other = frozen.clone();
    other.start = StartProtection::from_schedule("two-starts").unwrap();
    assert!(differing_identity(&other, &frozen).is_empty());
    // its summary says which schedule ran.
    let s = summarize(&cross);
    assert_eq!(s.schedule.as_deref(), Some("cross"));
    assert!(
        summary_markdown(&s).contains("ran the schedule `cross`"),
        "{}",
        summary_markdown(&s)
    );
}

#[test]
fn every_schedule_describes_itself_by_its_name_and_other_settings_beside_it() {
    for name in ["plain", "protected", "two-starts", "cross"] {
        assert_eq!(
            StartProtection::from_schedule(name).unwrap().describe(),
            name
        );
    }
    let mut unscaled = StartProtection::from_schedule("cross").unwrap();
    unscaled.morph_scale = 1.0;
    assert_eq!(
        unscaled.describe(),
        "cross (control phase 0, morph scale 1, protected iterations 50)"
    );
}

// every episode of both starts, as the run reports them at its end.
#[derive(Default)]
struct Starts(Option<StartEpisodes>);

impl EpisodeObserver for Starts {
    fn on_episode(&mut self, _: &Task, _: &EpisodeRecord<'_>) -> ControlFlow<()> {
        CONTINUE
    }
    fn on_starts(&mut self, starts: &StartEpisodes) {
        self.0 = Some(starts.clone());
    }
}

#[test]
fn a_cross_design_run_starts_its_joint_start_at_one_and_never_ends_above_its_controls_only_start() {
    let task = Task::new(Scenario::TurnWheel, &Scenario::TurnWheel.default_task()).unwrap();
    let p_start = [1.4, 0.8, 1.2, 0.9, 1.1, 1.3, 0.7, 1.0, 1.2];
    let mut options = CodesignOptions::new(Method::Task2Morph);
    options.lbfgsb.max_iter = 5;
    options.controls = ControlInit::Uniform(2);
    options.init_morph = Some(p_start);
    options.joint_from_one = true;
    let mut seen = Starts::default();
    let r = codesign_run(&task, &options, &mut seen).unwrap();
    let starts = seen.0.expect("a run of two starts reports them");
    let first = |name: &str| starts.episodes.iter().find(|e| e.start == name).unwrap();
    assert_eq!(first("joint-from-p1").morph, [1.0; 9]);
    assert!(
        starts
            .episodes
            .iter()
            .filter(|e| e.start == "controls-only")
            .all(|e| e.morph == p_start)
    );
    assert_eq!(r.init_morph, p_start);
    let names: Vec<&str> = r.starts.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["joint-from-p1", "controls-only"]);
    let controls_only = &r.starts[1];
    assert!(
        r.loss <= controls_only.loss,
        "{} > {}",
        r.loss,
        controls_only.loss
    );
    assert_eq!(r.loss, r.starts[0].loss.min(controls_only.loss));
    assert_eq!(r.episodes, r.starts[0].episodes + controls_only.episodes);
}

#[test]
fn the_registry_names_the_cross_scenarios_and_design_runs_follow_it() {
    for s in Scenario::ALL {
        let t2m = CodesignOptions::for_scenario(Method::Task2Morph, s);
        assert_eq!(t2m.joint_from_one, s.cross_schedule(), "{}", s.name());
        assert_eq!(
            StartProtection::for_scenario(s).joint_from_one,
            s.cross_schedule()
        );
        // the baselines never cross: diffhand has one start, its frozen methods none.
        for m in [Method::DiffHand, Method::DiffHandF, Method::Task2MorphF] {
            assert!(
                !CodesignOptions::for_scenario(m, s).joint_from_one,
                "{}",
                m.name()
            );
        }
    }
    let e = StartProtection::from_schedule("nope")
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("--schedule \"nope\": want plain, protected, two-starts or cross"),
        "{e}"
    );
}
