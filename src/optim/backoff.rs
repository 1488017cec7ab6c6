//! The line search that backs off from failed points: Moré–Thuente, restarted on a shorter
//! interval whenever a trial point's objective is non-finite.

use basin::{
    LineSearch, LineSearchBounds, LineSearchOutcome, LineSearchResult, MoreThuente, Problem,
};

use super::adapter::{Abort, Adapter};

/// Fraction of the failed trial step that bounds the next search.
const SHRINK: f64 = 0.5;

/// Moré–Thuente (`dcsrch`, as in L-BFGS-B's `lnsrlb`) that treats a trial point with a
/// non-finite value or gradient (a failed simulation) as a point of infinite value: the search
/// restarts along the same direction with its maximum step set to half the failed step, up to
/// `max_retries` times; then it reports a failed line search, which L-BFGS-B answers by
/// resetting its limited-memory model (and stops with a line-search failure if that fails too).
///
/// Searches that meet no failure are exactly Moré–Thuente's, so the iterates match scipy.
pub(super) struct BackingOff {
    inner: MoreThuente<f64>,
    max_retries: usize,
}

impl BackingOff {
    // wrap Moré–Thuente; at most `max_retries` shortened restarts per search.
    pub(super) fn new(inner: MoreThuente<f64>, max_retries: usize) -> Self {
        Self { inner, max_retries }
    }
}

// the step t with failed = param + t d (least squares over the entries).
fn failed_step(failed: &[f64], param: &[f64], direction: &[f64]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for ((x, p), d) in failed.iter().zip(param).zip(direction) {
        num += (x - p) * d;
        den += d * d;
    }
    num / den
}

impl<F, E> LineSearch<Adapter<F>, Vec<f64>, f64> for BackingOff
where
    F: FnMut(&[f64]) -> Result<(f64, Vec<f64>), E>,
{
    type Error = Abort<E>;

    // Moré–Thuente keeps no state between searches.
    fn reset(&mut self) {
        LineSearch::<Adapter<F>, Vec<f64>, f64>::reset(&mut self.inner);
    }

    // the unbounded search (not used by L-BFGS-B): plain Moré–Thuente.
    fn next(
        &mut self,
        problem: &mut Problem<Adapter<F>>,
        param: &Vec<f64>,
        cost: f64,
        gradient: &Vec<f64>,
        direction: &Vec<f64>,
    ) -> Result<f64, Self::Error> {
        self.inner.next(problem, param, cost, gradient, direction)
    }

    // the bounded search, restarted on [0, SHRINK · failed step] after each failed trial.
    fn next_with_bounds(
        &mut self,
        problem: &mut Problem<Adapter<F>>,
        param: &Vec<f64>,
        cost: f64,
        gradient: &Vec<f64>,
        direction: &Vec<f64>,
        bounds: LineSearchBounds<f64>,
    ) -> Result<LineSearchResult<Vec<f64>, f64>, Self::Error> {
        let mut bounds = bounds;
        for _ in 0..=self.max_retries {
            match self
                .inner
                .next_with_bounds(problem, param, cost, gradient, direction, bounds)
            {
                Err(Abort::NonFinite) => {
                    let step = problem
                        .inner()
                        .last_point()
                        .map_or(f64::NAN, |x| failed_step(&x, param, direction));
                    let max = SHRINK * step.min(bounds.max());
                    if !(max.is_finite() && max > 0.0) {
                        break;
                    }
                    bounds = LineSearchBounds::new(bounds.initial().min(max), max);
                }
                other => return other,
            }
        }
        Ok(LineSearchResult::new(LineSearchOutcome::Failed))
    }
}

#[cfg(test)]
mod tests {
    use super::failed_step;

    #[test]
    fn failed_step_inverts_the_trial_point() {
        let param = [1.0, -2.0, 0.5];
        let d = [0.3, -1.0, 2.0];
        let t = 0.37;
        let x: Vec<f64> = param.iter().zip(&d).map(|(p, d)| p + t * d).collect();
        assert!((failed_step(&x, &param, &d) - t).abs() < 1e-15);
    }
}
