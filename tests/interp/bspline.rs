//! B-spline basis tests: partition of unity, derivatives against central differences,
//! polynomial reproduction, and the Explorer chord fit.

use mdl::interp::{least_squares_fit, BSplineBasis, BSplineError};

fn bases() -> Vec<BSplineBasis> {
    vec![
        BSplineBasis::clamped_uniform(7, 4).unwrap(),
        BSplineBasis::clamped_uniform(5, 3).unwrap(),
        BSplineBasis::clamped_uniform(4, 2).unwrap(),
        BSplineBasis::new(vec![0., 0., 0., 0., 0.5, 1., 1., 1., 1.], 4).unwrap(),
        // Non-uniform with a double interior knot.
        BSplineBasis::new(
            vec![-1., -1., -1., -1., -0.3, 0.2, 0.2, 0.9, 2., 2., 2., 2.],
            4,
        )
        .unwrap(),
    ]
}

fn samples(b: &BSplineBasis) -> Vec<f64> {
    let (lo, hi) = (b.knots()[0], *b.knots().last().unwrap());
    (0..=40).map(|i| lo + (hi - lo) * i as f64 / 40.0).collect()
}

/// Sum of the basis functions is 1 everywhere on the domain (analytic property);
/// tolerance 1e-14 absolute.
#[test]
fn partition_of_unity() {
    for b in bases() {
        for t in samples(&b) {
            let s: f64 = b.eval(t).iter().sum();
            assert!((s - 1.0).abs() < 1e-14, "sum {s} at t = {t}");
            assert!(
                b.eval(t).iter().all(|&v| v >= -1e-15),
                "negative value at {t}"
            );
        }
        // Right end: last function is 1, the others 0 (clamped knots).
        let v = b.eval(10.0);
        assert!((v[b.n_points() - 1] - 1.0).abs() < 1e-15);
        assert!(v[..b.n_points() - 1].iter().all(|&x| x.abs() < 1e-15));
        let v = b.eval(-10.0);
        assert!((v[0] - 1.0).abs() < 1e-15);
    }
}

/// First and second derivatives against central differences of the next lower derivative
/// (h = 1e-6), tolerance 1e-7 relative to the largest derivative magnitude on the basis
/// (plus 1e-7 absolute); points close to knots are skipped (derivatives jump there).
#[test]
fn derivatives_match_central_differences() {
    let h = 1e-6;
    for b in bases() {
        let kn = b.knots().to_vec();
        for t in samples(&b) {
            if kn.iter().any(|&u| (u - t).abs() < 1e-3) {
                continue;
            }
            for k in 1..=3 {
                let d = b.eval_deriv(t, k);
                let p = b.eval_deriv(t + h, k - 1);
                let m = b.eval_deriv(t - h, k - 1);
                let scale = d.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
                for i in 0..b.n_points() {
                    let fd = (p[i] - m[i]) / (2.0 * h);
                    assert!(
                        (fd - d[i]).abs() <= 1e-7 * scale + 1e-7,
                        "order {} k {k} i {i} t {t}: {} vs fd {fd}",
                        b.order(),
                        d[i]
                    );
                }
            }
            // Beyond the degree, derivatives vanish.
            assert!(b.eval_deriv(t, b.order()).iter().all(|&x| x == 0.0));
        }
    }
}

/// Polynomials of degree < order are reproduced exactly by a least-squares fit to samples
/// of them (the spline space contains them; analytic), and the spline derivative equals the
/// polynomial derivative. Tolerance 1e-10 absolute.
#[test]
fn reproduces_polynomials() {
    for b in bases() {
        let deg = b.order() - 1;
        let poly = |t: f64| {
            (0..=deg)
                .map(|j| (j as f64 + 1.0) * 0.7_f64.powi(j as i32) * t.powi(j as i32))
                .sum::<f64>()
        };
        let dpoly = |t: f64| {
            (1..=deg)
                .map(|j| {
                    (j as f64 + 1.0) * 0.7_f64.powi(j as i32) * j as f64 * t.powi(j as i32 - 1)
                })
                .sum::<f64>()
        };
        let ts: Vec<f64> = samples(&b);
        let ys: Vec<f64> = ts.iter().map(|&t| poly(t)).collect();
        let c = least_squares_fit(&b, &ts, &ys).unwrap();
        for &t in &ts {
            let v: f64 = b.eval(t).iter().zip(&c).map(|(a, b)| a * b).sum();
            let d: f64 = b.eval_deriv(t, 1).iter().zip(&c).map(|(a, b)| a * b).sum();
            assert!(
                (v - poly(t)).abs() < 1e-10,
                "value at {t}: {v} vs {}",
                poly(t)
            );
            assert!(
                (d - dpoly(t)).abs() < 1e-9 * (1.0 + dpoly(t).abs()),
                "slope at {t}"
            );
        }
    }
}

/// Sparse and dense forms agree (same computation viewed two ways); exact.
#[test]
fn sparse_matches_dense() {
    for b in bases() {
        for t in samples(&b) {
            for k in 0..3 {
                let dense = b.eval_deriv(t, k);
                let (first, vals) = b.eval_sparse(t, k);
                assert_eq!(vals.len(), b.order());
                for i in 0..b.n_points() {
                    let s = if i >= first && i < first + b.order() {
                        vals[i - first]
                    } else {
                        0.0
                    };
                    assert_eq!(s, dense[i]);
                }
            }
        }
    }
}

/// Explorer wing chord distribution (spec/explorer.md): cubic, knots [0,0,0,0,0.5,1,1,1,1],
/// least-squares fit of 7 stations. Reference control points from the spec, about
/// [1.0001, 1.0087, 0.8675, 0.6235, 0.3016]; tolerance 1e-3 absolute.
#[test]
fn explorer_chord_fit() {
    let b = BSplineBasis::new(vec![0., 0., 0., 0., 0.5, 1., 1., 1., 1.], 4).unwrap();
    let y = [0.0, 0.6, 3.5, 6.8, 8.8, 9.7, 10.0];
    let eta: Vec<f64> = y.iter().map(|v| v / 10.0).collect();
    let chords = [1.00, 1.00, 0.92, 0.72, 0.50, 0.36, 0.30];
    let c = least_squares_fit(&b, &eta, &chords).unwrap();
    println!("Explorer chord control points: {c:?}");
    let reference = [1.0001, 1.0087, 0.8675, 0.6235, 0.3016];
    for (got, want) in c.iter().zip(reference) {
        assert!((got - want).abs() < 1e-3, "{c:?} vs {reference:?}");
    }
}

/// Bad input is reported, not panicked on.
#[test]
fn errors() {
    assert_eq!(
        BSplineBasis::new(vec![0., 1.], 0),
        Err(BSplineError::InvalidOrder(0))
    );
    assert!(matches!(
        BSplineBasis::new(vec![0., 0., 1.], 2),
        Err(BSplineError::TooFewKnots {
            needed: 4,
            found: 3,
            ..
        })
    ));
    assert!(matches!(
        BSplineBasis::new(vec![0., 0., 1., 0.5, 1., 1.], 2),
        Err(BSplineError::KnotsDecreasing { index: 3, .. })
    ));
    assert!(matches!(
        BSplineBasis::new(vec![0., 0., f64::NAN, 1.], 2),
        Err(BSplineError::NonFiniteKnot { index: 2, .. })
    ));
    assert!(matches!(
        BSplineBasis::new(vec![0., 1., 1., 2.], 2),
        Err(BSplineError::EmptyDomain { .. })
    ));
    assert!(matches!(
        BSplineBasis::new(vec![0., 0., 0.5, 0.5, 0.5, 1., 1.], 2),
        Err(BSplineError::KnotMultiplicity {
            index: 2,
            multiplicity: 3,
            ..
        })
    ));
    assert!(matches!(
        BSplineBasis::clamped_uniform(3, 4),
        Err(BSplineError::TooFewPoints { .. })
    ));
    let b = BSplineBasis::clamped_uniform(5, 4).unwrap();
    assert!(matches!(
        least_squares_fit(&b, &[0.0, 1.0], &[1.0]),
        Err(BSplineError::LengthMismatch { .. })
    ));
    assert!(matches!(
        least_squares_fit(&b, &[0.0, 1.0], &[1.0, 2.0]),
        Err(BSplineError::TooFewData { .. })
    ));
    // All data in one corner: some basis functions have no data.
    let t = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05];
    assert!(matches!(
        least_squares_fit(&b, &t, &[1.0; 6]),
        Err(BSplineError::RankDeficient { .. })
    ));
    assert!(matches!(
        least_squares_fit(&b, &[0.0, 0.2, 0.4, 0.6, f64::INFINITY], &[1.0; 5]),
        Err(BSplineError::NonFiniteData { index: 4, .. })
    ));
    let msg = BSplineError::KnotsDecreasing {
        index: 3,
        prev: 1.0,
        next: 0.5,
    }
    .to_string();
    assert!(msg.contains("knot 3") && msg.contains("knot 2"), "{msg}");
}
