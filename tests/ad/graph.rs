//! Hash-consing, folding, IR import and the tape compiler's slot reuse.
//! References: the structure each test builds by hand (node counts and
//! instruction counts follow from the construction); values against the
//! same formula written in Rust, exactly (the same IEEE operations in the
//! same order) unless a tolerance is stated.

use mdl::ad::{Graph, Instr, Node, Tape, TapeError};
use mdl::ir::{BinOp, ExprArena, ExprNode, UnOp, VarRef};
use std::collections::HashMap;

#[test]
fn identical_expressions_share_one_node() {
    let mut g = Graph::new();
    let build = |g: &mut Graph| {
        let x = g.input(0);
        let y = g.input(1);
        let s = g.unary(UnOp::Sin, x);
        let p = g.mul(s, y);
        let c = g.constant(2.5);
        g.add(p, c)
    };
    let a = build(&mut g);
    let n = g.len();
    let b = build(&mut g);
    assert_eq!(a, b);
    assert_eq!(g.len(), n, "the second build added no node");
    // Commutative operands are normalised: y*x is x*y; x-y is not y-x.
    let (x, y) = (g.input(0), g.input(1));
    assert_eq!(g.mul(x, y), g.mul(y, x));
    assert_eq!(g.add(x, y), g.add(y, x));
    assert_ne!(g.sub(x, y), g.sub(y, x));
    // Constants are shared by bit pattern: 0.0 and -0.0 differ.
    assert_eq!(g.constant(1.5), g.constant(1.5));
    assert_ne!(g.constant(0.0), g.constant(-0.0));
}

#[test]
fn common_subexpression_is_computed_once() {
    let mut g = Graph::new();
    let (x, y) = (g.input(0), g.input(1));
    let m1 = g.mul(x, y);
    let m2 = g.mul(x, y);
    let f = g.add(m1, m2);
    let t = Tape::compile(&g, 2, &[f]);
    assert_eq!(t.count_binary(BinOp::Mul), 1);
    assert_eq!(t.count_binary(BinOp::Add), 1);
    let mut out = [0.0];
    t.eval(&[3.0, -1.25], &mut out, &mut Vec::new());
    assert_eq!(out[0], 3.0 * -1.25 + 3.0 * -1.25);
}

#[test]
fn constant_folding_and_identities() {
    let mut g = Graph::new();
    let x = g.input(0);
    let (zero, one, two, three) = (
        g.constant(0.0),
        g.constant(1.0),
        g.constant(2.0),
        g.constant(3.0),
    );
    // Folding uses the tape's own scalar semantics: 2 * 3 = 6, sin(2), 2 < 3 = 1.
    let six = g.mul(two, three);
    assert_eq!(g.const_value(six), Some(6.0));
    let s = g.unary(UnOp::Sin, two);
    assert_eq!(g.const_value(s), Some(2f64.sin()));
    let lt = g.binary(BinOp::Lt, two, three);
    assert_eq!(g.const_value(lt), Some(1.0));
    // Identities.
    assert_eq!(g.add(x, zero), x);
    assert_eq!(g.add(zero, x), x);
    assert_eq!(g.sub(x, zero), x);
    assert_eq!(g.mul(x, one), x);
    assert_eq!(g.mul(one, x), x);
    assert_eq!(g.div(x, one), x);
    assert_eq!(g.mul(x, zero), zero);
    let nx = g.neg(x);
    assert_eq!(g.neg(nx), x);
    assert_eq!(g.sub(zero, x), nx);
    assert_eq!(g.powi(x, 1), x);
    assert_eq!(g.powi(x, 0), one);
    // pow with constant exponent: integer -> powi, otherwise powf.
    let p2 = g.binary(BinOp::Pow, x, two);
    assert_eq!(*g.node(p2), Node::Powi(x, 2));
    let half = g.constant(0.5);
    let ph = g.binary(BinOp::Pow, x, half);
    assert_eq!(*g.node(ph), Node::Powf(x, 0.5f64.to_bits()));
    // select with a constant condition or equal branches.
    let sq = g.powi(x, 2);
    assert_eq!(g.select(one, x, sq), x);
    assert_eq!(g.select(zero, x, sq), sq);
    let c = g.binary(BinOp::Gt, x, one);
    assert_eq!(g.select(c, sq, sq), sq);
}

#[test]
fn slots_are_reused_on_a_long_chain() {
    // y = sin(sin(...sin(x)...)) + x, 1000 sines: the chain needs 2 live slots
    // (x stays alive to the end) plus the destination.
    let mut g = Graph::new();
    let x = g.input(0);
    let mut v = x;
    for _ in 0..1000 {
        v = g.unary(UnOp::Sin, v);
    }
    let y = g.add(v, x);
    let t = Tape::compile(&g, 1, &[y]);
    assert!(t.n_slots() < t.n_instructions());
    assert!(t.n_slots() <= 3, "slots: {}", t.n_slots());
    let mut out = [0.0];
    t.eval(&[0.7], &mut out, &mut Vec::new());
    let mut r = 0.7f64;
    for _ in 0..1000 {
        r = r.sin();
    }
    assert_eq!(out[0], r + 0.7);
    // No instruction writes a slot it reads.
    for ins in t.instructions() {
        match *ins {
            Instr::Un { dst, a, .. } => assert_ne!(dst, a),
            Instr::Bin { dst, a, b, .. } => assert!(dst != a && dst != b),
            _ => {}
        }
    }
}

#[test]
fn outputs_can_be_inputs_constants_or_shared() {
    let mut g = Graph::new();
    let x = g.input(0);
    let y = g.input(1);
    let c = g.constant(4.0);
    let p = g.mul(x, y);
    let t = Tape::compile(&g, 2, &[p, x, c, p]);
    let mut out = [0.0; 4];
    t.eval(&[2.0, 5.0], &mut out, &mut Vec::new());
    assert_eq!(out, [10.0, 2.0, 4.0, 10.0]);
}

#[test]
fn invalid_tapes_are_errors() {
    let mut g = Graph::new();
    let x = g.input(3);
    assert_eq!(
        Tape::try_compile(&g, 2, &[x]).err(),
        Some(TapeError::InputOutOfRange {
            input: 3,
            n_inputs: 2
        })
    );
    assert_eq!(
        Tape::try_compile(&g, 5, &[mdl::ad::NodeId(99)]).err(),
        Some(TapeError::NoSuchNode(99))
    );
}

#[test]
fn import_translates_ir_and_shares_subexpressions() {
    // f = (s * s) + exp(s) with s = state0 * 2 + param0, built as an IR tree with
    // `s` present twice (separate IR nodes) and once shared.
    let mut a = ExprArena::new();
    let st = a.var(VarRef::State(0));
    let pa = a.var(VarRef::Param(0));
    let two = a.constant(2.0);
    let m = a.binary(BinOp::Mul, st, two);
    let s1 = a.binary(BinOp::Add, m, pa);
    let m2 = a.binary(BinOp::Mul, st, two);
    let s2 = a.binary(BinOp::Add, m2, pa);
    let sq = a.binary(BinOp::Mul, s1, s2);
    let e = a.unary(UnOp::Exp, s1);
    let f = a.binary(BinOp::Add, sq, e);
    let cube = a.push(ExprNode::Powi(s2, 3));
    let sel = a.push(ExprNode::Select(st, cube, pa));

    let mut g = Graph::new();
    let mut leaf = |v: VarRef| match v {
        VarRef::State(0) => mdl::ad::NodeId(0),
        _ => mdl::ad::NodeId(1),
    };
    g.input(0);
    g.input(1);
    let mut memo = HashMap::new();
    let root = g.import(&a, f, &[], &mut leaf, &mut memo);
    let root2 = g.import(&a, sel, &[], &mut leaf, &mut memo);
    let t = Tape::compile(&g, 2, &[root, root2]);
    // s is computed once: one Mul (state*2 folded to BinSC), one Add for s, one Mul s*s.
    assert_eq!(t.count_binary(BinOp::Mul), 2);
    let (xs, xp) = (0.3f64, -0.2f64);
    let mut out = [0.0; 2];
    t.eval(&[xs, xp], &mut out, &mut Vec::new());
    let s = xs * 2.0 + xp;
    assert_eq!(out[0], s * s + s.exp());
    assert_eq!(out[1], s.powi(3));
    // Unknown tables are errors from try_import.
    let tab = a.push(ExprNode::Table1(7, st));
    let err = g.try_import(&a, tab, &[], &mut leaf, &mut memo);
    assert_eq!(err, Err(mdl::ad::ImportError::NoSuchTable(7)));
}

#[test]
fn import_of_a_deep_expression_does_not_recurse() {
    // A sum of 200000 terms as a left-deep IR tree.
    let mut a = ExprArena::new();
    let x = a.var(VarRef::State(0));
    let mut acc = x;
    for _ in 0..200_000 {
        acc = a.binary(BinOp::Add, acc, x);
    }
    let mut g = Graph::new();
    let xi = g.input(0);
    let root = g.import(&a, acc, &[], &mut |_| xi, &mut HashMap::new());
    let t = Tape::compile(&g, 1, &[root]);
    let mut out = [0.0];
    t.eval(&[1.0], &mut out, &mut Vec::new());
    assert_eq!(out[0], 200_001.0);
}

#[test]
fn tape_equals_direct_graph_evaluation() {
    let mut g = Graph::new();
    let (x, y) = (g.input(0), g.input(1));
    let a = g.unary(UnOp::Cos, x);
    let b = g.binary(BinOp::Atan2, a, y);
    let c = g.powi(b, 3);
    let d = g.binary(BinOp::Max, c, x);
    let e = g.div(d, y);
    let t = Tape::compile(&g, 2, &[e, c]);
    let mut out = [0.0; 2];
    for &(px, py) in &[(0.3, 1.2), (-1.0, 0.4), (2.0, -3.0)] {
        t.eval(&[px, py], &mut out, &mut Vec::new());
        assert_eq!(out[0], g.eval_direct(&[px, py], e));
        assert_eq!(out[1], g.eval_direct(&[px, py], c));
    }
}

#[test]
fn sin_and_cos_of_one_operand_are_fused() {
    // sin(x) * cos(x) + cos(x): one SinCos instruction, values bit-identical
    // to the direct evaluation (std's sin_cos is sin and cos).
    let mut g = Graph::new();
    let x = g.input(0);
    let s = g.unary(UnOp::Sin, x);
    let c = g.unary(UnOp::Cos, x);
    let p = g.mul(s, c);
    let f = g.add(p, c);
    let t = Tape::compile(&g, 1, &[f]);
    let n_sincos = t
        .instructions()
        .iter()
        .filter(|i| matches!(i, Instr::SinCos { .. }))
        .count();
    let n_un = t
        .instructions()
        .iter()
        .filter(|i| matches!(i, Instr::Un { .. }))
        .count();
    assert_eq!((n_sincos, n_un), (1, 0));
    let mut out = [0.0];
    for &p in &[-2.0, 0.3, 1.7] {
        t.eval(&[p], &mut out, &mut Vec::new());
        assert_eq!(out[0], g.eval_direct(&[p], f));
    }
}

#[test]
fn branch_only_work_is_guarded_and_exact() {
    // y = if x < 1 then exp(sin(x)) * 2 else log(x) + x: exp, sin and log are
    // needed by one branch each and get guards; the condition is computed first.
    // Reference: the same formula in Rust, exactly, pointwise and batched over
    // points on both sides.
    let mut g = Graph::new();
    let x = g.input(0);
    let one = g.constant(1.0);
    let two = g.constant(2.0);
    let c = g.binary(BinOp::Lt, x, one);
    let s = g.unary(UnOp::Sin, x);
    let e = g.unary(UnOp::Exp, s);
    let a = g.mul(e, two);
    let l = g.unary(UnOp::Log, x);
    let b = g.add(l, x);
    let y = g.select(c, a, b);
    let t = Tape::compile(&g, 1, &[y]);
    assert_eq!(t.n_guarded(), 3);
    let reference = |x: f64| {
        if x < 1.0 {
            x.sin().exp() * 2.0
        } else {
            x.ln() + x
        }
    };
    let pts: Vec<f64> = (0..40).map(|k| -1.0 + 0.07 * k as f64).collect();
    let mut yb = vec![0.0; pts.len()];
    t.eval_batch(pts.len(), &pts, &mut yb, &mut Vec::new());
    for (k, &p) in pts.iter().enumerate() {
        let mut out = [0.0];
        t.eval(&[p], &mut out, &mut Vec::new());
        assert_eq!(out[0], reference(p));
        assert_eq!(yb[k], reference(p));
    }
    // exp(sin(x)) also an output: only log keeps its guard.
    let t2 = Tape::compile(&g, 1, &[y, e]);
    assert_eq!(t2.n_guarded(), 1);
}
