//! ph mesh refinement (Patterson, Hager & Rao 2015, "A ph mesh refinement
//! method for optimal control", OCAM 36(4), §4): a segment of order N whose
//! error e is above the tolerance needs about `P = ⌈log(e/tol) / log N⌉` more
//! collocation points (the error of a smooth solution falls like `N^−N`).
//! If `N + P` is within the largest order the segment takes it; otherwise the
//! solution is not smooth enough there and the segment is split into
//! `max(⌈(N + P)/N_min⌉, 2)` equal segments of the smallest order. Segments
//! within the tolerance keep their order and length. Gauss–Lobatto orders
//! are odd (a new order is rounded up).
//!
//! A segment whose order was raised in the previous pass but whose error
//! fell by less than the square root of the predicted factor (`N_prev^ΔN`)
//! is not smooth there, whatever its order: it is split, as in the
//! nonsmoothness test of Liu, Hager & Rao (2015, J. Franklin Inst. 352(10)),
//! instead of being raised one order a pass up to the largest.
//!
//! A refined grid is seeded from the previous solution through its
//! polynomials ([`seed`]), not by linear interpolation of the node values.

use super::sample::PhaseSample;
use super::PhaseError;
use crate::ir::{Transcription, TranscriptionKind};
use crate::ocp::grid::Grid;
use crate::ocp::solution::set_map;
use crate::ocp::transcribe::{eval_map, Transcribed};

/// The orders a refined segment may take.
#[derive(Clone, Copy, Debug)]
pub struct OrderLimits {
    pub min: usize,
    pub max: usize,
}

/// Segments one split may make at most (an error that could not be
/// estimated splits in two).
const MAX_SPLIT: usize = 8;

/// The refined transcription of a phase on `grid` with segment errors
/// `errors` (and those of the pass before, `previous`), or `None` when every
/// segment is within `tol`.
pub fn refine_phase(
    t: &Transcription,
    grid: &Grid,
    errors: &PhaseError,
    previous: Option<&PhaseError>,
    tol: f64,
    limits: OrderLimits,
) -> Option<Transcription> {
    let odd = t.kind == TranscriptionKind::GaussLobatto;
    let fit = |n: usize| if odd && n.is_multiple_of(2) { n + 1 } else { n };
    let (min, max) = (fit(limits.min), limits.max);
    let mut ends = vec![grid.segment_ends[0]];
    let mut orders = vec![];
    let mut changed = false;
    for (s, e) in errors.segments.iter().enumerate() {
        let (a, b) = (grid.segment_ends[s], grid.segment_ends[s + 1]);
        let n = grid.orders[s];
        if e.error <= tol {
            ends.push(b);
            orders.push(n);
            continue;
        }
        changed = true;
        let stalled = previous.is_some_and(|prev| {
            prev.segments.iter().any(|q| {
                let same = (q.tau[0] - a).abs() <= 1e-12 && (q.tau[1] - b).abs() <= 1e-12;
                let predicted = (q.order as f64).powi(n as i32 - q.order as i32);
                same && q.order < n && q.error / e.error < predicted.sqrt()
            })
        });
        let (order, pieces) = if e.error.is_finite() {
            let p = ((e.error / tol).ln() / (n as f64).ln()).ceil().max(1.0) as usize;
            let wanted = fit(n + p);
            if wanted <= max && !stalled {
                (wanted, 1)
            } else {
                (min, wanted.div_ceil(min).clamp(2, MAX_SPLIT))
            }
        } else {
            (n, 2)
        };
        for k in 1..=pieces {
            let end = if k == pieces {
                b
            } else {
                a + (b - a) * k as f64 / pieces as f64
            };
            ends.push(end);
            orders.push(order);
        }
    }
    changed.then(|| Transcription {
        kind: t.kind,
        segments: orders.len(),
        order: orders.iter().copied().max().unwrap_or(t.order),
        segment_ends: Some(ends),
        segment_orders: Some(orders),
    })
}

/// Sets the variables of `new` (`x_new`, assembly indexing) from the solution
/// `x_old` of `old`, a transcription of the same model on another grid: the
/// design variables and times as they are, the states, algebraic variables
/// and node-wise controls from their polynomials at the new nodes, the
/// B-spline control points as they are.
pub fn seed(old: &Transcribed, x_old: &[f64], new: &Transcribed, x_new: &mut [f64]) {
    for (&jo, &jn) in old.design_vars.iter().zip(&new.design_vars) {
        x_new[jn] = x_old[jo];
    }
    for (p, (po, pn)) in old.phases.iter().zip(&new.phases).enumerate() {
        set_map(x_new, &pn.t0, eval_map(&po.t0, x_old));
        set_map(x_new, &pn.duration, eval_map(&po.duration, x_old));
        let sample = PhaseSample::new(old, p, x_old);
        let ni = &po.node_fn.inputs;
        for (k, &tau) in pn.grid.tau.iter().enumerate() {
            let Some(s) = po.grid.segment_of_tau(tau) else {
                continue;
            };
            let (a, b) = (po.grid.segment_ends[s], po.grid.segment_ends[s + 1]);
            let sigma = (2.0 * (tau - a) / (b - a) - 1.0).clamp(-1.0, 1.0);
            let Ok(at) = sample.inputs_at(s, &[sigma]) else {
                continue;
            };
            let v = &at[0];
            for (maps, inputs) in [
                (&pn.states, &ni.states),
                (&pn.algebraics, &ni.algebraics),
                (&pn.controls, &ni.controls),
            ] {
                for (per_node, &i) in maps.iter().zip(inputs) {
                    set_map(x_new, &per_node[k], v[i]);
                }
            }
        }
        for (bo, bn) in po.bsplines.iter().zip(&pn.bsplines) {
            if let (Some((_, cold)), Some((_, cnew))) = (bo, bn) {
                for (mo, mn) in cold.iter().zip(cnew) {
                    set_map(x_new, mn, eval_map(mo, x_old));
                }
            }
        }
    }
}
