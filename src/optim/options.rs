//! Settings of a bounded L-BFGS-B run.

/// Settings of [`minimize_bounded`](super::minimize_bounded).
///
/// [`Default`] gives the settings of `scipy.optimize.minimize(method="L-BFGS-B")`
/// that the reference implementation relies on, with `max_iter` 100
/// (the reference's flip and rotate runs; reach uses 500).
#[derive(Clone, Debug, PartialEq)]
pub struct LbfgsbOptions {
    /// Number of correction pairs kept in the limited-memory Hessian (scipy `maxcor`).
    pub memory: usize,
    /// Maximum number of iterations, i.e. accepted line-search steps (scipy `maxiter`).
    pub max_iter: usize,
    /// Maximum number of objective evaluations (scipy `maxfun`). Unlike scipy, this is a hard
    /// cap: the objective is never called more often than this.
    pub max_evals: usize,
    /// Stop when the infinity norm of the projected gradient is at most this (scipy `gtol`).
    pub pgtol: f64,
    /// Stop when `(f_prev - f) / max(|f_prev|, |f|, 1) <= ftol` after an iteration (scipy `ftol`).
    pub ftol: f64,
    /// Maximum number of evaluations in one line search (scipy `maxls`).
    pub max_line_search: usize,
}

impl Default for LbfgsbOptions {
    // scipy's L-BFGS-B defaults, with max_iter 100.
    fn default() -> Self {
        Self {
            memory: 10,
            max_iter: 100,
            max_evals: 15_000,
            pgtol: 1e-5,
            ftol: 2.220_446_049_250_313e-9,
            max_line_search: 20,
        }
    }
}
