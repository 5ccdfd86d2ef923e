//! The iteration log, laid out like IPOPT's so that its readers feel at
//! home: iteration, objective, primal and dual infeasibility, merit penalty,
//! step norm, regularisation, step length, QP iterations and flags.

/// One line of the log.
#[derive(Debug, Clone, Copy)]
pub struct IterationInfo {
    /// Iteration number.
    pub iter: usize,
    /// Unscaled objective.
    pub objective: f64,
    /// Unscaled max constraint/bound violation.
    pub inf_pr: f64,
    /// Scaled dual infeasibility.
    pub inf_du: f64,
    /// ℓ1 merit penalty μ (scaled problem).
    pub penalty: f64,
    /// `‖d‖∞` of the step that led here (scaled variables).
    pub step_norm: f64,
    /// Hessian shift δ used for that step.
    pub delta: f64,
    /// Augmented-Lagrangian weight ρ of the convexification for that step.
    pub rho_aug: f64,
    /// Step length α of that step.
    pub alpha: f64,
    /// QP interior-point iterations of that step.
    pub qp_iterations: usize,
    /// That step's QP was solved on the previous QP's working set, without
    /// Clarabel (`ws` in the `qp` column).
    pub qp_working_set: bool,
    /// Backtracking trials of that step.
    pub ls_trials: usize,
    /// The step was a second-order correction.
    pub soc: bool,
    /// The step came from the elastic QP.
    pub elastic: bool,
    /// The step was a feasibility step (no objective; flag `f`).
    pub feasibility: bool,
}

/// The column header.
pub fn header() -> String {
    format!(
        "{:>4}  {:>14}  {:>8}  {:>8}  {:>8}  {:>8}  {:>6}  {:>6}  {:>9}  {:>4}  {:>3}",
        "iter",
        "objective",
        "inf_pr",
        "inf_du",
        "penalty",
        "||d||",
        "lg(rg)",
        "lg(ra)",
        "alpha",
        "qp",
        "ls"
    )
}

impl IterationInfo {
    /// The formatted line.
    pub fn line(&self) -> String {
        let rg = if self.delta > 0.0 {
            format!("{:6.1}", self.delta.log10())
        } else {
            format!("{:>6}", "-")
        };
        let ra = if self.rho_aug > 0.0 {
            format!("{:6.1}", self.rho_aug.log10())
        } else {
            format!("{:>6}", "-")
        };
        let flag = match (self.soc, self.elastic, self.feasibility) {
            (true, _, _) => "s",
            (false, true, _) => "e",
            (false, false, true) => "f",
            _ => " ",
        };
        let qp = if self.qp_working_set && self.qp_iterations == 0 {
            "ws".to_string()
        } else {
            self.qp_iterations.to_string()
        };
        format!(
            "{:>4}  {:>14.7e}  {:>8.2e}  {:>8.2e}  {:>8.2e}  {:>8.2e}  {}  {}  {:>8.2e}{}  {:>4}  {:>3}",
            self.iter,
            self.objective,
            self.inf_pr,
            self.inf_du,
            self.penalty,
            self.step_norm,
            rg,
            ra,
            self.alpha,
            flag,
            qp,
            self.ls_trials
        )
    }
}
