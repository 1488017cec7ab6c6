//! What the viewport draws, in world coordinates: the deformed finger posed by the simulator, the
//! scenario's objects (box, stake, plank) as shaded boxes and convex objects (a prism, a wedge, an
//! OBJ hull, Turn Wheel's wheel) as their hull's triangles (the mesh the simulator's contact
//! uses), the ground as a grid, the reach targets, the object's target pose as a wireframe ghost,
//! and during playback the contact points with force arrows and the fingertip trail.
//!
//! `FingerParts` caches the deformed meshes in their body frames (rebuilt when the design
//! changes); `SceneView::assemble` poses them for one set of link poses (rest pose or one step
//! of a rollout), so a playback frame only transforms vertices.

use std::sync::Arc;

use egui::Color32;

use super::geometry::{cross, f32x3, normalize, rotate, sub};
use crate::morph::FingerGeometry;
use crate::morph::NUM_HANDLES;
use crate::morph::Pose;
use crate::record::ContactSample;
use crate::sim::ConvexHull;
use crate::sim::Model;

/// Colour of object boxes (linear 0..1).
const OBJECT_COLOUR: [f32; 3] = [0.35, 0.55, 0.86];
/// Colour of a fixed object (the stake).
const FIXED_COLOUR: [f32; 3] = [0.55, 0.45, 0.36];
/// Colour of the target-pose ghost.
pub(crate) const GHOST: Color32 = Color32::from_rgba_premultiplied(120, 230, 140, 200);
/// Colour of the ground grid.
pub const GROUND: Color32 = Color32::from_rgba_premultiplied(90, 96, 110, 255);
/// Colour of the reach targets.
pub(crate) const TARGET: Color32 = Color32::from_rgb(230, 60, 210);
/// Colour of contact points.
pub(crate) const CONTACT: Color32 = Color32::from_rgb(255, 200, 0);
/// Colour of contact force arrows.
pub(crate) const FORCE: Color32 = Color32::from_rgb(255, 110, 20);
/// Colour of the fingertip trail.
pub(crate) const TRAIL: Color32 = Color32::from_rgb(60, 210, 90);
/// Half side of the drawn ground grid (scene units, cm).
const GROUND_HALF: f32 = 30.0;
/// Ground grid lines per side.
const GROUND_LINES: usize = 12;

/// One deformed finger body in its body frame (f32, ready to pose).
#[derive(Clone, Debug, Default)]
struct BodyPart {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    colour: [f32; 3],
    /// The cage handles in the body frame (only for the first body of each structure).
    cage: Option<[[f32; 3]; NUM_HANDLES]>,
}

/// The deformed finger bodies in their body frames, with vertex normals: rebuilt per design.
#[derive(Clone, Debug, Default)]
pub(crate) struct FingerParts {
    bodies: Vec<BodyPart>,
}

impl FingerParts {
    // body-frame meshes, normals and one cage per structure of a deformed finger.
    /// The body-frame parts of `geometry`.
    pub fn new(geometry: &FingerGeometry) -> Self {
        let mut last_structure = None;
        let bodies = geometry
            .bodies
            .iter()
            .map(|body| {
                let c = body.centre;
                let to_body = |p: &[f64; 3]| {
                    [
                        (p[0] - c[0]) as f32,
                        (p[1] - c[1]) as f32,
                        (p[2] - c[2]) as f32,
                    ]
                };
                let positions: Vec<[f32; 3]> = body.mesh.positions.iter().map(to_body).collect();
                let n = positions.len() as u32;
                let triangles: Vec<[u32; 3]> = body
                    .mesh
                    .triangles
                    .iter()
                    .filter(|t| t.iter().all(|&i| i < n))
                    .copied()
                    .collect();
                let normals = vertex_normals(&positions, &triangles);
                let cage = (last_structure != Some(body.spec.structure)).then(|| {
                    last_structure = Some(body.spec.structure);
                    body.cage.map(|h| to_body(&h))
                });
                BodyPart {
                    positions,
                    normals,
                    triangles,
                    colour: body_colour(body.spec.component),
                    cage,
                }
            })
            .collect();
        Self { bodies }
    }
}

/// How an object link is drawn: its box (body frame, centred at `centre`) and, for a convex
/// object, the hull drawn in its place.
#[derive(Clone, Debug)]
pub(crate) struct StageObject {
    /// Side lengths of the object's box (a hull's: its body-frame bounding box).
    pub size: [f64; 3],
    /// Centre of that box in the body frame (zero for a cuboid).
    pub centre: [f64; 3],
    /// Whether the link is fixed (the stake).
    pub fixed: bool,
    /// The convex hull drawn instead of the box (body frame), if the object is convex.
    pub hull: Option<Arc<ConvexHull>>,
}

impl StageObject {
    // a link's drawn object: its hull (with its bounding box) or its cuboid, if it has either.
    /// The drawn object of a model link: its convex hull (boxed by the hull's bounding box, or by
    /// the object's box when the body frame is the box's) or its cuboid; `None` for neither.
    pub fn of_link(link: &crate::sim::Link) -> Option<Self> {
        let fixed = link.joint.ndof() == 0;
        match (&link.convex, link.cuboid) {
            (Some(hull), cuboid) => {
                let (lo, hi) = hull.aabb();
                let (size, centre) = match cuboid {
                    Some(size) => (size, [0.0; 3]),
                    None => (
                        [0, 1, 2].map(|k| hi[k] - lo[k]),
                        [0, 1, 2].map(|k| 0.5 * (hi[k] + lo[k])),
                    ),
                };
                Some(Self {
                    size,
                    centre,
                    fixed,
                    hull: Some(hull.clone()),
                })
            }
            (None, Some(size)) => Some(Self {
                size,
                centre: [0.0; 3],
                fixed,
                hull: None,
            }),
            (None, None) => None,
        }
    }
}

/// The fixed parts of a scenario's scene: link objects, ground, targets, the target pose.
#[derive(Clone, Debug, Default)]
pub(crate) struct Stage {
    /// Per model link: how it is drawn if it is an object (a box or a convex hull).
    pub boxes: Vec<Option<StageObject>>,
    /// The ground plane `(origin, normal)`.
    pub ground: Option<([f64; 3], [f64; 3])>,
    /// Reach targets (world).
    pub targets: Vec<[f64; 3]>,
    /// The object's target pose, where the loss has one: `(link, pose)`.
    pub ghost: Option<(usize, Pose)>,
}

impl Stage {
    // the objects (cuboids, hulls) of every link and the ground of a model.
    /// The stage of `model` with `targets` and an optional target-pose ghost.
    pub fn new(model: &Model, targets: Vec<[f64; 3]>, ghost: Option<(usize, Pose)>) -> Self {
        let boxes = model.links.iter().map(StageObject::of_link).collect();
        let ground = model.ground.as_ref().map(|g| {
            (
                [g.origin.x, g.origin.y, g.origin.z],
                [g.normal.x, g.normal.y, g.normal.z],
            )
        });
        Self {
            boxes,
            ground,
            targets,
            ghost,
        }
    }
}

/// A line segment in world coordinates with its colour and width (points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Line3 {
    /// Start and end.
    pub ends: [[f32; 3]; 2],
    /// Colour.
    pub colour: Color32,
    /// Width in points.
    pub width: f32,
}

/// A dot in world coordinates with its colour and radius (points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dot3 {
    /// Centre.
    pub at: [f32; 3],
    /// Colour.
    pub colour: Color32,
    /// Radius in points.
    pub radius: f32,
}

/// What one frame shows during playback: contacts with their forces and the fingertip trail.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Overlay<'a> {
    /// Active contacts.
    pub contacts: &'a [ContactSample],
    /// Arrow length per unit force.
    pub force_scale: f64,
    /// Fingertip positions so far.
    pub trail: &'a [[f64; 3]],
}

/// A drawn object's box (an object link's cuboid, or a convex object's bounding box) as posed
/// in this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PosedBox {
    /// The model link it belongs to.
    pub link: usize,
    /// Whether the object is drawn as a convex hull (its box is then only its bounds).
    pub hull: bool,
    /// Centre (world).
    pub centre: [f32; 3],
    /// Row-major rotation, box frame to world.
    pub rotation: [[f32; 3]; 3],
    /// Half side lengths.
    pub half: [f32; 3],
    /// Whether the link is fixed (the stake).
    pub fixed: bool,
}

/// The whole scene of one frame in world coordinates, ready to project.
#[derive(Clone, Debug, Default)]
pub struct SceneView {
    /// All shaded vertices (finger bodies, then objects).
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Base colour of each vertex.
    pub colours: Vec<[f32; 3]>,
    /// Shaded triangles, indexing `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Number of finger triangles (they come first).
    pub finger_triangles: usize,
    /// Cage handles, 14 per finger structure.
    pub handles: Vec<[f32; 3]>,
    /// The ground grid, drawn under the shaded meshes.
    pub(crate) ground: Vec<Line3>,
    /// Lines drawn over the shaded meshes (ghost, force arrows, trail).
    pub(crate) lines: Vec<Line3>,
    /// Dots drawn over the shaded meshes (targets, contacts).
    pub(crate) dots: Vec<Dot3>,
    /// The object boxes drawn, as posed.
    pub boxes: Vec<PosedBox>,
    /// Per drawn object (in [`SceneView::boxes`] order), the range of its triangles.
    pub object_triangles: Vec<std::ops::Range<usize>>,
    /// The reach targets (world).
    pub targets: Vec<[f32; 3]>,
    /// Centroid of the finger vertices.
    pub finger_centroid: [f32; 3],
    /// Bounds of the finger vertices `(min, max)`.
    pub finger_bounds: ([f32; 3], [f32; 3]),
    /// Bounds of everything but the ground grid `(min, max)`.
    pub bounds: ([f32; 3], [f32; 3]),
}

impl SceneView {
    /// Assembles a frame: finger body `i` is posed by `poses[i]`, link `k`'s box by `poses[k]`
    /// (one pose per model link, finger bodies first), then the ghost, targets, contacts and
    /// trail of the overlay, and the ground.
    pub(crate) fn assemble(
        &mut self,
        finger: &FingerParts,
        stage: &Stage,
        poses: &[Pose],
        overlay: &Overlay<'_>,
    ) {
        self.clear();
        self.add_finger(finger, poses);
        self.add_objects(stage, poses);
        self.add_ghost(stage);
        self.add_marks(stage, overlay);
        let mut all = self.positions.clone();
        all.extend(stage.targets.iter().map(|t| f32x3(*t)));
        self.bounds = bounds(&all);
        if let Some((origin, normal)) = stage.ground {
            self.add_ground(origin, normal);
        }
    }

    // an empty frame.
    fn clear(&mut self) {
        self.positions.clear();
        self.normals.clear();
        self.colours.clear();
        self.triangles.clear();
        self.handles.clear();
        self.ground.clear();
        self.lines.clear();
        self.dots.clear();
        self.boxes.clear();
        self.object_triangles.clear();
        self.targets.clear();
    }

    // the finger's bodies posed, their cage handles, bounds and centroid.
    fn add_finger(&mut self, finger: &FingerParts, poses: &[Pose]) {
        for (body, pose) in finger.bodies.iter().zip(poses) {
            let (r, t) = pose_f32(pose);
            let base = self.positions.len() as u32;
            self.positions
                .extend(body.positions.iter().map(|p| apply(&r, &t, *p)));
            self.normals
                .extend(body.normals.iter().map(|n| rotate(&r, *n)));
            self.colours
                .extend(std::iter::repeat_n(body.colour, body.positions.len()));
            self.triangles
                .extend(body.triangles.iter().map(|t| t.map(|i| i + base)));
            if let Some(cage) = &body.cage {
                self.handles.extend(cage.iter().map(|h| apply(&r, &t, *h)));
            }
        }
        self.finger_triangles = self.triangles.len();
        let n_finger = self.positions.len();
        let (lo, hi) = bounds(&self.positions);
        self.finger_bounds = (lo, hi);
        let count = n_finger.max(1) as f32;
        let sum = self
            .positions
            .iter()
            .fold([0.0f32; 3], |s, p| [s[0] + p[0], s[1] + p[1], s[2] + p[2]]);
        self.finger_centroid = sum.map(|v| v / count);
    }

    // the stage's boxes and hulls posed by their links.
    fn add_objects(&mut self, stage: &Stage, poses: &[Pose]) {
        for (k, b) in stage.boxes.iter().enumerate() {
            if let (Some(o), Some(pose)) = (b, poses.get(k)) {
                let colour = if o.fixed { FIXED_COLOUR } else { OBJECT_COLOUR };
                let first = self.triangles.len();
                match &o.hull {
                    Some(hull) => self.add_hull(hull, pose, colour),
                    None => self.add_box(o.size, pose, colour),
                }
                self.object_triangles.push(first..self.triangles.len());
                let (rotation, t) = pose_f32(pose);
                self.boxes.push(PosedBox {
                    link: k,
                    hull: o.hull.is_some(),
                    centre: apply(&rotation, &t, f32x3(o.centre)),
                    rotation,
                    half: o.size.map(|s| 0.5 * s as f32),
                    fixed: o.fixed,
                });
            }
        }
    }

    // the goal pose's ghost: the edges of the object at its goal.
    fn add_ghost(&mut self, stage: &Stage) {
        if let Some((k, pose)) = &stage.ghost
            && let Some(Some(o)) = stage.boxes.get(*k)
        {
            let edges = match &o.hull {
                Some(hull) => hull_edges(hull, pose),
                None => box_edges(o.size, pose),
            };
            for ends in edges {
                self.lines.push(Line3 {
                    ends,
                    colour: GHOST,
                    width: 1.5,
                });
            }
        }
    }

    // the targets, the contacts with their forces and the fingertip trail.
    fn add_marks(&mut self, stage: &Stage, overlay: &Overlay<'_>) {
        for t in &stage.targets {
            self.targets.push(f32x3(*t));
            self.dots.push(Dot3 {
                at: f32x3(*t),
                colour: TARGET,
                radius: 6.0,
            });
        }
        for c in overlay.contacts {
            let p = f32x3(c.point);
            let tip = f32x3([0, 1, 2].map(|i| c.point[i] + c.force[i] * overlay.force_scale));
            self.dots.push(Dot3 {
                at: p,
                colour: CONTACT,
                radius: 3.0,
            });
            self.lines.push(Line3 {
                ends: [p, tip],
                colour: FORCE,
                width: 2.0,
            });
        }
        for w in overlay.trail.windows(2) {
            self.lines.push(Line3 {
                ends: [f32x3(w[0]), f32x3(w[1])],
                colour: TRAIL,
                width: 2.0,
            });
        }
    }

    // 24 flat-shaded vertices and 12 triangles of a posed box.
    fn add_box(&mut self, size: [f64; 3], pose: &Pose, colour: [f32; 3]) {
        let (r, t) = pose_f32(pose);
        let h = size.map(|s| 0.5 * s as f32);
        // each face: outward normal axis and sign; corners counter-clockwise seen from outside.
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut corners = [[0.0f32; 3]; 4];
                for (k, (a, b)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .into_iter()
                    .enumerate()
                {
                    let mut c = [0.0; 3];
                    c[axis] = sign * h[axis];
                    c[u] = a * h[u];
                    c[v] = sign * b * h[v];
                    corners[k] = c;
                }
                let mut n = [0.0; 3];
                n[axis] = sign;
                let base = self.positions.len() as u32;
                for c in corners {
                    self.positions.push(apply(&r, &t, c));
                    self.normals.push(rotate(&r, n));
                    self.colours.push(colour);
                }
                self.triangles.push([base, base + 1, base + 2]);
                self.triangles.push([base, base + 2, base + 3]);
            }
        }
    }

    // the hull's boundary triangles, flat shaded (3 vertices each with the face normal), posed.
    fn add_hull(&mut self, hull: &ConvexHull, pose: &Pose, colour: [f32; 3]) {
        let (r, t) = pose_f32(pose);
        let points: Vec<[f32; 3]> = hull.triangle_points().into_iter().map(f32x3).collect();
        for tri in hull.triangles() {
            let [a, b, c] = tri.map(|i| points[i as usize]);
            let n = rotate(&r, normalize(cross(sub(b, a), sub(c, a))));
            let base = self.positions.len() as u32;
            for p in [a, b, c] {
                self.positions.push(apply(&r, &t, p));
                self.normals.push(n);
                self.colours.push(colour);
            }
            self.triangles.push([base, base + 1, base + 2]);
        }
    }

    // a square grid in the ground plane around the scene's footprint.
    fn add_ground(&mut self, origin: [f64; 3], normal: [f64; 3]) {
        let n = normalize(f32x3(normal));
        let a = if n[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = normalize(cross(n, a));
        let v = cross(n, u);
        let o = f32x3(origin);
        let at = |s: f32, r: f32| [0, 1, 2].map(|k| o[k] + s * u[k] + r * v[k]);
        for i in 0..=GROUND_LINES {
            let s = -GROUND_HALF + 2.0 * GROUND_HALF * i as f32 / GROUND_LINES as f32;
            for ends in [
                [at(s, -GROUND_HALF), at(s, GROUND_HALF)],
                [at(-GROUND_HALF, s), at(GROUND_HALF, s)],
            ] {
                self.ground.push(Line3 {
                    ends,
                    colour: GROUND,
                    width: 1.0,
                });
            }
        }
    }
}

// the 12 edges of a posed box.
fn box_edges(size: [f64; 3], pose: &Pose) -> Vec<[[f32; 3]; 2]> {
    let (r, t) = pose_f32(pose);
    let h = size.map(|s| 0.5 * s as f32);
    let corner = |i: usize| {
        apply(
            &r,
            &t,
            [0, 1, 2].map(|k| if (i >> k) & 1 == 1 { h[k] } else { -h[k] }),
        )
    };
    let mut edges = Vec::with_capacity(12);
    for i in 0..8usize {
        for k in 0..3 {
            let j = i | (1 << k);
            if j != i {
                edges.push([corner(i), corner(j)]);
            }
        }
    }
    edges
}

// the edges of a posed hull.
fn hull_edges(hull: &ConvexHull, pose: &Pose) -> Vec<[[f32; 3]; 2]> {
    let (r, t) = pose_f32(pose);
    let v = hull.vertices();
    hull.edges()
        .iter()
        .map(|e| e.map(|i| apply(&r, &t, [v[i].x as f32, v[i].y as f32, v[i].z as f32])))
        .collect()
}

// area-weighted unit vertex normals.
fn vertex_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut normals = vec![[0.0f32; 3]; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        for &i in t {
            let m = &mut normals[i as usize];
            *m = [m[0] + n[0], m[1] + n[1], m[2] + n[2]];
        }
    }
    normals.iter().map(|n| normalize(*n)).collect()
}

// a pose as an f32 row-major rotation and translation.
fn pose_f32(p: &Pose) -> ([[f32; 3]; 3], [f32; 3]) {
    (p.rotation.map(f32x3), f32x3(p.translation))
}

// R p + t.
#[inline]
fn apply(r: &[[f32; 3]; 3], t: &[f32; 3], p: [f32; 3]) -> [f32; 3] {
    let q = rotate(r, p);
    [q[0] + t[0], q[1] + t[1], q[2] + t[2]]
}

// axis-aligned bounds of points (a unit box for no points).
pub(crate) fn bounds(points: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    if points.is_empty() {
        return ([-1.0; 3], [1.0; 3]);
    }
    points.iter().fold(
        ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
                [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
            )
        },
    )
}

// base colour (linear 0..1) of a component's bodies.
fn body_colour(component: &str) -> [f32; 3] {
    match component {
        "palm" => [0.62, 0.66, 0.74],
        c if c.starts_with("knuckle") => [0.55, 0.62, 0.85],
        c if c.starts_with("joint") => [0.45, 0.55, 0.80],
        "tip" => [0.95, 0.62, 0.38],
        _ => [0.85, 0.82, 0.76],
    }
}

#[cfg(test)]
mod tests;
