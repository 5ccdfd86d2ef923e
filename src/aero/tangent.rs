//! The small number interface of the lattice kernels ([`KernelNum`]: the four arithmetic
//! operations, square root, reciprocal, the real part) and a first-order tangent number
//! with plain-array derivative parts ([`Tan`]), for the forward-over-reverse sweep of
//! [`super::hessian`].
//!
//! Why: num-dual's `DualSVec64<K>` keeps its derivative parts optional (`Option` of a
//! vector), so every operation branches on their presence; in the second-order sweep every
//! number carries all `K` parts, and a fixed array is cheaper. The arithmetic is the usual
//! forward mode (Griewank & Walther, "Evaluating Derivatives", 2nd ed., §3.1): for
//! `u = (u₀, u')`, `v = (v₀, v')`: `uv = (u₀v₀, u₀v' + v₀u')`, `1/u = (1/u₀, −u'/u₀²)`,
//! `√u = (√u₀, u'/(2√u₀))`. Every num-dual type with `f64` parts is a [`KernelNum`] too.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use num_dual::DualNum;

/// What the Biot–Savart kernels and their hand-written gradients need of a number.
pub trait KernelNum:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Mul<f64, Output = Self>
    + Neg<Output = Self>
    + From<f64>
{
    /// The real part.
    fn k_re(&self) -> f64;
    fn k_sqrt(self) -> Self;
    fn k_recip(self) -> Self;
    fn k_zero() -> Self {
        Self::from(0.0)
    }
}

impl<D: DualNum<Primitive = f64> + Copy> KernelNum for D {
    #[inline(always)]
    fn k_re(&self) -> f64 {
        self.re()
    }
    #[inline(always)]
    fn k_sqrt(self) -> Self {
        self.sqrt()
    }
    #[inline(always)]
    fn k_recip(self) -> Self {
        self.recip()
    }
}

/// A first-order tangent number: the value and its derivatives in `K` directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tan<const K: usize> {
    pub re: f64,
    pub d: [f64; K],
}

impl<const K: usize> Tan<K> {
    /// The value `re` with derivatives `d`.
    pub fn new(re: f64, d: [f64; K]) -> Self {
        Self { re, d }
    }
}

impl<const K: usize> From<f64> for Tan<K> {
    #[inline(always)]
    fn from(re: f64) -> Self {
        Self { re, d: [0.0; K] }
    }
}

impl<const K: usize> Add for Tan<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            re: self.re + o.re,
            d: std::array::from_fn(|k| self.d[k] + o.d[k]),
        }
    }
}

impl<const K: usize> AddAssign for Tan<K> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.re += o.re;
        for (a, b) in self.d.iter_mut().zip(&o.d) {
            *a += b;
        }
    }
}

impl<const K: usize> Sub for Tan<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self {
            re: self.re - o.re,
            d: std::array::from_fn(|k| self.d[k] - o.d[k]),
        }
    }
}

impl<const K: usize> Neg for Tan<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self {
            re: -self.re,
            d: std::array::from_fn(|k| -self.d[k]),
        }
    }
}

impl<const K: usize> Mul for Tan<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self {
            re: self.re * o.re,
            d: std::array::from_fn(|k| self.re * o.d[k] + o.re * self.d[k]),
        }
    }
}

impl<const K: usize> Mul<f64> for Tan<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Self {
            re: self.re * o,
            d: std::array::from_fn(|k| self.d[k] * o),
        }
    }
}

impl<const K: usize> Div for Tan<K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self * o.k_recip()
    }
}

impl<const K: usize> KernelNum for Tan<K> {
    #[inline(always)]
    fn k_re(&self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn k_sqrt(self) -> Self {
        let s = self.re.sqrt();
        let f = 0.5 / s;
        Self {
            re: s,
            d: std::array::from_fn(|k| self.d[k] * f),
        }
    }
    #[inline(always)]
    fn k_recip(self) -> Self {
        let r = 1.0 / self.re;
        let f = -r * r;
        Self {
            re: r,
            d: std::array::from_fn(|k| self.d[k] * f),
        }
    }
}
