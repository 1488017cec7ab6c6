//! parry3d shapes of a task model's links at a design, in their body frames: each finger body's
//! deformed mesh as a triangle mesh (the mesh the studio draws), each object as its cuboid or its
//! sharp convex hull. Made once per design change and posed per query; what the design check
//! ([`super::design_check`]) and the studio's picking ray casts run on. parry works in glam
//! types: points and poses are converted here, at the boundary (docs/dependencies.md: why
//! parry3d-f64 0.31).
//!
//! A finger's meshes hold about 60 000 triangles, and building their bounding-volume trees is
//! most of what a query would cost. So a finger link keeps its vertices and its bounding box, and
//! its triangle mesh is built the first time a query gets past the box (a ray that enters it, a
//! box that overlaps another link's): a design change costs one pass over the vertices, and the
//! check at rest, where no two boxes of links that are not joined overlap, builds no mesh.

use std::sync::OnceLock;

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Matrix as PMat3, Pose, Rotation, Vector as PVec};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::SharedShape;

use super::error::TaskError;
use crate::morph::FingerGeometry;
use crate::sim::Model;

/// One link's shape: a finger link's mesh (built on first use) or an object's shape.
#[derive(Clone)]
enum LinkShape {
    /// A finger link: its body-frame vertices and triangles, their box, the mesh once built.
    Mesh {
        vertices: Vec<PVec>,
        triangles: Vec<[u32; 3]>,
        aabb: Aabb,
        built: OnceLock<Result<SharedShape, String>>,
    },
    /// An object's cuboid or convex hull.
    Solid(SharedShape),
}

/// What a bounds test uses for a link: a finger link's box, an object's own shape.
enum Bounding<'a> {
    Box(parry3d_f64::shape::Cuboid),
    Solid(&'a SharedShape),
}

impl Bounding<'_> {
    // the shape tested.
    fn shape(&self) -> &dyn parry3d_f64::shape::Shape {
        match self {
            Self::Box(c) => c,
            Self::Solid(s) => &***s,
        }
    }
}

/// The shapes of a model's links (body frames), one slot per link.
#[derive(Clone)]
pub struct LinkShapes {
    shapes: Vec<Option<LinkShape>>,
    names: Vec<String>,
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
pub(crate) fn pvec(v: &Vector3<f64>) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

/// A pose (rotation `rot` body to world, translation `pos`) as parry's.
pub fn parry_pose(rot: &Matrix3<f64>, pos: &Vector3<f64>) -> Pose {
    let col = |k: usize| PVec::new(rot[(0, k)], rot[(1, k)], rot[(2, k)]);
    let m = PMat3::from_cols(col(0), col(1), col(2));
    Pose::from_parts(pvec(pos), Rotation::from_mat3(&m).normalize())
}

impl LinkShapes {
    /// The shapes of `model`'s links at the design whose deformed finger is `geometry`: the
    /// first `geometry.bodies.len()` links are the finger bodies (their meshes in the body frame,
    /// the cage centre), the other links with a cuboid or a convex hull are the objects.
    pub fn new(model: &Model, geometry: &FingerGeometry) -> Result<Self, TaskError> {
        let finger = geometry.bodies.len();
        let mut shapes = Vec::with_capacity(model.links.len());
        for (i, link) in model.links.iter().enumerate() {
            let shape = if let Some(body) = geometry.bodies.get(i) {
                let c = body.centre;
                let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                let vertices: Vec<PVec> = (body.mesh.positions.iter())
                    .map(|p| {
                        let q = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
                        for k in 0..3 {
                            lo[k] = lo[k].min(q[k]);
                            hi[k] = hi[k].max(q[k]);
                        }
                        PVec::new(q[0], q[1], q[2])
                    })
                    .collect();
                let n = vertices.len() as u32;
                if vertices.is_empty() || body.mesh.triangles.iter().flatten().any(|&k| k >= n) {
                    return Err(TaskError::Invalid(format!(
                        "finger body {i} ({}): its deformed mesh has no vertices or indexes past them",
                        body.spec.component
                    )));
                }
                Some(LinkShape::Mesh {
                    aabb: Aabb::new(PVec::from(lo), PVec::from(hi)),
                    vertices,
                    triangles: body.mesh.triangles.clone(),
                    built: OnceLock::new(),
                })
            } else if let Some(hull) = &link.convex {
                Some(LinkShape::Solid(SharedShape::new(
                    hull.polyhedron().clone(),
                )))
            } else {
                (link.cuboid).map(|s| {
                    LinkShape::Solid(SharedShape::cuboid(0.5 * s[0], 0.5 * s[1], 0.5 * s[2]))
                })
            };
            shapes.push(shape);
        }
        let names = model.links.iter().map(|l| l.name.clone()).collect();
        Ok(Self {
            shapes,
            names,
            finger,
        })
    }

    /// The shape of link `link` (body frame), if it has one (a finger link's mesh is built on
    /// first use): an error when a finger link's mesh is no valid parry triangle mesh (it names
    /// the link).
    pub fn shape(&self, link: usize) -> Result<Option<&SharedShape>, TaskError> {
        match self.shapes.get(link).and_then(Option::as_ref) {
            None => Ok(None),
            Some(LinkShape::Solid(s)) => Ok(Some(s)),
            Some(LinkShape::Mesh {
                vertices,
                triangles,
                built,
                ..
            }) => built
                .get_or_init(|| {
                    SharedShape::trimesh(vertices.clone(), triangles.clone())
                        .map_err(|e| format!("{e:?}"))
                })
                .as_ref()
                .map(Some)
                .map_err(|e| {
                    TaskError::Invalid(format!(
                        "finger link {link} ({}): its deformed mesh is no parry triangle mesh: {e}",
                        self.names[link]
                    ))
                }),
        }
    }

    /// The world bounding box of link `link` posed by `pose`, if it has a shape.
    pub fn world_aabb(&self, link: usize, pose: &Pose) -> Option<Aabb> {
        match self.shapes.get(link)?.as_ref()? {
            LinkShape::Mesh { aabb, .. } => Some(aabb.transform_by(pose)),
            LinkShape::Solid(s) => Some(s.compute_aabb(pose)),
        }
    }

    // a finger link's box as a posed cuboid (an object as itself): what is tested before meshes.
    fn bounding(&self, link: usize, pose: &Pose) -> Option<(Bounding<'_>, Pose)> {
        match self.shapes.get(link)?.as_ref()? {
            LinkShape::Mesh { aabb, .. } => Some((
                Bounding::Box(parry3d_f64::shape::Cuboid::new(aabb.half_extents())),
                *pose * Pose::from_translation(aabb.center()),
            )),
            LinkShape::Solid(s) => Some((Bounding::Solid(s), *pose)),
        }
    }

    /// Whether links `a` and `b` posed by `pa` and `pb` may intersect: a finger link counts as
    /// its (oriented) bounding box, an object as itself. The cheap test that decides whether a
    /// finger link's mesh is worth building; `true` when either has no shape to test.
    pub fn bounds_intersect(&self, a: usize, pa: &Pose, b: usize, pb: &Pose) -> bool {
        let (Some((sa, qa)), Some((sb, qb))) = (self.bounding(a, pa), self.bounding(b, pb)) else {
            return true;
        };
        parry3d_f64::query::intersection_test(&qa, sa.shape(), &qb, sb.shape())
            .is_ok_and(|r| r.intersecting)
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

    /// The nearest link the ray from `origin` along the unit `dir` enters, with links posed by
    /// `poses` (one per link, world from body): `(link, distance)`; `None` when it hits none.
    /// `only` filters the links tried. A link whose box the ray misses is not tried further.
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
        for (i, pose) in poses.iter().enumerate().take(self.shapes.len()) {
            if !only(i) {
                continue;
            }
            let Some(aabb) = self.world_aabb(i, pose) else {
                continue;
            };
            match aabb.cast_local_ray(&ray, f64::MAX, true) {
                Some(t) if best.is_none_or(|(_, b)| t < b) => {}
                _ => continue,
            }
            if let Ok(Some(shape)) = self.shape(i)
                && let Some(t) = shape.cast_ray(pose, &ray, f64::MAX, true)
                && best.is_none_or(|(_, b)| t < b)
            {
                best = Some((i, t));
            }
        }
        best
    }
}
