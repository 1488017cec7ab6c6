//! Indexed triangle meshes.

use std::collections::HashMap;

use super::MorphError;

/// An indexed triangle mesh: `f64` positions and `u32` vertex-index triples.
///
/// Triangles are counter-clockwise seen from outside when the mesh is outward oriented.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Creates a mesh, checking that it has triangles, finite positions and in-range indices.
    pub fn new(
        name: &str,
        positions: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Self, MorphError> {
        let bad = |reason: String| MorphError::InvalidMesh {
            name: name.to_owned(),
            reason,
        };
        if triangles.is_empty() {
            return Err(bad("no triangles".into()));
        }
        if let Some(i) = positions
            .iter()
            .position(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(bad(format!("vertex {i} is not finite")));
        }
        let n = positions.len();
        if let Some(t) = triangles
            .iter()
            .position(|t| t.iter().any(|&i| i as usize >= n))
        {
            return Err(bad(format!(
                "triangle {t} {:?} indexes past the {n} vertices",
                triangles[t]
            )));
        }
        Ok(Self {
            positions,
            triangles,
        })
    }

    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Checks that the mesh is closed and consistently oriented: every edge is shared by exactly
    /// two triangles that traverse it in opposite directions, and no triangle repeats a vertex.
    /// `name` is used in the error.
    pub fn check_closed_oriented(&self, name: &str) -> Result<(), MorphError> {
        let bad = |reason: String| MorphError::InvalidMesh {
            name: name.to_owned(),
            reason,
        };
        // A vertex by its position: tobj numbers vertices by first use, not as the file does.
        let at = |i: u32| {
            let p = self.positions[i as usize];
            format!("({}, {}, {})", p[0], p[1], p[2])
        };
        let mut directed: HashMap<(u32, u32), u32> =
            HashMap::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            let corners = || format!("{}, {}, {}", at(t[0]), at(t[1]), at(t[2]));
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return Err(bad(format!("the triangle {} repeats a vertex", corners())));
            }
            for k in 0..3 {
                let e = (t[k], t[(k + 1) % 3]);
                let c = directed.entry(e).or_insert(0);
                *c += 1;
                if *c > 1 {
                    return Err(bad(format!(
                        "the edge {} to {} is traversed twice in the same direction (inconsistent orientation or non-manifold), by the triangle {}",
                        at(e.0),
                        at(e.1),
                        corners()
                    )));
                }
            }
        }
        // (sorted: the same mesh gives the same message)
        let mut edges: Vec<&(u32, u32)> = directed.keys().collect();
        edges.sort_unstable();
        for &&(a, b) in &edges {
            if !directed.contains_key(&(b, a)) {
                return Err(bad(format!(
                    "the edge {} to {} has only one triangle (the mesh is not closed)",
                    at(a),
                    at(b)
                )));
            }
        }
        Ok(())
    }

    /// Signed enclosed volume (positive for a closed outward-oriented mesh).
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum()
    }

    /// Volume of a closed, outward-oriented mesh; an error if the mesh is not closed, not
    /// consistently oriented or inward oriented.
    pub fn volume(&self, name: &str) -> Result<f64, MorphError> {
        self.check_closed_oriented(name)?;
        let v = self.signed_volume();
        if v <= 0.0 {
            return Err(MorphError::InvalidMesh {
                name: name.to_owned(),
                reason: format!("signed volume {v} is not positive (inward oriented?)"),
            });
        }
        Ok(v)
    }

    /// Renumbers the vertices in order of first use by the triangles and drops unused ones.
    ///
    /// This is the order in which tobj returns the vertices of a loaded OBJ, so a canonical mesh
    /// written to OBJ and read back keeps its vertex indices. Returns the map old index → new index.
    pub fn canonicalize(&mut self) -> Vec<Option<u32>> {
        let mut map = vec![None; self.positions.len()];
        let mut positions = Vec::with_capacity(self.positions.len());
        for t in &mut self.triangles {
            for i in t.iter_mut() {
                let new = *map[*i as usize].get_or_insert_with(|| {
                    positions.push(self.positions[*i as usize]);
                    (positions.len() - 1) as u32
                });
                *i = new;
            }
        }
        self.positions = positions;
        map
    }

    /// Axis-aligned bounding box `(min, max)`.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    // generalized winding number: sum of signed solid angles of the triangles seen from x over 4π
    // (Van Oosterom and Strackee 1983 solid-angle formula).
    /// Generalized winding number of the closed mesh around `x`: 1 inside, 0 outside, about 1/2
    /// on the surface (solid angles by Van Oosterom and Strackee 1983).
    pub fn winding_number(&self, x: [f64; 3]) -> f64 {
        let mut total = 0.0;
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| sub(self.positions[i as usize], x));
            let (la, lb, lc) = (norm(a), norm(b), norm(c));
            let num = dot(a, cross(b, c));
            let den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
            total += 2.0 * num.atan2(den);
        }
        total / (4.0 * std::f64::consts::PI)
    }

    /// Returns a copy translated by `d`.
    pub fn translated(&self, d: [f64; 3]) -> Self {
        Self {
            positions: self.positions.iter().map(|p| add(*p, d)).collect(),
            triangles: self.triangles.clone(),
        }
    }
}

// dot product of two 3-vectors.
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

// cross product of two 3-vectors.
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

// difference a - b.
pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

// sum a + b.
pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

// Euclidean norm.
pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    // unit tetrahedron, outward oriented.
    fn tet() -> TriMesh {
        TriMesh::new(
            "tet",
            vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn tet_volume() {
        approx::assert_relative_eq!(tet().volume("tet").unwrap(), 1.0 / 6.0, epsilon = 1e-15);
    }

    #[test]
    fn open_and_flipped_meshes_are_rejected() {
        let mut m = tet();
        m.triangles.pop();
        let e = m.check_closed_oriented("open").unwrap_err().to_string();
        assert!(e.contains("open") && e.contains("not closed"), "{e}");
        let mut m = tet();
        m.triangles[0] = [0, 1, 2];
        assert!(m.check_closed_oriented("flip").is_err());
        let mut m = tet();
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        assert!(m.volume("inward").is_err());
    }

    #[test]
    fn bad_indices_are_rejected() {
        assert!(TriMesh::new("x", vec![[0.0; 3]], vec![[0, 1, 2]]).is_err());
        assert!(TriMesh::new("x", vec![[f64::NAN; 3]; 3], vec![[0, 1, 2]]).is_err());
    }

    #[test]
    fn canonicalize_orders_by_first_use() {
        let mut m = tet();
        m.triangles = vec![[3, 2, 1], [3, 1, 0], [3, 0, 2], [0, 1, 2]];
        m.canonicalize();
        assert_eq!(m.triangles[0], [0, 1, 2]);
        assert_eq!(m.positions[0], [0.0, 0.0, 1.0]);
    }
}
