//! Newton's method for one implicit stage, with the exact Jacobian from dual numbers and an
//! Armijo backtracking line search on `½ |r|²`.

use nalgebra::{DMatrix, DVector};

use super::dynamics::{EvalFlags, Prepared, Workspace, residual};
use super::error::SimError;
use super::model::Model;
use super::scalar::{Dual, seeded, tangent};

/// The stage being solved: history sums and coefficients.
pub struct StageProblem<'a> {
    /// `Σ a_j q_j + h Σ b_j qd_j`.
    pub s1: &'a [f64],
    /// `Σ γ_j q_j`.
    pub s2: &'a [f64],
    /// `β h`.
    pub beta_h: f64,
    /// `c h²`.
    pub ch2: f64,
    /// Generalized motor forces.
    pub tau_motor: &'a [f64],
    /// 1-based step, for messages.
    pub step: usize,
    /// Stage name, for messages.
    pub name: &'static str,
}

/// A converged stage.
pub struct Solved {
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Total derivative of the residual with respect to `q` (the Newton matrix `H`).
    pub h_mat: DMatrix<f64>,
    /// Partial derivative of the residual with respect to `qd` (zero unless requested).
    pub r_qd: DMatrix<f64>,
    /// Newton iterations taken.
    pub iterations: usize,
}

impl StageProblem<'_> {
    /// Computes `(qd, acc)` of positions `x` in any scalar.
    fn velocity_and_acceleration<T: super::scalar::Real>(&self, x: &[T]) -> (Vec<T>, Vec<T>) {
        let ibh = T::cst(1.0 / self.beta_h);
        let ich2 = T::cst(1.0 / self.ch2);
        let qd = x
            .iter()
            .zip(self.s2)
            .map(|(&q, &s)| (q - T::cst(s)) * ibh)
            .collect();
        let acc = x
            .iter()
            .zip(self.s1)
            .map(|(&q, &s)| (q - T::cst(s)) * ich2)
            .collect();
        (qd, acc)
    }

    /// Computes `residual(q, qd, acc)` of this stage in any scalar; returns `(r, scale)`.
    fn eval<T: super::scalar::Real>(
        &self,
        model: &Model,
        prep: &Prepared<T>,
        ws: &mut Workspace<T>,
        q: &[T],
        qd: &[T],
        acc: &[T],
    ) -> (Vec<T>, f64) {
        let mut out = vec![T::zero(); q.len()];
        let scale = residual(
            model,
            prep,
            q,
            qd,
            acc,
            self.tau_motor,
            EvalFlags::ALL,
            ws,
            &mut out,
            None,
        );
        (out, scale)
    }

    /// Computes the residual at `x` in `f64`; returns `(r, scale)`.
    pub fn eval_f64(
        &self,
        model: &Model,
        prep: &Prepared<f64>,
        ws: &mut Workspace<f64>,
        x: &[f64],
    ) -> (Vec<f64>, f64) {
        let (qd, acc) = self.velocity_and_acceleration(x);
        self.eval(model, prep, ws, x, &qd, &acc)
    }

    /// Computes the residual at `x` and its total derivative `H = dr/dq` (positions seeded,
    /// velocities and accelerations follow from them); returns `(r, H, scale)`.
    pub fn eval_dual<const N: usize>(
        &self,
        model: &Model,
        prep: &Prepared<Dual<N>>,
        ws: &mut Workspace<Dual<N>>,
        x: &[f64],
    ) -> (Vec<f64>, DMatrix<f64>, f64) {
        let q: Vec<Dual<N>> = (0..x.len()).map(|i| seeded(x[i], i)).collect();
        let (qd, acc) = self.velocity_and_acceleration(&q);
        let (out, scale) = self.eval(model, prep, ws, &q, &qd, &acc);
        (out.iter().map(|v| v.re).collect(), jacobian(&out), scale)
    }

    /// Computes the partial derivative `∂r/∂qd` at `x` (velocities seeded as independent inputs).
    pub fn eval_velocity_partial<const N: usize>(
        &self,
        model: &Model,
        prep: &Prepared<Dual<N>>,
        ws: &mut Workspace<Dual<N>>,
        x: &[f64],
    ) -> DMatrix<f64> {
        let q: Vec<Dual<N>> = x.iter().map(|&v| Dual::<N>::from(v)).collect();
        let (qd_re, acc) = self.velocity_and_acceleration(&q);
        let qd: Vec<Dual<N>> = (0..x.len()).map(|i| seeded(qd_re[i].re, i)).collect();
        jacobian(&self.eval(model, prep, ws, &q, &qd, &acc).0)
    }
}

/// The `n × n` matrix of the first `n` derivative directions of `n` dual outputs.
fn jacobian<const N: usize>(out: &[Dual<N>]) -> DMatrix<f64> {
    let n = out.len();
    DMatrix::from_fn(n, n, |i, k| tangent(&out[i])[k])
}

/// Computes the Euclidean norm.
fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Solves one stage by Newton's method from the guess `x0`; with `ws_partial`, also computes
/// `∂r/∂qd` at the root (for the adjoint), in that separate workspace so `ws_n` keeps the
/// kinematics of the last `H` evaluation.
#[allow(clippy::too_many_arguments)]
pub fn solve<const N: usize>(
    model: &Model,
    prob: &StageProblem,
    prep_f: &Prepared<f64>,
    prep_n: &Prepared<Dual<N>>,
    ws_f: &mut Workspace<f64>,
    ws_n: &mut Workspace<Dual<N>>,
    ws_partial: Option<&mut Workspace<Dual<N>>>,
    x0: Vec<f64>,
) -> Result<Solved, SimError> {
    let opts = model.options.newton;
    let n = x0.len();
    let mut x = x0;
    let (mut r, mut h, mut scale) = prob.eval_dual(model, prep_n, ws_n, &x);
    let tol = |scale: f64| opts.rtol * scale;
    let mut iterations = 0;
    let mut failures = 0;
    loop {
        let rn = norm(&r);
        if !rn.is_finite() {
            return Err(SimError::NewtonFailed {
                step: prob.step,
                stage: prob.name,
                iterations,
                residual: rn,
                tolerance: tol(scale),
            });
        }
        if rn <= tol(scale) {
            break;
        }
        if iterations >= opts.max_iter {
            return Err(SimError::NewtonFailed {
                step: prob.step,
                stage: prob.name,
                iterations,
                residual: rn,
                tolerance: tol(scale),
            });
        }
        iterations += 1;
        let lu = h.clone().lu();
        let dx = lu
            .solve(&DVector::from_column_slice(&r))
            .ok_or(SimError::Singular { step: prob.step })?;
        // Step-size test: the Newton step estimates the remaining error of x; below 1e-13
        // relative, x is a root to working precision (|r| may sit on the round-off floor).
        let dx_inf = dx.iter().map(|d| d.abs()).fold(0.0, f64::max);
        let x_norm = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        if dx_inf <= 1e-13 * (1.0 + x_norm) {
            break;
        }
        let mut s = 1.0;
        let mut accepted = false;
        let mut xt = vec![0.0; n];
        let mut best = (f64::INFINITY, 1.0);
        for ls in 0..=opts.max_line_search {
            for i in 0..n {
                xt[i] = x[i] - s * dx[i];
            }
            let rt_norm = if ls == 0 {
                let e = prob.eval_dual(model, prep_n, ws_n, &xt);
                let nn = norm(&e.0);
                (r, h, scale) = (e.0, e.1, e.2);
                nn
            } else {
                norm(&prob.eval_f64(model, prep_f, ws_f, &xt).0)
            };
            if rt_norm < best.0 {
                best = (rt_norm, s);
            }
            if rt_norm * rt_norm <= (1.0 - 2e-4 * s) * rn * rn {
                accepted = true;
                break;
            }
            s *= 0.5;
        }
        if accepted {
            failures = 0;
        } else {
            // The residual is only piecewise smooth (contacts switch inside the solve): take
            // the best trial step and keep iterating; give up after repeated failures.
            failures += 1;
            s = best.1;
            if failures > 10 || !best.0.is_finite() {
                let (r0, _, sc0) = prob.eval_dual(model, prep_n, ws_n, &x);
                return Err(SimError::NewtonFailed {
                    step: prob.step,
                    stage: prob.name,
                    iterations,
                    residual: norm(&r0),
                    tolerance: tol(sc0),
                });
            }
            for i in 0..n {
                xt[i] = x[i] - s * dx[i];
            }
        }
        let step_inf = dx.iter().map(|d| (s * d).abs()).fold(0.0, f64::max);
        let x_inf = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        x.copy_from_slice(&xt);
        if s < 1.0 {
            (r, h, scale) = prob.eval_dual(model, prep_n, ws_n, &x);
        }
        // A full-precision Newton step that moves x by round-off only: x is the root to
        // machine precision even if |r| sits above rtol·scale at the round-off floor.
        if accepted && step_inf <= 4.0 * f64::EPSILON * (1.0 + x_inf) {
            break;
        }
    }
    let (qd, _) = prob.velocity_and_acceleration(&x);
    let r_qd = match ws_partial {
        Some(ws) => prob.eval_velocity_partial(model, prep_n, ws, &x),
        None => DMatrix::zeros(n, n),
    };
    Ok(Solved {
        q: x,
        qd,
        h_mat: h,
        r_qd,
        iterations,
    })
}
