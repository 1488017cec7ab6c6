//! The reverse (adjoint) lines of the spatial operations the residual uses, on matrix entries
//! (docs/simulator.md §4, "The reverse design sweep"). Each function mirrors one forward
//! operation of [`crate::sim::spatial`] / [`crate::sim::mixed`]: given the forward operands and
//! the adjoint of the result, it adds the adjoints of the operands.
//!
//! Conventions: the adjoint of a twist (motion) is held as a [`Force`] (`n` pairs with `w`, `f`
//! with `v`), the adjoint of a wrench as a [`Motion`]; the adjoint of a transform is
//! [`TransformBar`], one entry per rotation entry and per translation entry.

use nalgebra::{Matrix3, Vector3};

use crate::sim::spatial::{Force, Motion, Transform, cross, mtv, mv};

/// The adjoint of a transform's entries: `∂L/∂R_ij` and `∂L/∂p_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TransformBar {
    /// Adjoint of the rotation entries.
    pub rot: Matrix3<f64>,
    /// Adjoint of the translation.
    pub pos: Vector3<f64>,
}

impl TransformBar {
    /// The zero adjoint.
    pub(crate) fn zero() -> Self {
        Self {
            rot: Matrix3::zeros(),
            pos: Vector3::zeros(),
        }
    }

    /// Adds `other` to `self`.
    pub(crate) fn add(&mut self, other: &Self) {
        self.rot += other.rot;
        self.pos += other.pos;
    }
}

/// The outer product `a bᵀ`.
#[inline(always)]
pub(crate) fn outer(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        a[0] * b[0],
        a[0] * b[1],
        a[0] * b[2],
        a[1] * b[0],
        a[1] * b[1],
        a[1] * b[2],
        a[2] * b[0],
        a[2] * b[1],
        a[2] * b[2],
    )
}

/// Reverse of `y = m.to_child(x)` (`y = (Rᵀ w, Rᵀ (v - p × w))`) with `bar` the adjoint of `y`:
/// adds `R̄ += w nᵀ + (v - p × w) fᵀ`, `p̄ += (R f) × w` to `xbar` and returns the adjoint of
/// `m`, `Ad(X)^{-T}`-mapped: `(R n + p × R f, R f)`.
#[inline]
pub(crate) fn to_child_bar(
    m: &Motion<f64>,
    x: &Transform<f64>,
    bar: &Force<f64>,
    xbar: &mut TransformBar,
) -> Force<f64> {
    let u = m.v - cross(&x.pos, &m.w);
    let rf = mv(&x.rot, &bar.f);
    xbar.rot += outer(&m.w, &bar.n) + outer(&u, &bar.f);
    xbar.pos += cross(&rf, &m.w);
    Force {
        n: mv(&x.rot, &bar.n) + cross(&x.pos, &rf),
        f: rf,
    }
}

/// Reverse of `y = f.to_parent(x)` (`y = (R n + p × R f, R f)`) with `psi` the adjoint of `y`:
/// adds `R̄ += ψ_w nᵀ + (ψ_v + ψ_w × p) fᵀ`, `p̄ += (R f) × ψ_w` and returns the adjoint of `f`,
/// `ψ.to_child(x)`.
#[inline]
pub(crate) fn force_to_parent_bar(
    f: &Force<f64>,
    x: &Transform<f64>,
    psi: &Motion<f64>,
    xbar: &mut TransformBar,
) -> Motion<f64> {
    let rf = mv(&x.rot, &f.f);
    xbar.rot += outer(&psi.w, &f.n) + outer(&(psi.v + cross(&psi.w, &x.pos)), &f.f);
    xbar.pos += cross(&rf, &psi.w);
    psi.to_child(x)
}

/// Reverse of `c = a.compose(b)` with `cbar` the adjoint of `c`: adds
/// `Ā_R += C̄_R B_Rᵀ + C̄_p B_pᵀ`, `Ā_p += C̄_p` to `abar` and `B̄_R += A_Rᵀ C̄_R`,
/// `B̄_p += A_Rᵀ C̄_p` to `bbar` (either may be skipped).
#[inline]
pub(crate) fn compose_bar(
    a: &Transform<f64>,
    b: &Transform<f64>,
    cbar: &TransformBar,
    abar: Option<&mut TransformBar>,
    bbar: Option<&mut TransformBar>,
) {
    if let Some(abar) = abar {
        abar.rot += cbar.rot * b.rot.transpose() + outer(&cbar.pos, &b.pos);
        abar.pos += cbar.pos;
    }
    if let Some(bbar) = bbar {
        bbar.rot += a.rot.transpose() * cbar.rot;
        bbar.pos += mtv(&a.rot, &cbar.pos);
    }
}

/// Reverse of `y = x.apply(p)` (`R p + t`) with `ybar` the adjoint of `y`: adds
/// `R̄ += ȳ pᵀ`, `t̄ += ȳ` to `xbar` and returns the adjoint of `p`, `Rᵀ ȳ`.
#[inline]
pub(crate) fn apply_bar(
    x: &Transform<f64>,
    p: &Vector3<f64>,
    ybar: &Vector3<f64>,
    xbar: &mut TransformBar,
) -> Vector3<f64> {
    xbar.rot += outer(ybar, p);
    xbar.pos += ybar;
    mtv(&x.rot, ybar)
}

/// Reverse of `y = x.apply_inverse(p)` (`Rᵀ (p - t)`) with `ybar` the adjoint of `y`: adds
/// `R̄ += (p - t) ȳᵀ`, `t̄ -= R ȳ` to `xbar` and returns the adjoint of `p`, `R ȳ`.
#[inline]
pub(crate) fn apply_inverse_bar(
    x: &Transform<f64>,
    p: &Vector3<f64>,
    ybar: &Vector3<f64>,
    xbar: &mut TransformBar,
) -> Vector3<f64> {
    let d = p - x.pos;
    let rb = mv(&x.rot, ybar);
    xbar.rot += outer(&d, ybar);
    xbar.pos -= rb;
    rb
}

/// Reverse of the wrench `(x × f, f)` of a force `f` at point `x` with `bar` the adjoint of the
/// wrench: returns the adjoints `(x̄, f̄) = (f × n̄, v̄ + n̄ × x)` (`n̄ = bar.w`, `v̄ = bar.v`).
#[inline]
pub(crate) fn at_point_bar(
    x: &Vector3<f64>,
    f: &Vector3<f64>,
    bar: &Motion<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    (cross(f, &bar.w), bar.v + cross(&bar.w, x))
}

/// Reverse of the point velocity `u = v + w × x` of twist `m` with `ubar` the adjoint of `u`:
/// adds the twist's adjoint `(x × ū, ū)` to `mbar` and returns the adjoint of `x`, `ū × w`.
#[inline]
pub(crate) fn point_velocity_bar(
    m: &Motion<f64>,
    x: &Vector3<f64>,
    ubar: &Vector3<f64>,
    mbar: &mut Force<f64>,
) -> Vector3<f64> {
    mbar.n += cross(x, ubar);
    mbar.f += ubar;
    cross(ubar, &m.w)
}

/// Reverse of the rotation `y = R u` with `ybar` the adjoint of `y`: adds `R̄ += ȳ uᵀ` and returns
/// `ū = Rᵀ ȳ`.
#[inline]
pub(crate) fn rotate_bar(
    rot: &Matrix3<f64>,
    u: &Vector3<f64>,
    ybar: &Vector3<f64>,
    rbar: &mut Matrix3<f64>,
) -> Vector3<f64> {
    *rbar += outer(ybar, u);
    mtv(rot, ybar)
}

/// Reverse of the transposed rotation `y = Rᵀ u` with `ybar` the adjoint of `y`: adds
/// `R̄ += u ȳᵀ` and returns `ū = R ȳ`.
#[inline]
pub(crate) fn rotate_transposed_bar(
    rot: &Matrix3<f64>,
    u: &Vector3<f64>,
    ybar: &Vector3<f64>,
    rbar: &mut Matrix3<f64>,
) -> Vector3<f64> {
    *rbar += outer(u, ybar);
    mv(rot, ybar)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scalar::{Dual, Real};
    use crate::sim::spatial::Transform;

    // A transform with dual tangents in every entry (direction = entry index, 12 of them).
    fn seeded_transform(x: &Transform<f64>) -> Transform<Dual<12>> {
        let mut t: Transform<Dual<12>> = Transform {
            rot: x.rot.map(Dual::from),
            pos: x.pos.map(Dual::from),
        };
        for i in 0..3 {
            for j in 0..3 {
                t.rot[(i, j)].eps[3 * i + j] = 1.0;
            }
            t.pos[i].eps[9 + i] = 1.0;
        }
        t
    }

    fn contract(bar: &TransformBar, d: &[f64; 12]) -> f64 {
        let mut s = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                s += bar.rot[(i, j)] * d[3 * i + j];
            }
            s += bar.pos[i] * d[9 + i];
        }
        s
    }

    fn sample() -> (Transform<f64>, Motion<f64>, Force<f64>) {
        let x = Transform::from_rotvec_translation(
            &Vector3::new(0.3, -0.5, 0.8),
            Vector3::new(0.4, 1.2, -0.7),
        );
        let m = Motion {
            w: Vector3::new(0.2, -1.1, 0.6),
            v: Vector3::new(1.3, 0.4, -0.2),
        };
        let f = Force {
            n: Vector3::new(-0.5, 0.9, 0.3),
            f: Vector3::new(0.7, -0.3, 1.5),
        };
        (x, m, f)
    }

    // The transform adjoints of to_child and force_to_parent equal the dual directional
    // derivatives of `bar · y` in every entry of the transform, and the operand adjoints the
    // transposed maps.
    #[test]
    fn transform_adjoints_match_dual_derivatives() {
        let (x, m, f) = sample();
        let xd = seeded_transform(&x);
        let md = Motion {
            w: m.w.map(Dual::<12>::from),
            v: m.v.map(Dual::<12>::from),
        };
        let fd = Force {
            n: f.n.map(Dual::<12>::from),
            f: f.f.map(Dual::<12>::from),
        };
        let bar = Force {
            n: Vector3::new(0.3, 0.2, -0.9),
            f: Vector3::new(-1.0, 0.5, 0.25),
        };
        let psi = Motion { w: bar.n, v: bar.f };
        let mut xbar = TransformBar::zero();
        let mbar = to_child_bar(&m, &x, &bar, &mut xbar);
        let y = md.to_child(&xd);
        let s = y.w.dot(&bar.n.map(Dual::from)) + y.v.dot(&bar.f.map(Dual::from));
        for k in 0..12 {
            let mut e = [0.0; 12];
            e[k] = 1.0;
            assert!(
                (contract(&xbar, &e) - s.eps[k]).abs() < 1e-12,
                "to_child entry {k}"
            );
        }
        // ⟨bar, to_child(m)⟩ = ⟨mbar, m⟩ (linear in m).
        assert!((m.dot_force(&mbar) - s.re()).abs() < 1e-12);
        let mut xbar = TransformBar::zero();
        let fbar = force_to_parent_bar(&f, &x, &psi, &mut xbar);
        let y = fd.to_parent(&xd);
        let s = Motion {
            w: psi.w.map(Dual::from),
            v: psi.v.map(Dual::from),
        }
        .dot_force(&y);
        for k in 0..12 {
            let mut e = [0.0; 12];
            e[k] = 1.0;
            assert!(
                (contract(&xbar, &e) - s.eps[k]).abs() < 1e-12,
                "to_parent entry {k}"
            );
        }
        assert!((fbar.dot_force(&f) - s.re()).abs() < 1e-12);
    }

    // compose's adjoints equal the dual derivatives of `C̄ · (A B)` in the entries of A and B.
    #[test]
    fn compose_adjoints_match_dual_derivatives() {
        let (a, _, _) = sample();
        let b = Transform::from_rotvec_translation(
            &Vector3::new(-0.6, 0.1, 0.4),
            Vector3::new(-0.3, 0.5, 2.0),
        );
        let cbar = TransformBar {
            rot: Matrix3::new(0.1, -0.2, 0.3, 0.7, 0.5, -0.4, 0.9, -0.8, 0.6),
            pos: Vector3::new(0.2, -0.6, 1.1),
        };
        let (mut abar, mut bbar) = (TransformBar::zero(), TransformBar::zero());
        compose_bar(&a, &b, &cbar, Some(&mut abar), Some(&mut bbar));
        let lift = |t: &Transform<f64>| Transform {
            rot: t.rot.map(Dual::<12>::from),
            pos: t.pos.map(Dual::<12>::from),
        };
        for (which, bar) in [(0, &abar), (1, &bbar)] {
            let c = if which == 0 {
                seeded_transform(&a).compose(&lift(&b))
            } else {
                lift(&a).compose(&seeded_transform(&b))
            };
            let mut s = Dual::<12>::from(0.0);
            for i in 0..3 {
                for j in 0..3 {
                    s += c.rot[(i, j)] * Dual::from(cbar.rot[(i, j)]);
                }
                s += c.pos[i] * Dual::from(cbar.pos[i]);
            }
            for k in 0..12 {
                let mut e = [0.0; 12];
                e[k] = 1.0;
                assert!(
                    (contract(bar, &e) - s.eps[k]).abs() < 1e-12,
                    "compose {which} {k}"
                );
            }
        }
    }
}
