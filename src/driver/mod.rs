//! The glue between the stages: a checked model is transcribed (`ocp`),
//! solved (`solve`), read back as time histories and summarised. The command
//! line and embedding users call this; it holds no numerics of its own.

use crate::ir::{Model, SettingValue};
pub mod evaluation;
mod refine;
pub mod simulate;

use crate::ocp::solution::{histories, seed_from, PhaseHistory};
use crate::ocp::structured::Convexify;
use crate::ocp::transcribe::{
    transcribe, transcribe_with, GridOverride, RowKind, TranscribeError, Transcribed,
};
use crate::results::{ConstraintReport, Multipliers, PhaseSummary, Timings, ValueUnit};
use crate::solve::{
    reference_markdown, settings_table, Nlp, RangeValue, SettingInfo, SettingType,
    SettingValue as SolverValue, Solution, Sqp, SqpSettings, WarmStart,
};
use std::time::Instant;

/// The solution file a solve returns (and `init` reads), defined with the
/// other result data in `crate::results`.
pub use crate::results::SolutionFile;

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
    /// (`app::Loaded::statics`), shared by the transcription; `None` builds them.
    pub statics: Option<crate::aero::Statics>,
    /// The model's sources, to give the file:line:col of an expression in
    /// the message of an evaluation error.
    pub sources: Option<std::sync::Arc<crate::diagnostics::SourceMap>>,
    /// The threads the transcription's blocks are evaluated on (`None`: the
    /// machine's available parallelism). A design study that runs one case
    /// per core sets 1. The results do not depend on it.
    pub threads: Option<usize>,
}

settings_table! {
    /// Settings that belong to the transcription rather than the optimiser;
    /// set by name like the optimiser's.
    pub struct TranscriptionSettings {
        /// How the collocation blocks of the Hessian are handed to the
        /// optimiser: `exact` (the optimiser convexifies), `mirror`
        /// (eigenvalues λ → |λ| per block) or `project` (λ → max(λ, 0)).
        hessian_blocks: Convexify = Convexify::None, Any;
        /// Solve the algebraic variables at every node of the starting point
        /// (`ocp::consistent`), unless it is an exact restart; off keeps the
        /// algebraic guesses as written.
        consistent_algebraics: bool = true, Any;
        /// Mesh refinement: the largest segment error accepted (the
        /// estimate `mesh_error` of solution.json); after each solve, the
        /// segments above it get more points or are split (ph), and the
        /// model is solved again from the interpolated solution. `0` solves
        /// the grid as given.
        refine: f64 = 0.0, NonNegative;
        /// Refinement stops (outcome `SegmentCap`) rather than solve a grid
        /// of more segments than this, over all phases.
        max_segments: usize = 500, AtLeastOne;
        /// Refinement solves at most this many grids, the first included
        /// (outcome `PassLimit`).
        refine_passes: usize = 20, AtLeastOne;
        /// The smallest segment order refinement gives a split segment.
        refine_min_order: usize = 3, AtLeastOne;
        /// The largest order refinement raises a segment to; above it the
        /// segment is split.
        refine_max_order: usize = 14, AtLeastOne;
    }
}

impl TranscriptionSettings {
    /// Checks every field against its range and the refinement's orders
    /// against each other and the grid's limits.
    fn validate(&self) -> Result<(), DriverError> {
        let invalid = |name: &str, message: String| DriverError::Setting {
            name: name.to_string(),
            message,
        };
        if let Some((name, value, range)) = self.check_ranges() {
            return Err(invalid(name, format!("{value} {}", range.reason())));
        }
        let max = crate::ocp::grid::MAX_ORDER;
        if self.refine_max_order > max {
            return Err(invalid(
                "refine_max_order",
                format!(
                    "{} is above the largest order, {max}",
                    self.refine_max_order
                ),
            ));
        }
        if self.refine_min_order < 2 || self.refine_min_order > self.refine_max_order {
            return Err(invalid(
                "refine_min_order",
                format!(
                    "{} must be at least 2 and at most refine_max_order ({})",
                    self.refine_min_order, self.refine_max_order
                ),
            ));
        }
        Ok(())
    }
}

impl SettingType for Convexify {
    const KIND: &'static str = "`exact`, `mirror` or `project`";
    fn parse(value: &SolverValue) -> Result<Self, &'static str> {
        match value {
            SolverValue::Text(v) if v == "exact" => Ok(Convexify::None),
            SolverValue::Text(v) if v == "mirror" => Ok(Convexify::Mirror),
            SolverValue::Text(v) if v == "project" => Ok(Convexify::Project),
            _ => Err("expected `exact`, `mirror` or `project`"),
        }
    }
    fn show(&self) -> String {
        match self {
            Convexify::None => "`exact`",
            Convexify::Mirror => "`mirror`",
            Convexify::Project => "`project`",
        }
        .to_string()
    }
}

impl RangeValue for Convexify {
    fn as_number(&self) -> Option<f64> {
        None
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

/// Every setting a model file or the command line may name: the optimiser's
/// then the transcription's, in table order.
pub fn setting_names() -> Vec<&'static str> {
    SqpSettings::TABLE
        .iter()
        .chain(TranscriptionSettings::TABLE)
        .map(|r| r.name)
        .collect()
}

/// The reference of every setting (the table in docs/language.md, which a
/// test keeps equal to this).
pub fn settings_reference() -> String {
    let (sqp, tr) = (SqpSettings::default(), TranscriptionSettings::default());
    let rows: Vec<SettingInfo> = SqpSettings::TABLE
        .iter()
        .chain(TranscriptionSettings::TABLE)
        .copied()
        .collect();
    reference_markdown(&rows, |name| {
        sqp.shown(name)
            .or_else(|| tr.shown(name))
            .unwrap_or_default()
    })
}

/// Applies `name = value` settings (from a model file or the command line).
fn apply_setting(
    s: &mut SqpSettings,
    t: &mut TranscriptionSettings,
    name: &str,
    value: &SettingValue,
) -> Result<(), DriverError> {
    let value = match value {
        SettingValue::Number(v) => SolverValue::Number(*v),
        SettingValue::Text(v) => SolverValue::Text(v.clone()),
        SettingValue::Bool(v) => SolverValue::Bool(*v),
    };
    let known = |table: &[SettingInfo]| table.iter().any(|r| r.name == name);
    let result = if known(SqpSettings::TABLE) {
        s.set(name, &value)
    } else if known(TranscriptionSettings::TABLE) {
        t.set(name, &value)
    } else {
        return Err(DriverError::Setting {
            name: name.to_string(),
            message: format!("unknown setting; known: {}", setting_names().join(", ")),
        });
    };
    result.map_err(|e| DriverError::Setting {
        name: e.name,
        message: e.message,
    })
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
        self.file.histories()
    }
}

/// Transcribes and solves `model`; with the `refine` setting, refines the
/// grid until its error estimate is within it (`refine.rs`).
pub fn solve_model(model: &Model, opts: &SolveOptions) -> Result<SolveOutcome, DriverError> {
    let mut settings = opts.settings.clone();
    let mut tset = TranscriptionSettings::default();
    for (name, value) in model.solver.entries.iter().chain(&opts.overrides) {
        apply_setting(&mut settings, &mut tset, name, value)?;
    }
    tset.validate()?;
    let run = Run {
        model,
        opts,
        settings: &settings,
        tset: &tset,
    };
    let first = run.solve_grid(&opts.grid, Start::Init(&opts.init))?;
    if tset.refine > 0.0 {
        refine::refine(&run, first)
    } else {
        Ok(first)
    }
}

/// What every solve of one [`solve_model`] shares.
pub(crate) struct Run<'a> {
    pub(crate) model: &'a Model,
    pub(crate) opts: &'a SolveOptions,
    pub(crate) settings: &'a SqpSettings,
    pub(crate) tset: &'a TranscriptionSettings,
}

/// Where a solve starts.
pub(crate) enum Start<'a> {
    /// The transcription's guess, or earlier solution files over it.
    Init(&'a [SolutionFile]),
    /// A solution on another grid of the same model (a refinement pass).
    Previous(&'a Transcribed, &'a [f64]),
}

impl Run<'_> {
    /// Transcribes the model on `grid` and solves it from `from`.
    pub(crate) fn solve_grid(
        &self,
        grid: &GridOverride,
        from: Start,
    ) -> Result<SolveOutcome, DriverError> {
        let (model, opts, tset) = (self.model, self.opts, self.tset);
        let start = Instant::now();
        let mut sqp =
            Sqp::new(self.settings.clone()).map_err(|e| DriverError::Settings(e.to_string()))?;
        let mut tr = match &opts.statics {
            Some(statics) => transcribe_with(model, statics, grid)?,
            None => transcribe(model, grid)?,
        };
        tr.nlp.set_convexify(tset.hessian_blocks);
        if let Some(n) = opts.threads {
            tr.nlp.set_threads(n);
        }
        let mut x_full = tr.nlp.initial_full();
        let mut warm = WarmStart::default();
        let exact_restart = match from {
            Start::Init(files) => seed_from_files(model, &tr, files, &mut x_full, &mut warm),
            Start::Previous(old, x_old) => {
                crate::ocp::mesh::seed(old, x_old, &tr, &mut x_full);
                false
            }
        };
        if !exact_restart && tset.consistent_algebraics {
            crate::ocp::consistent::make_algebraics_consistent(&tr, model, &mut x_full);
        }
        // Keep the start inside the bounds.
        let x0 = tr.nlp.reduce_into_bounds(&x_full);
        let transcription_s = start.elapsed().as_secs_f64();
        warm.x = x0;
        let mut solution = sqp.solve_from(&mut tr.nlp, &warm);
        let x_full = tr.nlp.reduction().expand(&solution.x);
        if solution.status == crate::solve::Status::EvaluationError {
            let why = evaluation::describe(evaluation::Failure {
                model,
                tr: &mut tr,
                x: &solution.x,
                x_full: &x_full,
                sources: opts.sources.as_deref(),
                iteration: solution.info.iterations,
            });
            if let Some(why) = why {
                solution.message = Some(match solution.message.take() {
                    Some(m) => format!("{why}; {m}"),
                    None => why,
                });
            }
        }
        let file = summarise(model, &tr, &solution, &x_full, transcription_s);
        Ok(SolveOutcome {
            file,
            solution,
            transcribed: tr,
            x_full,
        })
    }
}

/// Sets the starting point from earlier solution files: one on the same
/// grid as it is, with its multipliers (returns true: an exact restart);
/// otherwise each file by name over the ones before it.
fn seed_from_files(
    model: &Model,
    tr: &Transcribed,
    files: &[SolutionFile],
    x_full: &mut [f64],
    warm: &mut WarmStart,
) -> bool {
    match files {
        [] => false,
        [init] if init.variables.len() == x_full.len() && same_grid(init, tr) => {
            x_full.copy_from_slice(&init.variables);
            let mu = &init.multipliers;
            if mu.constraints.len() == tr.nlp.m()
                && mu.lower_bounds.len() == tr.nlp.n()
                && mu.upper_bounds.len() == tr.nlp.n()
            {
                warm.lambda = Some(mu.constraints.clone());
                warm.z_lower = Some(mu.lower_bounds.clone());
                warm.z_upper = Some(mu.upper_bounds.clone());
            }
            true
        }
        files => {
            for init in files {
                let prev: Vec<PhaseHistory> =
                    init.phases.iter().map(|p| p.history.clone()).collect();
                seed_from(tr, model, &prev, x_full);
                for (d, &j) in model.designs.iter().zip(&tr.design_vars) {
                    if let Some(v) = init.design_value(&d.name) {
                        x_full[j] = d.scaled(v);
                    }
                }
            }
            false
        }
    }
}

/// Whether a solution file was written on the same grid as `tr`.
fn same_grid(init: &SolutionFile, tr: &Transcribed) -> bool {
    init.phases.len() == tr.phases.len()
        && init.phases.iter().zip(&tr.phases).all(|(a, b)| {
            a.name == b.name
                && a.segments == b.transcription.segments
                && a.order == b.transcription.order
                && (a.segment_orders.is_empty() || a.segment_orders == b.grid.orders)
                && (a.segment_ends.is_empty()
                    || a.segment_ends
                        .iter()
                        .zip(&b.grid.segment_ends)
                        .all(|(x, y)| (x - y).abs() <= 1e-12))
        })
}

/// The grid a solution file was written on, as overrides: every phase's
/// transcription where the file records its segment orders and ends (phases
/// in the model's order), and for a single phase also its kind, segments and
/// order (files written before segment orders were recorded).
pub fn grid_of(init: &SolutionFile) -> GridOverride {
    let kind_of = |p: &crate::results::PhaseSummary| {
        if p.transcription == "radau" {
            crate::ir::TranscriptionKind::Radau
        } else {
            crate::ir::TranscriptionKind::GaussLobatto
        }
    };
    let phases = init
        .phases
        .iter()
        .map(|p| {
            let n = p.segments;
            (p.segment_orders.len() == n && p.segment_ends.len() == n + 1).then(|| {
                crate::ir::Transcription {
                    kind: kind_of(p),
                    segments: n,
                    order: p.order,
                    segment_ends: Some(p.segment_ends.clone()),
                    segment_orders: Some(p.segment_orders.clone()),
                }
            })
        })
        .collect();
    match init.phases.as_slice() {
        [p] => GridOverride {
            kind: Some(kind_of(p)),
            segments: Some(p.segments),
            order: Some(p.order),
            phases,
        },
        _ => GridOverride {
            phases,
            ..GridOverride::default()
        },
    }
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
    let constraints = constraint_activity(model, tr, sol, &hist);
    let design_values: Vec<f64> = model
        .designs
        .iter()
        .zip(&tr.design_vars)
        .map(|(d, &j)| d.value(x_full[j]))
        .collect();
    // The static blocks' analysis fields are NLP variables beside the
    // declared design variables; they are listed apart.
    let fields: std::collections::BTreeSet<usize> = model
        .statics
        .iter()
        .flat_map(|s| s.eval.uses.iter().map(|u| u.design))
        .collect();
    let mut design = std::collections::BTreeMap::new();
    let mut static_fields = std::collections::BTreeMap::new();
    let mut units = std::collections::BTreeMap::new();
    for (i, (d, &v)) in model.designs.iter().zip(&design_values).enumerate() {
        let to = if fields.contains(&i) {
            &mut static_fields
        } else {
            &mut design
        };
        to.insert(d.name.clone(), v);
        units.insert(d.name.clone(), value_unit(&d.unit, &d.display));
    }
    let statics = crate::ocp::external::static_output_values(model, &design_values)
        .unwrap_or_default()
        .into_iter()
        .collect();
    for s in &model.statics {
        for o in &s.output_exprs {
            units.insert(
                format!("{}.{}", s.name, o.name),
                value_unit(&o.unit, &o.display),
            );
        }
    }
    let objective_unit = model
        .objective
        .as_ref()
        .map_or_else(ValueUnit::default, |o| value_unit(&o.unit, &o.display));
    let message = match (sol.message.clone(), tr.nlp.evaluation_error()) {
        (m, None) => m,
        (None, Some(e)) => Some(e),
        (Some(m), Some(e)) => Some(format!("{m}; last static-block error: {e}")),
    };
    let phases = phase_summaries(tr, hist);
    let st = &sol.info;
    let violated = if sol.status.is_success() {
        vec![]
    } else {
        let mut v = sol.violated_constraints_with_tol(nlp, 1e-6);
        v.truncate(20);
        v
    };
    SolutionFile {
        model: model.name.clone(),
        values_in: crate::results::VALUES_IN_SI.into(),
        status: sol.status,
        message,
        // In the model's sense: the NLP minimises the negated terms of a
        // `maximize`.
        objective: if model.objective.as_ref().is_some_and(|o| o.maximize) {
            -sol.objective
        } else {
            sol.objective
        },
        objective_unit,
        iterations: sol.info.iterations,
        solve_time_s: transcription_s + st.time_total,
        timings: Timings {
            transcription_s,
            solve_s: st.time_total,
            derivatives_s: st.time_derivatives,
            static_blocks_s: nlp.stats().time_external,
            qp_s: st.time_qp,
            regularisation_s: st.time_regularisation,
            other_s: (st.time_total - st.time_derivatives - st.time_qp - st.time_regularisation)
                .max(0.0),
        },
        n_variables: nlp.n(),
        n_constraints: m,
        constraint_violation: if sol.status == crate::solve::Status::EvaluationError {
            finite_violation(tr, sol).max(sol.info.constraint_violation)
        } else {
            sol.info.constraint_violation
        },
        dual_infeasibility: sol.info.inf_du,
        design,
        statics,
        static_fields,
        units,
        phases,
        constraints,
        violated,
        variables: x_full.to_vec(),
        multipliers: restart_multipliers(sol),
        mesh_error: crate::ocp::mesh::estimate(tr, model, x_full),
        refinement: None,
    }
}

fn value_unit(unit: &str, display: &crate::ir::DisplayUnit) -> ValueUnit {
    ValueUnit {
        unit: unit.to_string(),
        display: display.clone(),
    }
}

/// The multipliers a later solve may warm-start with: none after an
/// evaluation error (they belong to no iterate whose derivatives were
/// finite, and a restart from them can fail its first QP; the variables
/// alone seed it), otherwise the last ones with non-finite entries set to 0.
fn restart_multipliers(sol: &Solution) -> Multipliers {
    if sol.status == crate::solve::Status::EvaluationError {
        return Multipliers::default();
    }
    let finite = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .map(|&x| if x.is_finite() { x } else { 0.0 })
            .collect()
    };
    Multipliers {
        constraints: finite(&sol.lambda),
        lower_bounds: finite(&sol.z_lower),
        upper_bounds: finite(&sol.z_upper),
    }
}

/// The largest violation over the rows whose value is finite (an
/// evaluation error ends before the residuals of the iterate are known).
fn finite_violation(tr: &Transcribed, sol: &Solution) -> f64 {
    let m = tr.nlp.m();
    let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
    tr.nlp.constraint_bounds(&mut gl, &mut gu);
    sol.constraints
        .iter()
        .zip(gl.iter().zip(&gu))
        .filter(|(c, _)| c.is_finite())
        .map(|(&c, (&l, &u))| (l - c).max(c - u).max(0.0))
        .fold(0.0, f64::max)
}

/// Each phase's grid, times and time histories.
fn phase_summaries(tr: &Transcribed, hist: Vec<PhaseHistory>) -> Vec<PhaseSummary> {
    tr.phases
        .iter()
        .zip(hist)
        .map(|(pm, h)| PhaseSummary {
            name: pm.name.clone(),
            transcription: match pm.transcription.kind {
                crate::ir::TranscriptionKind::Radau => "radau".into(),
                crate::ir::TranscriptionKind::GaussLobatto => "gauss-lobatto".into(),
            },
            segments: pm.grid.num_segments,
            order: pm.grid.order,
            segment_orders: pm.grid.orders.clone(),
            segment_ends: pm.grid.segment_ends.clone(),
            t0: h.t0,
            duration: h.duration,
            tf: h.t0 + h.duration,
            history: h,
        })
        .collect()
}

/// The activity of every constraint group at the solution: its largest
/// violation, the rows at a bound and their times, its largest multiplier.
/// Interpolation rows are listed only where they are violated.
fn constraint_activity(
    model: &Model,
    tr: &Transcribed,
    sol: &Solution,
    hist: &[PhaseHistory],
) -> Vec<ConstraintReport> {
    let m = tr.nlp.m();
    let mut gl = vec![0.0; m];
    let mut gu = vec![0.0; m];
    tr.nlp.constraint_bounds(&mut gl, &mut gu);
    tr.row_groups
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
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{apply_setting, setting_names, TranscriptionSettings};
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
            SettingValue::Text("sqp".into()),
            SettingValue::Text("monotone".into()),
        ];
        for name in setting_names() {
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
        for name in setting_names() {
            assert!(e.to_string().contains(name));
        }
    }

    /// A value of the wrong kind is refused with what was expected, for
    /// every setting (the kinds are the table's).
    #[test]
    fn a_value_of_the_wrong_kind_says_what_was_expected() {
        let e = apply_setting(
            &mut SqpSettings::default(),
            &mut TranscriptionSettings::default(),
            "tol",
            &SettingValue::Bool(true),
        )
        .expect_err("a flag for a number");
        assert_eq!(e.to_string(), "solver setting `tol`: expected a number");
        let e = apply_setting(
            &mut SqpSettings::default(),
            &mut TranscriptionSettings::default(),
            "hessian_blocks",
            &SettingValue::Text("diagonal".into()),
        )
        .expect_err("an unknown word");
        assert_eq!(
            e.to_string(),
            "solver setting `hessian_blocks`: expected `exact`, `mirror` or `project`"
        );
        let e = apply_setting(
            &mut SqpSettings::default(),
            &mut TranscriptionSettings::default(),
            "max_iter",
            &SettingValue::Number(2.5),
        )
        .expect_err("a fraction for a count");
        assert_eq!(
            e.to_string(),
            "solver setting `max_iter`: expected a whole number"
        );
    }

    /// docs/language.md's settings reference is the generated one, so it
    /// cannot drift from the table. `MDL_UPDATE_DOCS=1 cargo test` rewrites
    /// it.
    #[test]
    fn the_settings_reference_in_the_docs_is_current() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/language.md");
        let text = std::fs::read_to_string(path).expect("docs/language.md");
        let (begin, end) = ("<!-- settings:begin -->\n", "<!-- settings:end -->");
        let a = text.find(begin).expect("settings:begin marker") + begin.len();
        let b = text.find(end).expect("settings:end marker");
        let want = super::settings_reference();
        if std::env::var_os("MDL_UPDATE_DOCS").is_some() {
            let new = format!("{}{want}{}", &text[..a], &text[b..]);
            std::fs::write(path, new).expect("write docs/language.md");
            return;
        }
        assert_eq!(
            &text[a..b],
            want,
            "run `MDL_UPDATE_DOCS=1 cargo test` to regenerate"
        );
    }
}
