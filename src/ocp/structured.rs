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

use crate::ad::{HessianPlan, JacobianPlan, Pattern, Tape};
use crate::solve::Nlp;
use std::collections::HashMap;

/// The objective's pseudo-row index in [`LinearTerm`] and [`Coupling`].
pub const OBJECTIVE: usize = usize::MAX;

/// An input of a block at one point: `constant + Σ coeff · x̂[var]`.
#[derive(Clone, Debug, Default)]
pub struct InputMap {
    pub constant: f64,
    pub terms: Vec<(usize, f64)>,
}

impl InputMap {
    pub fn constant(v: f64) -> Self {
        InputMap {
            constant: v,
            terms: vec![],
        }
    }
    pub fn var(var: usize, coeff: f64) -> Self {
        InputMap {
            constant: 0.0,
            terms: vec![(var, coeff)],
        }
    }
}

/// A vector function computed outside the expression tapes (the static
/// blocks' wing → vortex lattice evaluation, `super::external`), with exact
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
    fn eval_values(&mut self, x: &[f64], y: &mut [f64], work: &mut Vec<f64>) {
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
    fn eval_jacobian(&mut self, x: &[f64], jac: &mut [f64], y: &mut [f64]) {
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
    fn eval_hessian(&mut self, x: &[f64], w: &[f64], hess: &mut [f64]) {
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

/// A constraint row: `lower <= row <= upper`.
#[derive(Clone, Debug)]
pub struct Row {
    pub label: String,
    pub lower: f64,
    pub upper: f64,
}

/// `row += coeff · x̂[var]`.
#[derive(Clone, Copy, Debug)]
pub struct LinearTerm {
    pub row: usize,
    pub var: usize,
    pub coeff: f64,
}

/// `row += coeff · output `output` of `block` at `point``.
#[derive(Clone, Copy, Debug)]
pub struct Coupling {
    pub row: usize,
    pub block: usize,
    pub point: usize,
    pub output: usize,
    pub coeff: f64,
}

/// The problem as assembled by a transcription, before the scatter plans.
#[derive(Default)]
pub struct Assembly {
    pub var_names: Vec<String>,
    pub var_lower: Vec<f64>,
    pub var_upper: Vec<f64>,
    pub var_init: Vec<f64>,
    pub rows: Vec<Row>,
    pub blocks: Vec<Block>,
    pub linear: Vec<LinearTerm>,
    pub couplings: Vec<Coupling>,
    /// A constant added to the objective.
    pub objective_constant: f64,
}

impl Assembly {
    /// Adds a variable and returns its index.
    pub fn add_var(&mut self, name: String, lower: f64, upper: f64, init: f64) -> usize {
        self.var_names.push(name);
        self.var_lower.push(lower);
        self.var_upper.push(upper);
        self.var_init
            .push(init.clamp(lower.min(upper), upper.max(lower)));
        self.var_names.len() - 1
    }
    /// Adds a constraint row and returns its index.
    pub fn add_row(&mut self, label: String, lower: f64, upper: f64) -> usize {
        self.rows.push(Row {
            label,
            lower,
            upper,
        });
        self.rows.len() - 1
    }
    pub fn linear(&mut self, row: usize, var: usize, coeff: f64) {
        if coeff != 0.0 {
            self.linear.push(LinearTerm { row, var, coeff });
        }
    }
    pub fn couple(&mut self, row: usize, block: usize, point: usize, output: usize, coeff: f64) {
        if coeff != 0.0 {
            self.couplings.push(Coupling {
                row,
                block,
                point,
                output,
                coeff,
            });
        }
    }
}

/// One entry of a Jacobian or gradient scatter list: `dst += factor · src`.
#[derive(Clone, Copy, Debug)]
struct Scatter {
    dst: u32,
    block: u32,
    src: u32,
    factor: f64,
}

/// A lower-triangle pattern of the NLP Hessian and the scatter list that
/// fills it from the blocks' local Hessians.
struct HessianScatter {
    rows: Vec<usize>,
    cols: Vec<usize>,
    scatter: Vec<Scatter>,
}

impl HessianScatter {
    /// Every diagonal entry first (the QP's regularisation needs them).
    fn with_diagonal(n: usize) -> (Self, HashMap<(usize, usize), u32>) {
        let index = (0..n).map(|j| ((j, j), j as u32)).collect();
        let hs = HessianScatter {
            rows: (0..n).collect(),
            cols: (0..n).collect(),
            scatter: vec![],
        };
        (hs, index)
    }

    /// Adds the terms of a local entry `(i1, i2)` (lower, `i1 >= i2`) at
    /// point `k` of `block`: `in_i = Σ c_a x̂_a`, so the entry contributes
    /// `c_a c_b` to `(a, b)` and, off the local diagonal, to `(b, a)`.
    #[allow(clippy::too_many_arguments)]
    fn add_entry(
        &mut self,
        index: &mut HashMap<(usize, usize), u32>,
        block: usize,
        src: usize,
        m1: &[(usize, f64)],
        m2: &[(usize, f64)],
        off_diagonal: bool,
    ) {
        let mut push = |a: usize, bb: usize, f: f64| {
            let key = (a.max(bb), a.min(bb));
            let dst = *index.entry(key).or_insert_with(|| {
                self.rows.push(key.0);
                self.cols.push(key.1);
                (self.rows.len() - 1) as u32
            });
            self.scatter.push(Scatter {
                dst,
                block: block as u32,
                src: src as u32,
                factor: f,
            });
        };
        if off_diagonal {
            for &(a, ca) in m1 {
                for &(bb, cb) in m2 {
                    let f = if a == bb { 2.0 } else { 1.0 };
                    push(a, bb, f * ca * cb);
                }
            }
        } else {
            for (p, &(a, ca)) in m1.iter().enumerate() {
                for &(bb, cb) in &m1[..=p] {
                    push(a, bb, ca * cb);
                }
            }
        }
    }

    /// `vals = Σ factor · source[block][src]`.
    fn apply(&self, sources: &[&[f64]], vals: &mut [f64]) {
        vals.iter_mut().for_each(|v| *v = 0.0);
        for s in &self.scatter {
            vals[s.dst as usize] += s.factor * sources[s.block as usize][s.src as usize];
        }
    }
}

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

/// Variables whose bounds are equal are removed from the NLP the optimiser
/// sees (their value enters the maps as a constant): the QP then has no
/// degenerate `l = x = u` rows.
#[derive(Clone, Debug)]
pub struct Reduction {
    /// For each variable of the assembly: its index among the free variables.
    pub free_index: Vec<Option<usize>>,
    /// For each variable of the assembly: its fixed value (meaningful when not free).
    pub fixed_value: Vec<f64>,
    /// Names of all variables of the assembly.
    pub names: Vec<String>,
}

impl Reduction {
    /// The full variable vector (assembly indexing) from the free variables.
    pub fn expand(&self, x: &[f64]) -> Vec<f64> {
        self.free_index
            .iter()
            .zip(&self.fixed_value)
            .map(|(f, &v)| f.map_or(v, |i| x[i]))
            .collect()
    }
    /// The free variables from a full vector.
    pub fn reduce(&self, full: &[f64]) -> Vec<f64> {
        let n = self.free_index.iter().filter(|f| f.is_some()).count();
        let mut x = vec![0.0; n];
        for (j, f) in self.free_index.iter().enumerate() {
            if let Some(i) = f {
                x[*i] = full[j];
            }
        }
        x
    }
}

/// Removes fixed variables from `asm` (in place) and returns the mapping.
fn eliminate_fixed(asm: &mut Assembly) -> (Reduction, Vec<f64>) {
    let n = asm.var_names.len();
    let mut free_index = vec![None; n];
    let mut next = 0;
    for j in 0..n {
        if asm.var_lower[j] < asm.var_upper[j] {
            free_index[j] = Some(next);
            next += 1;
        }
    }
    let fixed_value = asm.var_lower.clone();
    for b in &mut asm.blocks {
        for map in &mut b.inputs {
            let mut kept = Vec::with_capacity(map.terms.len());
            for &(j, c) in &map.terms {
                match free_index[j] {
                    Some(i) => kept.push((i, c)),
                    None => map.constant += c * fixed_value[j],
                }
            }
            map.terms = kept;
        }
    }
    let mut row_constant = vec![0.0; asm.rows.len()];
    let mut linear = Vec::with_capacity(asm.linear.len());
    for t in &asm.linear {
        match free_index[t.var] {
            Some(i) => linear.push(LinearTerm { var: i, ..*t }),
            None if t.row == OBJECTIVE => asm.objective_constant += t.coeff * fixed_value[t.var],
            None => row_constant[t.row] += t.coeff * fixed_value[t.var],
        }
    }
    asm.linear = linear;
    let names = std::mem::take(&mut asm.var_names);
    let keep = |v: &Vec<f64>| -> Vec<f64> {
        v.iter()
            .zip(&free_index)
            .filter(|(_, f)| f.is_some())
            .map(|(x, _)| *x)
            .collect()
    };
    asm.var_lower = keep(&asm.var_lower);
    asm.var_upper = keep(&asm.var_upper);
    asm.var_init = keep(&asm.var_init);
    asm.var_names = names
        .iter()
        .zip(&free_index)
        .filter(|(_, f)| f.is_some())
        .map(|(x, _)| x.clone())
        .collect();
    (
        Reduction {
            free_index,
            fixed_value,
            names,
        },
        row_constant,
    )
}

/// The assembled problem with its sparsity patterns and scatter lists.
pub struct StructuredNlp {
    /// The assembly, with fixed variables removed (see [`Reduction`]).
    pub asm: Assembly,
    pub reduction: Reduction,
    row_constant: Vec<f64>,
    jac_rows: Vec<usize>,
    jac_cols: Vec<usize>,
    jac_const: Vec<(u32, f64)>,
    jac_scatter: Vec<Scatter>,
    grad_const: Vec<(u32, f64)>,
    grad_scatter: Vec<Scatter>,
    /// The Hessian of the Lagrangian on its exact pattern (the blocks'
    /// Hessian patterns mapped to the variables).
    hess_exact: HessianScatter,
    /// The same with each block's local Hessian as a dense triangle over the
    /// inputs it uses, the pattern that [`Convexify`] may fill in.
    hess_dense: HessianScatter,
    work: Vec<BlockWork>,
    /// The point at which `work[..].values` were last computed.
    values_at: Option<Vec<f64>>,
    jac_at: Option<Vec<f64>>,
    /// The `(x, obj_factor, λ)` at which `work[..].hess` were last
    /// computed: the optimiser asks for the projected blocks at the point
    /// of the exact Hessian it just rejected, and the blocks' second
    /// derivatives are then reused.
    hess_at: Option<(Vec<f64>, f64, Vec<f64>)>,
    pub stats: EvalStats,
    /// How the local Hessian blocks are made positive semidefinite.
    pub convexify: Convexify,
    /// Threads the blocks are evaluated on (see [`StructuredNlp::set_threads`]).
    threads: usize,
    /// Each block's time at the last evaluation of each kind (values,
    /// Jacobians, Hessians): the thread schedule's weights.
    block_secs: [Vec<f64>; 3],
}

/// The kinds of block evaluation, indices of `block_secs`.
const VALUES: usize = 0;
const JACOBIANS: usize = 1;
const HESSIANS: usize = 2;

/// Below this total block time (seconds, at the last evaluation of the same
/// kind) the blocks run on the calling thread: a thread costs tens of
/// microseconds to start.
const PARALLEL_MIN_SECS: f64 = 2e-4;

/// Runs `f` on every block with its work vectors, spread over `threads`
/// threads when the blocks took long enough last time: largest block first
/// (by `secs`, its last time) to the least-loaded thread (Graham's LPT rule,
/// 1969). The blocks are independent, so the results do not depend on the
/// schedule. Updates `secs` and returns the external blocks' summed time.
fn for_each_block(
    blocks: &mut [Block],
    work: &mut [BlockWork],
    secs: &mut [f64],
    threads: usize,
    f: impl Fn(&mut Block, &mut BlockWork) + Sync,
) -> f64 {
    let run = |b: &mut Block, w: &mut BlockWork, s: &mut f64| {
        let t = std::time::Instant::now();
        f(b, w);
        *s = t.elapsed().as_secs_f64();
    };
    let nb = blocks.len();
    let k = threads.min(nb);
    if k <= 1 || secs.iter().sum::<f64>() < PARALLEL_MIN_SECS {
        for ((b, w), s) in blocks.iter_mut().zip(work.iter_mut()).zip(secs.iter_mut()) {
            run(b, w, s);
        }
    } else {
        let mut order: Vec<usize> = (0..nb).collect();
        order.sort_by(|&i, &j| secs[j].total_cmp(&secs[i]));
        let mut load = vec![0.0f64; k];
        let mut bin = vec![0usize; nb];
        for &i in &order {
            let t = (0..k)
                .min_by(|&a, &c| load[a].total_cmp(&load[c]))
                .unwrap_or(0);
            bin[i] = t;
            load[t] += secs[i];
        }
        let mut groups: Vec<Vec<_>> = (0..k).map(|_| Vec::new()).collect();
        for (i, ((b, w), s)) in blocks
            .iter_mut()
            .zip(work.iter_mut())
            .zip(secs.iter_mut())
            .enumerate()
        {
            groups[bin[i]].push((b, w, s));
        }
        let run = &run;
        std::thread::scope(|scope| {
            let mut groups = groups.into_iter();
            let own = groups.next().unwrap_or_default();
            for g in groups {
                scope.spawn(move || g.into_iter().for_each(|(b, w, s)| run(b, w, s)));
            }
            own.into_iter().for_each(|(b, w, s)| run(b, w, s));
        });
    }
    blocks
        .iter()
        .zip(secs.iter())
        .filter(|(b, _)| b.is_external())
        .map(|(_, s)| s)
        .sum()
}

/// Structure-preserving convexification of the Lagrangian Hessian
/// (Verschueren, Zanon, Quirynen & Diehl 2017, "Sparsity preserving
/// convexification"): each block's local Hessian at each point is replaced
/// by a positive semidefinite one with the same eigenvectors. Since the NLP
/// Hessian is `Σ_k M_kᵀ H_k M_k`, it is then positive semidefinite too, and
/// the QP stays convex without a global `δI` shift that would damp every
/// direction alike.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Convexify {
    /// The exact Hessian (the optimiser convexifies it: augmented
    /// Lagrangian, else the projected blocks of
    /// `Nlp::hessian_values_convexified`, else a shift). The default: the
    /// free-final-time collocation Hessian is indefinite in the full space
    /// (bilinear duration × rate terms) but positive definite on the null
    /// space of the defect Jacobian near a solution, and convexifying each
    /// block always over-damps the duration direction (B2 then converges
    /// only linearly).
    #[default]
    None,
    /// Eigenvalues λ → |λ| (mirroring).
    Mirror,
    /// Eigenvalues λ → max(λ, 0) (projection).
    Project,
}

/// Applies [`Convexify`] to `np` dense lower triangles of size `n`, stored
/// interleaved (`dense[e * np + k]`).
fn convexify_blocks(n: usize, np: usize, dense: &mut [f64], how: Convexify) {
    if n == 0 {
        return;
    }
    let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
    for k in 0..np {
        for i in 0..n {
            for j in 0..=i {
                let v = dense[(i * (i + 1) / 2 + j) * np + k];
                m[(i, j)] = v;
                m[(j, i)] = v;
            }
        }
        let eig = nalgebra::SymmetricEigen::new(m.clone());
        if eig.eigenvalues.iter().all(|&l| l >= 0.0) {
            continue;
        }
        let lam = eig.eigenvalues.map(|l| match how {
            Convexify::Mirror => l.abs(),
            _ => l.max(0.0),
        });
        let q = &eig.eigenvectors;
        let r = q * nalgebra::DMatrix::from_diagonal(&lam) * q.transpose();
        for i in 0..n {
            for j in 0..=i {
                dense[(i * (i + 1) / 2 + j) * np + k] = r[(i, j)];
            }
        }
    }
}

impl StructuredNlp {
    pub fn new(mut asm: Assembly) -> Self {
        let (reduction, row_constant) = eliminate_fixed(&mut asm);
        let n_rows = asm.rows.len();
        // Jacobian pattern and scatter.
        let mut jac_index: HashMap<(usize, usize), u32> = HashMap::new();
        let mut jac_rows = vec![];
        let mut jac_cols = vec![];
        let mut entry = |r: usize, j: usize, rows: &mut Vec<usize>, cols: &mut Vec<usize>| -> u32 {
            *jac_index.entry((r, j)).or_insert_with(|| {
                rows.push(r);
                cols.push(j);
                (rows.len() - 1) as u32
            })
        };
        let mut jac_const = vec![];
        let mut grad_const = vec![];
        for t in &asm.linear {
            if t.row == OBJECTIVE {
                grad_const.push((t.var as u32, t.coeff));
            } else {
                debug_assert!(t.row < n_rows);
                let e = entry(t.row, t.var, &mut jac_rows, &mut jac_cols);
                jac_const.push((e, t.coeff));
            }
        }
        let mut jac_scatter = vec![];
        let mut grad_scatter = vec![];
        for c in &asm.couplings {
            let b = &asm.blocks[c.block];
            let np = b.n_points;
            let pat = b.jac_pattern();
            let start = pat.row_ptr()[c.output];
            for (p, &i) in pat.row(c.output).iter().enumerate() {
                let src = ((start + p) * np + c.point) as u32;
                for &(j, coeff) in &b.inputs[i * np + c.point].terms {
                    let factor = c.coeff * coeff;
                    if c.row == OBJECTIVE {
                        grad_scatter.push(Scatter {
                            dst: j as u32,
                            block: c.block as u32,
                            src,
                            factor,
                        });
                    } else {
                        let dst = entry(c.row, j, &mut jac_rows, &mut jac_cols);
                        jac_scatter.push(Scatter {
                            dst,
                            block: c.block as u32,
                            src,
                            factor,
                        });
                    }
                }
            }
        }
        // Sort the scatter lists by destination for locality.
        jac_scatter.sort_by_key(|s| (s.block, s.src));
        grad_scatter.sort_by_key(|s| (s.block, s.src));

        // Hessian patterns (lower triangle, with every diagonal) and their
        // scatter lists: the exact one, and the one with dense local blocks.
        let n = asm.var_names.len();
        let (mut hess_exact, mut exact_index) = HessianScatter::with_diagonal(n);
        let (mut hess_dense, mut dense_index) = HessianScatter::with_diagonal(n);
        let mut dense_inputs = vec![];
        for (bi, b) in asm.blocks.iter().enumerate() {
            let np = b.n_points;
            let terms = |i: usize, k: usize| &b.inputs[i * np + k].terms[..];
            for (e, (i1, i2)) in b.hess_pattern().iter().enumerate() {
                for k in 0..np {
                    let (m1, m2) = (terms(i1, k), terms(i2, k));
                    hess_exact.add_entry(&mut exact_index, bi, e * np + k, m1, m2, i1 != i2);
                }
            }
            // The dense triangle is over the inputs that appear in the
            // Hessian pattern and map to free variables.
            let mut used: Vec<usize> = b
                .hess_pattern()
                .iter()
                .flat_map(|(i1, i2)| [i1, i2])
                .filter(|&i| (0..np).any(|k| !terms(i, k).is_empty()))
                .collect();
            used.sort_unstable();
            used.dedup();
            for (d1, &i1) in used.iter().enumerate() {
                for (d2, &i2) in used[..=d1].iter().enumerate() {
                    let e = d1 * (d1 + 1) / 2 + d2;
                    for k in 0..np {
                        let (m1, m2) = (terms(i1, k), terms(i2, k));
                        hess_dense.add_entry(&mut dense_index, bi, e * np + k, m1, m2, i1 != i2);
                    }
                }
            }
            // Where each pattern entry goes in the dense triangle.
            let pos: Vec<Option<usize>> = b
                .hess_pattern()
                .iter()
                .map(|(i1, i2)| {
                    let d1 = used.binary_search(&i1).ok()?;
                    let d2 = used.binary_search(&i2).ok()?;
                    let (a, c) = (d1.max(d2), d1.min(d2));
                    Some(a * (a + 1) / 2 + c)
                })
                .collect();
            dense_inputs.push((used.len(), pos));
        }
        for h in [&mut hess_exact, &mut hess_dense] {
            h.scatter.sort_by_key(|s| (s.block, s.src));
        }

        let work = asm
            .blocks
            .iter()
            .zip(&dense_inputs)
            .map(|(b, (nd, pos))| {
                let np = b.n_points;
                BlockWork {
                    x: vec![0.0; b.n_inputs() * np],
                    values: vec![0.0; b.n_outputs() * np],
                    jac: vec![0.0; b.jac_pattern().nnz() * np],
                    weights: vec![0.0; b.n_outputs() * np],
                    hess: vec![0.0; b.hess_pattern().nnz() * np],
                    tape_work: vec![],
                    n_dense: *nd,
                    dense_pos: pos.clone(),
                    dense: vec![0.0; nd * (nd + 1) / 2 * np],
                }
            })
            .collect();
        let n_blocks = asm.blocks.len();
        StructuredNlp {
            asm,
            reduction,
            row_constant,
            jac_rows,
            jac_cols,
            jac_const,
            jac_scatter,
            grad_const,
            grad_scatter,
            hess_exact,
            hess_dense,
            work,
            values_at: None,
            jac_at: None,
            hess_at: None,
            stats: EvalStats::default(),
            convexify: Convexify::default(),
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            block_secs: std::array::from_fn(|_| vec![0.0; n_blocks]),
        }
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
        self.stats.time_external += for_each_block(
            &mut self.asm.blocks,
            &mut self.work,
            &mut self.block_secs[VALUES],
            self.threads,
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
        self.stats.time_external += for_each_block(
            &mut self.asm.blocks,
            &mut self.work,
            &mut self.block_secs[JACOBIANS],
            self.threads,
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
        self.threads = threads.max(1);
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
        g.iter_mut().for_each(|v| *v = 0.0);
        for &(j, c) in &self.grad_const {
            g[j as usize] += c;
        }
        for s in &self.grad_scatter {
            g[s.dst as usize] += s.factor * self.work[s.block as usize].jac[s.src as usize];
        }
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        self.ensure_values(x);
        self.row_values(x, c);
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        (self.jac_rows.clone(), self.jac_cols.clone())
    }
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) {
        self.ensure_jacobians(x);
        vals.iter_mut().for_each(|v| *v = 0.0);
        for &(e, c) in &self.jac_const {
            vals[e as usize] += c;
        }
        for s in &self.jac_scatter {
            vals[s.dst as usize] += s.factor * self.work[s.block as usize].jac[s.src as usize];
        }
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
    /// wider than the exact one (on the coupled Explorer study 47 076
    /// entries against 9 195: the QP's factorisations follow).
    fn hessian_structure_convexified(&self) -> Option<(Vec<usize>, Vec<usize>)> {
        let (exact, dense) = (&self.hess_exact, &self.hess_dense);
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

impl StructuredNlp {
    /// The pattern [`Self::hessian_with`] fills for `convexify`.
    fn hessian_pattern(&self, convexify: Convexify) -> &HessianScatter {
        match convexify {
            Convexify::None => &self.hess_exact,
            _ => &self.hess_dense,
        }
    }

    /// The Lagrangian Hessian with the local blocks treated by `convexify`,
    /// in the pattern of [`Self::hessian_pattern`].
    fn hessian_with(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        vals: &mut [f64],
        convexify: Convexify,
    ) {
        let t = std::time::Instant::now();
        let reuse = matches!(&self.hess_at, Some((hx, hf, hl))
            if hx[..] == x[..] && *hf == obj_factor && hl[..] == lambda[..]);
        if !reuse {
            self.hess_at = None;
            self.fill_inputs(x);
            for w in &mut self.work {
                w.weights.iter_mut().for_each(|v| *v = 0.0);
            }
            for cp in &self.asm.couplings {
                let mult = if cp.row == OBJECTIVE {
                    obj_factor
                } else {
                    lambda[cp.row]
                };
                let np = self.asm.blocks[cp.block].n_points;
                self.work[cp.block].weights[cp.output * np + cp.point] += mult * cp.coeff;
            }
        }
        if !reuse {
            self.stats.time_external += for_each_block(
                &mut self.asm.blocks,
                &mut self.work,
                &mut self.block_secs[HESSIANS],
                self.threads,
                |b, w| b.eval_hessian(&w.x, &w.weights, &mut w.hess),
            );
        }
        for (b, w) in self.asm.blocks.iter().zip(self.work.iter_mut()) {
            let np = b.n_points;
            if convexify != Convexify::None {
                w.dense.iter_mut().for_each(|v| *v = 0.0);
                for (e, pos) in w.dense_pos.iter().enumerate() {
                    if let Some(d) = pos {
                        w.dense[d * np..(d + 1) * np]
                            .copy_from_slice(&w.hess[e * np..(e + 1) * np]);
                    }
                }
                convexify_blocks(w.n_dense, np, &mut w.dense, convexify);
            }
        }
        if convexify == Convexify::None {
            let src: Vec<&[f64]> = self.work.iter().map(|w| &w.hess[..]).collect();
            self.hess_exact.apply(&src, vals);
        } else {
            let src: Vec<&[f64]> = self.work.iter().map(|w| &w.dense[..]).collect();
            self.hess_dense.apply(&src, vals);
        }
        if !reuse {
            self.hess_at = Some((x.to_vec(), obj_factor, lambda.to_vec()));
            self.stats.n_hessians += 1;
        }
        self.stats.time_hessians += t.elapsed().as_secs_f64();
    }
}
