//! The primal-dual system of the interior-point method, reduced to the
//! variables and the constraint multipliers (Wächter & Biegler 2006, eq. 13
//! with the slack block eliminated):
//!
//! ```text
//! [ W + Σ + δ_w I    Jᵀ ] [ dx ]     [ r_x ]
//! [ J               −E  ] [ dλ ] = − [ r_c ]
//! ```
//!
//! `W` is the Hessian of the Lagrangian (lower triangle, the problem's
//! pattern), `Σ` the diagonal of the bound terms, and `E` a positive
//! diagonal: `δ_c` on equality rows, `1/(Σ_s + δ_w) + δ_c` on inequality
//! rows, whose slack was eliminated.
//!
//! The matrix is factored as `LDLᵀ` without pivoting (faer's simplicial
//! sparse LDLᵀ, one AMD ordering for the whole solve). With `δ_c > 0` and
//! `W + Σ + δ_w I` positive definite the matrix is quasi-definite, which
//! factors stably in any symmetric order (Vanderbei 1995); this is the
//! regularised form Clarabel's QDLDL also factors. The signs of `D` give the
//! inertia (Sylvester's law): the step is a descent direction of the
//! barrier problem when it is `(n, m, 0)`, which the method's inertia
//! correction enforces by raising `δ_w`. The `δ_c` perturbation of the
//! equality rows is removed by iterative refinement against `δ_c = 0`.
//!
//! Fixed variables (`xl = xu`) are decoupled: their rows and columns are
//! zero apart from a unit diagonal, so their step is zero. Rows marked off
//! (constraints with no bounds) are decoupled the same way with `−1`.

use super::super::regularise::simplicial_symbolic;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{LdltRef, SymbolicCholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Refinement steps at most, and the relative residual at which the
/// refinement stops.
const MAX_REFINE: usize = 10;
const REFINE_TOL: f64 = 1e-12;

/// A pivot this small relative to its column's diagonal entry (in
/// magnitude) counts as zero: the matrix is taken as singular.
const PIVOT_TOL: f64 = 1e-14;

/// Static regularisation of the variables' diagonal (see
/// [`KktSystem::factor`]).
const STATIC_W: f64 = 1e-8;

/// The inertia test of a factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Inertia {
    /// `n` positive and `m` negative pivots.
    Correct,
    /// Too few positive pivots: `W + Σ + δ_w I` is not positive definite on
    /// the null space of `J`.
    Wrong,
    /// A zero (or non-finite) pivot.
    Singular,
}

/// The reduced KKT matrix on its fixed pattern, its symbolic factorisation
/// and the work vectors of its solves.
pub(crate) struct KktSystem {
    n: usize,
    m: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    /// Position in `vals` of each Hessian triplet, of each Jacobian triplet,
    /// and of each diagonal entry (`n + m` of them).
    hess_pos: Vec<usize>,
    jac_pos: Vec<usize>,
    diag_pos: Vec<usize>,
    /// The (row, col) of each Hessian triplet and the row and column of
    /// each Jacobian triplet, to decouple fixed variables and rows off.
    hess_rc: Vec<(usize, usize)>,
    jac_rc: Vec<(usize, usize)>,
    vals: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    l_col_ptr: Vec<usize>,
    /// Factor column `k` is matrix column `perm_fwd[k]` (AMD order).
    perm_fwd: Vec<usize>,
    l_values: Vec<f64>,
    buffer: MemBuffer,
    /// `δ_c` of the last factorisation (removed by the refinement on the
    /// rows in `perturbed`), and the static primal regularisation (removed
    /// on the rows of variables that are not `fixed`).
    delta_c: f64,
    perturbed: Vec<bool>,
    static_w: f64,
    fixed: Vec<bool>,
    res: Vec<f64>,
    corr: Vec<f64>,
    /// Factorisations done.
    pub factorisations: usize,
}

impl KktSystem {
    /// The pattern of `[W Jᵀ; J −E]` (upper triangle, CSC) from the
    /// Hessian's lower-triangle triplets and the Jacobian's triplets, and
    /// its symbolic factorisation. `None` if faer rejects it.
    pub fn new(
        n: usize,
        m: usize,
        hess: (&[usize], &[usize]),
        jac: (&[usize], &[usize]),
    ) -> Option<KktSystem> {
        let dim = n + m;
        // Every entry as (col, row) of the upper triangle, tagged with its
        // source: 0..nh Hessian, then Jacobian, then the diagonal.
        let (nh, nj) = (hess.0.len(), jac.0.len());
        let mut entries: Vec<(usize, usize, usize)> = Vec::with_capacity(nh + nj + dim);
        for k in 0..nh {
            let (r, c) = (hess.0[k], hess.1[k]);
            entries.push((r.max(c), r.min(c), k));
        }
        for k in 0..nj {
            entries.push((n + jac.0[k], jac.1[k], nh + k));
        }
        for i in 0..dim {
            entries.push((i, i, nh + nj + i));
        }
        entries.sort_unstable();
        let mut colptr = vec![0usize; dim + 1];
        let mut rowval = Vec::with_capacity(entries.len());
        let mut pos_of = vec![0usize; entries.len()];
        let mut last: Option<(usize, usize)> = None;
        for &(col, row, src) in &entries {
            if last != Some((col, row)) {
                rowval.push(row);
                colptr[col + 1] += 1;
                last = Some((col, row));
            }
            pos_of[src] = rowval.len() - 1;
        }
        for c in 0..dim {
            colptr[c + 1] += colptr[c];
        }
        // Simplicial, so that the pivots (the inertia) can be read.
        let (symbolic, l_col_ptr, perm_fwd) = simplicial_symbolic(&colptr, &rowval)?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        Some(KktSystem {
            n,
            m,
            hess_pos: pos_of[..nh].to_vec(),
            jac_pos: pos_of[nh..nh + nj].to_vec(),
            diag_pos: pos_of[nh + nj..].to_vec(),
            hess_rc: (0..nh).map(|k| (hess.0[k], hess.1[k])).collect(),
            jac_rc: (0..nj).map(|k| (jac.0[k], jac.1[k])).collect(),
            vals: vec![0.0; rowval.len()],
            l_values: vec![0.0; symbolic.len_val()],
            l_col_ptr,
            perm_fwd,
            colptr,
            rowval,
            symbolic,
            buffer: MemBuffer::new(req),
            delta_c: 0.0,
            perturbed: vec![false; m],
            static_w: 0.0,
            fixed: vec![false; n],
            res: vec![0.0; dim],
            corr: vec![0.0; dim],
            factorisations: 0,
        })
    }

    /// Assembles and factors the matrix: `hess` and `jac` in the order of
    /// the patterns given to [`KktSystem::new`], `sigma` the `n` entries of
    /// `Σ`, `e` the `m` entries of `E` without `δ_c`, which is added on the
    /// rows where `perturb` holds. `fixed` variables and rows `off` are
    /// decoupled. The variables' diagonal also gets [`STATIC_W`], which
    /// the refinement removes: a variable that enters neither the Hessian
    /// nor a bound would otherwise be a zero pivot whenever the ordering
    /// eliminates it before its constraints.
    #[allow(clippy::too_many_arguments)]
    pub fn factor(
        &mut self,
        hess: &[f64],
        jac: &[f64],
        sigma: &[f64],
        delta_w: f64,
        e: &[f64],
        (delta_c, perturb): (f64, &[bool]),
        (fixed, off): (&[bool], &[bool]),
    ) -> Inertia {
        let (n, m) = (self.n, self.m);
        self.factorisations += 1;
        self.delta_c = delta_c;
        self.perturbed.copy_from_slice(perturb);
        self.static_w = STATIC_W;
        self.fixed.copy_from_slice(fixed);
        self.vals.iter_mut().for_each(|v| *v = 0.0);
        for (k, &(r, c)) in self.hess_rc.iter().enumerate() {
            if !fixed[r] && !fixed[c] {
                self.vals[self.hess_pos[k]] += hess[k];
            }
        }
        for (k, &(r, c)) in self.jac_rc.iter().enumerate() {
            if !fixed[c] && !off[r] {
                self.vals[self.jac_pos[k]] += jac[k];
            }
        }
        for i in 0..n {
            let d = &mut self.vals[self.diag_pos[i]];
            *d = if fixed[i] {
                1.0
            } else {
                *d + sigma[i] + delta_w + STATIC_W
            };
        }
        for j in 0..m {
            let d = &mut self.vals[self.diag_pos[n + j]];
            *d = if off[j] {
                -1.0
            } else {
                -(e[j] + if perturb[j] { delta_c } else { 0.0 })
            };
        }
        if self.vals.iter().any(|v| !v.is_finite()) {
            return Inertia::Singular;
        }
        let dim = n + m;
        let sym = SymbolicSparseColMatRef::new_checked(dim, dim, &self.colptr, None, &self.rowval);
        let mat = SparseColMatRef::new(sym, &self.vals);
        let ok = self
            .symbolic
            .factorize_numeric_ldlt::<f64>(
                &mut self.l_values,
                mat,
                Side::Upper,
                LdltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.buffer),
                Default::default(),
            )
            .is_ok();
        if !ok {
            return Inertia::Singular;
        }
        self.inertia()
    }

    /// The inertia of the last factorisation from the signs of `D` (the
    /// first entry of each column of the simplicial factor).
    fn inertia(&self) -> Inertia {
        let dim = self.n + self.m;
        let mut positive = 0;
        for k in 0..dim {
            let d = self.l_values[self.l_col_ptr[k]];
            let a = self.vals[self.diag_pos[self.perm_fwd[k]]].abs().max(1.0);
            if !d.is_finite() || d.abs() <= PIVOT_TOL * a {
                return Inertia::Singular;
            }
            if d > 0.0 {
                positive += 1;
            }
        }
        if positive == self.n {
            Inertia::Correct
        } else {
            Inertia::Wrong
        }
    }

    /// `v ← K₀⁻¹ v` by the last factorisation, refined against `K₀`, the
    /// factored matrix without `δ_c` and the static regularisation. `false`
    /// if the result is not finite.
    pub fn solve(&mut self, v: &mut [f64]) -> bool {
        let dim = self.n + self.m;
        let ldlt = LdltRef::new(&self.symbolic, &self.l_values);
        let rhs = v.to_vec();
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(v, dim, 1),
            Par::Seq,
            MemStack::new(&mut self.buffer),
        );
        {
            let mut last = f64::INFINITY;
            for _ in 0..MAX_REFINE {
                // res = rhs − K₀ v, with K₀ = K + δ_c on the perturbed rows
                // and K − static_w on the variables that are not fixed.
                multiply(&self.colptr, &self.rowval, &self.vals, v, &mut self.corr);
                let (mut rmax, mut scale) = (0.0f64, 0.0f64);
                for i in 0..dim {
                    let mut kv = self.corr[i];
                    if i >= self.n {
                        if self.perturbed[i - self.n] {
                            kv += self.delta_c * v[i];
                        }
                    } else if !self.fixed[i] {
                        kv -= self.static_w * v[i];
                    }
                    self.res[i] = rhs[i] - kv;
                    rmax = rmax.max(self.res[i].abs());
                    scale = scale.max(rhs[i].abs()).max(kv.abs());
                }
                if !rmax.is_finite() || rmax <= REFINE_TOL * scale.max(1e-300) || rmax >= last {
                    break;
                }
                last = rmax;
                ldlt.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(&mut self.res, dim, 1),
                    Par::Seq,
                    MemStack::new(&mut self.buffer),
                );
                for (x, r) in v.iter_mut().zip(&self.res) {
                    *x += r;
                }
            }
        }
        v.iter().all(|x| x.is_finite())
    }
}

/// `out = K v` for `K` given by its upper triangle in CSC.
fn multiply(colptr: &[usize], rowval: &[usize], vals: &[f64], v: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for col in 0..colptr.len() - 1 {
        for pos in colptr[col]..colptr[col + 1] {
            let (row, a) = (rowval[pos], vals[pos]);
            out[row] += a * v[col];
            if row != col {
                out[col] += a * v[row];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Inertia, KktSystem};

    /// `W = diag(w0, w1)` (pattern: both diagonals and (1, 0)), one row
    /// `J = [1, 1]`.
    fn system() -> KktSystem {
        KktSystem::new(2, 1, (&[0, 1, 1], &[0, 0, 1]), (&[0, 0], &[0, 1])).expect("pattern")
    }

    /// Factors `[W + δ_w I, Jᵀ; J, −δ_c]` with `W = diag(w1, w2)` (plus
    /// the static regularisation), `J = [1, 1]`, no bound terms.
    fn factor(
        k: &mut KktSystem,
        (w1, w2): (f64, f64),
        delta_w: f64,
        delta_c: f64,
        fixed: [bool; 2],
    ) -> Inertia {
        k.factor(
            &[w1, 0.0, w2],
            &[1.0, 1.0],
            &[0.0; 2],
            delta_w,
            &[0.0],
            (delta_c, &[true]),
            (&fixed, &[false]),
        )
    }

    /// With W = I the reduced Hessian is positive: inertia (2, 1). With
    /// W = diag(1, −3) the reduced Hessian Zᵀ W Z = (1 − 3)/2 < 0 for
    /// Z = (1, −1)/√2: inertia (1, 2), which the shift δ_w = 3 corrects
    /// (Zᵀ(W + 3I)Z = 2 > 0) while δ_w = 1 does not (0: singular or wrong).
    #[test]
    fn the_inertia_is_read_from_the_pivots() {
        let mut k = system();
        let a = factor(&mut k, (1.0, 1.0), 0.0, 1e-8, [false, false]);
        assert_eq!(a, Inertia::Correct);
        let b = factor(&mut k, (1.0, -3.0), 0.0, 1e-8, [false, false]);
        assert_eq!(b, Inertia::Wrong);
        let c = factor(&mut k, (1.0, -3.0), 3.0, 1e-8, [false, false]);
        assert_eq!(c, Inertia::Correct);
    }

    /// `min ½(x0² + x1²)  s.t.  x0 + x1 = 1`: the Newton step from 0 is
    /// (½, ½) with λ = −½ (analytic). The refinement removes δ_c = 1e-4:
    /// tolerance 1e-12.
    #[test]
    fn the_refined_solve_removes_the_regularisation() {
        let mut k = system();
        let inertia = factor(&mut k, (1.0, 1.0), 0.0, 1e-4, [false, false]);
        assert_eq!(inertia, Inertia::Correct);
        // rhs = −[∇f; c − 1] = [0, 0, 1].
        let mut v = vec![0.0, 0.0, 1.0];
        assert!(k.solve(&mut v));
        for (got, want) in v.iter().zip([0.5, 0.5, -0.5]) {
            assert!((got - want).abs() <= 1e-12, "{v:?}");
        }
    }

    /// A fixed variable gets a zero step and leaves the rest as if it were
    /// a constant: with x1 fixed, x0 = 1 solves the row (tolerance 1e-12).
    #[test]
    fn fixed_variables_are_decoupled() {
        let mut k = system();
        let fixed = [false, true];
        let inertia = factor(&mut k, (1.0, 1.0), 0.0, 1e-8, fixed);
        assert_eq!(inertia, Inertia::Correct);
        let mut v = vec![0.0, 0.0, 1.0];
        assert!(k.solve(&mut v));
        assert!(
            (v[0] - 1.0).abs() <= 1e-12 && v[1] == 0.0 && (v[2] + 1.0).abs() <= 1e-12,
            "{v:?}"
        );
    }
}
