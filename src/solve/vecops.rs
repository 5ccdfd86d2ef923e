//! Small sparse and vector helpers of the SQP iteration: products with the
//! Jacobian in triplet form, ℓ1 violations, quadratic forms, and the
//! active-set prediction used by the convexification.

use super::solution::violation;

pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

pub(crate) fn l1_violation(c: &[f64], gl: &[f64], gu: &[f64]) -> f64 {
    c.iter()
        .zip(gl)
        .zip(gu)
        .map(|((&c, &l), &u)| violation(c, l, u))
        .sum()
}

/// `out = J d`.
pub(crate) fn jac_times(rows: &[usize], cols: &[usize], vals: &[f64], d: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for k in 0..vals.len() {
        out[rows[k]] += vals[k] * d[cols[k]];
    }
}

/// `out = g + Jᵀλ`.
pub(crate) fn grad_lagrangian(
    rows: &[usize],
    cols: &[usize],
    vals: &[f64],
    g: &[f64],
    lam: &[f64],
    out: &mut [f64],
) {
    out.copy_from_slice(g);
    for k in 0..vals.len() {
        out[cols[k]] += vals[k] * lam[rows[k]];
    }
}

pub(crate) fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `dᵀ H d` for `H` given by its lower (or upper) triangle triplets.
pub(crate) fn sym_quad(rows: &[usize], cols: &[usize], vals: &[f64], d: &[f64]) -> f64 {
    let mut s = 0.0;
    for k in 0..vals.len() {
        let v = vals[k] * d[rows[k]] * d[cols[k]];
        s += if rows[k] == cols[k] { v } else { 2.0 * v };
    }
    s
}
