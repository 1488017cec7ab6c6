//! Mean-value coordinates for closed triangle cages (Ju, Schaefer and Warren 2005,
//! "Mean value coordinates for closed triangular meshes", SIGGRAPH), and the cached
//! weight matrix that deforms a mesh with its cage.

use super::MorphError;
use super::cage::NUM_HANDLES;
use super::mesh::{cross, dot, norm, sub};
use super::scalar::{Scalar, c};

/// Relative tolerance (times the cage size) below which a point is treated as lying on a cage
/// vertex, and absolute angle tolerance for "on a triangle" / "in a triangle's plane".
const EPS: f64 = 1e-10;

// mean-value coordinates of x with respect to a closed triangle cage (Ju et al. 2005, Sec. 3.2
// mean-vector form), with the on-vertex, on-triangle and coplanar-triangle cases handled explicitly.
/// Mean-value coordinates of `x` with respect to the closed, outward-oriented triangle cage
/// `(vertices, triangles)`, written into `w` (one weight per cage vertex, summing to 1).
///
/// Follows Ju, Schaefer and Warren (2005):
/// - a point within `1e-10 × cage size` of a cage vertex gets that vertex's indicator;
/// - a point within `1e-10 × cage size` of a cage triangle gets that triangle's barycentric
///   coordinates (the continuous limit of the coordinates);
/// - triangles whose plane contains the point, outside the triangle, contribute nothing.
///
/// Each triangle's contribution uses the mean-vector form of the paper (Eq. 6, then
/// m = Σ λⱼ uⱼ solved by Cramer's rule), which stays accurate for points close to a face.
///
/// The coordinates reproduce linear functions: Σ wᵢ pᵢ = x.
pub(crate) fn mean_value_coordinates(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    x: [f64; 3],
    w: &mut [f64],
) -> Result<(), MorphError> {
    let n = vertices.len();
    if n < 4 || w.len() != n {
        return Err(MorphError::InvalidMesh {
            name: "cage".into(),
            reason: format!(
                "a closed cage needs at least 4 vertices and one weight per vertex (got {n} vertices, {} weights)",
                w.len()
            ),
        });
    }
    w.iter_mut().for_each(|v| *v = 0.0);
    let size = vertices
        .iter()
        .map(|p| norm(sub(*p, vertices[0])))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let mut d = vec![0.0; n];
    let mut u = vec![[0.0; 3]; n];
    for (j, p) in vertices.iter().enumerate() {
        let r = sub(*p, x);
        d[j] = norm(r);
        if d[j] < EPS * size {
            w[j] = 1.0;
            return Ok(());
        }
        u[j] = r.map(|v| v / d[j]);
    }
    for t in triangles {
        let ids = t.map(|i| i as usize);
        let mut theta = [0.0; 3];
        for i in 0..3 {
            // Angle between the unit vectors by atan2(|a × b|, a · b): accurate near 0 and π.
            let (a, b) = (u[ids[(i + 1) % 3]], u[ids[(i + 2) % 3]]);
            theta[i] = norm(cross(a, b)).atan2(dot(a, b));
        }
        // Is x in the plane of t (within EPS × cage size)? Then either on t (barycentric
        // coordinates, the continuous limit of the coordinates) or outside t (no contribution).
        let [pa, pb, pc] = ids.map(|i| vertices[i]);
        let n = cross(sub(pb, pa), sub(pc, pa));
        let n2 = dot(n, n);
        if n2 == 0.0 {
            continue;
        }
        let height = dot(sub(x, pa), n) / n2.sqrt();
        if height.abs() < EPS * size {
            let la = dot(cross(sub(pc, pb), sub(x, pb)), n) / n2;
            let lb = dot(cross(sub(pa, pc), sub(x, pc)), n) / n2;
            let lc = 1.0 - la - lb;
            if la >= -1e-12 && lb >= -1e-12 && lc >= -1e-12 {
                w.iter_mut().for_each(|v| *v = 0.0);
                let (la, lb, lc) = (la.max(0.0), lb.max(0.0), lc.max(0.0));
                let sum = la + lb + lc;
                w[ids[0]] = la / sum;
                w[ids[1]] = lb / sum;
                w[ids[2]] = lc / sum;
                return Ok(());
            }
            continue;
        }
        // Mean vector of the spherical triangle: m = Σᵢ θᵢ/2 · nᵢ with nᵢ the unit normal of the
        // great circle through the edge opposite vertex i (Ju et al. 2005, Eq. 6), then solve
        // m = Σⱼ λⱼ uⱼ by Cramer's rule; wⱼ += λⱼ / dⱼ. All λⱼ of a triangle share the same
        // determinant, so its rounding cancels in the normalization near the triangle's plane.
        let mut m = [0.0; 3];
        for i in 0..3 {
            let nc = cross(u[ids[(i + 1) % 3]], u[ids[(i + 2) % 3]]);
            let ln = norm(nc);
            if ln > 0.0 {
                for k in 0..3 {
                    m[k] += 0.5 * theta[i] * nc[k] / ln;
                }
            }
        }
        let det = dot(u[ids[0]], cross(u[ids[1]], u[ids[2]]));
        for j in 0..3 {
            let lambda = dot(m, cross(u[ids[(j + 1) % 3]], u[ids[(j + 2) % 3]])) / det;
            w[ids[j]] += lambda / d[ids[j]];
        }
    }
    let sum: f64 = w.iter().sum();
    if !sum.is_finite() || sum.abs() < f64::MIN_POSITIVE {
        return Err(MorphError::InvalidMesh {
            name: "cage".into(),
            reason: format!("mean-value coordinates of {x:?} are degenerate (weight sum {sum})"),
        });
    }
    w.iter_mut().for_each(|v| *v /= sum);
    Ok(())
}

/// Cage coordinates of a set of points, computed once: a dense `n_points × n_handles` row-major
/// matrix W, so that a deformed point is `v'ᵢ = Σⱼ Wᵢⱼ h'ⱼ`.
#[derive(Clone, Debug, PartialEq)]
pub struct CageWeights {
    /// Number of cage handles (columns).
    pub n_handles: usize,
    /// Row-major weights, `n_points × n_handles`.
    pub w: Vec<f64>,
}

impl CageWeights {
    /// Computes the mean-value coordinates of every point with respect to the cage.
    pub fn compute(
        cage_vertices: &[[f64; 3]],
        cage_triangles: &[[u32; 3]],
        points: &[[f64; 3]],
    ) -> Result<Self, MorphError> {
        let m = cage_vertices.len();
        let mut w = vec![0.0; points.len() * m];
        for (p, row) in points.iter().zip(w.chunks_exact_mut(m)) {
            mean_value_coordinates(cage_vertices, cage_triangles, *p, row)?;
        }
        Ok(Self { n_handles: m, w })
    }

    /// Number of points (rows).
    pub fn n_points(&self) -> usize {
        self.w.len() / self.n_handles.max(1)
    }

    /// The weights of point `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.w[i * self.n_handles..(i + 1) * self.n_handles]
    }

    /// Deforms all points: `out[i] = Σⱼ Wᵢⱼ handles[j]` (a dense `n × 14` by `14 × 3` product).
    /// `handles` must hold one position per cage vertex (extra ones are ignored, missing ones
    /// count as zero).
    pub fn deform_into(&self, handles: &[[f64; 3]], out: &mut Vec<[f64; 3]>) {
        out.clear();
        out.reserve(self.n_points());
        if let Ok(h) = <&[[f64; 3]; NUM_HANDLES]>::try_from(handles) {
            // Box cages: fixed-size rows let the compiler unroll and vectorize.
            let hx: [f64; NUM_HANDLES] = std::array::from_fn(|j| h[j][0]);
            let hy: [f64; NUM_HANDLES] = std::array::from_fn(|j| h[j][1]);
            let hz: [f64; NUM_HANDLES] = std::array::from_fn(|j| h[j][2]);
            for row in self.w.chunks_exact(NUM_HANDLES) {
                let (mut x, mut y, mut z) = (0.0, 0.0, 0.0);
                for j in 0..NUM_HANDLES {
                    x += row[j] * hx[j];
                    y += row[j] * hy[j];
                    z += row[j] * hz[j];
                }
                out.push([x, y, z]);
            }
            return;
        }
        for row in self.w.chunks_exact(self.n_handles.max(1)) {
            let mut p = [0.0; 3];
            for (wj, h) in row.iter().zip(handles) {
                for k in 0..3 {
                    p[k] += wj * h[k];
                }
            }
            out.push(p);
        }
    }

    /// Deforms all points (allocating version of [`CageWeights::deform_into`]).
    pub fn deform(&self, handles: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        self.deform_into(handles, &mut out);
        out
    }

    /// Deforms point `i` with handles in any scalar type (e.g. dual numbers).
    pub fn deform_point<T: Scalar>(&self, i: usize, handles: &[[T; 3]]) -> [T; 3] {
        let mut p = [c::<T>(0.0); 3];
        for (wj, h) in self.row(i).iter().zip(handles) {
            for k in 0..3 {
                p[k] += h[k] * *wj;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::super::cage::{CAGE_TRIANGLES, Cage, CageDims};
    use super::*;

    fn knuckle_cage() -> Cage {
        Cage::from_dims(&CageDims::new(1.6, 3.24, 2.6, 2.6, 2.75))
    }

    // a deterministic spread of interior points.
    fn interior_points() -> Vec<[f64; 3]> {
        let mut pts = Vec::new();
        for i in 0..7 {
            for j in 0..7 {
                for k in 0..7 {
                    let (a, b, cc) = (
                        0.03 + 0.94 * i as f64 / 6.0,
                        -0.45 + 0.9 * j as f64 / 6.0,
                        -0.45 + 0.9 * k as f64 / 6.0,
                    );
                    let x = 2.75 * a;
                    let w = 1.6 + (2.6 - 1.6) * a;
                    let h = 3.24 + (2.6 - 3.24) * a;
                    pts.push([x, w * b, h * cc]);
                }
            }
        }
        pts
    }

    // an arbitrary affine map A x + b.
    fn affine(p: [f64; 3]) -> [f64; 3] {
        let a = [[1.3, 0.2, -0.4], [0.1, 0.7, 0.3], [-0.2, 0.5, 1.9]];
        let b = [0.3, -1.2, 2.5];
        [0, 1, 2].map(|r| a[r][0] * p[0] + a[r][1] * p[1] + a[r][2] * p[2] + b[r])
    }

    #[test]
    fn weights_sum_to_one_and_reproduce_rest_and_affine() {
        let cage = knuckle_cage();
        let pts = interior_points();
        let w = CageWeights::compute(&cage.handles, &CAGE_TRIANGLES, &pts).unwrap();
        let rest = w.deform(&cage.handles);
        let moved: Vec<_> = cage.handles.iter().map(|h| affine(*h)).collect();
        let def = w.deform(&moved);
        for (i, p) in pts.iter().enumerate() {
            let s: f64 = w.row(i).iter().sum();
            assert!((s - 1.0).abs() < 1e-12, "sum {s}");
            for k in 0..3 {
                assert!((rest[i][k] - p[k]).abs() < 1e-10, "{:?} vs {p:?}", rest[i]);
                assert!((def[i][k] - affine(*p)[k]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn points_on_and_near_faces_edges_and_vertices() {
        let cage = knuckle_cage();
        let h = &cage.handles;
        let mid = |a: [f64; 3], b: [f64; 3], t: f64| [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]));
        let inward = |p: [f64; 3], d: f64| {
            // step towards the cage centre by d.
            let cen = [1.375, 0.0, 0.0];
            let r = sub(cen, p);
            let l = norm(r);
            [0, 1, 2].map(|k| p[k] + d * r[k] / l)
        };
        let mut pts = vec![
            h[3],                                 // a corner
            h[8],                                 // a face-centre handle
            mid(h[8], h[2], 0.3),                 // on a fan edge
            mid(h[0], h[1], 0.5),                 // on a box edge
            mid(mid(h[8], h[3], 0.4), h[7], 0.3), // inside a face triangle
            mid(h[11], h[0], 0.5),                // on the x = 0 face
        ];
        let on_face = pts.clone();
        for p in on_face {
            for d in [1e-12, 1e-9, 1e-6, 1e-3] {
                pts.push(inward(p, d));
            }
        }
        let w = CageWeights::compute(&cage.handles, &CAGE_TRIANGLES, &pts).unwrap();
        let moved: Vec<_> = cage.handles.iter().map(|h| affine(*h)).collect();
        let rest = w.deform(&cage.handles);
        let def = w.deform(&moved);
        for (i, p) in pts.iter().enumerate() {
            let s: f64 = w.row(i).iter().sum();
            assert!((s - 1.0).abs() < 1e-12);
            for k in 0..3 {
                assert!(
                    (rest[i][k] - p[k]).abs() < 1e-9,
                    "point {i}: {:?} vs {p:?}",
                    rest[i]
                );
                assert!((def[i][k] - affine(*p)[k]).abs() < 1e-8, "point {i}");
            }
        }
        // On a face triangle the weights vanish away from that face's handles.
        let row = w.row(4);
        for (j, v) in row.iter().enumerate() {
            if ![3, 7, 8].contains(&j) {
                assert!(v.abs() < 1e-12, "handle {j}: {v}");
            }
        }
    }
}
