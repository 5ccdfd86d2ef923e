//! Functions of a model compiled for evaluation: values, exact dense
//! Jacobians and Hessians at a point; and setting a parameter by name.

use super::AppError;
use crate::ad::{Compiled, Graph, NodeId};
use crate::ir::{Function, Model, VarRef};
use std::collections::HashMap;

/// A compiled function: values, dense Jacobian and Hessian at a point.
pub struct CompiledFunction {
    pub name: String,
    pub input_names: Vec<String>,
    pub output_names: Vec<String>,
    pub(super) compiled: Compiled,
}

impl CompiledFunction {
    fn check_len(&self, x: &[f64]) -> Result<(), AppError> {
        if x.len() != self.input_names.len() {
            return Err(AppError::InputCount {
                function: self.name.clone(),
                inputs: self.input_names.clone(),
                got: x.len(),
            });
        }
        Ok(())
    }
    pub fn value(&self, x: &[f64]) -> Result<Vec<f64>, AppError> {
        self.check_len(x)?;
        Ok(self.compiled.value(x))
    }
    /// `j[output][input]`.
    pub fn jacobian(&self, x: &[f64]) -> Result<Vec<Vec<f64>>, AppError> {
        self.check_len(x)?;
        Ok(self.compiled.jacobian_dense(x))
    }
    /// Hessian of `Σ weights[j] f_j`.
    pub fn hessian(&self, x: &[f64], weights: &[f64]) -> Result<Vec<Vec<f64>>, AppError> {
        self.check_len(x)?;
        if weights.len() != self.output_names.len() {
            return Err(AppError::WeightCount {
                function: self.name.clone(),
                outputs: self.output_names.len(),
                got: weights.len(),
            });
        }
        Ok(self.compiled.hessian_dense(x, weights))
    }
}

/// Sets parameter `name` of `model` to `value` (SI units).
pub fn set_param(model: &mut Model, name: &str, value: f64) -> Result<(), AppError> {
    match model.params.iter_mut().find(|p| p.name == name) {
        Some(p) => {
            p.value = value;
            Ok(())
        }
        None => {
            let known = model.params.iter().map(|p| p.name.clone()).collect();
            Err(AppError::UnknownParameter {
                name: name.to_string(),
                known,
            })
        }
    }
}

/// Compiles `f` (its outputs, then `extra` expressions in its inputs).
pub(super) fn compile_function(
    model: &Model,
    f: &Function,
    extra: &[crate::ir::ExprId],
) -> Result<(CompiledFunction, Vec<usize>), AppError> {
    let mut graph = Graph::new();
    let mut leaves: HashMap<VarRef, NodeId> = HashMap::new();
    for (i, (_, v)) in f.inputs.iter().enumerate() {
        leaves.insert(*v, graph.input(i));
    }
    for (i, p) in model.params.iter().enumerate() {
        leaves
            .entry(VarRef::Param(i))
            .or_insert_with(|| graph.constant(p.value));
    }
    let nan = graph.constant(f64::NAN);
    let mut missing: Option<VarRef> = None;
    let mut memo = HashMap::new();
    let mut outs = vec![];
    let mut extra_idx = vec![];
    for e in f.outputs.iter().map(|o| o.1).chain(extra.iter().copied()) {
        let mut leaf = |v: VarRef| match leaves.get(&v) {
            Some(&n) => n,
            None => {
                missing.get_or_insert(v);
                nan
            }
        };
        let n = graph.try_import(&model.exprs, e, &model.tables, &mut leaf, &mut memo)?;
        outs.push(n);
    }
    for k in 0..extra.len() {
        extra_idx.push(f.outputs.len() + k);
    }
    if let Some(v) = missing {
        return Err(AppError::NotAnInput {
            function: f.name.clone(),
            variable: v,
        });
    }
    let compiled = Compiled::new(&graph, f.inputs.len(), &outs)?;
    Ok((
        CompiledFunction {
            name: f.name.clone(),
            input_names: f.inputs.iter().map(|i| i.0.clone()).collect(),
            output_names: f.outputs.iter().map(|o| o.0.clone()).collect(),
            compiled,
        },
        extra_idx,
    ))
}

/// Compiles the function `name` of `model` for evaluation with derivatives.
pub fn compile(model: &Model, name: &str) -> Result<CompiledFunction, AppError> {
    let f = model
        .functions
        .iter()
        .find(|f| f.name == name)
        .ok_or_else(|| AppError::UnknownFunction {
            name: name.to_string(),
            known: model.functions.iter().map(|f| f.name.clone()).collect(),
        })?;
    compile_function(model, f, &[]).map(|(c, _)| c)
}
