//! Compiling IR expressions by their leaves (`Graph::try_import`, then a [`Compiled`]
//! tape with its Jacobian plan), with the IR leaves ([`VarRef`]s) mapped to tape inputs in
//! an order the caller gives or in order of first appearance: the PTMS right-hand sides
//! and residuals with their Jacobians, outside a phase's transcription.

use super::{Compiled, Graph, ImportError, NodeId, TapeError};
use crate::ir::{ExprArena, ExprId, Table, VarRef};
use std::collections::hash_map::Entry;
use std::collections::HashMap;
use thiserror::Error;

/// Why expressions could not be compiled.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CompileError {
    #[error("invalid table reference: {0}")]
    Import(#[from] ImportError),
    #[error("tape compilation failed: {0}")]
    Tape(#[from] TapeError),
    #[error("expression {0} is not in the arena (it has {1} nodes)")]
    NoSuchExpr(u32, usize),
    #[error("the expressions use leaf {0:?}, which is not among the given inputs")]
    MissingInput(VarRef),
}

/// A compiled list of expressions and the leaf behind each tape input.
#[derive(Clone, Debug)]
pub struct LeafCompiled {
    pub compiled: Compiled,
    /// `inputs[i]` is the leaf fed by tape input `i`.
    pub inputs: Vec<VarRef>,
}

impl LeafCompiled {
    /// Values of the outputs with every leaf's value from `value`.
    pub fn value_with(&self, value: &dyn Fn(VarRef) -> f64) -> Vec<f64> {
        let x: Vec<f64> = self.inputs.iter().map(|v| value(*v)).collect();
        self.compiled.value(&x)
    }
}

/// Compiles `outputs`; when `inputs` is `Some`, the tape inputs are exactly those leaves in
/// that order (a leaf outside the list is an error), otherwise every leaf met becomes an
/// input in order of first appearance.
pub fn compile_exprs(
    arena: &ExprArena,
    tables: &[Table],
    outputs: &[ExprId],
    inputs: Option<&[VarRef]>,
) -> Result<LeafCompiled, CompileError> {
    // The leaves of every output in order of first appearance, after the given ones.
    let met = crate::ir::ops::leaves(arena, outputs)
        .map_err(|id| CompileError::NoSuchExpr(id, arena.len()))?;
    let mut order: Vec<VarRef> = inputs.map(|s| s.to_vec()).unwrap_or_default();
    let mut index: HashMap<VarRef, usize> =
        order.iter().enumerate().map(|(i, v)| (*v, i)).collect();
    for v in met {
        if let Entry::Vacant(slot) = index.entry(v) {
            if inputs.is_some() {
                return Err(CompileError::MissingInput(v));
            }
            order.push(v);
            slot.insert(order.len() - 1);
        }
    }
    let mut graph = Graph::new();
    // Inputs created in their order (not the map's, which differs between
    // runs), so that the graph and its tape are the same in every process.
    let nodes: HashMap<VarRef, NodeId> = order
        .iter()
        .enumerate()
        .map(|(i, v)| (*v, graph.input(i)))
        .collect();
    let mut memo: HashMap<ExprId, NodeId> = HashMap::new();
    let mut roots = Vec::with_capacity(outputs.len());
    for &o in outputs {
        roots.push(graph.try_import(arena, o, tables, &mut |v| nodes[&v], &mut memo)?);
    }
    let compiled = Compiled::new(&graph, order.len(), &roots)?;
    Ok(LeafCompiled {
        compiled,
        inputs: order,
    })
}
