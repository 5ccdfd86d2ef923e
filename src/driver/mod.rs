//! The glue between the stages: a checked model is transcribed (`ocp`),
//! solved (`solve`), read back as time histories and summarised. The command
//! line and embedding users call this; it holds no numerics of its own.

use crate::ir::{Model, SettingValue};
pub mod simulate;

use crate::ocp::solution::{histories, seed_from, PhaseHistory};
use crate::ocp::structured::Convexify;
use crate::ocp::transcribe::{
    transcribe, transcribe_with, GridOverride, RowKind, TranscribeError, Transcribed,
};
use crate::solve::{
    HessianMode, LineSearch, Nlp, PrintLevel, Solution, Sqp, SqpSettings, Status, WarmStart,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How to solve a model.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// Grid overrides applied to every phase.
    pub grid: GridOverride,
    /// Solver settings; the model file's `solver { … }` entries are applied
    /// on top of these by [`solve_model`] unless `ignore_model_settings`.
    pub settings: SqpSettings,
    /// Settings given on the command line, applied after the model's.
    pub overrides: Vec<(String, SettingValue)>,
    /// An earlier solution to start from (interpolated onto the new grid).
    /// Earlier solutions to start from: one on the same grid is used as
    /// it is (with its multipliers); otherwise each seeds by name.
    pub init: Vec<SolutionFile>,
    /// The evaluators of the model's static blocks built when it was loaded
    /// (`semantic::Loaded::statics`), shared by the transcription; `None` builds them.
    pub statics: Option<crate::aero::Statics>,
}

/// Settings that belong to the transcription rather than the optimiser.
#[derive(Clone, Debug)]
struct TranscriptionSettings {
    convexify: Convexify,
    /// Solve the algebraic variables at every node of the starting point
    /// (`ocp::consistent`), unless it is an exact restart.
    consistent_algebraics: bool,
}

impl Default for TranscriptionSettings {
    fn default() -> Self {
        TranscriptionSettings {
            convexify: Convexify::default(),
            consistent_algebraics: true,
        }
    }
}

/// Why a solve could not start (bad input, not a solver outcome).
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    #[error(transparent)]
    Transcribe(#[from] TranscribeError),
    #[error("solver setting `{name}`: {message}")]
    Setting { name: String, message: String },
    #[error("invalid solver settings: {0}")]
    Settings(String),
}

/// Every key `apply_setting` accepts (for the error message and the test
/// that each is accepted).
pub const SETTING_NAMES: &[&str] = &[
    "tol",
    "constr_viol_tol",
    "dual_tol",
    "compl_tol",
    "acceptable_tol",
    "max_iter",
    "max_time",
    "hessian",
    "hessian_blocks",
    "print_level",
    "automatic_scaling",
    "second_order_correction",
    "line_search",
    "full_multiplier_step",
    "convexify_augmented",
    "aug_linear_term",
    "aug_linear_inequalities",
    "least_squares_multipliers",
    "hessian_fallback_convexified",
    "aug_fallback_max_rho",
    "qp_equilibrate",
    "qp_refine",
    "qp_working_set",
    "feasibility_steps",
    "aug_init",
    "aug_max",
    "active_tol",
    "delta_init",
    "delta_min",
    "scaling_max_gradient",
    "nonmonotone_memory",
    "filter_theta_max",
    "shift_below_violation",
    "consistent_algebraics",
    "polish_multipliers",
];

/// Applies `name = value` settings (from a model file or the command line).
fn apply_setting(
    s: &mut SqpSettings,
    t: &mut TranscriptionSettings,
    name: &str,
    value: &SettingValue,
) -> Result<(), DriverError> {
    let err = |m: &str| DriverError::Setting {
        name: name.to_string(),
        message: m.to_string(),
    };
    let num = || match value {
        SettingValue::Number(v) => Ok(*v),
        _ => Err(err("expected a number")),
    };
    let count = || -> Result<usize, DriverError> {
        let v = num()?;
        if v >= 0.0 && v.fract() == 0.0 {
            Ok(v as usize)
        } else {
            Err(err("expected a whole number"))
        }
    };
    let flag = || match value {
        SettingValue::Bool(b) => Ok(*b),
        _ => Err(err("expected true or false")),
    };
    match name {
        "tol" => s.tol = num()?,
        "constr_viol_tol" => s.constr_viol_tol = num()?,
        "dual_tol" => s.dual_tol = num()?,
        "compl_tol" => s.compl_tol = num()?,
        "acceptable_tol" => s.acceptable_tol = num()?,
        "max_iter" => s.max_iter = count()?,
        "max_time" => s.max_time = num()?,
        "hessian" => {
            s.hessian = match value {
                SettingValue::Text(t) if t == "exact" => HessianMode::Exact,
                SettingValue::Text(t) if t == "bfgs" => HessianMode::Bfgs,
                _ => return Err(err("expected `exact` or `bfgs`")),
            }
        }
        "print_level" => {
            s.print_level = match count()? {
                0 => PrintLevel::Silent,
                1 => PrintLevel::Summary,
                _ => PrintLevel::Iterations,
            }
        }
        "automatic_scaling" => s.automatic_scaling = flag()?,
        "hessian_blocks" => {
            t.convexify = match value {
                SettingValue::Text(v) if v == "exact" => Convexify::None,
                SettingValue::Text(v) if v == "mirror" => Convexify::Mirror,
                SettingValue::Text(v) if v == "project" => Convexify::Project,
                _ => return Err(err("expected `exact`, `mirror` or `project`")),
            }
        }
        "second_order_correction" => s.second_order_correction = flag()?,
        "line_search" => {
            s.line_search = match value {
                SettingValue::Text(v) if v == "filter" => LineSearch::Filter,
                SettingValue::Text(v) if v == "merit" => LineSearch::Merit,
                _ => return Err(err("expected `filter` or `merit`")),
            }
        }
        "full_multiplier_step" => s.full_multiplier_step = flag()?,
        "convexify_augmented" => s.convexify_augmented = flag()?,
        "aug_linear_term" => s.aug_linear_term = flag()?,
        "aug_linear_inequalities" => s.aug_linear_inequalities = flag()?,
        "least_squares_multipliers" => s.least_squares_multipliers = flag()?,
        "hessian_fallback_convexified" => s.hessian_fallback_convexified = flag()?,
        "qp_equilibrate" => s.qp_equilibrate = flag()?,
        "qp_refine" => s.qp_refine = flag()?,
        "qp_working_set" => s.qp_working_set = flag()?,
        "feasibility_steps" => s.feasibility_steps = flag()?,
        "aug_fallback_max_rho" => s.aug_fallback_max_rho = flag()?,
        "aug_init" => s.aug_init = num()?,
        "aug_max" => s.aug_max = num()?,
        "active_tol" => s.active_tol = num()?,
        "delta_init" => s.delta_init = num()?,
        "delta_min" => s.delta_min = num()?,
        "scaling_max_gradient" => s.scaling_max_gradient = num()?,
        "nonmonotone_memory" => s.nonmonotone_memory = count()?,
        "filter_theta_max" => s.filter_theta_max = num()?,
        "shift_below_violation" => s.shift_below_violation = num()?,
        "consistent_algebraics" => t.consistent_algebraics = flag()?,
        "polish_multipliers" => s.polish_multipliers = flag()?,
        _ => {
            return Err(err(&format!(
                "unknown setting; known: {}",
                SETTING_NAMES.join(", ")
            )))
        }
    }
    Ok(())
}

/// One constraint of the model as reported in `solution.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ConstraintReport {
    pub label: String,
    pub phase: Option<String>,
    pub kind: String,
    /// Largest violation over the constraint's rows (scaled rows, ≥ 0).
    pub max_violation: f64,
    /// Number of rows at a bound (inequalities only), and their times.
    pub active_rows: usize,
    pub active_times: Vec<f64>,
    /// Largest |multiplier| over the rows.
    pub max_multiplier: f64,
}

/// Wall-time split of a solve.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Timings {
    pub transcription_s: f64,
    pub solve_s: f64,
    pub derivatives_s: f64,
    /// Of `derivatives_s`: the static blocks (vortex lattice and its
    /// derivatives); the rest is the ODE/constraint tapes.
    #[serde(default)]
    pub static_blocks_s: f64,
    pub qp_s: f64,
    pub regularisation_s: f64,
    pub other_s: f64,
}

/// Everything `mdl solve` writes to `solution.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolutionFile {
    pub model: String,
    pub status: String,
    pub message: Option<String>,
    pub objective: f64,
    pub iterations: usize,
    pub solve_time_s: f64,
    pub timings: Timings,
    pub n_variables: usize,
    pub n_constraints: usize,
    pub constraint_violation: f64,
    pub dual_infeasibility: f64,
    pub design: std::collections::BTreeMap<String, f64>,
    /// The outputs of the static blocks at the final design (`aero.CLa`, …).
    #[serde(default)]
    pub statics: std::collections::BTreeMap<String, f64>,
    pub phases: Vec<PhaseSummary>,
    pub constraints: Vec<ConstraintReport>,
    /// The largest violations (name, amount), when the status is not a success.
    pub violated: Vec<(String, f64)>,
    /// Every NLP variable (scaled, transcription order, fixed ones included):
    /// lets `mdl simulate` and `--init` rebuild the exact control polynomials
    /// when the grid is the same.
    pub variables: Vec<f64>,
    /// Constraint and bound multipliers of the last iterate (NLP order), used
    /// to warm-start a solve on the same grid.
    #[serde(default)]
    pub multipliers: Multipliers,
}

/// Multipliers of the NLP the optimiser saw (free variables only).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Multipliers {
    pub constraints: Vec<f64>,
    pub lower_bounds: Vec<f64>,
    pub upper_bounds: Vec<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PhaseSummary {
    pub name: String,
    pub transcription: String,
    pub segments: usize,
    pub order: usize,
    pub t0: f64,
    pub duration: f64,
    pub tf: f64,
    pub history: PhaseHistory,
}

/// The outcome of [`solve_model`].
pub struct SolveOutcome {
    pub file: SolutionFile,
    pub solution: Solution,
    pub transcribed: Transcribed,
    /// The full variable vector (assembly indexing) of the last iterate.
    pub x_full: Vec<f64>,
}

impl SolveOutcome {
    pub fn histories(&self) -> Vec<PhaseHistory> {
        self.file.phases.iter().map(|p| p.history.clone()).collect()
    }
}

/// Transcribes and solves `model`.
pub fn solve_model(model: &Model, opts: &SolveOptions) -> Result<SolveOutcome, DriverError> {
    let start = Instant::now();
    let mut settings = opts.settings.clone();
    let mut tset = TranscriptionSettings::default();
    for (name, value) in model.solver.entries.iter().chain(&opts.overrides) {
        apply_setting(&mut settings, &mut tset, name, value)?;
    }
    let mut sqp = Sqp::new(settings).map_err(|e| DriverError::Settings(e.to_string()))?;
    let mut tr = match &opts.statics {
        Some(statics) => transcribe_with(model, statics, &opts.grid)?,
        None => transcribe(model, &opts.grid)?,
    };
    tr.nlp.convexify = tset.convexify;
    // Starting point: the transcription's guess, or an earlier solution.
    let mut x_full = tr.nlp.reduction.expand(&tr.nlp.asm.var_init);
    let mut warm = WarmStart::default();
    let mut exact_restart = false;
    match opts.init.as_slice() {
        [] => {}
        [init] if init.variables.len() == x_full.len() && same_grid(init, &tr) => {
            x_full.copy_from_slice(&init.variables);
            exact_restart = true;
            let mu = &init.multipliers;
            if mu.constraints.len() == tr.nlp.m()
                && mu.lower_bounds.len() == tr.nlp.n()
                && mu.upper_bounds.len() == tr.nlp.n()
            {
                warm.lambda = Some(mu.constraints.clone());
                warm.z_lower = Some(mu.lower_bounds.clone());
                warm.z_upper = Some(mu.upper_bounds.clone());
            }
        }
        files => {
            // By name, each file over the ones before it.
            for init in files {
                let prev: Vec<PhaseHistory> =
                    init.phases.iter().map(|p| p.history.clone()).collect();
                seed_from(&tr, model, &prev, &mut x_full);
                for (d, &j) in model.designs.iter().zip(&tr.design_vars) {
                    if let Some(v) = init.design.get(&d.name) {
                        x_full[j] = v / d.reference;
                    }
                }
            }
        }
    }
    if !exact_restart && tset.consistent_algebraics {
        crate::ocp::consistent::make_algebraics_consistent(&tr, model, &mut x_full);
    }
    let mut x0 = tr.nlp.reduction.reduce(&x_full);
    // Keep the start inside the bounds.
    for ((x, lo), hi) in x0
        .iter_mut()
        .zip(&tr.nlp.asm.var_lower)
        .zip(&tr.nlp.asm.var_upper)
    {
        *x = x.clamp(*lo, *hi);
    }
    let transcription_s = start.elapsed().as_secs_f64();
    warm.x = x0;
    let solution = sqp.solve_from(&mut tr.nlp, &warm);
    let x_full = tr.nlp.reduction.expand(&solution.x);
    let file = summarise(model, &tr, &solution, &x_full, transcription_s);
    Ok(SolveOutcome {
        file,
        solution,
        transcribed: tr,
        x_full,
    })
}

/// Whether a solution file was written on the same grid as `tr`.
fn same_grid(init: &SolutionFile, tr: &Transcribed) -> bool {
    init.phases.len() == tr.phases.len()
        && init.phases.iter().zip(&tr.phases).all(|(a, b)| {
            a.name == b.name
                && a.segments == b.transcription.segments
                && a.order == b.transcription.order
        })
}

/// The grid a solution file was written on, as overrides (single-phase
/// models; several phases keep their model grids).
pub fn grid_of(init: &SolutionFile) -> GridOverride {
    match init.phases.as_slice() {
        [p] => GridOverride {
            kind: Some(if p.transcription == "radau" {
                crate::ir::TranscriptionKind::Radau
            } else {
                crate::ir::TranscriptionKind::GaussLobatto
            }),
            segments: Some(p.segments),
            order: Some(p.order),
        },
        _ => GridOverride::default(),
    }
}

fn status_name(s: Status) -> String {
    format!("{s:?}")
}

fn summarise(
    model: &Model,
    tr: &Transcribed,
    sol: &Solution,
    x_full: &[f64],
    transcription_s: f64,
) -> SolutionFile {
    let hist = histories(tr, model, x_full);
    let nlp = &tr.nlp;
    let m = nlp.m();
    let mut gl = vec![0.0; m];
    let mut gu = vec![0.0; m];
    nlp.constraint_bounds(&mut gl, &mut gu);
    let constraints = tr
        .row_groups
        .iter()
        .map(|g| {
            let mut maxv: f64 = 0.0;
            let mut active = 0;
            let mut times = vec![];
            let mut maxm: f64 = 0.0;
            for (i, &r) in g.rows.iter().enumerate() {
                let c = sol.constraints.get(r).copied().unwrap_or(f64::NAN);
                let v = (gl[r] - c).max(c - gu[r]).max(0.0);
                maxv = maxv.max(v);
                let lam = sol.lambda.get(r).copied().unwrap_or(0.0);
                maxm = maxm.max(lam.abs());
                let scale = 1.0 + c.abs();
                let is_ineq = gl[r] < gu[r];
                if is_ineq
                    && ((c - gl[r]).abs() <= 1e-6 * scale || (gu[r] - c).abs() <= 1e-6 * scale)
                {
                    active += 1;
                    if let (Some(p), Some(&k)) = (g.phase, g.nodes.get(i)) {
                        let pm = &tr.phases[p];
                        times.push(hist[p].t0 + pm.nodes[k].s * hist[p].duration);
                    }
                }
            }
            ConstraintReport {
                label: g.label.clone(),
                phase: g.phase.map(|p| model.phases[p].name.clone()),
                kind: format!("{:?}", g.kind),
                max_violation: maxv,
                active_rows: active,
                active_times: times,
                max_multiplier: maxm,
            }
        })
        .filter(|c| c.kind != format!("{:?}", RowKind::Interpolation) || c.max_violation > 0.0)
        .collect();
    let design: std::collections::BTreeMap<String, f64> = model
        .designs
        .iter()
        .zip(&tr.design_vars)
        .map(|(d, &j)| (d.name.clone(), x_full[j] * d.reference))
        .collect();
    let design_values: Vec<f64> = model
        .designs
        .iter()
        .zip(&tr.design_vars)
        .map(|(d, &j)| x_full[j] * d.reference)
        .collect();
    let statics = crate::ocp::external::static_output_values(model, &design_values)
        .unwrap_or_default()
        .into_iter()
        .collect();
    let message = match (sol.message.clone(), tr.nlp.evaluation_error()) {
        (m, None) => m,
        (None, Some(e)) => Some(e),
        (Some(m), Some(e)) => Some(format!("{m}; last static-block error: {e}")),
    };
    let phases = tr
        .phases
        .iter()
        .zip(hist)
        .map(|(pm, h)| PhaseSummary {
            name: pm.name.clone(),
            transcription: match pm.transcription.kind {
                crate::ir::TranscriptionKind::Radau => "radau".into(),
                crate::ir::TranscriptionKind::GaussLobatto => "gauss-lobatto".into(),
            },
            segments: pm.transcription.segments,
            order: pm.transcription.order,
            t0: h.t0,
            duration: h.duration,
            tf: h.t0 + h.duration,
            history: h,
        })
        .collect();
    let st = &sol.stats;
    let violated = if sol.status.is_success() {
        vec![]
    } else {
        let mut v = sol.violated_constraints_with_tol(nlp, 1e-6);
        v.truncate(20);
        v
    };
    SolutionFile {
        model: model.name.clone(),
        status: status_name(sol.status),
        message,
        objective: sol.objective,
        iterations: sol.iterations,
        solve_time_s: transcription_s + st.time_total,
        timings: Timings {
            transcription_s,
            solve_s: st.time_total,
            derivatives_s: st.time_derivatives,
            static_blocks_s: nlp.stats.time_external,
            qp_s: st.time_qp,
            regularisation_s: st.time_regularisation,
            other_s: (st.time_total - st.time_derivatives - st.time_qp - st.time_regularisation)
                .max(0.0),
        },
        n_variables: nlp.n(),
        n_constraints: m,
        constraint_violation: sol.constraint_violation,
        dual_infeasibility: sol.inf_du,
        design,
        statics,
        phases,
        constraints,
        violated,
        variables: x_full.to_vec(),
        multipliers: Multipliers {
            constraints: sol.lambda.clone(),
            lower_bounds: sol.z_lower.clone(),
            upper_bounds: sol.z_upper.clone(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::{apply_setting, TranscriptionSettings, SETTING_NAMES};
    use crate::ir::SettingValue;
    use crate::solve::SqpSettings;

    /// Every key of the list is accepted with a value of one of the three
    /// kinds, and an unknown key's error lists them all (the list is what
    /// users see; a key missing from the match would fail here).
    #[test]
    fn every_listed_setting_is_accepted() {
        let values = [
            SettingValue::Number(1.0),
            SettingValue::Bool(true),
            SettingValue::Text("exact".into()),
            SettingValue::Text("filter".into()),
        ];
        for name in SETTING_NAMES {
            let ok = values.iter().any(|v| {
                apply_setting(
                    &mut SqpSettings::default(),
                    &mut TranscriptionSettings::default(),
                    name,
                    v,
                )
                .is_ok()
            });
            assert!(ok, "`{name}` is listed but not accepted");
        }
        let e = apply_setting(
            &mut SqpSettings::default(),
            &mut TranscriptionSettings::default(),
            "no_such_key",
            &SettingValue::Number(1.0),
        )
        .expect_err("unknown key");
        for name in SETTING_NAMES {
            assert!(e.to_string().contains(name));
        }
    }
}
