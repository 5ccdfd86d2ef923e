//! A static block's evaluator ([`crate::aero::static_eval`]) as an external block of the
//! NLP: the shared, immutable evaluator with this NLP's caches of values, Jacobian and
//! second-derivative tensor for the last `x` (so any weighting of the Hessian costs only a
//! contraction), and the last evaluation error (a design that cannot be meshed gives NaN
//! and the message naming the model line).

use super::structured::External;
use crate::aero::static_eval::{StaticError, StaticEvaluator};
use std::sync::Arc;

/// One static block of the NLP: the shared evaluator and this NLP's caches.
pub struct StaticExternal {
    ev: Arc<StaticEvaluator>,
    cache_values: Option<(Vec<f64>, Vec<f64>)>,
    cache_jac: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// `x` and `T[o][i (i+1)/2 + j] = ∂²g_o/∂x_i∂x_j` (lower triangle).
    cache_tensor: Option<(Vec<f64>, Vec<Vec<f64>>)>,
    last_error: Option<String>,
}

impl StaticExternal {
    pub fn new(ev: Arc<StaticEvaluator>) -> Self {
        StaticExternal {
            ev,
            cache_values: None,
            cache_jac: None,
            cache_tensor: None,
            last_error: None,
        }
    }

    fn fail(&mut self, e: StaticError, outs: &mut [&mut [f64]]) {
        self.last_error = Some(e.0);
        for o in outs.iter_mut() {
            o.fill(f64::NAN);
        }
    }
}

impl External for StaticExternal {
    fn n_in(&self) -> usize {
        self.ev.n_in()
    }
    fn n_out(&self) -> usize {
        self.ev.n_out()
    }
    fn values(&mut self, x: &[f64], y: &mut [f64]) {
        if let Some((cx, cy)) = &self.cache_values {
            if cx == x {
                y.copy_from_slice(cy);
                return;
            }
        }
        match self.ev.eval_generic::<f64>(x) {
            Ok(v) => {
                self.last_error = None;
                y.copy_from_slice(&v);
                self.cache_values = Some((x.to_vec(), v));
            }
            Err(e) => self.fail(e, &mut [y]),
        }
    }
    fn jacobian(&mut self, x: &[f64], y: &mut [f64], jac: &mut [f64]) {
        if let Some((cx, cy, cj)) = &self.cache_jac {
            if cx == x {
                y.copy_from_slice(cy);
                jac.copy_from_slice(cj);
                return;
            }
        }
        match self.ev.eval_jacobian(x) {
            Ok((v, j)) => {
                self.last_error = None;
                y.copy_from_slice(&v);
                jac.copy_from_slice(&j);
                self.cache_values = Some((x.to_vec(), v.clone()));
                self.cache_jac = Some((x.to_vec(), v, j));
            }
            Err(e) => self.fail(e, &mut [y, jac]),
        }
    }
    fn hessian(&mut self, x: &[f64], w: &[f64], h: &mut [f64]) {
        let fresh = !matches!(&self.cache_tensor, Some((cx, _)) if cx == x);
        if fresh {
            let jac = match &self.cache_jac {
                Some((cx, _, cj)) if cx == x => Some(cj.as_slice()),
                _ => None,
            };
            match self.ev.tensor(x, jac) {
                Ok(t) => self.cache_tensor = Some((x.to_vec(), t)),
                Err(e) => return self.fail(e, &mut [h]),
            }
        }
        h.fill(0.0);
        if let Some((_, t)) = &self.cache_tensor {
            for (wo, to) in w.iter().zip(t) {
                if *wo != 0.0 {
                    h.iter_mut().zip(to).for_each(|(a, b)| *a += wo * b);
                }
            }
        }
    }
    fn last_error(&self) -> Option<String> {
        self.last_error.clone()
    }
}

impl std::ops::Deref for StaticExternal {
    type Target = StaticEvaluator;
    fn deref(&self) -> &StaticEvaluator {
        &self.ev
    }
}

/// The outputs of every static block (`block.name`, value) at the design vector `designs`
/// (physical values, `Model::designs` order), by compiling their expressions.
pub fn static_output_values(
    model: &crate::ir::Model,
    designs: &[f64],
) -> Result<Vec<(String, f64)>, String> {
    use crate::ad::{Graph, Tape};
    use crate::ir::VarRef;
    let mut graph = Graph::new();
    let inputs: Vec<_> = (0..model.designs.len()).map(|i| graph.input(i)).collect();
    let params: Vec<_> = model
        .params
        .iter()
        .map(|p| graph.constant(p.value))
        .collect();
    let nan = graph.constant(f64::NAN);
    let mut memo = std::collections::HashMap::new();
    let mut names = vec![];
    let mut outs = vec![];
    for s in &model.statics {
        for o in &s.output_exprs {
            let mut leaf = |v: VarRef| match v {
                VarRef::Design(i) => inputs.get(i).copied().unwrap_or(nan),
                VarRef::Param(i) => params.get(i).copied().unwrap_or(nan),
                _ => nan,
            };
            let n = graph
                .try_import(&model.exprs, o.expr, &model.tables, &mut leaf, &mut memo)
                .map_err(|e| e.to_string())?;
            names.push(format!("{}.{}", s.name, o.name));
            outs.push(n);
        }
    }
    let tape = Tape::try_compile(&graph, model.designs.len(), &outs).map_err(|e| e.to_string())?;
    let mut y = vec![0.0; outs.len()];
    tape.eval(designs, &mut y, &mut Vec::new());
    Ok(names.into_iter().zip(y).collect())
}
