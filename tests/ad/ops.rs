//! Benchmark B3 (first part): every elementary operation of the expression
//! engine, differentiated through the tape with `f64`, `Dual64`,
//! `DualSVec64<2>`, `Dual2_64` and `HyperDual64`.
//!
//! References and tolerances:
//! - closed-form first and second derivatives (calculus tables, written out
//!   below): |AD − closed form| <= 1e-12 · max(1, |closed form|);
//! - central finite differences of the `f64` tape, step h = 1e-5 · max(1, |x|):
//!   |AD − FD| <= 1e-6 · max(1, |AD|) for first derivatives, and central
//!   differences of the AD first derivatives for second derivatives (same
//!   tolerance);
//! - values: the `f64` tape against `std` (`f64` methods), and dual values
//!   against `f64` values, 1e-14 relative;
//! - batched evaluation against pointwise evaluation: bit-identical;
//! - tables: linear tables against their closed form (segment slope); Akima,
//!   PCHIP, natural cubic and 2-D tables against the table's own generic
//!   evaluation with the same dual types (1e-12) and finite differences (1e-6).

use mdl::ad::{Graph, Tape};
use mdl::ir::{BinOp, UnOp};
use nalgebra::{U1, U2};
use num_dual::{Dual2_64, Dual64, DualNum, DualSVec64, HyperDual64};

fn close(ad: f64, reference: f64, tol: f64) -> bool {
    (ad - reference).abs() <= tol * reference.abs().max(1.0)
}

fn assert_close(what: &str, ad: f64, reference: f64, tol: f64) {
    assert!(
        close(ad, reference, tol),
        "{what}: AD {ad:e} vs reference {reference:e} (tol {tol:e})"
    );
}

fn eval1<D: mdl::ad::AdScalar>(t: &Tape, x: &[D]) -> D {
    let mut y = vec![D::from(0.0); 1];
    let mut w = Vec::new();
    t.eval(x, &mut y, &mut w);
    y[0]
}

/// Closed forms: value, first and second derivative.
type Closed1 = fn(f64) -> (f64, f64, f64);

fn unary_cases() -> Vec<(UnOp, Closed1, Vec<f64>)> {
    let pts = vec![-2.3, -0.7, 0.3, 1.1, 2.9];
    let pos = vec![0.05, 0.4, 1.0, 3.7, 12.0];
    let unit = vec![-0.9, -0.35, 0.1, 0.6, 0.95];
    vec![
        (UnOp::Neg, |x| (-x, -1.0, 0.0), pts.clone()),
        (
            UnOp::Sqrt,
            |x| (x.sqrt(), 0.5 / x.sqrt(), -0.25 / (x * x.sqrt())),
            pos.clone(),
        ),
        (UnOp::Exp, |x| (x.exp(), x.exp(), x.exp()), pts.clone()),
        (
            UnOp::Log,
            |x| (x.ln(), 1.0 / x, -1.0 / (x * x)),
            pos.clone(),
        ),
        (UnOp::Sin, |x| (x.sin(), x.cos(), -x.sin()), pts.clone()),
        (UnOp::Cos, |x| (x.cos(), -x.sin(), -x.cos()), pts.clone()),
        (
            UnOp::Tan,
            |x| {
                let t = x.tan();
                (t, 1.0 + t * t, 2.0 * t * (1.0 + t * t))
            },
            vec![-1.2, -0.5, 0.2, 0.8, 1.4],
        ),
        (
            UnOp::Asin,
            |x| {
                (
                    x.asin(),
                    1.0 / (1.0 - x * x).sqrt(),
                    x / (1.0 - x * x).powf(1.5),
                )
            },
            unit.clone(),
        ),
        (
            UnOp::Acos,
            |x| {
                (
                    x.acos(),
                    -1.0 / (1.0 - x * x).sqrt(),
                    -x / (1.0 - x * x).powf(1.5),
                )
            },
            unit.clone(),
        ),
        (
            UnOp::Atan,
            |x| {
                (
                    x.atan(),
                    1.0 / (1.0 + x * x),
                    -2.0 * x / (1.0 + x * x).powi(2),
                )
            },
            pts.clone(),
        ),
        (UnOp::Sinh, |x| (x.sinh(), x.cosh(), x.sinh()), pts.clone()),
        (UnOp::Cosh, |x| (x.cosh(), x.sinh(), x.cosh()), pts.clone()),
        (
            UnOp::Tanh,
            |x| {
                let t = x.tanh();
                (t, 1.0 - t * t, -2.0 * t * (1.0 - t * t))
            },
            pts.clone(),
        ),
        (UnOp::Abs, |x| (x.abs(), x.signum(), 0.0), pts.clone()),
        (
            UnOp::Not,
            |x| (if x == 0.0 { 1.0 } else { 0.0 }, 0.0, 0.0),
            vec![-1.0, 0.0, 2.0],
        ),
    ]
}

/// Checks a one-input tape at `x` against closed forms `(f, f', f'')`.
fn check_1d(name: &str, t: &Tape, x: f64, (f, d1, d2): (f64, f64, f64), fd: bool) {
    let v = eval1(t, &[x]);
    assert_close(&format!("{name} value at {x}"), v, f, 1e-14);
    let d = eval1(t, &[Dual64::from_re(x).derivative()]);
    // num-dual computes some values differently from std (tan = sin/cos): a few ulps.
    assert_close(&format!("{name} Dual64 value at {x}"), d.re, v, 1e-14);
    assert_close(&format!("{name} Dual64 d/dx at {x}"), d.eps, d1, 1e-12);
    let s = eval1(t, &[DualSVec64::<2>::from_re(x).derivative(1)]);
    let g = s.eps.unwrap_generic(U2, U1);
    assert_eq!(g[0], 0.0, "{name}: unseeded lane");
    assert_close(&format!("{name} DualSVec64 d/dx at {x}"), g[1], d1, 1e-12);
    let d2v = eval1(t, &[Dual2_64::from_re(x).derivative()]);
    assert_close(&format!("{name} Dual2 d/dx at {x}"), d2v.v1, d1, 1e-12);
    assert_close(&format!("{name} Dual2 d2/dx2 at {x}"), d2v.v2, d2, 1e-12);
    let h = eval1(t, &[HyperDual64::from_re(x).derivative1().derivative2()]);
    assert_close(
        &format!("{name} HyperDual d2/dx2 at {x}"),
        h.eps1eps2,
        d2,
        1e-12,
    );
    if fd {
        let hs = 1e-5 * x.abs().max(1.0);
        let fdv = (eval1(t, &[x + hs]) - eval1(t, &[x - hs])) / (2.0 * hs);
        assert_close(&format!("{name} FD d/dx at {x}"), d.eps, fdv, 1e-6);
        let dp = eval1(t, &[Dual64::from_re(x + hs).derivative()]).eps;
        let dm = eval1(t, &[Dual64::from_re(x - hs).derivative()]).eps;
        assert_close(
            &format!("{name} FD d2/dx2 at {x}"),
            d2v.v2,
            (dp - dm) / (2.0 * hs),
            1e-6,
        );
    }
}

#[test]
fn unary_ops_against_closed_forms_and_finite_differences() {
    for (op, closed, pts) in unary_cases() {
        let mut g = Graph::new();
        let x = g.input(0);
        let y = g.unary(op, x);
        let t = Tape::compile(&g, 1, &[y]);
        for &p in &pts {
            check_1d(&format!("{op:?}"), &t, p, closed(p), op != UnOp::Not);
        }
        // Batched over all points == pointwise, bit for bit, for f64 and Dual64.
        let mut yb = vec![0.0; pts.len()];
        t.eval_batch(pts.len(), &pts, &mut yb, &mut Vec::new());
        let xd: Vec<Dual64> = pts
            .iter()
            .map(|&p| Dual64::from_re(p).derivative())
            .collect();
        let mut yd = vec![Dual64::from_re(0.0); pts.len()];
        t.eval_batch(pts.len(), &xd, &mut yd, &mut Vec::new());
        for (k, &p) in pts.iter().enumerate() {
            assert_eq!(
                yb[k].to_bits(),
                eval1(&t, &[p]).to_bits(),
                "{op:?} batched value"
            );
            let d = eval1(&t, &[Dual64::from_re(p).derivative()]);
            assert_eq!(
                (yd[k].re, yd[k].eps),
                (d.re, d.eps),
                "{op:?} batched Dual64"
            );
        }
    }
}

#[test]
fn integer_and_real_powers() {
    for n in [-3, -2, -1, 2, 3, 5] {
        let mut g = Graph::new();
        let x = g.input(0);
        let y = g.powi(x, n);
        let t = Tape::compile(&g, 1, &[y]);
        let nf = n as f64;
        for &p in &[-1.7f64, -0.4, 0.6, 2.2] {
            let closed = (
                p.powi(n),
                nf * p.powi(n - 1),
                nf * (nf - 1.0) * p.powi(n - 2),
            );
            check_1d(&format!("powi {n}"), &t, p, closed, true);
        }
    }
    // pow(x, c) with a constant non-integer exponent becomes powf.
    for c in [2.5, -0.5, 1.0 / 3.0] {
        let mut g = Graph::new();
        let x = g.input(0);
        let cn = g.constant(c);
        let y = g.binary(BinOp::Pow, x, cn);
        let t = Tape::compile(&g, 1, &[y]);
        for &p in &[0.3f64, 1.0, 4.5] {
            let closed = (
                p.powf(c),
                c * p.powf(c - 1.0),
                c * (c - 1.0) * p.powf(c - 2.0),
            );
            check_1d(&format!("powf {c}"), &t, p, closed, true);
        }
    }
}

/// Closed forms of a binary op: value, gradient (a, b), Hessian (aa, ab, bb).
type Closed2 = fn(f64, f64) -> (f64, [f64; 2], [f64; 3]);

fn binary_cases() -> Vec<(BinOp, Closed2)> {
    vec![
        (BinOp::Add, |a, b| (a + b, [1.0, 1.0], [0.0; 3])),
        (BinOp::Sub, |a, b| (a - b, [1.0, -1.0], [0.0; 3])),
        (BinOp::Mul, |a, b| (a * b, [b, a], [0.0, 1.0, 0.0])),
        (BinOp::Div, |a, b| {
            (
                a / b,
                [1.0 / b, -a / (b * b)],
                [0.0, -1.0 / (b * b), 2.0 * a / (b * b * b)],
            )
        }),
        (BinOp::Pow, |a, b| {
            let f = a.powf(b);
            let l = a.ln();
            (
                f,
                [b * a.powf(b - 1.0), f * l],
                [
                    b * (b - 1.0) * a.powf(b - 2.0),
                    a.powf(b - 1.0) * (1.0 + b * l),
                    f * l * l,
                ],
            )
        }),
        (BinOp::Atan2, |a, b| {
            let r2 = a * a + b * b;
            (
                a.atan2(b),
                [b / r2, -a / r2],
                [
                    -2.0 * a * b / (r2 * r2),
                    (a * a - b * b) / (r2 * r2),
                    2.0 * a * b / (r2 * r2),
                ],
            )
        }),
        (BinOp::Min, |a, b| {
            if a <= b {
                (a, [1.0, 0.0], [0.0; 3])
            } else {
                (b, [0.0, 1.0], [0.0; 3])
            }
        }),
        (BinOp::Max, |a, b| {
            if a >= b {
                (a, [1.0, 0.0], [0.0; 3])
            } else {
                (b, [0.0, 1.0], [0.0; 3])
            }
        }),
        (BinOp::Lt, |a, b| {
            (if a < b { 1.0 } else { 0.0 }, [0.0; 2], [0.0; 3])
        }),
        (BinOp::Le, |a, b| {
            (if a <= b { 1.0 } else { 0.0 }, [0.0; 2], [0.0; 3])
        }),
        (BinOp::Gt, |a, b| {
            (if a > b { 1.0 } else { 0.0 }, [0.0; 2], [0.0; 3])
        }),
        (BinOp::Ge, |a, b| {
            (if a >= b { 1.0 } else { 0.0 }, [0.0; 2], [0.0; 3])
        }),
        (BinOp::Eq, |a, b| {
            (if a == b { 1.0 } else { 0.0 }, [0.0; 2], [0.0; 3])
        }),
        (BinOp::Ne, |a, b| {
            (if a != b { 1.0 } else { 0.0 }, [0.0; 2], [0.0; 3])
        }),
        (BinOp::And, |a, b| {
            (
                if a != 0.0 && b != 0.0 { 1.0 } else { 0.0 },
                [0.0; 2],
                [0.0; 3],
            )
        }),
        (BinOp::Or, |a, b| {
            (
                if a != 0.0 || b != 0.0 { 1.0 } else { 0.0 },
                [0.0; 2],
                [0.0; 3],
            )
        }),
    ]
}

fn check_2d(name: &str, t: &Tape, a: f64, b: f64, closed: (f64, [f64; 2], [f64; 3])) {
    let (f, g, h) = closed;
    let here = format!("{name} at ({a}, {b})");
    assert_close(&format!("{here} value"), eval1(t, &[a, b]), f, 1e-14);
    let s = eval1(
        t,
        &[
            DualSVec64::<2>::from_re(a).derivative(0),
            DualSVec64::<2>::from_re(b).derivative(1),
        ],
    );
    let grad = s.eps.unwrap_generic(U2, U1);
    for i in 0..2 {
        assert_close(
            &format!("{here} DualSVec64 grad[{i}]"),
            grad[i],
            g[i],
            1e-12,
        );
        let mut xp = [a, b];
        let mut xm = [a, b];
        let hs = 1e-5 * xp[i].abs().max(1.0);
        xp[i] += hs;
        xm[i] -= hs;
        let fd = (eval1(t, &xp) - eval1(t, &xm)) / (2.0 * hs);
        assert_close(&format!("{here} FD grad[{i}]"), grad[i], fd, 1e-6);
    }
    let re = Dual2_64::from_re;
    let haa = eval1(t, &[re(a).derivative(), re(b)]).v2;
    let hbb = eval1(t, &[re(a), re(b).derivative()]).v2;
    let hab = eval1(
        t,
        &[
            HyperDual64::from_re(a).derivative1(),
            HyperDual64::from_re(b).derivative2(),
        ],
    )
    .eps1eps2;
    assert_close(&format!("{here} Dual2 d2/da2"), haa, h[0], 1e-12);
    assert_close(&format!("{here} HyperDual d2/dadb"), hab, h[1], 1e-12);
    assert_close(&format!("{here} Dual2 d2/db2"), hbb, h[2], 1e-12);
}

#[test]
fn binary_ops_against_closed_forms_and_finite_differences() {
    let pts = [(0.7, 1.9), (2.4, 0.35), (1.3, -0.8), (3.1, 2.2), (0.0, 1.5)];
    for (op, closed) in binary_cases() {
        let mut g = Graph::new();
        let a = g.input(0);
        let b = g.input(1);
        let y = g.binary(op, a, b);
        let t = Tape::compile(&g, 2, &[y]);
        for &(pa, pb) in &pts {
            // Pow's closed form needs a > 0; the others hold everywhere used here.
            if op == BinOp::Pow && pa <= 0.0 {
                continue;
            }
            check_2d(&format!("{op:?}"), &t, pa, pb, closed(pa, pb));
        }
    }
}

#[test]
fn operations_with_a_constant_operand() {
    // `c op x` and `x op c` compile to the constant-operand instructions;
    // closed forms as above with one argument fixed.
    for (op, closed) in binary_cases() {
        for &(c, x) in &[(1.7, 0.6), (0.45, 2.3)] {
            let mut g = Graph::new();
            let xi = g.input(0);
            let cn = g.constant(c);
            let left = g.binary(op, cn, xi);
            let right = g.binary(op, xi, cn);
            let t = Tape::compile(&g, 1, &[left, right]);
            let mut y = vec![Dual2_64::from_re(0.0); 2];
            t.eval(
                &[Dual2_64::from_re(x).derivative()],
                &mut y,
                &mut Vec::new(),
            );
            let (fl, gl, hl) = closed(c, x);
            let (fr, gr, hr) = closed(x, c);
            let name = format!("{op:?} with constant {c} at {x}");
            assert_close(&format!("{name}: c op x"), y[0].re, fl, 1e-14);
            assert_close(&format!("{name}: c op x, d/dx"), y[0].v1, gl[1], 1e-12);
            assert_close(&format!("{name}: c op x, d2/dx2"), y[0].v2, hl[2], 1e-12);
            assert_close(&format!("{name}: x op c"), y[1].re, fr, 1e-14);
            assert_close(&format!("{name}: x op c, d/dx"), y[1].v1, gr[0], 1e-12);
            assert_close(&format!("{name}: x op c, d2/dx2"), y[1].v2, hr[0], 1e-12);
        }
    }
}

#[test]
fn select_differentiates_the_chosen_branch() {
    // if x > 1 then x^3 else sin(x): reference 3x^2 / cos(x), 6x / -sin(x).
    let mut g = Graph::new();
    let x = g.input(0);
    let one = g.constant(1.0);
    let c = g.binary(BinOp::Gt, x, one);
    let a = g.powi(x, 3);
    let b = g.unary(UnOp::Sin, x);
    let y = g.select(c, a, b);
    let t = Tape::compile(&g, 1, &[y]);
    for &p in &[-0.5f64, 0.3, 1.5, 2.5] {
        let closed = if p > 1.0 {
            (p.powi(3), 3.0 * p * p, 6.0 * p)
        } else {
            (p.sin(), p.cos(), -p.sin())
        };
        check_1d("select", &t, p, closed, true);
    }
}

#[test]
fn tables_through_the_tape() {
    use mdl::interp::{Extrapolation, Method1, Method2, Table1D, Table2D};
    use std::sync::Arc;
    // Linear 1-D table: closed form (slope of the segment, zero curvature).
    let xs = vec![0.0, 1.0, 2.5, 4.0];
    let ys = vec![1.0, 3.0, 2.0, 5.0];
    let lin = Arc::new(
        Table1D::new(
            xs.clone(),
            ys.clone(),
            Method1::Linear,
            Extrapolation::Clamp,
        )
        .unwrap(),
    );
    let mut g = Graph::new();
    let x = g.input(0);
    let y = g.table1(lin, x);
    let t = Tape::compile(&g, 1, &[y]);
    for &(p, slope, base, x0) in &[
        (0.4, 2.0, 1.0, 0.0),
        (1.7, -1.0 / 1.5, 3.0, 1.0),
        (3.2, 2.0, 2.0, 2.5),
    ] {
        check_1d(
            "linear table",
            &t,
            p,
            (base + slope * (p - x0), slope, 0.0),
            true,
        );
    }
    // Akima and natural cubic tables, and a bicubic 2-D table: against the
    // table's own generic evaluation (exactly) and finite differences (1e-6).
    for method in [Method1::Akima, Method1::NaturalCubic, Method1::Pchip] {
        let tab = Arc::new(
            Table1D::new(xs.clone(), ys.clone(), method, Extrapolation::Extrapolate).unwrap(),
        );
        let mut g = Graph::new();
        let x = g.input(0);
        let s = g.unary(UnOp::Sin, x);
        let y = g.table1(tab.clone(), s);
        let t = Tape::compile(&g, 1, &[y]);
        for &p in &[0.3f64, 0.9, 1.4] {
            let d = tab.eval(Dual2_64::from_re(p).derivative().sin());
            check_1d(
                &format!("{method:?} table"),
                &t,
                p,
                (d.re, d.v1, d.v2),
                true,
            );
        }
    }
    let gx = vec![0.0, 1.0, 2.0, 3.0];
    let gy = vec![0.0, 0.5, 1.5];
    let gz: Vec<f64> = (0..12)
        .map(|i| ((i * 7 % 5) as f64) - 0.3 * i as f64)
        .collect();
    for method in [Method2::Bilinear, Method2::Bicubic] {
        let tab = Arc::new(
            Table2D::new(
                gx.clone(),
                gy.clone(),
                gz.clone(),
                method,
                Extrapolation::Extrapolate,
            )
            .unwrap(),
        );
        let mut g = Graph::new();
        let (a, b) = (g.input(0), g.input(1));
        let y = g.table2(tab.clone(), a, b);
        let t = Tape::compile(&g, 2, &[y]);
        for &(pa, pb) in &[(0.3, 0.2), (1.6, 0.9), (2.7, 1.2)] {
            let v = tab.eval(pa, pb);
            let s = tab.eval(
                DualSVec64::<2>::from_re(pa).derivative(0),
                DualSVec64::<2>::from_re(pb).derivative(1),
            );
            let grad = s.eps.unwrap_generic(U2, U1);
            let re = Dual2_64::from_re;
            let haa = tab.eval(re(pa).derivative(), re(pb)).v2;
            let hbb = tab.eval(re(pa), re(pb).derivative()).v2;
            let hab = tab
                .eval(
                    HyperDual64::from_re(pa).derivative1(),
                    HyperDual64::from_re(pb).derivative2(),
                )
                .eps1eps2;
            check_2d(
                &format!("{method:?} table"),
                &t,
                pa,
                pb,
                (v, [grad[0], grad[1]], [haa, hab, hbb]),
            );
        }
    }
}
