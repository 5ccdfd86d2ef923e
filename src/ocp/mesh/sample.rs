//! A transcribed phase's solution as functions of time: in every segment the
//! states and algebraic variables are the Lagrange polynomials through their
//! values at the segment's nodes, node-wise controls the polynomials through
//! their control input nodes (with their derivatives), B-spline controls their
//! spline. [`PhaseSample::inputs_at`] gives the node function's inputs at any
//! points of a segment, so the node function can be evaluated off the grid.

use crate::ocp::collocation::{
    differentiation_matrix, interpolation_matrix, second_differentiation_matrix, CollocationError,
};
use crate::ocp::transcribe::{eval_map, PhaseMap, Transcribed};

/// One phase of a solution, read at its nodes.
pub(crate) struct PhaseSample<'a> {
    pub(crate) pm: &'a PhaseMap,
    /// `[node][input]`: the node function's inputs at every node.
    pub(crate) node_inputs: Vec<Vec<f64>>,
    /// The control points of each B-spline control (`None`: node-wise).
    splines: Vec<Option<Vec<f64>>>,
}

impl<'a> PhaseSample<'a> {
    /// Phase `p` of `tr` at the full variable vector `x_full`.
    pub(crate) fn new(tr: &'a Transcribed, p: usize, x_full: &[f64]) -> Self {
        let pm = &tr.phases[p];
        let (ni, nn) = (pm.node_fn.inputs.n, pm.nodes.len());
        let maps = &tr.phase_inputs[p];
        let node_inputs = (0..nn)
            .map(|k| {
                (0..ni)
                    .map(|i| eval_map(&maps[i * nn + k], x_full))
                    .collect()
            })
            .collect();
        let splines = pm
            .bsplines
            .iter()
            .map(|b| {
                b.as_ref()
                    .map(|(_, cps)| cps.iter().map(|m| eval_map(m, x_full)).collect())
            })
            .collect();
        PhaseSample {
            pm,
            node_inputs,
            splines,
        }
    }

    /// The node function's inputs at the segment-tau points `sigma` of segment
    /// `seg` (algebraic variables interpolated, not solved).
    pub(crate) fn inputs_at(
        &self,
        seg: usize,
        sigma: &[f64],
    ) -> Result<Vec<Vec<f64>>, CollocationError> {
        let pm = self.pm;
        let grid = &pm.grid;
        let ni = &pm.node_fn.inputs;
        let layout = &grid.segments[seg];
        let nodes: Vec<usize> = layout.nodes.clone().collect();
        let stau: Vec<f64> = nodes.iter().map(|&k| grid.stau[k]).collect();
        let l_all = interpolation_matrix(&stau, sigma)?;
        let c_in: Vec<f64> = layout.control_input.iter().map(|&k| grid.stau[k]).collect();
        let (l_c, d_c, d2_c) = (
            interpolation_matrix(&c_in, sigma)?,
            differentiation_matrix(&c_in, sigma)?,
            second_differentiation_matrix(&c_in, sigma)?,
        );
        let (a, b) = (grid.segment_ends[seg], grid.segment_ends[seg + 1]);
        let fraction = grid.segment_fractions[seg];
        let first = &self.node_inputs[nodes[0]];
        let mut out = Vec::with_capacity(sigma.len());
        for (q, &sg) in sigma.iter().enumerate() {
            let tau = a + 0.5 * (sg + 1.0) * (b - a);
            let s = 0.5 * (tau + 1.0);
            let mut v = first.clone();
            v[ni.s] = s;
            v[ni.c] = fraction;
            let through = |input: usize, l: &nalgebra::DMatrix<f64>, at: &[usize]| -> f64 {
                at.iter()
                    .enumerate()
                    .map(|(j, &k)| l[(q, j)] * self.node_inputs[k][input])
                    .sum()
            };
            for &i in ni.states.iter().chain(&ni.algebraics) {
                v[i] = through(i, &l_all, &nodes);
            }
            for (c, &i) in ni.controls.iter().enumerate() {
                match &self.splines[c] {
                    None => {
                        let at = &layout.control_input;
                        v[i] = through(i, &l_c, at);
                        v[ni.rates[c]] = through(i, &d_c, at);
                        v[ni.rates2[c]] = through(i, &d2_c, at);
                    }
                    Some(points) => {
                        let Some((basis, _)) = &pm.bsplines[c] else {
                            continue;
                        };
                        let spline = |d: usize| -> f64 {
                            let (first, vals) = basis.eval_sparse(s, d);
                            let scale = (fraction / 2.0).powi(d as i32);
                            vals.iter()
                                .enumerate()
                                .map(|(j, w)| w * points[first + j])
                                .sum::<f64>()
                                * scale
                        };
                        v[i] = spline(0);
                        v[ni.rates[c]] = spline(1);
                        v[ni.rates2[c]] = spline(2);
                    }
                }
            }
            out.push(v);
        }
        Ok(out)
    }
}
