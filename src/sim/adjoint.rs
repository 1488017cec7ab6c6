//! The adjoint (backward) pass: exact total derivatives of a loss
//! `L = Σ_t l_t(q_t, qd_t, u_t, var_t)` with respect to every step's inputs, the initial state
//! and the design directions (docs/simulator.md §4, derived from the stage table).
//!
//! For a stage producing point `p` with `r(q_p; q_j, qd_j, u, P) = 0`, after adding the explicit
//! velocity formula's adjoint (`q̄_p += q̇̄_p/(βh)`, `q̄_j -= γ_j q̇̄_p/(βh)`):
//! `λ = H^-T q̄_p`, then `q̄_j += a_j/(c h²) M λ + γ_j/(βh) (∂r/∂qd)^T λ`,
//! `q̇̄_j += h b_j/(c h²) M λ`, `ū += B^T λ`, `P̄ -= (∂r/∂P)^T λ`.

use nalgebra::DVector;

use super::error::SimError;
use super::rollout::Rollout;
use super::sweep::RolloutSweep;
use super::tape::StageTape;

/// Partial derivatives of the loss, indexed like the rollout: states `0..=T`, controls `0..T`.
/// An empty outer vector means all zeros.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LossPartials {
    /// `∂L/∂q_t`, `T + 1` rows of `n`.
    pub dq: Vec<Vec<f64>>,
    /// `∂L/∂qd_t`, `T + 1` rows of `n`.
    pub dqd: Vec<Vec<f64>>,
    /// `∂L/∂u_t`, `T` rows of `nu` (explicit dependence, e.g. an effort term).
    pub du: Vec<Vec<f64>>,
    /// `∂L/∂var_t`, `T + 1` rows of `nvar` points.
    pub dvar: Vec<Vec<[f64; 3]>>,
}

/// Total derivatives of the loss.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradients<const K: usize> {
    /// `dL/du_t`, `T` rows of `nu`.
    pub du: Vec<Vec<f64>>,
    /// `dL/dq0`.
    pub dq0: Vec<f64>,
    /// `dL/dqd0`.
    pub dqd0: Vec<f64>,
    /// `dL/dP` along the `K` design directions of the rollout.
    pub ddesign: [f64; K],
}

/// Checks the shape of a partials block.
fn check_rows<T>(what: &str, rows: &[Vec<T>], count: usize, width: usize) -> Result<(), SimError> {
    if rows.is_empty() {
        return Ok(());
    }
    if rows.len() != count {
        return Err(SimError::BadPartials(format!(
            "{what} has {} rows, expected {count}",
            rows.len()
        )));
    }
    if let Some((t, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != width) {
        return Err(SimError::BadPartials(format!(
            "{what}[{t}] has length {}, expected {width}",
            r.len()
        )));
    }
    Ok(())
}

/// The adjoint accumulators of a backward pass: `q̄`, `q̇̄` per point, `P̄`, `ū` per step.
struct Adjoints<const K: usize> {
    qbar: Vec<DVector<f64>>,
    qdbar: Vec<DVector<f64>>,
    pbar: [f64; K],
    ubar: Vec<Vec<f64>>,
}

/// Scratch vectors reused by every stage (no allocation per stage).
struct StageScratch {
    w: DVector<f64>,
    lam: DVector<f64>,
    m_lam: DVector<f64>,
    rqd_lam: DVector<f64>,
}

impl<const K: usize> Rollout<K> {
    /// Computes the total derivatives of the loss whose partials are `partials`: the partials
    /// checked and seeded at their points, then every stage in reverse (`λ`, the state and control
    /// adjoints, the design's share), then the reverse design sweep's contraction.
    pub fn backward(&self, partials: &LossPartials) -> Result<Gradients<K>, SimError> {
        self.check_partials(partials)?;
        let mut adj = self.seed_adjoints(partials);
        // The reverse design sweep (docs/simulator.md §4), when the rollout keeps its data; each
        // step end's variable partials join the sweep of the stage that produced its point.
        let mut sweep = self
            .sweep
            .as_deref()
            .map(|s| RolloutSweep::new(&s.model, &s.prep_f));
        let mut point_step = vec![None; self.npoints];
        for (t, &p) in self.step_point.iter().enumerate() {
            point_step[p] = Some(t);
        }
        let var_seed = |p: usize| {
            point_step[p].and_then(|t: usize| partials.dvar.get(t).map(|v| v.as_slice()))
        };
        let n = self.ndof;
        let mut scratch = StageScratch {
            w: DVector::zeros(n),
            lam: DVector::zeros(n),
            m_lam: DVector::zeros(n),
            rqd_lam: DVector::zeros(n),
        };
        for st in self.stages.iter().rev() {
            self.stage_adjoint(st, &mut adj, &mut scratch)?;
            let lam = &scratch.lam;
            match (&mut sweep, &st.root) {
                (Some(sw), Some(root)) => sw.stage(root, lam.as_slice(), var_seed(st.point)),
                _ => {
                    for i in 0..n {
                        for (d, pb) in adj.pbar.iter_mut().enumerate() {
                            *pb -= st.r_p[i][d] * lam[i];
                        }
                    }
                }
            }
        }
        if let (Some(mut sw), Some(sd)) = (sweep, self.sweep.as_deref()) {
            if let Some(vs) = var_seed(0) {
                sw.initial(&self.states[0].q, vs);
            }
            for (pb, d) in adj.pbar.iter_mut().zip(sw.finish(&sd.prep_k)) {
                *pb += d;
            }
        }
        Ok(Gradients {
            du: adj.ubar,
            dq0: adj.qbar[0].iter().copied().collect(),
            dqd0: adj.qdbar[0].iter().copied().collect(),
            ddesign: adj.pbar,
        })
    }

    /// Refuses a rollout without a tape and partials of the wrong shape or not finite.
    fn check_partials(&self, partials: &LossPartials) -> Result<(), SimError> {
        if !self.has_tape {
            return Err(SimError::BadPartials(
                "the rollout was run without a tape (RecordOptions::tape = false)".into(),
            ));
        }
        let (n, nu, nv) = (self.ndof, self.nu, self.nvar);
        let steps = self.steps();
        check_rows("dq", &partials.dq, steps + 1, n)?;
        check_rows("dqd", &partials.dqd, steps + 1, n)?;
        check_rows("du", &partials.du, steps, nu)?;
        check_rows("dvar", &partials.dvar, steps + 1, nv)?;
        for (what, rows) in [
            ("dq", &partials.dq),
            ("dqd", &partials.dqd),
            ("du", &partials.du),
        ] {
            for (t, r) in rows.iter().enumerate() {
                super::error::check_finite_named(|| format!("loss partials {what}[{t}]"), r)?;
            }
        }
        for (t, r) in partials.dvar.iter().enumerate() {
            super::error::check_finite_named(
                || format!("loss partials dvar[{t}]"),
                r.as_flattened(),
            )?;
        }
        Ok(())
    }

    /// The loss's explicit partials at their points: `∂L/∂q_t`, `∂L/∂qd_t`, the variables'
    /// partials through the variable tape (`q̄ += (∂var/∂q)ᵀ v̄`, `P̄ += (∂var/∂P)ᵀ v̄`), `∂L/∂u_t`.
    fn seed_adjoints(&self, partials: &LossPartials) -> Adjoints<K> {
        let (n, nu) = (self.ndof, self.nu);
        let steps = self.steps();
        let mut qbar = vec![DVector::<f64>::zeros(n); self.npoints];
        let mut qdbar = vec![DVector::<f64>::zeros(n); self.npoints];
        let mut pbar = [0.0; K];
        let mut ubar = vec![vec![0.0; nu]; steps];
        for t in 0..=steps {
            let p = self.step_point[t];
            if let Some(r) = partials.dq.get(t) {
                qbar[p] += DVector::from_column_slice(r);
            }
            if let Some(r) = partials.dqd.get(t) {
                qdbar[p] += DVector::from_column_slice(r);
            }
            if let Some(vb) = partials.dvar.get(t) {
                let tape = &self.var_tape[t];
                for (k, g) in vb.iter().enumerate() {
                    for c in 0..3 {
                        let row = 3 * k + c;
                        if g[c] == 0.0 {
                            continue;
                        }
                        for i in 0..n {
                            qbar[p][i] += tape.dq[row * n + i] * g[c];
                        }
                        for (d, pb) in pbar.iter_mut().enumerate() {
                            *pb += tape.dp[row][d] * g[c];
                        }
                    }
                }
            }
        }
        for (t, r) in partials.du.iter().enumerate() {
            ubar[t].copy_from_slice(r);
        }
        Adjoints {
            qbar,
            qdbar,
            pbar,
            ubar,
        }
    }

    /// One stage in reverse (the module's equations): the velocity formula's adjoint, then
    /// `λ = H^-T q̄_p` (left in `scratch.lam`) and its share of `q̄_j`, `q̇̄_j` and `ū`.
    #[allow(clippy::needless_range_loop)]
    fn stage_adjoint(
        &self,
        st: &StageTape<K>,
        adj: &mut Adjoints<K>,
        scratch: &mut StageScratch,
    ) -> Result<(), SimError> {
        let (n, nu) = (self.ndof, self.nu);
        let StageScratch {
            w,
            lam,
            m_lam,
            rqd_lam,
        } = scratch;
        let Adjoints {
            qbar, qdbar, ubar, ..
        } = adj;
        let p = st.point;
        let tb = &st.table;
        let h = self.h * tb.h_scale;
        let bh = tb.beta * h;
        let ch2 = tb.c * h * h;
        // Explicit velocity formula qd_p = (q_p - Σ γ_j q_j)/(βh).
        for i in 0..n {
            w[i] = qdbar[p][i] / bh;
        }
        qbar[p] += &*w;
        for &(j, g) in &tb.gamma {
            for i in 0..n {
                qbar[j][i] -= w[i] * g;
            }
        }
        // Implicit position: λ = H^-T q̄_p.
        lam.copy_from(&qbar[p]);
        if !st.lu_t.solve_mut(lam) {
            return Err(SimError::Singular {
                step: st.control + 1,
            });
        }
        st.mass.tr_mul_to(&*lam, m_lam);
        st.r_qd.tr_mul_to(&*lam, rqd_lam);
        for &(j, a) in &tb.a {
            let c = a / ch2;
            for i in 0..n {
                qbar[j][i] += m_lam[i] * c;
            }
        }
        for &(j, g) in &tb.gamma {
            let c = g / bh;
            for i in 0..n {
                qbar[j][i] += rqd_lam[i] * c;
            }
        }
        for &(j, b) in &tb.b {
            let c = h * b / ch2;
            for i in 0..n {
                qdbar[j][i] += m_lam[i] * c;
            }
        }
        let u = &self.controls[st.control];
        for (k, ub) in ubar[st.control].iter_mut().enumerate() {
            if u[k].abs() > 1.0 {
                continue;
            }
            for i in 0..n {
                *ub += self.motor_b[i * nu + k] * lam[i];
            }
        }
        Ok(())
    }
}
