//! [`SqpSettings`]: documented public fields with a `Default` and a
//! `validate()`, in the manner of Clarabel's `DefaultSettings`.

use thiserror::Error;

/// How the Hessian of the Lagrangian in the QP subproblem is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HessianMode {
    /// Exact Hessian from [`crate::solve::Nlp::hessian_values`], shifted to
    /// `H + δI` with the smallest `δ` (from a geometric search) that makes a
    /// sparse Cholesky factorisation succeed.
    Exact,
    /// Dense damped BFGS approximation (Powell's damping, Nocedal & Wright
    /// Procedure 18.2). Dense `n × n`: meant for small problems.
    Bfgs,
}

/// How trial steps are accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineSearch {
    /// Filter line search (Wächter & Biegler 2006) with second-order
    /// correction; falls back to the ℓ1 merit search for a step it cannot
    /// accept and for elastic steps.
    Filter,
    /// Backtracking on the (nonmonotone) ℓ1 exact-penalty merit function.
    Merit,
}

/// How much the optimiser prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum PrintLevel {
    /// Nothing.
    Silent,
    /// A one-line summary at the end.
    Summary,
    /// One line per iteration, IPOPT style.
    Iterations,
}

/// Settings of the SQP method. Defaults follow IPOPT where the quantity is
/// the same (tolerances, scaling, regularisation growth).
#[derive(Debug, Clone)]
pub struct SqpSettings {
    /// Tolerance on the scaled KKT error (max of scaled dual infeasibility,
    /// primal infeasibility and complementarity).
    pub tol: f64,
    /// Absolute tolerance on the unscaled constraint violation (incl. bounds).
    pub constr_viol_tol: f64,
    /// Absolute tolerance on the unscaled dual infeasibility.
    pub dual_tol: f64,
    /// Absolute tolerance on the unscaled complementarity.
    pub compl_tol: f64,
    /// "Acceptable" scaled KKT tolerance.
    pub acceptable_tol: f64,
    /// Consecutive acceptable iterations after which the solve stops with
    /// `SolvedToAcceptableLevel`.
    pub acceptable_iter: usize,
    /// Maximum number of SQP iterations.
    pub max_iter: usize,
    /// Wall-clock limit in seconds.
    pub max_time: f64,
    /// Exact Hessian or damped BFGS.
    pub hessian: HessianMode,
    /// What to print.
    pub print_level: PrintLevel,
    /// Filter or ℓ1-merit line search. Filter (with the two settings
    /// below) measured on B2 Radau 15×3: 96 → 17 iterations; merit alone
    /// with them: see the bench (`SOLVE_BENCH_SQP=line_search=merit`).
    pub line_search: LineSearch,
    /// The filter's upper bound on the constraint violation is
    /// `filter_theta_max · max(1, θ₀)` (W&B 2006: 1e4). Default 10: with
    /// 1e4 the coupled Explorer study (8 segments, linear guess) accepted a
    /// first step from θ = 2.4 to 113 and then stayed in elastic mode;
    /// B1, B2, studies 1 and 2 are the same with 1, 10 or 1e4. The coupled
    /// model sets 1 in its `solver` block (Solved in 73 iterations; 1.2:
    /// 155; 1.5: 168; 10: not in 200); 1 as the default fails HS106
    /// (`tests/sqp_hs.rs`, NumericalError), which needs the room.
    pub filter_theta_max: f64,
    /// After an accepted step take the QP multipliers as they are
    /// (`λ ← λ̂`, as SNOPT and filterSQP do) instead of `λ ← λ + α(λ̂ − λ)`:
    /// short steps no longer leave the Hessian with stale multipliers
    /// (B2 Radau 15×3 with the filter: 43 → 30 iterations; B1 Radau 20×3
    /// to 160×3 do not converge in 200 iterations without it).
    pub full_multiplier_step: bool,
    /// Armijo constant η of the sufficient-decrease test.
    pub armijo: f64,
    /// Backtracking factor applied to the step length after a rejection.
    pub backtrack: f64,
    /// Smallest step length before the line search is declared failed.
    pub min_step: f64,
    /// Number of past merit values the Armijo test may compare against
    /// (nonmonotone line search, Grippo et al. 1986); 0 = monotone. Used by
    /// the merit line search (also the filter's fallback).
    /// Default 8 (was 4): B2 min time to climb 118 → 96 iterations, B2
    /// Gauss–Lobatto 85 → 74; 0 does not converge on B2.
    pub nonmonotone_memory: usize,
    /// Try a second-order correction when the full step is rejected.
    pub second_order_correction: bool,
    /// Fraction ρ in the penalty rule μ ≥ (gᵀd + ½dᵀHd)/((1−ρ)‖c‖₁).
    pub penalty_rho: f64,
    /// Initial ℓ1 merit penalty μ.
    pub penalty_init: f64,
    /// Initial elastic penalty on constraint violations when the linearised
    /// constraints are inconsistent.
    pub elastic_penalty: f64,
    /// Largest elastic penalty; reaching it at an infeasible stationary point
    /// means the problem is declared `Infeasible`.
    pub elastic_penalty_max: f64,
    /// A QP multiplier larger than this (scaled problem) is taken as a sign
    /// of nearly inconsistent linearised constraints: elastic mode. (At
    /// 1e6, a multiplier of 1.3e6 sent the coupled Explorer study into one
    /// elastic QP, 0.34 s of 3.6, for the same 26 iterations, and B2 on
    /// Radau 60×3 took 86 iterations instead of 56.)
    pub elastic_lambda_max: f64,
    /// Factor by which the elastic penalty grows.
    pub elastic_penalty_growth: f64,
    /// Gradient-based scaling of objective and constraints (IPOPT's
    /// `gradient-based` scaling).
    pub automatic_scaling: bool,
    /// Target maximal gradient entry for automatic scaling (IPOPT: 100).
    pub scaling_max_gradient: f64,
    /// Smallest scale factor automatic scaling may choose.
    pub scaling_min_value: f64,
    /// First trial Hessian shift δ (IPOPT `first_hessian_perturbation`).
    pub delta_init: f64,
    /// Smallest δ tried (IPOPT `min_hessian_perturbation`).
    pub delta_min: f64,
    /// Largest δ before giving up (IPOPT `max_hessian_perturbation`).
    pub delta_max: f64,
    /// Growth factor of δ after a failed factorisation (IPOPT: 8).
    pub delta_growth: f64,
    /// Convexify with the augmented-Lagrangian term `ρ J_AᵀJ_A` over the
    /// predicted active set before falling back to a shift `δI`.
    pub convexify_augmented: bool,
    /// Use `½ρ‖c_A − t_A + J_A d‖²` (targets `t` the active sides) rather
    /// than `½ρ‖J_A d‖²`, so that the QP multipliers are not shifted by
    /// `ρ (c_A − t_A)`. B2 Radau 15×3: 30 → 17 iterations, Gauss–Lobatto
    /// 12×3 75 → 27, Radau 60×3 61 (acceptable level) → 23 (Solved); B1
    /// Radau 40×3 to 160×3 take more (17–25 → 28–54).
    pub aug_linear_term: bool,
    /// Include inequalities and bounds in that linear term (else equalities
    /// only). Off: a predicted-active inequality that the QP leaves inactive
    /// makes `d = 0` a fixed point away from KKT points (B1 Radau 40×3
    /// stalled at inf_du 3e-6).
    pub aug_linear_inequalities: bool,
    /// When no ρ up to `aug_max` convexifies the Hessian, always use the
    /// δ–ρ shift (`regularise.rs` step 3b), at any constraint violation
    /// (see `shift_below_violation`). Off: from the linear initial guess
    /// of Explorer study 1 its first step (δ = 1) took tf from 1000 to
    /// 369 s and the violation from 1.3 to 747, and the SQP never left
    /// elastic mode.
    pub aug_fallback_max_rho: bool,
    /// Below this unscaled constraint violation, a Hessian that the
    /// augmentation cannot convexify gets the δ–ρ shift of
    /// `regularise.rs` (step 3b, IPOPT-like) instead of
    /// `hessian_fallback_convexified`'s block projection; above it, the
    /// projection, whose extra curvature keeps the early steps short.
    /// The projection adds curvature where the exact Hessian has none (on
    /// the Explorer climb ~1e4 on the duration, whose exact entry is ≈ 0),
    /// so that near a solution each step cut tf by only ~0.2 s. With it
    /// (and the δ bisection of `regularise.rs`): study 1 159 → 10
    /// iterations (9.6 → 0.27 s), wing fixed 137 → 11, study 2 107 → 35;
    /// B1 unchanged (12), B2 Radau 15×3 17 → 25 (0 disables it).
    pub shift_below_violation: f64,
    /// First trial ρ of the augmented-Lagrangian convexification.
    pub aug_init: f64,
    /// Largest ρ before falling back to `δI`.
    pub aug_max: f64,
    /// Growth factor of ρ.
    pub aug_growth: f64,
    /// Constraints with more Jacobian entries than this are left out of
    /// `J_AᵀJ_A` (their outer product would be dense).
    pub aug_max_row_nnz: usize,
    /// Multiplier magnitude above which an inequality or bound is predicted
    /// active (scaled problem).
    pub active_tol: f64,
    /// Maximum interior-point iterations per QP.
    pub qp_max_iter: u32,
    /// QP feasibility and gap tolerance.
    pub qp_tol: f64,
    /// Start from least-squares constraint multipliers when none are given
    /// (IPOPT's initialisation, see `multipliers.rs`).
    pub least_squares_multipliers: bool,
    /// Largest accepted least-squares multiplier (IPOPT
    /// `constr_mult_init_max`); beyond it `λ₀ = 0`.
    pub multiplier_init_max: f64,
    /// When the exact Hessian cannot be convexified by the augmented
    /// Lagrangian, use the problem's `hessian_values_convexified` (if any)
    /// before a shift `δI`.
    pub hessian_fallback_convexified: bool,
    /// Near a solution (KKT error ≤ 100 × `acceptable_tol`, feasible),
    /// replace the multipliers by the exact least-squares ones on the
    /// active set (`polish.rs`) when that lowers the KKT error.
    pub polish_multipliers: bool,
    /// Clarabel's iterative refinement of the plain QP's KKT solves (the
    /// elastic QP always refines). Off by default:
    /// on the collocation QPs (n ≈ 100–1000) it costs ~40 % of the QP time
    /// and changed neither the SQP iterates' convergence nor the answers
    /// (B1, B2 measured); the SQP itself corrects inexact steps.
    pub qp_refine: bool,
    /// Clarabel's Ruiz equilibration of the QP data (computed on the first
    /// QP and kept). Off was no faster on B2 and stalled Radau 60×3.
    pub qp_equilibrate: bool,
    /// Before Clarabel, try each QP on the rows active at the previous
    /// QP's solution, by one sparse LDLᵀ of its KKT matrix
    /// (`working_set.rs`); Clarabel solves it when that is not optimal.
    pub qp_working_set: bool,
    /// When only the constraint violation is above `tol` (scaled dual and
    /// complementarity errors below it), take the step of the QP without
    /// the objective's gradient and keep the multipliers: a projection onto
    /// the linearised constraints.
    pub feasibility_steps: bool,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            tol: 1e-8,
            constr_viol_tol: 1e-8,
            dual_tol: 1.0,
            compl_tol: 1e-4,
            acceptable_tol: 1e-6,
            acceptable_iter: 15,
            max_iter: 200,
            max_time: f64::INFINITY,
            hessian: HessianMode::Exact,
            print_level: PrintLevel::Silent,
            line_search: LineSearch::Filter,
            filter_theta_max: 10.0,
            full_multiplier_step: true,
            armijo: 1e-4,
            backtrack: 0.5,
            min_step: 1e-12,
            nonmonotone_memory: 8,
            second_order_correction: true,
            penalty_rho: 0.5,
            penalty_init: 1.0,
            elastic_penalty: 1e3,
            elastic_penalty_max: 1e8,
            elastic_penalty_growth: 10.0,
            elastic_lambda_max: 1e7,
            automatic_scaling: true,
            scaling_max_gradient: 100.0,
            scaling_min_value: 1e-8,
            delta_init: 1e-4,
            delta_min: 1e-20,
            delta_max: 1e40,
            delta_growth: 8.0,
            convexify_augmented: true,
            aug_linear_term: true,
            aug_linear_inequalities: false,
            aug_fallback_max_rho: false,
            shift_below_violation: 0.1,
            aug_init: 1.0,
            aug_max: 1e6,
            aug_growth: 10.0,
            aug_max_row_nnz: 200,
            active_tol: 1e-6,
            qp_max_iter: 200,
            qp_tol: 1e-10,
            least_squares_multipliers: true,
            multiplier_init_max: 1e4,
            hessian_fallback_convexified: true,
            qp_refine: false,
            polish_multipliers: true,
            qp_equilibrate: true,
            qp_working_set: true,
            feasibility_steps: true,
        }
    }
}

/// A setting outside its allowed range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SettingsError {
    /// The named setting has an invalid value.
    #[error("invalid SQP setting `{name}` = {value}: {reason}")]
    Invalid {
        /// Field name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
}

fn positive(name: &'static str, value: f64) -> Result<(), SettingsError> {
    if value > 0.0 && !value.is_nan() {
        Ok(())
    } else {
        Err(SettingsError::Invalid {
            name,
            value,
            reason: "must be > 0",
        })
    }
}

fn open_unit(name: &'static str, value: f64) -> Result<(), SettingsError> {
    if value > 0.0 && value < 1.0 {
        Ok(())
    } else {
        Err(SettingsError::Invalid {
            name,
            value,
            reason: "must be in (0, 1)",
        })
    }
}

impl SqpSettings {
    /// Checks every field; [`crate::solve::Sqp::new`] calls it again.
    pub fn validate(&self) -> Result<(), SettingsError> {
        positive("tol", self.tol)?;
        positive("constr_viol_tol", self.constr_viol_tol)?;
        positive("dual_tol", self.dual_tol)?;
        positive("compl_tol", self.compl_tol)?;
        positive("acceptable_tol", self.acceptable_tol)?;
        positive("max_time", self.max_time)?;
        open_unit("armijo", self.armijo)?;
        open_unit("backtrack", self.backtrack)?;
        open_unit("min_step", self.min_step)?;
        open_unit("penalty_rho", self.penalty_rho)?;
        positive("penalty_init", self.penalty_init)?;
        positive("filter_theta_max", self.filter_theta_max)?;
        positive("elastic_penalty", self.elastic_penalty)?;
        positive("elastic_lambda_max", self.elastic_lambda_max)?;
        if !(self.elastic_penalty_max >= self.elastic_penalty) {
            return Err(SettingsError::Invalid {
                name: "elastic_penalty_max",
                value: self.elastic_penalty_max,
                reason: "must be >= elastic_penalty",
            });
        }
        if !(self.elastic_penalty_growth > 1.0) {
            return Err(SettingsError::Invalid {
                name: "elastic_penalty_growth",
                value: self.elastic_penalty_growth,
                reason: "must be > 1",
            });
        }
        positive("scaling_max_gradient", self.scaling_max_gradient)?;
        open_unit("scaling_min_value", self.scaling_min_value)?;
        positive("delta_init", self.delta_init)?;
        positive("delta_min", self.delta_min)?;
        if !(self.delta_max > self.delta_init && self.delta_init >= self.delta_min) {
            return Err(SettingsError::Invalid {
                name: "delta_max",
                value: self.delta_max,
                reason: "need delta_min <= delta_init < delta_max",
            });
        }
        if !(self.delta_growth > 1.0) {
            return Err(SettingsError::Invalid {
                name: "delta_growth",
                value: self.delta_growth,
                reason: "must be > 1",
            });
        }
        if self.qp_max_iter == 0 {
            return Err(SettingsError::Invalid {
                name: "qp_max_iter",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        open_unit("qp_tol", self.qp_tol)?;
        positive("multiplier_init_max", self.multiplier_init_max)?;
        positive("aug_init", self.aug_init)?;
        positive("active_tol", self.active_tol)?;
        if !(self.shift_below_violation >= 0.0) {
            return Err(SettingsError::Invalid {
                name: "shift_below_violation",
                value: self.shift_below_violation,
                reason: "must be >= 0",
            });
        }
        if !(self.aug_max >= self.aug_init) {
            return Err(SettingsError::Invalid {
                name: "aug_max",
                value: self.aug_max,
                reason: "must be >= aug_init",
            });
        }
        if !(self.aug_growth > 1.0) {
            return Err(SettingsError::Invalid {
                name: "aug_growth",
                value: self.aug_growth,
                reason: "must be > 1",
            });
        }
        if self.acceptable_iter == 0 {
            return Err(SettingsError::Invalid {
                name: "acceptable_iter",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        Ok(())
    }
}
