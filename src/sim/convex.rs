//! Convex hulls as contact geometry (docs/simulator.md §3, "Convex objects").
//!
//! parry3d does the geometry it is good at: the hull of a point set (merged coplanar faces with
//! their outward normals, edges and vertices), the closest feature of a point outside the hull,
//! the bounding box that culls far points and the mass properties. The signed distance of the
//! chosen feature and its normal are then evaluated here in the simulator's own scalar, so dual
//! numbers give exact derivatives inside a feature region:
//!
//! - inside the hull, the most shallow face `s_f = n_f·x − o_f` (or, with a smoothing length
//!   `τ > 0`, the log-sum-exp `m + τ ln Σ_f exp((s_f − m)/τ)` of all face distances, the cuboid
//!   path's rounded distance);
//! - outside it, within the rounding radius `r`, the closest face (`s_f`), edge (the distance to
//!   its line) or vertex (the distance to the point), minus `r`.

use nalgebra::{Matrix3, Rotation3, SymmetricEigen, Vector3};
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{ConvexPolyhedron, FeatureId};

use super::error::{SimError, check_finite};
use super::mixed::mul_d;
use super::scalar::Real;
use super::spatial::{dot, scale3, sub3};

/// One face of a hull: the plane `n·x = offset` with outward unit normal `n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullFace {
    /// Outward unit normal.
    pub normal: Vector3<f64>,
    /// Plane offset: `n·x` for every point of the face.
    pub offset: f64,
}

/// A convex polyhedron in its body's frame, ready for contact queries.
#[derive(Clone, Debug)]
pub struct ConvexHull {
    // parry's polyhedron: topology, closest-feature queries.
    shape: ConvexPolyhedron,
    // the hull's faces, in parry's face order.
    faces: Vec<HullFace>,
    // the hull's vertices, in parry's order.
    vertices: Vec<Vector3<f64>>,
    // each edge's two vertex indices, in parry's edge order.
    edges: Vec<[usize; 2]>,
    // the hull's boundary triangles (outward counter-clockwise) and the points they index.
    triangles: Vec<[u32; 3]>,
    mesh_points: Vec<PVec>,
    // the bounding box corners (min, max).
    aabb: (Vector3<f64>, Vector3<f64>),
    // log-sum-exp smoothing length τ of the inside distance (0: the most shallow face).
    smoothing: f64,
    // rounding radius r (the surface is the hull grown by r).
    radius: f64,
}

/// The feature of a hull that decides a point's signed distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HullFeature {
    /// Inside: every face blends in (smoothing `τ > 0`).
    Blend,
    /// A face, by index into [`ConvexHull::faces`].
    Face(usize),
    /// An edge, by index into [`ConvexHull::edges`].
    Edge(usize),
    /// A vertex, by index into [`ConvexHull::vertices`].
    Vertex(usize),
}

fn pvec(v: &Vector3<f64>) -> PVec {
    PVec::new(v[0], v[1], v[2])
}

fn nvec(v: PVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

impl ConvexHull {
    /// Computes the convex hull of `points` (sharp: no smoothing, no rounding). An error if a
    /// point is not finite, or the points span no volume (fewer than 4, or all in a plane).
    pub fn from_points(points: &[[f64; 3]]) -> Result<Self, SimError> {
        let flat: Vec<f64> = points.iter().flatten().copied().collect();
        check_finite("convex hull points", &flat)?;
        let bad = |why: String| Err(SimError::MalformedModel(format!("convex hull: {why}")));
        if points.len() < 4 {
            return bad(format!("{} points span no volume", points.len()));
        }
        let pts: Vec<PVec> = points.iter().map(|p| PVec::new(p[0], p[1], p[2])).collect();
        let (hull_points, triangles) = parry3d_f64::transformation::convex_hull(&pts);
        let vol = volume(&hull_points, &triangles);
        let (lo, hi) = bounds(&hull_points);
        let diag = (hi - lo).norm();
        if triangles.len() < 4 || vol <= 1e-9 * diag * diag * diag {
            return bad(format!(
                "the {} points span no volume (hull volume {vol:e})",
                points.len()
            ));
        }
        let Some(shape) = ConvexPolyhedron::from_convex_mesh(hull_points.clone(), &triangles)
        else {
            return bad("parry could not build a polyhedron from the hull".into());
        };
        let vertices: Vec<Vector3<f64>> = shape.points().iter().map(|p| nvec(*p)).collect();
        let adj = shape.vertices_adj_to_face();
        let faces = shape
            .faces()
            .iter()
            .map(|f| {
                let n = nvec(f.normal);
                let first = adj[f.first_vertex_or_edge as usize] as usize;
                HullFace {
                    normal: n,
                    offset: n.dot(&vertices[first]),
                }
            })
            .collect();
        let edges = shape
            .edges()
            .iter()
            .map(|e| [e.vertices[0] as usize, e.vertices[1] as usize])
            .collect();
        let aabb = shape.local_aabb();
        Ok(Self {
            shape,
            faces,
            vertices,
            edges,
            triangles,
            mesh_points: hull_points,
            aabb: (nvec(aabb.mins), nvec(aabb.maxs)),
            smoothing: 0.0,
            radius: 0.0,
        })
    }

    /// The same hull with the inside distance smoothed by log-sum-exp over the faces with length
    /// `tau` (the cuboid path's rounding; 0 = the most shallow face).
    pub fn with_smoothing(mut self, tau: f64) -> Self {
        self.smoothing = tau;
        self
    }

    /// The same hull grown by the rounding radius `r` (0 = sharp).
    pub fn with_radius(mut self, r: f64) -> Self {
        self.radius = r;
        self
    }

    /// Checks the smoothing length and rounding radius: finite, not negative, not both positive.
    pub fn check(&self) -> Result<(), SimError> {
        check_finite(
            "convex hull smoothing and radius",
            &[self.smoothing, self.radius],
        )?;
        if self.smoothing < 0.0 || self.radius < 0.0 {
            return Err(SimError::MalformedModel(format!(
                "convex hull: negative smoothing {} or radius {}",
                self.smoothing, self.radius
            )));
        }
        if self.smoothing > 0.0 && self.radius > 0.0 {
            return Err(SimError::MalformedModel(
                "convex hull: smoothing (rounds inwards) and radius (rounds outwards) exclude each other".into(),
            ));
        }
        Ok(())
    }

    /// parry's polyhedron of the (sharp) hull, for queries such as ray casts and intersection
    /// tests.
    pub fn polyhedron(&self) -> &ConvexPolyhedron {
        &self.shape
    }

    /// The faces, in parry's order.
    pub fn faces(&self) -> &[HullFace] {
        &self.faces
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }

    /// The edges as vertex index pairs.
    pub fn edges(&self) -> &[[usize; 2]] {
        &self.edges
    }

    /// The boundary triangles (indices into the points of [`ConvexHull::triangle_points`]).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The positions the triangles index (the hull's vertices as the hull algorithm returned
    /// them).
    pub fn triangle_points(&self) -> Vec<[f64; 3]> {
        self.mesh_points.iter().map(|p| [p.x, p.y, p.z]).collect()
    }

    /// The bounding box `(min, max)`.
    pub fn aabb(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.aabb
    }

    /// The log-sum-exp smoothing length `τ`.
    pub fn smoothing(&self) -> f64 {
        self.smoothing
    }

    /// The rounding radius `r`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The enclosed volume.
    pub fn volume(&self) -> f64 {
        volume(&self.mesh_points, &self.triangles)
    }

    /// Computes the mass, centre of mass and inertia tensor about it of the solid hull of
    /// `density` (parry's mass properties).
    pub fn mass_properties(&self, density: f64) -> (f64, Vector3<f64>, Matrix3<f64>) {
        let mp =
            MassProperties::from_convex_polyhedron(density, &self.mesh_points, &self.triangles);
        let i = mp.reconstruct_inertia_matrix();
        let inertia = Matrix3::from_fn(|r, c| i.col(c)[r]);
        (mp.mass(), nvec(mp.local_com), inertia)
    }

    /// The same hull moved into another frame: every point `x` becomes `rot · (x − origin)`.
    pub fn transformed(&self, origin: &Vector3<f64>, rot: &Matrix3<f64>) -> Result<Self, SimError> {
        let pts: Vec<[f64; 3]> = self
            .vertices
            .iter()
            .map(|v| (rot * (v - origin)).into())
            .collect();
        Ok(Self::from_points(&pts)?
            .with_smoothing(self.smoothing)
            .with_radius(self.radius))
    }

    /// The distance from `x` to the bounding box grown by the rounding radius (0 inside it).
    pub fn aabb_distance(&self, x: &Vector3<f64>) -> f64 {
        let (lo, hi) = &self.aabb;
        let mut d2 = 0.0;
        for k in 0..3 {
            let e = (lo[k] - x[k]).max(x[k] - hi[k]).max(0.0);
            d2 += e * e;
        }
        (d2.sqrt() - self.radius).max(0.0)
    }

    /// Decides which feature gives the signed distance of a point at `x` (values): `None` when
    /// the point lies outside the surface (no contact). Inside the hull the most shallow face
    /// (or the blend, with smoothing); in the rounding band outside it parry's closest feature.
    pub fn feature(&self, x: &Vector3<f64>) -> Option<(HullFeature, f64)> {
        let (mut m, mut best) = (f64::NEG_INFINITY, 0);
        for (k, f) in self.faces.iter().enumerate() {
            let s = f.normal.dot(x) - f.offset;
            if s > m {
                m = s;
                best = k;
            }
        }
        // The distance to a convex set is at least its largest face distance.
        if m >= self.radius {
            return None;
        }
        if m <= 0.0 {
            let feature = if self.smoothing > 0.0 {
                HullFeature::Blend
            } else {
                HullFeature::Face(best)
            };
            return Some((feature, m));
        }
        let (_, id) = self.shape.project_local_point_and_get_feature(pvec(x));
        let feature = match id {
            FeatureId::Face(i) => HullFeature::Face(i as usize),
            FeatureId::Edge(i) => HullFeature::Edge(i as usize),
            FeatureId::Vertex(i) => HullFeature::Vertex(i as usize),
            FeatureId::Unknown => return None,
        };
        Some((feature, m))
    }

    /// Evaluates the signed distance (negative inside the surface) and outward unit normal of
    /// the point `x` (hull frame, any scalar) for `feature` as [`ConvexHull::feature`] chose it
    /// with the largest face distance `m`; `None` when the evaluated point is not inside.
    pub fn signed_distance<P: Real>(
        &self,
        x: &Vector3<P>,
        feature: HullFeature,
        m: f64,
    ) -> Option<(P, Vector3<P>)> {
        let face = |f: &HullFace| {
            mul_d(x[0], f.normal[0]) + mul_d(x[1], f.normal[1]) + mul_d(x[2], f.normal[2])
                - P::cst(f.offset)
        };
        let (rho, n) = match feature {
            HullFeature::Blend => {
                // d = m + τ ln Σ_f exp((s_f − m)/τ); n = Σ_f softmax_f n_f, normalised.
                let tau = self.smoothing;
                let itau = P::cst(1.0 / tau);
                let mut total = P::zero();
                let mut gn = Vector3::zeros();
                for f in &self.faces {
                    let w = ((face(f) - P::cst(m)) * itau).exp();
                    total += w;
                    gn = Vector3::new(
                        gn[0] + mul_d(w, f.normal[0]),
                        gn[1] + mul_d(w, f.normal[1]),
                        gn[2] + mul_d(w, f.normal[2]),
                    );
                }
                let d = P::cst(m) + P::cst(tau) * total.ln();
                let g = scale3(&gn, P::one() / total);
                let norm = dot(&g, &g).sqrt();
                (d, scale3(&g, P::one() / norm))
            }
            HullFeature::Face(i) => {
                let f = &self.faces[i];
                (face(f), f.normal.map(P::cst))
            }
            HullFeature::Edge(i) => {
                let [a, b] = self.edges[i];
                let a = self.vertices[a];
                let u = (self.vertices[b] - a).normalize();
                let w = sub3(x, &a.map(P::cst));
                let along = mul_d(w[0], u[0]) + mul_d(w[1], u[1]) + mul_d(w[2], u[2]);
                let perp = sub3(&w, &u.map(|e| P::cst(e) * along));
                let rho = dot(&perp, &perp).sqrt();
                (rho, scale3(&perp, P::one() / rho))
            }
            HullFeature::Vertex(i) => {
                let w = sub3(x, &self.vertices[i].map(P::cst));
                let rho = dot(&w, &w).sqrt();
                (rho, scale3(&w, P::one() / rho))
            }
        };
        let d = rho - P::cst(self.radius);
        (d.re() < 0.0).then_some((d, n))
    }

    /// The principal frame of the solid hull of `density`: its mass, the centre of mass, the
    /// rotation `R` whose columns are the principal axes (identity when the inertia tensor is
    /// diagonal already) and the principal inertia.
    pub fn principal_frame(&self, density: f64) -> (f64, Vector3<f64>, Matrix3<f64>, [f64; 3]) {
        let (mass, com, i) = self.mass_properties(density);
        let scale = i.diagonal().abs().max().max(f64::MIN_POSITIVE);
        let off = [i[(0, 1)], i[(0, 2)], i[(1, 2)]];
        if off.iter().all(|e| e.abs() <= 1e-12 * scale) {
            return (
                mass,
                com,
                Matrix3::identity(),
                [i[(0, 0)], i[(1, 1)], i[(2, 2)]],
            );
        }
        let eig = SymmetricEigen::new(i);
        let mut r = eig.eigenvectors;
        if r.determinant() < 0.0 {
            r.set_column(2, &(-r.column(2)));
        }
        let e = eig.eigenvalues;
        (mass, com, r, [e[0], e[1], e[2]])
    }
}

/// The rotation vector of a rotation matrix (for a principal frame).
pub fn rotation_vector(r: &Matrix3<f64>) -> [f64; 3] {
    Rotation3::from_matrix_unchecked(*r).scaled_axis().into()
}

// the enclosed volume of an outward-oriented closed triangle mesh.
fn volume(points: &[PVec], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

// the bounding box of points.
fn bounds(points: &[PVec]) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        let v = nvec(*p);
        lo = lo.inf(&v);
        hi = hi.sup(&v);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::{ConvexHull, HullFeature};
    use crate::sim::dual::Dual;
    use crate::sim::scalar::seeded;
    use nalgebra::Vector3;

    fn cube() -> ConvexHull {
        let mut pts = Vec::new();
        for x in [-1.0, 1.0] {
            for y in [-1.0, 1.0] {
                for z in [-1.0, 1.0] {
                    pts.push([x, y, z]);
                }
            }
        }
        ConvexHull::from_points(&pts).unwrap()
    }

    #[test]
    fn a_cube_hull_has_six_faces_eight_vertices_and_volume_eight() {
        let h = cube();
        // parry's edge list also keeps the diagonals inside the merged square faces.
        assert_eq!((h.faces().len(), h.vertices().len()), (6, 8));
        assert!((h.volume() - 8.0).abs() < 1e-12);
        assert!(
            ConvexHull::from_points(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])
                .is_err()
        );
    }

    #[test]
    fn features_give_the_distance_and_its_exact_gradient() {
        let h = cube().with_radius(0.5);
        // (point, expected feature kind, expected distance)
        let cases = [
            ([0.2, 0.1, 0.7], "face", -0.8),
            ([1.2, 0.1, 0.3], "face", -0.3),
            ([1.2, 1.2, 0.3], "edge", 0.08f64.sqrt() - 0.5),
            ([1.2, 1.2, 1.2], "vertex", 0.12f64.sqrt() - 0.5),
        ];
        for (x, kind, d) in cases {
            let xv = Vector3::from(x);
            let (f, m) = h.feature(&xv).unwrap();
            let k = match f {
                HullFeature::Face(_) => "face",
                HullFeature::Edge(_) => "edge",
                HullFeature::Vertex(_) => "vertex",
                HullFeature::Blend => "blend",
            };
            assert_eq!(k, kind, "{x:?}");
            let xd: Vector3<Dual<3>> = Vector3::from_fn(|i, _| seeded(x[i], i));
            let (dist, n) = h.signed_distance(&xd, f, m).unwrap();
            assert!((dist.re - d).abs() < 1e-12, "{x:?}: {} vs {d}", dist.re);
            // the gradient of the distance is the normal.
            for i in 0..3 {
                assert!((dist.eps[i] - n[i].re).abs() < 1e-12, "{x:?}");
            }
        }
        assert!(h.feature(&Vector3::new(1.6, 0.0, 0.0)).is_none());
    }
}
