//! Hash-consed expression DAG (the SX graph of CasADi: every node is a scalar
//! operation, identical nodes exist once).
//!
//! Nodes are appended in creation order and an operand is always created
//! before its users, so node ids are a topological order. The builder:
//! - shares identical nodes (a hash map on the node; constants by their bit
//!   pattern, so `0.0` and `-0.0` are different constants; the operands of
//!   the commutative `+ * == != and or` are put in id order);
//! - folds operations whose operands are all constants, with the same scalar
//!   functions the tape evaluates (`ops.rs`);
//! - applies identities that are exact for every finite operand: `x + 0`,
//!   `0 + x`, `x - 0`, `x * 1`, `x / 1`, `-(-x)`, `x^1`, `x^0 = 1`, and
//!   `x * 0 = 0`. The last one differs from IEEE arithmetic only when `x` is
//!   infinite or NaN (IEEE gives NaN), which the models never produce
//!   intentionally; its derivative (0) is exact for finite `x`;
//! - turns `pow(x, c)` with a constant `c` into `powi` when `c` is an integer
//!   of magnitude at most 64 and into `powf` otherwise (both differentiate
//!   correctly at `x <= 0` where `exp(c ln x)` would not);
//! - resolves `select` with a constant condition or equal branches.

use super::ops;
use super::ops::AdScalar;
use crate::interp::{Table1D, Table2D};
use crate::ir::{BinOp, ExprArena, ExprId, ExprNode, Table, UnOp, VarRef};
use std::collections::HashMap;
use std::fmt;
use std::sync::Arc;

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One scalar operation. Constants are stored by their bit pattern so the
/// node can be hashed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// Input `i` of the function being built.
    Input(u32),
    Const(u64),
    Unary(UnOp, NodeId),
    Binary(BinOp, NodeId, NodeId),
    Powi(NodeId, i32),
    /// `a^p` for a constant, non-integer `p` (bits of `p`).
    Powf(NodeId, u64),
    Select(NodeId, NodeId, NodeId),
    /// Table `Graph::tables1()[t]` at `x`.
    Table1(u32, NodeId),
    /// Table `Graph::tables2()[t]` at `(x, y)`.
    Table2(u32, NodeId, NodeId),
}

impl Node {
    /// The node's operands, in order.
    pub fn operands(&self) -> impl Iterator<Item = NodeId> {
        let (a, b, c) = match *self {
            Node::Input(_) | Node::Const(_) => (None, None, None),
            Node::Unary(_, a) | Node::Powi(a, _) | Node::Powf(a, _) | Node::Table1(_, a) => {
                (Some(a), None, None)
            }
            Node::Binary(_, a, b) | Node::Table2(_, a, b) => (Some(a), Some(b), None),
            Node::Select(c, a, b) => (Some(c), Some(a), Some(b)),
        };
        a.into_iter().chain(b).chain(c)
    }
}

/// Why an IR expression could not be imported.
#[derive(Clone, Debug, PartialEq)]
pub enum ImportError {
    /// `ExprNode::Table1/Table2(t, ..)` with `t` out of range of the model's tables.
    NoSuchTable(usize),
    /// A 1-D table used with two arguments or a 2-D table with one.
    TableArity { table: usize, expected: usize },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::NoSuchTable(t) => {
                write!(f, "expression refers to table {t}, which does not exist")
            }
            ImportError::TableArity { table, expected } => {
                write!(f, "table {table} takes {expected} argument(s)")
            }
        }
    }
}

impl std::error::Error for ImportError {}

/// A hash-consed DAG of scalar operations.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    map: HashMap<Node, NodeId>,
    tables1: Vec<Arc<Table1D>>,
    tables2: Vec<Arc<Table2D>>,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn tables1(&self) -> &[Arc<Table1D>] {
        &self.tables1
    }

    pub fn tables2(&self) -> &[Arc<Table2D>] {
        &self.tables2
    }

    /// The value of a constant node, `None` for any other node.
    pub fn const_value(&self, id: NodeId) -> Option<f64> {
        match self.nodes[id.index()] {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.map.get(&node) {
            return id;
        }
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(node);
        self.map.insert(node, id);
        id
    }

    pub fn input(&mut self, i: usize) -> NodeId {
        self.intern(Node::Input(i as u32))
    }

    pub fn constant(&mut self, v: f64) -> NodeId {
        self.intern(Node::Const(v.to_bits()))
    }

    fn is_const(&self, id: NodeId, v: f64) -> bool {
        self.const_value(id) == Some(v)
    }

    pub fn unary(&mut self, op: UnOp, a: NodeId) -> NodeId {
        if let Some(va) = self.const_value(a) {
            return self.constant(ops::unary(op, va));
        }
        if op == UnOp::Neg {
            if let Node::Unary(UnOp::Neg, inner) = self.nodes[a.index()] {
                return inner;
            }
        }
        self.intern(Node::Unary(op, a))
    }

    pub fn binary(&mut self, op: BinOp, a: NodeId, b: NodeId) -> NodeId {
        let (ca, cb) = (self.const_value(a), self.const_value(b));
        if let (Some(va), Some(vb)) = (ca, cb) {
            return self.constant(ops::binary(op, va, vb));
        }
        match op {
            BinOp::Add => {
                if self.is_const(a, 0.0) {
                    return b;
                }
                if self.is_const(b, 0.0) {
                    return a;
                }
            }
            BinOp::Sub => {
                if self.is_const(b, 0.0) {
                    return a;
                }
                if self.is_const(a, 0.0) {
                    return self.unary(UnOp::Neg, b);
                }
            }
            BinOp::Mul => {
                if self.is_const(a, 1.0) {
                    return b;
                }
                if self.is_const(b, 1.0) {
                    return a;
                }
                if self.is_const(a, 0.0) || self.is_const(b, 0.0) {
                    return self.constant(0.0);
                }
            }
            BinOp::Div if self.is_const(b, 1.0) => return a,
            BinOp::Pow => {
                if let Some(p) = cb {
                    if p == p.round() && p.abs() <= 64.0 {
                        return self.powi(a, p as i32);
                    }
                    return self.intern(Node::Powf(a, p.to_bits()));
                }
            }
            _ => {}
        }
        let (a, b) = if ops::commutative(op) && b < a {
            (b, a)
        } else {
            (a, b)
        };
        self.intern(Node::Binary(op, a, b))
    }

    pub fn powi(&mut self, a: NodeId, n: i32) -> NodeId {
        if let Some(va) = self.const_value(a) {
            return self.constant(ops::powi(va, n));
        }
        match n {
            0 => self.constant(1.0),
            1 => a,
            _ => self.intern(Node::Powi(a, n)),
        }
    }

    pub fn select(&mut self, c: NodeId, a: NodeId, b: NodeId) -> NodeId {
        if let Some(vc) = self.const_value(c) {
            return if vc != 0.0 { a } else { b };
        }
        if a == b {
            return a;
        }
        self.intern(Node::Select(c, a, b))
    }

    fn table1_index(&mut self, t: Arc<Table1D>) -> u32 {
        if let Some(i) = self.tables1.iter().position(|u| Arc::ptr_eq(u, &t)) {
            return i as u32;
        }
        self.tables1.push(t);
        (self.tables1.len() - 1) as u32
    }

    fn table2_index(&mut self, t: Arc<Table2D>) -> u32 {
        if let Some(i) = self.tables2.iter().position(|u| Arc::ptr_eq(u, &t)) {
            return i as u32;
        }
        self.tables2.push(t);
        (self.tables2.len() - 1) as u32
    }

    /// 1-D table at `x` (tables are shared by pointer identity).
    pub fn table1(&mut self, t: Arc<Table1D>, x: NodeId) -> NodeId {
        if let Some(vx) = self.const_value(x) {
            return self.constant(t.eval(vx));
        }
        let i = self.table1_index(t);
        self.intern(Node::Table1(i, x))
    }

    /// 2-D table at `(x, y)`.
    pub fn table2(&mut self, t: Arc<Table2D>, x: NodeId, y: NodeId) -> NodeId {
        if let (Some(vx), Some(vy)) = (self.const_value(x), self.const_value(y)) {
            return self.constant(t.eval(vx, vy));
        }
        let i = self.table2_index(t);
        self.intern(Node::Table2(i, x, y))
    }

    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Add, a, b)
    }
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Sub, a, b)
    }
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Mul, a, b)
    }
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Div, a, b)
    }
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.unary(UnOp::Neg, a)
    }

    /// Translates the IR expression `root` into this graph. `leaf` maps each
    /// [`VarRef`] to a node (usually an [`input`](Self::input)); `memo` keeps
    /// the translation of every IR node already seen, so shared IR
    /// sub-expressions (and repeated calls for several roots) are translated
    /// once. Iterative (no recursion), so deep expressions cannot overflow the
    /// stack.
    ///
    /// # Panics
    /// If a table index is out of range or a table is used with the wrong
    /// number of arguments, which checked IR never contains; use
    /// [`try_import`](Self::try_import) for IR of unknown origin.
    pub fn import(
        &mut self,
        arena: &ExprArena,
        root: ExprId,
        tables: &[Table],
        leaf: &mut dyn FnMut(VarRef) -> NodeId,
        memo: &mut HashMap<ExprId, NodeId>,
    ) -> NodeId {
        match self.try_import(arena, root, tables, leaf, memo) {
            Ok(id) => id,
            Err(e) => panic!("invalid IR passed to Graph::import: {e}"),
        }
    }

    /// [`import`](Self::import) returning an error for invalid table references.
    pub fn try_import(
        &mut self,
        arena: &ExprArena,
        root: ExprId,
        tables: &[Table],
        leaf: &mut dyn FnMut(VarRef) -> NodeId,
        memo: &mut HashMap<ExprId, NodeId>,
    ) -> Result<NodeId, ImportError> {
        // Post-order walk: a node is translated once all its children are.
        let mut stack: Vec<(ExprId, bool)> = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if memo.contains_key(&id) {
                continue;
            }
            let node = arena.get(id);
            if !expanded {
                stack.push((id, true));
                for c in crate::ir::ops::operands(node) {
                    if !memo.contains_key(&c) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let m = |c: &ExprId| memo[c];
            let out = match node {
                ExprNode::Const(v) => self.constant(*v),
                ExprNode::Var(v) => leaf(*v),
                ExprNode::Unary(op, a) => self.unary(*op, m(a)),
                ExprNode::Binary(op, a, b) => self.binary(*op, m(a), m(b)),
                ExprNode::Powi(a, n) => self.powi(m(a), *n),
                ExprNode::Select(c, a, b) => self.select(m(c), m(a), m(b)),
                ExprNode::Table1(t, x) => match tables.get(*t) {
                    Some(Table::One(tab)) => self.table1(tab.clone(), m(x)),
                    Some(Table::Two(_)) => {
                        return Err(ImportError::TableArity {
                            table: *t,
                            expected: 2,
                        })
                    }
                    None => return Err(ImportError::NoSuchTable(*t)),
                },
                ExprNode::Table2(t, x, y) => match tables.get(*t) {
                    Some(Table::Two(tab)) => self.table2(tab.clone(), m(x), m(y)),
                    Some(Table::One(_)) => {
                        return Err(ImportError::TableArity {
                            table: *t,
                            expected: 1,
                        })
                    }
                    None => return Err(ImportError::NoSuchTable(*t)),
                },
            };
            memo.insert(id, out);
        }
        Ok(memo[&root])
    }

    /// Direct evaluation of `node` by recursion over the graph (with a memo),
    /// independent of the tape; used to cross-check the tape compiler.
    pub fn eval_direct<D: AdScalar>(&self, x: &[D], node: NodeId) -> D {
        let mut memo: HashMap<NodeId, D> = HashMap::new();
        self.eval_rec(x, node, &mut memo)
    }

    fn eval_rec<D: AdScalar>(&self, x: &[D], id: NodeId, memo: &mut HashMap<NodeId, D>) -> D {
        if let Some(v) = memo.get(&id) {
            return *v;
        }
        let r = |n: NodeId, memo: &mut HashMap<NodeId, D>| self.eval_rec(x, n, memo);
        let v = match self.nodes[id.index()] {
            Node::Input(i) => x[i as usize],
            Node::Const(bits) => D::from(f64::from_bits(bits)),
            Node::Unary(op, a) => ops::unary(op, r(a, memo)),
            // A single constant operand: the tape's constant-operand arithmetic.
            Node::Binary(op, a, b) => match (self.const_value(a), self.const_value(b)) {
                (Some(ca), None) => ops::bin_cs(op, ca, r(b, memo)),
                (None, Some(cb)) => ops::bin_sc(op, r(a, memo), cb),
                _ => {
                    let va = r(a, memo);
                    ops::binary(op, va, r(b, memo))
                }
            },
            Node::Powi(a, n) => ops::powi(r(a, memo), n),
            Node::Powf(a, p) => ops::powf(r(a, memo), f64::from_bits(p)),
            Node::Select(c, a, b) => {
                let (vc, va) = (r(c, memo), r(a, memo));
                ops::select(vc, va, r(b, memo))
            }
            Node::Table1(t, a) => self.tables1[t as usize].eval(r(a, memo)),
            Node::Table2(t, a, b) => {
                let va = r(a, memo);
                self.tables2[t as usize].eval(va, r(b, memo))
            }
        };
        memo.insert(id, v);
        v
    }
}
