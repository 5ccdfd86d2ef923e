//! The Hessian of the Lagrangian, `Σ_k M_kᵀ (Σ_o w_ok ∇²F_o) M_k`: two
//! fixed lower-triangle patterns (the exact one, and one with each block's
//! local Hessian as a dense triangle, which convexification may fill in),
//! their scatter lists from the blocks' local Hessians, and the evaluation.

use super::assembly::OBJECTIVE;
use super::block::Block;
use super::convexify::Convexify;
use super::jacobian::Scatter;
use super::schedule::Sweep;
use super::StructuredNlp;
use std::collections::HashMap;

/// A lower-triangle pattern of the NLP Hessian and the scatter list that
/// fills it from the blocks' local Hessians.
pub(super) struct HessianScatter {
    pub(super) rows: Vec<usize>,
    pub(super) cols: Vec<usize>,
    scatter: Vec<Scatter>,
}

impl HessianScatter {
    /// `vals = Σ factor · source[block][src]`.
    fn apply(&self, sources: &[&[f64]], vals: &mut [f64]) {
        vals.iter_mut().for_each(|v| *v = 0.0);
        for s in &self.scatter {
            vals[s.dst as usize] += s.factor * sources[s.block as usize][s.src as usize];
        }
    }
}

/// A [`HessianScatter`] being built, with the index of its entries.
struct HessianBuilder {
    hs: HessianScatter,
    index: HashMap<(usize, usize), u32>,
}

impl HessianBuilder {
    /// Every diagonal entry first (the QP's regularisation needs them).
    fn with_diagonal(n: usize) -> Self {
        let index = (0..n).map(|j| ((j, j), j as u32)).collect();
        let hs = HessianScatter {
            rows: (0..n).collect(),
            cols: (0..n).collect(),
            scatter: vec![],
        };
        HessianBuilder { hs, index }
    }

    /// Adds the terms of a local entry `(i1, i2)` (lower, `i1 >= i2`) at
    /// point `k` of `block`: `in_i = Σ c_a x̂_a`, so the entry contributes
    /// `c_a c_b` to `(a, b)` and, off the local diagonal, to `(b, a)`.
    fn add_entry(
        &mut self,
        block: usize,
        src: usize,
        m1: &[(usize, f64)],
        m2: &[(usize, f64)],
        off_diagonal: bool,
    ) {
        let (hs, index) = (&mut self.hs, &mut self.index);
        let mut push = |a: usize, bb: usize, f: f64| {
            let key = (a.max(bb), a.min(bb));
            let dst = *index.entry(key).or_insert_with(|| {
                hs.rows.push(key.0);
                hs.cols.push(key.1);
                (hs.rows.len() - 1) as u32
            });
            hs.scatter.push(Scatter {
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

    /// The scatter list sorted by source, for locality.
    fn finish(mut self) -> HessianScatter {
        self.hs.scatter.sort_by_key(|s| (s.block, s.src));
        self.hs
    }
}

/// Where a block's local Hessian entries go in its dense triangle.
pub(super) struct DenseLayout {
    /// The triangle's size: the inputs that appear in the block's Hessian
    /// pattern and map to free variables.
    pub(super) n: usize,
    /// For each entry of the Hessian pattern, its place in the triangle
    /// (lower, row-major), if both its inputs are in it.
    pub(super) pos: Vec<Option<usize>>,
}

/// The two Hessian patterns of the blocks.
pub(super) struct HessianPlans {
    pub(super) exact: HessianScatter,
    pub(super) dense: HessianScatter,
}

/// The variable terms of input `i` of `b` at point `k`.
fn terms(b: &Block, i: usize, k: usize) -> &[(usize, f64)] {
    &b.inputs[i * b.n_points + k].terms[..]
}

impl HessianPlans {
    /// The patterns (lower triangle, with every diagonal) of `n` variables
    /// and their scatter lists over `blocks`, and each block's dense layout.
    pub(super) fn new(n: usize, blocks: &[Block]) -> (Self, Vec<DenseLayout>) {
        let mut exact = HessianBuilder::with_diagonal(n);
        let mut dense = HessianBuilder::with_diagonal(n);
        let mut layouts = vec![];
        for (bi, b) in blocks.iter().enumerate() {
            add_exact(&mut exact, bi, b);
            let used = dense_inputs(b);
            add_dense(&mut dense, bi, b, &used);
            layouts.push(DenseLayout {
                n: used.len(),
                pos: dense_positions(b, &used),
            });
        }
        let plans = HessianPlans {
            exact: exact.finish(),
            dense: dense.finish(),
        };
        (plans, layouts)
    }
}

/// The entries of `b`'s Hessian pattern at every point.
fn add_exact(h: &mut HessianBuilder, bi: usize, b: &Block) {
    let np = b.n_points;
    for (e, (i1, i2)) in b.hess_pattern().iter().enumerate() {
        for k in 0..np {
            let (m1, m2) = (terms(b, i1, k), terms(b, i2, k));
            h.add_entry(bi, e * np + k, m1, m2, i1 != i2);
        }
    }
}

/// The inputs of `b`'s dense triangle: those in its Hessian pattern that
/// map to free variables at some point, in increasing order.
fn dense_inputs(b: &Block) -> Vec<usize> {
    let np = b.n_points;
    let mut used: Vec<usize> = b
        .hess_pattern()
        .iter()
        .flat_map(|(i1, i2)| [i1, i2])
        .filter(|&i| (0..np).any(|k| !terms(b, i, k).is_empty()))
        .collect();
    used.sort_unstable();
    used.dedup();
    used
}

/// Every entry of the dense triangle over `used` at every point.
fn add_dense(h: &mut HessianBuilder, bi: usize, b: &Block, used: &[usize]) {
    let np = b.n_points;
    for (d1, &i1) in used.iter().enumerate() {
        for (d2, &i2) in used[..=d1].iter().enumerate() {
            let e = d1 * (d1 + 1) / 2 + d2;
            for k in 0..np {
                let (m1, m2) = (terms(b, i1, k), terms(b, i2, k));
                h.add_entry(bi, e * np + k, m1, m2, i1 != i2);
            }
        }
    }
}

/// Where each entry of `b`'s Hessian pattern goes in the dense triangle.
fn dense_positions(b: &Block, used: &[usize]) -> Vec<Option<usize>> {
    b.hess_pattern()
        .iter()
        .map(|(i1, i2)| {
            let d1 = used.binary_search(&i1).ok()?;
            let d2 = used.binary_search(&i2).ok()?;
            let (a, c) = (d1.max(d2), d1.min(d2));
            Some(a * (a + 1) / 2 + c)
        })
        .collect()
}

impl StructuredNlp {
    /// The pattern [`Self::hessian_with`] fills for `convexify`.
    pub(super) fn hessian_pattern(&self, convexify: Convexify) -> &HessianScatter {
        match convexify {
            Convexify::None => &self.hessians.exact,
            _ => &self.hessians.dense,
        }
    }

    /// The Lagrangian Hessian with the local blocks treated by `convexify`,
    /// in the pattern of [`Self::hessian_pattern`].
    pub(super) fn hessian_with(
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
            self.fill_weights(obj_factor, lambda);
            self.stats.time_external += self.schedule.run(
                Sweep::Hessians,
                &mut self.asm.blocks,
                &mut self.work,
                |b, w| b.eval_hessian(&w.x, &w.weights, &mut w.hess),
            );
        }
        if convexify != Convexify::None {
            for (b, w) in self.asm.blocks.iter().zip(self.work.iter_mut()) {
                w.convexify(b.n_points, convexify);
            }
        }
        if convexify == Convexify::None {
            let src: Vec<&[f64]> = self.work.iter().map(|w| &w.hess[..]).collect();
            self.hessians.exact.apply(&src, vals);
        } else {
            let src: Vec<&[f64]> = self.work.iter().map(|w| &w.dense[..]).collect();
            self.hessians.dense.apply(&src, vals);
        }
        if !reuse {
            self.hess_at = Some((x.to_vec(), obj_factor, lambda.to_vec()));
            self.stats.n_hessians += 1;
        }
        self.stats.time_hessians += t.elapsed().as_secs_f64();
    }

    /// Each block output's weight in the Lagrangian, `w = Bᵀ (obj_factor, λ)`.
    fn fill_weights(&mut self, obj_factor: f64, lambda: &[f64]) {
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
}
