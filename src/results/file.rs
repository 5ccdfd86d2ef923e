//! The contents of `solution.json`. The field names are the file format:
//! earlier solution files are read back by `--init`, `mdl simulate` and the
//! `results` declarations of later studies.

use crate::ir::DisplayUnit;
use crate::ocp::mesh::PhaseError;
use crate::ocp::solution::PhaseHistory;
use crate::solve::Status;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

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

/// The unit of a value of the file and the one it is shown in.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ValueUnit {
    /// The SI unit the file's value is in.
    pub unit: String,
    /// The unit the model declared, in which reports show the value:
    /// `shown = (value - offset) / scale`.
    pub display: DisplayUnit,
}

impl ValueUnit {
    /// An SI unit shown as it is.
    pub fn si(unit: impl Into<String>) -> Self {
        let unit = unit.into();
        ValueUnit {
            display: DisplayUnit::si(unit.clone()),
            unit,
        }
    }
}

/// What `values_in` says: every value of the file is in SI units.
pub const VALUES_IN_SI: &str = "SI";

fn values_in_si() -> String {
    VALUES_IN_SI.into()
}

/// Everything `mdl solve` writes to `solution.json`. Every value is in SI
/// units (`values_in` says so): the unit of each is beside it (`unit` of a
/// series, `units` for the design and the static blocks, `objective_unit`),
/// with the unit the model declared for it (`display`), in which the reports,
/// `timeseries.csv` and the plots show it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolutionFile {
    pub model: String,
    /// `"SI"`: the unit system of every value in the file.
    #[serde(default = "values_in_si")]
    pub values_in: String,
    /// How the solve ended, written as the variant's name (`"Solved"`,
    /// `"MaxIterations"`, …).
    pub status: Status,
    pub message: Option<String>,
    /// In the model's sense (a `maximize` objective as it is, not negated).
    pub objective: f64,
    #[serde(default)]
    pub objective_unit: ValueUnit,
    pub iterations: usize,
    pub solve_time_s: f64,
    pub timings: Timings,
    pub n_variables: usize,
    pub n_constraints: usize,
    pub constraint_violation: f64,
    pub dual_infeasibility: f64,
    /// The design variables (`chord[0]`, `A_hx`).
    pub design: BTreeMap<String, f64>,
    /// The outputs of the static blocks at the final design (`aero.CLa`, …).
    #[serde(default)]
    pub statics: BTreeMap<String, f64>,
    /// The analysis fields of the static blocks that the NLP carries as
    /// variables (`aero.a1.CL`), at the final design. Files written before
    /// this field list them under `design`.
    #[serde(default)]
    pub static_fields: BTreeMap<String, f64>,
    /// The unit of every value of `design`, `statics` and `static_fields`, by name.
    #[serde(default)]
    pub units: BTreeMap<String, ValueUnit>,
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
    /// The error estimate of the grid, per phase and segment
    /// (`crate::ocp::mesh::estimate`).
    #[serde(default)]
    pub mesh_error: Vec<PhaseError>,
    /// The passes of a mesh refinement (`refine` setting), the last one this
    /// solution's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Refinement>,
}

/// How a mesh refinement ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RefineOutcome {
    /// Every segment's error is within the tolerance.
    Converged,
    /// The next grid would have had more segments than `max_segments`.
    SegmentCap,
    /// `refine_passes` solves were made.
    PassLimit,
    /// A pass's solve did not succeed; its solution is the one written.
    SolveFailed,
}

impl RefineOutcome {
    /// What it means, for the summary and the report.
    pub fn describe(self) -> &'static str {
        match self {
            RefineOutcome::Converged => "every segment within the tolerance",
            RefineOutcome::SegmentCap => {
                "stopped at the segment cap (`max_segments`) above the tolerance"
            }
            RefineOutcome::PassLimit => {
                "stopped at the pass limit (`refine_passes`) above the tolerance"
            }
            RefineOutcome::SolveFailed => "stopped: a pass's solve did not succeed",
        }
    }
}

/// One solve of a mesh refinement.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RefinePass {
    /// Segments of all phases together.
    pub segments: usize,
    /// The segment orders of each phase.
    pub orders: Vec<Vec<usize>>,
    pub n_variables: usize,
    pub status: Status,
    pub objective: f64,
    pub max_error: f64,
    pub iterations: usize,
    pub solve_time_s: f64,
}

/// A mesh refinement: its tolerance, how it ended and its passes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Refinement {
    pub tolerance: f64,
    pub max_segments: usize,
    pub outcome: RefineOutcome,
    pub passes: Vec<RefinePass>,
    /// The time of all passes together.
    pub total_time_s: f64,
}

impl SolutionFile {
    /// The time histories of the phases, in phase order.
    pub fn histories(&self) -> Vec<PhaseHistory> {
        self.phases.iter().map(|p| p.history.clone()).collect()
    }

    /// Every number equal to `marker` becomes NaN (see `io::read_solution`).
    pub(crate) fn restore_non_finite(&mut self, marker: f64) {
        let fix = |x: &mut f64| {
            if *x == marker {
                *x = f64::NAN;
            }
        };
        let fix_all = |v: &mut Vec<f64>| v.iter_mut().for_each(fix);
        for x in [
            &mut self.objective,
            &mut self.solve_time_s,
            &mut self.constraint_violation,
            &mut self.dual_infeasibility,
        ] {
            fix(x);
        }
        self.design.values_mut().for_each(fix);
        self.statics.values_mut().for_each(fix);
        self.static_fields.values_mut().for_each(fix);
        for p in &mut self.phases {
            for x in [&mut p.t0, &mut p.duration, &mut p.tf] {
                fix(x);
            }
            let h = &mut p.history;
            fix(&mut h.t0);
            fix(&mut h.duration);
            fix_all(&mut h.time);
            for s in h
                .states
                .iter_mut()
                .chain(&mut h.controls)
                .chain(&mut h.algebraics)
                .chain(&mut h.outputs)
            {
                fix_all(&mut s.values);
            }
        }
        for c in &mut self.constraints {
            fix(&mut c.max_violation);
            fix(&mut c.max_multiplier);
            fix_all(&mut c.active_times);
        }
        self.violated.iter_mut().for_each(|(_, v)| fix(v));
        fix_all(&mut self.variables);
        fix_all(&mut self.multipliers.constraints);
        fix_all(&mut self.multipliers.lower_bounds);
        fix_all(&mut self.multipliers.upper_bounds);
        for p in &mut self.mesh_error {
            fix(&mut p.max_error);
            p.segments.iter_mut().for_each(|s| fix(&mut s.error));
        }
        if let Some(r) = &mut self.refinement {
            r.passes.iter_mut().for_each(|p| fix(&mut p.max_error));
        }
    }

    /// The value of a design variable or static-block field by name (files
    /// written before `static_fields` hold both in `design`).
    pub fn design_value(&self, name: &str) -> Option<f64> {
        self.design
            .get(name)
            .or_else(|| self.static_fields.get(name))
            .copied()
    }

    /// The unit of a value of `design`, `statics` or `static_fields`: the
    /// recorded one, or for a file written before units were recorded an
    /// unnamed SI unit.
    pub fn unit_of(&self, name: &str) -> ValueUnit {
        self.units.get(name).cloned().unwrap_or_default()
    }

    /// Display units missing from a file written before they were recorded
    /// become the SI units beside them (so values are shown as they are).
    pub(crate) fn fill_display_units(&mut self) {
        let fill = |d: &mut DisplayUnit, si: &str| {
            if d.unit.is_empty() {
                *d = DisplayUnit::si(si);
            }
        };
        for p in &mut self.phases {
            let h = &mut p.history;
            fill(&mut h.time_display, &h.time_unit);
            for s in h
                .states
                .iter_mut()
                .chain(&mut h.controls)
                .chain(&mut h.algebraics)
                .chain(&mut h.outputs)
            {
                fill(&mut s.display, &s.unit);
            }
        }
        let o = &mut self.objective_unit;
        fill(&mut o.display, &o.unit);
        for u in self.units.values_mut() {
            fill(&mut u.display, &u.unit);
        }
    }

    /// The first value a solve would start from that is not finite: a
    /// variable, a design value, or a state, control or algebraic value of
    /// a phase history.
    pub fn first_non_finite_seed(&self) -> Option<String> {
        if let Some(i) = self.variables.iter().position(|v| !v.is_finite()) {
            return Some(format!("`variables[{i}]` is {}", self.variables[i]));
        }
        if let Some((k, v)) = self
            .design
            .iter()
            .chain(&self.static_fields)
            .find(|(_, v)| !v.is_finite())
        {
            return Some(format!("design `{k}` is {v}"));
        }
        for p in &self.phases {
            let h = &p.history;
            for s in h.states.iter().chain(&h.controls).chain(&h.algebraics) {
                if let Some(k) = s.values.iter().position(|v| !v.is_finite()) {
                    return Some(format!(
                        "`{}.{}` at node {k} is {}",
                        p.name, s.name, s.values[k]
                    ));
                }
            }
        }
        None
    }
}

/// Multipliers of the NLP the optimiser saw (free variables only).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Multipliers {
    pub constraints: Vec<f64>,
    pub lower_bounds: Vec<f64>,
    pub upper_bounds: Vec<f64>,
}

/// One phase of a solution: its grid, its times and its time histories.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PhaseSummary {
    pub name: String,
    pub transcription: String,
    pub segments: usize,
    /// The largest segment order (all of them unless refined).
    pub order: usize,
    /// The order of every segment and the segment ends in phase tau
    /// (`segments + 1` values from −1 to 1).
    #[serde(default)]
    pub segment_orders: Vec<usize>,
    #[serde(default)]
    pub segment_ends: Vec<f64>,
    pub t0: f64,
    pub duration: f64,
    pub tf: f64,
    pub history: PhaseHistory,
}

impl PhaseSummary {
    /// `20x3`, or for segments of several orders `27 segments of order 3-13`.
    pub fn grid_text(&self) -> String {
        let (lo, hi) = (
            self.segment_orders
                .iter()
                .copied()
                .min()
                .unwrap_or(self.order),
            self.segment_orders
                .iter()
                .copied()
                .max()
                .unwrap_or(self.order),
        );
        if lo == hi {
            format!("{}x{}", self.segments, self.order)
        } else {
            format!("{} segments of order {lo}-{hi}", self.segments)
        }
    }
}
