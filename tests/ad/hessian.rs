//! Exact sparse Hessians of weighted output sums.
//!
//! References and tolerances:
//! - dense second derivatives by `HyperDual64` (one input pair per sweep,
//!   eps1 on one input, eps2 on the other), weighted by hand:
//!   1e-12 · max(1, |H|); and exactly zero outside the pattern (pattern covers
//!   all non-zeros);
//! - central finite differences of the AD gradient (`DualSVec64<16>`) of
//!   Σ w_j f_j, step 1e-6: 1e-6 · max(1, |H|);
//! - the batched plan against the single-point plan: equal exactly;
//! - the pattern of a hand-made function against its known structure.
#![allow(clippy::needless_range_loop)] // matrix loops read clearer with indices

use crate::common::Rng;
use crate::support::random_function;
use mdl::ad::{Compiled, Graph, HessianPlan, Tape};
use mdl::ir::UnOp;
use num_dual::{DualSVec64, HyperDual64};

fn dense_hyperdual(t: &Tape, x: &[f64], w: &[f64]) -> Vec<Vec<f64>> {
    let n = t.n_inputs();
    let mut h = vec![vec![0.0; n]; n];
    let mut y = vec![HyperDual64::from_re(0.0); t.n_outputs()];
    let mut work = Vec::new();
    for a in 0..n {
        for b in 0..=a {
            let xd: Vec<HyperDual64> = (0..n)
                .map(|i| {
                    let mut d = HyperDual64::from_re(x[i]);
                    if i == a {
                        d = d.derivative1();
                    }
                    if i == b {
                        d = d.derivative2();
                    }
                    d
                })
                .collect();
            t.eval(&xd, &mut y, &mut work);
            let s: f64 = y.iter().zip(w).map(|(yj, wj)| wj * yj.eps1eps2).sum();
            h[a][b] = s;
            h[b][a] = s;
        }
    }
    h
}

fn weighted_gradient(t: &Tape, x: &[f64], w: &[f64]) -> Vec<f64> {
    let n = t.n_inputs();
    assert!(n <= 16);
    let xd: Vec<DualSVec64<16>> = (0..n)
        .map(|i| DualSVec64::<16>::from_re(x[i]).derivative(i))
        .collect();
    let mut y = vec![DualSVec64::<16>::from_re(0.0); t.n_outputs()];
    t.eval(&xd, &mut y, &mut Vec::new());
    (0..n)
        .map(|i| {
            y.iter()
                .zip(w)
                .map(|(yj, wj)| wj * yj.eps.0.map_or(0.0, |v| v[i]))
                .sum()
        })
        .collect()
}

fn check_function(t: &Tape, seed: u64) {
    let plan = HessianPlan::new(t);
    let n = t.n_inputs();
    let mut rng = Rng(seed ^ 0xABCD);
    let x: Vec<f64> = (0..n).map(|_| 2.0 * rng.unit() - 1.0).collect();
    let w: Vec<f64> = (0..t.n_outputs()).map(|_| 2.0 * rng.unit() - 1.0).collect();
    let mut vals = vec![0.0; plan.nnz()];
    plan.eval(t, &x, &w, &mut vals);
    let dense = dense_hyperdual(t, &x, &w);
    let p = plan.pattern();
    let mut seen = vec![vec![false; n]; n];
    for (e, (r, c)) in p.iter().enumerate() {
        assert!(r >= c, "lower triangle only");
        let tol = 1e-12 * dense[r][c].abs().max(1.0);
        assert!(
            (vals[e] - dense[r][c]).abs() <= tol,
            "seed {seed}: H[{r}][{c}] {} vs {}",
            vals[e],
            dense[r][c]
        );
        seen[r][c] = true;
    }
    for r in 0..n {
        for c in 0..=r {
            if !seen[r][c] {
                assert_eq!(
                    dense[r][c], 0.0,
                    "seed {seed}: H[{r}][{c}] non-zero outside the pattern"
                );
            }
        }
    }
    let h = 1e-6;
    for c in 0..n {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[c] += h;
        xm[c] -= h;
        let (gp, gm) = (weighted_gradient(t, &xp, &w), weighted_gradient(t, &xm, &w));
        for r in 0..n {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            let tol = 1e-6 * dense[r][c].abs().max(1.0);
            assert!(
                (fd - dense[r][c]).abs() <= tol,
                "seed {seed}: FD H[{r}][{c}] {fd} vs {}",
                dense[r][c]
            );
        }
    }
}

#[test]
fn hessians_of_random_functions_match_hyperdual_and_finite_differences() {
    // 14 inputs: usually more than 8 nonlinear ones, so several seed blocks.
    let mut multi_block = 0;
    for seed in 1..=12u64 {
        let t = random_function(seed * 104_729, 14, 6);
        if HessianPlan::new(&t).n_sweeps() > 1 {
            multi_block += 1;
        }
        check_function(&t, seed);
    }
    assert!(multi_block > 0, "no function exercised several seed blocks");
    // Small functions (one block of width <= 6).
    for seed in 1..=12u64 {
        let t = random_function(seed * 31, 4, 3);
        check_function(&t, seed);
    }
}

#[test]
fn batched_hessian_equals_pointwise() {
    let (n, m, np) = (12, 5, 29);
    let t = random_function(77, n, m);
    let plan = HessianPlan::new(&t);
    let mut rng = Rng(5);
    let x: Vec<f64> = (0..n * np).map(|_| 2.0 * rng.unit() - 1.0).collect();
    let w: Vec<f64> = (0..m * np).map(|_| 2.0 * rng.unit() - 1.0).collect();
    let mut vals = vec![0.0; plan.nnz() * np];
    plan.eval_batch(&t, np, &x, &w, &mut vals);
    for k in 0..np {
        let xk: Vec<f64> = (0..n).map(|i| x[i * np + k]).collect();
        let wk: Vec<f64> = (0..m).map(|j| w[j * np + k]).collect();
        let mut vk = vec![0.0; plan.nnz()];
        plan.eval(&t, &xk, &wk, &mut vk);
        for e in 0..plan.nnz() {
            assert!(vals[e * np + k] == vk[e], "point {k} entry {e}");
        }
    }
}

#[test]
fn hessian_pattern_of_a_known_function() {
    // f0 = x0 * x1 + sin(x2) + 3 x3 ; f1 = x4 / x1 + x5 (x5 linear).
    // ∇²: (1,0) from x0 x1; (2,2) from sin; (1,1) and (4,1) from x4/x1.
    let mut g = Graph::new();
    let x: Vec<_> = (0..6).map(|i| g.input(i)).collect();
    let p = g.mul(x[0], x[1]);
    let s = g.unary(UnOp::Sin, x[2]);
    let three = g.constant(3.0);
    let l = g.mul(three, x[3]);
    let a = g.add(p, s);
    let f0 = g.add(a, l);
    let q = g.div(x[4], x[1]);
    let f1 = g.add(q, x[5]);
    let c = Compiled::new(&g, 6, &[f0, f1]).expect("valid tape");
    let entries: Vec<(usize, usize)> = c.hess.pattern().iter().collect();
    assert_eq!(entries, vec![(1, 0), (1, 1), (2, 2), (4, 1)]);
    let jac_rows: Vec<Vec<usize>> = (0..2).map(|r| c.jac.pattern().row(r).to_vec()).collect();
    assert_eq!(jac_rows, vec![vec![0, 1, 2, 3], vec![1, 4, 5]]);
    // Dense helpers against the closed forms at x = (0.5, 2, 0.3, 1, 3, -1), w = (2, -1).
    let xv = [0.5, 2.0, 0.3, 1.0, 3.0, -1.0];
    let hd = c.hessian_dense(&xv, &[2.0, -1.0]);
    let expect = |r: usize, cc: usize| -> f64 {
        match (r.max(cc), r.min(cc)) {
            (1, 0) => 2.0,
            (2, 2) => -2.0 * 0.3f64.sin(),
            (1, 1) => -(2.0 * 3.0 / 8.0),
            (4, 1) => -(-1.0 / 4.0),
            _ => 0.0,
        }
    };
    for r in 0..6 {
        for cc in 0..6 {
            assert!(
                (hd[r][cc] - expect(r, cc)).abs() <= 1e-14,
                "H[{r}][{cc}] = {}",
                hd[r][cc]
            );
        }
    }
    let jd = c.jacobian_dense(&xv);
    assert_eq!(jd[0], vec![2.0, 0.5, 0.3f64.cos(), 3.0, 0.0, 0.0]);
    assert_eq!(jd[1], vec![0.0, -3.0 / 4.0, 0.0, 0.0, 0.5, 1.0]);
    assert_eq!(
        c.value(&xv),
        vec![0.5 * 2.0 + 0.3f64.sin() + 3.0, 3.0 / 2.0 - 1.0]
    );
}

/// A function of 16 inputs whose Hessian has a hub: input 15 (a phase's
/// duration, say) multiplies a chain `Σ sin(x_i x_{i+1})`, so it meets
/// every other input, while the chain meets only its neighbours. Plus a
/// second output `(Σ x_i)³` over the first 8, a dense 8 × 8 corner: its
/// block needs more colours than one sweep's 8 lanes.
fn hub_and_dense_corner() -> Tape {
    let mut g = Graph::new();
    let x: Vec<_> = (0..16).map(|i| g.input(i)).collect();
    let mut chain = g.constant(0.0);
    for i in 0..14 {
        let p = g.mul(x[i], x[i + 1]);
        let s = g.unary(UnOp::Sin, p);
        chain = g.add(chain, s);
    }
    let f0 = g.mul(x[15], chain);
    let mut sum = g.constant(0.0);
    for xi in &x[..8] {
        sum = g.add(sum, *xi);
    }
    let f1 = g.powi(sum, 3);
    Compiled::new(&g, 16, &[f0, f1]).expect("valid tape").tape
}

#[test]
fn coloured_sweeps_recover_a_hub_and_a_dense_corner() {
    // The same references as the random functions: dense hyper-dual
    // second derivatives (1e-12 relative) and finite differences of the
    // AD gradient (1e-6 relative), at three random points.
    let t = hub_and_dense_corner();
    for seed in 1..=3 {
        check_function(&t, seed);
    }
    // 16 nonlinear inputs in 2 blocks of 8. The colouring needs more than
    // 8 colours in a block here (4 sweeps), one sweep per pair of blocks 3:
    // the plan takes the pairs.
    let sweeps = HessianPlan::new(&t).n_sweeps();
    assert_eq!(sweeps, 3);
}
