//! Dormand–Prince 5(4) against closed-form solutions, order of accuracy, errors.

use mdl::sim::rk45::{integrate, integrate_fixed};
use mdl::sim::{SimError, SimOptions};

fn tight() -> SimOptions {
    SimOptions {
        rtol: 1e-12,
        atol: 1e-14,
        ..SimOptions::default()
    }
}

/// x' = −0.7 x, x(0) = 2: x = 2 e^{−0.7 t} (analytic); tolerance 1e-8 absolute
/// (rtol 1e-12), at output times inside and at the end of steps.
#[test]
fn exponential_decay() {
    let t_out = [0.0, 0.3, 1.1, 2.5, 5.0];
    let r = integrate(|_, x, d| d[0] = -0.7 * x[0], 0.0, &[2.0], &t_out, &tight()).unwrap();
    for (k, &t) in t_out.iter().enumerate() {
        let e = 2.0 * (-0.7 * t).exp();
        assert!((r.x[k][0] - e).abs() < 1e-8, "t={t}: {} vs {e}", r.x[k][0]);
    }
    println!("decay stats {:?}", r.stats);
}

/// Harmonic oscillator x'' = −4x, x(0) = 1, x'(0) = 0: x = cos 2t, x' = −2 sin 2t
/// (analytic); 201 output times on [0, 10] (most inside steps, so the dense output is
/// tested), tolerance 1e-8 with rtol 1e-12; and 1e-4 with rtol 1e-6 (dense output of
/// a coarse run, its error should stay of the order of the tolerance).
#[test]
fn harmonic_oscillator() {
    let t_out: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
    let f = |_: f64, x: &[f64], d: &mut [f64]| {
        d[0] = x[1];
        d[1] = -4.0 * x[0];
    };
    for (opts, tol) in [
        (tight(), 1e-8),
        (
            SimOptions {
                rtol: 1e-6,
                atol: 1e-8,
                ..SimOptions::default()
            },
            1e-4,
        ),
    ] {
        let r = integrate(f, 0.0, &[1.0, 0.0], &t_out, &opts).unwrap();
        let mut worst = 0.0f64;
        for (k, &t) in t_out.iter().enumerate() {
            worst = worst.max((r.x[k][0] - (2.0 * t).cos()).abs());
            worst = worst.max((r.x[k][1] + 2.0 * (2.0 * t).sin()).abs());
        }
        println!("rtol {:e}: worst {worst:e}, stats {:?}", opts.rtol, r.stats);
        assert!(worst < tol, "worst error {worst:e}");
        if opts.rtol > 1e-8 {
            assert!(r.stats.accepted < t_out.len(), "dense output not exercised");
        }
    }
}

/// Fixed-step Dormand–Prince is order 5: the error ratio on halving h is ≈ 32
/// (observed order within [4.7, 5.5]) on x'' = −4x over [0, 2], N = 8, 16, 32.
#[test]
fn order_five() {
    let f = |_: f64, x: &[f64], d: &mut [f64]| {
        d[0] = x[1];
        d[1] = -4.0 * x[0];
    };
    let errs: Vec<f64> = [8, 16, 32]
        .iter()
        .map(|&n| {
            let y = integrate_fixed(f, 0.0, &[1.0, 0.0], 2.0, n).unwrap();
            // Energy norm of the error (rotation invariant for the oscillator, so no
            // accidental cancellation in one component).
            ((y[0] - 4f64.cos()).powi(2) + ((y[1] + 2.0 * 4f64.sin()) / 2.0).powi(2)).sqrt()
        })
        .collect();
    for w in errs.windows(2) {
        let p = (w[0] / w[1]).log2();
        println!("DP5 observed order {p:.3} errors {w:?}");
        assert!((4.7..5.5).contains(&p), "order {p}");
    }
}

/// Dense output is 4th order (local error O(h^5)): with steps forced to a constant
/// h (h0 = h_max = h, loose tolerances so every step is accepted), the error at the
/// step midpoints on x' = cos t (x = sin t, analytic) falls by ≈ 2^5 when h halves;
/// required observed order ≥ 4.6 (a cubic Hermite interpolant would give 4).
#[test]
fn dense_output_order() {
    let mut errs = vec![];
    for h in [0.2, 0.1, 0.05] {
        let opts = SimOptions {
            rtol: 1e-2,
            atol: 1e-2,
            h0: Some(h),
            h_max: h,
            ..SimOptions::default()
        };
        let n = (2.0 / h) as usize;
        let t_out: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * h).collect();
        let r = integrate(|t, _, d| d[0] = t.cos(), 0.0, &[0.0], &t_out, &opts).unwrap();
        assert_eq!(r.stats.accepted, n);
        errs.push(
            t_out
                .iter()
                .zip(&r.x)
                .map(|(t, x)| (x[0] - t.sin()).abs())
                .fold(0.0, f64::max),
        );
    }
    for w in errs.windows(2) {
        let p = (w[0] / w[1]).log2();
        println!("dense output observed order {p:.3} errors {w:?}");
        assert!(p > 4.6, "dense order {p}");
    }
}

/// Errors: bad options and inputs; the step budget; a blow-up (x' = x², x(0) = 1,
/// singular at t = 1) stops near t = 1 with an error naming the place; NaN from f.
#[test]
fn errors() {
    let f = |_: f64, x: &[f64], d: &mut [f64]| d[0] = -x[0];
    let bad = SimOptions {
        rtol: 0.0,
        ..SimOptions::default()
    };
    assert!(matches!(
        integrate(f, 0.0, &[1.0], &[1.0], &bad),
        Err(SimError::InvalidOptions(_))
    ));
    assert!(matches!(
        integrate(f, 0.0, &[1.0], &[1.0, 0.5], &SimOptions::default()),
        Err(SimError::InvalidInput(_))
    ));
    assert!(matches!(
        integrate(f, 0.0, &[f64::NAN], &[1.0], &SimOptions::default()),
        Err(SimError::InvalidInput(_))
    ));
    assert!(matches!(
        integrate(f, 1.0, &[1.0], &[0.5], &SimOptions::default()),
        Err(SimError::InvalidInput(_))
    ));
    let few = SimOptions {
        max_steps: 3,
        rtol: 1e-12,
        atol: 1e-14,
        ..SimOptions::default()
    };
    assert!(matches!(
        integrate(f, 0.0, &[1.0], &[10.0], &few),
        Err(SimError::MaxSteps { max_steps: 3, .. })
    ));
    match integrate(
        |_, x, d| d[0] = x[0] * x[0],
        0.0,
        &[1.0],
        &[2.0],
        &SimOptions::default(),
    ) {
        Err(SimError::StepSizeUnderflow { t, .. }) | Err(SimError::NonFinite { t, .. }) => {
            assert!((t - 1.0).abs() < 1e-3, "stopped at {t}")
        }
        Err(SimError::MaxSteps { t, .. }) => assert!((t - 1.0).abs() < 1e-3, "stopped at {t}"),
        other => panic!("expected a failure near t = 1, got {other:?}"),
    }
    let r = integrate(
        |t, _, d| d[0] = if t < 0.5 { 1.0 } else { f64::NAN },
        0.0,
        &[0.0],
        &[1.0],
        &SimOptions::default(),
    );
    match r {
        Err(SimError::NonFinite {
            what: "rate",
            component: 0,
            t,
        }) => assert!((t - 0.5).abs() < 1e-6, "t = {t}"),
        other => panic!("expected NonFinite near 0.5, got {other:?}"),
    }
    // Empty output list and t_out = t0.
    let r = integrate(f, 0.0, &[1.0], &[], &SimOptions::default()).unwrap();
    assert!(r.x.is_empty());
    let r = integrate(f, 0.0, &[1.0], &[0.0, 1.0], &tight()).unwrap();
    assert_eq!(r.x[0], vec![1.0]);
    assert!((r.x[1][0] - (-1f64).exp()).abs() < 1e-9);
}
