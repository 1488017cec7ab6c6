//! Spatial algebra: rigid transforms, twists (motion vectors) and wrenches (force vectors).
//!
//! Conventions (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 2, in body coordinates):
//! a transform `parent_from_child = (R, p)` maps child coordinates to parent coordinates,
//! `x_parent = R x_child + p`. A twist `[w; v]` is the angular velocity and the velocity of the
//! frame origin, both expressed in that frame. A wrench `[n; f]` is the moment about the frame
//! origin and the force, both expressed in that frame.

use nalgebra::{Matrix3, Vector3};

use super::scalar::Real;

/// A rigid transform `parent_from_child`: `x_parent = rot * x_child + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T: Real> {
    /// Rotation matrix (orthonormal).
    pub rot: Matrix3<T>,
    /// Translation (the child origin in parent coordinates).
    pub pos: Vector3<T>,
}

/// A twist `[w; v]` in some frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T: Real> {
    /// Angular velocity.
    pub w: Vector3<T>,
    /// Linear velocity of the frame origin.
    pub v: Vector3<T>,
}

/// A wrench `[n; f]` in some frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T: Real> {
    /// Moment about the frame origin.
    pub n: Vector3<T>,
    /// Force.
    pub f: Vector3<T>,
}

impl<T: Real> Transform<T> {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
        }
    }

    /// A pure translation.
    pub fn from_translation(pos: Vector3<T>) -> Self {
        Self {
            rot: Matrix3::identity(),
            pos,
        }
    }

    /// The transform `exp(rotvec^)` followed by a translation: `(exp(r^), p)`.
    pub fn from_rotvec_translation(rotvec: &Vector3<T>, pos: Vector3<T>) -> Self {
        Self {
            rot: exp_so3(rotvec),
            pos,
        }
    }

    /// Computes `self * other` (`a_from_c = a_from_b * b_from_c`).
    #[inline]
    pub fn compose(&self, other: &Self) -> Self {
        Self {
            rot: mm(&self.rot, &other.rot),
            pos: add3(&mv(&self.rot, &other.pos), &self.pos),
        }
    }

    /// Computes the inverse transform `(R^T, -R^T p)`.
    #[inline]
    pub fn inverse(&self) -> Self {
        let rt = self.rot.transpose();
        Self {
            pos: -mv(&rt, &self.pos),
            rot: rt,
        }
    }

    /// Maps a point from child to parent coordinates: `R x + p`.
    #[inline]
    pub fn apply(&self, x: &Vector3<T>) -> Vector3<T> {
        add3(&mv(&self.rot, x), &self.pos)
    }

    /// Maps a point from parent to child coordinates: `R^T (x - p)`.
    #[inline]
    pub fn apply_inverse(&self, x: &Vector3<T>) -> Vector3<T> {
        mtv(&self.rot, &sub3(x, &self.pos))
    }

    /// Converts every entry to `f64` (drops derivatives).
    pub fn re(&self) -> Transform<f64> {
        Transform {
            rot: self.rot.map(|x| x.re()),
            pos: self.pos.map(|x| x.re()),
        }
    }
}

impl<T: Real> Motion<T> {
    /// The zero twist.
    pub fn zero() -> Self {
        Self {
            w: Vector3::zeros(),
            v: Vector3::zeros(),
        }
    }

    /// Computes `Ad(X^-1) m`: the parent-frame twist `m` expressed in the child frame of
    /// `X = parent_from_child`: `w' = R^T w`, `v' = R^T (v - p × w)`.
    #[inline]
    pub fn to_child(&self, x: &Transform<T>) -> Self {
        Self {
            w: mtv(&x.rot, &self.w),
            v: mtv(&x.rot, &sub3(&self.v, &cross(&x.pos, &self.w))),
        }
    }

    /// Computes `Ad(X) m`: the child-frame twist `m` expressed in the parent frame.
    #[inline]
    pub fn to_parent(&self, x: &Transform<T>) -> Self {
        let w = mv(&x.rot, &self.w);
        Self {
            v: add3(&mv(&x.rot, &self.v), &cross(&x.pos, &w)),
            w,
        }
    }

    /// Computes the motion cross product `ad(self) m = [w × m.w; v × m.w + w × m.v]`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion<T>) -> Self {
        Self {
            w: cross(&self.w, &m.w),
            v: add3(&cross(&self.v, &m.w), &cross(&self.w, &m.v)),
        }
    }

    /// Computes the force cross product `-ad(self)^T f = [w × n + v × f; w × f]`.
    #[inline]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force {
            n: add3(&cross(&self.w, &f.n), &cross(&self.v, &f.f)),
            f: cross(&self.w, &f.f),
        }
    }

    /// Computes the velocity of the body-fixed point `x` (same frame): `v + w × x`.
    #[inline]
    pub fn point_velocity(&self, x: &Vector3<T>) -> Vector3<T> {
        add3(&self.v, &cross(&self.w, x))
    }

    /// Computes `self + other`.
    #[inline]
    pub fn add(&self, other: &Self) -> Self {
        Self {
            w: add3(&self.w, &other.w),
            v: add3(&self.v, &other.v),
        }
    }

    /// Computes `self * s`.
    #[inline]
    pub fn scale(&self, s: T) -> Self {
        Self {
            w: scale3(&self.w, s),
            v: scale3(&self.v, s),
        }
    }

    /// Computes the scalar `self · f` (power of a wrench on a twist, `S^T f`).
    #[inline]
    pub fn dot_force(&self, f: &Force<T>) -> T {
        dot(&self.w, &f.n) + dot(&self.v, &f.f)
    }
}

impl<T: Real> Force<T> {
    /// The zero wrench.
    pub fn zero() -> Self {
        Self {
            n: Vector3::zeros(),
            f: Vector3::zeros(),
        }
    }

    /// Computes `Ad(X^-1)^T f`: the child-frame wrench `f` expressed in the parent frame of
    /// `X = parent_from_child`: `f' = R f`, `n' = R n + p × (R f)`.
    #[inline]
    pub fn to_parent(&self, x: &Transform<T>) -> Self {
        let f = mv(&x.rot, &self.f);
        Self {
            n: add3(&mv(&x.rot, &self.n), &cross(&x.pos, &f)),
            f,
        }
    }

    /// The wrench about the frame origin of a force `f` applied at point `x` (same frame).
    #[inline]
    pub fn at_point(x: &Vector3<T>, f: &Vector3<T>) -> Self {
        Self {
            n: cross(x, f),
            f: *f,
        }
    }

    /// Computes `self + other`.
    #[inline]
    pub fn add(&self, other: &Self) -> Self {
        Self {
            n: add3(&self.n, &other.n),
            f: add3(&self.f, &other.f),
        }
    }
}

/// Computes `m v` (hand-unrolled: nalgebra's generic product is slow on dual scalars).
#[inline(always)]
pub(super) fn mv<T: Real>(m: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        m[(0, 0)] * v[0] + m[(0, 1)] * v[1] + m[(0, 2)] * v[2],
        m[(1, 0)] * v[0] + m[(1, 1)] * v[1] + m[(1, 2)] * v[2],
        m[(2, 0)] * v[0] + m[(2, 1)] * v[1] + m[(2, 2)] * v[2],
    )
}

/// Computes `m^T v`.
#[inline(always)]
pub(super) fn mtv<T: Real>(m: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        m[(0, 0)] * v[0] + m[(1, 0)] * v[1] + m[(2, 0)] * v[2],
        m[(0, 1)] * v[0] + m[(1, 1)] * v[1] + m[(2, 1)] * v[2],
        m[(0, 2)] * v[0] + m[(1, 2)] * v[1] + m[(2, 2)] * v[2],
    )
}

/// Computes `a b` for 3×3 matrices.
#[inline(always)]
pub(super) fn mm<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let c0 = mv(a, &Vector3::new(b[(0, 0)], b[(1, 0)], b[(2, 0)]));
    let c1 = mv(a, &Vector3::new(b[(0, 1)], b[(1, 1)], b[(2, 1)]));
    let c2 = mv(a, &Vector3::new(b[(0, 2)], b[(1, 2)], b[(2, 2)]));
    Matrix3::from_columns(&[c0, c1, c2])
}

/// Computes the cross product `a × b`.
#[inline(always)]
pub(super) fn cross<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )
}

/// Computes the dot product `a · b`.
#[inline(always)]
pub(super) fn dot<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Computes `a + b`.
#[inline(always)]
pub(super) fn add3<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(a[0] + b[0], a[1] + b[1], a[2] + b[2])
}

/// Computes `a - b`.
#[inline(always)]
pub(super) fn sub3<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(a[0] - b[0], a[1] - b[1], a[2] - b[2])
}

/// Computes `a s`.
#[inline(always)]
pub(super) fn scale3<T: Real>(a: &Vector3<T>, s: T) -> Vector3<T> {
    Vector3::new(a[0] * s, a[1] * s, a[2] * s)
}

/// Computes the skew matrix `a^` with `a^ b = a × b`.
#[inline]
pub(super) fn skew<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// Computes the rotation `exp(r^)` by Rodrigues' formula `I + A r^ + B r^2`, with
/// `A = sin θ / θ`, `B = (1 - cos θ) / θ²` and Taylor series below θ² = 1e-6 (smooth in duals).
pub(super) fn exp_so3<T: Real>(r: &Vector3<T>) -> Matrix3<T> {
    let th2 = r.dot(r);
    let (a, b) = if th2.re() < 1e-6 {
        let c = T::cst;
        (
            T::one() - th2 * c(1.0 / 6.0) + th2 * th2 * c(1.0 / 120.0),
            c(0.5) - th2 * c(1.0 / 24.0) + th2 * th2 * c(1.0 / 720.0),
        )
    } else {
        let th = th2.sqrt();
        let (s, co) = th.sin_cos();
        (s / th, (T::one() - co) / th2)
    };
    let k = skew(r);
    let k2 = mm(&k, &k);
    let mut out = Matrix3::identity();
    for i in 0..3 {
        for j in 0..3 {
            out[(i, j)] += k[(i, j)] * a + k2[(i, j)] * b;
        }
    }
    out
}

#[cfg(test)]
/// Computes the right Jacobian of SO(3), `Jr(r) = I - a r^ + b r^2` with
/// `a = (1 - cos θ)/θ²`, `b = (θ - sin θ)/θ³`, so that `R^T dR/dt = (Jr(r) dr/dt)^` for `R = exp(r^)`.
pub(super) fn right_jacobian_so3<T: Real>(r: &Vector3<T>) -> Matrix3<T> {
    let (a, b, _, _) = right_jacobian_coeffs(r.dot(r));
    let k = skew(r);
    Matrix3::identity() - k * a + k * k * b
}

/// Computes `(a, b, da/d(θ²), db/d(θ²))` of the right Jacobian coefficients (series near 0).
pub(super) fn right_jacobian_coeffs<T: Real>(th2: T) -> (T, T, T, T) {
    let c = T::cst;
    if th2.re() < 1e-4 {
        (
            c(0.5) - th2 * c(1.0 / 24.0) + th2 * th2 * c(1.0 / 720.0)
                - th2 * th2 * th2 * c(1.0 / 40320.0),
            c(1.0 / 6.0) - th2 * c(1.0 / 120.0) + th2 * th2 * c(1.0 / 5040.0)
                - th2 * th2 * th2 * c(1.0 / 362880.0),
            c(-1.0 / 24.0) + th2 * c(2.0 / 720.0) - th2 * th2 * c(3.0 / 40320.0),
            c(-1.0 / 120.0) + th2 * c(2.0 / 5040.0) - th2 * th2 * c(3.0 / 362880.0),
        )
    } else {
        let th = th2.sqrt();
        let (s, co) = th.sin_cos();
        let th3 = th2 * th;
        let a = (T::one() - co) / th2;
        let b = (th - s) / th3;
        // da/dθ = sinθ/θ² - 2(1-cosθ)/θ³ ; db/dθ = (1-cosθ)/θ³ - 3(θ-sinθ)/θ⁴ ; d/d(θ²) = d/dθ / (2θ).
        let da = (s / th2 - (T::one() - co) * c(2.0) / th3) / (th * c(2.0));
        let db = ((T::one() - co) / th3 - (th - s) * c(3.0) / (th2 * th2)) / (th * c(2.0));
        (a, b, da, db)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tf(r: [f64; 3], p: [f64; 3]) -> Transform<f64> {
        Transform::from_rotvec_translation(&Vector3::from(r), Vector3::from(p))
    }

    #[test]
    fn exp_is_orthonormal_and_matches_axis_angle() {
        let r = Vector3::new(0.3, -0.7, 1.1);
        let m = exp_so3(&r);
        assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-14);
        let aa = nalgebra::Rotation3::from_scaled_axis(r);
        assert!((aa.matrix() - m).norm() < 1e-14);
        let small = Vector3::new(1e-5, 2e-5, -1e-5);
        let aa = nalgebra::Rotation3::from_scaled_axis(small);
        assert!((aa.matrix() - exp_so3(&small)).norm() < 1e-15);
    }

    #[test]
    fn transforms_compose_and_invert() {
        let a = tf([0.1, 0.2, 0.3], [1.0, -2.0, 0.5]);
        let b = tf([-0.4, 0.1, 0.9], [0.3, 0.2, -1.0]);
        let x = Vector3::new(0.7, -0.1, 0.4);
        let ab = a.compose(&b);
        assert!((ab.apply(&x) - a.apply(&b.apply(&x))).norm() < 1e-14);
        let id = a.compose(&a.inverse());
        assert!((id.apply(&x) - x).norm() < 1e-14);
        assert!((a.apply_inverse(&a.apply(&x)) - x).norm() < 1e-14);
    }

    #[test]
    fn twist_and_wrench_transforms_preserve_power() {
        let x = tf([0.5, -0.2, 0.1], [0.3, 1.0, -0.7]);
        let m = Motion {
            w: Vector3::new(0.1, 0.2, -0.3),
            v: Vector3::new(1.0, -0.5, 0.25),
        };
        let f = Force {
            n: Vector3::new(-0.2, 0.4, 0.6),
            f: Vector3::new(0.9, 0.1, -0.3),
        };
        // Power is frame independent: (Ad(X) m) · (Ad(X^-1)^T f) = m · f.
        let p_child = m.dot_force(&f);
        let p_parent = m.to_parent(&x).dot_force(&f.to_parent(&x));
        assert!((p_child - p_parent).abs() < 1e-14);
        // to_child inverts to_parent.
        let back = m.to_parent(&x).to_child(&x);
        assert!((back.w - m.w).norm() < 1e-14 && (back.v - m.v).norm() < 1e-14);
    }

    #[test]
    fn point_velocity_matches_finite_motion() {
        // A frame moving with twist m (body coords): X(t) = X0 exp(t m^); a body point moves with R (v + w × x).
        let w = Vector3::new(0.3, -0.2, 0.5);
        let v = Vector3::new(1.0, 0.4, -0.2);
        let x = Vector3::new(0.2, 0.7, -0.3);
        let eps = 1e-6;
        let step = |t: f64| {
            let r = exp_so3(&(w * t));
            // For small t, exp of a twist ≈ (exp(w t), v t) to first order.
            r * x + v * t
        };
        let fd = (step(eps) - step(-eps)) / (2.0 * eps);
        let m = Motion { w, v };
        assert!((fd - m.point_velocity(&x)).norm() < 1e-8);
    }

    #[test]
    fn right_jacobian_matches_finite_differences() {
        for r in [
            Vector3::new(0.4, -1.2, 0.8),
            Vector3::new(1e-3, 2e-3, -1e-3),
        ] {
            let rd = Vector3::new(0.3, 0.5, -0.7);
            let eps = 1e-6;
            let rm = exp_so3(&r);
            let dr = (exp_so3(&(r + rd * eps)) - exp_so3(&(r - rd * eps))) / (2.0 * eps);
            let omega_hat = rm.transpose() * dr;
            let omega = Vector3::new(omega_hat[(2, 1)], omega_hat[(0, 2)], omega_hat[(1, 0)]);
            assert!((omega - right_jacobian_so3(&r) * rd).norm() < 1e-8);
        }
    }
}
