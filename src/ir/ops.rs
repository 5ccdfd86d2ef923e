//! The scalar meaning of every IR operation, written once.
//!
//! [`unary`] and [`binary`] are generic over the number type ([`Scalar`]): `semantic`
//! folds constants with them on `f64` and `ad` evaluates its tape with them on dual
//! numbers, so a folded constant and an evaluated node cannot disagree (`ad::ops` adds
//! the tape's constant-operand forms and takes `select`'s branch from [`selects_first`]);
//! [`Folder`] evaluates an
//! expression of the arena with values for its leaves (a constant initial value of a PTMS
//! vertex, the terms of a PTMS energy balance) as the `ad` tape would, without compiling
//! one.
//!
//! Conventions (the language reference's): comparisons and logic give exactly 1.0 or 0.0;
//! `min`, `max` and `abs` choose a branch (at a tie `min`/`max` take the first operand,
//! `abs` the positive branch, so `d|x|/dx = 1` at 0); `select` chooses by its condition
//! (non-zero = true); `pow` is `f64::powf`, and with a constant exponent `c` it is
//! [`pow_constant`].

use super::{BinOp, ExprArena, ExprId, ExprNode, Table, UnOp, VarRef};
use num_dual::DualNum;
use std::collections::HashMap;

/// `1.0` for true, `0.0` for false.
#[inline(always)]
pub fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// Whether `abs` keeps its operand (the positive branch, taken at 0).
#[inline(always)]
pub fn abs_positive(a: f64) -> bool {
    a >= 0.0
}

/// Whether `min(a, b)` is `a` (taken at a tie).
#[inline(always)]
pub fn min_first(a: f64, b: f64) -> bool {
    a <= b
}

/// Whether `max(a, b)` is `a` (taken at a tie).
#[inline(always)]
pub fn max_first(a: f64, b: f64) -> bool {
    a >= b
}

/// Logical not: whether `a` is false (zero).
#[inline(always)]
pub fn not(a: f64) -> bool {
    a == 0.0
}

/// Whether `if c then a else b` is `a`.
#[inline(always)]
pub fn selects_first(c: f64) -> bool {
    c != 0.0
}

/// The truth of a comparison or logical operation, `None` for the arithmetic ones.
#[inline(always)]
pub fn logical(op: BinOp, a: f64, b: f64) -> Option<bool> {
    Some(match op {
        BinOp::Lt => a < b,
        BinOp::Le => a <= b,
        BinOp::Gt => a > b,
        BinOp::Ge => a >= b,
        BinOp::Eq => a == b,
        BinOp::Ne => a != b,
        BinOp::And => a != 0.0 && b != 0.0,
        BinOp::Or => a != 0.0 || b != 0.0,
        _ => return None,
    })
}

/// The number types an operation is evaluated on: `f64` (constant folding, values) and
/// any num-dual number over `f64` (`Dual64`, `DualSVec64<K>`, `Dual2_64`,
/// `HyperDualSVec64<M, N>`, ...) for derivatives. On `f64` num-dual's operations are
/// `f64`'s own, so one generic table gives the folded constants and the tape's values.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// `op(a)`. Branches are decided on the real part.
#[inline(always)]
pub fn unary<D: Scalar>(op: UnOp, a: D) -> D {
    match op {
        UnOp::Neg => -a,
        UnOp::Sqrt => a.sqrt(),
        UnOp::Exp => a.exp(),
        UnOp::Log => a.ln(),
        UnOp::Sin => a.sin(),
        UnOp::Cos => a.cos(),
        UnOp::Tan => a.tan(),
        UnOp::Asin => a.asin(),
        UnOp::Acos => a.acos(),
        UnOp::Atan => a.atan(),
        UnOp::Sinh => a.sinh(),
        UnOp::Cosh => a.cosh(),
        UnOp::Tanh => a.tanh(),
        UnOp::Abs => {
            if abs_positive(a.re()) {
                a
            } else {
                -a
            }
        }
        UnOp::Not => D::from(truth(not(a.re()))),
    }
}

/// `a op b`. Branches are decided on the real part.
///
/// `Pow` is num-dual's `powd`: `f64::powf` on `f64`, and `exp(b ln a)` on dual numbers,
/// exact for `a > 0` with NaN derivatives for `a <= 0` (the graph turns constant exponents
/// into `powi`/`powf`, which handle `a <= 0`).
#[inline(always)]
pub fn binary<D: Scalar>(op: BinOp, a: D, b: D) -> D {
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Pow => a.powd(b),
        BinOp::Atan2 => a.atan2(b),
        BinOp::Min => {
            if min_first(a.re(), b.re()) {
                a
            } else {
                b
            }
        }
        BinOp::Max => {
            if max_first(a.re(), b.re()) {
                a
            } else {
                b
            }
        }
        _ => D::from(truth(logical(op, a.re(), b.re()).unwrap_or(false))),
    }
}

/// The integer exponent a constant real exponent `p` stands for: `p` itself when it is an
/// integer of magnitude at most 64 (then `a^p` is `powi`, exact in its derivatives at
/// `a <= 0`), else `None` (then `powf`).
pub fn integer_exponent(p: f64) -> Option<i32> {
    (p == p.round() && p.abs() <= 64.0).then_some(p as i32)
}

/// `a^p` for a constant exponent `p` (see [`integer_exponent`]).
pub fn pow_constant(a: f64, p: f64) -> f64 {
    match integer_exponent(p) {
        Some(n) => a.powi(n),
        None => a.powf(p),
    }
}

/// Whether `op` is commutative (its operands may be swapped when hash-consing).
pub fn commutative(op: BinOp) -> bool {
    matches!(
        op,
        BinOp::Add | BinOp::Mul | BinOp::Eq | BinOp::Ne | BinOp::And | BinOp::Or
    )
}

/// Whether `op`'s result has a zero derivative everywhere (comparison/logic).
pub fn is_logical_bin(op: BinOp) -> bool {
    matches!(
        op,
        BinOp::Lt
            | BinOp::Le
            | BinOp::Gt
            | BinOp::Ge
            | BinOp::Eq
            | BinOp::Ne
            | BinOp::And
            | BinOp::Or
    )
}

/// `a op b` where exactly one operand is constant (`a` when `a_const`), with the identities
/// the `ad` graph applies there: `x + 0 = x`, `x − 0 = x`, `0 − x = −x`, `x · 1 = x`,
/// `x · 0 = 0`, `x / 1 = x`, and a constant exponent by [`pow_constant`]. The value, and
/// whether it is a constant (only `x · 0` is).
fn binary_one_constant(op: BinOp, a: f64, b: f64, a_const: bool) -> (f64, bool) {
    let (c, x) = if a_const { (a, b) } else { (b, a) };
    match op {
        BinOp::Add if c == 0.0 => (x, false),
        BinOp::Sub if !a_const && c == 0.0 => (x, false),
        BinOp::Sub if a_const && c == 0.0 => (-x, false),
        BinOp::Mul if c == 1.0 => (x, false),
        BinOp::Mul if c == 0.0 => (0.0, true),
        BinOp::Div if !a_const && c == 1.0 => (x, false),
        BinOp::Pow if !a_const => (pow_constant(a, b), false),
        _ => (binary(op, a, b), false),
    }
}

/// Evaluates expressions of one arena in `f64` with the values its leaves are given, as
/// the `ad` tape evaluates them: the same operations, and the same identities where an
/// operand is constant (a sub-expression without leaves, as the `ad` graph folds it).
/// Shared sub-expressions are evaluated once.
pub struct Folder<'a> {
    arena: &'a ExprArena,
    tables: &'a [Table],
    /// Value of each node evaluated so far and whether it is a constant.
    memo: HashMap<ExprId, (f64, bool)>,
}

impl<'a> Folder<'a> {
    pub fn new(arena: &'a ExprArena, tables: &'a [Table]) -> Self {
        Folder {
            arena,
            tables,
            memo: HashMap::new(),
        }
    }

    /// The value of `root`, `None` when a leaf has no value (`leaf` returns `None`), an
    /// expression id is outside the arena or a table reference is invalid.
    pub fn value(
        &mut self,
        root: ExprId,
        leaf: &mut dyn FnMut(VarRef) -> Option<f64>,
    ) -> Option<f64> {
        // Post-order walk: a node is evaluated once all its operands are.
        let mut stack = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if self.memo.contains_key(&id) {
                continue;
            }
            let node = self.arena.nodes().get(id.0 as usize)?;
            if !expanded {
                stack.push((id, true));
                stack.extend(operands(node).into_iter().map(|c| (c, false)));
                continue;
            }
            let v = self.node_value(node, leaf)?;
            self.memo.insert(id, v);
        }
        self.memo.get(&root).map(|v| v.0)
    }

    fn node_value(
        &self,
        node: &ExprNode,
        leaf: &mut dyn FnMut(VarRef) -> Option<f64>,
    ) -> Option<(f64, bool)> {
        let m = |c: &ExprId| self.memo[c];
        Some(match node {
            ExprNode::Const(v) => (*v, true),
            ExprNode::Var(v) => (leaf(*v)?, false),
            ExprNode::Unary(op, a) => (unary(*op, m(a).0), m(a).1),
            ExprNode::Binary(op, a, b) => match (m(a), m(b)) {
                ((va, true), (vb, false)) => binary_one_constant(*op, va, vb, true),
                ((va, false), (vb, true)) => binary_one_constant(*op, va, vb, false),
                ((va, ca), (vb, _)) => (binary(*op, va, vb), ca),
            },
            ExprNode::Powi(a, n) => (m(a).0.powi(*n), m(a).1 || *n == 0),
            ExprNode::Select(c, a, b) => {
                let (vc, cc) = m(c);
                let (a, b) = (m(a), m(b));
                let same_constant = a.1 && b.1 && a.0.to_bits() == b.0.to_bits();
                match (selects_first(vc), cc || same_constant) {
                    (true, true) => a,
                    (false, true) => b,
                    (true, false) => (a.0, false),
                    (false, false) => (b.0, false),
                }
            }
            ExprNode::Table1(t, x) => match self.tables.get(*t)? {
                Table::One(tab) => (tab.eval(m(x).0), m(x).1),
                Table::Two(_) => return None,
            },
            ExprNode::Table2(t, x, y) => match self.tables.get(*t)? {
                Table::Two(tab) => (tab.eval(m(x).0, m(y).0), m(x).1 && m(y).1),
                Table::One(_) => return None,
            },
        })
    }
}

/// The operands of `node`, in order.
pub fn operands(node: &ExprNode) -> Vec<ExprId> {
    use ExprNode as N;
    match node {
        N::Const(_) | N::Var(_) => vec![],
        N::Unary(_, a) | N::Powi(a, _) | N::Table1(_, a) => vec![*a],
        N::Binary(_, a, b) | N::Table2(_, a, b) => vec![*a, *b],
        N::Select(c, a, b) => vec![*c, *a, *b],
    }
}

/// The leaves of `roots` in order of first appearance (depth first, operands left to
/// right), each once; `Err(id)` for the first expression id outside the arena.
pub fn leaves(arena: &ExprArena, roots: &[ExprId]) -> Result<Vec<VarRef>, u32> {
    let mut order = vec![];
    let mut known = std::collections::HashSet::new();
    let mut seen = vec![false; arena.len()];
    for &o in roots {
        let mut stack = vec![o];
        while let Some(id) = stack.pop() {
            let k = id.0 as usize;
            if k >= arena.len() {
                return Err(id.0);
            }
            if seen[k] {
                continue;
            }
            seen[k] = true;
            match arena.get(id) {
                ExprNode::Var(v) => {
                    if known.insert(*v) {
                        order.push(*v);
                    }
                }
                node => stack.extend(operands(node).into_iter().rev()),
            }
        }
    }
    Ok(order)
}
