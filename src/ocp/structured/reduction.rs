//! The fixed-variable reduction: variables whose bounds are equal are not
//! variables of the NLP the optimiser sees.

use super::assembly::{Assembly, LinearTerm, OBJECTIVE};

/// Variables whose bounds are equal are removed from the NLP the optimiser
/// sees (their value enters the maps as a constant): the QP then has no
/// degenerate `l = x = u` rows.
#[derive(Clone, Debug)]
pub struct Reduction {
    /// For each variable of the assembly: its index among the free variables.
    pub free_index: Vec<Option<usize>>,
    /// For each variable of the assembly: its fixed value (meaningful when not free).
    pub fixed_value: Vec<f64>,
    /// Names of all variables of the assembly.
    pub names: Vec<String>,
}

impl Reduction {
    /// The full variable vector (assembly indexing) from the free variables.
    pub fn expand(&self, x: &[f64]) -> Vec<f64> {
        self.free_index
            .iter()
            .zip(&self.fixed_value)
            .map(|(f, &v)| f.map_or(v, |i| x[i]))
            .collect()
    }
    /// The free variables from a full vector.
    pub fn reduce(&self, full: &[f64]) -> Vec<f64> {
        let n = self.free_index.iter().filter(|f| f.is_some()).count();
        let mut x = vec![0.0; n];
        for (j, f) in self.free_index.iter().enumerate() {
            if let Some(i) = f {
                x[*i] = full[j];
            }
        }
        x
    }
}

/// Removes fixed variables from `asm` (in place) and returns the mapping.
pub(super) fn eliminate_fixed(asm: &mut Assembly) -> (Reduction, Vec<f64>) {
    let n = asm.var_names.len();
    let mut free_index = vec![None; n];
    let mut next = 0;
    for j in 0..n {
        if asm.var_lower[j] < asm.var_upper[j] {
            free_index[j] = Some(next);
            next += 1;
        }
    }
    let fixed_value = asm.var_lower.clone();
    for b in &mut asm.blocks {
        for map in &mut b.inputs {
            let mut kept = Vec::with_capacity(map.terms.len());
            for &(j, c) in &map.terms {
                match free_index[j] {
                    Some(i) => kept.push((i, c)),
                    None => map.constant += c * fixed_value[j],
                }
            }
            map.terms = kept;
        }
    }
    let mut row_constant = vec![0.0; asm.rows.len()];
    let mut linear = Vec::with_capacity(asm.linear.len());
    for t in &asm.linear {
        match free_index[t.var] {
            Some(i) => linear.push(LinearTerm { var: i, ..*t }),
            None if t.row == OBJECTIVE => asm.objective_constant += t.coeff * fixed_value[t.var],
            None => row_constant[t.row] += t.coeff * fixed_value[t.var],
        }
    }
    asm.linear = linear;
    let names = std::mem::take(&mut asm.var_names);
    let keep = |v: &Vec<f64>| -> Vec<f64> {
        v.iter()
            .zip(&free_index)
            .filter(|(_, f)| f.is_some())
            .map(|(x, _)| *x)
            .collect()
    };
    asm.var_lower = keep(&asm.var_lower);
    asm.var_upper = keep(&asm.var_upper);
    asm.var_init = keep(&asm.var_init);
    asm.var_names = names
        .iter()
        .zip(&free_index)
        .filter(|(_, f)| f.is_some())
        .map(|(x, _)| x.clone())
        .collect();
    (
        Reduction {
            free_index,
            fixed_value,
            names,
        },
        row_constant,
    )
}
