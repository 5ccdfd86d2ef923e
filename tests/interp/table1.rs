//! 1-D tables: hand-computed values for each method, derivatives against central
//! differences, behaviour outside the axis, and input errors.

use mdl::interp::{Extrapolation, Method1, Table1D, TableError};
use num_dual::{first_derivative, second_derivative, Dual64, DualSVec64, HyperDual64};

const METHODS: [Method1; 4] = Method1::ALL;

fn table(x: &[f64], y: &[f64], m: Method1) -> Table1D {
    Table1D::new(x.to_vec(), y.to_vec(), m, Extrapolation::Extrapolate).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + b.abs())
}

/// Every method passes through the data points (definition); tolerance 1e-13 relative.
#[test]
fn all_methods_interpolate_the_data() {
    let x = [0.0, 0.7, 1.1, 2.5, 3.0, 4.2];
    let y = [1.0, -0.3, 2.0, 2.2, 0.1, 5.0];
    for m in METHODS {
        let t = table(&x, &y, m);
        for (xi, yi) in x.iter().zip(&y) {
            assert!(close(t.eval(*xi), *yi, 1e-13), "{m:?} at {xi}");
        }
        assert_eq!(t.method(), m);
        assert_eq!(t.x(), &x);
        assert_eq!(t.y(), &y);
    }
}

/// Linear: hand-computed midpoints of x = [0, 1, 3], y = [1, 3, -1]:
/// f(0.5) = 2, f(2) = (3 + -1) / 2 = 1. Tolerance 1e-15 absolute.
#[test]
fn linear_midpoints() {
    let t = table(&[0.0, 1.0, 3.0], &[1.0, 3.0, -1.0], Method1::Linear);
    assert!((t.eval(0.5_f64) - 2.0).abs() < 1e-15);
    assert!((t.eval(2.0_f64) - 1.0).abs() < 1e-15);
}

/// Natural cubic, hand-solved 3-point cases (tolerance 1e-14 absolute):
/// (a) x = [0, 1, 2], y = [0, 1, 0]: h = 1, secants 1, -1; 4 M1 = 6 (-1 - 1) gives M1 = -3;
///     segment 0: c1 = 1 - (2*0 + -3)/6 = 1.5, c2 = 0, c3 = -3/6 = -0.5, so
///     f(0.5) = 0.75 - 0.0625 = 0.6875.
/// (b) x = [0, 1, 3], y = [0, 2, 0]: h = 1, 2, secants 2, -1; 2 (1 + 2) M1 = 6 (-1 - 2) gives
///     M1 = -3; segment 1: c0 = 2, c1 = -1 - 2 (2*(-3) + 0)/6 = 1, c2 = -1.5, c3 = 3/12 = 0.25,
///     so f(2) = 2 + 1 - 1.5 + 0.25 = 1.75.
#[test]
fn natural_cubic_hand_solved() {
    let a = table(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], Method1::NaturalCubic);
    assert!(
        (a.eval(0.5_f64) - 0.6875).abs() < 1e-14,
        "{}",
        a.eval(0.5_f64)
    );
    assert!((a.eval(1.5_f64) - 0.6875).abs() < 1e-14, "symmetry");
    let b = table(&[0.0, 1.0, 3.0], &[0.0, 2.0, 0.0], Method1::NaturalCubic);
    assert!(
        (b.eval(2.0_f64) - 1.75).abs() < 1e-14,
        "{}",
        b.eval(2.0_f64)
    );
}

/// Natural cubic on samples of a cubic: second derivative is 0 at both ends (natural end
/// conditions) and continuous at interior nodes (C2), checked with Dual2 exactly evaluated
/// on either side of each node. Tolerance 1e-9 relative to max |f''|.
#[test]
fn natural_cubic_end_conditions_and_continuity() {
    let x = [0.0, 0.5, 1.3, 2.0, 2.4, 3.5];
    let y: Vec<f64> = x
        .iter()
        .map(|v: &f64| v.powi(3) - 2.0 * v * v + 0.5)
        .collect();
    let t = table(&x, &y, Method1::NaturalCubic);
    let f2 = |v: f64| second_derivative(|z| t.eval(z), v).2;
    assert!(f2(x[0]).abs() < 1e-9 * 20.0);
    assert!(f2(x[5]).abs() < 1e-9 * 20.0);
    for &xi in &x[1..5] {
        let (l, r) = (f2(xi - 1e-12), f2(xi + 1e-12));
        assert!(
            (l - r).abs() < 1e-9 * 20.0,
            "jump in f'' at {xi}: {l} vs {r}"
        );
    }
}

/// Straight lines are reproduced exactly by every method on a non-uniform axis (analytic:
/// all secants equal, so every slope formula returns it); tolerance 1e-13 relative, also
/// beyond the axis with Extrapolate.
#[test]
fn lines_are_reproduced() {
    let x = [-1.0, 0.2, 0.5, 1.7, 3.0];
    let f = |v: f64| 3.0 - 2.5 * v;
    let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
    for m in METHODS {
        let t = table(&x, &y, m);
        for i in 0..=50 {
            let v = -2.0 + 6.0 * i as f64 / 50.0;
            assert!(close(t.eval(v), f(v), 1e-13), "{m:?} at {v}");
        }
    }
}

/// Akima on a uniform axis reproduces quadratics: the secants are linear in the index, so
/// the end extrapolation is exact, both Akima weights equal 2|a| h, and the node slope is
/// the mean of the neighbouring secants, which is f'(x_i) for a quadratic; a cubic Hermite
/// with exact values and slopes is then the quadratic itself. Tolerance 1e-13 relative.
#[test]
fn akima_reproduces_quadratic_on_uniform_axis() {
    let x: Vec<f64> = (0..6).map(|i| 0.5 * i as f64).collect();
    let f = |v: f64| 1.0 + 0.3 * v - 0.8 * v * v;
    let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
    let t = table(&x, &y, Method1::Akima);
    for i in 0..=40 {
        let v = -0.5 + 3.5 * i as f64 / 40.0;
        assert!(
            close(t.eval(v), f(v), 1e-13),
            "at {v}: {} vs {}",
            t.eval(v),
            f(v)
        );
    }
}

/// Akima, hand computation on x = [0, 1, 2, 3, 4], y = [0, 1, 0, 1, 2]:
/// secants m0..m3 = 1, -1, 1, 1; end extension m_{-1} = 2*1 - (-1) = 3, m_{-2} = 2*3 - 1 = 5,
/// m4 = 2*1 - 1 = 1, m5 = 1.
/// Node 1: w1 = |m2 - m1| = 2, w2 = |m0 - m_{-1}| = 2, t1 = (2*1 + 2*(-1))/4 = 0.
/// Node 2: w1 = |m3 - m2| = 0, w2 = |m1 - m0| = 2, t2 = (0*(-1) + 2*1)/2 = 1.
/// Segment 1 (h = 1, secant -1): c2 = 3(-1) - 2*0 - 1 = -4, c3 = 0 + 1 - 2(-1) = 3, so
/// f(1.5) = 1 + 0*0.5 - 4*0.25 + 3*0.125 = 0.375, f'(1.5) = 0 - 8*0.5 + 9*0.25 = -1.75.
/// Tolerance 1e-14 absolute.
#[test]
fn akima_hand_computed() {
    let t = table(
        &[0.0, 1.0, 2.0, 3.0, 4.0],
        &[0.0, 1.0, 0.0, 1.0, 2.0],
        Method1::Akima,
    );
    let (v, d) = first_derivative(|z| t.eval(z), 1.5_f64);
    assert!((v - 0.375).abs() < 1e-14, "{v}");
    assert!((d + 1.75).abs() < 1e-14, "{d}");
    // Node 4: m2..m5 = 1, 1, 1, 1, both weights are 0, and the slope is their mean, 1.
    let (_, d4) = first_derivative(|z| t.eval(z), 4.0_f64);
    assert!((d4 - 1.0).abs() < 1e-14, "{d4}");
}

/// Pchip, hand computation on x = [0, 1, 3, 4], y = [0, 2, 3, 6]: h = 1, 2, 1; secants
/// 2, 0.5, 3. Node 1: w1 = 2*2 + 1 = 5, w2 = 2 + 2*1 = 4, d1 = 9 / (5/2 + 4/0.5) = 6/7.
/// Node 2: w1 = 2*1 + 2 = 4, w2 = 1 + 2*2 = 5, d2 = 9 / (4/0.5 + 5/3) = 27/29.
/// Segment 1 at x = 2 (s = 1, h = 2): c2 = (1.5 - 12/7 - 27/29)/2, c3 = (6/7 + 27/29 - 1)/4,
/// f(2) = 2 + 6/7 + c2 + c3 = 2015/812. End slope d0 = ((2 + 2)*2 - 1*0.5)/3 = 2.5 (same
/// sign as m0, m0 and m1 same sign: kept). Tolerance 1e-14 relative.
#[test]
fn pchip_hand_computed() {
    let t = table(&[0.0, 1.0, 3.0, 4.0], &[0.0, 2.0, 3.0, 6.0], Method1::Pchip);
    assert!(
        close(t.eval(2.0_f64), 2015.0 / 812.0, 1e-14),
        "{}",
        t.eval(2.0_f64)
    );
    let (_, d1) = first_derivative(|z| t.eval(z), 1.0_f64);
    assert!(close(d1, 6.0 / 7.0, 1e-14), "{d1}");
    let (_, d0) = first_derivative(|z| t.eval(z), 0.0_f64);
    assert!(close(d0, 2.5, 1e-14), "{d0}");
}

/// Pchip on monotone data with a sharp step stays monotone and within each segment's
/// data range (Fritsch–Carlson property), while the natural spline overshoots on the same
/// data (shows the test can fail). Checked on 400 samples; tolerance 1e-12 absolute.
#[test]
fn pchip_is_monotone_without_overshoot() {
    let x = [0.0, 1.0, 2.0, 2.5, 3.0, 5.0, 6.0];
    let y = [0.0, 0.01, 0.02, 1.0, 1.01, 1.02, 3.0];
    let t = table(&x, &y, Method1::Pchip);
    let s = table(&x, &y, Method1::NaturalCubic);
    let mut prev = f64::NEG_INFINITY;
    let mut spline_overshoots = false;
    for k in 0..=400 {
        let v = 6.0 * k as f64 / 400.0;
        let f = t.eval(v);
        assert!(f >= prev - 1e-12, "not monotone at {v}");
        prev = f;
        let i = x.partition_point(|&u| u <= v).clamp(1, x.len() - 1) - 1;
        assert!(
            f >= y[i] - 1e-12 && f <= y[i + 1] + 1e-12,
            "overshoot at {v}: {f}"
        );
        let g = s.eval(v);
        spline_overshoots |= g < y[i] - 1e-6 || g > y[i + 1] + 1e-6;
    }
    assert!(spline_overshoots);
}

/// Derivatives of every method: first (Dual64, DualSVec64<1>) against central differences
/// of values, second (Dual2_64, HyperDual64) against central differences of Dual64
/// derivatives; h = 1e-6, tolerance 1e-6 relative (plus 1e-6 absolute). Points inside
/// segments and beyond both ends (Extrapolate).
#[test]
fn derivatives_match_central_differences() {
    let x = [0.0, 0.7, 1.1, 2.5, 3.0, 4.2];
    let y = [1.0, -0.3, 2.0, 2.2, 0.1, 5.0];
    let h = 1e-6;
    for m in METHODS {
        let t = table(&x, &y, m);
        for &v in &[-0.6, 0.3, 0.9, 1.8, 2.77, 3.9, 5.0] {
            let d = t.eval(Dual64::new(v, 1.0)).eps;
            let fd = (t.eval(v + h) - t.eval(v - h)) / (2.0 * h);
            assert!(close(d, fd, 1e-6), "{m:?} f' at {v}: {d} vs {fd}");
            let dv = t.eval(DualSVec64::<1>::from_re(v).derivative(0));
            assert_eq!(dv.eps.unwrap_generic(nalgebra::U1, nalgebra::U1)[0], d);
            let (_, d1, d2) = second_derivative(|z| t.eval(z), v);
            assert!(close(d1, d, 1e-14));
            let d1p = t.eval(Dual64::new(v + h, 1.0)).eps;
            let d1m = t.eval(Dual64::new(v - h, 1.0)).eps;
            let fd2 = (d1p - d1m) / (2.0 * h);
            assert!(close(d2, fd2, 1e-6), "{m:?} f'' at {v}: {d2} vs {fd2}");
            let hd = t.eval(HyperDual64::new(v, 1.0, 1.0, 0.0));
            assert!(close(hd.eps1eps2, d2, 1e-14) && close(hd.eps1, d, 1e-14));
        }
    }
}

/// Clamp holds the end values with zero derivative beyond the axis; Extrapolate continues
/// the end polynomial (for Linear, the end line: f(-1) = 1 - 2 = -1, f(5) = -1 - 2*2 = -5 on
/// x = [0, 1, 3], y = [1, 3, -1]; hand-computed). Tolerance 1e-14 absolute.
#[test]
fn clamp_and_extrapolate() {
    let x = [0.0, 1.0, 3.0];
    let y = [1.0, 3.0, -1.0];
    let e = table(&x, &y, Method1::Linear);
    assert!((e.eval(-1.0_f64) + 1.0).abs() < 1e-14);
    assert!((e.eval(5.0_f64) + 5.0).abs() < 1e-14);
    for m in METHODS {
        let c = Table1D::new(x.to_vec(), y.to_vec(), m, Extrapolation::Clamp).unwrap();
        let e = table(&x, &y, m);
        for v in [-3.0, -0.1] {
            let r = c.eval(Dual64::new(v, 1.0));
            assert_eq!((r.re, r.eps), (1.0, 0.0), "{m:?} at {v}");
        }
        let r = c.eval(Dual64::new(7.0, 1.0));
        assert_eq!((r.re, r.eps), (-1.0, 0.0));
        // Inside the axis the two agree.
        assert_eq!(c.eval(2.2_f64), e.eval(2.2_f64));
        // Extrapolation is continuous with the end segment (value and slope).
        let (a, da) = first_derivative(|z| e.eval(z), 3.0_f64 + 1e-9);
        let (b, db) = first_derivative(|z| e.eval(z), 3.0_f64 - 1e-9);
        assert!((a - b).abs() < 1e-7 && (da - db).abs() < 1e-6, "{m:?}");
    }
}

/// Bad input gives errors that name the problem; messages checked for their key facts.
#[test]
fn errors() {
    let lin = Method1::Linear;
    let ex = Extrapolation::Clamp;
    let e = Table1D::new(vec![0.0], vec![1.0], lin, ex).unwrap_err();
    assert!(matches!(
        e,
        TableError::TooFewPoints {
            needed: 2,
            found: 1,
            ..
        }
    ));
    let e = Table1D::new(vec![0.0, 1.0], vec![1.0, 2.0], Method1::Akima, ex).unwrap_err();
    assert!(matches!(
        e,
        TableError::TooFewPoints {
            needed: 3,
            found: 2,
            ..
        }
    ));
    assert!(
        e.to_string().contains("akima") && e.to_string().contains('3'),
        "{e}"
    );
    let e = Table1D::new(vec![0.0, 1.0], vec![1.0], lin, ex).unwrap_err();
    assert!(matches!(
        e,
        TableError::LengthMismatch {
            a_len: 2,
            b_len: 1,
            ..
        }
    ));
    let e = Table1D::new(vec![0.0, f64::NAN], vec![1.0, 2.0], lin, ex).unwrap_err();
    assert!(matches!(e, TableError::NonFinite { index: 1, .. }));
    let e = Table1D::new(vec![0.0, 1.0], vec![1.0, f64::INFINITY], lin, ex).unwrap_err();
    assert!(matches!(e, TableError::NonFinite { index: 1, .. }));
    let e = Table1D::new(vec![0.0, 2.0, 2.0], vec![1.0, 2.0, 3.0], lin, ex).unwrap_err();
    assert_eq!(
        e.to_string(),
        "axis x is not strictly increasing: x[2] = 2 does not exceed x[1] = 2"
    );
}

/// Language keywords map to methods and back (docs/language.md: `linear`, `akima`, `pchip`,
/// `cubic`; `bilinear`, `bicubic`).
#[test]
fn keywords() {
    use mdl::interp::Method2;
    assert_eq!(Method1::from_keyword("cubic"), Some(Method1::NaturalCubic));
    assert_eq!(Method1::from_keyword("akima"), Some(Method1::Akima));
    assert_eq!(Method1::from_keyword("spline"), None);
    for m in Method1::ALL {
        assert_eq!(Method1::from_keyword(m.keyword()), Some(m));
    }
    assert_eq!(Method2::from_keyword("bicubic"), Some(Method2::Bicubic));
    assert_eq!(Method2::from_keyword("bilinear"), Some(Method2::Bilinear));
    assert_eq!(Method2::from_keyword("cubic"), None);
}
