//! The constraint Jacobian and the objective gradient: a fixed pattern, and
//! each evaluation the linear terms' constants plus one pass over a scatter
//! list of the blocks' local Jacobian entries.

use super::assembly::{Assembly, OBJECTIVE};
use super::BlockWork;
use std::collections::HashMap;

/// One entry of a scatter list: `dst += factor · source[block][src]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Scatter {
    pub(super) dst: u32,
    pub(super) block: u32,
    pub(super) src: u32,
    pub(super) factor: f64,
}

/// A vector (the Jacobian's entries or the gradient) as constants plus the
/// blocks' local Jacobian entries.
#[derive(Default)]
pub(super) struct ScatterList {
    /// `(dst, value)`: the linear terms.
    constant: Vec<(u32, f64)>,
    scatter: Vec<Scatter>,
}

impl ScatterList {
    /// `vals = Σ constant + Σ factor · work[block].jac[src]`.
    pub(super) fn apply(&self, work: &[BlockWork], vals: &mut [f64]) {
        vals.iter_mut().for_each(|v| *v = 0.0);
        for &(e, c) in &self.constant {
            vals[e as usize] += c;
        }
        for s in &self.scatter {
            vals[s.dst as usize] += s.factor * work[s.block as usize].jac[s.src as usize];
        }
    }
}

/// The Jacobian pattern and the scatter lists of the Jacobian and gradient.
pub(super) struct JacobianScatter {
    pub(super) rows: Vec<usize>,
    pub(super) cols: Vec<usize>,
    /// The constraint Jacobian's entries, in the order of `rows` / `cols`.
    pub(super) jacobian: ScatterList,
    /// The objective's gradient (by variable).
    pub(super) gradient: ScatterList,
}

impl JacobianScatter {
    /// The pattern and scatter lists of `asm`: the linear terms' entries
    /// first, then those of the couplings through the blocks' Jacobian
    /// patterns and input maps.
    pub(super) fn new(asm: &Assembly) -> Self {
        let n_rows = asm.rows.len();
        let mut jac_index: HashMap<(usize, usize), u32> = HashMap::new();
        let mut jac_rows = vec![];
        let mut jac_cols = vec![];
        let mut entry = |r: usize, j: usize, rows: &mut Vec<usize>, cols: &mut Vec<usize>| -> u32 {
            *jac_index.entry((r, j)).or_insert_with(|| {
                rows.push(r);
                cols.push(j);
                (rows.len() - 1) as u32
            })
        };
        let mut jacobian = ScatterList::default();
        let mut gradient = ScatterList::default();
        for t in &asm.linear {
            if t.row == OBJECTIVE {
                gradient.constant.push((t.var as u32, t.coeff));
            } else {
                debug_assert!(t.row < n_rows);
                let e = entry(t.row, t.var, &mut jac_rows, &mut jac_cols);
                jacobian.constant.push((e, t.coeff));
            }
        }
        for c in &asm.couplings {
            let b = &asm.blocks[c.block];
            let np = b.n_points;
            let pat = b.jac_pattern();
            let start = pat.row_ptr()[c.output];
            for (p, &i) in pat.row(c.output).iter().enumerate() {
                let src = ((start + p) * np + c.point) as u32;
                for &(j, coeff) in &b.inputs[i * np + c.point].terms {
                    let factor = c.coeff * coeff;
                    if c.row == OBJECTIVE {
                        gradient.scatter.push(Scatter {
                            dst: j as u32,
                            block: c.block as u32,
                            src,
                            factor,
                        });
                    } else {
                        let dst = entry(c.row, j, &mut jac_rows, &mut jac_cols);
                        jacobian.scatter.push(Scatter {
                            dst,
                            block: c.block as u32,
                            src,
                            factor,
                        });
                    }
                }
            }
        }
        // Sort the scatter lists by source for locality.
        jacobian.scatter.sort_by_key(|s| (s.block, s.src));
        gradient.scatter.sort_by_key(|s| (s.block, s.src));
        JacobianScatter {
            rows: jac_rows,
            cols: jac_cols,
            jacobian,
            gradient,
        }
    }
}
