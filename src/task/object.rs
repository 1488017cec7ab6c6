//! The shape of a task's object: a box, a procedural convex shape (an N-sided prism, a wedge) or
//! a user's convex OBJ mesh, fitted into the object's box `a × b × c` (docs/scenarios.md §3.4).
//!
//! A scene's `cuboid` gives the box (size and centre); its `shape` says what fills it. Every shape
//! but the box becomes a [`ConvexHull`] scaled so that its bounding box is the object's box.

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::error::TaskError;
use crate::morph::TriMesh;
use crate::morph::load_obj_str;
use crate::sim::ConvexHull;

/// What fills an object's box.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
pub enum ShapeSpec {
    /// The box itself (the simulator's cuboid path).
    #[default]
    Box,
    /// A regular prism of `sides` sides (a cylinder for many sides) whose axis is the box axis
    /// `axis` (0 = x, 1 = y, 2 = z); its cross-section is inscribed in the box's cross-section.
    Prism {
        /// Number of sides, 3 to 256.
        sides: usize,
        /// The box axis of the prism's axis.
        axis: usize,
    },
    /// A wedge along y: the right triangle over the box's bottom edge on its −x side, rising to
    /// the full height there and falling to the ground at +x.
    Wedge,
    /// The convex hull of a user's OBJ mesh, which must be closed, outward oriented and convex.
    Obj(PathBuf),
}

/// The convex object meshes a user brings: their checked points.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectMesh {
    /// The file read.
    pub path: PathBuf,
    /// The mesh vertices (file coordinates).
    pub points: Vec<[f64; 3]>,
}

impl ObjectMesh {
    /// Reads an OBJ file and checks it: finite vertices and faces inside the vertex list (the
    /// error names the line), at least one face, closed, consistently outward oriented, convex
    /// (its volume equals its hull's to 1e-6 relative). Every error names the file.
    pub fn load(path: &Path) -> Result<Self, TaskError> {
        let text = std::fs::read_to_string(path).map_err(|e| TaskError::Io {
            path: path.to_owned(),
            source: e,
        })?;
        Self::parse(path, &text)
    }

    /// Checks OBJ text held in memory as [`ObjectMesh::load`] checks a file; `path` names it.
    pub fn parse(path: &Path, text: &str) -> Result<Self, TaskError> {
        let refuse = |reason: String| TaskError::Object {
            path: path.to_owned(),
            reason,
        };
        if !text.lines().any(|l| l.trim_start().starts_with("f ")) {
            return Err(refuse(format!(
                "line {} (end of file): no faces; an object needs a closed triangle mesh",
                text.lines().count()
            )));
        }
        let name = path.display().to_string();
        let mesh = load_obj_str(&name, text)?;
        mesh.check_closed_oriented(&name).map_err(|e| match e {
            // (the file is named once, by `refuse`)
            crate::morph::MorphError::InvalidMesh { reason, .. } => {
                refuse(format!("{reason}; an object must be a closed mesh"))
            }
            e => refuse(e.to_string()),
        })?;
        let volume = mesh.signed_volume();
        if volume <= 0.0 {
            return Err(refuse(format!(
                "its enclosed volume {volume:.6} is not positive: the faces are flipped (inward oriented)"
            )));
        }
        let hull = ConvexHull::from_points(&mesh.positions).map_err(|e| refuse(e.to_string()))?;
        let ratio = volume / hull.volume();
        if (ratio - 1.0).abs() > 1e-6 {
            return Err(refuse(format!(
                "it is not convex: its volume is {:.4}% of its convex hull's; give its convex hull (or a convex part)",
                100.0 * ratio
            )));
        }
        Ok(Self {
            path: path.to_owned(),
            points: mesh.positions,
        })
    }
}

/// The points whose hull is `shape` fitted into the box of `size` centred at `centre`; `None` for
/// the box itself. `object` names the object in errors.
pub(crate) fn shape_points(
    shape: &ShapeSpec,
    size: [f64; 3],
    centre: [f64; 3],
    object: &str,
) -> Result<Option<Vec<[f64; 3]>>, TaskError> {
    let unit: Vec<[f64; 3]> = match shape {
        ShapeSpec::Box => return Ok(None),
        ShapeSpec::Prism { sides, axis } => {
            if !(3..=256).contains(sides) || *axis > 2 {
                return Err(TaskError::Invalid(format!(
                    "object {object:?}: a prism needs 3 to 256 sides and an axis 0, 1 or 2 (got sides {sides}, axis {axis})"
                )));
            }
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut pts = Vec::with_capacity(2 * sides);
            for k in 0..*sides {
                // Flat faces on the ±u sides for even counts (a hexagon rests on a face).
                let t = TAU * (k as f64 + 0.5) / *sides as f64;
                for h in [-1.0, 1.0] {
                    let mut p = [0.0; 3];
                    p[*axis] = h;
                    p[u] = t.cos();
                    p[v] = t.sin();
                    pts.push(p);
                }
            }
            pts
        }
        ShapeSpec::Wedge => {
            let mut pts = Vec::with_capacity(6);
            for y in [-1.0, 1.0] {
                pts.extend([[-1.0, y, -1.0], [1.0, y, -1.0], [-1.0, y, 1.0]]);
            }
            pts
        }
        ShapeSpec::Obj(path) => ObjectMesh::load(path)?.points,
    };
    Ok(Some(fit_box(&unit, size, centre)))
}

// scales and moves points so that their bounding box is the box of `size` centred at `centre`.
fn fit_box(points: &[[f64; 3]], size: [f64; 3], centre: [f64; 3]) -> Vec<[f64; 3]> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    points
        .iter()
        .map(|p| {
            std::array::from_fn(|k| {
                let span = (hi[k] - lo[k]).max(f64::MIN_POSITIVE);
                centre[k] + size[k] * ((p[k] - lo[k]) / span - 0.5)
            })
        })
        .collect()
}

/// A closed, outward-oriented triangle mesh of the regular prism of `sides` sides along y,
/// circumradius 1 and length 2, with flat top and bottom faces for an even count (what
/// `assets/objects/hex_prism.obj` holds for 6).
pub fn prism_mesh(sides: usize) -> Result<TriMesh, TaskError> {
    if sides < 3 {
        return Err(TaskError::Invalid(format!(
            "a prism needs 3 sides or more, got {sides}"
        )));
    }
    let positions: Vec<[f64; 3]> = (0..sides)
        .flat_map(|k| {
            let t = TAU * (k as f64 + 0.5) / sides as f64;
            [-1.0, 1.0].map(|y| [t.sin(), y, t.cos()])
        })
        .collect();
    let n = sides as u32;
    let mut triangles = Vec::new();
    let (bottom, top) = (|k: u32| 2 * (k % n), |k: u32| 2 * (k % n) + 1);
    for k in 0..n {
        triangles.push([bottom(k), bottom(k + 1), top(k + 1)]);
        triangles.push([bottom(k), top(k + 1), top(k)]);
    }
    for k in 1..n - 1 {
        triangles.push([bottom(0), bottom(k), bottom(k + 1)]);
        triangles.push([top(0), top(k), top(k + 1)]);
    }
    // Orient every triangle outwards (its normal away from the prism's centre, the origin).
    for t in &mut triangles {
        let [a, b, c] = t.map(|i| nalgebra::Vector3::from(positions[i as usize]));
        if (b - a).cross(&(c - a)).dot(&(a + b + c)) < 0.0 {
            t.swap(1, 2);
        }
    }
    Ok(TriMesh::new("prism", positions, triangles)?)
}
