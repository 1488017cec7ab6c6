//! parry3d shapes of a task model's links at a design, in their body frames: each finger body's
//! deformed mesh as a triangle mesh (the mesh the studio draws), each object as its cuboid or its
//! sharp convex hull. Built once per design change and posed per query; what the design check
//! ([`super::design_check`]) and the studio's picking ray casts run on. parry works in glam
//! types: points and poses are converted here, at the boundary (README: why parry3d-f64 0.31).

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::{Matrix as PMat3, Pose, Rotation, Vector as PVec};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::SharedShape;

use super::error::TaskError;
use crate::morph::FingerGeometry;
use crate::sim::Model;

/// The shapes of a model's links (body frames), one slot per link.
#[derive(Clone)]
pub struct LinkShapes {
    shapes: Vec<Option<SharedShape>>,
    finger: usize,
}

impl std::fmt::Debug for LinkShapes {
    // the link count and which links have a shape.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinkShapes")
            .field("links", &self.shapes.len())
            .field("finger", &self.finger)
            .field(
                "shaped",
                &self.shapes.iter().map(Option::is_some).collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// A nalgebra point as parry's.
pub fn pvec(v: &Vector3<f64>) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

/// A pose (rotation `rot` body to world, translation `pos`) as parry's.
pub fn parry_pose(rot: &Matrix3<f64>, pos: &Vector3<f64>) -> Pose {
    let col = |k: usize| PVec::new(rot[(0, k)], rot[(1, k)], rot[(2, k)]);
    let m = PMat3::from_cols(col(0), col(1), col(2));
    Pose::from_parts(pvec(pos), Rotation::from_mat3(&m).normalize())
}

impl LinkShapes {
    // finger bodies: the deformed meshes minus their cage centres; objects: cuboid or hull.
    /// The shapes of `model`'s links at the design whose deformed finger is `geometry`: the
    /// first `geometry.bodies.len()` links are the finger bodies (their meshes in the body frame,
    /// the cage centre), the other links with a cuboid or a convex hull are the objects.
    pub fn new(model: &Model, geometry: &FingerGeometry) -> Result<Self, TaskError> {
        let finger = geometry.bodies.len();
        let mut shapes = Vec::with_capacity(model.links.len());
        for (i, link) in model.links.iter().enumerate() {
            let shape = if let Some(body) = geometry.bodies.get(i) {
                let c = body.centre;
                let vertices = (body.mesh.positions.iter())
                    .map(|p| PVec::new(p[0] - c[0], p[1] - c[1], p[2] - c[2]))
                    .collect();
                let mesh = SharedShape::trimesh(vertices, body.mesh.triangles.clone())
                    .map_err(|e| {
                        TaskError::Invalid(format!(
                            "finger body {i} ({}): its deformed mesh is no parry triangle mesh: {e:?}",
                            body.spec.component
                        ))
                    })?;
                Some(mesh)
            } else if let Some(hull) = &link.convex {
                Some(SharedShape::new(hull.polyhedron().clone()))
            } else {
                link.cuboid
                    .map(|s| SharedShape::cuboid(0.5 * s[0], 0.5 * s[1], 0.5 * s[2]))
            };
            shapes.push(shape);
        }
        Ok(Self { shapes, finger })
    }

    /// The shape of link `link` (body frame), if it has one.
    pub fn shape(&self, link: usize) -> Option<&SharedShape> {
        self.shapes.get(link).and_then(Option::as_ref)
    }

    /// The number of links.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there are no links.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// The number of finger bodies (the first links).
    pub fn finger_links(&self) -> usize {
        self.finger
    }

    // the nearest hit of the ray over every shaped link posed by `poses`.
    /// The nearest link the ray from `origin` along the unit `dir` enters, with links posed by
    /// `poses` (one per link, world from body): `(link, distance)`; `None` when it hits none.
    /// `only` filters the links tried.
    pub fn cast_ray(
        &self,
        poses: &[Pose],
        origin: [f64; 3],
        dir: [f64; 3],
        only: impl Fn(usize) -> bool,
    ) -> Option<(usize, f64)> {
        let ray = Ray::new(
            PVec::new(origin[0], origin[1], origin[2]),
            PVec::new(dir[0], dir[1], dir[2]),
        );
        let mut best: Option<(usize, f64)> = None;
        for (i, (shape, pose)) in self.shapes.iter().zip(poses).enumerate() {
            let Some(shape) = shape else { continue };
            if !only(i) {
                continue;
            }
            if let Some(t) = shape.cast_ray(pose, &ray, f64::MAX, true)
                && best.is_none_or(|(_, b)| t < b)
            {
                best = Some((i, t));
            }
        }
        best
    }
}
