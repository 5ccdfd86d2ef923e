//! The scalar operations of the tape, generic over the number type (`f64` for values and
//! constant folding, num-dual types for derivatives). The meaning of each operation is
//! [`crate::ir::ops`]'s: every branch (`abs`, `min`, `max`, comparisons, logic, `select`)
//! is decided there on the real part, so on `f64` these functions give exactly
//! `ir::ops`'s values, and a constant folded by `semantic` and a node evaluated by the
//! tape cannot disagree. The tape's evaluation loops and the graph's constant folder both
//! call these functions.
//!
//! Derivatives: comparisons and logic have a zero derivative; `min`, `max`, `abs` and
//! `select` carry the derivative of the branch they choose.

use crate::ir::ops as scalar;
use crate::ir::{BinOp, UnOp};
use num_dual::DualNum;

pub use crate::ir::ops::{commutative, is_logical_bin};

#[inline(always)]
fn truth<D: AdScalar>(b: bool) -> D {
    D::from(scalar::truth(b))
}

/// `op(a)`.
#[inline(always)]
pub fn unary<D: AdScalar>(op: UnOp, a: D) -> D {
    match op {
        UnOp::Neg => -a,
        UnOp::Sqrt => a.sqrt(),
        UnOp::Exp => a.exp(),
        UnOp::Log => a.ln(),
        UnOp::Sin => a.sin(),
        UnOp::Cos => a.cos(),
        UnOp::Tan => a.tan(),
        UnOp::Asin => a.asin(),
        UnOp::Acos => a.acos(),
        UnOp::Atan => a.atan(),
        UnOp::Sinh => a.sinh(),
        UnOp::Cosh => a.cosh(),
        UnOp::Tanh => a.tanh(),
        UnOp::Abs => {
            if scalar::abs_positive(a.re()) {
                a
            } else {
                -a
            }
        }
        UnOp::Not => truth(scalar::not(a.re())),
    }
}

/// `a op b`.
///
/// `Pow` with a non-constant exponent is `exp(b ln a)` (num-dual's `powd`):
/// exact for `a > 0`; for `a <= 0` the value is `f64::powf`'s only in the
/// `f64` path and the derivatives are NaN (the graph turns constant
/// exponents into `powi`/`powf`, which handle `a <= 0`).
#[inline(always)]
pub fn binary<D: AdScalar>(op: BinOp, a: D, b: D) -> D {
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Pow => a.powd(b),
        BinOp::Atan2 => a.atan2(b),
        BinOp::Min => {
            if scalar::min_first(a.re(), b.re()) {
                a
            } else {
                b
            }
        }
        BinOp::Max => {
            if scalar::max_first(a.re(), b.re()) {
                a
            } else {
                b
            }
        }
        _ => truth(scalar::logical(op, a.re(), b.re()).unwrap_or(false)),
    }
}

/// `a op c` with a constant right operand, as the tape evaluates it (the
/// arithmetic operators use num-dual's dual-by-scalar operations, which round
/// like `f64` arithmetic on each part).
#[inline(always)]
pub fn bin_sc<D: AdScalar>(op: BinOp, a: D, c: f64) -> D {
    match op {
        BinOp::Add => a + c,
        BinOp::Sub => a - c,
        BinOp::Mul => a * c,
        BinOp::Div => a / c,
        _ => binary(op, a, D::from(c)),
    }
}

/// `c op b` with a constant left operand, as the tape evaluates it.
#[inline(always)]
pub fn bin_cs<D: AdScalar>(op: BinOp, c: f64, b: D) -> D {
    match op {
        BinOp::Add => b + c,
        BinOp::Sub => -b + c,
        BinOp::Mul => b * c,
        _ => binary(op, D::from(c), b),
    }
}

/// `a^n` for an integer `n` (exact derivatives for every real `a`, also `a <= 0`).
#[inline(always)]
pub fn powi<D: AdScalar>(a: D, n: i32) -> D {
    a.powi(n)
}

/// `a^p` for a constant real `p` (num-dual's `powf`).
#[inline(always)]
pub fn powf<D: AdScalar>(a: D, p: f64) -> D {
    a.powf(p)
}

/// `if c then a else b`, by the real part of `c`.
#[inline(always)]
pub fn select<D: AdScalar>(c: D, a: D, b: D) -> D {
    if scalar::selects_first(c.re()) {
        a
    } else {
        b
    }
}

/// The number types the tape evaluates: any num-dual number over `f64`
/// (`f64` itself, `Dual64`, `DualSVec64<K>`, `Dual2_64`, `HyperDualSVec64<M, N>`, ...).
pub trait AdScalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> AdScalar for T {}
