//! The problem as a transcription writes it: variables, rows, blocks and
//! the linear terms and couplings that tie them together.

use super::block::Block;

/// The objective's pseudo-row index in [`LinearTerm`] and [`Coupling`].
pub const OBJECTIVE: usize = usize::MAX;

/// An input of a block at one point: `constant + Σ coeff · x̂[var]`.
#[derive(Clone, Debug, Default)]
pub struct InputMap {
    pub constant: f64,
    pub terms: Vec<(usize, f64)>,
}

impl InputMap {
    pub fn constant(v: f64) -> Self {
        InputMap {
            constant: v,
            terms: vec![],
        }
    }
    pub fn var(var: usize, coeff: f64) -> Self {
        InputMap {
            constant: 0.0,
            terms: vec![(var, coeff)],
        }
    }
    /// `offset + coeff · x[var]`.
    pub fn affine(var: usize, coeff: f64, offset: f64) -> Self {
        InputMap {
            constant: offset,
            terms: vec![(var, coeff)],
        }
    }
}

/// A constraint row: `lower <= row <= upper`.
#[derive(Clone, Debug)]
pub struct Row {
    pub label: String,
    pub lower: f64,
    pub upper: f64,
}

/// `row += coeff · x̂[var]`.
#[derive(Clone, Copy, Debug)]
pub struct LinearTerm {
    pub row: usize,
    pub var: usize,
    pub coeff: f64,
}

/// `row += coeff · output `output` of `block` at `point``.
#[derive(Clone, Copy, Debug)]
pub struct Coupling {
    pub row: usize,
    pub block: usize,
    pub point: usize,
    pub output: usize,
    pub coeff: f64,
}

/// The problem as assembled by a transcription, before the scatter plans.
#[derive(Default)]
pub struct Assembly {
    pub var_names: Vec<String>,
    pub var_lower: Vec<f64>,
    pub var_upper: Vec<f64>,
    pub var_init: Vec<f64>,
    pub rows: Vec<Row>,
    pub blocks: Vec<Block>,
    pub linear: Vec<LinearTerm>,
    pub couplings: Vec<Coupling>,
    /// A constant added to the objective.
    pub objective_constant: f64,
}

impl Assembly {
    /// Adds a variable and returns its index.
    pub fn add_var(&mut self, name: String, lower: f64, upper: f64, init: f64) -> usize {
        self.var_names.push(name);
        self.var_lower.push(lower);
        self.var_upper.push(upper);
        self.var_init
            .push(init.clamp(lower.min(upper), upper.max(lower)));
        self.var_names.len() - 1
    }
    /// Adds a constraint row and returns its index.
    pub fn add_row(&mut self, label: String, lower: f64, upper: f64) -> usize {
        self.rows.push(Row {
            label,
            lower,
            upper,
        });
        self.rows.len() - 1
    }
    pub fn linear(&mut self, row: usize, var: usize, coeff: f64) {
        if coeff != 0.0 {
            self.linear.push(LinearTerm { row, var, coeff });
        }
    }
    pub fn couple(&mut self, row: usize, block: usize, point: usize, output: usize, coeff: f64) {
        if coeff != 0.0 {
            self.couplings.push(Coupling {
                row,
                block,
                point,
                output,
                coeff,
            });
        }
    }
}
