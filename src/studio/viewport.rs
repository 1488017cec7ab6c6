//! The 3D viewport: the scene of a [`SceneView`] (the posed finger, the objects, the ground grid,
//! targets, the target-pose ghost, contacts and the fingertip trail), shaded and depth-sorted for
//! egui's painter, with the cages as wireframes and handle dots on top.
//!
//! Everything is drawn with plain egui shapes, so it needs no GPU: vertices are projected by the
//! [`OrbitCamera`], back faces are culled in screen space, vertices are lit (Lambert, a headlight
//! plus a fixed key light), and the front faces are sorted far to near (painter's algorithm) into
//! one [`egui::Mesh`]. That mesh is cached and rebuilt only when the design or the camera changes.

use std::sync::Arc;

use egui::{Color32, Pos2, Rect, Sense, Shape, Stroke, epaint::Vertex};

use super::camera::{OrbitCamera, Projected};
use super::geometry::{Ray, dot, normalize, sub};
use super::raster::Canvas;
use super::scene_view::{Line3, SceneView};
use super::task_handles::{HandleShape, PickScene, Picked, TaskHandle, pick};
use crate::morph::{CAGE_FACES, NUM_HANDLES};

/// Label of the button that restores the initial camera.
pub(crate) const RESET_VIEW: &str = "Reset view";

/// Ambient light level.
const AMBIENT: f32 = 0.22;
/// Weight of the headlight (light from the eye).
const HEADLIGHT: f32 = 0.55;
/// Weight of the fixed key light.
const KEY_LIGHT: f32 = 0.35;
/// Direction towards the key light (world, z up), not normalised.
const KEY_DIR: [f32; 3] = [0.3, -0.6, 0.9];
/// Viewport background.
pub(crate) const BACKGROUND: Color32 = Color32::from_rgb(28, 31, 38);
/// Cage wireframe colour.
const CAGE_EDGE: Color32 = Color32::from_rgba_premultiplied(120, 200, 255, 170);
/// Corner handle colour.
const CORNER_HANDLE: Color32 = Color32::from_rgb(255, 210, 80);
/// Face-centre handle colour.
const FACE_HANDLE: Color32 = Color32::from_rgb(90, 230, 200);

/// Colour of the task's point handles (box faces, targets).
const TASK_HANDLE: Color32 = Color32::from_rgb(250, 250, 250);

/// What the designer did to the task handles in the viewport this frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ViewportOutput {
    /// A handle was grabbed: its index, the world point grabbed and the viewing direction.
    pub grabbed: Option<(usize, [f32; 3], [f32; 3])>,
    /// The mouse ray while a handle is dragged.
    pub drag_ray: Option<Ray>,
    /// The dragged handle was let go.
    pub released: bool,
    /// A click (no drag): the finger link under the mouse (model link index), or `None` for
    /// anything else (which clears a selection).
    pub clicked: Option<Option<usize>>,
}

/// What the viewport drew in its last frame (for tests and diagnostics).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Triangles in the scene.
    pub triangles_total: usize,
    /// Front-facing triangles drawn.
    pub triangles_drawn: usize,
    /// Screen positions (points) of the cage handles, 14 per cage in handle order, one cage per
    /// finger structure (palm, knuckle, joint 0, phalanx 0, ..., tip); `[NaN, NaN]` for a handle
    /// behind the eye.
    pub handles: Vec<[f32; 2]>,
    /// Screen position of the centroid of the finger's vertices, if in front of the eye.
    pub mesh_centroid: Option<[f32; 2]>,
    /// Screen bounding box `[min x, min y, max x, max y]` of the drawn finger triangles.
    pub mesh_bounds: Option<[f32; 4]>,
    /// Screen bounding box of everything drawn but the ground grid (finger, objects, targets).
    pub scene_bounds: Option<[f32; 4]>,
    /// Dots drawn (targets, contact points).
    pub dots: usize,
    /// Overlay lines drawn (ghost edges, force arrows, trail segments; not the ground grid).
    pub lines: usize,
    /// The viewport rectangle.
    pub rect: [f32; 4],
    /// Screen positions of the task handles (a box's centre, a point handle), in the order
    /// of `super::task_handles::task_handles`; `[NaN, NaN]` behind the eye.
    pub task_handles: Vec<[f32; 2]>,
    /// Times the shaded mesh has been rebuilt (not counting frames served from the cache).
    pub rebuilds: u64,
}

/// The cached shaded frame and the key it was built for.
#[derive(Clone, Debug)]
struct CachedFrame {
    /// Design revision, camera and rectangle the mesh was built for.
    key: (u64, OrbitCamera, Rect),
    /// The depth-sorted shaded mesh.
    mesh: Arc<egui::Mesh>,
    /// Screen positions of the handles (NaN when behind the eye).
    handles: Vec<Pos2>,
    /// Projected ground lines and overlay lines (colour, width).
    ground: Vec<([Pos2; 2], Stroke)>,
    /// Projected overlay lines.
    lines: Vec<([Pos2; 2], Stroke)>,
    /// Projected dots (centre, radius, colour).
    dots: Vec<(Pos2, f32, Color32)>,
}

/// The 3D viewport: camera, scene cache and what was drawn last.
#[derive(Clone, Debug)]
pub struct Viewport {
    camera: OrbitCamera,
    home: OrbitCamera,
    cache: Option<CachedFrame>,
    stats: FrameStats,
    projected: Vec<Option<Projected>>,
    order: Vec<(f32, u32)>,
    // a task handle is being dragged (drags do not orbit then).
    grabbing: bool,
}

impl Viewport {
    // a viewport whose home camera frames the whole scene.
    /// A viewport whose home camera frames `view` (see [`Viewport::frame`]).
    pub fn new(view: &SceneView) -> Self {
        let home = home_camera(view);
        Self {
            camera: home,
            home,
            cache: None,
            stats: FrameStats::default(),
            projected: Vec::new(),
            order: Vec::new(),
            grabbing: false,
        }
    }

    // re-home the camera on the scene; the current camera moves too unless the user moved it.
    /// Frames `view` (finger, objects, targets): the new home camera. The current camera
    /// follows when it was at home (the designer did not orbit or zoom), so the finger stays in
    /// view as the design grows.
    pub fn frame(&mut self, view: &SceneView) {
        let home = home_camera(view);
        if self.camera == self.home {
            self.camera = home;
        }
        self.home = home;
    }

    /// Makes `home` the home camera; the current camera follows when it was at home.
    pub fn set_home(&mut self, home: OrbitCamera) {
        if self.camera == self.home {
            self.camera = home;
        }
        self.home = home;
    }

    /// Frames the box `lo..hi` (a scene's bounds, or a rollout's over its states): a new home
    /// camera when the box left the home camera's framing sphere or shrank well inside it. The
    /// current camera follows when it was at home; when the designer moved it, it stays (their
    /// view of a design edit), unless `always` (a fine-tune's result): then it takes the home's
    /// target and distance, keeping the designer's yaw and pitch. So a fine-tune's grown finger
    /// and its object never end out of view, nor the camera zoomed onto a part of them.
    pub fn frame_bounds(&mut self, lo: [f32; 3], hi: [f32; 3], always: bool) {
        let at_home = self.camera == self.home;
        let rehome = self.box_needs_framing(lo, hi);
        if rehome {
            self.home = framing_bounds(lo, hi);
        }
        if at_home {
            self.camera = self.home;
        } else if always {
            self.camera.target = self.home.target;
            self.camera.distance = self.home.distance;
            self.camera.home_distance = self.home.home_distance;
            self.camera.fov_y = self.home.fov_y;
        }
    }

    // whether lo..hi is no longer inside the home camera's framing sphere, or shrank well in it.
    fn box_needs_framing(&self, lo: [f32; 3], hi: [f32; 3]) -> bool {
        let t = self.home.target;
        let r = self.home.distance * (0.5 * self.home.fov_y).sin() / 1.15;
        [lo, hi].iter().any(|p| {
            let d = [p[0] - t[0], p[1] - t[1], p[2] - t[2]];
            dot(d, d).sqrt() > 1.1 * r
        }) || dot(sub(hi, lo), sub(hi, lo)).sqrt() < 0.5 * r
    }

    /// The current camera.
    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }

    /// The current camera, to move it programmatically.
    pub fn camera_mut(&mut self) -> &mut OrbitCamera {
        &mut self.camera
    }

    // restore the camera the viewport started with.
    /// Restores the initial camera.
    pub fn reset_view(&mut self) {
        self.camera = self.home;
    }

    /// What the last frame drew.
    pub fn stats(&self) -> &FrameStats {
        &self.stats
    }

    // allocate the rest of `ui`, handle picking, orbit/zoom/reset and paint revision `rev`.
    /// Shows the viewport in the remaining space of `ui`: a drag that starts on one of
    /// `handles` drags it (see the returned [`ViewportOutput`]), any other drag orbits, a click
    /// on a finger link selects it, scroll zooms, a "Reset view" button. Picking ray-casts
    /// `scene`'s shapes. `rev` must change whenever `view` does.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        view: &SceneView,
        rev: u64,
        handles: &[TaskHandle],
        scene: &PickScene,
    ) -> ViewportOutput {
        let mut out = ViewportOutput::default();
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        let proj = self.camera.projector(rect);
        if response.drag_started() {
            let origin = ui.input(|i| i.pointer.press_origin());
            if let Some(Picked::Handle(i, at)) =
                origin.and_then(|p| pick(handles, view, scene, &proj, p))
            {
                self.grabbing = true;
                out.grabbed = Some((i, at, proj.forward()));
            }
        }
        if response.clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            out.clicked = Some(match pick(handles, view, scene, &proj, p) {
                Some(Picked::Link(link)) => Some(link),
                _ => None,
            });
        }
        if response.dragged() {
            if self.grabbing {
                out.drag_ray = response.interact_pointer_pos().map(|p| proj.ray(p));
            } else {
                let d = response.drag_delta();
                self.camera.orbit(d.x, d.y);
            }
        }
        if self.grabbing && !response.dragged() {
            self.grabbing = false;
            out.released = true;
        }
        if response.hovered() {
            let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            if scroll != 0.0 {
                self.camera.zoom(scroll);
            }
            if pinch != 1.0 && pinch > 0.0 {
                self.camera.zoom(pinch.ln() / 0.004);
            }
        }
        let key = (rev, self.camera, rect);
        if self.cache.as_ref().is_none_or(|c| c.key != key) {
            self.rebuild_frame(key, view);
        }
        self.paint(ui, rect);
        self.paint_task_handles(ui, rect, view, handles);
        // the button goes on top of the painted scene; a reset shows from the next frame on.
        let button_rect =
            Rect::from_min_size(rect.min + egui::vec2(8.0, 8.0), egui::vec2(92.0, 24.0));
        if ui.put(button_rect, egui::Button::new(RESET_VIEW)).clicked() {
            self.reset_view();
            ui.ctx().request_repaint();
        }
        out
    }

    // ring the point handles and record every handle's screen position.
    fn paint_task_handles(
        &mut self,
        ui: &egui::Ui,
        rect: Rect,
        view: &SceneView,
        handles: &[TaskHandle],
    ) {
        let proj = self.camera.projector(rect);
        let painter = ui.painter_at(rect);
        let nan = [f32::NAN; 2];
        self.stats.task_handles = handles
            .iter()
            .map(|h| {
                let at = match h.shape {
                    HandleShape::Box(k) => view.boxes.get(k).map(|b| b.centre),
                    HandleShape::Target(k) => view.targets.get(k).copied(),
                    HandleShape::Point { at, .. } => Some(at),
                };
                let Some(q) = at.and_then(|p| proj.project(p)) else {
                    return nan;
                };
                if !matches!(h.shape, HandleShape::Box(_)) {
                    painter.circle_stroke(q.pos, 5.0, Stroke::new(1.5, TASK_HANDLE));
                }
                [q.pos.x, q.pos.y]
            })
            .collect();
    }

    // project, cull, light and depth-sort the scene into a new cached mesh and refresh the stats.
    fn rebuild_frame(&mut self, key: (u64, OrbitCamera, Rect), scene: &SceneView) {
        let rect = key.2;
        let proj = self.camera.projector(rect);
        self.projected.clear();
        self.projected
            .extend(scene.positions.iter().map(|&p| proj.project(p)));
        let mut mesh = lit_vertices(scene, &self.projected, &proj, rect);
        self.order.clear();
        let mut lo = [f32::INFINITY; 2];
        let mut hi = [f32::NEG_INFINITY; 2];
        let mut scene_lo = [f32::INFINITY; 2];
        let mut scene_hi = [f32::NEG_INFINITY; 2];
        let mut finger_drawn = 0;
        for (t, tri) in scene.triangles.iter().enumerate() {
            let [Some(a), Some(b), Some(c)] = tri.map(|i| self.projected[i as usize]) else {
                continue;
            };
            let (ab, ac) = (b.pos - a.pos, c.pos - a.pos);
            // counter-clockwise from outside is clockwise on the y-down screen: area < 0 faces us.
            if ab.x * ac.y - ab.y * ac.x >= 0.0 {
                continue;
            }
            for q in [a, b, c] {
                scene_lo = [scene_lo[0].min(q.pos.x), scene_lo[1].min(q.pos.y)];
                scene_hi = [scene_hi[0].max(q.pos.x), scene_hi[1].max(q.pos.y)];
                if t < scene.finger_triangles {
                    lo = [lo[0].min(q.pos.x), lo[1].min(q.pos.y)];
                    hi = [hi[0].max(q.pos.x), hi[1].max(q.pos.y)];
                }
            }
            finger_drawn += usize::from(t < scene.finger_triangles);
            self.order.push((a.depth + b.depth + c.depth, t as u32));
        }
        self.order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        mesh.indices.reserve(3 * self.order.len());
        for &(_, t) in &self.order {
            mesh.indices.extend_from_slice(&scene.triangles[t as usize]);
        }
        let handles: Vec<Pos2> = scene
            .handles
            .iter()
            .map(|&h| {
                proj.project(h)
                    .map_or(Pos2::new(f32::NAN, f32::NAN), |q| q.pos)
            })
            .collect();
        let project_lines = |lines: &[Line3]| -> Vec<([Pos2; 2], Stroke)> {
            lines
                .iter()
                .filter_map(|l| {
                    let a = proj.project(l.ends[0])?;
                    let b = proj.project(l.ends[1])?;
                    Some(([a.pos, b.pos], Stroke::new(l.width, l.colour)))
                })
                .collect()
        };
        let ground = project_lines(&scene.ground);
        let lines = project_lines(&scene.lines);
        let dots: Vec<(Pos2, f32, Color32)> = scene
            .dots
            .iter()
            .filter_map(|d| Some((proj.project(d.at)?.pos, d.radius, d.colour)))
            .collect();
        for (p, _, _) in &dots {
            scene_lo = [scene_lo[0].min(p.x), scene_lo[1].min(p.y)];
            scene_hi = [scene_hi[0].max(p.x), scene_hi[1].max(p.y)];
        }
        self.stats = FrameStats {
            triangles_total: scene.triangles.len(),
            triangles_drawn: self.order.len(),
            handles: handles.iter().map(|p| [p.x, p.y]).collect(),
            mesh_centroid: proj
                .project(scene.finger_centroid)
                .map(|q| [q.pos.x, q.pos.y]),
            mesh_bounds: (finger_drawn > 0).then_some([lo[0], lo[1], hi[0], hi[1]]),
            scene_bounds: scene_lo[0].is_finite().then_some([
                scene_lo[0],
                scene_lo[1],
                scene_hi[0],
                scene_hi[1],
            ]),
            dots: dots.len(),
            lines: lines.len(),
            rect: [rect.min.x, rect.min.y, rect.max.x, rect.max.y],
            task_handles: std::mem::take(&mut self.stats.task_handles),
            rebuilds: self.stats.rebuilds + 1,
        };
        self.cache = Some(CachedFrame {
            key,
            mesh: Arc::new(mesh),
            handles,
            ground,
            lines,
            dots,
        });
    }

    // the frame of `view` through the current camera drawn into a canvas of its size.
    /// Draws `view` as [`Viewport::ui`] paints it (ground grid, shaded mesh, lines, dots; no
    /// cages, handles or captions) into `canvas`, `size` points wide and high, through the
    /// current camera: a frame of a video ([`super::video`]), without egui or a GPU.
    pub(crate) fn draw_into(&mut self, view: &SceneView, size: [usize; 2], canvas: &mut Canvas) {
        let rect = Rect::from_min_size(Pos2::ZERO, egui::vec2(size[0] as f32, size[1] as f32));
        self.rebuild_frame((0, self.camera, rect), view);
        if let Some(cache) = &self.cache {
            for (ends, stroke) in &cache.ground {
                canvas.line(*ends, stroke.width, stroke.color);
            }
            let v = &cache.mesh.vertices;
            for t in cache.mesh.indices.chunks_exact(3) {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| v[i as usize]);
                canvas.triangle([a.pos, b.pos, c.pos], [a.color, b.color, c.color]);
            }
            for (ends, stroke) in &cache.lines {
                canvas.line(*ends, stroke.width, stroke.color);
            }
            for (at, radius, colour) in &cache.dots {
                canvas.disc(*at, *radius, *colour);
            }
        }
    }

    // paint the background, the cached mesh, the cage edges and the handle dots.
    fn paint(&self, ui: &egui::Ui, rect: Rect) {
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, BACKGROUND);
        let Some(cache) = &self.cache else {
            return;
        };
        for (ends, stroke) in &cache.ground {
            painter.line_segment(*ends, *stroke);
        }
        painter.add(Shape::Mesh(Arc::clone(&cache.mesh)));
        for (ends, stroke) in &cache.lines {
            painter.line_segment(*ends, *stroke);
        }
        for (at, radius, colour) in &cache.dots {
            painter.circle_filled(*at, *radius, *colour);
        }
        let stroke = Stroke::new(1.0, CAGE_EDGE);
        let edges = cage_edges();
        for cage in cache.handles.chunks_exact(NUM_HANDLES) {
            for &[a, b] in &edges {
                let (pa, pb) = (cage[a], cage[b]);
                if pa.is_finite() && pb.is_finite() {
                    painter.line_segment([pa, pb], stroke);
                }
            }
            for (i, &h) in cage.iter().enumerate() {
                if h.is_finite() {
                    let colour = if i < 8 { CORNER_HANDLE } else { FACE_HANDLE };
                    painter.circle_filled(h, 3.0, colour);
                }
            }
        }
        painter.text(
            rect.left_bottom() + egui::vec2(8.0, -8.0),
            egui::Align2::LEFT_BOTTOM,
            "drag an object or a ring: change the task · drag elsewhere: orbit · wheel: zoom",
            egui::FontId::proportional(12.0),
            Color32::from_gray(150),
        );
    }
}

// a camera framing the scene's bounds (finger, objects, targets).
fn home_camera(view: &SceneView) -> OrbitCamera {
    let (lo, hi) = view.bounds;
    framing_bounds(lo, hi)
}

// a camera framing the box `lo..hi` (its centre, its half diagonal).
/// The camera the viewport's home framing gives the box `lo..hi`.
pub(crate) fn framing_bounds(lo: [f32; 3], hi: [f32; 3]) -> OrbitCamera {
    let centre = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let radius = 0.5 * dot(sub(hi, lo), sub(hi, lo)).sqrt();
    OrbitCamera::framing(centre, radius)
}

// the 12 box edges of a cage as handle-index pairs (the quad perimeters of CAGE_FACES, deduplicated).
fn cage_edges() -> Vec<[usize; 2]> {
    let mut edges: Vec<[usize; 2]> = Vec::with_capacity(12);
    for (quad, _) in CAGE_FACES {
        for k in 0..4 {
            let (a, b) = (quad[k] as usize, quad[(k + 1) % 4] as usize);
            let e = [a.min(b), a.max(b)];
            if !edges.contains(&e) {
                edges.push(e);
            }
        }
    }
    edges
}

// The scene's vertices projected and lit (ambient, headlight, key light), an off-screen one at
// the centre of `rect`: the mesh of a frame before its triangles.
fn lit_vertices(
    scene: &SceneView,
    projected: &[Option<Projected>],
    proj: &super::camera::Projector,
    rect: Rect,
) -> egui::Mesh {
    let key_dir = normalize(KEY_DIR);
    let mut mesh = egui::Mesh::default();
    mesh.vertices.reserve(scene.positions.len());
    for (i, pr) in projected.iter().enumerate() {
        let p = scene.positions[i];
        let n = scene.normals[i];
        let light = AMBIENT
            + HEADLIGHT * dot(n, proj.to_eye(p)).max(0.0)
            + KEY_LIGHT * dot(n, key_dir).max(0.0);
        let c = scene.colours[i].map(|v| (v * light).clamp(0.0, 1.0) * 255.0);
        mesh.vertices.push(Vertex {
            pos: pr.map_or(rect.center(), |q| q.pos),
            uv: egui::epaint::WHITE_UV,
            color: Color32::from_rgb(c[0] as u8, c[1] as u8, c[2] as u8),
        });
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::super::geometry::cross;
    use super::*;

    #[test]
    fn cage_has_twelve_edges() {
        assert_eq!(cage_edges().len(), 12);
    }

    #[test]
    fn front_face_test_matches_winding() {
        // a triangle counter-clockwise seen from the eye must have negative screen area.
        let cam = OrbitCamera::framing([0.0; 3], 1.0);
        let rect = Rect::from_min_size(Pos2::ZERO, egui::vec2(400.0, 300.0));
        let proj = cam.projector(rect);
        let f = proj.forward();
        let right = normalize(cross(f, [0.0, 0.0, 1.0]));
        let up = cross(right, f);
        // seen from the eye (looking along f), right then up is counter-clockwise.
        let pts = [[0.0; 3], right, up].map(|p| proj.project(p).unwrap().pos);
        let (ab, ac) = (pts[1] - pts[0], pts[2] - pts[0]);
        assert!(ab.x * ac.y - ab.y * ac.x < 0.0);
    }
}
