//! Steps 3–4 of the method: the merit penalty and directional derivative
//! of the step, then the line search (the filter for plain QP steps, else
//! the nonmonotone ℓ1 merit function, also the filter's fallback below its
//! `α_min`), with a second-order correction where the full step shows the
//! Maratos effect.

use super::super::filter::Verdict;
use super::super::iterate::{Bounds, Iterate};
use super::super::qp::QpStatus;
use super::super::scaled::Scaled;
use super::super::settings::{LineSearch, SqpSettings};
use super::super::vecops::{dot, jac_times, l1_violation, sym_quad};
use super::memory::Memory;
use super::subproblem::{solve_qp, Step};
use std::time::Instant;

/// An accepted trial point (its `x` and `c` are in `mem.work`).
pub(crate) struct Trial {
    pub f: f64,
    pub alpha: f64,
    pub trials: usize,
    pub soc: bool,
}

/// The merit function along the step.
struct Merit {
    /// Penalty of this iteration (the elastic penalty for elastic steps).
    mu: f64,
    /// `gᵀd`.
    gd: f64,
    /// Directional derivative `D = gᵀd − μ(‖viol(c)‖₁ − ‖viol(c + Jd)‖₁)`.
    ddir: f64,
    /// Merit value at the iterate and the nonmonotone reference.
    phi0: f64,
    phi_ref: f64,
    /// The largest violation the nonmonotone reference may accept.
    viol_cap: f64,
}

impl Merit {
    /// Sufficient decrease of `phi` (a trial at violation `viol`) for a step
    /// of length `alpha`: against the current merit, or against the
    /// nonmonotone reference for small violations.
    fn accepts(&self, phi: f64, viol: f64, alpha: f64, armijo: f64) -> bool {
        phi <= self.phi0 + armijo * alpha * self.ddir
            || (viol <= self.viol_cap && phi <= self.phi_ref + armijo * alpha * self.ddir)
    }
}

/// Penalty update (N&W eq. 18.36), `μ ≥ (gᵀd + ½dᵀHd) / ((1−ρ)‖c‖₁)`,
/// which makes `d` a descent direction of `φ(x; μ) = f + μ‖viol(c)‖₁`; the
/// linearised constraints `c + Jd` are left in `mem.work.clin`.
fn merit(b: &Bounds, it: &Iterate, mem: &mut Memory, s: &SqpSettings, st: &Step) -> Merit {
    let w = &mut mem.work;
    jac_times(&b.jr, &b.jc, &it.jac, &w.d, &mut w.jd);
    for j in 0..w.clin.len() {
        w.clin[j] = it.c[j] + w.jd[j];
    }
    let viol0 = st.viol0;
    let viol_lin = l1_violation(&w.clin, &b.gl, &b.gu);
    let gd = dot(&it.g, &w.d);
    let fam = &mem.fams[st.cur];
    let dhd = (sym_quad(&fam.hess_rows, &fam.hess_cols, &fam.hvals, &w.d)
        + st.delta * dot(&w.d, &w.d))
    .max(0.0);
    let mu = if st.elastic {
        mem.pen.rho
    } else {
        let reduction = viol0 - viol_lin;
        if reduction > 1e-14 * viol0.max(1.0) {
            let req = (gd + 0.5 * dhd) / ((1.0 - s.penalty_rho) * reduction);
            if mem.pen.mu < req {
                mem.pen.mu = (1.1 * req).max(mem.pen.mu);
            }
        }
        mem.pen.mu
    };
    let ddir = gd - mu * (viol0 - viol_lin);
    let phi0 = it.f + mu * viol0;
    // Nonmonotone reference (Grippo, Lampariello & Lucidi 1986): the largest
    // merit, at the current μ, over the last iterates. This lets the
    // iteration through Maratos-type stalls that SOC alone misses.
    let phi_ref = mem
        .history
        .iter()
        .map(|&(fh, vh): &(f64, f64)| fh + mu * vh)
        .fold(phi0, f64::max);
    // ... and only for small violations (IPOPT's θ_min rule:
    // 1e-4 max(1, θ_0)), so that it never buys objective decrease with
    // infeasibility far from the feasible set.
    let viol_cap = viol0.max(1e-4 * mem.viol_start.max(1.0));
    Merit {
        mu,
        gd,
        ddir,
        phi0,
        phi_ref,
        viol_cap,
    }
}

/// What the line search reads: the bounds, the iterate and the settings.
struct Ctx<'a> {
    b: &'a Bounds,
    it: &'a Iterate,
    s: &'a SqpSettings,
}

/// The state of one backtracking search.
struct Search {
    filter_mode: bool,
    alpha: f64,
    trials: usize,
    verdict: Verdict,
}

/// Backtracks along the step until a trial is accepted (then the filter is
/// updated), or `None` when the step length falls below `min_step`.
pub(crate) fn line_search(
    p: &mut Scaled,
    b: &Bounds,
    it: &Iterate,
    mem: &mut Memory,
    s: &SqpSettings,
    st: &mut Step,
) -> Option<Trial> {
    let m = merit(b, it, mem, s, st);
    let cx = Ctx { b, it, s };
    let viol0 = st.viol0;
    let filter_alpha_min = mem.filter.alpha_min(m.gd, viol0).max(s.min_step);
    // A direction with D ≈ 0 is a converged step: accept it.
    let converged_dir = m.ddir > -1e-16 * m.phi0.abs().max(1.0);
    let mut ls = Search {
        filter_mode: s.line_search == LineSearch::Filter && !st.elastic,
        alpha: 1.0,
        trials: 0,
        verdict: Verdict::Reject,
    };
    let n = it.x.len();
    loop {
        ls.trials += 1;
        let w = &mut mem.work;
        for i in 0..n {
            w.x_trial[i] = (it.x[i] + ls.alpha * w.d[i]).clamp(b.xl[i], b.xu[i]);
        }
        let f_trial = p.objective(&w.x_trial);
        p.constraints(&w.x_trial, &mut w.c_trial);
        let viol_trial = l1_violation(&w.c_trial, &b.gl, &b.gu);
        let phi = f_trial + m.mu * viol_trial;
        let ok = if !phi.is_finite() {
            false
        } else if converged_dir {
            true
        } else if ls.filter_mode {
            let trial = (viol_trial, f_trial);
            ls.verdict = mem
                .filter
                .test((viol0, it.f), trial, ls.alpha, m.gd, s.armijo);
            ls.verdict != Verdict::Reject
        } else {
            m.accepts(phi, viol_trial, ls.alpha, s.armijo)
        };
        if ok {
            return Some(accepted(&cx, mem, st, &ls, f_trial, false));
        }
        // SOC only where the Maratos effect shows: the full step made the
        // constraint violation worse (N&W §18.3; W&B 2006 §2.4).
        if ls.alpha == 1.0 && s.second_order_correction && phi.is_finite() && viol_trial > viol0 {
            if let Some(fs) = second_order_correction(p, &cx, mem, st, &m, &mut ls) {
                return Some(accepted(&cx, mem, st, &ls, fs, true));
            }
        }
        ls.alpha *= s.backtrack;
        if ls.filter_mode && ls.alpha < filter_alpha_min {
            // The filter cannot accept a step along d: fall back to the
            // merit function for this iteration.
            ls.filter_mode = false;
            ls.alpha = 1.0;
            continue;
        }
        if ls.alpha < s.min_step {
            return None;
        }
    }
}

/// The second-order correction of the full step: the same QP with the
/// constraint constant shifted to `c(x+d) − Jd`. It differs from the QP just
/// solved only in the constants, so it is the equality-constrained QP on
/// that QP's working set (Nocedal & Wright §18.3), one LDLᵀ, taken as it
/// is; the line search judges it. Without the working-set QPs, or if that
/// KKT matrix is singular, Clarabel solves the QP. Returns the corrected
/// trial's objective if accepted (its point in `mem.work`).
fn second_order_correction(
    p: &mut Scaled,
    cx: &Ctx,
    mem: &mut Memory,
    st: &mut Step,
    m: &Merit,
    ls: &mut Search,
) -> Option<f64> {
    let (b, it, s) = (cx.b, cx.it, cx.s);
    let w = &mut mem.work;
    for j in 0..w.clin.len() {
        w.clin[j] = w.c_trial[j] - w.jd[j];
    }
    let fam = &mut mem.fams[st.cur];
    let active_qp = match (st.elastic, fam.eqp.as_mut()) {
        (true, Some(e)) => e,
        _ => &mut fam.qp,
    };
    active_qp.set_constant(&w.clin, &it.x);
    let on_working_set = s.qp_working_set && {
        let t = Instant::now();
        let ok = active_qp.solve_as_is_on_working_set();
        p.info.time_qp += t.elapsed().as_secs_f64();
        ok
    };
    let status = if on_working_set {
        QpStatus::Solved
    } else {
        let status = solve_qp(active_qp, &mut p.info, false);
        st.qp_iters += active_qp.iterations;
        status
    };
    if status != QpStatus::Solved {
        return None;
    }
    for i in 0..it.x.len() {
        w.x_trial[i] = (it.x[i] + active_qp.d[i]).clamp(b.xl[i], b.xu[i]);
    }
    let fs = p.objective(&w.x_trial);
    p.constraints(&w.x_trial, &mut w.c_trial);
    let viol_s = l1_violation(&w.c_trial, &b.gl, &b.gu);
    let phis = fs + m.mu * viol_s;
    let ok = phis.is_finite()
        && if ls.filter_mode {
            ls.verdict = mem
                .filter
                .test((st.viol0, it.f), (viol_s, fs), 1.0, m.gd, s.armijo);
            ls.verdict != Verdict::Reject
        } else {
            m.accepts(phis, viol_s, 1.0, s.armijo)
        };
    if ok {
        p.info.n_soc_accepted += 1;
        Some(fs)
    } else {
        None
    }
}

/// Records the accepted trial in the filter: a merit step (fallback or
/// elastic) remembers the point left, and starts afresh if the new one is
/// dominated (IPOPT resets its filter after restoration in the same
/// spirit); an h-type filter step augments the filter.
fn accepted(cx: &Ctx, mem: &mut Memory, st: &Step, ls: &Search, f_trial: f64, soc: bool) -> Trial {
    let f = cx.it.f;
    if cx.s.line_search == LineSearch::Filter {
        if !ls.filter_mode {
            mem.filter.augment(st.viol0, f);
            let viol = l1_violation(&mem.work.c_trial, &cx.b.gl, &cx.b.gu);
            if !mem.filter.acceptable(viol, f_trial) {
                mem.filter.clear();
            }
        } else if ls.verdict == Verdict::HType {
            mem.filter.augment(st.viol0, f);
        }
    }
    Trial {
        f: f_trial,
        alpha: ls.alpha,
        trials: ls.trials,
        soc,
    }
}
