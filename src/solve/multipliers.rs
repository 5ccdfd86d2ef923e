//! Least-squares estimate of the initial constraint multipliers (IPOPT's
//! `bound_mult_init`/`constr_mult_init_max` rule, Wächter & Biegler 2006,
//! §3.6): `λ₀` solves
//!
//! ```text
//! [ I   J_Eᵀ ] [ w  ]   [ −∇f ]
//! [ J_E  0   ] [ λ₀ ] = [  0  ]
//! ```
//!
//! i.e. `λ₀ = argmin ‖∇f + J_Eᵀλ‖₂` over the equality constraints `E`
//! (inequality multipliers start at 0, bounds are ignored). It is discarded
//! when `‖λ₀‖∞` exceeds a cap (IPOPT: `constr_mult_init_max = 1e3`; the
//! default here is 1e4 because on B2, min time to climb, the estimate is
//! 2.9e3 on our scaling and using it is what lets the SQP converge).
//!
//! Why it matters for SQP: with `λ = 0` the first QP sees only the
//! objective's Hessian, zero for a minimum-time problem, so the first step is
//! that of an LP (to a vertex of the linearised feasible set, e.g. a far too
//! short final time) and the next linearisation is often inconsistent. With
//! `λ₀` the constraint curvature is in the model from the start.
//!
//! The system is the KKT system of the equality-constrained QP
//! `min ½‖w‖² + ∇fᵀw s.t. J_E w = 0`, solved with the same QP machinery.

use super::iterate::{Bounds, Iterate};
use super::qp::{Qp, QpData, QpStatus};

/// `λ₀` (scaled problem) at the iterate `it`, or `None` if the QP fails or
/// `‖λ₀‖∞ > cap`.
pub(crate) fn least_squares_multipliers(b: &Bounds, it: &Iterate, cap: f64) -> Option<Vec<f64>> {
    let (n, gl, gu) = (b.xl.len(), &b.gl, &b.gu);
    let (jac_rows, jac_cols, jac, g, x) = (&b.jr[..], &b.jc[..], &it.jac[..], &it.g[..], &it.x[..]);
    let m = gl.len();
    let inf = vec![f64::INFINITY; n];
    let ninf = vec![f64::NEG_INFINITY; n];
    // Equalities keep their (fixed) bounds; inequalities get no row.
    let mut lo = vec![f64::NEG_INFINITY; m];
    let mut hi = vec![f64::INFINITY; m];
    for j in 0..m {
        if gl[j] == gu[j] && gl[j].is_finite() {
            lo[j] = gl[j];
            hi[j] = gu[j];
        }
    }
    if !lo.iter().any(|v| v.is_finite()) {
        return None;
    }
    let data = QpData {
        n,
        m,
        jac_rows,
        jac_cols,
        xl: &ninf,
        xu: &inf,
        gl: &lo,
        gu: &hi,
    };
    let mut qp = Qp::new(&data.pattern(&[], &[], &[]), false, 50, 1e-8, false, true);
    qp.set_hessian(&[], 1.0);
    qp.set_gradient(g, 0.0);
    qp.set_jacobian(jac);
    // b = gl − c = 0 on the equality rows: J_E w = 0.
    qp.set_constant(&lo, x);
    let st = qp.solve();
    let big = qp.lambda.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if st != QpStatus::Solved {
        return None;
    }
    (big.is_finite() && big <= cap).then(|| qp.lambda.clone())
}

#[cfg(test)]
mod tests {
    use super::least_squares_multipliers;
    use crate::solve::iterate::{Bounds, Iterate};

    fn problem(x: [f64; 2]) -> (Bounds, Iterate) {
        let b = Bounds {
            xl: vec![f64::NEG_INFINITY; 2],
            xu: vec![f64::INFINITY; 2],
            gl: vec![0.0, 0.0],
            gu: vec![0.0, f64::INFINITY],
            jr: vec![0, 0, 1],
            jc: vec![0, 1, 0],
        };
        let it = Iterate {
            x: x.to_vec(),
            f: 0.0,
            g: vec![1.0, 2.0],
            c: vec![0.0; 2],
            jac: vec![1.0, 1.0, 1.0],
            lam: vec![0.0; 2],
            zl: vec![0.0; 2],
            zu: vec![0.0; 2],
        };
        (b, it)
    }

    /// One equality `x0 + x1 = 0` (J = [1, 1]) and ∇f = (1, 2): the
    /// least-squares λ minimises (1+λ)² + (2+λ)², so λ = −1.5 (analytic);
    /// the inequality row (bounds [0, ∞)) gets λ = 0. Tolerance 1e-6
    /// (QP tolerance 1e-8).
    #[test]
    fn matches_the_analytic_least_squares_multiplier() {
        let (b, it) = problem([0.3, 0.1]);
        let lam = least_squares_multipliers(&b, &it, 1e3).expect("estimate");
        assert!((lam[0] + 1.5).abs() <= 1e-6, "λ = {lam:?}");
        assert_eq!(lam[1], 0.0);
        // Above the cap the estimate is discarded.
        let (b, it) = problem([0.0; 2]);
        assert!(least_squares_multipliers(&b, &it, 1.0).is_none());
    }
}
