//! A recorded session's size stays bounded (issue 35 §1, "Size stays bounded"; docs/studio.md,
//! "Recording a session", "Size"): the demo tour, recorded from its start through its first
//! scenario's walk, fine-tune, playback and comparison into the second scenario's walk (a fixed
//! number of frames at kittest's 0.25 s of UI time each), writes at most [`SIZE_BOUND`] bytes,
//! holds both scenarios' entities, decodes to its end with Rerun's decoder and passes `rerun rrd
//! verify` (pip's rerun-sdk at the SDK's version: `T2M_RERUN`, the venv of `python/ci.sh`, or
//! `rerun` on PATH).

use std::collections::BTreeMap;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use crate::studio_demo::step_until;
use egui_kittest::Harness;
use rerun::log::{Chunk, LogMsg};
use task2morph::studio::demo::DemoPhase;
use task2morph::studio::{StudioMemory, StudioStart};
use task2morph::task::Scenario;

/// Frames of the second scenario's walk recorded (a third of its 12 s walk).
const SECOND_WALK_FRAMES: usize = 16;
/// The most bytes the session may take on disk: it took 25.0 and 26.1 MB before the session's
/// finger, runs and batching were bounded, 4.0 MB after (docs/studio.md, "Recording a session",
/// "Size").
const SIZE_BOUND: u64 = 6_000_000;

// the bytes of a chunk's data (Arrow, uncompressed; each column's slice only).
fn data_bytes(batch: &rerun::external::arrow::array::RecordBatch) -> usize {
    (batch.columns().iter())
        .map(|c| c.to_data().get_slice_memory_size().unwrap_or(0))
        .sum()
}

// decoded bytes (Arrow, uncompressed) per group of entity paths, and the entity paths.
fn bytes_by_group(path: &Path) -> (BTreeMap<String, usize>, Vec<String>) {
    let mut groups: BTreeMap<String, usize> = BTreeMap::new();
    let mut entities = Vec::new();
    let file = std::fs::File::open(path).expect("the session file exists");
    for msg in re_log_encoding::DecoderApp::decode_lazy(BufReader::new(file)) {
        let LogMsg::ArrowMsg(store, arrow) = msg.expect("the session decodes to its end") else {
            continue;
        };
        if store.kind() == rerun::StoreKind::Blueprint {
            *groups.entry("(blueprint)".into()).or_default() += data_bytes(&arrow.batch);
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
        let name = chunk.entity_path().to_string();
        let name = name.trim_start_matches('/').to_string();
        *groups.entry(group(&name)).or_default() += data_bytes(&arrow.batch);
        if !entities.contains(&name) {
            entities.push(name);
        }
    }
    (groups, entities)
}

// an entity path's group: a compare arm's prefix as `compare/*`, then three parts.
fn group(name: &str) -> String {
    let parts: Vec<&str> = name.split('/').collect();
    let (head, rest) = match parts.as_slice() {
        ["compare", _, rest @ ..] => ("compare/*/", rest),
        rest => ("", rest),
    };
    format!("{head}{}", rest[..rest.len().min(3)].join("/"))
}

// `rerun rrd verify` of `path` by the first `rerun` tool found, if any (its name returned).
fn rerun_verify(path: &Path) -> Option<String> {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/python-venv/bin/rerun");
    let tool = (std::env::var_os("T2M_RERUN").map(PathBuf::from))
        .or_else(|| venv.is_file().then_some(venv))
        .or_else(|| {
            let on_path = std::process::Command::new("rerun")
                .arg("--version")
                .output();
            on_path
                .is_ok_and(|o| o.status.success())
                .then(|| "rerun".into())
        })?;
    let out = std::process::Command::new(&tool)
        .args(["rrd", "verify"])
        .arg(path)
        .output()
        .expect("the rerun tool runs");
    assert!(
        out.status.success(),
        "rerun rrd verify: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(tool.display().to_string())
}

#[test]
fn a_recorded_demo_tour_through_two_scenarios_stays_within_its_size_bound() {
    let dir = crate::common::scratch_dir("studio_record_size");
    let rrd = dir.join("tour.rrd");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .build_eframe(|_cc| {
            StudioStart {
                demo: true,
                ..StudioStart::default()
            }
            .open(StudioMemory::default())
            .expect("the studio opens")
        });
    h.state_mut().start_recording(&rrd, false).unwrap();
    h.run_steps(2);
    let second = Scenario::ALL[1];
    step_until(&mut h, "the second scenario", |app| {
        app.scenario() == second && app.demo().is_some_and(|d| d.phase() == DemoPhase::Sweep)
    });
    h.run_steps(SECOND_WALK_FRAMES);
    h.state_mut().stop_recording();
    assert_eq!(h.state().recording(), None);
    let size = std::fs::metadata(&rrd).expect("the session file").len();
    let (groups, entities) = bytes_by_group(&rrd);
    let mut report: Vec<_> = groups.iter().collect();
    report.sort_by_key(|(_, b)| std::cmp::Reverse(**b));
    eprintln!("session: {size} bytes on disk; decoded bytes by entity group:");
    for (g, b) in &report {
        eprintln!("  {b:>10}  {g}");
    }
    for s in [Scenario::ALL[0], second] {
        let task = format!("task/{}", s.name());
        assert!(entities.contains(&task), "{task} missing from {entities:?}");
    }
    assert!(
        entities.iter().any(|e| e.starts_with("world/finger/mesh")),
        "the design view's meshes are in the file"
    );
    assert!(
        entities.iter().any(|e| e.starts_with("world/scene/links")),
        "the fine-tune's best rollout is in the file"
    );
    match rerun_verify(&rrd) {
        Some(tool) => eprintln!("{tool} rrd verify: ok"),
        None => eprintln!("no rerun tool (T2M_RERUN, python/ci.sh's venv, PATH): not verified"),
    }
    assert!(
        size <= SIZE_BOUND,
        "the session took {size} bytes, more than {SIZE_BOUND}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
