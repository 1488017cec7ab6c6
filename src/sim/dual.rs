//! A lean forward-mode dual number with `N` derivative directions stored inline.
//!
//! `num_dual`'s vector duals keep the derivative in an `Option<SVector>`; in the simulator's
//! kernels that costs more than the arithmetic (measured: about 80% of a rollout in moves and
//! branches). This type is a plain `Copy` struct whose operations the compiler inlines and
//! vectorises; it implements exactly what the kernels use.

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// `re + Σ_k eps[k] ε_k`, with `ε_j ε_k = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// Value.
    pub re: f64,
    /// Derivatives along the `N` directions.
    pub eps: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A dual with value `re` and derivatives `eps`.
    #[inline(always)]
    pub fn new(re: f64, eps: [f64; N]) -> Self {
        Self { re, eps }
    }

    /// A constant.
    #[inline(always)]
    pub fn constant(re: f64) -> Self {
        Self { re, eps: [0.0; N] }
    }

    /// Applies a scalar function with value `f` and derivative `df` at `self.re` (chain rule).
    #[inline(always)]
    pub fn chain(self, f: f64, df: f64) -> Self {
        let mut eps = self.eps;
        for e in eps.iter_mut() {
            *e *= df;
        }
        Self { re: f, eps }
    }
}

impl<const N: usize> From<f64> for Dual<N> {
    #[inline(always)]
    fn from(x: f64) -> Self {
        Self::constant(x)
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: Self) -> Self {
        self.re += o.re;
        for k in 0..N {
            self.eps[k] += o.eps[k];
        }
        self
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: Self) -> Self {
        self.re -= o.re;
        for k in 0..N {
            self.eps[k] -= o.eps[k];
        }
        self
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut eps = [0.0; N];
        for k in 0..N {
            eps[k] = self.eps[k] * o.re + self.re * o.eps[k];
        }
        Self {
            re: self.re * o.re,
            eps,
        }
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let re = self.re * inv;
        let mut eps = [0.0; N];
        for k in 0..N {
            eps[k] = (self.eps[k] - re * o.eps[k]) * inv;
        }
        Self { re, eps }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(mut self) -> Self {
        self.re = -self.re;
        for e in self.eps.iter_mut() {
            *e = -*e;
        }
        self
    }
}

macro_rules! assign_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Dual<N> {
            #[inline(always)]
            fn $f(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}
assign_op!(AddAssign, add_assign, +);
assign_op!(SubAssign, sub_assign, -);
assign_op!(MulAssign, mul_assign, *);
assign_op!(DivAssign, div_assign, /);

impl<const N: usize> num_traits::Zero for Dual<N> {
    #[inline(always)]
    fn zero() -> Self {
        Self::constant(0.0)
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.re == 0.0 && self.eps.iter().all(|e| *e == 0.0)
    }
}

impl<const N: usize> num_traits::One for Dual<N> {
    #[inline(always)]
    fn one() -> Self {
        Self::constant(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_follows_the_chain_rule() {
        let x = Dual::<2>::new(1.5, [1.0, 0.0]);
        let y = Dual::<2>::new(-0.7, [0.0, 1.0]);
        let z = (x * y + x / y - y) * x;
        // z = x²y + x²/y - xy.
        let (xv, yv) = (1.5f64, -0.7f64);
        let dzdx = 2.0 * xv * yv + 2.0 * xv / yv - yv;
        let dzdy = xv * xv - xv * xv / (yv * yv) - xv;
        assert!((z.re - (xv * xv * yv + xv * xv / yv - xv * yv)).abs() < 1e-14);
        assert!((z.eps[0] - dzdx).abs() < 1e-13 && (z.eps[1] - dzdy).abs() < 1e-13);
        let w = -(x - y);
        assert_eq!(w.eps, [-1.0, 1.0]);
    }
}
