//! Standalone convergence check of the collocation matrices on x' = f(t) with a
//! known solution x(t) = e^{t/2} sin 3t on [0, 2] (x(0) = 0), solved segment by
//! segment on a `Grid`: Radau (D x = (dt/dσ) f at the LGR nodes) and
//! Gauss–Lobatto (Hermite defects = 0). Theory (Garg et al. 2010; for x' = f(t) the
//! segment-end values are quadrature, LGR exact to degree 2n − 2): Radau error at the
//! segment ends O(h^{2n−1}); at all nodes O(h^{n+1}) (the interpolant of degree n).
//! Hermite–Simpson (GL 3): O(h^4) at the segment ends (Simpson's rule).

use mdl::ir::TranscriptionKind::{GaussLobatto, Radau};
use mdl::ocp::grid::{Grid, SegmentScheme};
use nalgebra::{DMatrix, DVector};

fn exact(t: f64) -> f64 {
    (0.5 * t).exp() * (3.0 * t).sin()
}
fn rate(t: f64) -> f64 {
    (0.5 * t).exp() * (0.5 * (3.0 * t).sin() + 3.0 * (3.0 * t).cos())
}

/// Returns (max error at segment ends, max error at all state nodes).
fn radau_errors(segments: usize, n: usize) -> (f64, f64) {
    let g = Grid::new(Radau, segments, n, None).unwrap();
    let SegmentScheme::Radau(seg) = &g.schemes[0] else {
        unreachable!()
    };
    let (t0, dur) = (0.0, 2.0);
    let t = g.times(t0, dur);
    let mut x0 = exact(t0);
    let (mut e_end, mut e_all) = (0.0f64, 0.0f64);
    for (s, lay) in g.segments.iter().enumerate() {
        let dts = g.dt_dstau(s, dur);
        // D = [d0 | D1]; D1 x_{1..n} = dts f(t_col) − d0 x0.
        let d1 = DMatrix::from_fn(n, n, |i, j| seg.d[(i, j + 1)]);
        let rhs = DVector::from_fn(n, |i, _| dts * rate(t[lay.col[i]]) - seg.d[(i, 0)] * x0);
        let x = d1.lu().solve(&rhs).unwrap();
        for j in 0..n {
            let node = lay.state_disc[j + 1];
            e_all = e_all.max((x[j] - exact(t[node])).abs());
        }
        x0 = x[n - 1];
        e_end = e_end.max((x0 - exact(t[lay.nodes.end - 1])).abs());
    }
    (e_end, e_all)
}

/// Hermite–Simpson / GL order n: with f known at every node the defects are linear in
/// the state values: ad x_d = dts (f_c − bd f_d), solved for the disc values after the
/// first. Returns the max error at the segment ends.
fn lobatto_error(segments: usize, n: usize) -> f64 {
    let g = Grid::new(GaussLobatto, segments, n, None).unwrap();
    let SegmentScheme::Lobatto(seg) = &g.schemes[0] else {
        unreachable!()
    };
    let (t0, dur) = (0.0, 2.0);
    let t = g.times(t0, dur);
    let h = &seg.hermite;
    let (nd, nc) = (seg.disc.len(), seg.col.len());
    let mut x0 = exact(t0);
    let mut e_end = 0.0f64;
    for (s, lay) in g.segments.iter().enumerate() {
        let dts = g.dt_dstau(s, dur);
        let fd: Vec<f64> = lay.state_disc.iter().map(|&i| rate(t[i])).collect();
        let fc: Vec<f64> = lay.col.iter().map(|&i| rate(t[i])).collect();
        let a1 = DMatrix::from_fn(nc, nd - 1, |e, j| h.ad[(e, j + 1)]);
        let rhs = DVector::from_fn(nc, |e, _| {
            let bf: f64 = (0..nd).map(|j| h.bd[(e, j)] * fd[j]).sum();
            dts * (fc[e] - bf) - h.ad[(e, 0)] * x0
        });
        let x = a1.lu().solve(&rhs).unwrap();
        x0 = x[nd - 2];
        e_end = e_end.max((x0 - exact(t[lay.nodes.end - 1])).abs());
    }
    e_end
}

/// Observed orders log2(e(S)/e(2S)) for S = 4 → 8 → 16 (Radau n = 2, 3, 4) must reach
/// the theoretical ones minus 0.3 (end) / minus 0.5 (all nodes, where the n+1 rate
/// is approached from above on coarse grids).
#[test]
fn radau_convergence_rates() {
    for n in [2usize, 3, 4] {
        let errs: Vec<(f64, f64)> = [4, 8, 16].iter().map(|&s| radau_errors(s, n)).collect();
        for w in errs.windows(2) {
            let p_end = (w[0].0 / w[1].0).log2();
            let p_all = (w[0].1 / w[1].1).log2();
            println!("Radau n={n}: end order {p_end:.2}, all-node order {p_all:.2}, errs {w:?}");
            assert!(p_end > (2 * n - 1) as f64 - 0.3, "n={n} end order {p_end}");
            assert!(p_all > (n + 1) as f64 - 0.5, "n={n} all-node order {p_all}");
        }
    }
}

/// Gauss–Lobatto at the segment ends: for x' = f(t) the defects reproduce the
/// n-point Lobatto quadrature (exact to degree 2n − 3), so the global order is 2n − 2:
/// 4 for Hermite–Simpson (n = 3), 8 for n = 5. Required: ≥ 2n − 2 − 0.3, S = 4 → 8 → 16.
#[test]
fn lobatto_convergence_rates() {
    for n in [3usize, 5] {
        let errs: Vec<f64> = [4, 8, 16].iter().map(|&s| lobatto_error(s, n)).collect();
        for w in errs.windows(2) {
            let p = (w[0] / w[1]).log2();
            println!("GL n={n}: end order {p:.2}, errs {w:?}");
            assert!(p > (2 * n - 2) as f64 - 0.3, "n={n} order {p}");
        }
    }
}
