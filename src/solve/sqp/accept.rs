//! Step 5 of the method: the accepted trial becomes the iterate, the
//! multipliers move to the QP's, the derivatives are evaluated there, the
//! BFGS matrix is updated, and the log data of the step are recorded.

use super::super::iterate::{Bounds, Iterate};
use super::super::scaled::Scaled;
use super::super::settings::SqpSettings;
use super::super::vecops::{all_finite, l1_violation, norm_inf};
use super::line_search::Trial;
use super::memory::Memory;
use super::subproblem::Step;

/// Moves the iterate to the trial; `false` if the gradient or Jacobian
/// there is not finite.
pub(crate) fn accept(
    p: &mut Scaled,
    b: &Bounds,
    it: &mut Iterate,
    mem: &mut Memory,
    s: &SqpSettings,
    st: &Step,
    trial: &Trial,
) -> bool {
    let alpha_mult = if trial.soc || s.full_multiplier_step {
        1.0
    } else {
        trial.alpha
    };
    let w = &mut mem.work;
    w.x_old.copy_from_slice(&it.x);
    w.g_old.copy_from_slice(&it.g);
    w.jac_old.copy_from_slice(&it.jac);
    if s.nonmonotone_memory > 0 {
        if mem.history.len() == s.nonmonotone_memory {
            mem.history.remove(0);
        }
        mem.history.push((it.f, st.viol0));
    }
    it.x.copy_from_slice(&w.x_trial);
    it.c.copy_from_slice(&w.c_trial);
    it.f = trial.f;
    for j in 0..it.lam.len() {
        it.lam[j] += alpha_mult * (w.lam_hat[j] - it.lam[j]);
    }
    for i in 0..it.x.len() {
        it.zl[i] += alpha_mult * (w.zl_hat[i] - it.zl[i]);
        it.zu[i] += alpha_mult * (w.zu_hat[i] - it.zu[i]);
    }
    p.gradient(&it.x, &mut it.g);
    p.jacobian(&it.x, &mut it.jac);
    if !(all_finite(&it.g) && all_finite(&it.jac)) {
        return false;
    }
    if let Some(bfgs) = mem.bfgs.as_mut() {
        // y = ∇L(x+, λ+) − ∇L(x, λ+)
        it.grad_lagrangian(b, &it.lam, &mut w.ybuf);
        super::super::vecops::grad_lagrangian(
            &b.jr,
            &b.jc,
            &w.jac_old,
            &w.g_old,
            &it.lam,
            &mut w.gradl,
        );
        for i in 0..it.x.len() {
            w.ybuf[i] -= w.gradl[i];
            w.sbuf[i] = it.x[i] - w.x_old[i];
        }
        bfgs.update(&w.sbuf, &w.ybuf);
    }
    if mem.pen.elastic && l1_violation(&it.c, &b.gl, &b.gu) <= s.constr_viol_tol {
        mem.pen.leave_elastic();
    }
    for i in 0..it.x.len() {
        w.sbuf[i] = it.x[i] - w.x_old[i];
    }
    record(mem, st, trial);
    true
}

/// The log data of the step that led to the new iterate.
fn record(mem: &mut Memory, st: &Step, trial: &Trial) {
    let info = &mut mem.info;
    info.step_norm = norm_inf(&mem.work.sbuf);
    info.delta = st.delta;
    info.rho_aug = st.rho_aug;
    info.alpha = if trial.soc { 1.0 } else { trial.alpha };
    info.qp_iterations = st.qp_iters;
    // The QP that gave the step (elastic QPs try their working set too).
    let fam = &mem.fams[st.cur];
    info.qp_working_set = match (st.elastic, fam.eqp.as_ref()) {
        (true, Some(e)) => e.on_working_set,
        _ => fam.qp.on_working_set,
    };
    info.feasibility = st.feasibility;
    info.ls_trials = trial.trials;
    info.soc = trial.soc;
    info.elastic = st.elastic;
}
