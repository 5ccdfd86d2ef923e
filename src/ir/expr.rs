//! The expression arena of the IR: a plain tree/DAG of operations over
//! [`VarRef`] leaves, in SI units. `ad` compiles it (via `ocp` or the embedding
//! API) into a hash-consed graph and a tape; the meaning of each operation is
//! in [`super::ops`].

use super::VarRef;
use serde::Serialize;

/// Index of a node in [`ExprArena`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct ExprId(pub u32);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum UnOp {
    Neg,
    Sqrt,
    Exp,
    Log,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Abs,
    /// Logical not: 1 if the operand is 0, else 0.
    Not,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    /// Real power `a^b`.
    Pow,
    Atan2,
    Min,
    Max,
    /// Comparisons and logic give 1.0 or 0.0 (derivative zero).
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ExprNode {
    Const(f64),
    Var(VarRef),
    Unary(UnOp, ExprId),
    Binary(BinOp, ExprId, ExprId),
    /// Integer power `a^n` (kept apart from `Pow` for exact derivatives at a <= 0).
    Powi(ExprId, i32),
    /// `if cond then a else b`: chooses by the value of `cond` (non-zero = true).
    Select(ExprId, ExprId, ExprId),
    /// 1-D table `Model::tables[t]` at `x`.
    Table1(usize, ExprId),
    /// 2-D table `Model::tables[t]` at `(x, y)`.
    Table2(usize, ExprId, ExprId),
}

/// Append-only arena of expression nodes.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ExprArena {
    nodes: Vec<ExprNode>,
}

impl ExprArena {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn push(&mut self, node: ExprNode) -> ExprId {
        self.nodes.push(node);
        ExprId((self.nodes.len() - 1) as u32)
    }
    pub fn get(&self, id: ExprId) -> &ExprNode {
        &self.nodes[id.0 as usize]
    }
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    pub fn nodes(&self) -> &[ExprNode] {
        &self.nodes
    }
    pub fn constant(&mut self, v: f64) -> ExprId {
        self.push(ExprNode::Const(v))
    }
    pub fn var(&mut self, v: VarRef) -> ExprId {
        self.push(ExprNode::Var(v))
    }
    pub fn unary(&mut self, op: UnOp, a: ExprId) -> ExprId {
        self.push(ExprNode::Unary(op, a))
    }
    pub fn binary(&mut self, op: BinOp, a: ExprId, b: ExprId) -> ExprId {
        self.push(ExprNode::Binary(op, a, b))
    }
}
