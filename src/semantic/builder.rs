//! Building IR expressions with constant folding: an operation whose operands
//! are all constants becomes one `Const` node, its value from the IR's op table
//! ([`crate::ir::ops`], the operations the `ad` tape evaluates). Constants and
//! leaves are cached so that repeated uses share one node.

use crate::ir::ops;
use crate::ir::{BinOp, ExprArena, ExprId, ExprNode, UnOp, VarRef};
use std::collections::HashMap;

#[derive(Default)]
pub struct Builder {
    pub arena: ExprArena,
    consts: HashMap<u64, ExprId>,
    vars: HashMap<VarRef, ExprId>,
}

impl Builder {
    pub fn konst(&mut self, v: f64) -> ExprId {
        if let Some(&id) = self.consts.get(&v.to_bits()) {
            return id;
        }
        let id = self.arena.constant(v);
        self.consts.insert(v.to_bits(), id);
        id
    }
    pub fn var(&mut self, v: VarRef) -> ExprId {
        if let Some(&id) = self.vars.get(&v) {
            return id;
        }
        let id = self.arena.var(v);
        self.vars.insert(v, id);
        id
    }
    /// The value of a constant node.
    pub fn as_const(&self, id: ExprId) -> Option<f64> {
        match self.arena.get(id) {
            ExprNode::Const(v) => Some(*v),
            _ => None,
        }
    }
    pub fn unary(&mut self, op: UnOp, a: ExprId) -> ExprId {
        match self.as_const(a) {
            Some(x) => self.konst(ops::unary(op, x)),
            None => self.arena.unary(op, a),
        }
    }
    pub fn binary(&mut self, op: BinOp, a: ExprId, b: ExprId) -> ExprId {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            return self.konst(ops::binary(op, x, y));
        }
        // Identities that keep the tree small and are exact in IEEE arithmetic
        // for finite operands: x*1, 1*x, x/1, x+0, 0+x, x-0.
        match (op, ca, cb) {
            (BinOp::Mul, Some(1.0), _) | (BinOp::Add, Some(0.0), _) => return b,
            (BinOp::Mul | BinOp::Div, _, Some(1.0)) | (BinOp::Add | BinOp::Sub, _, Some(0.0)) => {
                return a
            }
            _ => {}
        }
        self.arena.binary(op, a, b)
    }
    pub fn powi(&mut self, a: ExprId, n: i32) -> ExprId {
        if let Some(x) = self.as_const(a) {
            return self.konst(x.powi(n));
        }
        if n == 1 {
            return a;
        }
        self.arena.push(ExprNode::Powi(a, n))
    }
    pub fn select(&mut self, c: ExprId, a: ExprId, b: ExprId) -> ExprId {
        match self.as_const(c) {
            Some(v) if ops::selects_first(v) => a,
            Some(_) => b,
            None => self.arena.push(ExprNode::Select(c, a, b)),
        }
    }
    pub fn table1(&mut self, t: usize, x: ExprId) -> ExprId {
        self.arena.push(ExprNode::Table1(t, x))
    }
    pub fn table2(&mut self, t: usize, x: ExprId, y: ExprId) -> ExprId {
        self.arena.push(ExprNode::Table2(t, x, y))
    }
}
