//! "Record session" (issue 35 §1): a short studio session (a task drag, a short fine-tune, a
//! comparison, a mapping sweep with ground truth) recorded into one `.rrd` and read back with
//! Rerun's own decoder: the entities are there on the `studio` timeline, the layout is in the
//! file, and a mesh is sent only when it moved (never once per frame); an existing file is
//! refused. The size of a longer session: `studio_record_size`.

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use rerun::StoreKind;
use rerun::external::arrow::array::Array as _;
use rerun::log::{Chunk, LogMsg};
use task2morph::record::paths;
use task2morph::studio::StudioApp;
use task2morph::studio::StudioQueries;

/// What the file holds per entity path.
#[derive(Default, Debug)]
struct Entity {
    // rows on the studio timeline, rows without it (and not static).
    studio_rows: usize,
    untimed_rows: usize,
    // rows carrying mesh triangles; rows carrying vertex positions.
    triangle_rows: usize,
    vertex_rows: usize,
}

// every recording chunk of `path` by entity, and the number of blueprint chunks.
fn read(path: &std::path::Path) -> (BTreeMap<String, Entity>, usize) {
    let mut out: BTreeMap<String, Entity> = BTreeMap::new();
    let mut blueprint = 0;
    let file = std::fs::File::open(path).expect("the session file exists");
    for msg in re_log_encoding::DecoderApp::decode_lazy(BufReader::new(file)) {
        let LogMsg::ArrowMsg(store, arrow) = msg.expect("the session decodes to its end") else {
            continue;
        };
        if store.kind() == StoreKind::Blueprint {
            blueprint += 1;
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
        let name = chunk.entity_path().to_string();
        let e = out.entry(name.trim_start_matches('/').into()).or_default();
        let rows = |what: &str| {
            (chunk.components().0.values())
                .filter(|c| c.descriptor.component.as_str().contains(what))
                .map(|c| c.list_array.len() - c.list_array.null_count())
                .sum::<usize>()
        };
        e.triangle_rows += rows("triangle_indices");
        e.vertex_rows += rows("vertex_positions");
        let studio = (chunk.timelines().keys()).any(|k| k.as_str() == paths::STUDIO_TIMELINE);
        if studio {
            e.studio_rows += chunk.num_rows();
        } else if !chunk.is_static() {
            e.untimed_rows += chunk.num_rows();
        }
    }
    (out, blueprint)
}

// step frames until `done` (the workers keep requesting repaints).
fn step_until(h: &mut Harness<'static, StudioApp>, what: &str, done: impl Fn(&StudioApp) -> bool) {
    let t0 = std::time::Instant::now();
    while !done(h.state()) {
        assert!(t0.elapsed().as_secs() < 180, "timed out waiting for {what}");
        std::thread::sleep(std::time::Duration::from_millis(5));
        h.step();
    }
}

#[test]
fn a_recorded_session_holds_tasks_runs_compare_and_mapping_on_the_studio_timeline() {
    let dir = crate::common::scratch_dir("studio_record");
    let rrd = dir.join("session.rrd");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(|_cc| StudioApp::new().expect("the studio opens"));
    h.run();
    h.state_mut().start_recording(&rrd, false).unwrap();
    h.step();
    // a task drag: the box's hinge x over a few frames; the finger follows the prediction.
    for x in [14.0, 14.5, 15.0, 15.5, 16.0, 17.0] {
        h.get_by_role_and_label(Role::Slider, "box hinge x")
            .set_value_accesskit(x);
        h.step();
    }
    // the drag's last finger once it has stood still (the finger is logged at most every 3 s
    // of UI time while the design changes: 16 frames of 0.25 s), then frames that change
    // nothing send nothing.
    h.run_steps(16);
    let meshes = h.state().session_mesh_messages().unwrap();
    assert!(meshes > 0, "the finger's meshes are in the session");
    for _ in 0..10 {
        h.step();
    }
    assert_eq!(h.state().session_mesh_messages(), Some(meshes));
    // a short fine-tune, then a comparison at one iteration per arm.
    h.state_mut().settings_mut().max_iter = 2;
    h.get_by_role_and_label(Role::Button, "Fine-tune").click();
    step_until(&mut h, "the fine-tune", |a| {
        !a.progress().points.is_empty() && !a.progress().is_running()
    });
    h.state_mut().settings_mut().max_iter = 1;
    h.state_mut().start_compare();
    step_until(&mut h, "the comparison", |a| {
        a.compare().is_some_and(|c| !c.is_running())
    });
    // the Mapping view: its sweep, and a ground-truth point (one iteration per search: fast).
    {
        let t = h.state_mut().mapping_truth_mut();
        t.max_iter = Some(1);
        t.delay = 0.0;
    }
    h.get_by_label("Mapping").click();
    step_until(&mut h, "a ground-truth point", |a| {
        a.mapping_truth_entry().is_some_and(|e| e.count() >= 1)
    });
    h.step();
    // the toggle ends the session: the file is under its name, no part file is left.
    h.get_by_label("Record session").click();
    h.step();
    assert_eq!(h.state().recording(), None);
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
    assert_eq!(left.len(), 1, "{left:?}");
    let e = h.state_mut().start_recording(&rrd, false).unwrap_err();
    assert!(e.to_string().contains("already exists"), "{e}");

    let (entities, blueprint) = read(&rrd);
    let names: BTreeSet<&str> = entities.keys().map(String::as_str).collect();
    assert!(blueprint > 0, "the layout is in the file");
    for expected in [
        "task/flip-box",
        paths::PREDICTION_P,
        paths::PREDICTION_SPREAD,
        "morph/p/joint_1_width",
        paths::LOSS,
        paths::CONTACTS,
        paths::CONTACT_FORCES,
        paths::CAGE_HANDLES,
        paths::STUDIO_EVENTS,
        "compare/task2morph/loss/total",
        "compare/diffhand/loss/total",
        "compare/diffhand/world/scene/contacts",
        "mapping/sweep/joint_1_width",
        "mapping/band/joint_1_width",
        "mapping/truth/joint_1_width",
    ] {
        assert!(
            names.contains(expected),
            "{expected} missing from {names:?}"
        );
    }
    assert!(names.iter().any(|n| n.starts_with(paths::FINGER_MESHES)));
    for (name, e) in &entities {
        // everything is on the studio timeline (or static, as series names).
        assert_eq!(e.untimed_rows, 0, "{name} has rows off the studio timeline");
        // a mesh's triangles are sent once in the whole session, its vertices when it moved.
        assert!(
            e.triangle_rows <= 1,
            "{name}: triangles sent {} times",
            e.triangle_rows
        );
    }
    let finger_updates = (entities.iter())
        .filter(|(n, _)| n.starts_with(paths::FINGER_MESHES))
        .map(|(_, e)| e.vertex_rows)
        .max()
        .unwrap();
    let task_rows = entities["task/flip-box"].studio_rows;
    assert!(task_rows >= 6, "{task_rows} task changes logged");
    // the design view's mesh: at most once per task change and new best, far fewer than frames.
    assert!(
        finger_updates < 40,
        "{finger_updates} mesh messages for one body"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
