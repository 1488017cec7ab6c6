//! The scalar abstraction: every kinematic, dynamic and contact routine is generic over it,
//! so the same code runs on `f64` and on forward-mode dual numbers (exact derivatives).

use nalgebra::RealField;
use num_dual::DualSVec64;

/// A real scalar: `f64` or a `num_dual` vector dual number with `f64` parts.
pub trait Real: RealField + Copy + From<f64> {
    /// The real (value) part.
    fn re(&self) -> f64;
    /// A constant (zero derivative) from an `f64`.
    #[inline]
    fn cst(x: f64) -> Self {
        Self::from(x)
    }
}

impl Real for f64 {
    #[inline]
    fn re(&self) -> f64 {
        *self
    }
}

impl<const N: usize> Real for DualSVec64<N> {
    #[inline]
    fn re(&self) -> f64 {
        self.re
    }
}

/// The dual number type with `N` derivative directions.
pub type Dual<const N: usize> = DualSVec64<N>;

/// A dual number with value `re` whose derivative is the unit vector of direction `index`.
#[inline]
pub fn seeded<const N: usize>(re: f64, index: usize) -> Dual<N> {
    Dual::<N>::from_re(re).derivative(index)
}

/// A dual number with value `re` and derivative vector `eps`.
#[inline]
pub fn with_tangent<const N: usize>(re: f64, eps: &[f64; N]) -> Dual<N> {
    Dual::<N>::new(
        re,
        num_dual::Derivative::some(nalgebra::SVector::<f64, N>::from_column_slice(eps)),
    )
}

/// The derivative vector of a dual number (zeros when it carries none).
#[inline]
pub fn tangent<const N: usize>(x: &Dual<N>) -> [f64; N] {
    let mut out = [0.0; N];
    if let Some(e) = &x.eps.0 {
        out.copy_from_slice(e.as_slice());
    }
    out
}
