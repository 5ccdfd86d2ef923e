//! Re-integration of a solved phase: the ODE is integrated with the optimal
//! controls (the exact control polynomials / B-splines of the transcription),
//! the algebraic variables solved by Newton's method at every right-hand-side
//! evaluation, and the result compared with the collocated states.

use crate::ad::JacobianPlan;
use crate::ir::Model;
use crate::ocp::collocation::{
    differentiation_matrix, interpolation_matrix, second_differentiation_matrix,
};
use crate::ocp::transcribe::{eval_map, Transcribed};
use crate::results::{PhaseSimulation, SimReport};
use crate::sim::{self, SimOptions};

/// The right-hand side of one phase at the optimum, as a function of time and
/// state.
pub struct PhaseRhs<'a> {
    tr: &'a Transcribed,
    phase: usize,
    x_full: &'a [f64],
    t0: f64,
    duration: f64,
    seg_nodes: Vec<f64>,
    /// Segment ends in phase tau.
    ends: Vec<f64>,
    jac: JacobianPlan,
    inputs: Vec<f64>,
    work: Vec<f64>,
    /// Last algebraic solution (the next Newton start).
    z_last: Vec<f64>,
    /// Largest algebraic residual seen after Newton (scaled).
    pub worst_residual: f64,
}

impl<'a> PhaseRhs<'a> {
    pub fn new(tr: &'a Transcribed, phase: usize, x_full: &'a [f64]) -> Self {
        let pm = &tr.phases[phase];
        let nloc = pm.nodes.iter().filter(|n| n.segment == 0).count();
        // Segment nodes in segment tau, recovered from the node data.
        let seg0: Vec<_> = pm.nodes.iter().take(nloc).collect();
        let c0 = seg0[0].c;
        let e0 = 2.0 * seg0[0].s - 1.0;
        let seg_nodes: Vec<f64> = seg0
            .iter()
            .map(|n| ((2.0 * n.s - 1.0) - e0) / c0 - 1.0)
            .collect();
        let nseg = pm.transcription.segments;
        let mut ends = vec![-1.0];
        for j in 0..nseg {
            let n = &pm.nodes[j * nloc];
            ends.push(2.0 * n.s - 1.0 + (1.0 - seg_nodes[0]) * n.c);
        }
        let jac = JacobianPlan::new(&pm.node_fn.tape);
        let na = pm.algebraics.len();
        PhaseRhs {
            tr,
            phase,
            x_full,
            t0: eval_map(&pm.t0, x_full),
            duration: eval_map(&pm.duration, x_full),
            seg_nodes,
            ends,
            jac,
            inputs: vec![0.0; pm.node_fn.inputs.n],
            work: vec![],
            z_last: vec![f64::NAN; na],
            worst_residual: 0.0,
        }
    }

    pub fn t0(&self) -> f64 {
        self.t0
    }
    pub fn tf(&self) -> f64 {
        self.t0 + self.duration
    }

    /// Fills the node-function inputs at time `t` and state `x` (controls
    /// from their polynomials, algebraic variables from Newton).
    fn set_inputs(&mut self, t: f64, x: &[f64]) {
        let pm = &self.tr.phases[self.phase];
        let ni = &pm.node_fn.inputs;
        let s = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        let tau = 2.0 * s - 1.0;
        let nseg = self.ends.len() - 1;
        let j = (self.ends.partition_point(|&e| e <= tau).max(1) - 1).min(nseg - 1);
        let c = (self.ends[j + 1] - self.ends[j]) / 2.0;
        let tau_seg = (tau - self.ends[j]) / c - 1.0;
        let nloc = self.seg_nodes.len();
        let inputs = &self.tr.phase_inputs[self.phase];
        let nn = pm.nodes.len();
        self.inputs[ni.s] = s;
        self.inputs[ni.c] = c;
        self.inputs[ni.t0] = self.t0;
        self.inputs[ni.duration] = self.duration;
        for (i, &p) in ni.states.iter().enumerate() {
            self.inputs[p] = x[i];
        }
        let at = [tau_seg];
        let l = interpolation_matrix(&self.seg_nodes, &at).ok();
        let d1 = differentiation_matrix(&self.seg_nodes, &at).ok();
        let d2 = second_differentiation_matrix(&self.seg_nodes, &at).ok();
        let node_vals = |i: usize| -> Vec<f64> {
            (0..nloc)
                .map(|m| eval_map(&inputs[i * nn + j * nloc + m], self.x_full))
                .collect()
        };
        for (ci, &p) in ni.controls.iter().enumerate() {
            match &pm.bsplines[ci] {
                Some((basis, cps)) => {
                    let v: Vec<f64> = cps.iter().map(|m| eval_map(m, self.x_full)).collect();
                    let dot = |k: usize| {
                        basis
                            .eval_deriv(s, k)
                            .iter()
                            .zip(&v)
                            .map(|(b, p)| b * p)
                            .sum::<f64>()
                    };
                    self.inputs[p] = dot(0);
                    self.inputs[ni.rates[ci]] = dot(1) * c / 2.0;
                    self.inputs[ni.rates2[ci]] = dot(2) * (c / 2.0) * (c / 2.0);
                }
                None => {
                    let u = node_vals(p);
                    let apply = |m: &Option<nalgebra::DMatrix<f64>>| -> f64 {
                        m.as_ref()
                            .map_or(f64::NAN, |m| (0..nloc).map(|q| m[(0, q)] * u[q]).sum())
                    };
                    self.inputs[p] = apply(&l);
                    self.inputs[ni.rates[ci]] = apply(&d1);
                    self.inputs[ni.rates2[ci]] = apply(&d2);
                }
            }
        }
        for (i, &p) in ni.designs.iter().enumerate() {
            let _ = i;
            self.inputs[p] = eval_map(&inputs[p * nn], self.x_full);
        }
        // Algebraic variables: start from the collocated polynomial (or the
        // last solution), then Newton on the residuals.
        let na = ni.algebraics.len();
        if na == 0 {
            return;
        }
        for (a, &p) in ni.algebraics.iter().enumerate() {
            let guess = if self.z_last[a].is_finite() {
                self.z_last[a]
            } else {
                let z = node_vals(p);
                l.as_ref()
                    .map_or(z[0], |m| (0..nloc).map(|q| m[(0, q)] * z[q]).sum())
            };
            self.inputs[p] = guess;
        }
        self.solve_algebraics();
    }

    /// Newton's method on the algebraic residuals, from the algebraic
    /// values in the inputs; keeps the solution (the next start) and the
    /// largest residual left.
    fn solve_algebraics(&mut self) {
        let pm = &self.tr.phases[self.phase];
        let ni = &pm.node_fn.inputs;
        let na = ni.algebraics.len();
        let res_out = &pm.node_fn.outputs.residuals;
        let tape = &pm.node_fn.tape;
        let mut y = vec![0.0; tape.n_outputs()];
        let mut vals = vec![0.0; self.jac.nnz()];
        for _ in 0..50 {
            self.jac
                .eval_with_values(tape, &self.inputs, &mut vals, &mut y);
            let r: Vec<f64> = res_out.iter().map(|&o| y[o]).collect();
            let mut jm = nalgebra::DMatrix::<f64>::zeros(na, na);
            for (e, (row, col)) in self.jac.pattern().iter().enumerate() {
                if let (Some(ri), Some(ci)) = (
                    res_out.iter().position(|&o| o == row),
                    ni.algebraics.iter().position(|&p| p == col),
                ) {
                    jm[(ri, ci)] = vals[e];
                }
            }
            let rn = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let Some(step) = jm.lu().solve(&nalgebra::DVector::from_vec(r.clone())) else {
                break;
            };
            for (a, &p) in ni.algebraics.iter().enumerate() {
                self.inputs[p] -= step[a];
            }
            let scale = ni
                .algebraics
                .iter()
                .map(|&p| self.inputs[p].abs())
                .fold(1.0, f64::max);
            if step.amax() <= 1e-13 * scale || rn == 0.0 {
                break;
            }
        }
        self.jac
            .eval_with_values(tape, &self.inputs, &mut vals, &mut y);
        let rn = res_out.iter().map(|&o| y[o].abs()).fold(0.0, f64::max);
        self.worst_residual = self.worst_residual.max(rn);
        for (a, &p) in ni.algebraics.iter().enumerate() {
            self.z_last[a] = self.inputs[p];
        }
    }

    /// The algebraic variables solved at the last call of [`PhaseRhs::rates`].
    pub fn algebraics(&self) -> &[f64] {
        &self.z_last
    }

    /// `dx/dt` at `(t, x)`.
    pub fn rates(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.set_inputs(t, x);
        let pm = &self.tr.phases[self.phase];
        let tape = &pm.node_fn.report_tape;
        let mut y = vec![0.0; tape.n_outputs()];
        tape.eval(&self.inputs, &mut y, &mut self.work);
        dx.copy_from_slice(&y[..dx.len()]);
    }
}

/// Why a simulation failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error("phase `{phase}`: {message}")]
    Integrator { phase: String, message: String },
}

/// Re-integrates every phase of a transcribed solution from its collocated
/// initial state, and compares with the collocated states at the nodes.
pub fn simulate(
    tr: &Transcribed,
    model: &Model,
    x_full: &[f64],
    rtol: f64,
    stiff: bool,
) -> Result<SimReport, SimulateError> {
    let hist = crate::ocp::solution::histories(tr, model, x_full);
    let mut phases = vec![];
    for (p, h) in hist.iter().enumerate() {
        let mut rhs = PhaseRhs::new(tr, p, x_full);
        let x0: Vec<f64> = h.states.iter().map(|s| s.values[0]).collect();
        let opts = SimOptions {
            rtol,
            atol: rtol * 1e-2,
            ..SimOptions::default()
        };
        let f = |t: f64, x: &[f64], dx: &mut [f64]| rhs.rates(t, x, dx);
        let res = if stiff {
            sim::implicit::integrate(f, None, h.time[0], &x0, &h.time, &opts)
        } else {
            sim::rk45::integrate(f, h.time[0], &x0, &h.time, &opts)
        }
        .map_err(|e| SimulateError::Integrator {
            phase: h.name.clone(),
            message: e.to_string(),
        })?;
        // States, then the algebraic variables solved (Newton) at the
        // simulated states: both are compared with the collocation.
        let ns = x0.len();
        let mut simulated: Vec<Vec<f64>> = (0..ns)
            .map(|i| res.x.iter().map(|x| x[i]).collect())
            .collect();
        let na = h.algebraics.len();
        if na > 0 {
            let mut alg = vec![Vec::with_capacity(res.x.len()); na];
            let mut dx = vec![0.0; ns];
            for (t, x) in res.t.iter().zip(&res.x) {
                rhs.rates(*t, x, &mut dx);
                for (a, v) in alg.iter_mut().zip(rhs.algebraics()) {
                    a.push(*v);
                }
            }
            simulated.extend(alg);
        }
        let collocated: Vec<Vec<f64>> = h
            .states
            .iter()
            .chain(&h.algebraics)
            .map(|s| s.values.clone())
            .collect();
        let ns = ns + na;
        let max_abs_diff: Vec<f64> = (0..ns)
            .map(|i| {
                simulated[i]
                    .iter()
                    .zip(&collocated[i])
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let max_rel_diff = (0..ns)
            .map(|i| max_abs_diff[i] / collocated[i].iter().map(|v| v.abs()).fold(1.0, f64::max))
            .collect();
        phases.push(PhaseSimulation {
            phase: h.name.clone(),
            time: h.time.clone(),
            time_display: h.time_display.clone(),
            state_names: h
                .states
                .iter()
                .chain(&h.algebraics)
                .map(|s| s.name.clone())
                .collect(),
            displays: h
                .states
                .iter()
                .chain(&h.algebraics)
                .map(|s| s.display.clone())
                .collect(),
            simulated,
            collocated,
            max_abs_diff,
            max_rel_diff,
            steps: res.stats.accepted,
            worst_residual: rhs.worst_residual,
        });
    }
    Ok(SimReport { phases })
}
