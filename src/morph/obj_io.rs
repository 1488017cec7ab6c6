//! Wavefront OBJ reading (through tobj) and writing.
//!
//! Before tobj reads a file, every `v` and `f` line is checked, so that a bad file is an error
//! naming its line: a vertex needs three finite coordinates; a face needs at least three
//! vertices whose position indices (1-based, or negative relative indices) are inside the
//! file's vertex list. Quads and larger polygons are accepted on purpose and split into
//! triangles fanning out from their first vertex (right for the convex polygons that modelling
//! tools write; a folded non-convex polygon then fails the closed-surface or inside-the-cage
//! checks of [`super::Component::new`]). Points and lines are ignored, as are normals, texture
//! coordinates and materials.

use std::fmt::Write as _;
use std::path::Path;

use super::{MorphError, TriMesh, fs::write_atomic};

// tobj options: triangulate polygons, keep one index per vertex position.
fn load_options() -> tobj::LoadOptions {
    tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    }
}

// merge all tobj models of a file into one triangle mesh (vertex offsets per model).
fn from_models(name: &str, models: Vec<tobj::Model>) -> Result<TriMesh, MorphError> {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for m in models {
        let base = positions.len() as u32;
        positions.extend(m.mesh.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        triangles.extend(
            m.mesh
                .indices
                .chunks_exact(3)
                .map(|c| [c[0] + base, c[1] + base, c[2] + base]),
        );
    }
    TriMesh::new(name, positions, triangles)
}

/// Loads an OBJ file through tobj. All objects and groups are merged into one mesh; polygons are
/// triangulated; materials, normals and texture coordinates are ignored.
///
/// Vertices come in tobj's order (first use by the faces), which is the file order for files
/// written by [`write_obj`] from a [canonical](TriMesh::canonicalize) mesh.
pub fn load_obj(path: &Path) -> Result<TriMesh, MorphError> {
    let bytes = std::fs::read(path).map_err(|e| MorphError::io(path, e))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| MorphError::Parse {
        path: path.to_owned(),
        line: 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count(),
        reason: "not UTF-8 text".into(),
    })?;
    load_obj_str(&path.display().to_string(), text)
}

/// Loads OBJ text held in memory; `name` is used in errors.
pub fn load_obj_str(name: &str, text: &str) -> Result<TriMesh, MorphError> {
    check_obj_lines(Path::new(name), text)?;
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _) = tobj::load_obj_buf(&mut reader, &load_options(), |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| MorphError::Obj {
        path: name.into(),
        message: e.to_string(),
    })?;
    from_models(name, models)
}

/// Checks every `v` line (three finite coordinates) and `f` line (at least three vertices, each
/// position index inside the file's vertex list) of OBJ text; `path` names the file in errors.
/// An empty file, or one without faces, is an error too.
pub(crate) fn check_obj_lines(path: &Path, text: &str) -> Result<(), MorphError> {
    let err = |line: usize, reason: String| MorphError::Parse {
        path: path.to_owned(),
        line,
        reason,
    };
    let statements = || {
        text.lines().enumerate().filter_map(|(i, l)| {
            let code = l.split('#').next().unwrap_or("").trim();
            let mut words = code.split_whitespace();
            words.next().map(|w| (i + 1, w, words))
        })
    };
    let total = statements().filter(|(_, w, _)| *w == "v").count();
    let mut seen = 0_usize;
    let mut faces = 0_usize;
    for (ln, keyword, mut words) in statements() {
        match keyword {
            "v" => {
                seen += 1;
                for axis in ["x", "y", "z"] {
                    let word = words.next().ok_or_else(|| {
                        err(ln, format!("vertex {seen} has no {axis} coordinate"))
                    })?;
                    match word.parse::<f64>() {
                        Ok(v) if v.is_finite() => {}
                        _ => {
                            return Err(err(
                                ln,
                                format!("vertex {seen}: {axis} = {word:?} is not a finite number"),
                            ));
                        }
                    }
                }
            }
            "f" => {
                faces += 1;
                let mut corners = 0;
                for word in words {
                    corners += 1;
                    let index = word.split('/').next().unwrap_or("");
                    let i: i64 = index.parse().map_err(|_| {
                        err(ln, format!("face corner {word:?} has no vertex index"))
                    })?;
                    // 1-based, or negative: relative to the vertices defined so far.
                    let resolved = if i < 0 { seen as i64 + 1 + i } else { i };
                    if resolved < 1 || resolved > total as i64 {
                        return Err(err(
                            ln,
                            format!(
                                "face corner {word:?} indexes past the vertex list ({total} vertices)"
                            ),
                        ));
                    }
                }
                if corners < 3 {
                    return Err(err(
                        ln,
                        format!("a face needs at least 3 vertices, this one has {corners}"),
                    ));
                }
            }
            _ => {}
        }
    }
    if faces == 0 {
        return Err(err(
            0,
            if total == 0 {
                "no vertices and no faces (an empty mesh)".into()
            } else {
                format!("{total} vertices but no faces")
            },
        ));
    }
    Ok(())
}

/// Formats a mesh as OBJ text: a comment line, `v x y z` lines (shortest round-trip `f64`
/// formatting), then 1-based `f a b c` lines.
pub fn obj_string(mesh: &TriMesh, comment: &str) -> String {
    let mut s = String::with_capacity(mesh.positions.len() * 48 + mesh.triangles.len() * 24);
    for line in comment.lines() {
        let _ = writeln!(s, "# {line}");
    }
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    for t in &mesh.triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

/// Writes a mesh as OBJ atomically (temporary file, then rename).
pub fn write_obj(path: &Path, mesh: &TriMesh, comment: &str) -> Result<(), MorphError> {
    write_atomic(path, obj_string(mesh, comment).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obj_round_trip_is_exact() {
        let mut m = TriMesh::new(
            "t",
            vec![
                [0.1, 0.2, 0.3],
                [1.0 / 3.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap();
        m.canonicalize();
        let dir = std::env::temp_dir().join(format!("morph_obj_{}", std::process::id()));
        let path = dir.join("t.obj");
        write_obj(&path, &m, "test").unwrap();
        let back = load_obj(&path).unwrap();
        assert_eq!(back, m);
        let back2 = load_obj_str("mem", &obj_string(&m, "x")).unwrap();
        assert_eq!(back2, m);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn missing_and_malformed_obj_name_the_file() {
        let e = load_obj(Path::new("/nonexistent/x.obj")).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.obj"), "{e}");
        let e = load_obj_str("bad.obj", "v 0 0 0\nf 1 2 3\n").unwrap_err();
        assert!(e.to_string().contains("bad.obj"), "{e}");
    }

    // the error text of loading `text` as "user.obj".
    fn obj_error(text: &str) -> String {
        load_obj_str("user.obj", text).unwrap_err().to_string()
    }

    #[test]
    fn bad_obj_lines_are_named() {
        let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let e = obj_error("");
        assert!(e.contains("user.obj") && e.contains("empty mesh"), "{e}");
        let e = obj_error(tri);
        assert!(e.contains("3 vertices but no faces"), "{e}");
        let e = obj_error(&format!("{tri}v 0 nan 1\nf 1 2 3\n"));
        assert!(e.contains("(line 4)") && e.contains("y = \"nan\""), "{e}");
        let e = obj_error(&format!("{tri}v 0 inf\nf 1 2 3\n"));
        assert!(e.contains("(line 4)"), "{e}");
        let e = obj_error(&format!("{tri}f 1 2 4\n"));
        assert!(
            e.contains("(line 4)") && e.contains("\"4\" indexes past the vertex list (3 vertices)"),
            "{e}"
        );
        let e = obj_error(&format!("{tri}f 1 -4 2\n"));
        assert!(e.contains("\"-4\""), "{e}");
        let e = obj_error(&format!("{tri}f 1 2\n"));
        assert!(e.contains("at least 3 vertices"), "{e}");
        let e = obj_error(&format!("{tri}f 1 x 2\n"));
        assert!(e.contains("\"x\" has no vertex index"), "{e}");
    }

    #[test]
    fn quads_are_split_into_triangles() {
        // a unit cube written as six quads, outward oriented, with relative indices on one face.
        let cube = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
                    f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf -4 -1 -5 -8\n";
        let m = load_obj_str("cube.obj", cube).unwrap();
        assert_eq!(m.triangles.len(), 12);
        approx::assert_relative_eq!(m.volume("cube").unwrap(), 1.0, epsilon = 1e-12);
    }
}
