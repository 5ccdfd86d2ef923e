//! The error estimate of a solved grid, per segment (Patterson, Hager & Rao
//! 2015, §3; Dymos' `check_error`). In a segment of order n the collocated
//! state `X(σ)` (the polynomial through its node values) is compared with the
//! state integrated from the dynamics at n + 1 Legendre–Gauss–Radau points
//! and the segment's end:
//!
//! `X̂(σ_j) = X(σ_0) + (dt/dσ) ∫_{σ_0}^{σ_j} f(X, u, z, t) dσ`,
//!
//! the integral taken by the integration matrix on those n + 2 points, the
//! controls as the solution parameterises them and the algebraic variables
//! solved from their residuals at each point. The error of a state at a point
//! is `|X̂ − X| / (1 + max |X|)`, the maximum over the phase's nodes in the
//! denominator (Dymos' relative error); a segment's error is the largest over
//! its states and points.

use super::sample::PhaseSample;
use super::{PhaseError, SegmentError};
use crate::ir::Model;
use crate::ocp::collocation::{integration_matrix, lgr, CollocationError};
use crate::ocp::consistent::PointSolver;
use crate::ocp::transcribe::Transcribed;

/// The error estimate of every phase of the solution `x_full` (assembly
/// indexing) of `tr`.
pub fn estimate(tr: &Transcribed, model: &Model, x_full: &[f64]) -> Vec<PhaseError> {
    (0..tr.phases.len())
        .map(|p| phase_error(tr, model, p, x_full))
        .collect()
}

fn phase_error(tr: &Transcribed, model: &Model, p: usize, x_full: &[f64]) -> PhaseError {
    let sample = PhaseSample::new(tr, p, x_full);
    let pm = sample.pm;
    let ni = &pm.node_fn.inputs;
    let names: Vec<&str> = model.phases[p]
        .states
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    let scale: Vec<f64> = ni
        .states
        .iter()
        .map(|&i| {
            1.0 + sample
                .node_inputs
                .iter()
                .map(|v| v[i].abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let solver = PointSolver::new(pm);
    let grid = &pm.grid;
    let segments = (0..grid.num_segments)
        .map(|s| {
            let (error, state) =
                segment_error(&sample, solver.as_ref(), s, &scale).unwrap_or((f64::INFINITY, None));
            SegmentError {
                tau: [grid.segment_ends[s], grid.segment_ends[s + 1]],
                order: grid.orders[s],
                error,
                state: state.map(|i| names[i].to_string()),
            }
        })
        .collect::<Vec<_>>();
    let max_error = segments.iter().map(|s| s.error).fold(0.0, nan_max);
    PhaseError {
        phase: pm.name.clone(),
        max_error,
        segments,
    }
}

/// A NaN wins, so an estimate that could not be evaluated is never taken
/// for a small one.
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The error of segment `s` and the state where it is largest.
fn segment_error(
    sample: &PhaseSample,
    solver: Option<&PointSolver>,
    s: usize,
    scale: &[f64],
) -> Result<(f64, Option<usize>), CollocationError> {
    let pm = sample.pm;
    let grid = &pm.grid;
    let ni = &pm.node_fn.inputs;
    let mut sigma = lgr(grid.orders[s] + 1)?.nodes;
    sigma.push(1.0);
    let mut points = sample.inputs_at(s, &sigma)?;
    if let Some(solver) = solver {
        for v in &mut points {
            solver.solve(v);
        }
    }
    // The physical state rates at every point (the report tape's first outputs).
    let tape = &pm.node_fn.report_tape;
    let m = sigma.len();
    let mut x = vec![0.0; ni.n * m];
    for (q, v) in points.iter().enumerate() {
        for (i, &vi) in v.iter().enumerate() {
            x[i * m + q] = vi;
        }
    }
    let mut y = vec![0.0; tape.n_outputs() * m];
    let mut work = vec![];
    tape.eval_batch(m, &x, &mut y, &mut work);
    let duration = points[0][ni.duration];
    let dt_dsigma = 0.5 * duration * grid.segment_fractions[s];
    let integrate = integration_matrix(&sigma)?;
    let mut worst = (0.0, None);
    for (i, &input) in ni.states.iter().enumerate() {
        let x0 = points[0][input];
        for j in 1..m {
            let integral: f64 = (0..m).map(|l| integrate[(j, l)] * y[i * m + l]).sum();
            let e = (x0 + dt_dsigma * integral - points[j][input]).abs() / scale[i];
            if !e.is_finite() {
                return Ok((f64::NAN, Some(i)));
            }
            if worst.1.is_none() || e > worst.0 {
                worst = (e, Some(i));
            }
        }
    }
    Ok(worst)
}
