//! Wavefront OBJ reading (through tobj) and writing.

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
    let (models, _) = tobj::load_obj(path, &load_options()).map_err(|e| MorphError::Obj {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    from_models(&path.display().to_string(), models)
}

/// Loads OBJ text held in memory; `name` is used in errors.
pub fn load_obj_str(name: &str, text: &str) -> Result<TriMesh, MorphError> {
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
}
