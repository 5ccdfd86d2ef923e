//! Blocks: one function (a compiled tape or an external evaluator)
//! evaluated over many points at once, with its derivative patterns.

use super::assembly::InputMap;
use crate::ad::{HessianPlan, JacobianPlan, Pattern, Tape};

/// A vector function computed outside the expression tapes (the static
/// blocks' wing → vortex lattice evaluation, the static evaluator), with exact
/// derivatives supplied by the evaluator itself. Dense: every output may
/// depend on every input.
///
/// On bad input (a design that cannot be meshed) an evaluator writes NaN
/// values (the optimiser then rejects the point) and keeps the reason for
/// [`External::last_error`].
pub trait External: Send {
    fn n_in(&self) -> usize;
    fn n_out(&self) -> usize;
    /// Values `y = g(x)` (`n_out`).
    fn values(&mut self, x: &[f64], y: &mut [f64]);
    /// Values and the dense Jacobian, row-major `jac[o * n_in + i] = ∂g_o/∂x_i`.
    fn jacobian(&mut self, x: &[f64], y: &mut [f64], jac: &mut [f64]);
    /// The Hessian of `Σ_o w_o g_o`, packed lower triangle row-major
    /// (`h[i (i + 1) / 2 + j]`, `j <= i`).
    fn hessian(&mut self, x: &[f64], w: &[f64], h: &mut [f64]);
    /// Why the last evaluation failed, if it did.
    fn last_error(&self) -> Option<String> {
        None
    }
}

/// What computes a block's outputs.
pub enum BlockFn {
    /// A compiled expression tape with its derivative plans.
    Tape {
        tape: Tape,
        jac: JacobianPlan,
        hess: HessianPlan,
    },
    /// An external evaluator with dense patterns.
    External {
        f: Box<dyn External>,
        jac: Pattern,
        hess: Pattern,
    },
}

/// A block function evaluated over `n_points` points, with its derivative plans.
pub struct Block {
    pub name: String,
    pub func: BlockFn,
    pub n_points: usize,
    /// `inputs[i * n_points + k]`: input `i` at point `k`.
    pub inputs: Vec<InputMap>,
}

impl Block {
    pub fn new(
        name: impl Into<String>,
        tape: Tape,
        n_points: usize,
        inputs: Vec<InputMap>,
    ) -> Self {
        assert_eq!(
            inputs.len(),
            tape.n_inputs() * n_points,
            "block input map size"
        );
        let jac = JacobianPlan::new(&tape);
        let hess = HessianPlan::new(&tape);
        Block {
            name: name.into(),
            func: BlockFn::Tape { tape, jac, hess },
            n_points,
            inputs,
        }
    }

    /// A block of an external evaluator over `n_points` points (dense patterns).
    pub fn external(
        name: impl Into<String>,
        f: Box<dyn External>,
        n_points: usize,
        inputs: Vec<InputMap>,
    ) -> Self {
        let (ni, no) = (f.n_in(), f.n_out());
        assert_eq!(inputs.len(), ni * n_points, "block input map size");
        let jac = Pattern::from_rows(ni, vec![(0..ni).collect(); no]);
        let hess = Pattern::from_rows(ni, (0..ni).map(|i| (0..=i).collect()).collect());
        Block {
            name: name.into(),
            func: BlockFn::External { f, jac, hess },
            n_points,
            inputs,
        }
    }

    pub fn n_inputs(&self) -> usize {
        match &self.func {
            BlockFn::Tape { tape, .. } => tape.n_inputs(),
            BlockFn::External { f, .. } => f.n_in(),
        }
    }
    pub fn n_outputs(&self) -> usize {
        match &self.func {
            BlockFn::Tape { tape, .. } => tape.n_outputs(),
            BlockFn::External { f, .. } => f.n_out(),
        }
    }
    /// The Jacobian pattern (outputs × inputs).
    pub fn jac_pattern(&self) -> &Pattern {
        match &self.func {
            BlockFn::Tape { jac, .. } => jac.pattern(),
            BlockFn::External { jac, .. } => jac,
        }
    }
    /// The lower-triangle Hessian pattern (inputs × inputs).
    pub fn hess_pattern(&self) -> &Pattern {
        match &self.func {
            BlockFn::Tape { hess, .. } => hess.pattern(),
            BlockFn::External { hess, .. } => hess,
        }
    }
    /// Whether the block is an [`External`] one.
    pub fn is_external(&self) -> bool {
        matches!(self.func, BlockFn::External { .. })
    }

    /// Why the last evaluation of an external block failed, if it did.
    pub fn last_error(&self) -> Option<String> {
        match &self.func {
            BlockFn::Tape { .. } => None,
            BlockFn::External { f, .. } => f.last_error(),
        }
    }

    /// Values at every point (`x`, `y` in the `[i * n_points + k]` layout).
    pub(super) fn eval_values(&mut self, x: &[f64], y: &mut [f64], work: &mut Vec<f64>) {
        let np = self.n_points;
        match &mut self.func {
            BlockFn::Tape { tape, .. } => tape.eval_batch(np, x, y, work),
            BlockFn::External { f, .. } => {
                let (ni, no) = (f.n_in(), f.n_out());
                let (mut xk, mut yk) = (vec![0.0; ni], vec![0.0; no]);
                for k in 0..np {
                    (0..ni).for_each(|i| xk[i] = x[i * np + k]);
                    f.values(&xk, &mut yk);
                    (0..no).for_each(|o| y[o * np + k] = yk[o]);
                }
            }
        }
    }

    /// Jacobian entries (`[e * n_points + k]`, CSR order of the pattern) and values.
    pub(super) fn eval_jacobian(&mut self, x: &[f64], jac: &mut [f64], y: &mut [f64]) {
        let np = self.n_points;
        match &mut self.func {
            BlockFn::Tape {
                tape, jac: plan, ..
            } => plan.eval_batch(tape, np, x, jac, y),
            BlockFn::External { f, .. } => {
                let (ni, no) = (f.n_in(), f.n_out());
                let (mut xk, mut yk, mut jk) = (vec![0.0; ni], vec![0.0; no], vec![0.0; ni * no]);
                for k in 0..np {
                    (0..ni).for_each(|i| xk[i] = x[i * np + k]);
                    f.jacobian(&xk, &mut yk, &mut jk);
                    (0..no).for_each(|o| y[o * np + k] = yk[o]);
                    (0..ni * no).for_each(|e| jac[e * np + k] = jk[e]);
                }
            }
        }
    }

    /// Hessian entries of `Σ w · outputs` (`[e * n_points + k]`, pattern order).
    pub(super) fn eval_hessian(&mut self, x: &[f64], w: &[f64], hess: &mut [f64]) {
        let np = self.n_points;
        match &mut self.func {
            BlockFn::Tape {
                tape, hess: plan, ..
            } => plan.eval_batch(tape, np, x, w, hess),
            BlockFn::External { f, .. } => {
                let (ni, no) = (f.n_in(), f.n_out());
                let nh = ni * (ni + 1) / 2;
                let (mut xk, mut wk, mut hk) = (vec![0.0; ni], vec![0.0; no], vec![0.0; nh]);
                for k in 0..np {
                    (0..ni).for_each(|i| xk[i] = x[i * np + k]);
                    (0..no).for_each(|o| wk[o] = w[o * np + k]);
                    if wk.iter().all(|&v| v == 0.0) {
                        hk.fill(0.0);
                    } else {
                        f.hessian(&xk, &wk, &mut hk);
                    }
                    (0..nh).for_each(|e| hess[e * np + k] = hk[e]);
                }
            }
        }
    }
}
