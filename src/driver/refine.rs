//! The mesh refinement loop: solve, estimate the error of every segment,
//! refine the phases whose segments are above the tolerance (ph,
//! `ocp::mesh`), solve again from the previous solution, until every
//! segment is within the tolerance, the next grid would pass the segment
//! cap, the pass limit is reached or a solve fails. Each pass is logged and
//! recorded in the solution file's `refinement`.

use super::{DriverError, GridOverride, Run, SolveOutcome, Start};
use crate::ocp::mesh::{max_error, refine_phase, OrderLimits};
use crate::results::{RefineOutcome, RefinePass, Refinement};
use crate::solve::PrintLevel;

/// Refines from the solve `first` (already made on the declared grid).
pub(super) fn refine(run: &Run, first: SolveOutcome) -> Result<SolveOutcome, DriverError> {
    let tset = run.tset;
    let tol = tset.refine;
    let limits = OrderLimits {
        min: tset.refine_min_order,
        max: tset.refine_max_order,
    };
    let mut passes = vec![pass_of(&first)];
    let mut time = first.file.solve_time_s;
    log(run, 1, &passes[0]);
    let mut current = first;
    let mut previous: Vec<crate::ocp::mesh::PhaseError> = vec![];
    let outcome = loop {
        if !current.solution.status.is_success() {
            break RefineOutcome::SolveFailed;
        }
        let errors = &current.file.mesh_error;
        if max_error(errors) <= tol {
            break RefineOutcome::Converged;
        }
        if passes.len() >= tset.refine_passes {
            break RefineOutcome::PassLimit;
        }
        let phases = &current.transcribed.phases;
        let grid = GridOverride {
            phases: phases
                .iter()
                .zip(errors)
                .enumerate()
                .map(|(p, (pm, e))| {
                    let before = previous.get(p);
                    Some(
                        refine_phase(&pm.transcription, &pm.grid, e, before, tol, limits)
                            .unwrap_or_else(|| pm.transcription.clone()),
                    )
                })
                .collect(),
            ..run.opts.grid.clone()
        };
        let segments: usize = grid.phases.iter().flatten().map(|t| t.segments).sum();
        if segments > tset.max_segments {
            break RefineOutcome::SegmentCap;
        }
        let next = run.solve_grid(
            &grid,
            Start::Previous(&current.transcribed, &current.x_full),
        )?;
        time += next.file.solve_time_s;
        previous = std::mem::take(&mut current.file.mesh_error);
        passes.push(pass_of(&next));
        log(run, passes.len(), &passes[passes.len() - 1]);
        current = next;
    };
    current.file.refinement = Some(Refinement {
        tolerance: tol,
        max_segments: tset.max_segments,
        outcome,
        passes,
        total_time_s: time,
    });
    Ok(current)
}

/// The record of one pass.
fn pass_of(o: &SolveOutcome) -> RefinePass {
    RefinePass {
        segments: o
            .transcribed
            .phases
            .iter()
            .map(|p| p.grid.num_segments)
            .sum(),
        orders: o
            .transcribed
            .phases
            .iter()
            .map(|p| p.grid.orders.clone())
            .collect(),
        n_variables: o.file.n_variables,
        status: o.file.status,
        objective: o.file.objective,
        max_error: max_error(&o.file.mesh_error),
        iterations: o.file.iterations,
        solve_time_s: o.file.solve_time_s,
    }
}

/// One line per pass, on the solver's log (print level `summary` and up).
fn log(run: &Run, pass: usize, p: &RefinePass) {
    if run.settings.print_level >= PrintLevel::Summary {
        eprintln!(
            "refinement pass {pass}: {} segments, {} variables, {:?} in {} iterations, \
             objective {:.10e}, max error {:.2e}, {:.2} s",
            p.segments,
            p.n_variables,
            p.status,
            p.iterations,
            p.objective,
            p.max_error,
            p.solve_time_s
        );
    }
}
