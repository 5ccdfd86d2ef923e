//! The scalar operations of the tape, generic over the number type (`f64` for values and
//! constant folding, num-dual types for derivatives). [`unary`] and [`binary`] are
//! [`crate::ir::ops`]'s own (one table for `semantic`'s constants and the tape's values);
//! this file adds the forms the tape compiles to (a constant operand, `powi`, `powf`,
//! `select`), with every branch decided on the real part as `ir::ops` decides it. The
//! tape's evaluation loops and the graph's constant folder both call these functions.
//!
//! Derivatives: comparisons and logic have a zero derivative; `min`, `max`, `abs` and
//! `select` carry the derivative of the branch they choose.

use crate::ir::ops as scalar;
use crate::ir::BinOp;

pub use crate::ir::ops::{binary, commutative, is_logical_bin, unary, Scalar as AdScalar};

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
