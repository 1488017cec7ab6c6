//! The studio's 3D vector helpers on `[f32; 3]` (what the viewport, the camera, the scene and
//! the task handles compute with) and the mouse ray they pick with ([`Ray`]; the ray casts
//! themselves are parry3d's, `super::task_handles::pick`).

/// `a · b`.
#[inline]
pub(crate) fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
#[inline]
pub(crate) fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a − b`.
#[inline]
pub(crate) fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The union of two boxes `(lo, hi)` (the first may be none).
pub(crate) fn union_bounds(
    a: Option<([f32; 3], [f32; 3])>,
    b: ([f32; 3], [f32; 3]),
) -> ([f32; 3], [f32; 3]) {
    let Some((lo, hi)) = a else { return b };
    (
        [0, 1, 2].map(|k| lo[k].min(b.0[k])),
        [0, 1, 2].map(|k| hi[k].max(b.1[k])),
    )
}

/// The unit vector along `a` (zero stays zero).
#[inline]
pub(crate) fn normalize(a: [f32; 3]) -> [f32; 3] {
    let n = dot(a, a).sqrt();
    if n > 1e-20 {
        a.map(|c| c / n)
    } else {
        [0.0; 3]
    }
}

/// `R p` for a row-major rotation `r`.
#[inline]
pub(crate) fn rotate(r: &[[f32; 3]; 3], p: [f32; 3]) -> [f32; 3] {
    [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2])
}

/// An `f64` point as `f32`.
#[inline]
pub(crate) fn f32x3(p: [f64; 3]) -> [f32; 3] {
    p.map(|v| v as f32)
}

/// A ray in world coordinates (unit direction).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start (the eye).
    pub origin: [f32; 3],
    /// Unit direction.
    pub dir: [f32; 3],
}

impl Ray {
    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> [f32; 3] {
        [0, 1, 2].map(|k| self.origin[k] + t * self.dir[k])
    }

    // ray/plane intersection in front of the origin.
    /// Where the ray meets the plane through `point` with `normal` (`None` if parallel or
    /// behind).
    pub fn hit_plane(&self, point: [f32; 3], normal: [f32; 3]) -> Option<[f32; 3]> {
        let denom = dot(self.dir, normal);
        if denom.abs() < 1e-6 {
            return None;
        }
        let t = dot(sub(point, self.origin), normal) / denom;
        (t > 0.0).then(|| self.at(t))
    }
}
