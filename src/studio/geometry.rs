//! The studio's 3D vector helpers on `[f32; 3]` (what the viewport, the camera, the scene and
//! the task handles compute with) and the ray they pick with: [`Ray`] and the ray/box slab test
//! [`ray_box`].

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

// slab test in the box frame; returns the entry distance and the face entered (axis, sign).
/// Intersects `ray` with the box of half sides `half` centred at `centre` with row-major
/// rotation `rotation` (box frame to world): the distance to the entry point and the face
/// entered, as (box-frame axis, sign); `None` when it misses (or starts inside).
pub fn ray_box(
    ray: &Ray,
    centre: [f32; 3],
    rotation: &[[f32; 3]; 3],
    half: [f32; 3],
) -> Option<(f32, usize, f32)> {
    // the ray in the box frame: R^T (o - c), R^T d.
    let d0 = sub(ray.origin, centre);
    let col = |k: usize| [rotation[0][k], rotation[1][k], rotation[2][k]];
    let o = [0, 1, 2].map(|k| dot(col(k), d0));
    let d = [0, 1, 2].map(|k| dot(col(k), ray.dir));
    let (mut t_in, mut t_out) = (f32::NEG_INFINITY, f32::INFINITY);
    let mut face = (0, 1.0);
    for k in 0..3 {
        if d[k].abs() < 1e-9 {
            if o[k].abs() > half[k] {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((-half[k] - o[k]) / d[k], (half[k] - o[k]) / d[k]);
        let (near, far, sign) = if ta < tb {
            (ta, tb, -1.0)
        } else {
            (tb, ta, 1.0)
        };
        if near > t_in {
            t_in = near;
            face = (k, sign);
        }
        t_out = t_out.min(far);
    }
    (t_in <= t_out && t_in > 0.0).then_some((t_in, face.0, face.1))
}

#[cfg(test)]
mod tests {
    use super::*;

    const I: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    #[test]
    fn a_ray_enters_a_box_through_the_face_it_faces() {
        let ray = Ray {
            origin: [-10.0, 0.2, 0.1],
            dir: [1.0, 0.0, 0.0],
        };
        let (t, axis, sign) = ray_box(&ray, [0.0; 3], &I, [1.0, 2.0, 3.0]).unwrap();
        assert!((t - 9.0).abs() < 1e-5);
        assert_eq!((axis, sign), (0, -1.0));
        let down = Ray {
            origin: [0.5, 0.5, 10.0],
            dir: [0.0, 0.0, -1.0],
        };
        assert_eq!(ray_box(&down, [0.0; 3], &I, [1.0; 3]).unwrap().1, 2);
        let miss = Ray {
            origin: [-10.0, 5.0, 0.0],
            dir: [1.0, 0.0, 0.0],
        };
        assert!(ray_box(&miss, [0.0; 3], &I, [1.0; 3]).is_none());
        // a box turned 90° about z: its +x face now faces +y.
        let rz = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let from_y = Ray {
            origin: [0.0, 10.0, 0.0],
            dir: [0.0, -1.0, 0.0],
        };
        let (t, axis, sign) = ray_box(&from_y, [0.0; 3], &rz, [3.0, 1.0, 1.0]).unwrap();
        assert!((t - 7.0).abs() < 1e-5, "{t}");
        assert_eq!((axis, sign), (0, 1.0));
    }
}
