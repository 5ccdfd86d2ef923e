//! The QP subproblem of one iteration (steps 1–2 of the method): the QP's
//! gradient, the Hessian (exact and convexified, or BFGS) on the family
//! that holds its pattern, then the plain QP, or the elastic QP when the
//! linearisation is inconsistent.

use super::super::family::QpFamily;
use super::super::iterate::{Bounds, Iterate};
use super::super::kkt::Kkt;
use super::super::qp::{Qp, QpStatus};
use super::super::regularise::RhoParams;
use super::super::scaled::Scaled;
use super::super::settings::{HessianMode, SqpSettings};
use super::super::solution::{Info, Status};
use super::super::vecops::{dot, jac_times, l1_violation, norm_inf};
use super::memory::Memory;
use std::time::Instant;

/// What the subproblem gave: the step is in `mem.work.d`, the QP's
/// multipliers in `mem.work.{lam,zl,zu}_hat`.
pub(crate) struct Step {
    /// The QP family that was used (0: the exact pattern's).
    pub cur: usize,
    /// Hessian shift δ and augmentation weight ρ of the convexification.
    pub delta: f64,
    pub rho_aug: f64,
    /// A feasibility step (no objective gradient in the QP).
    pub feasibility: bool,
    /// The step came from the elastic QP.
    pub elastic: bool,
    /// QP iterations spent.
    pub qp_iters: usize,
    /// The ℓ1 violation at the iterate.
    pub viol0: f64,
}

/// Why no step could be computed: the status to end with and what to say.
pub(crate) struct Failure {
    pub status: Status,
    pub message: Option<String>,
}

/// Computes the step at the iterate with residuals `r`.
pub(crate) fn step(
    p: &mut Scaled,
    b: &Bounds,
    it: &Iterate,
    mem: &mut Memory,
    s: &SqpSettings,
    r: &Kkt,
) -> Result<Step, Failure> {
    let feasibility = feasibility_gradient(mem, it, s, r);
    let (cur, delta, rho_aug) = match (s.hessian, &mut mem.bfgs) {
        (HessianMode::Exact, _) => exact_hessian(p, b, it, mem, s, r).ok_or(Failure {
            status: Status::NumericalError,
            message: None,
        })?,
        (HessianMode::Bfgs, Some(bfgs)) => {
            let fam = &mut mem.fams[0];
            bfgs.pack_lower(&mut fam.hvals);
            fam.qp.set_hessian(&fam.hvals, 0.0);
            (0, 0.0, 0.0)
        }
        (HessianMode::Bfgs, None) => unreachable!("BFGS mode has its matrix"),
    };
    let qp = &mut mem.fams[cur].qp;
    qp.set_gradient(&mem.gq, 0.0);
    qp.set_jacobian(&it.jac);
    qp.set_constant(&it.c, &it.x);
    let mut st = Step {
        cur,
        delta,
        rho_aug,
        feasibility,
        elastic: false,
        qp_iters: 0,
        viol0: 0.0,
    };
    solve_plain_or_elastic(p, b, it, mem, s, &mut st)?;
    let w = &mut mem.work;
    if feasibility {
        // The QP had no objective: its multipliers are not the NLP's.
        w.lam_hat.copy_from_slice(&it.lam);
        w.zl_hat.copy_from_slice(&it.zl);
        w.zu_hat.copy_from_slice(&it.zu);
    }
    Ok(st)
}

/// Sets the QP's gradient: the objective's, or zero for a feasibility
/// step. Dual-converged but not primal: the QP without the objective's
/// gradient gives the correction of least Hessian norm onto the linearised
/// constraints (the second-order correction of N&W §18.3 taken at the
/// current point), keeping the multipliers. Along a flat valley of the
/// optimum (a singular reduced Hessian) the plain steps stay long, and
/// their second-order constraint error would hold the violation up.
fn feasibility_gradient(mem: &mut Memory, it: &Iterate, s: &SqpSettings, r: &Kkt) -> bool {
    let feasibility = s.feasibility_steps
        && r.inf_du / r.s_d <= s.tol
        && r.compl / r.s_d <= s.tol
        && r.inf_pr > s.tol;
    if feasibility {
        mem.gq.iter_mut().for_each(|v| *v = 0.0);
    } else {
        mem.gq.copy_from_slice(&it.g);
    }
    feasibility
}

/// The exact Hessian, convexified (see `regularise.rs`): the augmented
/// Lagrangian on the predicted active set, else the problem's
/// structure-preserving convexification on its own family, else a shift.
/// Returns the family used, δ and ρ; `None` if no convexification is found.
fn exact_hessian(
    p: &mut Scaled,
    b: &Bounds,
    it: &Iterate,
    mem: &mut Memory,
    s: &SqpSettings,
    r: &Kkt,
) -> Option<(usize, f64, f64)> {
    let fam = &mut mem.fams[0];
    p.hessian(&it.x, 1.0, &it.lam, &mut fam.hvals);
    fam.qp.set_hessian(&fam.hvals, 0.0);
    // Regularisation time, less the convexified Hessian's evaluation
    // (counted with the derivatives).
    let t = Instant::now();
    let aug_vals = match fam.aug.as_mut() {
        Some(a) => {
            mem.active.predict(b, it, s.active_tol);
            if a.assemble(&it.jac, &mem.active.rows, &mem.active.bounds) {
                Some(&a.values[..])
            } else {
                None
            }
        }
        None => None,
    };
    let augmented = aug_vals.is_some();
    // Near feasibility the fallback is the inertia-style shift
    // (regularise.rs, step 3b) rather than the projection below.
    let near = r.inf_pr_unscaled < s.shift_below_violation;
    let rho_now = RhoParams {
        fallback_max: s.aug_fallback_max_rho || near,
        ..mem.rho_params
    };
    let mut found = match fam.reg.as_mut() {
        Some(reg) => reg.find(fam.qp.p_upper().2, aug_vals, rho_now),
        None => None,
    };
    let mut cur = 0;
    let mut t_hessian = 0.0;
    // Fallback: when the exact Hessian is not convex on the null space of
    // the active constraints even with the augmentation (far from a
    // solution, with poor multipliers), a shift δI would have to exceed the
    // most negative curvature and would damp every direction alike.
    // Instead use the problem's structure-preserving convexification
    // (Verschueren et al. 2017; `Nlp::hessian_values_convexified`) plus
    // the same augmentation: near a solution satisfying the second-order
    // sufficient conditions the exact Hessian passes and the local
    // convergence is that of exact SQP.
    if s.hessian_fallback_convexified && !near && matches!(found, Some((_, dl)) if dl > 0.0) {
        let fallback = convexified_fallback(p, b, it, mem, s, augmented);
        cur = fallback.cur;
        t_hessian = fallback.t_hessian;
        if let Some(f) = fallback.found {
            found = f;
        }
    }
    if cur > 0 {
        // One δ, ρ history whichever family searched.
        let memory = mem.fams[cur].reg.as_ref().map(|r| r.memory());
        if let (Some(reg), Some(m)) = (mem.fams[0].reg.as_mut(), memory) {
            reg.set_memory(m);
        }
    }
    p.info.time_regularisation += t.elapsed().as_secs_f64() - t_hessian;
    let (rho_aug, delta) = found?;
    augment(b, it, mem, s, cur, rho_aug);
    mem.fams[cur].qp.add_diagonal(delta);
    Some((cur, delta, rho_aug))
}

/// What [`convexified_fallback`] did: the family it leaves selected, the
/// time spent evaluating the convexified Hessian, and the regulariser's new
/// result if it searched again.
struct Fallback {
    cur: usize,
    t_hessian: f64,
    found: Option<Option<(f64, f64)>>,
}

/// The problem's convexified Hessian on the family of its pattern (built
/// on first use), searched for (ρ, δ) again from the exact family's
/// memory.
fn convexified_fallback(
    p: &mut Scaled,
    b: &Bounds,
    it: &Iterate,
    mem: &mut Memory,
    s: &SqpSettings,
    augmented: bool,
) -> Fallback {
    let mut out = Fallback {
        cur: 0,
        t_hessian: 0.0,
        found: None,
    };
    if let Some((rows, cols)) = &mem.convexified_pattern {
        if mem.fams.len() == 1 {
            if let Some(wide) = QpFamily::new(&b.qp_data(), rows.clone(), cols.clone(), s) {
                mem.fams.push(wide);
            }
        }
        out.cur = mem.fams.len() - 1;
    }
    // The convexified values need their own pattern's family (if it could
    // not be built, no projection).
    if !(mem.convexified_pattern.is_none() || out.cur == 1) {
        return out;
    }
    // One δ, ρ history whichever family searches.
    let memory = mem.fams[0].reg.as_ref().map(|r| r.memory());
    let fam = &mut mem.fams[out.cur];
    if let (Some(reg), Some(m)) = (fam.reg.as_mut(), memory) {
        reg.set_memory(m);
    }
    let th = Instant::now();
    let convexified = p.hessian_convexified(&it.x, 1.0, &it.lam, &mut fam.hvals);
    out.t_hessian += th.elapsed().as_secs_f64();
    if !convexified {
        out.cur = 0;
        return out;
    }
    fam.qp.set_hessian(&fam.hvals, 0.0);
    let av = match fam.aug.as_mut() {
        Some(a) if augmented => {
            a.assemble(&it.jac, &mem.active.rows, &mem.active.bounds);
            Some(&a.values[..])
        }
        _ => None,
    };
    if let Some(reg) = fam.reg.as_mut() {
        out.found = Some(reg.find(fam.qp.p_upper().2, av, mem.rho_params));
    }
    out
}

/// Adds the augmentation `ρ J_AᵀJ_A` to the QP of family `cur`, with its
/// linear term. The term is ½ρ‖c_A − t_A + J_A d‖² (t: the targeted side)
/// and its bound analogue: zero with zero gradient on the linearised active
/// set, so the QP multipliers are those of the unaugmented QP (with
/// ½ρ‖J_A d‖² alone they would carry ρ (c_A − t_A) and leave a floor on the
/// dual infeasibility). d = 0 stays a fixed point at KKT points.
fn augment(b: &Bounds, it: &Iterate, mem: &mut Memory, s: &SqpSettings, cur: usize, rho: f64) {
    if rho <= 0.0 {
        return;
    }
    let fam = &mut mem.fams[cur];
    let Some(a) = fam.aug.as_ref() else {
        return;
    };
    fam.qp.add_scaled(&a.values, rho);
    if s.aug_linear_term {
        // Inequalities and bounds only on request: a predicted-active row
        // that the QP leaves inactive would make d = 0 a fixed point away
        // from KKT points.
        mem.active
            .residuals_from_targets(b, it, s.aug_linear_inequalities);
        a.add_linear_term((&b.jr, &b.jc), &it.jac, &mem.active, rho, &mut mem.gq);
    }
}

/// The plain QP, or the elastic QP when the plain one is inconsistent (or
/// failed, or has huge multipliers); the step and multipliers go to
/// `mem.work`.
fn solve_plain_or_elastic(
    p: &mut Scaled,
    b: &Bounds,
    it: &Iterate,
    mem: &mut Memory,
    s: &SqpSettings,
    st: &mut Step,
) -> Result<(), Failure> {
    let QpFamily {
        hess_rows: hr,
        hess_cols: hc,
        extra,
        qp,
        eqp,
        ..
    } = &mut mem.fams[st.cur];
    if !mem.pen.elastic {
        match solve_qp(qp, &mut p.info, s.qp_working_set) {
            // Huge multipliers mean nearly inconsistent linearised
            // constraints: treat as inconsistent (as SNOPT does).
            QpStatus::Solved if norm_inf(&qp.lambda) <= s.elastic_lambda_max => {}
            // A failed plain QP (Clarabel stalls on nearly degenerate data)
            // gets the elastic QP, which always has a strictly feasible
            // start and refines its KKT solves.
            QpStatus::Solved | QpStatus::Infeasible | QpStatus::Failed => {
                mem.pen
                    .enter_elastic(norm_inf(&it.lam), s.elastic_penalty_max);
            }
        }
        st.qp_iters += qp.iterations;
    }
    st.viol0 = l1_violation(&it.c, &b.gl, &b.gu);
    let w = &mut mem.work;
    if !mem.pen.elastic {
        w.d.copy_from_slice(&qp.d);
        w.lam_hat.copy_from_slice(&qp.lambda);
        w.zl_hat.copy_from_slice(&qp.z_lower);
        w.zu_hat.copy_from_slice(&qp.z_upper);
        return Ok(());
    }
    p.info.n_elastic += 1;
    // The elastic QP (rare: degenerate or inconsistent linearisations)
    // always refines its KKT solves, which degenerate problems need.
    let e = eqp.get_or_insert_with(|| {
        Qp::new(
            &b.qp_data().pattern(hr, hc, extra),
            true,
            s.qp_max_iter,
            s.qp_tol,
            true,
            s.qp_equilibrate,
        )
    });
    e.copy_hessian_from(qp);
    e.set_jacobian(&it.jac);
    e.set_constant(&it.c, &it.x);
    let elastic = ElasticQp {
        b,
        it,
        gq: &mem.gq,
        s,
    };
    elastic.solve(e, p, &mut mem.pen, w, st)?;
    st.elastic = true;
    w.d.copy_from_slice(&e.d);
    w.lam_hat.copy_from_slice(&e.lambda);
    w.zl_hat.copy_from_slice(&e.z_lower);
    w.zu_hat.copy_from_slice(&e.z_upper);
    Ok(())
}

/// The data of the elastic QP's solves at one iterate.
struct ElasticQp<'a> {
    b: &'a Bounds,
    it: &'a Iterate,
    gq: &'a [f64],
    s: &'a SqpSettings,
}

impl ElasticQp<'_> {
    /// Solves the elastic QP, raising the penalty while its step is
    /// stationary with a violation left; when its slacks vanish the method
    /// returns to the plain QP from the next iteration on. `Err`: the QP
    /// failed (`NumericalError`) or the penalty reached its largest value
    /// (`Infeasible`).
    fn solve(
        &self,
        e: &mut Qp,
        p: &mut Scaled,
        pen: &mut super::memory::Penalties,
        w: &mut super::memory::Work,
        st: &mut Step,
    ) -> Result<(), Failure> {
        let (b, it, s) = (self.b, self.it, self.s);
        loop {
            e.set_gradient(self.gq, pen.rho);
            let status = solve_qp(e, &mut p.info, s.qp_working_set);
            st.qp_iters += e.iterations;
            if status != QpStatus::Solved {
                return Err(Failure {
                    status: Status::NumericalError,
                    message: Some(format!(
                        "the QP subproblem failed (Clarabel: {})",
                        e.last_status
                    )),
                });
            }
            if e.max_slack() <= s.constr_viol_tol {
                // Linearisation consistent again: back to the plain QP.
                pen.leave_elastic();
                return Ok(());
            }
            jac_times(&b.jr, &b.jc, &it.jac, &e.d, &mut w.jd);
            for j in 0..w.clin.len() {
                w.clin[j] = it.c[j] + w.jd[j];
            }
            // Stationary for the elastic problem: no step, or neither the
            // linearised violation nor the objective model decreases.
            let reduction = st.viol0 - l1_violation(&w.clin, &b.gl, &b.gu);
            let xmax = norm_inf(&it.x).max(1.0);
            let stationary = norm_inf(&e.d) <= 10.0 * s.tol * xmax
                || (reduction <= s.tol * st.viol0.max(1.0)
                    && dot(&it.g, &e.d) >= -s.tol * it.f.abs().max(1.0));
            if !stationary {
                return Ok(());
            }
            if pen.rho * s.elastic_penalty_growth > s.elastic_penalty_max {
                return Err(Failure {
                    status: Status::Infeasible,
                    message: None,
                });
            }
            pen.rho *= s.elastic_penalty_growth;
        }
    }
}

/// Solves `qp`: first on the previous solution's working set if
/// `working_set`, then by Clarabel, rebuilding it once (fresh
/// equilibration) on failure. With a second core the working set and
/// Clarabel run at once ([`Qp::solve_concurrently`]; same result).
pub(crate) fn solve_qp(qp: &mut Qp, info: &mut Info, working_set: bool) -> QpStatus {
    // Concurrently while the working sets fail; once one has solved its QP
    // the next is tried on its own first, since Clarabel stops only at its
    // next interior-point iteration and would outlast it.
    let concurrently = working_set && parallel() && !qp.working_set_solved_last;
    if working_set && !concurrently && solve_qp_on_working_set(qp, info) == QpStatus::Solved {
        return QpStatus::Solved;
    }
    let t = Instant::now();
    let mut status = if concurrently {
        qp.solve_concurrently()
    } else {
        qp.solve()
    };
    if qp.on_working_set {
        info.n_qp += 1;
        info.n_qp_working_set += 1;
        info.time_qp += t.elapsed().as_secs_f64();
        return status;
    }
    info.qp_iterations += qp.iterations;
    info.n_qp += 1;
    if status == QpStatus::Failed {
        qp.reset();
        status = qp.solve();
        info.qp_iterations += qp.iterations;
        info.n_qp += 1;
    }
    info.time_qp += t.elapsed().as_secs_f64();
    status
}

/// Whether the machine has a second core for the working-set rounds while
/// Clarabel runs ([`Qp::solve_concurrently`]), and this thread's solves may
/// use it (see [`set_single_threaded`]).
fn parallel() -> bool {
    static PARALLEL: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    !SINGLE_THREADED.get()
        && *PARALLEL.get_or_init(|| std::thread::available_parallelism().is_ok_and(|n| n.get() > 1))
}

thread_local! {
    /// Set on a thread whose solves must stay on it (one case of a design
    /// study per core): the QPs then run their working set and Clarabel one
    /// after the other, with the same result.
    static SINGLE_THREADED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Keeps every later solve on the calling thread (`true`) or lets its QPs
/// use a second core (`false`, the default). The result does not depend on
/// it (see [`Qp::solve_concurrently`]).
pub fn set_single_threaded(on: bool) {
    SINGLE_THREADED.set(on);
}

/// Solves `qp` on the previous solution's working set only (no Clarabel):
/// `Failed` if that does not give the QP's solution.
fn solve_qp_on_working_set(qp: &mut Qp, info: &mut Info) -> QpStatus {
    let t = Instant::now();
    let solved = qp.solve_on_working_set();
    info.time_qp += t.elapsed().as_secs_f64();
    if solved {
        info.n_qp += 1;
        info.n_qp_working_set += 1;
        QpStatus::Solved
    } else {
        QpStatus::Failed
    }
}
