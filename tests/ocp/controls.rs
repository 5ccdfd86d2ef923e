//! Control parameterisation matrices: node-wise (Lagrange on Dymos' control input
//! nodes) and B-spline.

#![allow(clippy::needless_range_loop)]

use mdl::ir::TranscriptionKind::{GaussLobatto, Radau};
use mdl::ocp::controls::{bspline_controls, node_controls};
use mdl::ocp::grid::Grid;

/// u(t) = a polynomial of degree `deg` and its first two time derivatives.
fn u(c: &[f64], t: f64) -> (f64, f64, f64) {
    let (mut v, mut d, mut d2) = (0.0, 0.0, 0.0);
    for (k, &ck) in c.iter().enumerate() {
        let k = k as i32;
        v += ck * t.powi(k);
        if k >= 1 {
            d += ck * k as f64 * t.powi(k - 1);
        }
        if k >= 2 {
            d2 += ck * (k * (k - 1)) as f64 * t.powi(k - 2);
        }
    }
    (v, d, d2)
}

/// A polynomial control of degree order − 1 (the degree of the per-segment Lagrange
/// polynomial on Dymos' control input nodes) is reproduced exactly at every node, with
/// du/dt = rate·u/duration and d²u/dt² = rate2·u/duration² (reference: the analytic
/// derivatives); the continuity residuals of this globally smooth control vanish.
/// Tolerance 1e-10 (values O(10)). Radau and Gauss–Lobatto, uneven segments.
#[test]
fn nodewise_polynomial_exact() {
    let ends = [-1.0, -0.4, 0.2, 1.0];
    let (t0, dur) = (0.5, 3.0);
    for (kind, n) in [(Radau, 4), (Radau, 3), (GaussLobatto, 5), (GaussLobatto, 3)] {
        let g = Grid::new(kind, 3, n, Some(&ends)).unwrap();
        let m = node_controls(&g).unwrap();
        let deg = n - 1;
        let c: Vec<f64> = (0..=deg).map(|k| 0.7 - 0.3 * k as f64).collect();
        let t = g.times(t0, dur);
        let inputs: Vec<f64> = g.control_input.iter().map(|&i| u(&c, t[i]).0).collect();
        assert_eq!(inputs.len(), m.num_inputs);
        let v = m.value.mul_vec(&inputs);
        let r = m.rate.mul_vec(&inputs);
        let r2 = m.rate2.mul_vec(&inputs);
        for i in 0..g.num_nodes() {
            let (uv, ud, ud2) = u(&c, t[i]);
            assert!((v[i] - uv).abs() < 1e-10, "{kind:?} value node {i}");
            assert!((r[i] / dur - ud).abs() < 1e-10, "{kind:?} rate node {i}");
            assert!(
                (r2[i] / (dur * dur) - ud2).abs() < 1e-9,
                "{kind:?} rate2 node {i}"
            );
        }
        for cm in [&m.value_continuity, &m.rate_continuity, &m.rate2_continuity] {
            assert!(cm.mul_vec(&inputs).iter().all(|x| x.abs() < 1e-10));
        }
        let nb = if kind == Radau { 2 } else { 0 };
        assert_eq!(m.value_continuity.nrows, nb);
        assert_eq!(m.rate_continuity.nrows, 2);
    }
}

/// A control with a kink (|t − t_b| at a segment boundary) gives a non-zero rate
/// continuity residual equal to the jump in du/ds: 2·duration (slopes −1 → +1 in t).
/// Radau order 3, two equal segments; tolerance 1e-10.
#[test]
fn continuity_detects_kink() {
    let g = Grid::new(Radau, 2, 3, None).unwrap();
    let m = node_controls(&g).unwrap();
    let (t0, dur) = (0.0, 2.0);
    let t = g.times(t0, dur);
    let inputs: Vec<f64> = g
        .control_input
        .iter()
        .map(|&i| (t[i] - 1.0).abs())
        .collect();
    let rc = m.rate_continuity.mul_vec(&inputs);
    // End of segment 0 has du/dt = −1, start of segment 1 has +1: (−1 − 1)·duration.
    assert!((rc[0] - (-2.0 * dur)).abs() < 1e-10, "{rc:?}");
    let vc = m.value_continuity.mul_vec(&inputs);
    assert!(vc[0].abs() < 1e-12, "value is continuous: {vc:?}");
    // A jump in value is seen by the value continuity row.
    let jump: Vec<f64> = g
        .control_input
        .iter()
        .map(|&i| if t[i] < 1.0 { 0.0 } else { 1.0 })
        .collect();
    assert!((m.value_continuity.mul_vec(&jump)[0] + 1.0).abs() < 1e-12);
}

/// B-spline basis rows sum to 1 (partition of unity), rate rows to 0; with control
/// points at the Greville abscissae the spline is s itself (linear precision, de Boor
/// 1978 ch. IX), so value = s, du/ds = 1, d²u/ds² = 0 at every node. Tolerance 1e-12.
#[test]
fn bspline_partition_and_linear_precision() {
    for (kind, n) in [(Radau, 3), (GaussLobatto, 5)] {
        let g = Grid::new(kind, 4, n, None).unwrap();
        for (np, order) in [(6usize, 4usize), (10, 3), (4, 4)] {
            let m = bspline_controls(&g, np, order).unwrap();
            let v = m.value.to_dense();
            let r = m.rate.to_dense();
            for i in 0..g.num_nodes() {
                assert!((v.row(i).sum() - 1.0).abs() < 1e-12);
                assert!(r.row(i).sum().abs() < 1e-10);
            }
            let basis = mdl::interp::bspline::BSplineBasis::clamped_uniform(np, order).unwrap();
            let k = basis.knots();
            let grev: Vec<f64> = (0..np)
                .map(|j| k[j + 1..j + order].iter().sum::<f64>() / (order - 1) as f64)
                .collect();
            let val = m.value.mul_vec(&grev);
            let rate = m.rate.mul_vec(&grev);
            let rate2 = m.rate2.mul_vec(&grev);
            for i in 0..g.num_nodes() {
                let s = 0.5 * (g.tau[i] + 1.0);
                assert!((val[i] - s).abs() < 1e-12);
                assert!((rate[i] - 1.0).abs() < 1e-10);
                assert!(rate2[i].abs() < 1e-8);
            }
        }
    }
    let g = Grid::new(Radau, 2, 3, None).unwrap();
    assert!(bspline_controls(&g, 3, 4).is_err());
}

/// B-spline rates agree with central finite differences of an independent
/// evaluation of the spline (BSplineBasis::eval), h = 1e-5, tolerance 1e-6.
#[test]
fn bspline_rate_matches_finite_differences() {
    let g = Grid::new(GaussLobatto, 3, 3, None).unwrap();
    let (np, order) = (7, 4);
    let m = bspline_controls(&g, np, order).unwrap();
    let basis = mdl::interp::bspline::BSplineBasis::clamped_uniform(np, order).unwrap();
    let c: Vec<f64> = (0..np).map(|j| (j as f64 * 0.9).sin()).collect();
    let spline = |s: f64| -> f64 { basis.eval(s).iter().zip(&c).map(|(b, ci)| b * ci).sum() };
    let rate = m.rate.mul_vec(&c);
    let h = 1e-5;
    for i in 0..g.num_nodes() {
        let s = (0.5 * (g.tau[i] + 1.0)).clamp(h, 1.0 - h);
        let fd = (spline(s + h) - spline(s - h)) / (2.0 * h);
        let s_exact = 0.5 * (g.tau[i] + 1.0);
        if (s - s_exact).abs() < 1e-15 {
            assert!((rate[i] - fd).abs() < 1e-6, "node {i}: {} vs {fd}", rate[i]);
        }
    }
}
