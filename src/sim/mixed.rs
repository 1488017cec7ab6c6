//! Spatial algebra between a scalar `T` and a cheaper operand scalar `D` (see [`Mixed`]): a design
//! scalar against the state, or `f64` positions against velocity duals.
//!
//! The state passes of the adjoint tape and the Newton Jacobian evaluate the residual on
//! `Dual<N>` state directions with a constant `f64` design: every product of a design value
//! (a joint rest frame, an inertia, a contact point) with a state value then costs `N`
//! multiplications instead of the `2N + 1` of a dual-by-dual product. With `D = T` these are the
//! plain operations of [`super::spatial`]. Names: `_dt` takes the design operand first, `_td`
//! second.

use nalgebra::{Matrix3, Vector3};

use super::scalar::{Mixed, Real};
use super::spatial::{Force, Motion, Transform, add3, sub3};

/// Computes `t d` for a state value `t` and a design value `d`.
#[inline(always)]
pub(super) fn mul_d<D, T: Mixed<D>>(t: T, d: D) -> T {
    <T as Mixed<D>>::mul_d(t, d)
}

/// The design value `d` as a state value.
#[inline(always)]
pub(super) fn lift<D, T: Mixed<D>>(d: D) -> T {
    <T as Mixed<D>>::lift(d)
}

/// The design vector `v` as a state vector.
#[inline(always)]
pub(super) fn lift3<D: Real, T: Real + Mixed<D>>(v: &Vector3<D>) -> Vector3<T> {
    Vector3::new(lift(v[0]), lift(v[1]), lift(v[2]))
}

/// The design transform `x` as a state transform.
#[inline]
pub(super) fn lift_transform<D: Real, T: Real + Mixed<D>>(x: &Transform<D>) -> Transform<T> {
    Transform {
        rot: Matrix3::from_fn(|i, j| lift(x.rot[(i, j)])),
        pos: lift3(&x.pos),
    }
}

/// Computes `m v` for a design matrix and a state vector.
#[inline(always)]
pub(super) fn mv_dt<D: Real, T: Real + Mixed<D>>(m: &Matrix3<D>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        mul_d(v[0], m[(0, 0)]) + mul_d(v[1], m[(0, 1)]) + mul_d(v[2], m[(0, 2)]),
        mul_d(v[0], m[(1, 0)]) + mul_d(v[1], m[(1, 1)]) + mul_d(v[2], m[(1, 2)]),
        mul_d(v[0], m[(2, 0)]) + mul_d(v[1], m[(2, 1)]) + mul_d(v[2], m[(2, 2)]),
    )
}

/// Computes `m^T v` for a design matrix and a state vector.
#[inline(always)]
pub(super) fn mtv_dt<D: Real, T: Real + Mixed<D>>(m: &Matrix3<D>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        mul_d(v[0], m[(0, 0)]) + mul_d(v[1], m[(1, 0)]) + mul_d(v[2], m[(2, 0)]),
        mul_d(v[0], m[(0, 1)]) + mul_d(v[1], m[(1, 1)]) + mul_d(v[2], m[(2, 1)]),
        mul_d(v[0], m[(0, 2)]) + mul_d(v[1], m[(1, 2)]) + mul_d(v[2], m[(2, 2)]),
    )
}

/// Computes `m v` for a state matrix and a design vector.
#[inline(always)]
pub(super) fn mv_td<D: Real, T: Real + Mixed<D>>(m: &Matrix3<T>, v: &Vector3<D>) -> Vector3<T> {
    Vector3::new(
        mul_d(m[(0, 0)], v[0]) + mul_d(m[(0, 1)], v[1]) + mul_d(m[(0, 2)], v[2]),
        mul_d(m[(1, 0)], v[0]) + mul_d(m[(1, 1)], v[1]) + mul_d(m[(1, 2)], v[2]),
        mul_d(m[(2, 0)], v[0]) + mul_d(m[(2, 1)], v[1]) + mul_d(m[(2, 2)], v[2]),
    )
}

/// Computes `a b` for a design matrix `a` and a state matrix `b`.
#[inline(always)]
pub(super) fn mm_dt<D: Real, T: Real + Mixed<D>>(a: &Matrix3<D>, b: &Matrix3<T>) -> Matrix3<T> {
    let col = |j: usize| mv_dt(a, &Vector3::new(b[(0, j)], b[(1, j)], b[(2, j)]));
    Matrix3::from_columns(&[col(0), col(1), col(2)])
}

/// Computes `a b` for a state matrix `a` and a design matrix `b`.
#[inline(always)]
pub(super) fn mm_td<D: Real, T: Real + Mixed<D>>(a: &Matrix3<T>, b: &Matrix3<D>) -> Matrix3<T> {
    let col = |j: usize| mv_td(a, &Vector3::new(b[(0, j)], b[(1, j)], b[(2, j)]));
    Matrix3::from_columns(&[col(0), col(1), col(2)])
}

/// Computes `a × b` for a design vector `a` and a state vector `b`.
#[inline(always)]
pub(super) fn cross_dt<D: Real, T: Real + Mixed<D>>(a: &Vector3<D>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        mul_d(b[2], a[1]) - mul_d(b[1], a[2]),
        mul_d(b[0], a[2]) - mul_d(b[2], a[0]),
        mul_d(b[1], a[0]) - mul_d(b[0], a[1]),
    )
}

/// Computes `a × b` for a state vector `a` and a design vector `b`.
#[inline(always)]
pub(super) fn cross_td<D: Real, T: Real + Mixed<D>>(a: &Vector3<T>, b: &Vector3<D>) -> Vector3<T> {
    -cross_dt(b, a)
}

/// Computes `a s` for a state vector and a design scalar.
#[inline(always)]
pub(super) fn scale3_td<D: Real, T: Real + Mixed<D>>(a: &Vector3<T>, s: D) -> Vector3<T> {
    Vector3::new(mul_d(a[0], s), mul_d(a[1], s), mul_d(a[2], s))
}

/// Computes `a b` (`a_from_c = a_from_b b_from_c`) for a design `a` and a state `b`.
#[inline]
pub(super) fn compose_dt<D: Real, T: Real + Mixed<D>>(
    a: &Transform<D>,
    b: &Transform<T>,
) -> Transform<T> {
    Transform {
        rot: mm_dt(&a.rot, &b.rot),
        pos: add3(&mv_dt(&a.rot, &b.pos), &lift3(&a.pos)),
    }
}

/// Computes `a b` (`a_from_c = a_from_b b_from_c`) for a state `a` and a design `b`.
#[inline]
pub(super) fn compose_td<D: Real, T: Real + Mixed<D>>(
    a: &Transform<T>,
    b: &Transform<D>,
) -> Transform<T> {
    Transform {
        rot: mm_td(&a.rot, &b.rot),
        pos: add3(&mv_td(&a.rot, &b.pos), &a.pos),
    }
}

/// Maps the design point `x` from child to parent coordinates of the state transform `a`.
#[inline]
pub(super) fn apply_td<D: Real, T: Real + Mixed<D>>(
    a: &Transform<T>,
    x: &Vector3<D>,
) -> Vector3<T> {
    add3(&mv_td(&a.rot, x), &a.pos)
}

/// Maps the state point `x` from child to parent coordinates of the design transform `a`.
#[inline]
pub(super) fn apply_dt<D: Real, T: Real + Mixed<D>>(
    a: &Transform<D>,
    x: &Vector3<T>,
) -> Vector3<T> {
    add3(&mv_dt(&a.rot, x), &lift3(&a.pos))
}

/// Computes `Ad(X^-1) m` (see [`Motion::to_child`]) for a design transform `x`.
#[inline]
pub(super) fn to_child_dt<D: Real, T: Real + Mixed<D>>(
    m: &Motion<T>,
    x: &Transform<D>,
) -> Motion<T> {
    Motion {
        w: mtv_dt(&x.rot, &m.w),
        v: mtv_dt(&x.rot, &sub3(&m.v, &cross_dt(&x.pos, &m.w))),
    }
}

/// Computes the velocity `v + w × x` of the design point `x` moving with the state twist `m`.
#[inline]
pub(super) fn point_velocity_td<D: Real, T: Real + Mixed<D>>(
    m: &Motion<T>,
    x: &Vector3<D>,
) -> Vector3<T> {
    add3(&m.v, &cross_td(&m.w, x))
}

/// The wrench about the frame origin of a state force `f` applied at the design point `x`.
#[inline]
pub(super) fn force_at_point_dt<D: Real, T: Real + Mixed<D>>(
    x: &Vector3<D>,
    f: &Vector3<T>,
) -> Force<T> {
    Force {
        n: cross_dt(x, f),
        f: *f,
    }
}

/// Computes `a · b` for a design vector `a` and a state vector `b`.
#[inline(always)]
pub(super) fn dot_dt<D: Real, T: Real + Mixed<D>>(a: &Vector3<D>, b: &Vector3<T>) -> T {
    mul_d(b[0], a[0]) + mul_d(b[1], a[1]) + mul_d(b[2], a[2])
}

/// Computes `a s` for a design vector and a state scalar.
#[inline(always)]
pub(super) fn scale3_dt<D: Real, T: Real + Mixed<D>>(a: &Vector3<D>, s: T) -> Vector3<T> {
    Vector3::new(mul_d(s, a[0]), mul_d(s, a[1]), mul_d(s, a[2]))
}

/// Computes `m s` for a design twist and a state scalar.
#[inline(always)]
pub(super) fn scale_motion_dt<D: Real, T: Real + Mixed<D>>(m: &Motion<D>, s: T) -> Motion<T> {
    Motion {
        w: scale3_dt(&m.w, s),
        v: scale3_dt(&m.v, s),
    }
}

/// Computes the power `m · f` of a state wrench on a design twist (`S^T f`).
#[inline(always)]
pub(super) fn dot_force_dt<D: Real, T: Real + Mixed<D>>(m: &Motion<D>, f: &Force<T>) -> T {
    dot_dt(&m.w, &f.n) + dot_dt(&m.v, &f.f)
}

/// Computes `Ad(X^-1)^T f` (see [`Force::to_parent`]) for a state wrench and a design `x`.
#[inline]
pub(super) fn force_to_parent_dt<D: Real, T: Real + Mixed<D>>(
    f: &Force<T>,
    x: &Transform<D>,
) -> Force<T> {
    let fp = mv_dt(&x.rot, &f.f);
    Force {
        n: add3(&mv_dt(&x.rot, &f.n), &cross_dt(&x.pos, &fp)),
        f: fp,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scalar::Dual;
    use crate::sim::spatial::{cross, mm, mv};

    // A state vector of duals with distinct tangents.
    fn dual_vec(seed: f64) -> Vector3<Dual<2>> {
        Vector3::new(
            Dual::new(0.3 + seed, [1.0, -0.5]),
            Dual::new(-0.7 * seed, [0.25, 2.0]),
            Dual::new(1.1, [seed, 0.1]),
        )
    }

    // A design transform (rotation about a skew axis, offset).
    fn design_transform() -> Transform<f64> {
        Transform::from_rotvec_translation(
            &Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(1.0, -2.0, 0.5),
        )
    }

    // The mixed operations agree with the plain ones on lifted operands, values and tangents.
    #[test]
    fn mixed_operations_match_lifted_plain_operations() {
        let xd = design_transform();
        let xl: Transform<Dual<2>> = lift_transform(&xd);
        let xt = Transform {
            rot: Matrix3::from_fn(|i, j| {
                Dual::new(xd.rot[(j, i)], [0.1 * i as f64, -0.2 * j as f64])
            }),
            pos: dual_vec(0.4),
        };
        let v = dual_vec(1.5);
        let p = Vector3::new(0.2, -1.3, 0.7);
        let pl = lift3::<f64, Dual<2>>(&p);
        let m = Motion {
            w: dual_vec(0.2),
            v: dual_vec(-0.9),
        };
        let close = |a: &Vector3<Dual<2>>, b: &Vector3<Dual<2>>| {
            for k in 0..3 {
                assert!((a[k].re - b[k].re).abs() < 1e-14);
                for e in 0..2 {
                    assert!((a[k].eps[e] - b[k].eps[e]).abs() < 1e-14);
                }
            }
        };
        close(&mv_dt(&xd.rot, &v), &mv(&xl.rot, &v));
        close(&mtv_dt(&xd.rot, &v), &mv(&xl.rot.transpose(), &v));
        close(&mv_td(&xt.rot, &p), &mv(&xt.rot, &pl));
        close(&cross_dt(&p, &v), &cross(&pl, &v));
        close(&cross_td(&v, &p), &cross(&v, &pl));
        let a = compose_dt(&xd, &xt);
        let b = xl.compose(&xt);
        let c = compose_td(&xt, &xd);
        let d = xt.compose(&xl);
        for j in 0..3 {
            close(&a.rot.column(j).into(), &b.rot.column(j).into());
            close(&c.rot.column(j).into(), &d.rot.column(j).into());
        }
        close(
            &mm_dt(&xd.rot, &xt.rot).column(1).into(),
            &mm(&xl.rot, &xt.rot).column(1).into(),
        );
        close(&a.pos, &b.pos);
        close(&c.pos, &d.pos);
        close(&apply_td(&xt, &p), &xt.apply(&pl));
        close(&apply_dt(&xd, &v), &xl.apply(&v));
        let mc = to_child_dt(&m, &xd);
        let ml = m.to_child(&xl);
        close(&mc.w, &ml.w);
        close(&mc.v, &ml.v);
        close(&point_velocity_td(&m, &p), &m.point_velocity(&pl));
        let f = force_at_point_dt(&p, &v);
        close(&f.n, &Force::at_point(&pl, &v).n);
        close(&scale3_td(&v, 2.5), &(v * Dual::constant(2.5)));
        close(&scale3_dt(&p, v[1]), &(pl * v[1]));
        let d = dot_dt(&p, &v) - pl.dot(&v);
        assert!(d.re.abs() < 1e-14 && d.eps.iter().all(|e| e.abs() < 1e-14));
        let md = Motion {
            w: p,
            v: Vector3::new(-0.4, 0.9, 0.3),
        };
        let ml2 = Motion {
            w: pl,
            v: lift3(&md.v),
        };
        let wrench = Force {
            n: dual_vec(0.7),
            f: dual_vec(-1.2),
        };
        let d = dot_force_dt(&md, &wrench) - ml2.dot_force(&wrench);
        assert!(d.re.abs() < 1e-14 && d.eps.iter().all(|e| e.abs() < 1e-14));
        let sm = scale_motion_dt(&md, v[2]);
        let sl = ml2.scale(v[2]);
        close(&sm.w, &sl.w);
        close(&sm.v, &sl.v);
        let fpd = force_to_parent_dt(&wrench, &xd);
        let fpl = wrench.to_parent(&xl);
        close(&fpd.n, &fpl.n);
        close(&fpd.f, &fpl.f);
    }
}
