//! Random smooth test functions shared by the tests of `mdl::ad` (drawn with the
//! deterministic [`Rng`], so every run checks the same functions), and the B2 model.
#![allow(dead_code)]

pub mod b2;

use mdl::ad::{Graph, NodeId, Tape};
use mdl::ir::{BinOp, UnOp};

use crate::common::Rng;

/// A random smooth expression of depth <= `depth` over the inputs `vars`.
pub fn random_expr(g: &mut Graph, rng: &mut Rng, vars: &[usize], depth: usize) -> NodeId {
    if depth == 0 || rng.below(4) == 0 {
        let x = g.input(vars[rng.below(vars.len())]);
        return if rng.below(2) == 0 {
            x
        } else {
            let c = g.constant(0.5 + rng.unit());
            g.mul(c, x)
        };
    }
    let a = random_expr(g, rng, vars, depth - 1);
    match rng.below(9) {
        0 => {
            let b = random_expr(g, rng, vars, depth - 1);
            g.add(a, b)
        }
        1 => {
            let b = random_expr(g, rng, vars, depth - 1);
            g.mul(a, b)
        }
        2 => {
            let b = random_expr(g, rng, vars, depth - 1);
            g.sub(a, b)
        }
        3 => g.unary(UnOp::Sin, a),
        4 => {
            let t = g.unary(UnOp::Tanh, a);
            g.unary(UnOp::Exp, t)
        }
        5 => {
            let b = random_expr(g, rng, vars, depth - 1);
            let b2 = g.powi(b, 2);
            let one = g.constant(1.0);
            let d = g.add(one, b2);
            g.div(a, d)
        }
        6 => g.unary(UnOp::Atan, a),
        7 => g.powi(a, 3),
        _ => {
            // atan2(a, 1 + b^2): away from the singular (0, 0).
            let b = random_expr(g, rng, vars, depth - 1);
            let b2 = g.powi(b, 2);
            let one = g.constant(1.0);
            let d = g.add(one, b2);
            g.binary(BinOp::Atan2, a, d)
        }
    }
}

/// A random function of `n` inputs and `m` outputs, each output using 1..=4 inputs.
pub fn random_function(seed: u64, n: usize, m: usize) -> Tape {
    let mut rng = Rng(seed);
    let mut g = Graph::new();
    let mut outs = Vec::new();
    for _ in 0..m {
        let k = 1 + rng.below(4);
        let vars: Vec<usize> = (0..k).map(|_| rng.below(n)).collect();
        outs.push(random_expr(&mut g, &mut rng, &vars, 4));
    }
    Tape::compile(&g, n, &outs)
}
