//! Bad input, generated: scene files, OBJ meshes, component asset files (cages, contacts) and
//! controls files, each parser fed at least 10,000 cases (random bytes, text in the format's
//! alphabet, truncated valid files, valid files with one number mutated). None may panic
//! (proptest fails a case that panics); every error names the file and, where the format has
//! lines, a line. Seeds are fixed, so every run sees the same cases.

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use task2morph::morph::parse_contacts;
use task2morph::morph::{Cage, CageDims, TriMesh};
use task2morph::morph::{load_obj_str, obj_string};
use task2morph::task::parse_controls;
use task2morph::task::{ControlInit, Scenario, Scene, Task};

/// The file name that every error must carry.
const FILE: &str = "user/bad_input.file";

// proptest settings: `cases` cases from a fixed seed, nothing written to disk.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x7a5c_2d0f),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

// the line number in an error's "(line N" part, if any.
fn line_of(message: &str) -> Option<usize> {
    let rest = &message[message.find("(line ")? + 6..];
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

// asserts that an error names FILE and a line >= 1 (`need_line`) or any line.
fn assert_named(message: &str, need_line: bool) -> Result<(), TestCaseError> {
    prop_assert!(
        message.contains(FILE),
        "error does not name the file: {message}"
    );
    if need_line {
        let line = line_of(message);
        prop_assert!(
            line.is_some_and(|l| l >= 1),
            "error names no line: {message}"
        );
    }
    Ok(())
}

// byte offsets and lengths of the number literals of `text` (not parts of names).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'));
        if !starts {
            i += 1;
            continue;
        }
        let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
        let mut j = i;
        while j < b.len()
            && (b[j].is_ascii_digit()
                || b[j] == b'.'
                || ((b[j] == b'e' || b[j] == b'E') && j + 1 < b.len())
                || ((b[j] == b'-' || b[j] == b'+') && (b[j - 1] == b'e' || b[j - 1] == b'E')))
        {
            j += 1;
        }
        spans.push((start, j - start));
        i = j;
    }
    spans
}

// `text` with the `pick`-th number literal (modulo their count) replaced by `value`.
fn mutate(text: &str, pick: usize, value: &str) -> String {
    let spans = number_spans(text);
    let (start, len) = spans[pick % spans.len()];
    format!("{}{value}{}", &text[..start], &text[start + len..])
}

// the prefix of `text` with `keep` (modulo `limit`) bytes, at a char boundary.
fn truncated(text: &str, keep: usize, limit: usize) -> &str {
    let mut k = keep % limit.max(1);
    while !text.is_char_boundary(k) {
        k -= 1;
    }
    &text[..k]
}

/// Replacement values for a number: non-finite, zero, negative, huge, malformed.
const MUTANTS: [&str; 14] = [
    "NaN",
    "inf",
    "-inf",
    "0",
    "0.0",
    "-1",
    "-0.5",
    "-1e3",
    "1e300",
    "-1e300",
    "1e999",
    "99999999999999999999999",
    "1.2.3",
    "",
];

// the three scenarios with their embedded scene text.
fn scenes() -> Vec<(Scenario, &'static str)> {
    Scenario::ALL.iter().map(|&s| (s, s.scene_text())).collect()
}

// parse a scene as FILE for scenario `s`, checking the error (with its line) or, for a scene
// that parses, building the task must not panic either.
fn check_scene(s: Scenario, text: &str, build: bool) -> Result<(), TestCaseError> {
    match Scene::parse(text, FILE, &s.feature_names()) {
        Err(e) => assert_named(&e.to_string(), true),
        Ok(scene) => {
            if build {
                let _ = Task::with_scene(s, scene, &s.default_task());
            }
            Ok(())
        }
    }
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn scene_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..600), k in 0..3usize) {
        let text = String::from_utf8_lossy(&bytes);
        check_scene(Scenario::ALL[k], &text, false)?;
    }

    #[test]
    fn scene_mutated_number(k in 0..3usize, pick in any::<usize>(), m in 0..MUTANTS.len()) {
        let (s, text) = scenes()[k];
        let bad = mutate(text, pick, MUTANTS[m]);
        check_scene(s, &bad, pick % 8 == 0)?;
    }
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn scene_format_alphabet(
        chars in prop::collection::vec(prop::sample::select(
            "()[]{}:,\"'0123456789.-+eE _abcdfhinoprstuxyzABNSG/\n".chars().collect::<Vec<_>>()
        ), 0..400),
        k in 0..3usize,
    ) {
        let text: String = chars.into_iter().collect();
        check_scene(Scenario::ALL[k], &text, false)?;
    }

    #[test]
    fn scene_truncated(k in 0..3usize, keep in any::<usize>()) {
        let (s, text) = scenes()[k];
        // cut before the closing parenthesis of the scene: never a whole file.
        let end = text.rfind(')').unwrap();
        let cut = truncated(text, keep, end);
        let e = Scene::parse(cut, FILE, &s.feature_names()).unwrap_err();
        assert_named(&e.to_string(), true)?;
    }
}

// ---- OBJ meshes ----

// a small closed outward-oriented mesh as OBJ text: the palm cage (14 vertices, 24 triangles).
fn small_obj() -> String {
    let cage = Cage::from_dims(&CageDims::new(1.6, 3.24, 1.6, 3.24, 0.7));
    obj_string(&cage.mesh(), "the palm cage")
}

// load OBJ text as FILE; an error names the file, a loaded mesh may be checked for closedness
// (which must answer, not panic).
fn check_obj(text: &str) -> Result<Option<TriMesh>, TestCaseError> {
    match load_obj_str(FILE, text) {
        Err(e) => {
            let message = e.to_string();
            assert_named(&message, false)?;
            Ok(None)
        }
        Ok(m) => {
            prop_assert!(!m.triangles.is_empty());
            if let Err(e) = m.volume(FILE) {
                assert_named(&e.to_string(), false)?;
            }
            Ok(Some(m))
        }
    }
}

// one OBJ line from a `v`/`f` alphabet with bad numbers and indices.
fn obj_line() -> impl Strategy<Value = String> {
    let number = prop::sample::select(vec![
        "0", "1", "-1", "0.5", "2.5", "nan", "inf", "-inf", "1e308", "x", "1e999", "",
    ]);
    let index = -20i64..24;
    prop_oneof![
        prop::collection::vec(number, 0..5).prop_map(|v| format!("v {}", v.join(" "))),
        prop::collection::vec((index, 0..3u8), 0..6).prop_map(|v| {
            let corners: Vec<String> = v
                .into_iter()
                .map(|(i, form)| match form {
                    0 => i.to_string(),
                    1 => format!("{i}/1"),
                    _ => format!("{i}//{i}"),
                })
                .collect();
            format!("f {}", corners.join(" "))
        }),
        Just("vn 0 0 1".to_string()),
        Just("o part".to_string()),
        Just("# comment".to_string()),
        Just(String::new()),
    ]
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn obj_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        check_obj(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn obj_random_lines(lines in prop::collection::vec(obj_line(), 0..40)) {
        check_obj(&lines.join("\n"))?;
    }
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn obj_truncated(keep in any::<usize>()) {
        let text = small_obj();
        let full = load_obj_str(FILE, &text).unwrap();
        // cut inside the face list or earlier: a cut mesh is an error or an open mesh.
        let last_face = text.rfind("\nf ").unwrap();
        let cut = truncated(&text, keep, last_face);
        if let Some(m) = check_obj(cut)? {
            prop_assert!(m.triangles.len() < full.triangles.len());
            prop_assert!(m.volume(FILE).is_err(), "a truncated mesh passed as closed");
        }
    }

    #[test]
    fn obj_mutated_number(pick in any::<usize>(), m in 0..MUTANTS.len()) {
        let bad = mutate(&small_obj(), pick, MUTANTS[m]);
        check_obj(&bad)?;
    }
}

// ---- component asset files: cages and contacts ----

// the rest cage of the palm as cage-file text.
fn cage_text() -> String {
    Cage::from_dims(&CageDims::new(1.6, 3.24, 1.6, 3.24, 0.7)).to_text()
}

// a contacts file against `small_mesh` (indices with coordinates, one bare index).
fn contacts_text(mesh: &TriMesh) -> String {
    let mut s = String::from("4\n");
    for i in [0usize, 3, 7] {
        let p = mesh.positions[i];
        s.push_str(&format!("{i} {} {} {}\n", p[0], p[1], p[2]));
    }
    s.push_str("13\n");
    s
}

// the mesh that contact files refer to.
fn small_mesh() -> TriMesh {
    load_obj_str("small.obj", &small_obj()).unwrap()
}

// parse a cage file as FILE: an error names the file and its line (or the whole file, line 0).
fn check_cage(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = Cage::parse(Path::new(FILE), text) {
        let message = e.to_string();
        assert_named(&message, false)?;
        prop_assert!(line_of(&message).is_some(), "{message}");
    }
    Ok(())
}

// parse a contacts file as FILE; every index returned is a vertex of the mesh.
fn check_contacts(text: &str, mesh: &TriMesh) -> Result<(), TestCaseError> {
    match parse_contacts(Path::new(FILE), text, mesh) {
        Err(e) => {
            let message = e.to_string();
            assert_named(&message, false)?;
            prop_assert!(line_of(&message).is_some(), "{message}");
        }
        Ok(idx) => {
            prop_assert!(idx.iter().all(|&i| (i as usize) < mesh.num_vertices()));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(1500))]

    #[test]
    fn cage_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_cage(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn cage_truncated(keep in any::<usize>()) {
        let text = cage_text();
        let cut = truncated(&text, keep, text.trim_end().len());
        let e = Cage::parse(Path::new(FILE), cut).unwrap_err().to_string();
        assert_named(&e, false)?;
    }

    #[test]
    fn cage_mutated_number(pick in any::<usize>(), m in 0..MUTANTS.len()) {
        check_cage(&mutate(&cage_text(), pick, MUTANTS[m]))?;
    }

    #[test]
    fn contacts_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_contacts(&String::from_utf8_lossy(&bytes), &small_mesh())?;
    }

    #[test]
    fn contacts_truncated(keep in any::<usize>()) {
        let mesh = small_mesh();
        let text = contacts_text(&mesh);
        check_contacts(truncated(&text, keep, text.len()), &mesh)?;
    }

    #[test]
    fn contacts_mutated_number(pick in any::<usize>(), m in 0..MUTANTS.len()) {
        let mesh = small_mesh();
        check_contacts(&mutate(&contacts_text(&mesh), pick, MUTANTS[m]), &mesh)?;
    }

    #[test]
    fn contacts_format_alphabet(
        chars in prop::collection::vec(prop::sample::select(
            "0123456789 .-e\n#x".chars().collect::<Vec<_>>()
        ), 0..200),
    ) {
        let text: String = chars.into_iter().collect();
        check_contacts(&text, &small_mesh())?;
    }
}

// ---- controls files ----

/// Length of the control vectors of the controls cases.
const CONTROLS: usize = 6;

// parse a controls file as FILE: an error names the file; accepted controls are in [-1, 1].
fn check_controls(text: &str) -> Result<(), TestCaseError> {
    match parse_controls(Path::new(FILE), text, CONTROLS) {
        Err(e) => assert_named(&e.to_string(), false),
        Ok(a) => {
            prop_assert_eq!(a.len(), CONTROLS);
            prop_assert!(a.iter().all(|x| x.is_finite() && x.abs() <= 1.0));
            Ok(())
        }
    }
}

proptest! {
    #![proptest_config(config(2500))]

    #[test]
    fn controls_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        check_controls(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn controls_random_arrays(
        v in prop::collection::vec(prop::sample::select(vec![
            "0", "0.5", "-1", "1", "1.5", "-2", "NaN", "1e999", "\"x\"", "null", "[]",
        ]), 0..10),
    ) {
        check_controls(&format!("[{}]", v.join(", ")))?;
    }

    #[test]
    fn controls_mutated_number(pick in any::<usize>(), m in 0..MUTANTS.len(), keep in any::<usize>()) {
        let text = "[0.1, -0.2, 0.3, -0.4, 0.5, -0.6]";
        check_controls(&mutate(text, pick, MUTANTS[m]))?;
        // and a cut file: never a whole array.
        let e = parse_controls(Path::new(FILE), truncated(text, keep, text.len() - 1), CONTROLS)
            .unwrap_err()
            .to_string();
        assert_named(&e, false)?;
    }

    #[test]
    fn control_init_any_text(s in "\\PC{0,40}") {
        let _ = s.parse::<ControlInit>();
    }
}
