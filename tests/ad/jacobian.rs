//! Coloured, compressed Jacobians on random sparse functions.
//!
//! References and tolerances:
//! - the dense Jacobian from one-direction sweeps (`DualSVec64<1>` seeded
//!   with one input at a time, the same per-lane arithmetic): equal exactly
//!   (`==`), entry by entry, and zero outside the pattern;
//! - the batched plan against the single-point plan: equal exactly;
//! - the colouring: no two columns of one colour share a row (checked
//!   directly), and a diagonal pattern needs one colour, a dense row n;
//! - function values of the sweep against the `f64` tape: 1e-14 relative;
//! - central finite differences: 1e-6 · max(1, |J|).
#![allow(clippy::needless_range_loop)] // matrix loops read clearer with indices

use crate::common::Rng;
use crate::support::random_function;
use mdl::ad::{color::is_valid, color_columns, Graph, JacobianPlan, Pattern, Tape};
use mdl::ir::UnOp;
use num_dual::DualSVec64;

fn dense_by_single_directions(t: &Tape, x: &[f64]) -> Vec<Vec<f64>> {
    let (n, m) = (t.n_inputs(), t.n_outputs());
    let mut jac = vec![vec![0.0; n]; m];
    let mut y = vec![DualSVec64::<1>::from_re(0.0); m];
    let mut w = Vec::new();
    for j in 0..n {
        let xd: Vec<DualSVec64<1>> = (0..n)
            .map(|i| {
                let d = DualSVec64::<1>::from_re(x[i]);
                if i == j {
                    d.derivative(0)
                } else {
                    d
                }
            })
            .collect();
        t.eval(&xd, &mut y, &mut w);
        for r in 0..m {
            jac[r][j] = y[r].eps.0.map_or(0.0, |v| v[0]);
        }
    }
    jac
}

#[test]
fn compressed_jacobian_equals_dense_on_random_sparse_functions() {
    for seed in 1..=25u64 {
        let (n, m) = (14, 10);
        let t = random_function(seed * 7919, n, m);
        let plan = JacobianPlan::new(&t);
        let p = plan.pattern();
        assert!(
            is_valid(p, plan.coloring()),
            "seed {seed}: invalid colouring"
        );
        assert!(plan.coloring().n_colors <= n);
        let mut rng = Rng(seed);
        let x: Vec<f64> = (0..n).map(|_| 2.0 * rng.unit() - 1.0).collect();
        let mut vals = vec![0.0; plan.nnz()];
        let mut values = vec![0.0; m];
        plan.eval_with_values(&t, &x, &mut vals, &mut values);
        let dense = dense_by_single_directions(&t, &x);
        let mut seen = vec![vec![false; n]; m];
        for (e, (r, c)) in p.iter().enumerate() {
            assert!(
                vals[e] == dense[r][c],
                "seed {seed}: J[{r}][{c}] {} vs dense {}",
                vals[e],
                dense[r][c]
            );
            seen[r][c] = true;
        }
        for r in 0..m {
            for c in 0..n {
                if !seen[r][c] {
                    assert_eq!(
                        dense[r][c], 0.0,
                        "seed {seed}: non-zero J[{r}][{c}] outside the pattern"
                    );
                }
            }
        }
        let mut f = vec![0.0; m];
        t.eval(&x, &mut f, &mut Vec::new());
        // The sweep's values are the duals' real parts; num-dual evaluates a few
        // functions (tanh, atan2, ...) by other formulas than std: 1e-14 relative.
        for j in 0..m {
            assert!(
                (values[j] - f[j]).abs() <= 1e-14 * f[j].abs().max(1.0),
                "value {j}"
            );
        }
        // Central differences.
        for c in 0..n {
            let h = 1e-6;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[c] += h;
            xm[c] -= h;
            let (mut fp, mut fm) = (vec![0.0; m], vec![0.0; m]);
            t.eval(&xp, &mut fp, &mut Vec::new());
            t.eval(&xm, &mut fm, &mut Vec::new());
            for r in 0..m {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                let tol = 1e-6 * dense[r][c].abs().max(1.0);
                assert!(
                    (fd - dense[r][c]).abs() <= tol,
                    "seed {seed}: FD J[{r}][{c}] {fd} vs {}",
                    dense[r][c]
                );
            }
        }
    }
}

#[test]
fn batched_jacobian_equals_pointwise() {
    for seed in [3u64, 11, 42] {
        let (n, m, np) = (9, 6, 37);
        let t = random_function(seed, n, m);
        let plan = JacobianPlan::new(&t);
        let mut rng = Rng(seed + 1);
        let x: Vec<f64> = (0..n * np).map(|_| 2.0 * rng.unit() - 1.0).collect();
        let mut vals = vec![0.0; plan.nnz() * np];
        let mut values = vec![0.0; m * np];
        plan.eval_batch(&t, np, &x, &mut vals, &mut values);
        for k in 0..np {
            let xk: Vec<f64> = (0..n).map(|i| x[i * np + k]).collect();
            let mut vk = vec![0.0; plan.nnz()];
            let mut fk = vec![0.0; m];
            plan.eval_with_values(&t, &xk, &mut vk, &mut fk);
            for e in 0..plan.nnz() {
                assert!(
                    vals[e * np + k] == vk[e],
                    "seed {seed}, point {k}, entry {e}"
                );
            }
            for j in 0..m {
                assert!(
                    values[j * np + k] == fk[j],
                    "seed {seed}, point {k}, value {j}"
                );
            }
        }
    }
}

#[test]
fn many_colours_need_several_sweeps() {
    // f_i = x_i * x_{i+1} * ... * x_{i+19} (cyclic, 40 inputs): each row has 20
    // columns, so at least 20 colours and, with K = 16, two sweeps or more.
    let n = 40;
    let mut g = Graph::new();
    let mut outs = Vec::new();
    for i in 0..n {
        let mut acc = g.input(i);
        for d in 1..20 {
            let xi = g.input((i + d) % n);
            let s = g.unary(UnOp::Sin, xi);
            acc = g.mul(acc, s);
        }
        outs.push(acc);
    }
    let t = Tape::compile(&g, n, &outs);
    let plan = JacobianPlan::new(&t);
    assert!(plan.coloring().n_colors >= 20);
    assert!(plan.n_sweeps() >= 2);
    assert!(is_valid(plan.pattern(), plan.coloring()));
    let x: Vec<f64> = (0..n).map(|i| 0.5 + 0.01 * i as f64).collect();
    let mut vals = vec![0.0; plan.nnz()];
    plan.eval(&t, &x, &mut vals);
    let dense = dense_by_single_directions(&t, &x);
    for (e, (r, c)) in plan.pattern().iter().enumerate() {
        assert!(vals[e] == dense[r][c]);
    }
}

#[test]
fn colouring_of_simple_patterns() {
    // Diagonal: one colour. One dense row: n colours. Arrow: n colours.
    let diag = Pattern::from_rows(5, (0..5).map(|i| vec![i]).collect());
    assert_eq!(color_columns(&diag).n_colors, 1);
    let dense = Pattern::from_rows(5, vec![(0..5).collect()]);
    let c = color_columns(&dense);
    assert_eq!(c.n_colors, 5);
    assert!(is_valid(&dense, &c));
    // Tridiagonal: 3 colours (the chromatic number of the column intersection graph).
    let tri = Pattern::from_rows(
        8,
        (0..8usize)
            .map(|i| (i.saturating_sub(1)..(i + 2).min(8)).collect())
            .collect(),
    );
    let c = color_columns(&tri);
    assert!(is_valid(&tri, &c));
    assert_eq!(c.n_colors, 3);
}
