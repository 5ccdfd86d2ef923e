//! Property tests over random expression trees (depth <= 6, three inputs in
//! [-2, 2], safe domains: `exp` of a bounded argument, `log(1 + a^2)`,
//! `sqrt(1 + a^2)`, division by `1 + b^2`).
//!
//! - The AD gradient (`DualSVec64<3>`) matches central finite differences
//!   (step 1e-6 · max(1, |x|)): |AD − FD| <= 1e-6 · max(1, |AD|, 1e-7 · |f|)
//!   (the last term is the rounding floor of the difference quotient for
//!   large values).
//! - The tape equals a direct recursive evaluation of the graph
//!   (`Graph::eval_direct`), for `f64` exactly and for `DualSVec64<3>`
//!   exactly, also with the non-smooth operations (abs, min, max, select).

use mdl::ad::{Graph, NodeId, Tape};
use mdl::ir::{BinOp, UnOp};
use nalgebra::{U1, U3};
use num_dual::DualSVec64;
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum E {
    X(usize),
    C(f64),
    Un(u8, Box<E>),
    Bin(u8, Box<E>, Box<E>),
}

fn tree(smooth: bool) -> impl Strategy<Value = E> {
    let leaf = prop_oneof![(0usize..3).prop_map(E::X), (-2.0f64..2.0).prop_map(E::C)];
    let n_un: u8 = if smooth { 8 } else { 10 };
    let n_bin: u8 = if smooth { 5 } else { 9 };
    leaf.prop_recursive(6, 64, 2, move |inner| {
        prop_oneof![
            (0..n_un, inner.clone()).prop_map(|(o, a)| E::Un(o, Box::new(a))),
            (0..n_bin, inner.clone(), inner).prop_map(|(o, a, b)| E::Bin(
                o,
                Box::new(a),
                Box::new(b)
            )),
        ]
    })
}

fn build(g: &mut Graph, e: &E) -> NodeId {
    match e {
        E::X(i) => g.input(*i),
        E::C(c) => g.constant(*c),
        E::Un(o, a) => {
            let a = build(g, a);
            match o {
                0 => g.unary(UnOp::Sin, a),
                1 => g.unary(UnOp::Cos, a),
                2 => {
                    let t = g.unary(UnOp::Tanh, a);
                    g.unary(UnOp::Exp, t)
                }
                3 => {
                    let sq = g.powi(a, 2);
                    let one = g.constant(1.0);
                    let s = g.add(one, sq);
                    g.unary(UnOp::Log, s)
                }
                4 => g.unary(UnOp::Atan, a),
                5 => {
                    let sq = g.powi(a, 2);
                    let one = g.constant(1.0);
                    let s = g.add(one, sq);
                    g.unary(UnOp::Sqrt, s)
                }
                6 => g.neg(a),
                7 => {
                    // Bounded argument for cosh and sinh.
                    let t = g.unary(UnOp::Tanh, a);
                    g.unary(UnOp::Cosh, t)
                }
                8 => g.unary(UnOp::Abs, a),
                _ => {
                    let zero = g.constant(0.0);
                    let c = g.binary(BinOp::Gt, a, zero);
                    let s = g.unary(UnOp::Sin, a);
                    g.select(c, a, s)
                }
            }
        }
        E::Bin(o, a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            match o {
                0 => g.add(a, b),
                1 => g.sub(a, b),
                2 => g.mul(a, b),
                3 => {
                    let sq = g.powi(b, 2);
                    let one = g.constant(1.0);
                    let d = g.add(one, sq);
                    g.div(a, d)
                }
                4 => {
                    // a * atan2(1 + b^2, 1): a smooth two-argument atan2.
                    let sq = g.powi(b, 2);
                    let one = g.constant(1.0);
                    let d = g.add(one, sq);
                    let at = g.binary(BinOp::Atan2, d, one);
                    g.mul(a, at)
                }
                5 => g.binary(BinOp::Min, a, b),
                6 => g.binary(BinOp::Max, a, b),
                7 => {
                    let c = g.binary(BinOp::Lt, a, b);
                    g.select(c, b, a)
                }
                _ => {
                    let c = g.binary(BinOp::Ge, a, b);
                    g.mul(c, a)
                }
            }
        }
    }
}

fn seeded(x: &[f64; 3]) -> Vec<DualSVec64<3>> {
    (0..3)
        .map(|i| DualSVec64::<3>::from_re(x[i]).derivative(i))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn gradient_matches_central_differences(e in tree(true), x0 in -2.0f64..2.0, x1 in -2.0f64..2.0, x2 in -2.0f64..2.0) {
        let mut g = Graph::new();
        let root = build(&mut g, &e);
        let t = Tape::compile(&g, 3, &[root]);
        let x = [x0, x1, x2];
        let mut y = [DualSVec64::<3>::from_re(0.0)];
        t.eval(&seeded(&x), &mut y, &mut Vec::new());
        let grad = y[0].eps.unwrap_generic(U3, U1);
        let f = |x: &[f64; 3]| {
            let mut out = [0.0];
            t.eval(x, &mut out, &mut Vec::new());
            out[0]
        };
        for i in 0..3 {
            let h = 1e-6 * x[i].abs().max(1.0);
            let (mut xp, mut xm) = (x, x);
            xp[i] += h;
            xm[i] -= h;
            let fd = (f(&xp) - f(&xm)) / (2.0 * h);
            let tol = 1e-6 * grad[i].abs().max(1.0).max(1e-7 * y[0].re.abs());
            prop_assert!((grad[i] - fd).abs() <= tol, "d/dx{}: AD {} FD {} (f = {})", i, grad[i], fd, y[0].re);
        }
    }

    #[test]
    fn tape_equals_direct_graph_evaluation(e in tree(false), x0 in -2.0f64..2.0, x1 in -2.0f64..2.0, x2 in -2.0f64..2.0) {
        let mut g = Graph::new();
        let root = build(&mut g, &e);
        let t = Tape::compile(&g, 3, &[root]);
        let x = [x0, x1, x2];
        let mut y = [0.0];
        t.eval(&x, &mut y, &mut Vec::new());
        let direct = g.eval_direct(&x, root);
        prop_assert!(y[0] == direct || (y[0].is_nan() && direct.is_nan()), "tape {} direct {}", y[0], direct);
        let xd = seeded(&x);
        let mut yd = [DualSVec64::<3>::from_re(0.0)];
        t.eval(&xd, &mut yd, &mut Vec::new());
        let dd = g.eval_direct(&xd, root);
        prop_assert!(yd[0].re == dd.re);
        let (a, b) = (yd[0].eps.0.map(|v| v.as_slice().to_vec()), dd.eps.0.map(|v| v.as_slice().to_vec()));
        prop_assert_eq!(a.unwrap_or(vec![0.0; 3]), b.unwrap_or(vec![0.0; 3]));
        // Batched over three different points (branches may differ between
        // them) equals pointwise.
        let pts = [x, [x1, x2, x0], [-x0, 0.5 * x1, x2 - 1.0]];
        let xb: Vec<f64> = (0..3).flat_map(|i| pts.iter().map(move |p| p[i])).collect();
        let mut yb = [0.0; 3];
        t.eval_batch(3, &xb, &mut yb, &mut Vec::new());
        for (k, p) in pts.iter().enumerate() {
            let mut yk = [0.0];
            t.eval(p, &mut yk, &mut Vec::new());
            prop_assert!(yb[k] == yk[0] || (yb[k].is_nan() && yk[0].is_nan()), "batched {} pointwise {}", yb[k], yk[0]);
        }
    }
}
