//! The contents of `solution.json`. The field names are the file format:
//! earlier solution files are read back by `--init`, `mdl simulate` and the
//! `results` declarations of later studies.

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

/// Everything `mdl solve` writes to `solution.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolutionFile {
    pub model: String,
    /// How the solve ended, written as the variant's name (`"Solved"`,
    /// `"MaxIterations"`, …).
    pub status: Status,
    pub message: Option<String>,
    pub objective: f64,
    pub iterations: usize,
    pub solve_time_s: f64,
    pub timings: Timings,
    pub n_variables: usize,
    pub n_constraints: usize,
    pub constraint_violation: f64,
    pub dual_infeasibility: f64,
    pub design: BTreeMap<String, f64>,
    /// The outputs of the static blocks at the final design (`aero.CLa`, …).
    #[serde(default)]
    pub statics: BTreeMap<String, f64>,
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

impl SolutionFile {
    /// The time histories of the phases, in phase order.
    pub fn histories(&self) -> Vec<PhaseHistory> {
        self.phases.iter().map(|p| p.history.clone()).collect()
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
    pub order: usize,
    pub t0: f64,
    pub duration: f64,
    pub tf: f64,
    pub history: PhaseHistory,
}
