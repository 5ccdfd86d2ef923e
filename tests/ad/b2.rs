//! Benchmark B3 (second part): the Jacobian of the B2 right-hand side
//! (Bryson's minimum time to climb) over 1000 nodes.
//!
//! References and tolerances:
//! - values: the same maths written by hand in Rust (`support::b2::rhs`),
//!   1e-12 relative (the graph folds some constants in another order);
//! - the coloured, compressed, batched Jacobian equals dense AD
//!   (one-direction `DualSVec64<1>` sweeps of the tape) exactly, and equals the
//!   hand-written function differentiated with `DualSVec64<5>` to 1e-12
//!   relative;
//! - central finite differences of the `f64` tape, step 1e-6 · max(1, |x|):
//!   |AD − FD| <= 1e-6 · max(|AD|, 1e-6 · max over the row of |J|);
//! - the exact Hessian of a weighted output sum against central differences
//!   of AD gradients (see the test).
#![allow(clippy::needless_range_loop)] // matrix loops read clearer with indices

use crate::support::b2::{build_tape, nodes, rhs, Tables};
use mdl::ad::JacobianPlan;
use num_dual::DualSVec64;

const N: usize = 1000;

fn point(x: &[f64], k: usize) -> [f64; 5] {
    [0, 1, 2, 3, 4].map(|i| x[i * N + k])
}

#[test]
fn b2_values_match_the_hand_written_model() {
    let tables = Tables::load();
    let tape = build_tape(&tables);
    let x = nodes(N);
    let mut y = vec![0.0; 5 * N];
    tape.eval_batch(N, &x, &mut y, &mut Vec::new());
    let mut supersonic = 0;
    for k in 0..N {
        let p = point(&x, k);
        let r = rhs(&tables, p[0], p[1], p[2], p[3], p[4]);
        for j in 0..5 {
            let (a, b) = (y[j * N + k], r[j]);
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1e-300),
                "node {k} output {j}: {a} vs {b}"
            );
        }
        let a = (tables
            .temperature
            .eval(p[0] * mdl::interp::R0 / (p[0] + mdl::interp::R0))
            * 1.4
            * 287.040_85)
            .sqrt();
        if p[1] / a >= 1.15 {
            supersonic += 1;
        }
    }
    assert!(
        supersonic > 50 && supersonic < N - 50,
        "both branches are exercised ({supersonic} supersonic)"
    );
}

#[test]
fn b2_coloured_jacobian_equals_dense_ad_and_finite_differences() {
    let tables = Tables::load();
    let tape = build_tape(&tables);
    let plan = JacobianPlan::new(&tape);
    let x = nodes(N);
    let nnz = plan.nnz();
    let mut vals = vec![0.0; nnz * N];
    let mut values = vec![0.0; 5 * N];
    plan.eval_batch(&tape, N, &x, &mut vals, &mut values);
    let pattern = plan.pattern().clone();
    // r' = v cos(gamma) and h' = v sin(gamma) depend on v, gamma only; m' on h, v (thrust).
    assert_eq!(pattern.row(0), &[1, 2]);
    assert_eq!(pattern.row(1), &[1, 2]);
    assert_eq!(pattern.row(4), &[0, 1]);
    assert_eq!(pattern.row(2), &[0, 1, 2, 3, 4]);
    assert_eq!(pattern.row(3), &[0, 1, 2, 3, 4]);

    let mut work = Vec::new();
    let mut yd = vec![DualSVec64::<1>::from_re(0.0); 5];
    let mut wf = Vec::new();
    for k in 0..N {
        let p = point(&x, k);
        // Dense AD by single directions.
        let mut dense = [[0.0; 5]; 5];
        for c in 0..5 {
            let xd: Vec<DualSVec64<1>> = (0..5)
                .map(|i| {
                    let d = DualSVec64::<1>::from_re(p[i]);
                    if i == c {
                        d.derivative(0)
                    } else {
                        d
                    }
                })
                .collect();
            tape.eval(&xd, &mut yd, &mut work);
            for r in 0..5 {
                dense[r][c] = yd[r].eps.0.map_or(0.0, |v| v[0]);
            }
        }
        // The hand-written model with all five directions at once.
        let hd: [DualSVec64<5>; 5] =
            [0, 1, 2, 3, 4].map(|i| DualSVec64::<5>::from_re(p[i]).derivative(i));
        let hand = rhs(&tables, hd[0], hd[1], hd[2], hd[3], hd[4]);
        let mut row_max = [0.0f64; 5];
        for r in 0..5 {
            for c in 0..5 {
                row_max[r] = row_max[r].max(dense[r][c].abs());
            }
        }
        for (e, (r, c)) in pattern.iter().enumerate() {
            let v = vals[e * N + k];
            assert!(
                v == dense[r][c],
                "node {k} J[{r}][{c}]: {v} vs dense {}",
                dense[r][c]
            );
            let hv = hand[r].eps.0.map_or(0.0, |g| g[c]);
            assert!(
                (v - hv).abs() <= 1e-12 * hv.abs().max(1e-12 * row_max[r]),
                "node {k} J[{r}][{c}] vs hand: {v} {hv}"
            );
            // Central differences.
            let step = 1e-6 * p[c].abs().max(1.0);
            let (mut xp, mut xm) = (p, p);
            xp[c] += step;
            xm[c] -= step;
            let (mut fp, mut fm) = ([0.0; 5], [0.0; 5]);
            tape.eval(&xp, &mut fp, &mut wf);
            tape.eval(&xm, &mut fm, &mut wf);
            let fd = (fp[r] - fm[r]) / (2.0 * step);
            let tol = 1e-6 * v.abs().max(1e-6 * row_max[r]);
            assert!(
                (fd - v).abs() <= tol,
                "node {k} J[{r}][{c}]: AD {v} FD {fd}"
            );
        }
        // Entries outside the pattern are zero in dense AD.
        for r in 0..5 {
            for c in 0..5 {
                if pattern.find(r, c).is_none() {
                    assert_eq!(dense[r][c], 0.0);
                }
            }
        }
    }
}

#[test]
fn b2_hessian_matches_finite_differences_of_ad_gradients() {
    // Hessian of Σ_j w_j f_j (w = 1, -2, 0.5, 3, -1) at 50 nodes by the plan,
    // against central differences (step 1e-6 · max(1, |x|)) of the
    // DualSVec64<5> gradient of the hand-written model: 1e-6 relative to the
    // largest entry of the row (FD noise floor), and batched == pointwise.
    let tables = Tables::load();
    let tape = build_tape(&tables);
    let plan = mdl::ad::HessianPlan::new(&tape);
    let n = 50;
    let x = nodes(n);
    let wts = [1.0, -2.0, 0.5, 3.0, -1.0];
    let w: Vec<f64> = wts
        .iter()
        .flat_map(|&v| std::iter::repeat_n(v, n))
        .collect();
    let mut vals = vec![0.0; plan.nnz() * n];
    plan.eval_batch(&tape, n, &x, &w, &mut vals);
    let grad = |p: [f64; 5]| -> [f64; 5] {
        let hd: [DualSVec64<5>; 5] =
            [0, 1, 2, 3, 4].map(|i| DualSVec64::<5>::from_re(p[i]).derivative(i));
        let r = rhs(&tables, hd[0], hd[1], hd[2], hd[3], hd[4]);
        let mut g = [0.0; 5];
        for j in 0..5 {
            if let Some(e) = &r[j].eps.0 {
                for i in 0..5 {
                    g[i] += wts[j] * e[i];
                }
            }
        }
        g
    };
    let xn: Vec<f64> = (0..5 * n).map(|i| x[(i % 5) * n + i / 5]).collect();
    for k in 0..n {
        let p = [0, 1, 2, 3, 4].map(|i| x[i * n + k]);
        let mut fd = [[0.0; 5]; 5];
        for c in 0..5 {
            let step = 1e-6 * p[c].abs().max(1.0);
            let (mut xp, mut xm) = (p, p);
            xp[c] += step;
            xm[c] -= step;
            let (gp, gm) = (grad(xp), grad(xm));
            for r in 0..5 {
                fd[r][c] = (gp[r] - gm[r]) / (2.0 * step);
            }
        }
        let mut single = vec![0.0; plan.nnz()];
        plan.eval(&tape, &xn[5 * k..5 * k + 5], &wts, &mut single);
        for (e, (r, c)) in plan.pattern().iter().enumerate() {
            let v = vals[e * n + k];
            assert!(v == single[e], "node {k} batched vs pointwise H[{r}][{c}]");
            let scale = fd[r]
                .iter()
                .chain(fd[c].iter())
                .fold(0.0f64, |a, b| a.max(b.abs()));
            assert!(
                (v - fd[r][c]).abs() <= 1e-6 * scale.max(1e-12),
                "node {k} H[{r}][{c}]: {v} vs FD {}",
                fd[r][c]
            );
        }
        for r in 0..5 {
            for c in 0..=r {
                if plan.pattern().find(r, c).is_none() {
                    assert!(
                        fd[r][c].abs() <= 1e-9,
                        "node {k}: FD H[{r}][{c}] = {} outside the pattern",
                        fd[r][c]
                    );
                }
            }
        }
    }
}
