//! A structured sparse NLP: the form every transcription in `ocp` produces.
//!
//! - **Variables** with bounds, an initial point and names (already scaled:
//!   the optimiser sees `x̂ = x / ref`).
//! - **Blocks**: one compiled tape evaluated over many points at once (the
//!   collocation nodes of a phase, or a single point for model-level
//!   functions). Each input of each point is an affine map of the variables,
//!   `in[i, k] = constant + Σ c_j x̂_j`, with constant coefficients.
//! - **Rows** (constraints, and the objective as a pseudo-row) that are linear
//!   in the variables plus linear in the block outputs:
//!   `row_r = Σ a_rj x̂_j + Σ β · F_o(point k of block b)`.
//!
//! Everything nonlinear lives in the block functions, so the NLP Jacobian is
//! `A + B · J_block · M` and the Hessian of the Lagrangian is
//! `Σ_k M_kᵀ (Σ_o w_ok ∇²F_o) M_k` with weights `w = Bᵀ λ`: the sparsity
//! patterns and the scatter lists are computed once, and each evaluation is a
//! batched tape sweep plus one pass over the scatter lists.

//!
//! The parts, one idea a file: `assembly` (what a transcription writes),
//! `block` (the block functions), `reduction` (fixed variables removed),
//! `jacobian` and `hessian` (patterns and scatter lists), `schedule`
//! (block sweeps on several threads) and `convexify` (the structure-
//! preserving convexification the optimiser may ask for, and how it asks).

mod assembly;
mod block;
mod convexify;
mod hessian;
mod jacobian;
mod reduction;
mod schedule;

pub use assembly::{Assembly, Coupling, InputMap, LinearTerm, Row, OBJECTIVE};
pub use block::{Block, BlockFn, External};
pub use convexify::Convexify;
pub use reduction::Reduction;

use crate::solve::Nlp;
use hessian::{DenseLayout, HessianPlans};
use jacobian::JacobianScatter;
use schedule::{Schedule, Sweep};

/// Per-block buffers, reused across evaluations.
struct BlockWork {
    x: Vec<f64>,
    values: Vec<f64>,
    jac: Vec<f64>,
    weights: Vec<f64>,
    hess: Vec<f64>,
    tape_work: Vec<f64>,
    /// Size of the dense local Hessian, where each pattern entry goes in
    /// it, and its values (`[e * n_points + k]`, lower triangle row-major).
    n_dense: usize,
    dense_pos: Vec<Option<usize>>,
    dense: Vec<f64>,
}

impl BlockWork {
    fn new(b: &Block, layout: DenseLayout) -> Self {
        let np = b.n_points;
        let nd = layout.n;
        BlockWork {
            x: vec![0.0; b.n_inputs() * np],
            values: vec![0.0; b.n_outputs() * np],
            jac: vec![0.0; b.jac_pattern().nnz() * np],
            weights: vec![0.0; b.n_outputs() * np],
            hess: vec![0.0; b.hess_pattern().nnz() * np],
            tape_work: vec![],
            n_dense: nd,
            dense_pos: layout.pos,
            dense: vec![0.0; nd * (nd + 1) / 2 * np],
        }
    }
}

/// Evaluation counters and time spent in derivative sweeps.
#[derive(Clone, Debug, Default)]
pub struct EvalStats {
    pub n_values: usize,
    pub n_jacobians: usize,
    pub n_hessians: usize,
    pub time_values: f64,
    pub time_jacobians: f64,
    pub time_hessians: f64,
    /// Of the three times above, the part spent in external blocks (the
    /// static blocks' vortex-lattice analyses and their derivatives).
    pub time_external: f64,
}

/// The assembled problem with its sparsity patterns and scatter lists.
pub struct StructuredNlp {
    /// The assembly, with fixed variables removed (see [`Reduction`]).
    asm: Assembly,
    reduction: Reduction,
    /// Each row's constant from the fixed variables.
    row_constant: Vec<f64>,
    jacobians: JacobianScatter,
    /// The Hessian of the Lagrangian on its exact pattern (the blocks'
    /// Hessian patterns mapped to the variables), and with each block's
    /// local Hessian as a dense triangle over the inputs it uses, the
    /// pattern that [`Convexify`] may fill in.
    hessians: HessianPlans,
    work: Vec<BlockWork>,
    /// The point at which `work[..].values` were last computed.
    values_at: Option<Vec<f64>>,
    jac_at: Option<Vec<f64>>,
    /// The `(x, obj_factor, λ)` at which `work[..].hess` were last
    /// computed: the optimiser asks for the projected blocks at the point
    /// of the exact Hessian it just rejected, and the blocks' second
    /// derivatives are then reused.
    hess_at: Option<(Vec<f64>, f64, Vec<f64>)>,
    stats: EvalStats,
    /// How the local Hessian blocks are made positive semidefinite.
    convexify: Convexify,
    /// The threads the blocks are evaluated on (see [`StructuredNlp::set_threads`]).
    schedule: Schedule,
}

impl StructuredNlp {
    pub fn new(mut asm: Assembly) -> Self {
        let (reduction, row_constant) = reduction::eliminate_fixed(&mut asm);
        let jacobians = JacobianScatter::new(&asm);
        let (hessians, layouts) = HessianPlans::new(asm.var_names.len(), &asm.blocks);
        let work = asm
            .blocks
            .iter()
            .zip(layouts)
            .map(|(b, layout)| BlockWork::new(b, layout))
            .collect();
        let n_blocks = asm.blocks.len();
        StructuredNlp {
            asm,
            reduction,
            row_constant,
            jacobians,
            hessians,
            work,
            values_at: None,
            jac_at: None,
            hess_at: None,
            stats: EvalStats::default(),
            convexify: Convexify::default(),
            schedule: Schedule::new(n_blocks),
        }
    }

    /// How the fixed variables were removed: the map between the full
    /// variable vector (assembly indexing) and the free variables the
    /// optimiser sees.
    pub fn reduction(&self) -> &Reduction {
        &self.reduction
    }

    /// The transcription's starting point (free variables, scaled).
    pub fn initial_guess(&self) -> &[f64] {
        &self.asm.var_init
    }

    /// The transcription's starting point as a full variable vector.
    pub fn initial_full(&self) -> Vec<f64> {
        self.reduction.expand(&self.asm.var_init)
    }

    /// The free variables of the full vector `x_full`, each clamped into
    /// its bounds.
    pub fn reduce_into_bounds(&self, x_full: &[f64]) -> Vec<f64> {
        let mut x = self.reduction.reduce(x_full);
        for ((x, lo), hi) in x
            .iter_mut()
            .zip(&self.asm.var_lower)
            .zip(&self.asm.var_upper)
        {
            *x = x.clamp(*lo, *hi);
        }
        x
    }

    /// Evaluation counters and times so far.
    pub fn stats(&self) -> &EvalStats {
        &self.stats
    }

    /// Chooses how [`Nlp::hessian_values`] treats the blocks' local
    /// Hessians: exactly ([`Convexify::None`], the default) or made
    /// positive semidefinite (see [`Convexify`]; the module `convexify`
    /// describes how the optimiser drives it).
    pub fn set_convexify(&mut self, how: Convexify) {
        self.convexify = how;
    }

    fn fill_inputs(&mut self, x: &[f64]) {
        for (b, w) in self.asm.blocks.iter().zip(self.work.iter_mut()) {
            for (slot, map) in w.x.iter_mut().zip(&b.inputs) {
                let mut v = map.constant;
                for &(j, c) in &map.terms {
                    v += c * x[j];
                }
                *slot = v;
            }
        }
    }

    /// Block outputs at `x` (cached).
    fn ensure_values(&mut self, x: &[f64]) {
        if self.values_at.as_deref() == Some(x) {
            return;
        }
        let t = std::time::Instant::now();
        self.fill_inputs(x);
        self.stats.time_external += self.schedule.run(
            Sweep::Values,
            &mut self.asm.blocks,
            &mut self.work,
            |b, w| b.eval_values(&w.x, &mut w.values, &mut w.tape_work),
        );
        self.values_at = Some(x.to_vec());
        self.stats.n_values += 1;
        self.stats.time_values += t.elapsed().as_secs_f64();
    }

    /// Block Jacobians (and values) at `x` (cached).
    fn ensure_jacobians(&mut self, x: &[f64]) {
        if self.jac_at.as_deref() == Some(x) {
            return;
        }
        let t = std::time::Instant::now();
        self.fill_inputs(x);
        self.stats.time_external += self.schedule.run(
            Sweep::Jacobians,
            &mut self.asm.blocks,
            &mut self.work,
            |b, w| b.eval_jacobian(&w.x, &mut w.jac, &mut w.values),
        );
        self.values_at = Some(x.to_vec());
        self.jac_at = Some(x.to_vec());
        self.stats.n_jacobians += 1;
        self.stats.time_jacobians += t.elapsed().as_secs_f64();
    }

    /// Sets the number of threads the blocks are evaluated on (at least 1;
    /// the default is the machine's available parallelism). The results do
    /// not depend on it.
    pub fn set_threads(&mut self, threads: usize) {
        self.schedule.set_threads(threads);
    }

    /// The first evaluation error of an external block at the last point
    /// evaluated (`block name: message`), if any.
    pub fn evaluation_error(&self) -> Option<String> {
        self.asm
            .blocks
            .iter()
            .find_map(|b| b.last_error().map(|e| format!("{}: {e}", b.name)))
    }

    /// Value of output `o` of block `b` at point `k` after an evaluation.
    pub fn output(&self, b: usize, o: usize, k: usize) -> f64 {
        self.work[b].values[o * self.asm.blocks[b].n_points + k]
    }

    /// Evaluates the block outputs at `x` and returns them per block
    /// (layout `values[o * n_points + k]`).
    pub fn block_values(&mut self, x: &[f64]) -> Vec<Vec<f64>> {
        self.ensure_values(x);
        self.work.iter().map(|w| w.values.clone()).collect()
    }

    pub fn n_vars(&self) -> usize {
        self.asm.var_names.len()
    }
    pub fn n_rows(&self) -> usize {
        self.asm.rows.len()
    }

    fn row_values(&self, x: &[f64], c: &mut [f64]) -> f64 {
        c.copy_from_slice(&self.row_constant);
        let mut obj = self.asm.objective_constant;
        for t in &self.asm.linear {
            if t.row == OBJECTIVE {
                obj += t.coeff * x[t.var];
            } else {
                c[t.row] += t.coeff * x[t.var];
            }
        }
        for cp in &self.asm.couplings {
            let v = cp.coeff * self.output(cp.block, cp.output, cp.point);
            if cp.row == OBJECTIVE {
                obj += v;
            } else {
                c[cp.row] += v;
            }
        }
        obj
    }
}

impl Nlp for StructuredNlp {
    fn n(&self) -> usize {
        self.n_vars()
    }
    fn m(&self) -> usize {
        self.n_rows()
    }
    fn variable_bounds(&self, xl: &mut [f64], xu: &mut [f64]) {
        xl.copy_from_slice(&self.asm.var_lower);
        xu.copy_from_slice(&self.asm.var_upper);
    }
    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]) {
        for (r, row) in self.asm.rows.iter().enumerate() {
            gl[r] = row.lower;
            gu[r] = row.upper;
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.asm.var_init);
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        self.ensure_values(x);
        let lin = self
            .asm
            .linear
            .iter()
            .filter(|t| t.row == OBJECTIVE)
            .map(|t| t.coeff * x[t.var]);
        let nonlin = self
            .asm
            .couplings
            .iter()
            .filter(|c| c.row == OBJECTIVE)
            .map(|c| c.coeff * self.output(c.block, c.output, c.point));
        self.asm.objective_constant + lin.sum::<f64>() + nonlin.sum::<f64>()
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
        self.ensure_jacobians(x);
        self.jacobians.gradient.apply(&self.work, g);
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        self.ensure_values(x);
        self.row_values(x, c);
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        (self.jacobians.rows.clone(), self.jacobians.cols.clone())
    }
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) {
        self.ensure_jacobians(x);
        self.jacobians.jacobian.apply(&self.work, vals);
    }
    /// The exact pattern, unless the blocks are convexified (then the
    /// dense one, which [`Convexify`] fills in).
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let h = self.hessian_pattern(self.convexify);
        (h.rows.clone(), h.cols.clone())
    }
    fn hessian_values(&mut self, x: &[f64], obj_factor: f64, lambda: &[f64], vals: &mut [f64]) {
        let how = self.convexify;
        self.hessian_with(x, obj_factor, lambda, vals, how);
    }
    /// The dense-block pattern of [`Self::hessian_values_convexified`], when
    /// wider than the exact one: the optimiser then keeps the exact, sparser
    /// pattern for the iterations that do not need the projected blocks.
    fn hessian_structure_convexified(&self) -> Option<(Vec<usize>, Vec<usize>)> {
        let (exact, dense) = (&self.hessians.exact, &self.hessians.dense);
        (self.convexify == Convexify::None && exact.rows.len() < dense.rows.len())
            .then(|| (dense.rows.clone(), dense.cols.clone()))
    }
    /// The blocks projected onto the PSD cone ([`Convexify::Project`]).
    fn hessian_values_convexified(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        vals: &mut [f64],
    ) -> bool {
        self.hessian_with(x, obj_factor, lambda, vals, Convexify::Project);
        true
    }
    fn variable_name(&self, i: usize) -> String {
        self.asm.var_names[i].clone()
    }
    fn constraint_name(&self, j: usize) -> String {
        self.asm.rows[j].label.clone()
    }
}
