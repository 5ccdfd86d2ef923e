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

mod accept;
mod line_search;
mod memory;
mod residuals;
pub(crate) mod setup;
mod subproblem;
pub use subproblem::set_single_threaded;

use super::iterate::{finish, Iterate};
use super::kkt::Kkt;
use super::log::{header, IterationInfo};
use super::nlp::Nlp;
use super::settings::{Method, PrintLevel, SettingsError, SqpSettings};
use super::solution::{Solution, Status};
use memory::{Memory, Penalties};
pub(crate) use residuals::termination;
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

    /// Sends `line` to the log sink when the print level asks for `level`.
    pub(crate) fn emit(&mut self, level: PrintLevel, line: &str) {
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
        let method = self.resolve(start);
        let mut sol = self.run_method(method, nlp, start, t0);
        sol.info.method = method;
        let mut sol = self.hand_over(method, nlp, start, t0, sol);
        sol.info.time_total = t0.elapsed().as_secs_f64();
        debug_assert!(
            sol.x.len() == n && sol.lambda.len() == m || sol.status == Status::InvalidProblem
        );
        let summary = format!(
            "{}: {:?} after {} iterations, objective {:.10e}, inf_pr {:.2e}, inf_du {:.2e}, {:.3} s",
            sol.info.method.label(),
            sol.status, sol.info.iterations, sol.objective, sol.info.constraint_violation, sol.info.inf_du,
            sol.info.time_total
        );
        self.emit(PrintLevel::Summary, &summary);
        sol
    }
}

impl Sqp {
    /// The method `method = auto` picks: the SQP from a start with
    /// multipliers (an earlier solution of the same problem, where it
    /// converges in a few steps), the interior-point method otherwise.
    fn resolve(&self, start: &WarmStart) -> Method {
        match self.settings.method {
            Method::Auto if start.lambda.is_some() => Method::Sqp,
            Method::Auto => Method::Ipm,
            m => m,
        }
    }

    /// One solve by `method` (`Sqp` or `Ipm`).
    fn run_method(
        &mut self,
        method: Method,
        nlp: &mut dyn Nlp,
        start: &WarmStart,
        t0: Instant,
    ) -> Solution {
        match method {
            Method::Ipm => super::ipm::run(self, nlp, start, t0),
            _ => run(self, nlp, start, t0),
        }
    }

    /// After a solve that ended on a failure the other method may survive
    /// (a QP or the regularisation failed, the line search or the elastic
    /// mode got stuck, the iterations ran out), the other method solves the
    /// problem from the same start (`method_fallback`). Its solution is
    /// returned when it succeeds, the first one otherwise; the log says so.
    fn hand_over(
        &mut self,
        first: Method,
        nlp: &mut dyn Nlp,
        start: &WarmStart,
        t0: Instant,
        sol: Solution,
    ) -> Solution {
        let recoverable = matches!(
            sol.status,
            Status::NumericalError
                | Status::LineSearchFailed
                | Status::Infeasible
                | Status::MaxIterations
        );
        if !(self.settings.method_fallback && recoverable)
            || t0.elapsed().as_secs_f64() >= self.settings.max_time
        {
            return sol;
        }
        let second = match first {
            Method::Ipm => Method::Sqp,
            _ => Method::Ipm,
        };
        let (status, iterations) = (sol.status, sol.info.iterations);
        let why = sol
            .message
            .as_deref()
            .map(|m| format!(" ({m})"))
            .unwrap_or_default();
        self.emit(
            PrintLevel::Summary,
            &format!(
                "{}: {status:?} after {iterations} iterations{why}; the {} solves from the same start",
                first.label(),
                second.label()
            ),
        );
        let mut other = self.run_method(second, nlp, start, t0);
        other.info.handed_over = Some((status, iterations));
        other.info.iterations += iterations;
        if other.status.is_success() {
            other.info.method = second;
            other
        } else {
            self.emit(
                PrintLevel::Summary,
                &format!(
                    "{}: {:?} as well; the {}'s last iterate is kept",
                    second.label(),
                    other.status,
                    first.label()
                ),
            );
            sol
        }
    }
}

/// The iteration: named steps over the iterate, each in its own module.
fn run(sqp: &mut Sqp, nlp: &mut dyn Nlp, start: &WarmStart, t0: Instant) -> Solution {
    let s = sqp.settings.clone();
    let (mut p, b, mut it) = match setup::start(nlp, start, &s) {
        Ok(v) => v,
        Err(sol) => return *sol,
    };
    let Some(mut mem) = Memory::new(&p, &b, &it, &s) else {
        return finish(&mut p, Status::NumericalError, 0, &it, Kkt::default());
    };
    if !it.finite() {
        return finish(&mut p, Status::EvaluationError, 0, &it, Kkt::default());
    }
    sqp.emit(PrintLevel::Iterations, &header());
    let mut iter = 0usize;
    loop {
        let r = residuals::residuals(&mut p, &b, &mut it, &mut mem.work.gradl, &s);
        sqp.log(&mut mem.info, iter, &it, p.sf, &r, &mem.pen);
        if let Some(status) = termination(&r, &it.x, iter, &mut mem.acceptable_count, &s, t0) {
            return finish(&mut p, status, iter, &it, r);
        }
        iter += 1;
        let mut st = match subproblem::step(&mut p, &b, &it, &mut mem, &s, &r) {
            Ok(st) => st,
            Err(failure) => {
                let mut sol = finish(&mut p, failure.status, iter, &it, r);
                sol.message = failure.message;
                return sol;
            }
        };
        let Some(trial) = line_search::line_search(&mut p, &b, &it, &mut mem, &s, &mut st) else {
            if let (Some(bfgs), false) = (mem.bfgs.as_mut(), mem.bfgs_restarted) {
                // A poor quasi-Newton model: restart it once from B = I.
                bfgs.reset();
                mem.bfgs_restarted = true;
                continue;
            }
            let status = if r.error <= s.acceptable_tol {
                Status::SolvedToAcceptableLevel
            } else {
                Status::LineSearchFailed
            };
            return finish(&mut p, status, iter, &it, r);
        };
        mem.bfgs_restarted = false;
        if !accept::accept(&mut p, &b, &mut it, &mut mem, &s, &st, &trial) {
            return finish(&mut p, Status::EvaluationError, iter, &it, r);
        }
    }
}

impl Sqp {
    /// Logs the iterate's line and hands its data to the callback.
    fn log(
        &mut self,
        info: &mut IterationInfo,
        iter: usize,
        it: &Iterate,
        sf: f64,
        r: &Kkt,
        pen: &Penalties,
    ) {
        info.iter = iter;
        info.objective = it.f / sf;
        info.inf_pr = r.inf_pr_unscaled;
        info.inf_du = r.inf_du;
        info.penalty = if pen.elastic { pen.rho } else { pen.mu };
        self.report(info);
    }

    /// Logs an iteration's line and hands its data to the callback.
    pub(crate) fn report(&mut self, info: &IterationInfo) {
        let line = info.line();
        self.emit(PrintLevel::Iterations, &line);
        if let Some(cb) = self.iter_callback.as_mut() {
            cb(info);
        }
    }
}
