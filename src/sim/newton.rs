//! Newton's method for one implicit stage: chord iterations on `f64` residuals with the Newton
//! matrix carried over from the previous stage and refined by Broyden updates, falling back to
//! exact Newton steps (Jacobian from dual numbers) with an Armijo backtracking line search on
//! `½ |r|²` when a chord step stops contracting. Also the exact stage derivatives the adjoint
//! tape records at a root (`StageProblem::eval_partials`).

use nalgebra::{DMatrix, DVector};

use super::data::{Prepared, Workspace};
use super::dynamics::{EvalFlags, residual};
use super::error::SimError;
use super::model::Model;
use super::partials::{Derivatives, PartialsWorkspace, values_into, velocity_partials};
use super::scalar::{Dual, Mixed, Real, seeded, tangent};

/// The stage being solved: history sums and coefficients.
pub(super) struct StageProblem<'a> {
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
pub(super) struct Solved {
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Exact Jacobian evaluations taken (dual-number residuals).
    pub jacobians: usize,
}

/// The exact derivatives of a stage residual at a root, for the adjoint tape.
pub(super) struct StageJacobian {
    /// Total derivative `H = dr/dq` (velocities and accelerations follow `q`).
    pub h_mat: DMatrix<f64>,
    /// Partial derivative `∂r/∂qd`.
    pub r_qd: DMatrix<f64>,
}

/// The inverse of a Newton matrix kept between stages (the chord matrix, refined by Broyden
/// updates), with the stage coefficients it was built for.
pub(super) struct NewtonMatrix {
    inv: DMatrix<f64>,
    /// Scratch of the Broyden update: `B⁻¹y`.
    biy: DVector<f64>,
    n: usize,
    beta_h: f64,
    ch2: f64,
}

impl NewtonMatrix {
    /// Inverts `h_mat`, the Newton matrix of a stage with coefficients `beta_h`, `ch2`; `None`
    /// if it is singular.
    pub(super) fn new(h_mat: DMatrix<f64>, beta_h: f64, ch2: f64) -> Option<Self> {
        let n = h_mat.nrows();
        let inv = h_mat.lu().try_inverse()?;
        inv.iter().all(|v| v.is_finite()).then_some(Self {
            inv,
            biy: DVector::zeros(n),
            n,
            beta_h,
            ch2,
        })
    }

    /// Applies Broyden's second ("bad") rank-one update, which corrects the inverse directly,
    /// for the step `s` that changed the residual by `y`: `B⁻¹ += (s - B⁻¹y) yᵀ / (yᵀy)`, the
    /// least change of `B⁻¹` that maps `y` to `s`. Measured on the Flip Box rollout against the
    /// first ("good") method: 9.0 instead of 8.4 chord iterations per stage, but 0.14 instead of
    /// 0.36 exact Jacobians, 7% less forward time.
    fn broyden_update(&mut self, s: &DVector<f64>, y: &DVector<f64>) {
        let yy = y.dot(y);
        if yy <= 0.0 || !yy.is_finite() {
            return;
        }
        self.biy.gemv(1.0, &self.inv, y, 0.0);
        // u = (s - B⁻¹y)/(yᵀy), kept in `biy`.
        self.biy.axpy(1.0 / yy, s, -1.0 / yy);
        self.inv.ger(1.0, &self.biy, y, 1.0);
    }

    /// Whether this matrix was built for a stage with the same coefficients as `prob`.
    fn fits(&self, prob: &StageProblem) -> bool {
        self.beta_h == prob.beta_h && self.ch2 == prob.ch2 && self.n == prob.s1.len()
    }
}

impl StageProblem<'_> {
    /// Computes `qd = (x - s2)/(βh)` and `acc = (x - s1)/(c h²)` of positions `x` into the
    /// buffers, in any scalar.
    fn velocity_and_acceleration_into<T: super::scalar::Real>(
        &self,
        x: &[T],
        qd: &mut Vec<T>,
        acc: &mut Vec<T>,
    ) {
        let ibh = T::cst(1.0 / self.beta_h);
        let ich2 = T::cst(1.0 / self.ch2);
        qd.clear();
        qd.extend(x.iter().zip(self.s2).map(|(&q, &s)| (q - T::cst(s)) * ibh));
        acc.clear();
        acc.extend(x.iter().zip(self.s1).map(|(&q, &s)| (q - T::cst(s)) * ich2));
    }

    /// Computes `(qd, acc)` of positions `x` in any scalar.
    pub(crate) fn velocity_and_acceleration<T: super::scalar::Real>(
        &self,
        x: &[T],
    ) -> (Vec<T>, Vec<T>) {
        let (mut qd, mut acc) = (Vec::with_capacity(x.len()), Vec::with_capacity(x.len()));
        self.velocity_and_acceleration_into(x, &mut qd, &mut acc);
        (qd, acc)
    }

    /// Computes `residual(q, qd, acc)` of this stage in any scalar into `out`; returns the force
    /// scale.
    #[allow(clippy::too_many_arguments)]
    fn eval_into<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
        &self,
        model: &Model,
        prep: &Prepared<D>,
        ws: &mut Workspace<T, P>,
        q: &[P],
        qd: &[T],
        acc: &[T],
        out: &mut [T],
    ) -> f64 {
        residual(
            model,
            prep,
            q,
            qd,
            acc,
            self.tau_motor,
            EvalFlags::ALL,
            ws,
            out,
            None,
        )
    }

    /// Computes `residual(q, qd, acc)` of this stage in any scalar; returns `(r, scale)`.
    fn eval<D: Real, P: Real + Mixed<D>, T: Real + Mixed<D> + Mixed<P>>(
        &self,
        model: &Model,
        prep: &Prepared<D>,
        ws: &mut Workspace<T, P>,
        q: &[P],
        qd: &[T],
        acc: &[T],
    ) -> (Vec<T>, f64) {
        let mut out = vec![T::zero(); q.len()];
        let scale = self.eval_into(model, prep, ws, q, qd, acc, &mut out);
        (out, scale)
    }

    /// Computes the residual at `x` in `f64` into `out`, with `scratch` holding `qd` and `acc`;
    /// returns the force scale (no allocation: the chord iterations' hot path).
    fn eval_f64_into(
        &self,
        model: &Model,
        prep: &Prepared<f64>,
        ws: &mut Workspace<f64>,
        x: &[f64],
        scratch: &mut [Vec<f64>; 2],
        out: &mut [f64],
    ) -> f64 {
        let [qd, acc] = scratch;
        self.velocity_and_acceleration_into(x, qd, acc);
        self.eval_into(model, prep, ws, x, qd, acc, out)
    }

    /// Computes the residual at `x` in `f64`; returns `(r, scale)`.
    pub(super) fn eval_f64(
        &self,
        model: &Model,
        prep: &Prepared<f64>,
        ws: &mut Workspace<f64>,
        x: &[f64],
    ) -> (Vec<f64>, f64) {
        let mut out = vec![0.0; x.len()];
        let mut scratch = [Vec::new(), Vec::new()];
        let scale = self.eval_f64_into(model, prep, ws, x, &mut scratch, &mut out);
        (out, scale)
    }

    /// Computes the residual at `x` and its total derivative `H = dr/dq` (positions seeded,
    /// velocities and accelerations follow from them); returns `(r, H, scale)`.
    pub(super) fn eval_dual<const N: usize>(
        &self,
        model: &Model,
        prep: &Prepared<f64>,
        ws: &mut Workspace<Dual<N>>,
        x: &[f64],
    ) -> (Vec<f64>, DMatrix<f64>, f64) {
        let q: Vec<Dual<N>> = (0..x.len()).map(|i| seeded(x[i], i)).collect();
        let (qd, acc) = self.velocity_and_acceleration(&q);
        let (out, scale) = self.eval(model, prep, ws, &q, &qd, &acc);
        (out.iter().map(|v| v.re).collect(), jacobian(&out), scale)
    }

    /// Computes the residual's exact derivatives at `x`: `H = dr/dq` by a pass of `M ≥ n` dual
    /// directions with positions seeded (velocities and accelerations follow them, as in
    /// [`Self::eval_dual`]; `ws` keeps its kinematics for the variables' derivatives), and
    /// `∂r/∂qd` by the analytical sweep of [`velocity_partials`] on the `H` pass's values
    /// (`Derivatives::Analytic`) or by a second dual pass with velocities seeded alone on `f64`
    /// positions in `ws_qd` (`Derivatives::Dual`, the reference).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval_partials<const M: usize>(
        &self,
        model: &Model,
        prep: &Prepared<f64>,
        ws: &mut StateWorkspaces<M>,
        x: &[f64],
        derivatives: Derivatives,
    ) -> StageJacobian {
        let n = x.len();
        let q: Vec<Dual<M>> = (0..n).map(|i| seeded(x[i], i)).collect();
        let (qd, acc) = self.velocity_and_acceleration(&q);
        let analytic = derivatives == Derivatives::Analytic;
        if analytic {
            // Record the active contact points (values) for the analytical sweeps.
            let mut active = ws.f.active.take().unwrap_or_default();
            active.clear();
            ws.w.active = Some(active);
        }
        let (out, _) = self.eval(model, prep, &mut ws.w, &q, &qd, &acc);
        let h_mat = jacobian(&out);
        let r_qd = if analytic {
            // The H pass's values are the root's f64 kinematics: no extra residual.
            values_into(&mut ws.w, &mut ws.f);
            let qd: Vec<f64> = qd.iter().map(|v| v.re).collect();
            velocity_partials(model, prep, &ws.f, x, &qd, &mut ws.partials)
        } else {
            let qd: Vec<Dual<M>> = (0..n).map(|i| seeded(qd[i].re, i)).collect();
            let acc: Vec<Dual<M>> = acc.iter().map(|a| Dual::constant(a.re)).collect();
            let (out, _) = self.eval(model, prep, &mut ws.w_qd, x, &qd, &acc);
            jacobian(&out)
        };
        StageJacobian { h_mat, r_qd }
    }
}

/// The workspaces of the stage partials ([`StageProblem::eval_partials`]): the `H` pass's, the
/// dual `∂r/∂qd` pass's, the `H` pass's values and the analytical sweeps'.
pub(crate) struct StateWorkspaces<const M: usize> {
    /// The `H` pass (positions seeded); its kinematics give the variables' derivatives.
    pub w: Workspace<Dual<M>>,
    /// The dual `∂r/∂qd` pass (velocities seeded on `f64` positions).
    pub w_qd: Workspace<Dual<M>, f64>,
    /// The values of the `H` pass's kinematics and active contact points, for the sweeps.
    pub f: Workspace<f64>,
    /// The analytical sweeps' scratch.
    pub partials: PartialsWorkspace,
}

impl<const M: usize> Default for StateWorkspaces<M> {
    fn default() -> Self {
        Self {
            w: Workspace::default(),
            w_qd: Workspace::default(),
            f: Workspace::default(),
            partials: PartialsWorkspace::default(),
        }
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

/// Computes the largest absolute entry.
fn norm_inf(v: &[f64]) -> f64 {
    v.iter().map(|d| d.abs()).fold(0.0, f64::max)
}

/// A chord step is kept when it shrinks `|r|` at least by this factor; otherwise the Jacobian
/// is re-evaluated at the current iterate and the solve continues with exact Newton steps.
const CHORD_CONTRACTION: f64 = 0.5;

/// Solves one stage from the guess `x0`. `chord` holds the Newton matrix carried over from the
/// previous stage (used while it contracts, replaced by exact Jacobians when it does not) and on
/// return the last matrix used, for the next stage. Each iteration: the convergence and failure
/// tests, the Newton direction `dx = B⁻¹ r`, then a chord step (kept if it contracts) or an
/// exact step with a line search.
#[allow(clippy::too_many_arguments)]
pub(super) fn solve<const N: usize>(
    model: &Model,
    prob: &StageProblem,
    prep_f: &Prepared<f64>,
    ws_f: &mut Workspace<f64>,
    ws_n: &mut Workspace<Dual<N>>,
    chord: &mut Option<NewtonMatrix>,
    x0: Vec<f64>,
) -> Result<Solved, SimError> {
    let mut it = NewtonIteration::start(model, prob, prep_f, ws_f, ws_n, chord, x0)?;
    loop {
        let rn = norm(&it.r);
        if it.converged(rn)? {
            break;
        }
        it.iterations += 1;
        it.direction();
        // Step-size test: the Newton step estimates the remaining error of x; below 1e-13
        // relative, x is a root to working precision (|r| may sit on the round-off floor).
        let x_inf = norm_inf(&it.x);
        if it.exact && norm_inf(it.dx.as_slice()) <= 1e-13 * (1.0 + x_inf) {
            break;
        }
        let done = if it.exact {
            it.exact_step(rn, x_inf)?
        } else {
            it.chord_step(rn, x_inf)?
        };
        if done {
            break;
        }
    }
    let (qd, _) = prob.velocity_and_acceleration(&it.x);
    Ok(Solved {
        q: it.x,
        qd,
        iterations: it.iterations,
        jacobians: it.jacobians,
    })
}

/// One stage's Newton iteration in progress: the stage and its workspaces, the iterate `x` with
/// its residual `r` and force scale, and the buffers of the steps (no allocation per iteration).
struct NewtonIteration<'a, const N: usize> {
    model: &'a Model,
    prob: &'a StageProblem<'a>,
    prep_f: &'a Prepared<f64>,
    ws_f: &'a mut Workspace<f64>,
    ws_n: &'a mut Workspace<Dual<N>>,
    chord: &'a mut Option<NewtonMatrix>,
    x: Vec<f64>,
    r: Vec<f64>,
    scale: f64,
    /// The matrix in `chord` is the Jacobian at the current `x`.
    exact: bool,
    jacobians: usize,
    iterations: usize,
    /// Consecutive line searches that found no acceptable step.
    failures: usize,
    xt: Vec<f64>,
    scratch: [Vec<f64>; 2],
    rt: Vec<f64>,
    r_vec: DVector<f64>,
    dx: DVector<f64>,
    y: DVector<f64>,
}

impl<'a, const N: usize> NewtonIteration<'a, N> {
    /// The residual at `x0`, with the carried matrix if it fits this stage, else an exact
    /// Jacobian.
    fn start(
        model: &'a Model,
        prob: &'a StageProblem<'a>,
        prep_f: &'a Prepared<f64>,
        ws_f: &'a mut Workspace<f64>,
        ws_n: &'a mut Workspace<Dual<N>>,
        chord: &'a mut Option<NewtonMatrix>,
        x0: Vec<f64>,
    ) -> Result<Self, SimError> {
        let n = x0.len();
        let mut it = Self {
            model,
            prob,
            prep_f,
            ws_f,
            ws_n,
            chord,
            x: x0,
            r: Vec::new(),
            scale: 0.0,
            exact: false,
            jacobians: 0,
            iterations: 0,
            failures: 0,
            xt: vec![0.0; n],
            scratch: [Vec::with_capacity(n), Vec::with_capacity(n)],
            rt: vec![0.0; n],
            r_vec: DVector::zeros(n),
            dx: DVector::zeros(n),
            y: DVector::zeros(n),
        };
        match it.chord.take() {
            Some(m) if m.fits(prob) => {
                (it.r, it.scale) = prob.eval_f64(model, prep_f, it.ws_f, &it.x);
                *it.chord = Some(m);
            }
            _ => it.refresh()?,
        }
        Ok(it)
    }

    /// The failure of this stage at residual norm `rn`.
    fn fail(&self, rn: f64) -> SimError {
        SimError::NewtonFailed {
            step: self.prob.step,
            stage: self.prob.name,
            iterations: self.iterations,
            residual: rn,
            tolerance: self.model.options.newton.rtol * self.scale,
        }
    }

    /// Whether `|r| = rn` is within the tolerance; a non-finite residual or the iteration limit
    /// is the stage's failure.
    fn converged(&self, rn: f64) -> Result<bool, SimError> {
        let opts = self.model.options.newton;
        if !rn.is_finite() {
            return Err(self.fail(rn));
        }
        if rn <= opts.rtol * self.scale {
            return Ok(true);
        }
        if self.iterations >= opts.max_iter {
            return Err(self.fail(rn));
        }
        Ok(false)
    }

    /// The Newton direction `dx = B⁻¹ r` with the current matrix.
    fn direction(&mut self) {
        self.r_vec.copy_from_slice(&self.r);
        self.dx.gemv(
            1.0,
            &self
                .chord
                .as_ref()
                .expect("a Newton matrix is set above")
                .inv,
            &self.r_vec,
            0.0,
        );
    }

    /// Evaluates the residual and the exact Jacobian at `x` and makes that Jacobian the Newton
    /// matrix (the next step is exact).
    fn refresh(&mut self) -> Result<(), SimError> {
        let (r, h, scale) = self
            .prob
            .eval_dual(self.model, self.prep_f, self.ws_n, &self.x);
        *self.chord = Some(NewtonMatrix::new(h, self.prob.beta_h, self.prob.ch2).ok_or(
            SimError::Singular {
                step: self.prob.step,
            },
        )?);
        (self.r, self.scale) = (r, scale);
        self.jacobians += 1;
        self.exact = true;
        Ok(())
    }

    /// Chord step: keep it (with a Broyden update of the matrix) if it contracts `|r|`, else
    /// refresh the Jacobian at `x`. Returns whether `x` has converged.
    fn chord_step(&mut self, rn: f64, x_inf: f64) -> Result<bool, SimError> {
        let n = self.x.len();
        for i in 0..n {
            self.xt[i] = self.x[i] - self.dx[i];
        }
        let st = self.prob.eval_f64_into(
            self.model,
            self.prep_f,
            self.ws_f,
            &self.xt,
            &mut self.scratch,
            &mut self.rt,
        );
        let rtn = norm(&self.rt);
        if rtn.is_finite() && rtn <= CHORD_CONTRACTION * rn {
            // Broyden update with the step s = -dx and the residual change y.
            for i in 0..n {
                self.y[i] = self.rt[i] - self.r_vec[i];
            }
            self.dx.neg_mut();
            if let Some(m) = self.chord.as_mut() {
                m.broyden_update(&self.dx, &self.y);
            }
            self.x.copy_from_slice(&self.xt);
            std::mem::swap(&mut self.r, &mut self.rt);
            self.scale = st;
            if norm_inf(self.dx.as_slice()) <= 4.0 * f64::EPSILON * (1.0 + x_inf) {
                return Ok(true);
            }
        } else {
            self.refresh()?;
        }
        Ok(false)
    }

    /// Exact Newton step with an Armijo backtracking line search; the next matrix is the
    /// Jacobian at the new iterate after a damped step, this one as a chord after a full step.
    /// Returns whether `x` has converged.
    fn exact_step(&mut self, rn: f64, x_inf: f64) -> Result<bool, SimError> {
        let s = self.line_search(rn)?;
        let step_inf = s * norm_inf(self.dx.as_slice());
        self.x.copy_from_slice(&self.xt);
        if s < 1.0 {
            // A damped step: the next step needs the Jacobian at the new iterate.
            self.refresh()?;
        } else {
            // A full step: carry on with this matrix as a chord.
            self.exact = false;
        }
        // A full-precision Newton step that moves x by round-off only: x is the root to
        // machine precision even if |r| sits above rtol·scale at the round-off floor.
        Ok(self.failures == 0 && step_inf <= 4.0 * f64::EPSILON * (1.0 + x_inf))
    }

    /// The Armijo backtracking search along `-dx` from `x` (`|r| = rn`): leaves the trial point
    /// in `xt` with its residual in `r` and returns its step length. Without an acceptable step
    /// it takes the best trial and counts a failure; repeated failures fail the stage.
    fn line_search(&mut self, rn: f64) -> Result<f64, SimError> {
        let n = self.x.len();
        let mut s = 1.0;
        let mut accepted = None;
        let mut best = (f64::INFINITY, 1.0);
        for _ in 0..=self.model.options.newton.max_line_search {
            for i in 0..n {
                self.xt[i] = self.x[i] - s * self.dx[i];
            }
            let (rt, st) = self
                .prob
                .eval_f64(self.model, self.prep_f, self.ws_f, &self.xt);
            let rt_norm = norm(&rt);
            if rt_norm < best.0 {
                best = (rt_norm, s);
            }
            if rt_norm * rt_norm <= (1.0 - 2e-4 * s) * rn * rn {
                accepted = Some((rt, st));
                break;
            }
            s *= 0.5;
        }
        match accepted {
            Some((rt, st)) => {
                self.failures = 0;
                (self.r, self.scale) = (rt, st);
            }
            None => {
                // The residual is only piecewise smooth (contacts switch inside the solve): take
                // the best trial step and keep iterating; give up after repeated failures.
                self.failures += 1;
                s = best.1;
                if self.failures > 10 || !best.0.is_finite() {
                    return Err(self.fail(rn));
                }
                for i in 0..n {
                    self.xt[i] = self.x[i] - s * self.dx[i];
                }
                (self.r, self.scale) =
                    self.prob
                        .eval_f64(self.model, self.prep_f, self.ws_f, &self.xt);
            }
        }
        Ok(s)
    }
}
