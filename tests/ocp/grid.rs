//! Phase grid layout (Dymos' compressed GridData), validation errors, phase quadrature.

#![allow(clippy::needless_range_loop)]

use mdl::ir::TranscriptionKind::{GaussLobatto, Radau};
use mdl::ocp::grid::{Grid, GridError};

/// Radau, 3 segments of order 3 on uneven ends: 4 nodes a segment, 3·3 + 1 state
/// inputs, 9 collocation and 9 control inputs; boundary nodes duplicated with equal
/// tau; state inputs shared at boundaries (counts from Dymos' GridData definitions).
#[test]
fn radau_layout() {
    let ends = [-1.0, -0.2, 0.3, 1.0];
    let g = Grid::new(Radau, 3, 3, Some(&ends)).unwrap();
    assert_eq!(g.num_nodes(), 12);
    assert_eq!(g.nodes_in(0), 4);
    assert_eq!(g.num_state_inputs(), 10);
    assert_eq!(g.col.len(), 9);
    assert_eq!(g.num_control_inputs(), 9);
    assert_eq!(g.state_disc.len(), 12);
    assert_eq!(g.segments[1].nodes, 4..8);
    assert_eq!(g.segments[1].col, vec![4, 5, 6]);
    assert_eq!(g.segments[1].control_input, vec![4, 5, 6]);
    // Boundary duplicates.
    assert_eq!(g.tau[3], -0.2);
    assert_eq!(g.tau[4], -0.2);
    assert_eq!(g.state_input_of_node[3], g.state_input_of_node[4]);
    assert_eq!(g.state_input_of_node[3], Some(3));
    assert_eq!(g.state_input_of_node[11], Some(9));
    assert_eq!(g.control_input_of_node[3], None);
    assert_eq!(g.control_input_of_node[4], Some(3));
    assert!(g.tau.windows(2).all(|w| w[0] <= w[1]));
    // Segment fractions (τ_b − τ_a)/2.
    let fr = [0.4, 0.25, 0.35];
    for s in 0..3 {
        assert!((g.segment_fractions[s] - fr[s]).abs() < 1e-15);
    }
    // LGR node (1 − √6)/5 of segment 0 mapped to phase tau: −1 + (σ + 1)/2 · 0.8.
    let sigma = (1.0 - 6f64.sqrt()) / 5.0;
    assert!((g.tau[1] - (-1.0 + 0.5 * (sigma + 1.0) * 0.8)).abs() < 1e-15);
    assert_eq!(g.quadrature_weights[3], 0.0);
    let t = g.times(2.0, 4.0);
    assert_eq!(t[0], 2.0);
    assert_eq!(t[11], 6.0);
    assert!((g.dt_dstau(0, 4.0) - 0.8).abs() < 1e-15);
}

/// Gauss–Lobatto, 2 segments of order 5: 5 nodes a segment, state disc at local
/// 0, 2, 4 (2·2 + 1 = 5 inputs), collocation at 1, 3, control inputs 2·5 − 1 = 9.
#[test]
fn lobatto_layout() {
    let g = Grid::new(GaussLobatto, 2, 5, None).unwrap();
    assert_eq!(g.num_nodes(), 10);
    assert_eq!(g.num_state_inputs(), 5);
    assert_eq!(g.col, vec![1, 3, 6, 8]);
    assert_eq!(g.state_disc, vec![0, 2, 4, 5, 7, 9]);
    assert_eq!(g.num_control_inputs(), 9);
    assert_eq!(g.control_input_of_node[4], g.control_input_of_node[5]);
    assert_eq!(g.state_input_of_node[4], Some(2));
    assert_eq!(g.state_input_of_node[5], Some(2));
    assert_eq!(g.state_input_of_node[1], None);
    assert_eq!(g.state_input_nodes, vec![0, 2, 4, 7, 9]);
    assert_eq!(g.tau[4], 0.0);
}

/// Phase quadrature ∫_{t0}^{tf} g dt = (duration/2) Σ w_i g(t_i), exact for
/// polynomials of degree 2n − 2 (Radau) / n − 2 ... 2n − 3 (LGL) on every segment;
/// checked on t^k over [1, 4] against the exact integral (tol 1e-12 relative).
#[test]
fn phase_quadrature() {
    let ends = [-1.0, -0.5, 0.1, 1.0];
    for (kind, n, deg) in [(Radau, 4, 6), (Radau, 7, 12), (GaussLobatto, 5, 7)] {
        let g = Grid::new(kind, 3, n, Some(&ends)).unwrap();
        let (t0, dur) = (1.0, 3.0);
        let t = g.times(t0, dur);
        let wsum: f64 = g.quadrature_weights.iter().sum();
        assert!((wsum - 2.0).abs() < 1e-14);
        for k in 0..=deg {
            let q: f64 = 0.5
                * dur
                * t.iter()
                    .zip(&g.quadrature_weights)
                    .map(|(ti, w)| w * ti.powi(k))
                    .sum::<f64>();
            let exact = (4f64.powi(k + 1) - 1.0) / (k as f64 + 1.0);
            assert!(
                (q - exact).abs() < 1e-12 * exact,
                "{kind:?} n={n} k={k}: {q} vs {exact}"
            );
        }
    }
}

/// Validation: every bad input is an error, none panics.
#[test]
fn grid_errors() {
    assert_eq!(
        Grid::new(Radau, 0, 3, None).unwrap_err(),
        GridError::NoSegments
    );
    assert!(matches!(
        Grid::new(Radau, 2, 1, None),
        Err(GridError::OrderOutOfRange { .. })
    ));
    assert!(matches!(
        Grid::new(Radau, 2, 21, None),
        Err(GridError::OrderOutOfRange { .. })
    ));
    assert_eq!(
        Grid::new(GaussLobatto, 2, 4, None).unwrap_err(),
        GridError::EvenLobattoOrder(4)
    );
    assert!(Grid::new(GaussLobatto, 2, 1, None).is_err());
    assert!(matches!(
        Grid::new(Radau, 2, 3, Some(&[-1.0, 1.0])),
        Err(GridError::SegmentEndsLength {
            expected: 3,
            got: 2
        })
    ));
    assert!(matches!(
        Grid::new(Radau, 2, 3, Some(&[-1.0, 0.5, 0.9])),
        Err(GridError::SegmentEndsSpan { .. })
    ));
    assert!(matches!(
        Grid::new(Radau, 3, 3, Some(&[-1.0, 0.5, 0.5, 1.0])),
        Err(GridError::SegmentEndsNotIncreasing { index: 1 })
    ));
    assert!(matches!(
        Grid::new(Radau, 2, 3, Some(&[0.0, 0.5, 1.0])),
        Err(GridError::SegmentEndsSpan { .. })
    ));
    assert!(matches!(
        Grid::new(Radau, 2, 3, Some(&[-1.0, f64::NAN, 1.0])),
        Err(GridError::SegmentEndNotFinite { index: 1 })
    ));
    for n in 2..=20 {
        assert!(Grid::new(Radau, 2, n, None).is_ok());
    }
    for n in (3..=19).step_by(2) {
        assert!(Grid::new(GaussLobatto, 2, n, None).is_ok());
    }
}

/// Interpolation from all nodes to arbitrary phase times reproduces a polynomial of
/// degree n (Radau order n, n + 1 nodes a segment) at 41 points including the
/// boundaries, tol 1e-12; points outside [-1, 1] are errors.
#[test]
fn node_interpolation() {
    let ends = [-1.0, -0.3, 0.4, 1.0];
    let g = Grid::new(Radau, 3, 4, Some(&ends)).unwrap();
    let p = |tau: f64| 0.3 - tau + 0.5 * tau.powi(2) + 2.0 * tau.powi(3) - tau.powi(4);
    let vals: Vec<f64> = g.tau.iter().map(|&t| p(t)).collect();
    let pts: Vec<f64> = (0..=40).map(|i| -1.0 + i as f64 * 0.05).collect();
    let m = g.interpolation_matrix(&pts).unwrap();
    let y = m.mul_vec(&vals);
    for (k, &t) in pts.iter().enumerate() {
        assert!((y[k] - p(t)).abs() < 1e-12, "tau={t}: {} vs {}", y[k], p(t));
    }
    assert_eq!(g.segment_of_tau(-0.3), Some(1));
    assert_eq!(g.segment_of_tau(1.0), Some(2));
    assert_eq!(g.segment_of_tau(-1.0), Some(0));
    assert!(matches!(
        g.interpolation_matrix(&[0.0, 1.5]),
        Err(GridError::PointOutsidePhase { index: 1, .. })
    ));
    assert!(g.interpolation_matrix(&[f64::NAN]).is_err());
}
