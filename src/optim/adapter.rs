//! The user's objective as a `basin` problem: box bounds, an evaluation budget, a cache of the
//! latest evaluation, and the reasons an evaluation aborts the solver ([`Abort`]), which the
//! driver ([`super::lbfgsb`]) maps back to results and errors.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use basin::{BoxBounds, ConstraintDescription, ConstraintSet, Constraints, CostFunction, Gradient};

/// Why an evaluation was refused or failed inside the solver; mapped back by the driver.
pub(super) enum Abort<E> {
    /// The objective returned an error.
    Objective { evaluation: usize, source: E },
    /// The objective returned a gradient of the wrong length.
    GradientLength { evaluation: usize, found: usize },
    /// The objective returned a non-finite value or gradient.
    NonFinite,
    /// The evaluation budget is spent.
    Budget,
}

/// One evaluation of the objective: point, value, gradient.
#[derive(Clone)]
pub(super) struct Evaluation {
    /// The point.
    pub x: Vec<f64>,
    /// The value.
    pub f: f64,
    /// The gradient.
    pub grad: Vec<f64>,
}

/// The user's objective seen as a `basin` problem with box bounds, counting and caching calls.
pub(super) struct Adapter<F> {
    /// The user's objective.
    pub objective: RefCell<F>,
    /// Lower bounds.
    pub lower: Vec<f64>,
    /// Upper bounds.
    pub upper: Vec<f64>,
    /// Evaluation budget.
    pub max_evals: usize,
    /// Evaluations so far (shared with the driver).
    pub evaluations: Rc<Cell<usize>>,
    /// Failed (non-finite) evaluations so far (shared with the driver).
    pub failed: Rc<Cell<usize>>,
    /// The latest evaluation (shared with the driver).
    pub last: Rc<RefCell<Option<Evaluation>>>,
}

impl<F> Adapter<F> {
    /// The point of the latest evaluation (the failed trial when a search backs off).
    pub(super) fn last_point(&self) -> Option<Vec<f64>> {
        self.last.borrow().as_ref().map(|e| e.x.clone())
    }
}

impl<F, E> Adapter<F>
where
    F: FnMut(&[f64]) -> Result<(f64, Vec<f64>), E>,
{
    // Value and gradient at x, reusing the previous evaluation when x is unchanged.
    fn evaluate(&self, x: &[f64]) -> Result<(f64, Vec<f64>), Abort<E>> {
        if let Some(last) = self.last.borrow().as_ref()
            && last.x == x
            && last.f.is_finite()
        {
            return Ok((last.f, last.grad.clone()));
        }
        let evaluation = self.evaluations.get();
        if evaluation >= self.max_evals {
            return Err(Abort::Budget);
        }
        let evaluation = evaluation + 1;
        self.evaluations.set(evaluation);
        let (f, grad) = (self.objective.borrow_mut())(x)
            .map_err(|source| Abort::Objective { evaluation, source })?;
        if grad.len() != x.len() {
            return Err(Abort::GradientLength {
                evaluation,
                found: grad.len(),
            });
        }
        let finite = f.is_finite() && grad.iter().all(|g| g.is_finite());
        *self.last.borrow_mut() = Some(Evaluation {
            x: x.to_vec(),
            f,
            grad: grad.clone(),
        });
        if finite {
            Ok((f, grad))
        } else {
            self.failed.set(self.failed.get() + 1);
            Err(Abort::NonFinite)
        }
    }
}

impl<F> Constraints for Adapter<F> {
    type Set = ConstraintSet<BoxBounds<Vec<f64>>>;

    // The box [lower, upper] in basin's constraint description.
    fn constraints(&self) -> <Self::Set as ConstraintDescription>::Borrowed<'_> {
        ConstraintSet::new().with_bounds(BoxBounds::new(Some(&self.lower), Some(&self.upper)))
    }
}

impl<F, E> CostFunction for Adapter<F>
where
    F: FnMut(&[f64]) -> Result<(f64, Vec<f64>), E>,
{
    type Param = Vec<f64>;
    type Output = f64;
    type Error = Abort<E>;

    // Objective value at x.
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Self::Error> {
        self.evaluate(x).map(|(f, _)| f)
    }
}

impl<F, E> Gradient for Adapter<F>
where
    F: FnMut(&[f64]) -> Result<(f64, Vec<f64>), E>,
{
    type Gradient = Vec<f64>;

    // Objective gradient at x.
    fn gradient(&self, x: &Vec<f64>) -> Result<Vec<f64>, Self::Error> {
        self.evaluate(x).map(|(_, g)| g)
    }

    // Objective value and gradient at x from one call of the objective.
    fn cost_and_gradient(&self, x: &Vec<f64>) -> Result<(f64, Vec<f64>), Self::Error> {
        self.evaluate(x)
    }
}
