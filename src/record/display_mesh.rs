//! Decimated display meshes for recordings: a finger component's mesh has a few thousand
//! vertices, which a viewer does not need to show its shape. [`DisplayMesh`] keeps about a
//! quarter of them by vertex clustering (one existing vertex per grid cell) and the triangles
//! between the kept vertices. Deformation moves vertices but keeps the triangles, so the same
//! selection decimates every later deformed version of the mesh by a gather.

use std::collections::{HashMap, HashSet};

use crate::morph::TriMesh;

/// Fraction of the vertices a display mesh keeps (about).
pub(crate) const DISPLAY_VERTEX_FRACTION: f64 = 0.25;

/// Which vertices of a mesh to keep and the triangles over them.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DisplayMesh {
    /// Indices of the kept vertices in the full mesh.
    pub keep: Vec<u32>,
    /// Triangles indexing `keep` (winding as in the full mesh).
    pub triangles: Vec<[u32; 3]>,
    /// Triangle count of the full mesh this selection was made for.
    pub source_triangles: usize,
}

impl DisplayMesh {
    /// Decimates `mesh` to about `fraction` of its vertices (all of them for small meshes), by
    /// vertex clustering with the cell size found by bisection.
    pub(crate) fn new(mesh: &TriMesh, fraction: f64) -> Self {
        let n = mesh.positions.len();
        let target = (fraction.clamp(0.0, 1.0) * n as f64).round() as usize;
        let identity = || Self {
            keep: (0..n as u32).collect(),
            triangles: mesh.triangles.clone(),
            source_triangles: mesh.triangles.len(),
        };
        if n < 64 || target >= n {
            return identity();
        }
        let (lo, hi) = bounds(&mesh.positions);
        let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
        if !(diag.is_finite() && diag > 0.0) {
            return identity();
        }
        // more cells keep more vertices: bisect the cell size on a log scale.
        let (mut small, mut large) = (diag * 1e-4, diag);
        let mut best = None;
        for _ in 0..24 {
            let cell = (small * large).sqrt();
            let d = Self::cluster(mesh, lo, cell);
            if d.keep.len() > target {
                small = cell;
            } else {
                large = cell;
            }
            let err = d.keep.len().abs_diff(target);
            if !d.triangles.is_empty()
                && best
                    .as_ref()
                    .is_none_or(|b: &DisplayMesh| err < b.keep.len().abs_diff(target))
            {
                best = Some(d);
            }
        }
        best.unwrap_or_else(identity)
    }

    // one existing vertex per cell of side `cell`; triangles that keep three distinct cells.
    fn cluster(mesh: &TriMesh, lo: [f64; 3], cell: f64) -> Self {
        let mut rep_of_cell: HashMap<[i64; 3], u32> = HashMap::new();
        let rep: Vec<u32> = mesh
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let key = [0, 1, 2].map(|k| ((p[k] - lo[k]) / cell).floor() as i64);
                *rep_of_cell.entry(key).or_insert(i as u32)
            })
            .collect();
        let mut seen = HashSet::new();
        let mut index = HashMap::new();
        let mut keep = Vec::new();
        let mut triangles = Vec::new();
        for t in &mesh.triangles {
            let r = t.map(|v| rep.get(v as usize).copied().unwrap_or(v));
            if r[0] == r[1] || r[1] == r[2] || r[0] == r[2] {
                continue;
            }
            let mut sorted = r;
            sorted.sort_unstable();
            if !seen.insert(sorted) {
                continue;
            }
            triangles.push(r.map(|v| {
                *index.entry(v).or_insert_with(|| {
                    keep.push(v);
                    (keep.len() - 1) as u32
                })
            }));
        }
        Self {
            keep,
            triangles,
            source_triangles: mesh.triangles.len(),
        }
    }

    /// The decimated version of `mesh` (a deformation of the mesh this selection was made for).
    pub(crate) fn apply(&self, mesh: &TriMesh) -> TriMesh {
        TriMesh {
            positions: self
                .keep
                .iter()
                .map(|&i| mesh.positions.get(i as usize).copied().unwrap_or([0.0; 3]))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }
}

// axis-aligned bounds of points.
fn bounds(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    points.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [0, 1, 2].map(|k| lo[k].min(p[k])),
                [0, 1, 2].map(|k| hi[k].max(p[k])),
            )
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    // a closed n x n grid sphere (UV sphere) of radius 1.
    fn sphere(n: usize) -> TriMesh {
        let mut positions = Vec::new();
        for i in 0..=n {
            let th = std::f64::consts::PI * i as f64 / n as f64;
            for j in 0..n {
                let ph = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
                positions.push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
            }
        }
        let mut triangles = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let a = (i * n + j) as u32;
                let b = (i * n + (j + 1) % n) as u32;
                let c = a + n as u32;
                let d = b + n as u32;
                triangles.push([a, c, b]);
                triangles.push([b, c, d]);
            }
        }
        TriMesh {
            positions,
            triangles,
        }
    }

    #[test]
    fn a_display_mesh_keeps_about_a_quarter_and_the_shape() {
        let mesh = sphere(60);
        let d = DisplayMesh::new(&mesh, DISPLAY_VERTEX_FRACTION);
        let frac = d.keep.len() as f64 / mesh.positions.len() as f64;
        assert!((0.15..0.35).contains(&frac), "kept {frac}");
        assert!(d.triangles.len() < mesh.triangles.len() / 2);
        let small = d.apply(&mesh);
        // kept vertices are vertices of the sphere, and every triangle indexes them.
        for p in &small.positions {
            let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            assert!((r - 1.0).abs() < 1e-12);
        }
        let n = small.positions.len() as u32;
        assert!(small.triangles.iter().flatten().all(|&i| i < n));
        // the extent is kept.
        let (lo, hi) = bounds(&small.positions);
        assert!(lo.iter().all(|&v| v < -0.9) && hi.iter().all(|&v| v > 0.9));
        // a deformation is decimated by the same selection.
        let mut moved = mesh.clone();
        moved.positions.iter_mut().for_each(|p| p[0] *= 2.0);
        let small2 = d.apply(&moved);
        assert_eq!(small2.triangles, small.triangles);
        assert_eq!(small2.positions[3][0], 2.0 * small.positions[3][0]);
    }

    #[test]
    fn small_meshes_are_kept_whole() {
        let mesh = sphere(4);
        let d = DisplayMesh::new(&mesh, 0.25);
        assert_eq!(d.keep.len(), mesh.positions.len());
        assert_eq!(d.triangles, mesh.triangles);
    }
}
