//! Line-search SQP (Nocedal & Wright, *Numerical Optimization*, 2nd ed.,
//! ch. 18) with a filter line search (Wächter & Biegler 2006) or an ℓ1
//! exact-penalty merit function (N&W Algorithm 18.3):
//!
//! 0. Multipliers start from their least-squares estimate (IPOPT's rule, see
//!    [`super::multipliers`]), so the first QP already has the constraint
//!    curvature.
//! 1. QP subproblem at `x_k` (see [`super::qp`]): exact Hessian convexified
//!    on its fixed pattern (augmented Lagrangian `½ρ‖c_E + J_E d‖²` on the
//!    equalities, `½ρ‖J_A d‖²` on predicted-active inequalities and bounds,
//!    else the problem's own structure-preserving convexification, else
//!    `H + δI`; see [`super::regularise`]), or dense damped BFGS (see
//!    [`super::bfgs`]).
//! 2. If the linearised constraints are inconsistent (QP primal infeasible,
//!    or the QP failed) the *elastic* QP is solved instead: violations are
//!    allowed through slacks penalised by `ρ` and the merit penalty is `ρ`.
//!    Once the elastic slacks vanish the method returns to the plain QP.
//!    When an elastic step is stationary but the violation is not zero, `ρ`
//!    grows; at `elastic_penalty_max` the problem is declared `Infeasible`
//!    (SNOPT-style elastic mode: Gill, Murray & Saunders 2005).
//! 3. Penalty update (N&W eq. 18.36): `μ ≥ (gᵀd + ½dᵀHd) / ((1−ρ)‖c‖₁)`,
//!    which makes `d` a descent direction of `φ(x; μ) = f + μ‖viol(c)‖₁`.
//! 4. Line search, with a second-order correction when the full step is
//!    rejected and increased the violation (N&W §18.3, Maratos effect: the
//!    same QP with the constraint constant shifted to `c(x+d) − Jd`):
//!    - filter (default, see [`super::filter`]): `(θ, f)` with `θ` the ℓ1
//!      violation must be acceptable to the filter and improve θ or f
//!      (h-type), or satisfy Armijo on `f` when the switching condition
//!      holds (f-type). Below W&B's `α_min` (where IPOPT restores
//!      feasibility) and for elastic steps it falls back to the merit search;
//!    - merit: backtracking on `φ(x + αd) ≤ φ_ref + η α D(φ; d)`,
//!      `D = gᵀd − μ(‖viol(c)‖₁ − ‖viol(c + Jd)‖₁)` (N&W eq. 18.29), `φ_ref`
//!      the nonmonotone reference (Grippo, Lampariello & Lucidi 1986).
//! 5. Multipliers: the QP's `λ̂` (default), or `λ ← λ + α(λ̂ − λ)`.
//! 6. Termination on IPOPT-scaled KKT residuals (see [`super::kkt`]).
//!
//! All of it works on the scaled problem (see [`super::scaled`]); results
//! are returned unscaled.

use super::bfgs::Bfgs;
use super::family::QpFamily;
use super::filter::{Filter, Verdict};
use super::kkt::{kkt, Kkt, KktInput};
use super::log::{header, IterationInfo};
use super::multipliers::least_squares_multipliers;
use super::nlp::Nlp;
use super::polish::{polish_multipliers, ActiveSet};
use super::qp::{Qp, QpData, QpStatus};
use super::regularise::RhoParams;
use super::scaled::Scaled;
use super::settings::{HessianMode, LineSearch, PrintLevel, SettingsError, SqpSettings};
use super::solution::{Solution, SolveStats, Status};
use super::vecops::{
    all_finite, dot, grad_lagrangian, jac_times, l1_violation, norm_inf, predict_active, sym_quad,
};
use std::time::Instant;

/// A starting point with optional multipliers (warm start).
#[derive(Debug, Clone, Default)]
pub struct WarmStart {
    /// Starting point (length `n`).
    pub x: Vec<f64>,
    /// Constraint multipliers (length `m`), if known.
    pub lambda: Option<Vec<f64>>,
    /// Lower-bound multipliers (length `n`), if known.
    pub z_lower: Option<Vec<f64>>,
    /// Upper-bound multipliers (length `n`), if known.
    pub z_upper: Option<Vec<f64>>,
}

/// Receives the log lines.
type LogSink = Box<dyn FnMut(&str)>;
/// Receives every iteration's data.
type IterationCallback = Box<dyn FnMut(&IterationInfo)>;

/// The SQP optimiser. Holds only settings and the log sink, so one `Sqp` can
/// solve many problems.
pub struct Sqp {
    settings: SqpSettings,
    log: Option<LogSink>,
    iter_callback: Option<IterationCallback>,
}

impl std::fmt::Debug for Sqp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sqp")
            .field("settings", &self.settings)
            .finish()
    }
}

impl Sqp {
    /// Validates the settings.
    pub fn new(settings: SqpSettings) -> Result<Sqp, SettingsError> {
        settings.validate()?;
        Ok(Sqp {
            settings,
            log: None,
            iter_callback: None,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &SqpSettings {
        &self.settings
    }

    /// Sends log lines (per `print_level`) to `sink` instead of stderr.
    pub fn set_log_sink(&mut self, sink: impl FnMut(&str) + 'static) {
        self.log = Some(Box::new(sink));
    }

    /// Called with every iteration's data, whatever the print level.
    pub fn set_iteration_callback(&mut self, cb: impl FnMut(&IterationInfo) + 'static) {
        self.iter_callback = Some(Box::new(cb));
    }

    fn emit(&mut self, level: PrintLevel, line: &str) {
        if self.settings.print_level >= level {
            match self.log.as_mut() {
                Some(sink) => sink(line),
                None => eprintln!("{line}"),
            }
        }
    }

    /// Solves from the problem's own starting point.
    pub fn solve(&mut self, nlp: &mut dyn Nlp) -> Solution {
        let mut x0 = vec![0.0; nlp.n()];
        nlp.initial_point(&mut x0);
        let start = WarmStart {
            x: x0,
            ..WarmStart::default()
        };
        self.solve_from(nlp, &start)
    }

    /// Solves from a given point and (optionally) multipliers.
    pub fn solve_from(&mut self, nlp: &mut dyn Nlp, start: &WarmStart) -> Solution {
        let t0 = Instant::now();
        let (n, m) = (nlp.n(), nlp.m());
        let mut sol = run(self, nlp, start, t0);
        sol.stats.time_total = t0.elapsed().as_secs_f64();
        debug_assert!(
            sol.x.len() == n && sol.lambda.len() == m || sol.status == Status::InvalidProblem
        );
        let summary = format!(
            "SQP: {:?} after {} iterations, objective {:.10e}, inf_pr {:.2e}, inf_du {:.2e}, {:.3} s",
            sol.status, sol.iterations, sol.objective, sol.constraint_violation, sol.inf_du,
            sol.stats.time_total
        );
        self.emit(PrintLevel::Summary, &summary);
        sol
    }
}

fn invalid(n: usize, m: usize, message: String) -> Solution {
    Solution {
        status: Status::InvalidProblem,
        x: vec![f64::NAN; n],
        lambda: vec![0.0; m],
        z_lower: vec![0.0; n],
        z_upper: vec![0.0; n],
        constraints: vec![f64::NAN; m],
        objective: f64::NAN,
        iterations: 0,
        constraint_violation: f64::NAN,
        inf_du: f64::NAN,
        kkt_error: f64::NAN,
        message: Some(message),
        stats: SolveStats::default(),
    }
}

/// Solves `qp`: first on the previous solution's working set if
/// `working_set`, then by Clarabel, rebuilding it once (fresh
/// equilibration) on failure. With a second core the working set and
/// Clarabel run at once ([`Qp::solve_concurrently`]; same result).
fn solve_qp(qp: &mut Qp, stats: &mut SolveStats, working_set: bool) -> QpStatus {
    // Concurrently while the working sets fail; once one has solved its QP
    // the next is tried on its own first, as Clarabel, stopped only at its
    // next interior-point iteration (3-6 ms on the coupled Explorer study),
    // would outlast it.
    let concurrently = working_set && parallel() && !qp.working_set_solved_last;
    if working_set && !concurrently && solve_qp_on_working_set(qp, stats) == QpStatus::Solved {
        return QpStatus::Solved;
    }
    let t = Instant::now();
    let mut status = if concurrently {
        qp.solve_concurrently()
    } else {
        qp.solve()
    };
    if qp.on_working_set {
        stats.n_qp += 1;
        stats.n_qp_working_set += 1;
        stats.time_qp += t.elapsed().as_secs_f64();
        return status;
    }
    stats.qp_iterations += qp.iterations;
    stats.n_qp += 1;
    if status == QpStatus::Failed {
        qp.reset();
        status = qp.solve();
        stats.qp_iterations += qp.iterations;
        stats.n_qp += 1;
    }
    stats.time_qp += t.elapsed().as_secs_f64();
    status
}

/// Whether the machine has a second core for the working-set rounds while
/// Clarabel runs ([`Qp::solve_concurrently`]).
fn parallel() -> bool {
    static PARALLEL: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *PARALLEL.get_or_init(|| std::thread::available_parallelism().is_ok_and(|n| n.get() > 1))
}

/// Solves `qp` on the previous solution's working set only (no Clarabel):
/// `Failed` if that does not give the QP's solution.
fn solve_qp_on_working_set(qp: &mut Qp, stats: &mut SolveStats) -> QpStatus {
    let t = Instant::now();
    let solved = qp.solve_on_working_set();
    stats.time_qp += t.elapsed().as_secs_f64();
    if solved {
        stats.n_qp += 1;
        stats.n_qp_working_set += 1;
        QpStatus::Solved
    } else {
        QpStatus::Failed
    }
}

/// The active set of `(x, λ, z)` and its polished multipliers.
#[allow(clippy::too_many_arguments)]
fn polished(
    p: &Scaled,
    x: &[f64],
    xl: &[f64],
    xu: &[f64],
    c: &[f64],
    gl: &[f64],
    gu: &[f64],
    g: &[f64],
    jr: &[usize],
    jc: &[usize],
    jac: &[f64],
    lam: &[f64],
    zl: &[f64],
    zu: &[f64],
    tol: f64,
) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    // At a side with a positive multiplier z the interior-point QP leaves a
    // gap of about μ/z: 5e-7 for the pump flows' weakly active upper bounds
    // (z ≈ 1.6e-5) on the coupled Explorer study, which a 1e-8 test missed,
    // leaving their multipliers out of the polish and inf_du at 1.6e-5.
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * (1.0 + b.abs());
    let row_side: Vec<i8> = (0..c.len())
        .map(|j| {
            if gl[j] == gu[j] {
                2
            } else if lam[j] > tol && near(c[j], gu[j]) {
                1
            } else if lam[j] < -tol && near(c[j], gl[j]) {
                -1
            } else {
                0
            }
        })
        .collect();
    let bound_side: Vec<i8> = (0..x.len())
        .map(|i| {
            if xl[i] == xu[i] {
                2
            } else if zl[i] > tol && near(x[i], xl[i]) {
                -1
            } else if zu[i] > tol && near(x[i], xu[i]) {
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
    polish_multipliers(p.n, jr, jc, jac, g, &set)
}

#[allow(clippy::too_many_lines)]
fn run(sqp: &mut Sqp, nlp: &mut dyn Nlp, start: &WarmStart, t0: Instant) -> Solution {
    let s = sqp.settings.clone();
    let (n, m) = (nlp.n(), nlp.m());
    if start.x.len() != n {
        return invalid(
            n,
            m,
            format!("starting point has {} entries, expected {n}", start.x.len()),
        );
    }
    for (name, v, len) in [
        ("lambda", &start.lambda, m),
        ("z_lower", &start.z_lower, n),
        ("z_upper", &start.z_upper, n),
    ] {
        if let Some(v) = v {
            if v.len() != len {
                return invalid(
                    n,
                    m,
                    format!("warm-start {name} has {} entries, expected {len}", v.len()),
                );
            }
        }
    }
    let mut xl = vec![0.0; n];
    let mut xu = vec![0.0; n];
    let mut gl = vec![0.0; m];
    let mut gu = vec![0.0; m];
    nlp.variable_bounds(&mut xl, &mut xu);
    nlp.constraint_bounds(&mut gl, &mut gu);
    if let Some(i) = (0..n).find(|&i| xl[i].is_nan() || xu[i].is_nan() || xl[i] > xu[i]) {
        return invalid(
            n,
            m,
            format!(
                "variable {} has bounds [{}, {}]",
                nlp.variable_name(i),
                xl[i],
                xu[i]
            ),
        );
    }
    if let Some(j) = (0..m).find(|&j| gl[j].is_nan() || gu[j].is_nan() || gl[j] > gu[j]) {
        return invalid(
            n,
            m,
            format!(
                "constraint {} has bounds [{}, {}]",
                nlp.constraint_name(j),
                gl[j],
                gu[j]
            ),
        );
    }
    let mut p = match Scaled::new(nlp) {
        Ok(p) => p,
        Err(e) => return invalid(n, m, e),
    };
    let jr = p.jac_rows.clone();
    let jc = p.jac_cols.clone();
    let nj = jr.len();

    // Scaled bounds and starting point (projected onto the box).
    let mut x = vec![0.0; n];
    for i in 0..n {
        let d = p.dx[i];
        xl[i] /= d;
        xu[i] /= d;
        x[i] = (start.x[i] / d).clamp(xl[i], xu[i]);
        if !x[i].is_finite() {
            x[i] = if xl[i].is_finite() {
                xl[i]
            } else if xu[i].is_finite() {
                xu[i]
            } else {
                0.0
            };
        }
    }
    let mut f = p.objective(&x);
    let mut g = vec![0.0; n];
    let mut c = vec![0.0; m];
    let mut jac = vec![0.0; nj];
    p.gradient(&x, &mut g);
    p.constraints(&x, &mut c);
    p.jacobian(&x, &mut jac);
    if s.automatic_scaling {
        p.set_function_scaling(
            s.scaling_max_gradient,
            s.scaling_min_value,
            &mut f,
            &mut g,
            &mut c,
            &mut jac,
        );
    }
    for j in 0..m {
        gl[j] *= p.sc[j];
        gu[j] *= p.sc[j];
    }
    let mut lam = vec![0.0; m];
    let mut zl = vec![0.0; n];
    let mut zu = vec![0.0; n];
    if let Some(l) = &start.lambda {
        for j in 0..m {
            lam[j] = l[j] * p.sf / p.sc[j];
        }
    }
    if start.lambda.is_none() && s.least_squares_multipliers {
        if let Some(l) =
            least_squares_multipliers(n, &jr, &jc, &jac, &g, &gl, &gu, &x, s.multiplier_init_max)
        {
            lam = l;
        }
    }
    if let Some(z) = &start.z_lower {
        for i in 0..n {
            zl[i] = z[i].max(0.0) * p.dx[i] * p.sf;
        }
    }
    if let Some(z) = &start.z_upper {
        for i in 0..n {
            zu[i] = z[i].max(0.0) * p.dx[i] * p.sf;
        }
    }

    // Hessian pattern: the problem's, or dense for BFGS.
    let (hr, hc): (Vec<usize>, Vec<usize>) = match s.hessian {
        HessianMode::Exact => (p.hess_rows.clone(), p.hess_cols.clone()),
        HessianMode::Bfgs => {
            let mut r = Vec::with_capacity(n * (n + 1) / 2);
            let mut cc = Vec::with_capacity(n * (n + 1) / 2);
            for i in 0..n {
                for j in 0..=i {
                    r.push(i);
                    cc.push(j);
                }
            }
            (r, cc)
        }
    };
    let data = QpData {
        n,
        m,
        jac_rows: &jr,
        jac_cols: &jc,
        xl: &xl,
        xu: &xu,
        gl: &gl,
        gu: &gu,
    };
    // The QP family of the exact (or BFGS) pattern, and, built on first
    // use, that of the convexified Hessian when its pattern is wider
    // (family.rs).
    let Some(main_family) = QpFamily::new(&data, hr, hc, &s) else {
        return finish(
            &mut p,
            Status::NumericalError,
            0,
            &x,
            &c,
            f,
            &lam,
            &zl,
            &zu,
            Kkt::default(),
        );
    };
    let mut fams = vec![main_family];
    let convexified_pattern = match s.hessian {
        HessianMode::Exact => p.hess_convexified.clone(),
        HessianMode::Bfgs => None,
    };
    let rho_params = RhoParams {
        init: s.aug_init,
        max: s.aug_max,
        growth: s.aug_growth,
        fallback_max: s.aug_fallback_max_rho,
    };
    let mut active_rows = vec![false; m];
    let mut active_bounds = vec![false; n];
    let mut target = vec![0.0; m];
    let mut bound_target = vec![0.0; n];
    let mut gq = vec![0.0; n];
    let mut bfgs = match s.hessian {
        HessianMode::Bfgs => Some(Bfgs::new(n)),
        HessianMode::Exact => None,
    };

    // Work vectors, allocated once.
    let mut gradl = vec![0.0; n];
    let mut jd = vec![0.0; m];
    let mut clin = vec![0.0; m];
    let mut d = vec![0.0; n];
    let mut lam_hat = vec![0.0; m];
    let mut zl_hat = vec![0.0; n];
    let mut zu_hat = vec![0.0; n];
    let mut x_trial = vec![0.0; n];
    let mut c_trial = vec![0.0; m];
    let mut x_old = vec![0.0; n];
    let mut g_old = vec![0.0; n];
    let mut jac_old = vec![0.0; nj];
    let mut ybuf = vec![0.0; n];
    let mut sbuf = vec![0.0; n];

    let mut mu = s.penalty_init;
    let mut mu_saved = mu;
    let mut elastic = false;
    let mut rho = s.elastic_penalty;
    let mut acceptable_count = 0usize;
    let mut bfgs_restarted = false;
    // (f, ℓ1 violation) of the last iterates, for the nonmonotone test.
    let mut history: Vec<(f64, f64)> = Vec::with_capacity(s.nonmonotone_memory);
    let viol_start = l1_violation(&c, &gl, &gu);
    let mut filter = Filter::new(viol_start, s.filter_theta_max);
    let mut info = IterationInfo {
        iter: 0,
        objective: 0.0,
        inf_pr: 0.0,
        inf_du: 0.0,
        penalty: mu,
        step_norm: 0.0,
        delta: 0.0,
        rho_aug: 0.0,
        alpha: 0.0,
        qp_iterations: 0,
        qp_working_set: false,
        feasibility: false,
        ls_trials: 0,
        soc: false,
        elastic: false,
    };
    if !(f.is_finite() && all_finite(&g) && all_finite(&c) && all_finite(&jac)) {
        let r = Kkt::default();
        return finish(
            &mut p,
            Status::EvaluationError,
            0,
            &x,
            &c,
            f,
            &lam,
            &zl,
            &zu,
            r,
        );
    }
    sqp.emit(PrintLevel::Iterations, &header());
    let mut iter = 0usize;
    loop {
        // --- KKT test at (x, λ, z).
        // The residuals at (x, λ, z) given ∇f + Jᵀλ.
        let kkt_at = |grad_lag: &[f64], lambda: &[f64], z_lower: &[f64], z_upper: &[f64]| {
            kkt(&KktInput {
                x: &x,
                xl: &xl,
                xu: &xu,
                c: &c,
                gl: &gl,
                gu: &gu,
                grad_lag,
                lambda,
                z_lower,
                z_upper,
                dx: &p.dx,
                sf: p.sf,
                sc: &p.sc,
            })
        };
        grad_lagrangian(&jr, &jc, &jac, &g, &lam, &mut gradl);
        let r = kkt_at(&gradl, &lam, &zl, &zu);
        // Near a solution, exact multipliers on the active set (polish.rs).
        let r = if s.polish_multipliers
            && r.error > s.tol
            && r.error <= 100.0 * s.acceptable_tol
            && r.inf_pr_unscaled <= s.constr_viol_tol
        {
            match polished(
                &p,
                &x,
                &xl,
                &xu,
                &c,
                &gl,
                &gu,
                &g,
                &jr,
                &jc,
                &jac,
                &lam,
                &zl,
                &zu,
                s.active_tol,
            ) {
                Some((l2, zl2, zu2)) => {
                    let mut gl2 = vec![0.0; n];
                    grad_lagrangian(&jr, &jc, &jac, &g, &l2, &mut gl2);
                    let r2 = kkt_at(&gl2, &l2, &zl2, &zu2);
                    if r2.error < r.error {
                        lam = l2;
                        zl = zl2;
                        zu = zu2;
                        gradl = gl2;
                        p.stats.polished += 1;
                        r2
                    } else {
                        r
                    }
                }
                None => r,
            }
        } else {
            r
        };
        info.iter = iter;
        info.objective = f / p.sf;
        info.inf_pr = r.inf_pr_unscaled;
        info.inf_du = r.inf_du;
        info.penalty = if elastic { rho } else { mu };
        let line = info.line();
        sqp.emit(PrintLevel::Iterations, &line);
        if let Some(cb) = sqp.iter_callback.as_mut() {
            cb(&info);
        }
        let converged = r.error <= s.tol
            && r.inf_pr_unscaled <= s.constr_viol_tol
            && r.inf_du_unscaled <= s.dual_tol
            && r.compl_unscaled <= s.compl_tol;
        if converged {
            return finish(&mut p, Status::Solved, iter, &x, &c, f, &lam, &zl, &zu, r);
        }
        let acceptable = r.error <= s.acceptable_tol
            && r.inf_pr_unscaled <= s.constr_viol_tol.max(1e-2 * s.acceptable_tol.sqrt());
        acceptable_count = if acceptable { acceptable_count + 1 } else { 0 };
        if acceptable_count >= s.acceptable_iter {
            return finish(
                &mut p,
                Status::SolvedToAcceptableLevel,
                iter,
                &x,
                &c,
                f,
                &lam,
                &zl,
                &zu,
                r,
            );
        }
        if iter >= s.max_iter {
            return finish(
                &mut p,
                Status::MaxIterations,
                iter,
                &x,
                &c,
                f,
                &lam,
                &zl,
                &zu,
                r,
            );
        }
        if t0.elapsed().as_secs_f64() >= s.max_time {
            return finish(&mut p, Status::MaxTime, iter, &x, &c, f, &lam, &zl, &zu, r);
        }
        iter += 1;

        // --- QP data.
        let mut delta = 0.0;
        let mut rho_aug = 0.0;
        // Dual-converged but not primal: a feasibility step, the QP without
        // the objective's gradient, i.e. the correction of least P-norm
        // onto the linearised constraints (the second-order correction of
        // N&W §18.3 taken at the current point), keeping the multipliers.
        // Along a flat valley of the optimum (wing_drag_min: a singular
        // reduced Hessian, δ ≈ 1e-8) the plain steps stay long (|∇L|/δ ≈
        // 0.1 at |∇L| ≈ 1e-9), and their second-order constraint error held
        // inf_pr at 1e-6 for 80 iterations.
        let feasibility_step = s.feasibility_steps
            && r.inf_du / r.s_d <= s.tol
            && r.compl / r.s_d <= s.tol
            && r.inf_pr > s.tol;
        if feasibility_step {
            gq.iter_mut().for_each(|v| *v = 0.0);
        } else {
            gq.copy_from_slice(&g);
        }
        // The family this iteration's QP uses: the exact pattern's unless
        // the convexified Hessian's wider one is needed.
        let mut cur = 0;
        match (s.hessian, &mut bfgs) {
            (HessianMode::Exact, _) => {
                let fam = &mut fams[0];
                p.hessian(&x, 1.0, &lam, &mut fam.hvals);
                fam.qp.set_hessian(&fam.hvals, 0.0);
                // Regularisation time, less the convexified Hessian's
                // evaluation (counted with the derivatives).
                let t = Instant::now();
                let mut t_hessian = 0.0;
                let aug_vals = match fam.aug.as_mut() {
                    Some(a) => {
                        predict_active(
                            &c,
                            &gl,
                            &gu,
                            &lam,
                            &x,
                            &xl,
                            &xu,
                            &zl,
                            &zu,
                            s.active_tol,
                            &mut active_rows,
                            &mut target,
                            &mut active_bounds,
                            &mut bound_target,
                        );
                        if a.assemble(&jac, &active_rows, &active_bounds) {
                            Some(&a.values[..])
                        } else {
                            None
                        }
                    }
                    None => None,
                };
                let aug_vals_some = aug_vals.is_some();
                // Near feasibility the fallback is the inertia-style shift
                // (regularise.rs, step 3b) rather than the projection below.
                let near = r.inf_pr_unscaled < s.shift_below_violation;
                let rho_now = RhoParams {
                    fallback_max: s.aug_fallback_max_rho || near,
                    ..rho_params
                };
                let mut found = match fam.reg.as_mut() {
                    Some(reg) => reg.find(fam.qp.p_upper().2, aug_vals, rho_now),
                    None => None,
                };
                // Fallback: when the exact Hessian is not convex on the null
                // space of the active constraints even with the augmentation
                // (far from a solution, with poor multipliers), a shift δI
                // would have to exceed the most negative curvature and would
                // damp every direction alike (δ ≈ 1e4–1e6 on B2). Instead use
                // the problem's structure-preserving convexification
                // (Verschueren et al. 2017; `Nlp::hessian_values_convexified`)
                // plus the same augmentation: near a solution satisfying the
                // second-order sufficient conditions the exact Hessian passes
                // and the local convergence is that of exact SQP.
                if s.hessian_fallback_convexified
                    && !near
                    && matches!(found, Some((_, dl)) if dl > 0.0)
                {
                    if let Some((rows, cols)) = &convexified_pattern {
                        if fams.len() == 1 {
                            if let Some(wide) = QpFamily::new(&data, rows.clone(), cols.clone(), &s)
                            {
                                fams.push(wide);
                            }
                        }
                        cur = fams.len() - 1;
                    }
                    // The convexified values need their own pattern's family
                    // (if it could not be built, no projection).
                    if convexified_pattern.is_none() || cur == 1 {
                        // One δ, ρ history whichever family searches.
                        let memory = fams[0].reg.as_ref().map(|r| r.memory());
                        let fam = &mut fams[cur];
                        if let (Some(reg), Some(mem)) = (fam.reg.as_mut(), memory) {
                            reg.set_memory(mem);
                        }
                        let th = Instant::now();
                        let convexified = p.hessian_convexified(&x, 1.0, &lam, &mut fam.hvals);
                        t_hessian += th.elapsed().as_secs_f64();
                        if convexified {
                            fam.qp.set_hessian(&fam.hvals, 0.0);
                            let av = match fam.aug.as_mut() {
                                Some(a) if aug_vals_some => {
                                    a.assemble(&jac, &active_rows, &active_bounds);
                                    Some(&a.values[..])
                                }
                                _ => None,
                            };
                            if let Some(reg) = fam.reg.as_mut() {
                                found = reg.find(fam.qp.p_upper().2, av, rho_params);
                            }
                        } else {
                            cur = 0;
                        }
                    }
                }
                if cur > 0 {
                    let memory = fams[cur].reg.as_ref().map(|r| r.memory());
                    if let (Some(reg), Some(mem)) = (fams[0].reg.as_mut(), memory) {
                        reg.set_memory(mem);
                    }
                }
                p.stats.time_regularisation += t.elapsed().as_secs_f64() - t_hessian;
                match found {
                    Some((r_aug, dl)) => {
                        rho_aug = r_aug;
                        delta = dl;
                    }
                    None => {
                        return finish(
                            &mut p,
                            Status::NumericalError,
                            iter,
                            &x,
                            &c,
                            f,
                            &lam,
                            &zl,
                            &zu,
                            r,
                        )
                    }
                }
                let fam = &mut fams[cur];
                // The term is ½ρ‖c_A − t_A + J_A d‖² (t: the targeted
                // side) and its bound analogue: zero with zero gradient on
                // the linearised active set, so the QP multipliers are those
                // of the unaugmented QP. (With ½ρ‖J_A d‖² alone they carry
                // −ρ J_A d = ρ (c_A − t_A), which near a solution with
                // ρ ≈ 1e5 left a dual-infeasibility floor of 3e-8 on B2
                // Radau 60×3.) d = 0 stays a fixed point at KKT points.
                if rho_aug > 0.0 {
                    if let Some(a) = fam.aug.as_ref() {
                        fam.qp.add_scaled(&a.values, rho_aug);
                        if s.aug_linear_term {
                            // Inequalities and bounds only on request:
                            // a predicted-active row that the QP leaves
                            // inactive would make d = 0 a fixed point away
                            // from KKT points (B1 Radau 40×3 stalled at
                            // inf_du 3e-6).
                            let all = s.aug_linear_inequalities;
                            for j in 0..m {
                                let eq = gl[j] == gu[j];
                                target[j] = if eq || all { c[j] - target[j] } else { 0.0 };
                            }
                            for i in 0..n {
                                bound_target[i] = if all { x[i] - bound_target[i] } else { 0.0 };
                            }
                            a.add_linear_term(
                                &jr,
                                &jc,
                                &jac,
                                &active_rows,
                                &target,
                                &active_bounds,
                                &bound_target,
                                rho_aug,
                                &mut gq,
                            );
                        }
                    }
                }
                fam.qp.add_diagonal(delta);
            }
            (HessianMode::Bfgs, Some(b)) => {
                let fam = &mut fams[0];
                b.pack_lower(&mut fam.hvals);
                fam.qp.set_hessian(&fam.hvals, 0.0);
            }
            (HessianMode::Bfgs, None) => unreachable!("BFGS mode has its matrix"),
        }
        let QpFamily {
            hess_rows: hr,
            hess_cols: hc,
            hvals,
            extra,
            qp,
            eqp,
            ..
        } = &mut fams[cur];
        qp.set_gradient(&gq, 0.0);
        qp.set_jacobian(&jac);
        qp.set_constant(&c, &x);

        // --- Plain QP, or elastic QP when inconsistent.
        let mut qp_iters = 0;
        if !elastic {
            match solve_qp(qp, &mut p.stats, s.qp_working_set) {
                // Huge multipliers mean nearly inconsistent linearised
                // constraints: treat as inconsistent (as SNOPT does).
                QpStatus::Solved if norm_inf(&qp.lambda) <= s.elastic_lambda_max => {}
                // A failed plain QP (Clarabel stalls on nearly degenerate
                // data) gets the elastic QP, which always has a strictly
                // feasible start and refines its KKT solves.
                QpStatus::Solved | QpStatus::Infeasible | QpStatus::Failed => {
                    elastic = true;
                    mu_saved = mu;
                    rho = rho.max(10.0 * norm_inf(&lam)).min(s.elastic_penalty_max);
                }
            }
            qp_iters += qp.iterations;
        }
        let viol0 = l1_violation(&c, &gl, &gu);
        let mut used_elastic = false;
        if elastic {
            p.stats.n_elastic += 1;
            // The elastic QP (rare, degenerate or inconsistent
            // linearisations) always refines its KKT solves: without it HS013
            // stalls at f = 0.9989 instead of 1.
            let e = eqp.get_or_insert_with(|| {
                Qp::new(
                    &data.pattern(hr, hc, extra),
                    true,
                    s.qp_max_iter,
                    s.qp_tol,
                    true,
                    s.qp_equilibrate,
                )
            });
            e.copy_hessian_from(qp);
            e.set_jacobian(&jac);
            e.set_constant(&c, &x);
            loop {
                e.set_gradient(&gq, rho);
                let st = solve_qp(e, &mut p.stats, s.qp_working_set);
                qp_iters += e.iterations;
                if st != QpStatus::Solved {
                    let mut sol = finish(
                        &mut p,
                        Status::NumericalError,
                        iter,
                        &x,
                        &c,
                        f,
                        &lam,
                        &zl,
                        &zu,
                        r,
                    );
                    sol.message = Some(format!(
                        "the QP subproblem failed (Clarabel: {})",
                        e.last_status
                    ));
                    return sol;
                }
                if e.max_slack() <= s.constr_viol_tol {
                    // Linearisation consistent again: back to the plain QP.
                    elastic = false;
                    mu = mu_saved;
                    break;
                }
                jac_times(&jr, &jc, &jac, &e.d, &mut jd);
                for j in 0..m {
                    clin[j] = c[j] + jd[j];
                }
                // Stationary for the elastic problem: no step, or neither
                // the linearised violation nor the objective model decreases.
                let reduction = viol0 - l1_violation(&clin, &gl, &gu);
                let xmax = norm_inf(&x).max(1.0);
                let stationary = norm_inf(&e.d) <= 10.0 * s.tol * xmax
                    || (reduction <= s.tol * viol0.max(1.0)
                        && dot(&g, &e.d) >= -s.tol * f.abs().max(1.0));
                if !stationary {
                    break;
                }
                if rho * s.elastic_penalty_growth > s.elastic_penalty_max {
                    return finish(
                        &mut p,
                        Status::Infeasible,
                        iter,
                        &x,
                        &c,
                        f,
                        &lam,
                        &zl,
                        &zu,
                        r,
                    );
                }
                rho *= s.elastic_penalty_growth;
            }
            used_elastic = true;
            d.copy_from_slice(&e.d);
            lam_hat.copy_from_slice(&e.lambda);
            zl_hat.copy_from_slice(&e.z_lower);
            zu_hat.copy_from_slice(&e.z_upper);
        } else {
            d.copy_from_slice(&qp.d);
            lam_hat.copy_from_slice(&qp.lambda);
            zl_hat.copy_from_slice(&qp.z_lower);
            zu_hat.copy_from_slice(&qp.z_upper);
        }
        if feasibility_step {
            // The QP had no objective: its multipliers are not the NLP's.
            lam_hat.copy_from_slice(&lam);
            zl_hat.copy_from_slice(&zl);
            zu_hat.copy_from_slice(&zu);
        }

        // --- Merit penalty and directional derivative.
        jac_times(&jr, &jc, &jac, &d, &mut jd);
        for j in 0..m {
            clin[j] = c[j] + jd[j];
        }
        let viol_lin = l1_violation(&clin, &gl, &gu);
        let gd = dot(&g, &d);
        let dhd = (sym_quad(&hr, &hc, &hvals, &d) + delta * dot(&d, &d)).max(0.0);
        let merit_mu = if used_elastic {
            rho
        } else {
            let reduction = viol0 - viol_lin;
            if reduction > 1e-14 * viol0.max(1.0) {
                let req = (gd + 0.5 * dhd) / ((1.0 - s.penalty_rho) * reduction);
                if mu < req {
                    mu = (1.1 * req).max(mu);
                }
            }
            mu
        };
        let ddir = gd - merit_mu * (viol0 - viol_lin);
        let phi0 = f + merit_mu * viol0;
        // Nonmonotone reference (Grippo, Lampariello & Lucidi 1986): the
        // largest merit, at the current μ, over the last iterates. This lets
        // the iteration through Maratos-type stalls that SOC alone misses.
        let phi_ref = history
            .iter()
            .map(|&(fh, vh): &(f64, f64)| fh + merit_mu * vh)
            .fold(phi0, f64::max);
        // ... and only for small violations (IPOPT's θ_min rule:
        // 1e-4 max(1, θ_0)), so that it never buys objective decrease with
        // infeasibility far from the feasible set.
        let viol_cap = viol0.max(1e-4 * viol_start.max(1.0));

        // --- Line search with second-order correction: the filter
        // (plain QP steps), else the ℓ1 merit function; the merit search is
        // also the filter's fallback when α falls below α_min (where IPOPT
        // would enter its restoration phase).
        let mut filter_mode = s.line_search == LineSearch::Filter && !used_elastic;
        let filter_alpha_min = filter.alpha_min(gd, viol0).max(s.min_step);
        // A direction with D ≈ 0 is a converged step: accept it.
        let converged_dir = ddir > -1e-16 * phi0.abs().max(1.0);
        let mut alpha = 1.0;
        let mut trials = 0;
        let mut soc_used = false;
        let mut verdict = Verdict::Reject;
        let mut f_trial;
        let accepted = loop {
            trials += 1;
            for i in 0..n {
                x_trial[i] = (x[i] + alpha * d[i]).clamp(xl[i], xu[i]);
            }
            f_trial = p.objective(&x_trial);
            p.constraints(&x_trial, &mut c_trial);
            let viol_trial = l1_violation(&c_trial, &gl, &gu);
            let phi = f_trial + merit_mu * viol_trial;
            let ok = if !phi.is_finite() {
                false
            } else if converged_dir {
                true
            } else if filter_mode {
                verdict = filter.test(viol0, f, viol_trial, f_trial, alpha, gd, s.armijo);
                verdict != Verdict::Reject
            } else {
                phi <= phi0 + s.armijo * alpha * ddir
                    || (viol_trial <= viol_cap && phi <= phi_ref + s.armijo * alpha * ddir)
            };
            if ok {
                break true;
            }
            // SOC only where the Maratos effect shows: the full step made the
            // constraint violation worse (N&W §18.3; W&B 2006 §2.4).
            if alpha == 1.0 && s.second_order_correction && phi.is_finite() && viol_trial > viol0 {
                for j in 0..m {
                    clin[j] = c_trial[j] - jd[j];
                }
                let active_qp = match (used_elastic, eqp.as_mut()) {
                    (true, Some(e)) => e,
                    _ => &mut *qp,
                };
                active_qp.set_constant(&clin, &x);
                // The correction differs from the QP just solved only in
                // the constants: it is the equality-constrained QP on that
                // QP's working set (Nocedal & Wright §18.3), one LDLᵀ, taken
                // as it is; the line search judges it. (Solving the whole
                // QP again by Clarabel cost 0.6 s of 4.4 on the coupled
                // Explorer study.) Without the working-set QPs, or if that
                // KKT matrix is singular, Clarabel solves the QP.
                let on_working_set = s.qp_working_set && {
                    let t = Instant::now();
                    let ok = active_qp.solve_as_is_on_working_set();
                    p.stats.time_qp += t.elapsed().as_secs_f64();
                    ok
                };
                let st = if on_working_set {
                    QpStatus::Solved
                } else {
                    let st = solve_qp(active_qp, &mut p.stats, false);
                    qp_iters += active_qp.iterations;
                    st
                };
                if st == QpStatus::Solved {
                    let mut xs = std::mem::take(&mut x_trial);
                    for i in 0..n {
                        xs[i] = (x[i] + active_qp.d[i]).clamp(xl[i], xu[i]);
                    }
                    let fs = p.objective(&xs);
                    let mut cs = std::mem::take(&mut c_trial);
                    p.constraints(&xs, &mut cs);
                    let viol_s = l1_violation(&cs, &gl, &gu);
                    let phis = fs + merit_mu * viol_s;
                    x_trial = xs;
                    c_trial = cs;
                    let ok = phis.is_finite()
                        && if filter_mode {
                            verdict = filter.test(viol0, f, viol_s, fs, 1.0, gd, s.armijo);
                            verdict != Verdict::Reject
                        } else {
                            phis <= phi0 + s.armijo * ddir
                                || (viol_s <= viol_cap && phis <= phi_ref + s.armijo * ddir)
                        };
                    if ok {
                        f_trial = fs;
                        soc_used = true;
                        p.stats.n_soc_accepted += 1;
                        break true;
                    }
                }
            }
            alpha *= s.backtrack;
            if filter_mode && alpha < filter_alpha_min {
                // The filter cannot accept a step along d: fall back to the
                // merit function for this iteration.
                filter_mode = false;
                alpha = 1.0;
                continue;
            }
            if alpha < s.min_step {
                break false;
            }
        };
        if !accepted {
            if let (Some(b), false) = (bfgs.as_mut(), bfgs_restarted) {
                // A poor quasi-Newton model: restart it once from B = I.
                b.reset();
                bfgs_restarted = true;
                continue;
            }
            let status = if r.error <= s.acceptable_tol {
                Status::SolvedToAcceptableLevel
            } else {
                Status::LineSearchFailed
            };
            return finish(&mut p, status, iter, &x, &c, f, &lam, &zl, &zu, r);
        }
        bfgs_restarted = false;
        if s.line_search == LineSearch::Filter {
            if !filter_mode {
                // Merit (fallback or elastic) step: remember the point left,
                // and start afresh if the new one is dominated (IPOPT resets
                // its filter after restoration in the same spirit).
                filter.augment(viol0, f);
                if !filter.acceptable(l1_violation(&c_trial, &gl, &gu), f_trial) {
                    filter.clear();
                }
            } else if verdict == Verdict::HType {
                filter.augment(viol0, f);
            }
        }

        // --- Accept the step.
        let alpha_mult = if soc_used || s.full_multiplier_step {
            1.0
        } else {
            alpha
        };
        x_old.copy_from_slice(&x);
        g_old.copy_from_slice(&g);
        jac_old.copy_from_slice(&jac);
        if s.nonmonotone_memory > 0 {
            if history.len() == s.nonmonotone_memory {
                history.remove(0);
            }
            history.push((f, viol0));
        }
        x.copy_from_slice(&x_trial);
        c.copy_from_slice(&c_trial);
        f = f_trial;
        for j in 0..m {
            lam[j] += alpha_mult * (lam_hat[j] - lam[j]);
        }
        for i in 0..n {
            zl[i] += alpha_mult * (zl_hat[i] - zl[i]);
            zu[i] += alpha_mult * (zu_hat[i] - zu[i]);
        }
        p.gradient(&x, &mut g);
        p.jacobian(&x, &mut jac);
        if !(all_finite(&g) && all_finite(&jac)) {
            return finish(
                &mut p,
                Status::EvaluationError,
                iter,
                &x,
                &c,
                f,
                &lam,
                &zl,
                &zu,
                r,
            );
        }
        if let Some(b) = bfgs.as_mut() {
            // y = ∇L(x+, λ+) − ∇L(x, λ+)
            grad_lagrangian(&jr, &jc, &jac, &g, &lam, &mut ybuf);
            grad_lagrangian(&jr, &jc, &jac_old, &g_old, &lam, &mut gradl);
            for i in 0..n {
                ybuf[i] -= gradl[i];
                sbuf[i] = x[i] - x_old[i];
            }
            b.update(&sbuf, &ybuf);
        }
        if elastic && l1_violation(&c, &gl, &gu) <= s.constr_viol_tol {
            elastic = false;
            mu = mu_saved;
        }
        for i in 0..n {
            sbuf[i] = x[i] - x_old[i];
        }
        info.step_norm = norm_inf(&sbuf);
        info.delta = delta;
        info.rho_aug = rho_aug;
        info.alpha = if soc_used { 1.0 } else { alpha };
        info.qp_iterations = qp_iters;
        // The QP that gave the step (elastic QPs try their working set too).
        let fam = &fams[cur];
        info.qp_working_set = match (used_elastic, fam.eqp.as_ref()) {
            (true, Some(e)) => e.on_working_set,
            _ => fam.qp.on_working_set,
        };
        info.feasibility = feasibility_step;
        info.ls_trials = trials;
        info.soc = soc_used;
        info.elastic = used_elastic;
    }
}

/// Unscales the iterate into a [`Solution`].
#[allow(clippy::too_many_arguments)]
fn finish(
    p: &mut Scaled,
    status: Status,
    iterations: usize,
    xs: &[f64],
    cs: &[f64],
    fs: f64,
    lam: &[f64],
    zl: &[f64],
    zu: &[f64],
    r: Kkt,
) -> Solution {
    let (n, m) = (p.n, p.m);
    let mut x = vec![0.0; n];
    p.to_unscaled(xs, &mut x);
    let constraints: Vec<f64> = (0..m).map(|j| cs[j] / p.sc[j]).collect();
    let lambda: Vec<f64> = (0..m).map(|j| lam[j] * p.sc[j] / p.sf).collect();
    let z_lower: Vec<f64> = (0..n).map(|i| zl[i] / (p.dx[i] * p.sf)).collect();
    let z_upper: Vec<f64> = (0..n).map(|i| zu[i] / (p.dx[i] * p.sf)).collect();
    Solution {
        status,
        x,
        lambda,
        z_lower,
        z_upper,
        constraints,
        objective: fs / p.sf,
        iterations,
        constraint_violation: r.inf_pr_unscaled,
        inf_du: r.inf_du_unscaled,
        kkt_error: r.error,
        message: None,
        stats: p.stats.clone(),
    }
}
