//! The KKT test of each iterate: IPOPT-scaled residuals (`kkt.rs`), with
//! the multipliers polished on the active set near a solution
//! (`polish.rs`), and the tests that end the solve.

use super::super::iterate::{Bounds, Iterate, Multipliers};
use super::super::kkt::Kkt;
use super::super::polish::{polish_multipliers, ActiveSet, Gradients};
use super::super::scaled::Scaled;
use super::super::settings::SqpSettings;
use super::super::solution::Status;
use std::time::Instant;

/// The residuals at the iterate; near a solution (feasible, KKT error
/// within 100 × `acceptable_tol`) the polished multipliers replace the
/// iterate's when they lower the KKT error.
pub(crate) fn residuals(
    p: &mut Scaled,
    b: &Bounds,
    it: &mut Iterate,
    gradl: &mut Vec<f64>,
    s: &SqpSettings,
) -> Kkt {
    it.grad_lagrangian(b, &it.lam, gradl);
    let r = it.residuals(p, b, gradl, multipliers(it));
    if !(s.polish_multipliers
        && r.error > s.tol
        && r.error <= 100.0 * s.acceptable_tol
        && r.inf_pr_unscaled <= s.constr_viol_tol)
    {
        return r;
    }
    let Some((l2, zl2, zu2)) = polished(b, it, s.active_tol) else {
        return r;
    };
    let mut gl2 = vec![0.0; p.n];
    it.grad_lagrangian(b, &l2, &mut gl2);
    let mult = Multipliers {
        lambda: &l2,
        z_lower: &zl2,
        z_upper: &zu2,
    };
    let r2 = it.residuals(p, b, &gl2, mult);
    if r2.error < r.error {
        it.lam = l2;
        it.zl = zl2;
        it.zu = zu2;
        *gradl = gl2;
        p.info.polished += 1;
        r2
    } else {
        r
    }
}

fn multipliers(it: &Iterate) -> Multipliers<'_> {
    Multipliers {
        lambda: &it.lam,
        z_lower: &it.zl,
        z_upper: &it.zu,
    }
}

/// The active set of the iterate and its polished multipliers.
fn polished(b: &Bounds, it: &Iterate, tol: f64) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    // At a side with a positive multiplier z the interior-point QP leaves a
    // gap of about μ/z, which for weakly active bounds (z ≈ 1e-5) is far
    // above a tight test: sides within 1e-6 (relative) count as active.
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * (1.0 + b.abs());
    let (c, lam) = (&it.c, &it.lam);
    let row_side: Vec<i8> = (0..c.len())
        .map(|j| {
            if b.gl[j] == b.gu[j] {
                2
            } else if lam[j] > tol && near(c[j], b.gu[j]) {
                1
            } else if lam[j] < -tol && near(c[j], b.gl[j]) {
                -1
            } else {
                0
            }
        })
        .collect();
    let (x, zl, zu) = (&it.x, &it.zl, &it.zu);
    let bound_side: Vec<i8> = (0..x.len())
        .map(|i| {
            if b.xl[i] == b.xu[i] {
                2
            } else if zl[i] > tol && near(x[i], b.xl[i]) {
                -1
            } else if zu[i] > tol && near(x[i], b.xu[i]) {
                1
            } else {
                0
            }
        })
        .collect();
    let set = ActiveSet {
        row_side: &row_side,
        bound_side: &bound_side,
    };
    let d = Gradients {
        n: x.len(),
        jac_rows: &b.jr,
        jac_cols: &b.jc,
        jac: &it.jac,
        g: &it.g,
    };
    polish_multipliers(&d, &set)
}

/// The status that ends the solve at these residuals, if any: converged,
/// acceptable for `acceptable_iter` iterations in a row, diverging, or out
/// of iterations or time.
pub(crate) fn termination(
    r: &Kkt,
    x: &[f64],
    iter: usize,
    acceptable_count: &mut usize,
    s: &SqpSettings,
    t0: Instant,
) -> Option<Status> {
    let converged = r.error <= s.tol
        && r.inf_pr_unscaled <= s.constr_viol_tol
        && r.inf_du_unscaled <= s.dual_tol
        && r.compl_unscaled <= s.compl_tol;
    if converged {
        return Some(Status::Solved);
    }
    let acceptable = r.error <= s.acceptable_tol
        && r.inf_pr_unscaled <= s.constr_viol_tol.max(1e-2 * s.acceptable_tol.sqrt());
    *acceptable_count = if acceptable { *acceptable_count + 1 } else { 0 };
    if *acceptable_count >= s.acceptable_iter {
        return Some(Status::SolvedToAcceptableLevel);
    }
    if super::super::vecops::norm_inf(x) > s.diverging_iterates_tol {
        return Some(Status::DivergingIterates);
    }
    if iter >= s.max_iter {
        return Some(Status::MaxIterations);
    }
    if t0.elapsed().as_secs_f64() >= s.max_time {
        return Some(Status::MaxTime);
    }
    None
}
