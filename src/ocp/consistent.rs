//! Consistent algebraic variables for a starting point: at every node, with
//! the states, controls and design variables as they are, the algebraic
//! variables are solved from their residual equations by a damped Newton
//! method (the "consistent initialisation" of a semi-explicit index-1 DAE,
//! Brenan, Campbell & Petzold 1996, §5.3.4). Linear guesses of states and
//! controls are cheap to write; linear guesses of implicit quantities (an
//! angle of attack, a motor duty cycle, a bus voltage, coolant temperatures)
//! are usually far from any solution of their equations — on the coupled
//! Explorer study the motor current at the guess was −200 A where the
//! constraint is `i_m >= 0` — and then the first linearisation of the NLP is
//! inconsistent.
//!
//! A node keeps its guess when Newton does not converge (singular Jacobian,
//! no decrease, a value outside the algebraic's bounds).

use super::transcribe::{eval_map, Transcribed};
use crate::ad::JacobianPlan;
use crate::ir::Model;

/// Newton iterations per node.
const MAX_NEWTON: usize = 40;
/// Accepted residual (the residuals are scaled by their `ref`).
const RESIDUAL_TOL: f64 = 1e-9;

/// What [`make_algebraics_consistent`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ConsistencyReport {
    /// Nodes whose algebraic variables were replaced by the Newton solution.
    pub solved: usize,
    /// Nodes that kept their guess.
    pub kept: usize,
    /// Largest residual over all nodes before.
    pub residual_before: f64,
    /// Largest residual over the solved nodes after (over kept ones, their
    /// unchanged residual).
    pub residual_after: f64,
}

/// The Newton solve of a phase's algebraic variables at one point, from the
/// node function's residual outputs.
pub(crate) struct PointSolver<'a> {
    tape: &'a crate::ad::Tape,
    plan: JacobianPlan,
    /// `(Jacobian entry, residual, algebraic)` of every d(residual)/d(algebraic).
    entries: Vec<(usize, usize, usize)>,
    residuals: &'a [usize],
    algebraics: &'a [usize],
}

/// The outcome of [`PointSolver::solve`].
pub(crate) struct PointSolve {
    /// Largest residual before and after.
    pub(crate) before: f64,
    pub(crate) after: f64,
    pub(crate) converged: bool,
}

impl<'a> PointSolver<'a> {
    /// The solver of `pm`'s algebraic variables, `None` when the phase has none.
    pub(crate) fn new(pm: &'a crate::ocp::transcribe::PhaseMap) -> Option<Self> {
        let ni = &pm.node_fn.inputs;
        let na = ni.algebraics.len();
        let residuals = &pm.node_fn.outputs.residuals;
        if na == 0 || residuals.len() != na {
            return None;
        }
        let tape = &pm.node_fn.tape;
        let plan = JacobianPlan::new(tape);
        let entries = plan
            .pattern()
            .iter()
            .enumerate()
            .filter_map(|(e, (row, col))| {
                let ri = residuals.iter().position(|&o| o == row)?;
                let ci = ni.algebraics.iter().position(|&p| p == col)?;
                Some((e, ri, ci))
            })
            .collect();
        Some(PointSolver {
            tape,
            plan,
            entries,
            residuals,
            algebraics: &ni.algebraics,
        })
    }

    /// Damped Newton on the algebraic entries of the node-function `inputs`
    /// (updated in place when the residual decreases).
    pub(crate) fn solve(&self, inputs: &mut [f64]) -> PointSolve {
        let na = self.algebraics.len();
        let mut y = vec![0.0; self.tape.n_outputs()];
        let mut vals = vec![0.0; self.plan.nnz()];
        let residual = |inp: &[f64], y: &mut [f64], vals: &mut [f64]| -> f64 {
            self.plan.eval_with_values(self.tape, inp, vals, y);
            self.residuals
                .iter()
                .map(|&o| y[o].abs())
                .fold(0.0, f64::max)
        };
        let r0 = residual(inputs, &mut y, &mut vals);
        let mut rn = r0;
        let mut z: Vec<f64> = self.algebraics.iter().map(|&p| inputs[p]).collect();
        for _ in 0..MAX_NEWTON {
            if !(rn > RESIDUAL_TOL) {
                break;
            }
            let mut jm = nalgebra::DMatrix::<f64>::zeros(na, na);
            for &(e, ri, ci) in &self.entries {
                jm[(ri, ci)] += vals[e];
            }
            let r = nalgebra::DVector::from_iterator(na, self.residuals.iter().map(|&o| y[o]));
            let Some(step) = jm.lu().solve(&r) else {
                break;
            };
            // Backtracking on the residual's max norm.
            let mut t = 1.0;
            let mut improved = false;
            for _ in 0..12 {
                for (a, &p) in self.algebraics.iter().enumerate() {
                    inputs[p] = z[a] - t * step[a];
                }
                let rt = residual(inputs, &mut y, &mut vals);
                if rt.is_finite() && rt < rn {
                    rn = rt;
                    improved = true;
                    break;
                }
                t *= 0.5;
            }
            if !improved {
                for (a, &p) in self.algebraics.iter().enumerate() {
                    inputs[p] = z[a];
                }
                break;
            }
            for (a, &p) in self.algebraics.iter().enumerate() {
                z[a] = inputs[p];
            }
        }
        PointSolve {
            before: r0,
            after: rn,
            converged: rn <= RESIDUAL_TOL,
        }
    }
}

/// Solves the algebraic variables of every phase at every node of `x_full`
/// (assembly indexing) in place.
pub fn make_algebraics_consistent(
    tr: &Transcribed,
    model: &Model,
    x_full: &mut [f64],
) -> ConsistencyReport {
    let mut rep = ConsistencyReport::default();
    for (pi, (pm, phase)) in tr.phases.iter().zip(&model.phases).enumerate() {
        let Some(solver) = PointSolver::new(pm) else {
            continue;
        };
        let ni = &pm.node_fn.inputs;
        let maps = &tr.phase_inputs[pi];
        let nn = pm.nodes.len();
        let mut inputs = vec![0.0; ni.n];
        for k in 0..nn {
            for (i, v) in inputs.iter_mut().enumerate() {
                *v = eval_map(&maps[i * nn + k], x_full);
            }
            let r = solver.solve(&mut inputs);
            rep.residual_before = rep.residual_before.max(r.before);
            let z: Vec<f64> = ni.algebraics.iter().map(|&p| inputs[p]).collect();
            let in_bounds = phase
                .algebraics
                .iter()
                .zip(&z)
                .all(|(alg, &v)| v >= alg.bounds.lower && v <= alg.bounds.upper);
            if r.converged && in_bounds {
                for (a, per_node) in pm.algebraics.iter().enumerate() {
                    if let [(j, c)] = per_node[k].terms.as_slice() {
                        if *c != 0.0 {
                            x_full[*j] = (z[a] - per_node[k].constant) / c;
                        }
                    }
                }
                rep.solved += 1;
                rep.residual_after = rep.residual_after.max(r.after);
            } else {
                rep.kept += 1;
                rep.residual_after = rep.residual_after.max(r.before);
            }
        }
    }
    rep
}
