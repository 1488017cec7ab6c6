//! Implicit integrators written once as a table (docs/simulator.md §2, §7): a stage producing point
//! `p` solves `residual(q_p, qd_p, Δ_p / (c h²)) = 0` with
//! `Δ_p = q_p - Σ_j a_j q_j - h Σ_j b_j qd_j` and `qd_p = (q_p - Σ_j γ_j q_j) / (β h)`.
//! The Newton matrix and every adjoint coefficient derive from the same table.

/// One implicit stage: coefficients over earlier points (indices into the point list).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct StageTable {
    /// Stage name, for messages.
    pub name: &'static str,
    /// `(point, a_j)`: position terms of `Δ`.
    pub a: Vec<(usize, f64)>,
    /// `(point, b_j)`: velocity terms of `Δ` (times `h`).
    pub b: Vec<(usize, f64)>,
    /// `(point, γ_j)`: position terms of the velocity formula.
    pub gamma: Vec<(usize, f64)>,
    /// `β`: the velocity formula divides by `β h`.
    pub beta: f64,
    /// `c`: the force term is `c h² f`.
    pub c: f64,
    /// The stage's step as a fraction of the model's `h` (1, or `1/2^k` for fallback substeps).
    pub h_scale: f64,
}

/// The SDIRK2 coefficient `α = 1 - 1/√2`.
pub(super) const SDIRK_ALPHA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;

impl StageTable {
    /// Backward Euler from point `prev`: `Δ = q - q_prev - h qd_prev`, `qd = (q - q_prev)/h`.
    pub(crate) fn bdf1(prev: usize) -> Self {
        Self {
            name: "BDF1",
            a: vec![(prev, 1.0)],
            b: vec![(prev, 1.0)],
            gamma: vec![(prev, 1.0)],
            beta: 1.0,
            c: 1.0,
            h_scale: 1.0,
        }
    }

    /// A backward-Euler substep of `h_scale · h` from point `prev`: the fallback when a stage's
    /// Newton solve fails (the step is redone as `1/h_scale` such substeps).
    pub(crate) fn bdf1_substep(prev: usize, h_scale: f64) -> Self {
        Self {
            name: "BDF1 substep",
            h_scale,
            ..Self::bdf1(prev)
        }
    }

    /// SDIRK2 stage a from point `p0`: backward Euler with step `α h`.
    pub(crate) fn sdirk_a(p0: usize) -> Self {
        let al = SDIRK_ALPHA;
        Self {
            name: "SDIRK2 stage a",
            a: vec![(p0, 1.0)],
            b: vec![(p0, al)],
            gamma: vec![(p0, 1.0)],
            beta: al,
            c: al * al,
            h_scale: 1.0,
        }
    }

    /// SDIRK2 final stage from `p0` and stage point `pa`:
    /// `Δ = q - q0 - (2α-1) h qd0 - 2(1-α) h qd_a`, `qd = (q + (1/α - 2) q0 - (1-α)/α q_a)/(α h)`.
    pub(crate) fn sdirk_1(p0: usize, pa: usize) -> Self {
        let al = SDIRK_ALPHA;
        Self {
            name: "SDIRK2 stage 1",
            a: vec![(p0, 1.0)],
            b: vec![(p0, 2.0 * al - 1.0), (pa, 2.0 * (1.0 - al))],
            gamma: vec![(p0, -(1.0 / al - 2.0)), (pa, (1.0 - al) / al)],
            beta: al,
            c: al * al,
            h_scale: 1.0,
        }
    }

    /// BDF2 from points `p1` (last) and `p0` (the one before):
    /// `Δ = q - 4/3 q1 + 1/3 q0 - 8/9 h qd1 + 2/9 h qd0`, `qd = 3/(2h) (q - 4/3 q1 + 1/3 q0)`.
    pub(crate) fn bdf2(p1: usize, p0: usize) -> Self {
        Self {
            name: "BDF2",
            a: vec![(p1, 4.0 / 3.0), (p0, -1.0 / 3.0)],
            b: vec![(p1, 8.0 / 9.0), (p0, -2.0 / 9.0)],
            gamma: vec![(p1, 4.0 / 3.0), (p0, -1.0 / 3.0)],
            beta: 2.0 / 3.0,
            c: 4.0 / 9.0,
            h_scale: 1.0,
        }
    }

    /// Computes `s1 = Σ a_j q_j + h Σ b_j qd_j` and `s2 = Σ γ_j q_j` from the point history.
    pub(crate) fn history(&self, h: f64, q: &[Vec<f64>], qd: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
        let h = h * self.h_scale;
        let n = q[0].len();
        let mut s1 = vec![0.0; n];
        let mut s2 = vec![0.0; n];
        for &(j, a) in &self.a {
            for i in 0..n {
                s1[i] += a * q[j][i];
            }
        }
        for &(j, b) in &self.b {
            for i in 0..n {
                s1[i] += h * b * qd[j][i];
            }
        }
        for &(j, g) in &self.gamma {
            for i in 0..n {
                s2[i] += g * q[j][i];
            }
        }
        (s1, s2)
    }

    /// The effective step of this stage, `β h` (used for the predictor).
    pub(crate) fn step(&self, h: f64) -> f64 {
        self.beta * h * self.h_scale
    }
}
