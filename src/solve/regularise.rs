//! Convexification of the exact Hessian on its fixed pattern, so that the
//! QP is strictly convex as Clarabel requires. Positive definiteness is
//! tested by a sparse Cholesky factorisation (faer). In order:
//!
//! 1. `H` itself.
//! 2. `H + ρ (J_Aᵀ J_A + E_Bᵀ E_B)`, the Hessian of the *augmented*
//!    Lagrangian over the predicted active set `A` (equalities, active or
//!    violated inequalities) and active bounds `B`. By Finsler's lemma
//!    (Debreu 1952) this is positive definite for ρ large enough whenever
//!    the reduced Hessian `Zᵀ H Z` is, so second-order information on the
//!    null space is kept (unlike a shift). The added term `½ρ‖J_A d‖²` is
//!    constant on the linearised active constraints, so the QP step is
//!    unchanged when the active set is right (the multipliers move by
//!    `O(ρ‖d‖)`), and `d = 0` remains a QP solution exactly at KKT points of
//!    the NLP, whatever the predicted set. ρ grows ×`growth` from a
//!    remembered value.
//!    Rows with more than `max_row_nnz` entries are left out (their `JᵀJ`
//!    would be dense).
//! 3. If that fails up to `ρ_max`, a shift `δI`, either
//!    - at a moderate ρ (the remembered one): δ must then also cover the
//!      range-space directions (δ ≈ 1e2–1e4 on the Explorer climb), or
//!    - IPOPT's inertia correction transposed to a convex QP: the smallest
//!      δ of the sequence for which *some* ρ ≤ ρ_max makes
//!      `H + ρ J_AᵀJ_A + δI` positive definite, with the smallest such ρ.
//!      δ then corrects only the reduced Hessian, as IPOPT's would, and ρ
//!      stays as small as the problem allows: at ρ_max a Cholesky of
//!      `H + ρ JᵀJ` fails on round-off (so δ would have to grow), and a QP
//!      with so large a ρ is badly conditioned for the QP solver.
//!
//! The δ sequence is IPOPT's inertia-correction heuristic (Wächter & Biegler
//! 2006, §3.1, Algorithm IC), with "Cholesky succeeds" in place of "the KKT
//! inertia is right": try δ = 0; else start from `δ_last/3` (or `δ_init` the
//! first time), multiply by `growth` (×100 while no δ has been remembered)
//! until the factorisation succeeds, and remember the δ found. The symbolic
//! analysis (AMD ordering, elimination tree, supernodes) is done once by
//! faer; each trial is a numeric refactorisation into preallocated storage.

use super::iterate::{Bounds, Iterate};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Par, Side};

/// Geometric bisections of the bracket around the δ found by the δ–ρ search.
const REFINE_STEPS: usize = 3;

/// Relative pivot threshold of the positive-definiteness test.
const PIVOT_TOL: f64 = 1e-12;

/// Parameters of the δ search.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DeltaParams {
    pub init: f64,
    pub min: f64,
    pub max: f64,
    pub growth: f64,
}

/// Parameters of the augmented-Lagrangian stage.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RhoParams {
    pub init: f64,
    pub max: f64,
    pub growth: f64,
    /// Search δ and ρ together for the fallback ([`Regulariser::find`]
    /// step 3b) instead of δ at a moderate ρ.
    pub fallback_max: bool,
}

/// The simplicial symbolic factorisation (AMD order) of the upper-triangular
/// CSC pattern `colptr`/`rowval`, with the column pointers of its factor
/// (the pivot of column `k` is the first entry of column `k`) and the
/// ordering (`perm_fwd[k]`: the matrix column of factor column `k`).
/// Simplicial so that the pivots can be read back. `None` if faer rejects
/// the pattern.
pub(crate) fn simplicial_symbolic(
    colptr: &[usize],
    rowval: &[usize],
) -> Option<(SymbolicCholesky<usize>, Vec<usize>, Vec<usize>)> {
    let n = colptr.len().checked_sub(1)?;
    let sym = SymbolicSparseColMatRef::new_checked(n, n, colptr, None, rowval);
    let symbolic = factorize_symbolic_cholesky(
        sym,
        Side::Upper,
        SymmetricOrdering::Amd,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..CholeskySymbolicParams::default()
        },
    )
    .ok()?;
    let l_col_ptr = match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => s.col_ptr().to_vec(),
        SymbolicCholeskyRaw::Supernodal(_) => return None,
    };
    let perm_fwd = match symbolic.perm() {
        Some(perm) => perm.arrays().0.to_vec(),
        None => (0..n).collect(),
    };
    Some((symbolic, l_col_ptr, perm_fwd))
}

/// Sparse-Cholesky-based search for the Hessian shift.
pub(crate) struct Regulariser {
    n: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    diag: Vec<usize>,
    vals: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    /// Factor column `k` is column `perm_fwd[k]` of the matrix (AMD order).
    perm_fwd: Vec<usize>,
    l_col_ptr: Vec<usize>,
    l_values: Vec<f64>,
    buffer: MemBuffer,
    last: f64,
    last_rho: f64,
    work: Vec<f64>,
    params: DeltaParams,
    /// Factorisations tried in total.
    pub factorisations: usize,
}

impl Regulariser {
    /// Symbolic analysis of the upper-triangular CSC pattern (must contain
    /// the diagonal). `None` if faer rejects the pattern.
    pub fn new(colptr: &[usize], rowval: &[usize], params: DeltaParams) -> Option<Regulariser> {
        let n = colptr.len().checked_sub(1)?;
        let (symbolic, l_col_ptr, perm_fwd) = simplicial_symbolic(colptr, rowval)?;
        let l_values = vec![0.0; symbolic.len_val()];
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let buffer = MemBuffer::new(req);
        let mut diag = vec![usize::MAX; n];
        for col in 0..n {
            for (idx, &row) in rowval
                .iter()
                .enumerate()
                .take(colptr[col + 1])
                .skip(colptr[col])
            {
                if row == col {
                    diag[col] = idx;
                }
            }
        }
        if diag.contains(&usize::MAX) {
            return None;
        }
        Some(Regulariser {
            n,
            colptr: colptr.to_vec(),
            rowval: rowval.to_vec(),
            diag,
            vals: vec![0.0; rowval.len()],
            perm_fwd,
            symbolic,
            l_col_ptr,
            l_values,
            buffer,
            last: 0.0,
            last_rho: 0.0,
            work: vec![0.0; rowval.len()],
            params,
            factorisations: 0,
        })
    }

    /// The remembered `(δ, ρ)` of the searches (IPOPT's `δ_last`).
    pub fn memory(&self) -> (f64, f64) {
        (self.last, self.last_rho)
    }

    /// Continues the searches of another regulariser (a second QP family on
    /// a wider pattern) from its remembered `(δ, ρ)`.
    pub fn set_memory(&mut self, (last, last_rho): (f64, f64)) {
        self.last = last;
        self.last_rho = last_rho;
    }

    fn is_positive_definite(&mut self, h: &[f64], delta: f64) -> bool {
        self.factorisations += 1;
        self.vals.copy_from_slice(h);
        for &d in &self.diag {
            self.vals[d] += delta;
        }
        if self.vals.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let sym =
            SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.colptr, None, &self.rowval);
        let mat = SparseColMatRef::new(sym, &self.vals);
        let ok = self
            .symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.l_values,
                mat,
                Side::Upper,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.buffer),
                Default::default(),
            )
            .is_ok();
        // A pivot that is positive only through round-off (a singular
        // matrix) counts as a failure. The round-off of pivot k is that of
        // the cancellation a_kk − Σ_j l_kj² (Higham, "Accuracy and Stability
        // of Numerical Algorithms", 2nd ed., §10.1), so the test is relative
        // to that column's own diagonal: d_k >= PIVOT_TOL · a_kk. A test
        // relative to max |diag| would fail the small pivots of nearly flat
        // directions whenever ρ J_AᵀJ_A puts large entries elsewhere on the
        // diagonal, and the shift δ that made them pass would turn each
        // step along them into a gradient step of length |∇L|/δ.
        ok && (0..self.n).all(|k| {
            let l = self.l_values[self.l_col_ptr[k]];
            l * l >= PIVOT_TOL * self.vals[self.diag[self.perm_fwd[k]]]
        })
    }

    /// `(ρ, δ)` making `H + ρ·aug + δI` positive definite (`h`, `aug` in the
    /// pattern given to [`Regulariser::new`]), or `None` beyond `δ_max`.
    /// `aug = None` skips the augmented-Lagrangian stage.
    pub fn find(&mut self, h: &[f64], aug: Option<&[f64]>, rho: RhoParams) -> Option<(f64, f64)> {
        if self.is_positive_definite(h, 0.0) {
            return Some((0.0, 0.0));
        }
        if let Some(aug) = aug {
            let mut r = if self.last_rho > 0.0 {
                (self.last_rho / rho.growth).max(rho.init * 1e-6)
            } else {
                rho.init
            };
            let mut work = std::mem::take(&mut self.work);
            while r <= rho.max {
                for (w, (a, b)) in work.iter_mut().zip(h.iter().zip(aug)) {
                    *w = a + r * b;
                }
                if self.is_positive_definite(&work, 0.0) {
                    self.last_rho = r;
                    self.work = work;
                    return Some((r, 0.0));
                }
                r *= rho.growth;
            }
            // Reduced Hessian not positive definite (or J_A rank deficient).
            let found = if rho.fallback_max {
                self.find_delta_rho(h, aug, rho, &mut work)
            } else {
                // Shift, keeping a moderate ρ for the range-space directions.
                let r = self.last_rho.max(rho.init);
                for (w, (a, b)) in work.iter_mut().zip(h.iter().zip(aug)) {
                    *w = a + r * b;
                }
                self.find_delta(&work).map(|d| (r, d))
            };
            self.work = work;
            return found;
        }
        self.find_delta(h).map(|d| (0.0, d))
    }

    /// Smallest δ of the sequence for which some ρ ≤ ρ_max makes
    /// `H + ρ·aug + δI` positive definite, with the smallest such ρ.
    fn find_delta_rho(
        &mut self,
        h: &[f64],
        aug: &[f64],
        rho: RhoParams,
        work: &mut [f64],
    ) -> Option<(f64, f64)> {
        let p = self.params;
        let (mut delta, growth) = self.delta_start();
        while delta <= p.max {
            let mut r = (self.last_rho / rho.growth.powi(2)).max(rho.init);
            while r <= rho.max {
                for (w, (a, b)) in work.iter_mut().zip(h.iter().zip(aug)) {
                    *w = a + r * b;
                }
                if self.is_positive_definite(work, delta) {
                    // Narrow the bracket [δ/growth, δ] geometrically at this
                    // ρ, keeping the smallest δ that passes (a ×100 first
                    // search can overshoot the needed δ by up to 100: on B2,
                    // δ 8e3 where ~1e2 suffices, decaying by 1/3 per
                    // iteration).
                    let tried_below = delta / growth >= p.init;
                    if tried_below && growth > 4.0 {
                        let mut lo = delta / growth;
                        for _ in 0..REFINE_STEPS {
                            let mid = (lo * delta).sqrt();
                            if self.is_positive_definite(work, mid) {
                                delta = mid;
                            } else {
                                lo = mid;
                            }
                        }
                    }
                    self.last = delta;
                    self.last_rho = r;
                    return Some((r, delta));
                }
                r *= rho.growth;
            }
            delta *= growth;
        }
        None
    }

    /// First trial δ and growth factor of a δ search (IPOPT's rule: δ_init
    /// ×100 while no δ is remembered, else δ_last/3 ×growth).
    fn delta_start(&self) -> (f64, f64) {
        let p = self.params;
        if self.last == 0.0 {
            (p.init, p.growth.max(100.0))
        } else {
            ((self.last / 3.0).max(p.min), p.growth)
        }
    }

    /// The shift δ ≥ 0 making `H + δI` positive definite, or `None` beyond
    /// `δ_max`.
    pub fn find_delta(&mut self, h: &[f64]) -> Option<f64> {
        if self.is_positive_definite(h, 0.0) {
            return Some(0.0);
        }
        let p = self.params;
        let (mut delta, growth) = self.delta_start();
        while delta <= p.max {
            if self.is_positive_definite(h, delta) {
                self.last = delta;
                return Some(delta);
            }
            delta *= growth;
        }
        None
    }
}

/// The matrix `J_Aᵀ J_A + E_Bᵀ E_B` on the QP's `P` pattern, assembled from
/// the Jacobian values for a given active set.
pub(crate) struct Augmentation {
    /// Per constraint: range into `pairs` (empty for rows left out).
    row_start: Vec<usize>,
    /// (triplet a, triplet b, position in P)
    pairs: Vec<(u32, u32, u32)>,
    diag_pos: Vec<usize>,
    /// Values on the `P` pattern.
    pub values: Vec<f64>,
}

/// Rows of the Jacobian grouped: triplet indices per constraint.
fn triplets_by_row(m: usize, jac_rows: &[usize]) -> Vec<Vec<usize>> {
    let mut by_row = vec![Vec::new(); m];
    for (k, &r) in jac_rows.iter().enumerate() {
        by_row[r].push(k);
    }
    by_row
}

impl Augmentation {
    /// The extra upper-triangle entries `(row, col)` of `JᵀJ` (rows with at
    /// most `max_row_nnz` entries).
    pub fn pattern(
        m: usize,
        jac_rows: &[usize],
        jac_cols: &[usize],
        max_row_nnz: usize,
    ) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for ks in triplets_by_row(m, jac_rows) {
            if ks.len() > max_row_nnz {
                continue;
            }
            for (ia, &a) in ks.iter().enumerate() {
                for &b in &ks[ia..] {
                    let (ca, cb) = (jac_cols[a], jac_cols[b]);
                    out.push((ca.min(cb), ca.max(cb)));
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Maps the pairs onto `P` positions via `pos(row, col)` (upper).
    pub fn new(
        m: usize,
        jac_rows: &[usize],
        jac_cols: &[usize],
        max_row_nnz: usize,
        diag_pos: Vec<usize>,
        p_nnz: usize,
        pos: impl Fn(usize, usize) -> Option<usize>,
    ) -> Option<Augmentation> {
        let mut row_start = vec![0usize; m + 1];
        let mut pairs = Vec::new();
        for (j, ks) in triplets_by_row(m, jac_rows).into_iter().enumerate() {
            if ks.len() <= max_row_nnz {
                for (ia, &a) in ks.iter().enumerate() {
                    for &b in &ks[ia..] {
                        let (ca, cb) = (jac_cols[a], jac_cols[b]);
                        let p = pos(ca.min(cb), ca.max(cb))?;
                        let t = (
                            u32::try_from(a).ok()?,
                            u32::try_from(b).ok()?,
                            u32::try_from(p).ok()?,
                        );
                        pairs.push(t);
                        if a != b && ca == cb {
                            // Repeated triplets in one column: J_a J_b twice on the diagonal.
                            pairs.push(t);
                        }
                    }
                }
            }
            row_start[j + 1] = pairs.len();
        }
        Some(Augmentation {
            row_start,
            pairs,
            diag_pos,
            values: vec![0.0; p_nnz],
        })
    }

    /// Adds `scale · (J_Aᵀ r + E_Bᵀ r_B)` to `out`: the gradient at `d = 0`
    /// of `½‖r + J_A d‖² + ½‖r_B + E_B d‖²`, over the rows of `active` that
    /// [`Augmentation::assemble`] includes. `active.target` (per
    /// constraint) and `active.bound_target` (per variable) hold the
    /// residuals `r` and `r_B` from the targets.
    pub fn add_linear_term(
        &self,
        (jac_rows, jac_cols): (&[usize], &[usize]),
        jac: &[f64],
        active: &Prediction,
        scale: f64,
        out: &mut [f64],
    ) {
        for (k, (&j, &i)) in jac_rows.iter().zip(jac_cols).enumerate() {
            if active.rows[j] && self.row_start[j + 1] > self.row_start[j] {
                out[i] += scale * jac[k] * active.target[j];
            }
        }
        for (i, &act) in active.bounds.iter().enumerate() {
            if act {
                out[i] += scale * active.bound_target[i];
            }
        }
    }

    /// Assembles `J_Aᵀ J_A + E_Bᵀ E_B`; returns `false` if it is zero.
    pub fn assemble(&mut self, jac: &[f64], active_rows: &[bool], active_bounds: &[bool]) -> bool {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        let mut any = false;
        for (j, &act) in active_rows.iter().enumerate() {
            if !act {
                continue;
            }
            for &(a, b, p) in &self.pairs[self.row_start[j]..self.row_start[j + 1]] {
                self.values[p as usize] += jac[a as usize] * jac[b as usize];
                any = true;
            }
        }
        for (i, &act) in active_bounds.iter().enumerate() {
            if act {
                self.values[self.diag_pos[i]] += 1.0;
                any = true;
            }
        }
        any
    }
}

/// The predicted active set of the augmented-Lagrangian convexification:
/// which rows and bounds, and their targeted sides.
pub(crate) struct Prediction {
    pub rows: Vec<bool>,
    pub target: Vec<f64>,
    pub bounds: Vec<bool>,
    pub bound_target: Vec<f64>,
}

impl Prediction {
    /// Nothing predicted, for `m` rows and `n` variables.
    pub fn new(m: usize, n: usize) -> Prediction {
        Prediction {
            rows: vec![false; m],
            target: vec![0.0; m],
            bounds: vec![false; n],
            bound_target: vec![0.0; n],
        }
    }

    /// Predicts the active set at the iterate: equalities, inequalities
    /// whose multiplier exceeds `tol` or that are violated (target: that
    /// side), and bounds likewise.
    pub fn predict(&mut self, b: &Bounds, it: &Iterate, tol: f64) {
        let (c, gl, gu, lam) = (&it.c, &b.gl, &b.gu, &it.lam);
        let (rows, target) = (&mut self.rows, &mut self.target);
        for j in 0..c.len() {
            rows[j] = true;
            if gl[j] == gu[j] {
                target[j] = gl[j];
            } else if lam[j] > tol || c[j] > gu[j] {
                target[j] = gu[j];
            } else if lam[j] < -tol || c[j] < gl[j] {
                target[j] = gl[j];
            } else {
                rows[j] = false;
            }
            if rows[j] && !target[j].is_finite() {
                rows[j] = false;
            }
        }
        let (x, xl, xu, zl, zu) = (&it.x, &b.xl, &b.xu, &it.zl, &it.zu);
        let (bounds, bound_target) = (&mut self.bounds, &mut self.bound_target);
        for i in 0..x.len() {
            bounds[i] = true;
            if zl[i] > tol && xl[i].is_finite() {
                bound_target[i] = xl[i];
            } else if zu[i] > tol && xu[i].is_finite() {
                bound_target[i] = xu[i];
            } else {
                bounds[i] = false;
            }
        }
    }

    /// Turns the targets into the residuals of the linear term
    /// ([`Augmentation::add_linear_term`]): `c − t` on the equalities (and,
    /// with `all`, on the inequalities) and `x − t` on the bounds with
    /// `all`; zero elsewhere.
    pub fn residuals_from_targets(&mut self, b: &Bounds, it: &Iterate, all: bool) {
        for j in 0..self.target.len() {
            let eq = b.gl[j] == b.gu[j];
            self.target[j] = if eq || all {
                it.c[j] - self.target[j]
            } else {
                0.0
            };
        }
        for i in 0..self.bound_target.len() {
            self.bound_target[i] = if all {
                it.x[i] - self.bound_target[i]
            } else {
                0.0
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PARAMS: DeltaParams = DeltaParams {
        init: 1e-4,
        min: 1e-20,
        max: 1e40,
        growth: 8.0,
    };

    /// Upper-triangular CSC of the symmetric tridiagonal matrix with
    /// diagonal `d`, off-diagonal `c`, and the first row/column also `c`:
    /// AMD orders the columns (4, 3, 0, 1, 2) for five, a permutation that
    /// is not its own inverse, so a pivot read against the wrong column's
    /// diagonal shows.
    fn banded_with_hub(d: &[f64], c: f64) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let (mut colptr, mut rowval, mut vals) = (vec![0], vec![], vec![]);
        for (j, &dj) in d.iter().enumerate() {
            if j > 1 {
                rowval.push(0);
                vals.push(c);
            }
            if j > 0 {
                rowval.push(j - 1);
                vals.push(c);
            }
            rowval.push(j);
            vals.push(dj);
            colptr.push(rowval.len());
        }
        (colptr, rowval, vals)
    }

    /// Positive definite with pivots of very different sizes (diagonal
    /// 1e8 and 1e-6, off-diagonals 1e-9: diagonally dominant, so positive
    /// definite by Gershgorin): the pivot 1e-6 is 1e-14 of the largest
    /// diagonal but exact in its own column. The former test relative to
    /// max |diag| (1e-12 · 1e8 = 1e-4) rejected it.
    #[test]
    fn accepts_badly_scaled_positive_definite_matrix() {
        let (cp, rv, v) = banded_with_hub(&[1.0, 1.0, 1e8, 1.0, 1e-6], 1e-9);
        let mut reg = Regulariser::new(&cp, &rv, PARAMS).unwrap();
        assert_eq!(
            reg.perm_fwd,
            vec![4, 3, 0, 1, 2],
            "AMD order changed: pick another matrix"
        );
        assert!(reg.is_positive_definite(&v, 0.0));
        assert_eq!(reg.find_delta(&v), Some(0.0));
    }

    /// Singular (rank 1: the rows are multiples of (4, 2, 2e-3)), so the
    /// exact second and third pivots are zero and the computed ones are
    /// round-off of size ε·a_kk: must be rejected, then a shift found.
    #[test]
    fn rejects_singular_matrix_positive_only_by_round_off() {
        // [[4, 2, 2e-3], [2, 1, 1e-3], [2e-3, 1e-3, 1e-6]].
        let cp = vec![0, 1, 3, 6];
        let rv = vec![0, 0, 1, 0, 1, 2];
        let v = vec![4.0, 2.0, 1.0, 2e-3, 1e-3, 1e-6];
        let mut reg = Regulariser::new(&cp, &rv, PARAMS).unwrap();
        assert!(!reg.is_positive_definite(&v, 0.0));
        let delta = reg.find_delta(&v).unwrap();
        assert!(delta > 0.0 && reg.is_positive_definite(&v, delta));
    }

    /// Indefinite: a diagonal entry −1e-6 fails whatever the scaling.
    #[test]
    fn rejects_indefinite_matrix() {
        let (cp, rv, v) = banded_with_hub(&[1.0, 1.0, 1e8, 1.0, -1e-6], 1e-9);
        let mut reg = Regulariser::new(&cp, &rv, PARAMS).unwrap();
        assert!(!reg.is_positive_definite(&v, 0.0));
        assert!(reg.is_positive_definite(&v, 2e-6));
    }
}
