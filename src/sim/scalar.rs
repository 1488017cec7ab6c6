//! The scalar abstraction: every kinematic, dynamic and contact routine is generic over it,
//! so the same code runs on `f64` and on forward-mode dual numbers (exact derivatives).

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

pub use super::dual::Dual;

/// A scalar that combines with values of the scalar `D`: a state scalar (`f64`, or a dual
/// number over state directions) with a design scalar (`f64` when the design is constant, or the
/// same dual type). Products with a constant `f64` design cost `N` multiplications on a
/// `Dual<N>` instead of `2N + 1` (see `sim::mixed`).
pub trait Mixed<D>: Copy {
    /// `d` as a value of this scalar.
    fn lift(d: D) -> Self;
    /// Computes `self * d`.
    fn mul_d(self, d: D) -> Self;
}

impl Mixed<f64> for f64 {
    #[inline(always)]
    fn lift(d: f64) -> Self {
        d
    }
    #[inline(always)]
    fn mul_d(self, d: f64) -> Self {
        self * d
    }
}

impl<const N: usize> Mixed<Dual<N>> for Dual<N> {
    #[inline(always)]
    fn lift(d: Dual<N>) -> Self {
        d
    }
    #[inline(always)]
    fn mul_d(self, d: Dual<N>) -> Self {
        self * d
    }
}

impl<const N: usize> Mixed<f64> for Dual<N> {
    #[inline(always)]
    fn lift(d: f64) -> Self {
        Dual::constant(d)
    }
    #[inline(always)]
    fn mul_d(mut self, d: f64) -> Self {
        self.re *= d;
        for e in self.eps.iter_mut() {
            *e *= d;
        }
        self
    }
}

/// A real scalar: `f64` or a [`Dual`] number with `f64` parts.
pub trait Real:
    Copy
    + Mixed<Self>
    + Mixed<f64>
    + std::fmt::Debug
    + PartialEq
    + 'static
    + From<f64>
    + num_traits::Zero
    + num_traits::One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The real (value) part.
    fn re(&self) -> f64;
    /// A constant (zero derivative) from an `f64`.
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Self::from(x)
    }
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine and cosine.
    fn sin_cos(self) -> (Self, Self);
    /// Hyperbolic tangent.
    fn tanh(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn re(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        f64::tanh(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
}

impl<const N: usize> Real for Dual<N> {
    #[inline(always)]
    fn re(&self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        self.chain(s, 0.5 / s)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        let t = self.re.tanh();
        self.chain(t, 1.0 - t * t)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        self.chain(self.re.ln(), 1.0 / self.re)
    }
}

/// A dual number with value `re` whose derivative is the unit vector of direction `index`.
#[inline]
pub(super) fn seeded<const N: usize>(re: f64, index: usize) -> Dual<N> {
    let mut eps = [0.0; N];
    eps[index] = 1.0;
    Dual::new(re, eps)
}

/// A dual number with value `re` and derivative vector `eps`.
#[inline]
pub(super) fn with_tangent<const N: usize>(re: f64, eps: &[f64; N]) -> Dual<N> {
    Dual::new(re, *eps)
}

/// The derivative vector of a dual number.
#[inline]
pub(super) fn tangent<const N: usize>(x: &Dual<N>) -> [f64; N] {
    x.eps
}

/// Converts a `num_dual` vector dual (as produced by the morphology Jacobian) to a [`Dual`].
pub fn from_num_dual<const N: usize>(x: &num_dual::DualSVec64<N>) -> Dual<N> {
    let mut eps = [0.0; N];
    if let Some(e) = &x.eps.0 {
        eps.copy_from_slice(e.as_slice());
    }
    Dual::new(x.re, eps)
}
