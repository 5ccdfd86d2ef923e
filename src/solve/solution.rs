//! The outcome of a solve: a [`Solution`] (a [`Status`], never an error, the last
//! iterate and its multipliers) and, apart from it, an [`Info`]: how the solve went
//! (iterations, final residuals, evaluation counts and timings).

use super::nlp::Nlp;

/// How the solve ended. The iterate in [`Solution`] is always the last one.
/// Serialised as its name (`"Solved"`, `"MaxIterations"`, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Status {
    /// The scaled KKT conditions hold to `tol` (and the unscaled ones to
    /// `constr_viol_tol`, `dual_tol`, `compl_tol`).
    Solved,
    /// The KKT conditions hold to `acceptable_tol` only (for
    /// `acceptable_iter` iterations, or when no further progress was
    /// possible).
    SolvedToAcceptableLevel,
    /// `max_iter` reached.
    MaxIterations,
    /// `max_time` reached.
    MaxTime,
    /// The iterate grew beyond `diverging_iterates_tol` (largest |x| of the
    /// scaled variables): the problem looks unbounded (IPOPT's
    /// `Diverging_Iterates`).
    DivergingIterates,
    /// The iterate is a stationary point of the constraint violation with
    /// the largest elastic penalty: the constraints look inconsistent.
    Infeasible,
    /// The line search could not reduce the merit function.
    LineSearchFailed,
    /// A function value or derivative was not finite (at the starting point
    /// or at an accepted step); the solution's message names it.
    EvaluationError,
    /// The QP solver or the Hessian regularisation failed.
    NumericalError,
    /// The problem data are inconsistent (pattern out of range, bounds
    /// crossed, wrong warm-start length): see [`Solution::message`].
    InvalidProblem,
}

impl Status {
    /// `Solved` or `SolvedToAcceptableLevel`.
    pub fn is_success(&self) -> bool {
        matches!(self, Status::Solved | Status::SolvedToAcceptableLevel)
    }
}

/// How a solve went: iterations, the final residuals, evaluation counts and times
/// (seconds). The counts and times run during the solve; the rest is set at its end.
#[derive(Debug, Clone, Default)]
pub struct Info {
    /// Iterations taken.
    pub iterations: usize,
    /// Largest unscaled violation of a constraint or bound at the last iterate.
    pub constraint_violation: f64,
    /// Unscaled dual infeasibility `‖∇f + Jᵀλ − z_L + z_U‖∞` at the last iterate.
    pub inf_du: f64,
    /// Final scaled KKT error.
    pub kkt_error: f64,
    /// Objective evaluations.
    pub n_obj: usize,
    /// Gradient evaluations.
    pub n_grad: usize,
    /// Constraint evaluations.
    pub n_con: usize,
    /// Jacobian evaluations.
    pub n_jac: usize,
    /// Hessian evaluations.
    pub n_hess: usize,
    /// Time spent in the problem's callbacks.
    pub time_derivatives: f64,
    /// Time spent in QP solves (incl. setup); for the interior-point
    /// method, in the solves with its factored KKT matrix.
    pub time_qp: f64,
    /// Time spent in Hessian regularisation (sparse Cholesky trials); for
    /// the interior-point method, in assembling and factoring its KKT
    /// matrix (with the inertia correction's trials).
    pub time_regularisation: f64,
    /// Total wall time.
    pub time_total: f64,
    /// Interior-point iterations summed over all QPs.
    pub qp_iterations: usize,
    /// Number of QPs solved.
    pub n_qp: usize,
    /// Of those, solved on the previous QP's working set (no Clarabel).
    pub n_qp_working_set: usize,
    /// Second-order corrections accepted.
    pub n_soc_accepted: usize,
    /// Iterations spent in elastic mode.
    pub n_elastic: usize,
    /// Iterates whose multipliers were polished (`polish.rs`).
    pub polished: usize,
    /// When the first method handed the problem over to the other
    /// (`method_fallback`): the first method's status and iterations (included in
    /// `iterations`).
    pub handed_over: Option<(Status, usize)>,
    /// The method whose solution this is (`Sqp` or `Ipm`).
    pub method: super::settings::Method,
}

/// One line for people: iterations, final residuals, QP work, time split and the
/// step kinds, e.g. `12 iterations, inf_pr 5.0e-14, inf_du 1.0e-12, 14 QPs / 96 IP
/// iterations, total 0.012 s (QP 0.008 s, convexification 0.001 s, callbacks 0.002 s),
/// 0 elastic, 1 SOC`.
impl std::fmt::Display for Info {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} iterations, inf_pr {:.1e}, inf_du {:.1e}, {} QPs / {} IP iterations, \
             total {:.3} s (QP {:.3} s, convexification {:.3} s, callbacks {:.3} s), \
             {} elastic, {} SOC",
            self.iterations,
            self.constraint_violation,
            self.inf_du,
            self.n_qp,
            self.qp_iterations,
            self.time_total,
            self.time_qp,
            self.time_regularisation,
            self.time_derivatives,
            self.n_elastic,
            self.n_soc_accepted
        )
    }
}

/// The result of [`crate::solve::Sqp::solve`].
#[derive(Debug, Clone)]
pub struct Solution {
    /// How the solve ended.
    pub status: Status,
    /// Last iterate.
    pub x: Vec<f64>,
    /// Constraint multipliers (`∇f + Jᵀλ − z_L + z_U = 0`).
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers (≥ 0).
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers (≥ 0).
    pub z_upper: Vec<f64>,
    /// Constraint values at `x`.
    pub constraints: Vec<f64>,
    /// Objective at `x`.
    pub objective: f64,
    /// Why the problem was rejected, for [`Status::InvalidProblem`].
    pub message: Option<String>,
    /// How the solve went: iterations, residuals, counts and timings.
    pub info: Info,
}

impl Solution {
    /// Constraints and bounds violated at `x` by more than `constr_viol_tol`
    /// style threshold `tol`, as `(name, violation)`, largest first.
    pub fn violated_constraints_with_tol(&self, nlp: &dyn Nlp, tol: f64) -> Vec<(String, f64)> {
        let (n, m) = (nlp.n(), nlp.m());
        let mut out = Vec::new();
        if m == self.constraints.len() {
            let mut gl = vec![0.0; m];
            let mut gu = vec![0.0; m];
            nlp.constraint_bounds(&mut gl, &mut gu);
            for j in 0..m {
                let v = violation(self.constraints[j], gl[j], gu[j]);
                if v > tol {
                    out.push((nlp.constraint_name(j), v));
                }
            }
        }
        if n == self.x.len() {
            let mut xl = vec![0.0; n];
            let mut xu = vec![0.0; n];
            nlp.variable_bounds(&mut xl, &mut xu);
            for i in 0..n {
                let v = violation(self.x[i], xl[i], xu[i]);
                if v > tol {
                    out.push((format!("bound on {}", nlp.variable_name(i)), v));
                }
            }
        }
        out.sort_by(|a, b| b.1.total_cmp(&a.1));
        out
    }

    /// Constraints and bounds violated at `x` by more than 1e-6 (absolute),
    /// as `(name, violation)`, largest first: what a caller prints when the
    /// status is [`Status::Infeasible`].
    pub fn violated_constraints(&self, nlp: &dyn Nlp) -> Vec<(String, f64)> {
        self.violated_constraints_with_tol(nlp, 1e-6)
    }
}

/// Violation of `lo <= v <= hi` (0 when satisfied).
pub(crate) fn violation(v: f64, lo: f64, hi: f64) -> f64 {
    (lo - v).max(0.0) + (v - hi).max(0.0)
}
