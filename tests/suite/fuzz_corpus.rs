//! The fuzzers' committed corpora (`fuzz/corpus/TARGET`, docs/testing.md "Fuzzing") replayed
//! through the same parsers in the normal suite, which CI runs and the fuzzer does not: no input
//! panics, and every refusal is one line naming the file.

use std::path::Path;

use task2morph::cli::ResultFile;
use task2morph::experiment::ExperimentResults;
use task2morph::morph::load_obj_str;
use task2morph::morph::parse_contacts;
use task2morph::morph::{Cage, Component, ComponentLibrary};
use task2morph::net::MorphNet;
use task2morph::task::ObjectMesh;
use task2morph::task::parse_controls;
use task2morph::task::{Scenario, Task};
use task2morph::train::{parse_checkpoint, parse_training_log};

// the UTF-8 inputs of one target's corpus.
fn corpus(target: &str) -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut inputs: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| std::fs::read(e.unwrap().path()).ok())
        .filter_map(|b| String::from_utf8(b).ok())
        .collect();
    inputs.sort();
    assert!(!inputs.is_empty(), "{} is empty", dir.display());
    inputs
}

// a refusal: one line that names the file `name`.
fn one_line<E: std::fmt::Display>(r: Result<impl Sized, E>, name: &str, input: &str) {
    if let Err(e) = r {
        let msg = e.to_string();
        assert!(
            !msg.contains('\n') && msg.contains(name),
            "{msg:?} for input {input:?}"
        );
    }
}

#[test]
fn the_scene_corpus_parses_or_is_refused_in_one_line() {
    for text in corpus("scene_ron") {
        for s in Scenario::ALL {
            let r = s.parse_scene(&text, "fuzz.ron");
            if let Ok(scene) = &r {
                let _ = Task::with_scene_extrapolating(s, scene.clone(), &s.default_task());
            }
            one_line(r, "fuzz.ron", &text);
        }
    }
}

#[test]
fn the_mesh_corpus_parses_or_is_refused_in_one_line() {
    let path = Path::new("fuzz.obj");
    let tip = ComponentLibrary::default_library()
        .unwrap()
        .get("tip")
        .unwrap();
    for text in corpus("obj_mesh") {
        one_line(ObjectMesh::parse(path, &text), "fuzz.obj", &text);
        one_line(Cage::parse(path, &text), "fuzz.obj", &text);
        one_line(parse_contacts(path, &text, &tip.mesh), "fuzz.obj", &text);
        if let Ok(mesh) = load_obj_str("fuzz.obj", &text) {
            let contacts = parse_contacts(path, "1\n0\n", &mesh).unwrap_or_default();
            let _ = Component::new("tip", mesh, tip.cage.clone(), contacts, path);
        }
    }
}

#[test]
fn the_model_checkpoint_result_controls_and_log_corpora_parse_or_are_refused_in_one_line() {
    for text in corpus("model_json") {
        for s in Scenario::ALL {
            let r = MorphNet::from_json(&text, "fuzz.json", Some(s));
            if let Ok(net) = &r {
                let _ = net.predict(&s.default_task());
            }
            one_line(r, "fuzz.json", &text);
        }
    }
    for text in corpus("checkpoint") {
        one_line(
            parse_checkpoint(&text, "fuzz/checkpoint.json", None),
            "fuzz/checkpoint.json",
            &text,
        );
    }
    for (target, parse) in [
        (
            "result_file",
            (|t: &str| {
                one_line(ResultFile::parse(t, "fuzz.json"), "fuzz.json", t);
                one_line(ExperimentResults::parse(t, "fuzz.json"), "fuzz.json", t);
            }) as fn(&str),
        ),
        ("controls", |t: &str| {
            for n in [0, 1, 3, 4, 150] {
                one_line(parse_controls(Path::new("fuzz.json"), t, n), "fuzz.json", t);
            }
        }),
        ("training_log", |t: &str| {
            for s in Scenario::ALL {
                one_line(parse_training_log(t, "fuzz.csv", s), "fuzz.csv", t);
            }
        }),
    ] {
        for text in corpus(target) {
            parse(&text);
        }
    }
}

// Found by replaying the result_file corpus: a JSON key holding an escaped newline made serde's
// "unknown field" message two lines. Every JSON parser now escapes it.
#[test]
fn an_unknown_key_with_a_newline_is_refused_in_one_line() {
    let text = "{\n \"sc\\naio\"ip-\nds\n";
    one_line(
        ExperimentResults::parse(text, "fuzz.json"),
        "fuzz.json",
        text,
    );
    let key = "{\"format\\n\": 1}";
    one_line(ExperimentResults::parse(key, "fuzz.json"), "fuzz.json", key);
    one_line(
        MorphNet::from_json(key, "fuzz.json", None),
        "fuzz.json",
        key,
    );
    one_line(
        parse_checkpoint(key, "fuzz/checkpoint.json", None),
        "fuzz/checkpoint.json",
        key,
    );
    let ron = "Scene(\n na\\nme: 1)";
    one_line(
        Scenario::FlipBox.parse_scene(ron, "fuzz.ron"),
        "fuzz.ron",
        ron,
    );
    let e = ExperimentResults::parse(key, "fuzz.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("format\\n"), "{e}");
}
