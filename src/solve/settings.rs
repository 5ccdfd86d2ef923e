//! The optimiser's settings as one table: each setting's name, type,
//! default, allowed range and meaning are written once, in
//! [`settings_table!`], which generates the documented `pub` fields of
//! [`SqpSettings`] (in the manner of Clarabel's `DefaultSettings`), its
//! `Default`, the per-field part of `validate()`, the by-name setter used
//! by model files and the command line, and the reference table of
//! `docs/language.md` ([`reference_markdown`]).

use thiserror::Error;

/// A setting's value as written in a model file (`solver { … }`) or on the
/// command line (`--solver NAME=VALUE`).
#[derive(Debug, Clone, PartialEq)]
pub enum SettingValue {
    Number(f64),
    Text(String),
    Bool(bool),
}

/// A setting that cannot be set by name: unknown, or a value of the wrong
/// kind. `message` is what a person reads after the name.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("solver setting `{name}`: {message}")]
pub struct SetError {
    pub name: String,
    pub message: String,
}

/// A type a setting can have: how it is parsed from a [`SettingValue`],
/// written back, and described in the reference.
pub trait SettingType: Sized {
    /// What the reference says the value is ("number", "`exact` or `bfgs`").
    const KIND: &'static str;
    /// The value, or what was expected.
    fn parse(value: &SettingValue) -> Result<Self, &'static str>;
    /// The value as a person writes it in a model file.
    fn show(&self) -> String;
}

impl SettingType for f64 {
    const KIND: &'static str = "number";
    fn parse(value: &SettingValue) -> Result<Self, &'static str> {
        match value {
            SettingValue::Number(v) => Ok(*v),
            _ => Err("expected a number"),
        }
    }
    fn show(&self) -> String {
        show_number(*self)
    }
}

/// A whole number from a setting value.
fn whole(value: &SettingValue) -> Result<f64, &'static str> {
    let v = f64::parse(value)?;
    if v >= 0.0 && v.fract() == 0.0 {
        Ok(v)
    } else {
        Err("expected a whole number")
    }
}

impl SettingType for usize {
    const KIND: &'static str = "whole number";
    fn parse(value: &SettingValue) -> Result<Self, &'static str> {
        whole(value).map(|v| v as usize)
    }
    fn show(&self) -> String {
        self.to_string()
    }
}

impl SettingType for u32 {
    const KIND: &'static str = "whole number";
    fn parse(value: &SettingValue) -> Result<Self, &'static str> {
        whole(value).map(|v| v as u32)
    }
    fn show(&self) -> String {
        self.to_string()
    }
}

impl SettingType for bool {
    const KIND: &'static str = "`true` or `false`";
    fn parse(value: &SettingValue) -> Result<Self, &'static str> {
        match value {
            SettingValue::Bool(b) => Ok(*b),
            _ => Err("expected true or false"),
        }
    }
    fn show(&self) -> String {
        self.to_string()
    }
}

/// A number as a person writes it: `200`, `0.5`, `1e-8`, `inf`.
fn show_number(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if v == 0.0 || (v.fract() == 0.0 && v.abs() < 1e6) || (v.abs() >= 0.1 && v.abs() < 1e6) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Declares a settings enum whose values are written as words, with its
/// [`SettingType`] (the words are the only accepted spellings).
macro_rules! word_setting {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $( $(#[doc = $doc:literal])* $variant:ident = $word:literal, )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $name {
            $( $(#[doc = $doc])* $variant, )+
        }

        impl SettingType for $name {
            const KIND: &'static str = word_setting!(@kind $($word),+);
            fn parse(value: &SettingValue) -> Result<Self, &'static str> {
                match value {
                    $( SettingValue::Text(t) if t == $word => Ok($name::$variant), )+
                    _ => Err(concat!("expected ", word_setting!(@kind $($word),+))),
                }
            }
            fn show(&self) -> String {
                match self {
                    $( $name::$variant => concat!("`", $word, "`").to_string(), )+
                }
            }
        }
    };
    (@kind $a:literal, $b:literal) => { concat!("`", $a, "` or `", $b, "`") };
    (@kind $a:literal, $b:literal, $c:literal) => {
        concat!("`", $a, "`, `", $b, "` or `", $c, "`")
    };
}

/// What a setting must satisfy on its own (checks between settings are in
/// `validate()`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// Any value of its type.
    Any,
    /// `> 0`.
    Positive,
    /// `>= 0`.
    NonNegative,
    /// In `(0, 1)`.
    OpenUnit,
    /// `> 1`.
    AboveOne,
    /// `>= 1`.
    AtLeastOne,
}

impl Range {
    /// Whether `v` is allowed (NaN never is).
    pub fn admits(self, v: f64) -> bool {
        match self {
            Range::Any => !v.is_nan(),
            Range::Positive => v > 0.0,
            Range::NonNegative => v >= 0.0,
            Range::OpenUnit => v > 0.0 && v < 1.0,
            Range::AboveOne => v > 1.0,
            Range::AtLeastOne => v >= 1.0,
        }
    }

    /// The requirement as `validate()` reports it.
    pub fn reason(self) -> &'static str {
        match self {
            Range::Any => "must be a number",
            Range::Positive => "must be > 0",
            Range::NonNegative => "must be >= 0",
            Range::OpenUnit => "must be in (0, 1)",
            Range::AboveOne => "must be > 1",
            Range::AtLeastOne => "must be >= 1",
        }
    }

    /// The requirement as the reference shows it.
    fn shown(self) -> &'static str {
        match self {
            Range::Any => "",
            Range::Positive => "> 0",
            Range::NonNegative => ">= 0",
            Range::OpenUnit => "in (0, 1)",
            Range::AboveOne => "> 1",
            Range::AtLeastOne => ">= 1",
        }
    }
}

/// A number a range can be checked on (settings that are words or flags
/// have none).
pub trait RangeValue {
    fn as_number(&self) -> Option<f64>;
}

impl RangeValue for f64 {
    fn as_number(&self) -> Option<f64> {
        Some(*self)
    }
}
impl RangeValue for usize {
    fn as_number(&self) -> Option<f64> {
        Some(*self as f64)
    }
}
impl RangeValue for u32 {
    fn as_number(&self) -> Option<f64> {
        Some(f64::from(*self))
    }
}
impl RangeValue for bool {
    fn as_number(&self) -> Option<f64> {
        None
    }
}

/// One row of a settings table.
#[derive(Debug, Clone, Copy)]
pub struct SettingInfo {
    /// The name in model files and on the command line.
    pub name: &'static str,
    /// What the value is.
    pub kind: &'static str,
    /// The allowed range.
    pub range: Range,
    /// The field's documentation.
    pub doc: &'static str,
}

/// Declares a settings struct from one table: every field's doc, type,
/// default and [`Range`]. Generates the struct with its documented `pub`
/// fields, `Default`, `TABLE` (the rows, in order), `set` (by name),
/// `shown` (a field's value as written in a model file) and
/// `check_ranges` (the per-field part of validation).
macro_rules! settings_table {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty = $default:expr, $range:ident;
            )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone)]
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )+
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )+ }
            }
        }

        impl $name {
            /// Every setting, in declaration order.
            pub const TABLE: &'static [$crate::solve::SettingInfo] = &[
                $( $crate::solve::SettingInfo {
                    name: stringify!($field),
                    kind: <$ty as $crate::solve::SettingType>::KIND,
                    range: $crate::solve::Range::$range,
                    doc: concat!($($doc, "\n"),*),
                }, )+
            ];

            /// Sets the setting `name` from `value` (the range is checked by
            /// `validate`, the kind here).
            pub fn set(
                &mut self,
                name: &str,
                value: &$crate::solve::SettingValue,
            ) -> Result<(), $crate::solve::SetError> {
                let err = |message: String| $crate::solve::SetError {
                    name: name.to_string(),
                    message,
                };
                match name {
                    $( stringify!($field) => {
                        self.$field = <$ty as $crate::solve::SettingType>::parse(value)
                            .map_err(|m| err(m.to_string()))?;
                        Ok(())
                    } )+
                    _ => Err(err("unknown setting".to_string())),
                }
            }

            /// The value of `name` as written in a model file.
            pub fn shown(&self, name: &str) -> Option<String> {
                match name {
                    $( stringify!($field) => {
                        Some($crate::solve::SettingType::show(&self.$field))
                    } )+
                    _ => None,
                }
            }

            /// The first field outside its [`Range`], with its value.
            #[allow(unused_imports)]
            pub fn check_ranges(&self) -> Option<(&'static str, f64, $crate::solve::Range)> {
                use $crate::solve::{Range, RangeValue};
                $(
                    if let Some(v) = RangeValue::as_number(&self.$field) {
                        if !Range::$range.admits(v) {
                            return Some((stringify!($field), v, Range::$range));
                        }
                    }
                )+
                None
            }
        }
    };
}
pub(crate) use settings_table;

/// The reference of `rows` as a Markdown table (name, kind, default,
/// range, meaning), `default` giving each row's default as written.
pub fn reference_markdown(rows: &[SettingInfo], default: impl Fn(&str) -> String) -> String {
    let mut out =
        String::from("| setting | value | default | range | meaning |\n|---|---|---|---|---|\n");
    for r in rows {
        let doc = r
            .doc
            .split("\n")
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(" ");
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            r.name,
            r.kind,
            default(r.name),
            r.range.shown(),
            doc.replace('|', "\\|")
        ));
    }
    out
}

word_setting! {
    /// How the Hessian of the Lagrangian in the QP subproblem is obtained.
    pub enum HessianMode {
        /// Exact Hessian from [`crate::solve::Nlp::hessian_values`],
        /// convexified where it is not positive definite on the QP's null
        /// space (see `regularise.rs`).
        Exact = "exact",
        /// Dense damped BFGS approximation (Powell's damping, Nocedal &
        /// Wright Procedure 18.2). Dense `n × n`: meant for small problems.
        Bfgs = "bfgs",
    }
}

word_setting! {
    /// How trial steps are accepted.
    pub enum LineSearch {
        /// Filter line search (Wächter & Biegler 2006) with second-order
        /// correction; falls back to the ℓ1 merit search for a step it
        /// cannot accept and for elastic steps.
        Filter = "filter",
        /// Backtracking on the (nonmonotone) ℓ1 exact-penalty merit function.
        Merit = "merit",
    }
}

/// How much the optimiser prints: written `0`, `1` or `2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum PrintLevel {
    /// Nothing (`0`).
    Silent,
    /// A one-line summary at the end (`1`).
    Summary,
    /// One line per iteration, IPOPT style (`2`; any larger number too).
    Iterations,
}

impl SettingType for PrintLevel {
    const KIND: &'static str = "`0`, `1` or `2`";
    fn parse(value: &SettingValue) -> Result<Self, &'static str> {
        Ok(match usize::parse(value)? {
            0 => PrintLevel::Silent,
            1 => PrintLevel::Summary,
            _ => PrintLevel::Iterations,
        })
    }
    fn show(&self) -> String {
        match self {
            PrintLevel::Silent => "0",
            PrintLevel::Summary => "1",
            PrintLevel::Iterations => "2",
        }
        .to_string()
    }
}

word_setting! {
    /// The NLP method.
    pub enum Method {
        /// The interior-point method from a start without multipliers, the
        /// SQP from one with them (an earlier solution of the problem).
        Auto = "auto",
        /// Line-search SQP with QP subproblems (`sqp/`).
        Sqp = "sqp",
        /// Primal-dual interior-point method, IPOPT's algorithm (`ipm/`).
        Ipm = "ipm",
    }
}

impl Method {
    /// The method's name in the log: `SQP` or `IPM` (`auto` before it is
    /// resolved).
    pub fn label(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Sqp => "SQP",
            Method::Ipm => "IPM",
        }
    }
}

// The library default of `Info::method` (the enum is made by `word_setting!`).
#[allow(clippy::derivable_impls)]
impl Default for Method {
    fn default() -> Method {
        Method::Sqp
    }
}

word_setting! {
    /// How the interior-point method updates its barrier parameter μ.
    pub enum BarrierUpdate {
        /// Fiacco–McCormick: μ decreases once the barrier problem is solved
        /// to `10 μ` (IPOPT's `monotone`).
        Monotone = "monotone",
        /// μ from the average complementarity at every iteration (LOQO's
        /// rule, IPOPT's `adaptive` with the `loqo` oracle), monotone again
        /// while the KKT error stalls.
        Adaptive = "adaptive",
    }
}

macro_rules! no_range {
    ($($t:ty),+) => { $( impl RangeValue for $t { fn as_number(&self) -> Option<f64> { None } } )+ };
}
no_range!(HessianMode, LineSearch, PrintLevel, Method, BarrierUpdate);

settings_table! {
    /// Settings of the SQP method. Defaults follow IPOPT where the quantity
    /// is the same (tolerances, scaling, regularisation growth).
    pub struct SqpSettings {
        /// The NLP method: `ipm` (primal-dual interior point), `sqp`
        /// (line-search SQP), or `auto`: the interior-point method, or the
        /// SQP when the start has multipliers (`--init` with a solution of
        /// the same grid).
        method: Method = Method::Auto, Any;
        /// Tolerance on the scaled KKT error (max of scaled dual
        /// infeasibility, primal infeasibility and complementarity).
        tol: f64 = 1e-8, Positive;
        /// Absolute tolerance on the unscaled constraint violation (incl.
        /// bounds).
        constr_viol_tol: f64 = 1e-8, Positive;
        /// Absolute tolerance on the unscaled dual infeasibility.
        dual_tol: f64 = 1.0, Positive;
        /// Absolute tolerance on the unscaled complementarity.
        compl_tol: f64 = 1e-4, Positive;
        /// "Acceptable" scaled KKT tolerance.
        acceptable_tol: f64 = 1e-6, Positive;
        /// Consecutive acceptable iterations after which the solve stops
        /// with `SolvedToAcceptableLevel`.
        acceptable_iter: usize = 15, AtLeastOne;
        /// Maximum number of iterations of a method (IPOPT: 3000). The
        /// Goddard rocket of `models/bench/` needs 221 interior-point
        /// iterations on Radau 50×3.
        max_iter: usize = 500, Any;
        /// Wall-clock limit in seconds.
        max_time: f64 = f64::INFINITY, Positive;
        /// The solve ends with `DivergingIterates` when the largest |x| of
        /// the scaled variables exceeds this (the variables of a model are
        /// scaled by their `ref`, so a well-posed problem keeps them near 1).
        diverging_iterates_tol: f64 = 1e8, Positive;
        /// Exact Hessian or damped BFGS.
        hessian: HessianMode = HessianMode::Exact, Any;
        /// What to print: 0 nothing, 1 a summary, 2 every iteration.
        print_level: PrintLevel = PrintLevel::Silent, Any;
        /// Filter or ℓ1-merit line search.
        line_search: LineSearch = LineSearch::Filter, Any;
        /// The filter's upper bound on the constraint violation is
        /// `filter_theta_max · max(1, θ₀)` (Wächter & Biegler use 1e4). A
        /// large bound lets a first step from a poor guess trade much
        /// violation for objective; a model whose first steps do so can set
        /// 1 in its `solver` block (coupled.mdl does).
        filter_theta_max: f64 = 10.0, Positive;
        /// After an accepted step take the QP multipliers as they are
        /// (`λ ← λ̂`, as SNOPT and filterSQP do) instead of
        /// `λ ← λ + α(λ̂ − λ)`, so that short steps do not leave the Hessian
        /// with stale multipliers.
        full_multiplier_step: bool = true, Any;
        /// Armijo constant η of the sufficient-decrease test.
        armijo: f64 = 1e-4, OpenUnit;
        /// Backtracking factor applied to the step length after a rejection.
        backtrack: f64 = 0.5, OpenUnit;
        /// Smallest step length before the line search is declared failed.
        min_step: f64 = 1e-12, OpenUnit;
        /// Number of past merit values the Armijo test may compare against
        /// (nonmonotone line search, Grippo et al. 1986); 0 = monotone. Used
        /// by the merit line search (also the filter's fallback).
        nonmonotone_memory: usize = 8, Any;
        /// Try a second-order correction when the full step is rejected.
        second_order_correction: bool = true, Any;
        /// Fraction ρ in the penalty rule μ ≥ (gᵀd + ½dᵀHd)/((1−ρ)‖c‖₁).
        penalty_rho: f64 = 0.5, OpenUnit;
        /// Initial ℓ1 merit penalty μ.
        penalty_init: f64 = 1.0, Positive;
        /// Initial elastic penalty on constraint violations when the
        /// linearised constraints are inconsistent.
        elastic_penalty: f64 = 1e3, Positive;
        /// Largest elastic penalty; reaching it at an infeasible stationary
        /// point means the problem is declared `Infeasible`.
        elastic_penalty_max: f64 = 1e8, Any;
        /// A QP multiplier larger than this (scaled problem) is taken as a
        /// sign of nearly inconsistent linearised constraints: elastic mode.
        elastic_lambda_max: f64 = 1e7, Positive;
        /// Factor by which the elastic penalty grows.
        elastic_penalty_growth: f64 = 10.0, AboveOne;
        /// Gradient-based scaling of objective and constraints (IPOPT's
        /// `gradient-based` scaling).
        automatic_scaling: bool = true, Any;
        /// Target maximal gradient entry for automatic scaling (IPOPT: 100).
        scaling_max_gradient: f64 = 100.0, Positive;
        /// Smallest scale factor automatic scaling may choose.
        scaling_min_value: f64 = 1e-8, OpenUnit;
        /// First trial Hessian shift δ (IPOPT `first_hessian_perturbation`).
        delta_init: f64 = 1e-4, Positive;
        /// Smallest δ tried (IPOPT `min_hessian_perturbation`).
        delta_min: f64 = 1e-20, Positive;
        /// Largest δ before giving up (IPOPT `max_hessian_perturbation`).
        delta_max: f64 = 1e40, Any;
        /// Growth factor of δ after a failed factorisation (IPOPT: 8).
        delta_growth: f64 = 8.0, AboveOne;
        /// Convexify with the augmented-Lagrangian term `ρ J_AᵀJ_A` over the
        /// predicted active set before falling back to a shift `δI`.
        convexify_augmented: bool = true, Any;
        /// Use `½ρ‖c_A − t_A + J_A d‖²` (targets `t` the active sides)
        /// rather than `½ρ‖J_A d‖²`, so that the QP multipliers are not
        /// shifted by `ρ (c_A − t_A)`.
        aug_linear_term: bool = true, Any;
        /// Include inequalities and bounds in that linear term (else
        /// equalities only). Off because a predicted-active inequality that
        /// the QP leaves inactive would make `d = 0` a fixed point away from
        /// KKT points.
        aug_linear_inequalities: bool = false, Any;
        /// When no ρ up to `aug_max` convexifies the Hessian, always use the
        /// δ–ρ shift (`regularise.rs` step 3b), at any constraint violation
        /// (see `shift_below_violation`). Off because far from feasibility a
        /// shifted first step can be long enough to leave the region where
        /// the linearisation is consistent.
        aug_fallback_max_rho: bool = false, Any;
        /// Below this unscaled constraint violation, a Hessian that the
        /// augmentation cannot convexify gets the δ–ρ shift of
        /// `regularise.rs` (step 3b, IPOPT-like) instead of
        /// `hessian_fallback_convexified`'s block projection; above it, the
        /// projection, whose extra curvature keeps the early steps short.
        /// Near a solution the projection would add curvature where the
        /// exact Hessian has none and slow convergence (0 disables the
        /// shift).
        shift_below_violation: f64 = 0.1, NonNegative;
        /// First trial ρ of the augmented-Lagrangian convexification.
        aug_init: f64 = 1.0, Positive;
        /// Largest ρ before falling back to `δI`.
        aug_max: f64 = 1e6, Any;
        /// Growth factor of ρ.
        aug_growth: f64 = 10.0, AboveOne;
        /// Constraints with more Jacobian entries than this are left out of
        /// `J_AᵀJ_A` (their outer product would be dense).
        aug_max_row_nnz: usize = 200, Any;
        /// Multiplier magnitude above which an inequality or bound is
        /// predicted active (scaled problem).
        active_tol: f64 = 1e-6, Positive;
        /// Maximum interior-point iterations per QP.
        qp_max_iter: u32 = 200, AtLeastOne;
        /// QP feasibility and gap tolerance.
        qp_tol: f64 = 1e-10, OpenUnit;
        /// Start from least-squares constraint multipliers when none are
        /// given (IPOPT's initialisation, see `multipliers.rs`).
        least_squares_multipliers: bool = true, Any;
        /// Largest accepted least-squares multiplier (IPOPT
        /// `constr_mult_init_max`); beyond it `λ₀ = 0`.
        multiplier_init_max: f64 = 1e4, Positive;
        /// When the exact Hessian cannot be convexified by the augmented
        /// Lagrangian, use the problem's `hessian_values_convexified` (if
        /// any) before a shift `δI`.
        hessian_fallback_convexified: bool = true, Any;
        /// Clarabel's iterative refinement of the plain QP's KKT solves (the
        /// elastic QP always refines). Off by default: the SQP corrects
        /// inexact steps itself, and refinement is a large part of the QP
        /// time on collocation QPs.
        qp_refine: bool = false, Any;
        /// Near a solution (KKT error ≤ 100 × `acceptable_tol`, feasible),
        /// replace the multipliers by the exact least-squares ones on the
        /// active set (`polish.rs`) when that lowers the KKT error.
        polish_multipliers: bool = true, Any;
        /// Clarabel's Ruiz equilibration of the QP data (computed on the
        /// first QP and kept).
        qp_equilibrate: bool = true, Any;
        /// Before Clarabel, try each QP on the rows active at the previous
        /// QP's solution, by one sparse LDLᵀ of its KKT matrix
        /// (`working_set.rs`); Clarabel solves it when that is not optimal.
        qp_working_set: bool = true, Any;
        /// When only the constraint violation is above `tol` (scaled dual
        /// and complementarity errors below it), take the step of the QP
        /// without the objective's gradient and keep the multipliers: a
        /// projection onto the linearised constraints.
        feasibility_steps: bool = true, Any;
        /// When a solve ends `NumericalError`, `LineSearchFailed`,
        /// `Infeasible` or `MaxIterations`, solve again with the other
        /// method from the same start and keep its solution if it succeeds.
        method_fallback: bool = true, Any;
        /// Interior-point method: initial barrier parameter μ (IPOPT
        /// `mu_init`).
        ipm_mu_init: f64 = 0.1, Positive;
        /// Interior-point method: `multiplier_init_max` of its start
        /// (IPOPT's `constr_mult_init_max`). On B2 the least-squares
        /// estimate is 2.9e3 (scaled); the SQP needs it, the interior-point
        /// method goes to another, lower local minimum without it.
        ipm_multiplier_init_max: f64 = 1e3, Positive;
        /// Interior-point method: `monotone` or `adaptive` barrier update
        /// (IPOPT `mu_strategy`).
        ipm_barrier: BarrierUpdate = BarrierUpdate::Monotone, Any;
        /// Interior-point method: the starting point is moved at least this
        /// fraction inside its bounds (IPOPT `bound_push`, `bound_frac`).
        ipm_bound_push: f64 = 1e-2, OpenUnit;
        /// Interior-point method: smallest fraction-to-the-boundary factor τ
        /// (IPOPT `tau_min`).
        ipm_tau_min: f64 = 0.99, OpenUnit;
        /// Interior-point method: bound multipliers are kept within this
        /// factor of μ/gap (IPOPT `kappa_sigma`).
        ipm_kappa_sigma: f64 = 1e10, AtLeastOne;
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

impl SqpSettings {
    /// Checks every field against its range, then the settings that bound
    /// each other; [`crate::solve::Sqp::new`] calls it again.
    pub fn validate(&self) -> Result<(), SettingsError> {
        if let Some((name, value, range)) = self.check_ranges() {
            return Err(SettingsError::Invalid {
                name,
                value,
                reason: range.reason(),
            });
        }
        let pairs = [
            (
                "elastic_penalty_max",
                self.elastic_penalty_max,
                self.elastic_penalty_max >= self.elastic_penalty,
                "must be >= elastic_penalty",
            ),
            (
                "delta_max",
                self.delta_max,
                self.delta_max > self.delta_init && self.delta_init >= self.delta_min,
                "need delta_min <= delta_init < delta_max",
            ),
            (
                "aug_max",
                self.aug_max,
                self.aug_max >= self.aug_init,
                "must be >= aug_init",
            ),
        ];
        match pairs.into_iter().find(|p| !p.2) {
            Some((name, value, _, reason)) => Err(SettingsError::Invalid {
                name,
                value,
                reason,
            }),
            None => Ok(()),
        }
    }

    /// The reference table of every setting (for `docs/language.md`).
    pub fn reference() -> String {
        let d = SqpSettings::default();
        reference_markdown(SqpSettings::TABLE, |name| d.shown(name).unwrap_or_default())
    }
}
