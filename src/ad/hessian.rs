//! Exact sparse Hessians of a weighted sum of outputs, `∇²(Σ_j w_j f_j)` (the
//! Hessian of a Lagrangian), in the lower triangle of the Hessian pattern.
//!
//! Method: forward-over-forward with hyper-dual numbers, one side seeded
//! with unit directions and the other with compressed (coloured) ones. The
//! `P` inputs that appear in the Hessian pattern are put in row blocks of
//! `B` (B = P for P <= 6, else 8). Every entry of the lower triangle
//! belongs to the block of one of its ends, its row `a` there, the other
//! end its column `b`. For a block `I`, the columns `b` of its entries are
//! coloured so that no two columns of one colour meet a common row of `I`
//! in the full (symmetric) pattern: a
//! distance-1 colouring of the columns restricted to the rows of `I`
//! (Curtis, Powell & Reid 1974; Gebremedhin, Manne & Pothen 2005, §3). One
//! tape sweep in `HyperDualSVec64<B, B>` seeds `eps1` with the unit
//! directions of `I` and `eps2` with up to `B` colours (each the sum of its
//! columns' unit directions); then `eps1eps2[(a, k)]` is `∂²f/∂x_a∂x_b` for
//! the one column `b` of colour `k` that row `a` meets. Cost per point: one
//! sweep per block and `B` colours, each carrying `1 + 2B + B²` numbers per
//! operation, plus `nnz × outputs` multiply-adds. On the Explorer climb
//! block (37 nonlinear inputs, 221 entries) that is 7 sweeps where one per
//! pair of blocks (`eps1` on block `I`, `eps2` on block `J`) takes 14. A
//! nearly dense Hessian needs every column in every block, `⌈P/B⌉²`
//! sweeps, where the pairs take `⌈P/B⌉(⌈P/B⌉+1)/2`: the plan uses whichever
//! seeding needs fewer. Inputs that enter only linearly cost nothing.

use super::sparsity::Pattern;
use super::tape::Tape;
use super::workspace::{by_width, Scratch};
use num_dual::HyperDualSVec64;

/// Pattern, blocks and seeds of an exact sparse Hessian, built once per tape.
#[derive(Clone, Debug)]
pub struct HessianPlan {
    pattern: Pattern,
    block: usize,
    n_inputs: usize,
    n_outputs: usize,
    sweeps: Vec<Sweep>,
    scratch: Scratch,
}

/// One tape sweep: the `eps1` lane and the `eps2` lane of each seeded input,
/// and the entries it gives, `(entry, eps1 lane, eps2 lane)`.
#[derive(Clone, Debug)]
struct Sweep {
    seed1: Vec<(usize, usize)>,
    seed2: Vec<(usize, usize)>,
    entries: Vec<(usize, usize, usize)>,
}

impl HessianPlan {
    pub fn new(tape: &Tape) -> HessianPlan {
        let pattern = tape.hessian_pattern();
        let n = tape.n_inputs();
        // The full symmetric pattern by row, and the nonlinear inputs.
        let mut rows: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (r, c) in pattern.iter() {
            rows[r].push(c);
            if r != c {
                rows[c].push(r);
            }
        }
        // Nonlinear inputs numbered breadth-first from a least-connected
        // one, neighbours by increasing degree (Cuthill & McKee 1969), so
        // that a block's rows share columns and need fewer colours than
        // in input order.
        let mut pos = vec![usize::MAX; n];
        let mut p = 0;
        let mut order: Vec<usize> = (0..n).filter(|&i| !rows[i].is_empty()).collect();
        order.sort_by_key(|&i| rows[i].len());
        let mut queue = std::collections::VecDeque::new();
        for &start in &order {
            if pos[start] != usize::MAX {
                continue;
            }
            pos[start] = p;
            p += 1;
            queue.push_back(start);
            while let Some(v) = queue.pop_front() {
                let mut next: Vec<usize> = rows[v]
                    .iter()
                    .copied()
                    .filter(|&u| pos[u] == usize::MAX)
                    .collect();
                next.sort_by_key(|&u| rows[u].len());
                for u in next {
                    pos[u] = p;
                    p += 1;
                    queue.push_back(u);
                }
            }
        }
        let block = if p <= 6 { p.max(1) } else { 8 };
        let coloured = coloured_sweeps(&pattern, &rows, &pos, p, block);
        let paired = paired_sweeps(&pattern, &pos, block);
        let sweeps = if paired.len() < coloured.len() {
            paired
        } else {
            coloured
        };
        HessianPlan {
            pattern,
            block,
            n_inputs: n,
            n_outputs: tape.n_outputs(),
            sweeps,
            scratch: Scratch::default(),
        }
    }

    /// Lower-triangle pattern (`row >= col`) of the Hessian.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }
    pub fn nnz(&self) -> usize {
        self.pattern.nnz()
    }
    /// Seed block width `B`.
    pub fn block(&self) -> usize {
        self.block
    }
    /// Tape sweeps per Hessian.
    pub fn n_sweeps(&self) -> usize {
        self.sweeps.len()
    }

    /// Hessian of `Σ_j weights[j] f_j(x)` at one point, `vals` in pattern order.
    ///
    /// # Panics
    /// If the lengths do not match the tape and the pattern.
    pub fn eval(&self, tape: &Tape, x: &[f64], weights: &[f64], vals: &mut [f64]) {
        self.eval_batch(tape, 1, x, weights, vals)
    }

    /// Hessians at `n_points` points: `x[i * n_points + k]`,
    /// `weights[j * n_points + k]`, entry `e` of point `k` in
    /// `vals[e * n_points + k]`.
    ///
    /// # Panics
    /// If the lengths do not match the tape, the pattern and `n_points`.
    pub fn eval_batch(
        &self,
        tape: &Tape,
        n_points: usize,
        x: &[f64],
        weights: &[f64],
        vals: &mut [f64],
    ) {
        assert!(
            tape.n_inputs() == self.n_inputs && tape.n_outputs() == self.n_outputs,
            "HessianPlan used with a different tape"
        );
        assert_eq!(
            x.len(),
            self.n_inputs * n_points,
            "HessianPlan: wrong input length"
        );
        assert_eq!(
            weights.len(),
            self.n_outputs * n_points,
            "HessianPlan: wrong weights length"
        );
        assert_eq!(
            vals.len(),
            self.pattern.nnz() * n_points,
            "HessianPlan: wrong values length"
        );
        vals.fill(0.0);
        if self.sweeps.is_empty() {
            return;
        }
        by_width!(
            self.block,
            [1, 2, 3, 4, 5, 6],
            8,
            sweep(self, tape, n_points, x, weights, vals)
        )
    }
}

/// One sweep per row block (or per `B` of its colours); see the module
/// notes.
fn coloured_sweeps(
    pattern: &Pattern,
    rows: &[Vec<usize>],
    pos: &[usize],
    p: usize,
    block: usize,
) -> Vec<Sweep> {
    let n = rows.len();
    // Each entry goes to the block of its end with fewer neighbours, so
    // that an input coupled to all others (a phase's duration, a design
    // variable) is a column of many blocks, not a row needing as many
    // colours as it has neighbours.
    let mut by_block: Vec<Vec<(usize, usize, usize)>> = vec![Vec::new(); p.div_ceil(block)];
    for (e, (r, c)) in pattern.iter().enumerate() {
        let (a, b) = if rows[r].len() <= rows[c].len() {
            (r, c)
        } else {
            (c, r)
        };
        by_block[pos[a] / block].push((e, a, b));
    }
    let mut sweeps = Vec::new();
    let mut colour = vec![usize::MAX; n];
    let mut taken = Vec::new();
    for (bi, entries) in by_block.iter().enumerate() {
        if entries.is_empty() {
            continue;
        }
        let in_block = |i: usize| in_block(pos, block, bi, i);
        // Greedy colouring of the columns: a column may not share a colour
        // with a coloured column that meets one of its block rows.
        let mut cols: Vec<usize> = entries.iter().map(|&(_, _, c)| c).collect();
        cols.sort_unstable();
        cols.dedup();
        let mut n_colours = 0;
        for &c in &cols {
            taken.clear();
            for &a in rows[c].iter().filter(|&&a| in_block(a)) {
                for &b in &rows[a] {
                    if b != c && colour[b] != usize::MAX {
                        taken.push(colour[b]);
                    }
                }
            }
            let k = (0..).find(|k| !taken.contains(k)).unwrap_or(0);
            colour[c] = k;
            n_colours = n_colours.max(k + 1);
        }
        let seed1 = block_lanes(pos, block, bi);
        for chunk in 0..n_colours.div_ceil(block) {
            let in_chunk = |c: usize| colour[c] / block == chunk;
            sweeps.push(Sweep {
                seed1: seed1.clone(),
                seed2: cols
                    .iter()
                    .filter(|&&c| in_chunk(c))
                    .map(|&c| (c, colour[c] % block))
                    .collect(),
                entries: entries
                    .iter()
                    .filter(|&&(_, _, c)| in_chunk(c))
                    .map(|&(e, a, c)| (e, pos[a] % block, colour[c] % block))
                    .collect(),
            });
        }
        for &c in &cols {
            colour[c] = usize::MAX;
        }
    }
    sweeps
}

/// Input `i` is a nonlinear input of block `bi`.
fn in_block(pos: &[usize], block: usize, bi: usize, i: usize) -> bool {
    pos[i] != usize::MAX && pos[i] / block == bi
}

/// The inputs of block `bi` with their lanes, `(input, lane)`.
fn block_lanes(pos: &[usize], block: usize, bi: usize) -> Vec<(usize, usize)> {
    (0..pos.len())
        .filter(|&i| in_block(pos, block, bi, i))
        .map(|i| (i, pos[i] % block))
        .collect()
}

/// One sweep per pair of blocks `(I, J)`, `I >= J`, holding an entry:
/// `eps1` on the unit directions of `I`, `eps2` on those of `J`. Fewer than
/// the coloured sweeps when the Hessian is nearly dense (`⌈P/B⌉(⌈P/B⌉+1)/2`
/// against `⌈P/B⌉²`).
fn paired_sweeps(pattern: &Pattern, pos: &[usize], block: usize) -> Vec<Sweep> {
    let mut index = std::collections::HashMap::new();
    let mut sweeps: Vec<Sweep> = Vec::new();
    for (e, (r, c)) in pattern.iter().enumerate() {
        let (a, b) = if pos[r] >= pos[c] { (r, c) } else { (c, r) };
        let key = (pos[a] / block, pos[b] / block);
        let k = *index.entry(key).or_insert_with(|| {
            sweeps.push(Sweep {
                seed1: block_lanes(pos, block, key.0),
                seed2: block_lanes(pos, block, key.1),
                entries: Vec::new(),
            });
            sweeps.len() - 1
        });
        sweeps[k].entries.push((e, pos[a] % block, pos[b] % block));
    }
    sweeps
}

fn sweep<const B: usize>(
    plan: &HessianPlan,
    tape: &Tape,
    n: usize,
    x: &[f64],
    w: &[f64],
    vals: &mut [f64],
) {
    let zero = HyperDualSVec64::<B, B>::from_re(0.0);
    plan.scratch.chunks(tape, n, |k0, m, xd, yd, work| {
        for sw in &plan.sweeps {
            for (i, xv) in x.chunks_exact(n).enumerate() {
                for (d, &v) in xd[i * m..][..m].iter_mut().zip(&xv[k0..][..m]) {
                    *d = HyperDualSVec64::from_re(v);
                }
            }
            for &(i, lane) in &sw.seed1 {
                let seed = zero.derivative1(lane);
                for d in &mut xd[i * m..][..m] {
                    d.eps1 = seed.eps1;
                }
            }
            for &(i, lane) in &sw.seed2 {
                let seed = zero.derivative2(lane);
                for d in &mut xd[i * m..][..m] {
                    d.eps2 = seed.eps2;
                }
            }
            tape.eval_batch(m, xd, yd, work);
            for &(e, a, b) in &sw.entries {
                let out = &mut vals[e * n + k0..][..m];
                for j in 0..plan.n_outputs {
                    let ys = &yd[j * m..][..m];
                    let wj = &w[j * n + k0..][..m];
                    for k in 0..m {
                        if let Some(h) = &ys[k].eps1eps2.0 {
                            out[k] += wj[k] * h[(a, b)];
                        }
                    }
                }
            }
        }
    })
}
