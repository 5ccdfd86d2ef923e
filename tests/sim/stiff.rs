//! Radau IIA(5): coefficients, order, closed-form problems, and the stiff
//! Robertson problem against the published reference.

#![allow(clippy::needless_range_loop, clippy::excessive_precision)]

use mdl::sim::implicit::{integrate, integrate_fixed, radau_iia5_tableau};
use mdl::sim::{rk45, SimError, SimMethod, SimOptions};
use nalgebra::{DMatrix, Matrix3};

/// The coefficients computed from C(3) equal the published Radau IIA tableau
/// (Hairer & Wanner II, Table IV.5.6), 1e-15; γ0 is an eigenvalue of A
/// (|det(A − γ0 I)| < 1e-15); the error weights satisfy their 3 conditions.
#[test]
fn tableau() {
    let t = radau_iia5_tableau();
    let s6 = 6f64.sqrt();
    let a = [
        [
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
        ],
        [
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
        ],
        [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
    ];
    for i in 0..3 {
        for j in 0..3 {
            assert!((t.a[i][j] - a[i][j]).abs() < 1e-15, "a{i}{j}");
        }
    }
    let m = Matrix3::from_fn(|i, j| t.a[i][j] - if i == j { t.gamma0 } else { 0.0 });
    assert!(m.determinant().abs() < 1e-15);
    let s1: f64 = (0..3).map(|i| t.e[i] * t.c[i]).sum();
    assert!((s1 + t.gamma0).abs() < 1e-14);
    for k in [2, 3] {
        let s: f64 = (0..3).map(|i| t.e[i] * t.c[i].powi(k)).sum();
        assert!(s.abs() < 1e-14);
    }
}

/// Fixed-step Radau IIA is order 2s − 1 = 5: observed order in [4.6, 5.5] on
/// x' = [x1, −x0] + forcing-free oscillator over [0, 3], N = 8, 16, 32.
#[test]
fn order_five() {
    let f = |_: f64, x: &[f64], d: &mut [f64]| {
        d[0] = x[1];
        d[1] = -x[0];
    };
    let errs: Vec<f64> = [8, 16, 32]
        .iter()
        .map(|&n| {
            let y = integrate_fixed(f, 0.0, &[1.0, 0.0], 3.0, n).unwrap();
            (y[0] - 3f64.cos()).abs().max((y[1] + 3f64.sin()).abs())
        })
        .collect();
    for w in errs.windows(2) {
        let p = (w[0] / w[1]).log2();
        println!("Radau IIA observed order {p:.3}");
        assert!((4.6..5.5).contains(&p), "order {p}");
    }
}

/// Closed forms with the adaptive implicit method (rtol 1e-12, atol 1e-14):
/// x' = −0.7x and the oscillator x'' = −4x at 41 output times, tolerance 1e-8; with a
/// user Jacobian and with finite differences.
#[test]
fn closed_forms() {
    let opts = SimOptions {
        rtol: 1e-12,
        atol: 1e-14,
        method: SimMethod::RadauIIA5,
        ..SimOptions::default()
    };
    let t_out: Vec<f64> = (0..=40).map(|i| i as f64 * 0.25).collect();
    let r = integrate(
        |_, x, d| d[0] = -0.7 * x[0],
        None,
        0.0,
        &[2.0],
        &t_out,
        &opts,
    )
    .unwrap();
    for (k, &t) in t_out.iter().enumerate() {
        assert!((r.x[k][0] - 2.0 * (-0.7 * t).exp()).abs() < 1e-8, "t={t}");
    }
    let f = |_: f64, x: &[f64], d: &mut [f64]| {
        d[0] = x[1];
        d[1] = -4.0 * x[0];
    };
    let mut jac = |_: f64, _: &[f64], j: &mut DMatrix<f64>| {
        j.fill(0.0);
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -4.0;
    };
    for r in [
        integrate(f, Some(&mut jac), 0.0, &[1.0, 0.0], &t_out, &opts).unwrap(),
        mdl::sim::integrate(f, None, 0.0, &[1.0, 0.0], &t_out, &opts).unwrap(),
    ] {
        let worst = t_out
            .iter()
            .zip(&r.x)
            .map(|(t, x)| {
                (x[0] - (2.0 * t).cos())
                    .abs()
                    .max((x[1] + 2.0 * (2.0 * t).sin()).abs())
            })
            .fold(0.0, f64::max);
        println!("oscillator worst {worst:e} stats {:?}", r.stats);
        assert!(worst < 1e-8, "{worst:e}");
    }
}

fn robertson(_: f64, y: &[f64], d: &mut [f64]) {
    d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
    d[2] = 3e7 * y[1] * y[1];
    d[1] = -d[0] - d[2];
}

/// Robertson (ROBER) on [0, 1e11], the reference solution of the *Test Set for IVP
/// Solvers* (Mazzia & Magherini, Univ. Bari, problem ROBER):
/// y(1e11) = (0.2083340149701255e-7, 0.8333360770334713e-13, 0.9999999791665050).
/// rtol 1e-8, atol 1e-14: |Δy1| < 1e-12, |Δy2| < 1e-18, |Δy3| < 1e-12 (relative 5e-5,
/// 1.2e-5, 1e-12), in fewer than 1000 accepted steps.
#[test]
fn robertson_reference() {
    let opts = SimOptions {
        rtol: 1e-8,
        atol: 1e-14,
        method: SimMethod::RadauIIA5,
        ..SimOptions::default()
    };
    let r = integrate(robertson, None, 0.0, &[1.0, 0.0, 0.0], &[1e11], &opts).unwrap();
    let y = &r.x[0];
    let refs = [
        0.2083340149701255e-7,
        0.8333360770334713e-13,
        0.9999999791665050,
    ];
    println!("Robertson 1e11: {y:?}, stats {:?}", r.stats);
    assert!((y[0] - refs[0]).abs() < 1e-12, "y1 {}", y[0]);
    assert!((y[1] - refs[1]).abs() < 1e-18, "y2 {}", y[1]);
    assert!((y[2] - refs[2]).abs() < 1e-12, "y3 {}", y[2]);
    assert!(r.stats.accepted < 1000);
}

/// Stiffness: on Robertson over [0, 40] the explicit method needs many times more
/// steps than the implicit one for the same tolerances (rtol 1e-6, atol 1e-10);
/// both agree with each other to 1e-5 and with the published values at t = 40
/// (SUNDIALS CVODE example cvRoberts_dns output: 7.1583e-01, 9.1855e-06,
/// 2.8416e-01) to their 5 digits.
#[test]
fn robertson_explicit_vs_implicit() {
    let mut opts = SimOptions {
        rtol: 1e-6,
        atol: 1e-10,
        max_steps: 1_000_000,
        method: SimMethod::RadauIIA5,
        ..SimOptions::default()
    };
    let ri = integrate(robertson, None, 0.0, &[1.0, 0.0, 0.0], &[40.0], &opts).unwrap();
    opts.method = SimMethod::Rk45;
    let re = rk45::integrate(robertson, 0.0, &[1.0, 0.0, 0.0], &[40.0], &opts).unwrap();
    println!(
        "Robertson t=40: implicit {:?} {:?}; explicit {:?} {:?}",
        ri.x[0], ri.stats, re.x[0], re.stats
    );
    let pubs: [f64; 3] = [7.1583e-01, 9.1855e-06, 2.8416e-01];
    for j in 0..3 {
        assert!((ri.x[0][j] - re.x[0][j]).abs() < 1e-5);
        let tol = 0.6 * 10f64.powf(pubs[j].abs().log10().floor() - 4.0);
        assert!(
            (ri.x[0][j] - pubs[j]).abs() < tol,
            "y{j}: {} vs {}",
            ri.x[0][j],
            pubs[j]
        );
    }
    assert!(
        re.stats.accepted > 20 * ri.stats.accepted,
        "explicit {} vs implicit {}",
        re.stats.accepted,
        ri.stats.accepted
    );
}

/// Errors as for the explicit method: bad input, step budget, NaN rates.
#[test]
fn errors() {
    let opts = SimOptions {
        method: SimMethod::RadauIIA5,
        ..SimOptions::default()
    };
    let f = |_: f64, x: &[f64], d: &mut [f64]| d[0] = -x[0];
    assert!(matches!(
        integrate(f, None, 0.0, &[1.0], &[2.0, 1.0], &opts),
        Err(SimError::InvalidInput(_))
    ));
    let few = SimOptions {
        max_steps: 2,
        rtol: 1e-12,
        ..opts.clone()
    };
    assert!(matches!(
        integrate(f, None, 0.0, &[1.0], &[100.0], &few),
        Err(SimError::MaxSteps { .. })
    ));
    match integrate(
        |t, _, d| d[0] = if t < 0.5 { 1.0 } else { f64::NAN },
        None,
        0.0,
        &[0.0],
        &[1.0],
        &opts,
    ) {
        Err(SimError::NonFinite {
            component: 0, t, ..
        }) => assert!((t - 0.5).abs() < 1e-6),
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

fn vdp(_: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[1];
    d[1] = 1000.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
}

/// Van der Pol, μ = 1000, y(0) = (2, 0), on [0, 2000]: reference of the *Test Set for
/// IVP Solvers* (problem VDPOL, Hairer & Wanner II §IV.10), y(2000) =
/// (1.706167732170469, −0.8928097010248125e-3). Implicit method, rtol 1e-8, atol 1e-10:
/// |Δy1| < 1e-7, |Δy2| < 1e-9. The explicit method on the first tenth of the
/// interval ([0, 200], rtol 1e-6) already needs > 50× the implicit's steps for the
/// whole interval.
#[test]
fn van_der_pol_stiff() {
    let opts = SimOptions {
        rtol: 1e-8,
        atol: 1e-10,
        max_steps: 2_000_000,
        method: SimMethod::RadauIIA5,
        ..SimOptions::default()
    };
    let ri = integrate(vdp, None, 0.0, &[2.0, 0.0], &[2000.0], &opts).unwrap();
    let y = &ri.x[0];
    println!("VdP implicit y(2000) = {y:?}, stats {:?}", ri.stats);
    assert!((y[0] - 1.706167732170469).abs() < 1e-7, "y1 {}", y[0]);
    assert!((y[1] + 0.8928097010248125e-3).abs() < 1e-9, "y2 {}", y[1]);
    let eopts = SimOptions {
        rtol: 1e-6,
        atol: 1e-8,
        method: SimMethod::Rk45,
        ..opts
    };
    let re = rk45::integrate(vdp, 0.0, &[2.0, 0.0], &[200.0], &eopts).unwrap();
    println!("VdP explicit [0, 200]: stats {:?}", re.stats);
    assert!(re.stats.accepted > 50 * ri.stats.accepted);
}
