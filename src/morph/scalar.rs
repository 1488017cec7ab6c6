//! The scalar type of the differentiable design map.

use num_dual::DualNum;

/// A real scalar for the design map P → S: `f64`, or a forward-mode dual number over `f64`
/// such as [`num_dual::DualSVec64<9>`] (whose derivative part then carries dS/dP).
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// Lifts an `f64` constant into `T`.
#[inline]
pub(crate) fn c<T: Scalar>(x: f64) -> T {
    T::from(x)
}
