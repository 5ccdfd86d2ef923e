//! Energy bookkeeping of an assembled PTMS graph: a check that the assembled equations
//! conserve power.
//!
//! What is conserved: every vertex has a stored energy `E_i(x_i)` whose derivative is its
//! capacitance, `C_i = dE_i/dx_i` (so `C_i x_i'` is a power in W: `m c_p θ'` for a
//! temperature, `3600 Q V_oc(SOC) SOC'` for a battery's state of charge, `C_el V V'` for a
//! capacitor voltage). Because every column of the incidence matrix `M` sums to zero,
//! summing `C x' = −M̄ P + D Pᵉ` over the internal vertices gives
//!
//! ```text
//! Σ_dynamic C_i x_i' + Σ_algebraic r_i = Σ sources − Σ sinks + Σ_{edges from external} P − Σ_{edges to external} P
//! ```
//!
//! where `r_i` is the residual of algebraic vertex `i` (zero on a solved point, so for the
//! quasi-static electrical side the balance *is* the residual). The left side is evaluated
//! from the assembled rate and residual expressions, the right side from the graph's edge,
//! source and sink expressions directly, both in `f64` by the IR's op table
//! ([`crate::ir::ops::Folder`], the values the `ad` tape gives); the difference is the
//! imbalance, which is round-off when the assembly is right.

use super::assemble::Assembled;
use super::graph::PtmsGraph;
use crate::ir::ops::{leaves, Folder};
use crate::ir::{BinOp, ExprArena, ExprId, Table, VarRef};
use std::collections::HashMap;
use thiserror::Error;

/// Why the terms of a balance cannot be evaluated (IR that no checked model contains).
#[derive(Clone, Debug, PartialEq, Error)]
pub enum EnergyError {
    #[error("expression {0} is not in the arena (it has {1} nodes)")]
    NoSuchExpr(u32, usize),
    #[error("the balance terms refer to a table that does not exist or has the wrong number of arguments")]
    BadTable,
}

/// The terms of the power balance at one point, all in W.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyBalance {
    /// `Σ_dynamic C_i x_i'`, the rate of stored energy, from the assembled rates.
    pub stored: f64,
    /// `Σ_algebraic r_i`, from the assembled residuals (0 on a solved point).
    pub algebraic: f64,
    pub sources: f64,
    pub sinks: f64,
    /// Power on edges whose tail is an external vertex (entering the system).
    pub external_in: f64,
    /// Power on edges whose head is an external vertex (leaving the system).
    pub external_out: f64,
    /// `stored + algebraic − (sources − sinks + external_in − external_out)`.
    pub imbalance: f64,
    /// Sum of the magnitudes of every edge flow, source, sink and stored term: the size of
    /// the numbers the balance cancels, for a relative measure.
    pub scale: f64,
}

impl EnergyBalance {
    /// `|imbalance| / scale` (0 when everything is 0).
    pub fn relative(&self) -> f64 {
        if self.scale == 0.0 {
            self.imbalance.abs()
        } else {
            self.imbalance.abs() / self.scale
        }
    }
}

/// The balance terms of one graph, collected once, to evaluate at many points.
#[derive(Clone, Debug)]
pub struct EnergyBook {
    /// The arena holding the terms, and the model's tables.
    arena: ExprArena,
    tables: Vec<Table>,
    /// The terms: stored powers, residuals, edge flows, sources, sinks.
    outs: Vec<ExprId>,
    /// The leaves the terms depend on, in order of first appearance, and their positions.
    inputs: Vec<VarRef>,
    position: HashMap<VarRef, usize>,
    n_dyn: usize,
    n_alg: usize,
    n_edges: usize,
    n_sources: usize,
    n_sinks: usize,
    /// `+1` for an edge from an external vertex, `−1` for one into an external vertex.
    edge_sign: Vec<f64>,
}

impl EnergyBook {
    /// Collects the terms of the balance. `arena` gains one product node per dynamic vertex
    /// (`C_i · x_i'`).
    pub fn new(
        graph: &PtmsGraph,
        assembled: &Assembled,
        arena: &mut ExprArena,
        tables: &[Table],
    ) -> Result<EnergyBook, EnergyError> {
        let mut outs: Vec<ExprId> = Vec::new();
        for &(v, rate) in &assembled.rates {
            let c = graph.vertex(v).capacitance;
            outs.push(arena.binary(BinOp::Mul, c, rate));
        }
        outs.extend(assembled.residuals.iter().map(|(_, r)| *r));
        outs.extend(graph.edges.iter().map(|e| e.flow));
        outs.extend(graph.sources.iter().map(|s| s.power));
        outs.extend(graph.sinks.iter().map(|s| s.power));
        let edge_sign = graph
            .edges
            .iter()
            .map(|e| {
                if graph.vertex(e.tail).is_external() {
                    1.0
                } else if graph.vertex(e.head).is_external() {
                    -1.0
                } else {
                    0.0
                }
            })
            .collect();
        let inputs = leaves(arena, &outs).map_err(|id| EnergyError::NoSuchExpr(id, arena.len()))?;
        let book = EnergyBook {
            arena: arena.clone(),
            tables: tables.to_vec(),
            position: inputs.iter().enumerate().map(|(i, v)| (*v, i)).collect(),
            inputs,
            outs,
            n_dyn: assembled.rates.len(),
            n_alg: assembled.residuals.len(),
            n_edges: graph.edges.len(),
            n_sources: graph.sources.len(),
            n_sinks: graph.sinks.len(),
            edge_sign,
        };
        // Every table reference must be valid: evaluate once, every leaf at 0.
        match book.values(&vec![0.0; book.inputs.len()]) {
            Some(_) => Ok(book),
            None => Err(EnergyError::BadTable),
        }
    }

    /// The terms with leaf values in the order of [`inputs`](Self::inputs).
    fn values(&self, x: &[f64]) -> Option<Vec<f64>> {
        let mut f = Folder::new(&self.arena, &self.tables);
        let mut leaf = |v: VarRef| self.position.get(&v).map(|&i| x[i]);
        self.outs.iter().map(|&o| f.value(o, &mut leaf)).collect()
    }

    /// The terms, NaN where they cannot be evaluated (see [`EnergyBook::new`]).
    fn terms(&self, x: &[f64]) -> Vec<f64> {
        self.values(x)
            .unwrap_or_else(|| vec![f64::NAN; self.outs.len()])
    }

    /// The leaves the balance depends on, in the order [`evaluate_slice`](Self::evaluate_slice) takes.
    pub fn inputs(&self) -> &[VarRef] {
        &self.inputs
    }

    /// The balance with each leaf's value given by `value`.
    pub fn evaluate(&self, value: &dyn Fn(VarRef) -> f64) -> EnergyBalance {
        let x: Vec<f64> = self.inputs.iter().map(|v| value(*v)).collect();
        self.balance(&self.terms(&x))
    }

    /// The balance with leaf values in the order of [`inputs`](Self::inputs).
    /// Panics if `x` has the wrong length.
    pub fn evaluate_slice(&self, x: &[f64]) -> EnergyBalance {
        assert_eq!(
            x.len(),
            self.inputs.len(),
            "one value per input of the balance"
        );
        self.balance(&self.terms(x))
    }

    fn balance(&self, y: &[f64]) -> EnergyBalance {
        let (stored, rest) = y.split_at(self.n_dyn);
        let (alg, rest) = rest.split_at(self.n_alg);
        let (flows, rest) = rest.split_at(self.n_edges);
        let (sources, sinks) = rest.split_at(self.n_sources);
        debug_assert_eq!(sinks.len(), self.n_sinks);
        let sum = |v: &[f64]| v.iter().sum::<f64>();
        let abs = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
        let mut ext_in = 0.0;
        let mut ext_out = 0.0;
        for (p, s) in flows.iter().zip(&self.edge_sign) {
            if *s > 0.0 {
                ext_in += p;
            } else if *s < 0.0 {
                ext_out += p;
            }
        }
        let (st, al, so, si) = (sum(stored), sum(alg), sum(sources), sum(sinks));
        EnergyBalance {
            stored: st,
            algebraic: al,
            sources: so,
            sinks: si,
            external_in: ext_in,
            external_out: ext_out,
            imbalance: st + al - (so - si + ext_in - ext_out),
            scale: abs(stored) + abs(alg) + abs(flows) + abs(sources) + abs(sinks),
        }
    }
}
