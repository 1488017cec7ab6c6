//! Writes a short synthetic design run to an `.rrd` file and reads it back with Rerun's own
//! decoder: the entity paths are present and there is one loss point per episode.

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;

use crate::common::words;
use rerun::StoreKind;
use rerun::external::arrow::array::Array as _;
use rerun::log::{Chunk, LogMsg};
use task2morph::morph::{ComponentLibrary, DesignBounds, finger_geometry};
use task2morph::record::attach_finger_meshes;
use task2morph::record::{EpisodeEntry, Recorder, paths, rollout_record_from_sim};
use task2morph::sim::{RecordOptions, simulate, testbeds::flip_box};

const EPISODES: u64 = 4;
const STEPS: usize = 25;

/// Per entity path: (rows with the episode timeline, rows with the sim_time timeline, static rows,
/// rows that carry mesh triangle indices).
type Counts = BTreeMap<String, (usize, usize, usize, usize)>;

// Decode every recording-store chunk of an .rrd file and count its rows per entity path.
fn read_counts(path: &std::path::Path) -> (Counts, usize) {
    let file = std::fs::File::open(path).expect("open rrd");
    let mut counts = Counts::new();
    let mut blueprint_chunks = 0;
    for msg in re_log_encoding::DecoderApp::decode_lazy(BufReader::new(file)) {
        let msg = msg.expect("decode message");
        if let LogMsg::ArrowMsg(store, arrow) = &msg {
            let chunk = Chunk::from_arrow_msg(arrow).expect("chunk from arrow");
            if store.kind() == StoreKind::Blueprint {
                blueprint_chunks += 1;
                continue;
            }
            let e = counts
                .entry(
                    chunk
                        .entity_path()
                        .to_string()
                        .trim_start_matches('/')
                        .to_string(),
                )
                .or_default();
            for column in chunk.components().0.values() {
                if column
                    .descriptor
                    .component
                    .as_str()
                    .contains("triangle_indices")
                {
                    e.3 += column.list_array.len() - column.list_array.null_count();
                }
            }
            let has = |name: &str| chunk.timelines().keys().any(|k| k.as_str() == name);
            if chunk.is_static() {
                e.2 += chunk.num_rows();
            } else {
                if has(paths::EPISODE_TIMELINE) {
                    e.0 += chunk.num_rows();
                }
                if has(paths::SIM_TIME_TIMELINE) {
                    e.1 += chunk.num_rows();
                }
            }
        }
    }
    (counts, blueprint_chunks)
}

#[test]
fn design_run_round_trips_through_rrd() {
    let dir = std::env::temp_dir().join(format!("task2morph_record_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.rrd");

    let lib = ComponentLibrary::default_library().unwrap();
    let bounds = DesignBounds::default();
    let terms_of = |e: u64| {
        vec![
            ("distance".to_string(), 1.0 / (1.0 + e as f64)),
            ("control".to_string(), 0.1 * e as f64),
        ]
    };

    let model = flip_box(19.5, 0.0, [4.0, 4.0, 9.0], 0.25).unwrap();
    let n = model.ndof;
    let controls: Vec<Vec<f64>> = (0..STEPS)
        .map(|_| vec![0.3, 0.0, 0.0, 0.2, 0.2, 0.2, 0.2])
        .collect();
    let rollout = simulate(
        &model,
        &vec![0.0; n],
        &vec![0.0; n],
        &controls,
        RecordOptions {
            contacts: true,
            ..Default::default()
        },
    )
    .unwrap();

    let num_bodies;
    {
        let mut rec = Recorder::save(&path).unwrap();
        let mut last = None;
        for e in 0..EPISODES {
            let p = [1.0 + 0.05 * e as f64; 9];
            let geometry = finger_geometry(&p, lib, &bounds).unwrap();
            let terms = terms_of(e);
            let loss = terms.iter().map(|t| t.1).sum();
            rec.log_episode(
                e,
                &EpisodeEntry {
                    loss,
                    terms: &terms,
                    morph: &p,
                    geometry: Some(&geometry),
                },
            )
            .unwrap();
            last = Some(geometry);
        }
        let geometry = last.unwrap();
        num_bodies = geometry.bodies.len();
        let mut record = rollout_record_from_sim(&model, &rollout, &[[15.0, 0.0, 5.0]]).unwrap();
        assert_eq!(record.num_states(), STEPS + 1);
        assert_eq!(record.objects.len(), 1, "the box is an object");
        assert_eq!(attach_finger_meshes(&mut record, &geometry), num_bodies);
        rec.log_best_rollout(EPISODES - 1, &record).unwrap();
        rec.flush().unwrap();
    }

    let (counts, blueprint_chunks) = read_counts(&path);
    assert!(
        blueprint_chunks > 0,
        "the layout is embedded in the recording"
    );
    let get = |p: &str| {
        *counts.get(p).unwrap_or_else(|| {
            panic!(
                "entity {p} missing; have {:?}",
                counts.keys().collect::<Vec<_>>()
            )
        })
    };

    // One loss point per episode, one series-name row.
    assert_eq!(get(paths::LOSS).0, EPISODES as usize);
    assert_eq!(get(paths::LOSS).2, 1);
    for name in ["distance", "control"] {
        assert_eq!(get(&paths::loss_term(name)).0, EPISODES as usize);
    }
    for k in 0..9 {
        assert_eq!(get(&paths::morph_param(k)).0, EPISODES as usize);
    }
    // The loss is not stamped with sim_time.
    assert_eq!(get(paths::LOSS).1, 0);

    // Finger design: a mesh and a cage per body per episode.
    let lib_names: BTreeSet<String> = counts
        .keys()
        .filter(|k| k.starts_with(&format!("{}/", paths::FINGER_MESHES)))
        .cloned()
        .collect();
    assert_eq!(lib_names.len(), num_bodies);
    for k in &lib_names {
        // a mesh is sent again only when P moved its vertices (P = 1 + 0.05 e moves the
        // phalanges and the tip, not the palm).
        let rows = get(k).0;
        if k.ends_with("tip") || k.ends_with("phalanx") {
            assert_eq!(rows, EPISODES as usize, "{k}");
        } else {
            assert!((1..=EPISODES as usize).contains(&rows), "{k}: {rows}");
        }
        // Deformation keeps the triangles: they are sent with the first episode only.
        assert_eq!(get(k).3, 1, "{k}: triangle indices sent {} times", get(k).3);
    }
    let cages = counts
        .keys()
        .filter(|k| k.starts_with(&format!("{}/", paths::CAGES)))
        .count();
    assert_eq!(cages, num_bodies);
    assert_eq!(get(paths::CAGE_HANDLES).0, EPISODES as usize);

    // Rollout over sim_time: one transform per step per link and object.
    let states = STEPS + 1;
    let link0 = paths::link(0, &model.links[0].name);
    assert_eq!(get(&link0).1, states);
    assert!(counts.contains_key(&format!("{link0}/mesh")));
    let object = counts
        .keys()
        .find(|k| k.starts_with(&format!("{}/", paths::OBJECTS)) && !k.ends_with("/box"))
        .expect("object entity")
        .clone();
    assert_eq!(get(&object).1, states);
    assert!(counts.contains_key(&format!("{object}/box")));
    assert_eq!(get(paths::TIP).1, states);
    assert!(get(paths::TIP_TRAIL).1 > 0);
    assert_eq!(get(paths::CONTACTS).1, states);
    assert_eq!(get(paths::CONTACT_FORCES).1, states);
    assert_eq!(get(paths::TARGETS).1, 1);
    assert_eq!(get(paths::GROUND).1, 1);

    // The layout file encodes and decodes as a blueprint store.
    let rbl = dir.join("layout.rbl");
    task2morph::record::write_layout(&rbl).unwrap();
    let file = std::fs::File::open(&rbl).unwrap();
    let mut kinds = BTreeSet::new();
    let mut msgs = 0;
    for msg in re_log_encoding::DecoderApp::decode_lazy(BufReader::new(file)) {
        let msg = msg.unwrap();
        kinds.insert(format!("{:?}", msg.store_id().kind()));
        msgs += 1;
    }
    assert!(msgs > 2);
    assert_eq!(kinds.into_iter().collect::<Vec<_>>(), vec!["Blueprint"]);

    std::fs::remove_dir_all(&dir).ok();
}

// Per entity path: mesh messages (rows with vertex positions) and vertices sent in them.
fn mesh_vertices(path: &std::path::Path) -> BTreeMap<String, (usize, usize)> {
    let file = std::fs::File::open(path).expect("open rrd");
    let mut out: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for msg in re_log_encoding::DecoderApp::decode_lazy(BufReader::new(file)) {
        if let LogMsg::ArrowMsg(_, arrow) = &msg.expect("decode message") {
            let chunk = Chunk::from_arrow_msg(arrow).expect("chunk from arrow");
            for column in chunk.components().0.values() {
                if column
                    .descriptor
                    .component
                    .as_str()
                    .contains("vertex_positions")
                {
                    let e = out
                        .entry(
                            chunk
                                .entity_path()
                                .to_string()
                                .trim_start_matches('/')
                                .into(),
                        )
                        .or_default();
                    e.0 += column.list_array.len() - column.list_array.null_count();
                    e.1 += column.list_array.values().len();
                }
            }
        }
    }
    out
}

// The README's `design --save` command, capped at a few iterations: the recording holds
// decimated display meshes (at most a third of each body's vertices), sends a mesh only when the
// design moved it, and stays small.
#[test]
fn a_design_recording_holds_display_meshes_and_stays_small() {
    let dir = std::env::temp_dir().join(format!("task2morph_rrd_size_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rrd = dir.join("run.rrd");
    let out = dir.join("result.json");
    let o = crate::common::bin()
        .args(words("design --scenario flip-box --task 15,0,5,5,5 --method diffhand --max-iter 8 --quiet --no-report --out"))
        .arg(&out)
        .arg("--save")
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let episodes = result["episodes"].as_u64().unwrap() as usize;
    assert!(episodes >= 8, "{episodes} episodes");

    let lib = ComponentLibrary::default_library().unwrap();
    let geometry = finger_geometry(&[1.0; 9], lib, &DesignBounds::default()).unwrap();
    let sent = mesh_vertices(&rrd);
    for (i, body) in geometry.bodies.iter().enumerate() {
        let path = paths::finger_mesh(i, body.spec.component);
        let (messages, vertices) = sent[&path];
        assert!(messages >= 1, "{path}: no mesh");
        // fewer mesh messages than episodes: only new bests that moved the design send one.
        assert!(
            messages < episodes,
            "{path}: {messages} meshes for {episodes} episodes"
        );
        let per_message = vertices as f64 / messages as f64;
        let full = body.mesh.positions.len() as f64;
        assert!(
            per_message <= full / 3.0,
            "{path}: {per_message} vertices per mesh, the full mesh has {full}"
        );
    }
    // 2.3 MB when written (12 episodes, two best rollouts; the 100-iteration run is 11.4 MB):
    // a short run is mostly the first meshes with their triangles and the rollouts.
    let bytes = std::fs::metadata(&rrd).unwrap().len();
    assert!(bytes <= 3_000_000, "{bytes} bytes for {episodes} episodes");
    std::fs::remove_dir_all(&dir).ok();
}

// The morphology series of a recording are named by the registry's parameter labels (what
// Rerun's time series view shows in its legend), one per parameter key.
#[test]
fn the_morphology_series_are_named_by_the_registrys_parameters() {
    use rerun::external::arrow::array::StringArray;
    use task2morph::morph::{NUM_PARAMS, PARAM_KEYS, param_label};
    let dir = std::env::temp_dir().join(format!("task2morph_series_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.rrd");
    {
        let mut rec = Recorder::save(&path).unwrap();
        let terms = vec![("distance".to_string(), 1.0)];
        let entry = EpisodeEntry {
            loss: 1.0,
            terms: &terms,
            morph: &[1.0; 9],
            geometry: None,
        };
        rec.log_episode(0, &entry).unwrap();
    }
    let file = std::fs::File::open(&path).unwrap();
    let mut names: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for msg in re_log_encoding::DecoderApp::decode_lazy(BufReader::new(file)) {
        if let LogMsg::ArrowMsg(_, arrow) = &msg.expect("decode message") {
            let chunk = Chunk::from_arrow_msg(arrow).expect("chunk from arrow");
            let entity = chunk.entity_path().to_string();
            for column in chunk.components().0.values() {
                let values = column.list_array.values();
                if let Some(s) = values.as_any().downcast_ref::<StringArray>()
                    && column.descriptor.component.as_str().contains("names")
                {
                    let e = names
                        .entry(entity.trim_start_matches('/').into())
                        .or_default();
                    e.extend(s.iter().flatten().map(str::to_string));
                }
            }
        }
    }
    assert_eq!(PARAM_KEYS.len(), NUM_PARAMS);
    for (k, key) in PARAM_KEYS.iter().enumerate() {
        let entity = format!("{}/{key}", paths::MORPH_PARAMS);
        assert_eq!(
            names.get(&entity),
            Some(&vec![param_label(k)]),
            "{entity}: {names:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
