//! An orbit camera: yaw and pitch around a target, a distance, and a perspective projection.

use egui::{Pos2, Rect};

use super::geometry::{Ray, cross, dot, normalize};

/// Smallest and largest distance from the target, as multiples of the initial distance.
const ZOOM_RANGE: (f32, f32) = (0.05, 20.0);

/// Largest pitch magnitude (just short of the poles, where the up vector degenerates).
const MAX_PITCH: f32 = 1.55;

/// An orbit camera in a z-up world: the eye sits at `distance` from `target`, at azimuth `yaw`
/// (about +z, from +x) and elevation `pitch`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at.
    pub target: [f32; 3],
    /// Azimuth of the eye about +z in radians (0 looks from +x).
    pub yaw: f32,
    /// Elevation of the eye in radians (positive looks down from above).
    pub pitch: f32,
    /// Distance from the eye to the target.
    pub distance: f32,
    /// Field of view across the viewport's shorter side, in radians.
    pub fov_y: f32,
    /// The distance the camera was framed with (bounds zooming).
    pub home_distance: f32,
}

/// A projected point: screen position in points and view depth (distance along the view axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected {
    /// Screen position.
    pub pos: Pos2,
    /// Depth along the viewing direction (positive in front of the eye).
    pub depth: f32,
}

// the camera's orthonormal basis: right, up, forward.
type Basis = ([f32; 3], [f32; 3], [f32; 3]);

impl OrbitCamera {
    // a camera looking at a sphere (centre, radius) from the front-left, above.
    /// A camera that frames a sphere of `radius` around `centre`, seen from the side and above.
    pub fn framing(centre: [f32; 3], radius: f32) -> Self {
        let fov_y = 0.7_f32;
        let radius = if radius.is_finite() && radius > 1e-6 {
            radius
        } else {
            1.0
        };
        let distance = 1.15 * radius / (0.5 * fov_y).sin();
        Self {
            target: centre,
            yaw: -1.2,
            pitch: 0.45,
            distance,
            fov_y,
            home_distance: distance,
        }
    }

    // rotate the eye about the target by screen-space drag deltas (points).
    /// Orbits by a drag of `(dx, dy)` points: right drags turn the view left, down drags tilt it.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        if !(dx.is_finite() && dy.is_finite()) {
            return;
        }
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-MAX_PITCH, MAX_PITCH);
    }

    // scale the distance by exp(-scroll), bounded around the home distance.
    /// Zooms by a scroll of `scroll` points (positive moves closer).
    pub fn zoom(&mut self, scroll: f32) {
        if !scroll.is_finite() {
            return;
        }
        let d = self.distance * (-scroll * 0.004).exp();
        let (lo, hi) = ZOOM_RANGE;
        self.distance = d.clamp(lo * self.home_distance, hi * self.home_distance);
    }

    // eye position in the world.
    /// Position of the eye.
    pub fn eye(&self) -> [f32; 3] {
        let (cy, sy) = (self.yaw.cos(), self.yaw.sin());
        let (cp, sp) = (self.pitch.cos(), self.pitch.sin());
        let t = self.target;
        [
            t[0] + self.distance * cp * cy,
            t[1] + self.distance * cp * sy,
            t[2] + self.distance * sp,
        ]
    }

    // right, up and forward unit vectors of the view.
    fn basis(&self) -> Basis {
        let (cy, sy) = (self.yaw.cos(), self.yaw.sin());
        let (cp, sp) = (self.pitch.cos(), self.pitch.sin());
        let forward = [-cp * cy, -cp * sy, -sp];
        let right = [-sy, cy, 0.0];
        let up = cross(right, forward);
        (right, up, forward)
    }

    /// A projector for `rect` (computes the view basis once for many points).
    pub fn projector(&self, rect: Rect) -> Projector {
        let (right, up, forward) = self.basis();
        // the field of view spans the shorter side, so a framed sphere fits narrow viewports too.
        let focal = 0.5 * rect.height().min(rect.width()).max(1.0) / (0.5 * self.fov_y).tan();
        Projector {
            eye: self.eye(),
            right,
            up,
            forward,
            focal,
            centre: rect.center(),
            near: 1e-3 * self.distance,
        }
    }

    // project one point into rect.
    /// Projects `p` into `rect`; `None` behind (or too close to) the eye.
    pub fn project(&self, p: [f32; 3], rect: Rect) -> Option<Projected> {
        self.projector(rect).project(p)
    }
}

/// A camera's view transform and perspective for one screen rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projector {
    eye: [f32; 3],
    right: [f32; 3],
    up: [f32; 3],
    forward: [f32; 3],
    focal: f32,
    centre: Pos2,
    near: f32,
}

impl Projector {
    // perspective projection of p; None when behind the near plane.
    /// Projects `p`; `None` when it is behind the near plane.
    #[inline]
    pub fn project(&self, p: [f32; 3]) -> Option<Projected> {
        let v = [p[0] - self.eye[0], p[1] - self.eye[1], p[2] - self.eye[2]];
        let z = dot(v, self.forward);
        if z.is_nan() || z <= self.near {
            return None;
        }
        let s = self.focal / z;
        Some(Projected {
            pos: Pos2::new(
                self.centre.x + s * dot(v, self.right),
                self.centre.y - s * dot(v, self.up),
            ),
            depth: z,
        })
    }

    // unit vector from the point p towards the eye.
    /// Unit vector from `p` towards the eye (the headlight direction at `p`).
    #[inline]
    pub fn to_eye(&self, p: [f32; 3]) -> [f32; 3] {
        normalize([self.eye[0] - p[0], self.eye[1] - p[1], self.eye[2] - p[2]])
    }

    // the eye ray through a screen point (inverse of project).
    /// The ray from the eye through screen position `pos`.
    pub fn ray(&self, pos: Pos2) -> Ray {
        let (a, b) = (
            (pos.x - self.centre.x) / self.focal,
            (self.centre.y - pos.y) / self.focal,
        );
        Ray {
            origin: self.eye,
            dir: normalize([0, 1, 2].map(|k| self.forward[k] + a * self.right[k] + b * self.up[k])),
        }
    }

    // the viewing direction.
    /// The unit viewing direction.
    pub fn forward(&self) -> [f32; 3] {
        self.forward
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> Rect {
        Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0))
    }

    #[test]
    fn target_projects_to_centre() {
        let cam = OrbitCamera::framing([1.0, 2.0, 3.0], 2.0);
        let p = cam.project([1.0, 2.0, 3.0], rect()).unwrap();
        assert!((p.pos - rect().center()).length() < 1e-3);
        assert!((p.depth - cam.distance).abs() < 1e-3 * cam.distance);
    }

    #[test]
    fn up_is_up_on_screen_and_behind_is_culled() {
        let cam = OrbitCamera::framing([0.0; 3], 1.0);
        let a = cam.project([0.0, 0.0, 0.0], rect()).unwrap();
        let b = cam.project([0.0, 0.0, 0.5], rect()).unwrap();
        assert!(b.pos.y < a.pos.y, "+z must go up on screen");
        let eye = cam.eye();
        let behind = [2.0 * eye[0], 2.0 * eye[1], 2.0 * eye[2]];
        assert!(cam.project(behind, rect()).is_none());
    }

    #[test]
    fn the_ray_through_a_projected_point_passes_through_it() {
        let cam = OrbitCamera::framing([1.0, 2.0, 3.0], 2.0);
        let proj = cam.projector(rect());
        let p = [1.5, 1.0, 3.7];
        let ray = proj.ray(proj.project(p).unwrap().pos);
        let d = [0, 1, 2].map(|k| p[k] - ray.origin[k]);
        let t = dot(d, ray.dir);
        let q = ray.at(t);
        assert!((0..3).all(|k| (q[k] - p[k]).abs() < 1e-4), "{q:?} vs {p:?}");
    }

    #[test]
    fn orbit_and_zoom_are_bounded() {
        let mut cam = OrbitCamera::framing([0.0; 3], 1.0);
        cam.orbit(0.0, 1e6);
        assert!(cam.pitch <= MAX_PITCH);
        cam.zoom(1e6);
        assert!(cam.distance >= ZOOM_RANGE.0 * cam.home_distance * 0.999);
        cam.orbit(f32::NAN, 0.0);
        cam.zoom(f32::NAN);
        assert!(cam.yaw.is_finite() && cam.distance.is_finite());
    }
}
