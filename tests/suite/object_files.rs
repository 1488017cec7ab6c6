//! A user's object mesh (`--object FILE.obj`, docs/scenarios.md §3.4): the bundled hexagonal
//! prism co-designs on Flip Box's hinge as the README types it, and open, flipped, non-convex,
//! NaN and face-less OBJ files are refused with one line naming the file (and the line).

use std::path::{Path, PathBuf};

use crate::common::words;
use task2morph::morph::obj_string;
use task2morph::task::{ObjectMesh, prism_mesh};

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch_file("objects", name)
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

// the hexagonal prism's OBJ text with its `f` lines changed by `faces`.
fn hex_with_faces(faces: impl Fn(Vec<String>) -> Vec<String>) -> String {
    let text = std::fs::read_to_string(repo("assets/objects/hex_prism.obj")).unwrap();
    let (f, v): (Vec<String>, Vec<String>) = text
        .lines()
        .map(str::to_string)
        .partition(|l| l.starts_with("f "));
    let mut out = v.join("\n");
    out.push('\n');
    out.push_str(&faces(f).join("\n"));
    out.push('\n');
    out
}

#[test]
fn the_bundled_hex_prism_is_the_generated_one() {
    let text = obj_string(&prism_mesh(6).unwrap(), HEADER);
    if std::env::var_os("T2M_BLESS").is_some() {
        task2morph::fs::write_atomic(&repo("assets/objects/hex_prism.obj"), text.as_bytes())
            .unwrap();
    }
    assert_eq!(
        std::fs::read_to_string(repo("assets/objects/hex_prism.obj")).unwrap(),
        text,
        "regenerate assets/objects/hex_prism.obj (assets/objects/README.md)"
    );
    ObjectMesh::load(&repo("assets/objects/hex_prism.obj")).unwrap();
}

/// The comment line of the bundled prism (assets/objects/README.md).
const HEADER: &str = "task2morph: a regular hexagonal prism along y, circumradius 1, length 2 (task::object::prism_mesh(6))";

#[test]
fn bad_object_meshes_are_refused_naming_the_file_and_line() {
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "open.obj",
            hex_with_faces(|mut f| {
                f.pop();
                f
            }),
            "not closed",
        ),
        (
            "flipped.obj",
            hex_with_faces(|f| {
                f.iter()
                    .map(|l| {
                        let mut w: Vec<&str> = l.split_whitespace().collect();
                        w.swap(2, 3);
                        w.join(" ")
                    })
                    .collect()
            }),
            "flipped",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n".into(),
            "(line 3)",
        ),
        (
            "nofaces.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n".into(),
            "line 3",
        ),
    ];
    // Two unit tetrahedra apart: closed and outward, but not convex.
    let mut two = String::new();
    for dx in [0.0, 3.0] {
        for p in [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ] {
            two.push_str(&format!("v {} {} {}\n", p[0] + dx, p[1], p[2]));
        }
    }
    for b in [0, 4] {
        for t in [[1, 3, 2], [1, 2, 4], [1, 4, 3], [2, 3, 4]] {
            two.push_str(&format!("f {} {} {}\n", t[0] + b, t[1] + b, t[2] + b));
        }
    }
    let mut cases = cases;
    cases.push(("two.obj", two, "not convex"));
    for (name, text, why) in &cases {
        let path = tmp(name);
        std::fs::write(&path, text).unwrap();
        let e = ObjectMesh::load(&path).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(why), "{name}: {e}");
    }
    // From the command line: one line naming the file.
    let open = tmp("open.obj");
    let o = crate::common::bin()
        .args(["design", "--scenario", "flip-box", "--object"])
        .arg(&open)
        .args(["--max-iter", "1", "--quiet", "--no-report", "--out"])
        .arg(tmp("never.json"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("open.obj") && err.contains("not closed"),
        "{err}"
    );
}

#[test]
fn readme_object_design_runs_on_flip_box() {
    // The README line, typed in the repository: `task2morph design --scenario flip-box
    // --object assets/objects/hex_prism.obj --max-iter 5 --out hex.json`.
    let out = tmp("hex.json");
    let o = crate::common::bin()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(words(
            "design --scenario flip-box --object assets/objects/hex_prism.obj --max-iter 5 --out",
        ))
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let (l0, l) = (
        v["initial_loss"].as_f64().unwrap(),
        v["loss"].as_f64().unwrap(),
    );
    eprintln!(
        "hex prism on Flip Box: loss {l0} -> {l} in {} episodes",
        v["episodes"]
    );
    assert!(l < l0, "loss {l0} -> {l}");
    assert_eq!(v["failed_episodes"].as_u64(), Some(0));
    // recorded absolute (found again from any directory), with its hash.
    assert_eq!(
        v["run"]["object_file"]
            .as_str()
            .map(std::path::PathBuf::from),
        Some(repo("assets/objects/hex_prism.obj"))
    );
    assert!(
        v["run"]["object_hash"]
            .as_str()
            .unwrap()
            .starts_with("fnv1a64:")
    );
}
