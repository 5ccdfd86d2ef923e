//! The QP solved on a guessed working set, by one sparse LDLᵀ factorisation
//! of its KKT matrix, before the interior-point solver is called.
//!
//! Near a solution the active set of successive SQP subproblems settles
//! (Robinson 1974), and active-set SQP codes solve each QP in a few
//! iterations from the previous working set (SNOPT: Gill, Murray & Saunders
//! 2005), where an interior-point QP solver starts afresh every time. Here
//! the rows active at the previous QP's solution are the working set `W`,
//! and the equality-constrained QP in Clarabel's form
//!
//! ```text
//! minimise ½ dᵀPd + qᵀd   subject to   A_W d = b_W
//! ```
//!
//! is solved through its KKT system (Nocedal & Wright, §16.1, eq. 16.4).
//! The result is the QP's solution when it is also feasible for the rows
//! outside `W` and its multipliers on `W`'s inequality rows are
//! nonnegative: the KKT conditions of a convex QP are sufficient (N&W
//! Theorem 16.4). Otherwise the caller falls back to Clarabel.
//!
//! The KKT matrix is assembled on the pattern of *all* rows, so that one
//! symbolic analysis (AMD ordering, faer) serves every working set: a row
//! outside `W` gets zero entries and −1 on its diagonal, which decouples it
//! (its multiplier is 0). A row in `W` gets a static −ε on its diagonal:
//! with `P` positive definite the matrix is then quasi-definite and factors
//! stably in any symmetric order (Vanderbei 1995); iterative refinement
//! against the ε = 0 system removes the perturbation.

use super::csc::Csc;
use super::dual_active_set;
use super::{ConicQp, QpRef, QpSolver, QpStatus};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Static regularisation of the working rows' diagonal. The refinement's
/// error shrinks per step by a factor that grows with ε on a nearly
/// dependent working set, so ε is small; too small an ε brings the pivots
/// to the dynamic regularisation and makes the factorisation less
/// accurate, so a solve whose refinement fails is tried once more with
/// the larger [`EPS_RETRY`].
const EPS: f64 = 1e-11;
const EPS_RETRY: f64 = 1e-10;
/// Pivots below `DYN_EPS` in magnitude (absolute: the SQP's data are
/// scaled) or of the wrong sign are replaced by `±DYN_DELTA` with the
/// expected sign (+ for the variables, − for the rows); the refinement
/// then fails if that changed the solution.
const DYN_EPS: f64 = 1e-14;
const DYN_DELTA: f64 = 1e-8;
/// Refinement steps allowed, and the relative residual to reach (see
/// [`WorkingSetKkt::solve`]). A nearly dependent working set (a control's
/// spline coefficients against the same quantity's bounds at several
/// nodes) makes the refinement converge slowly and not always
/// monotonically, so up to `MAX_REFINE` steps are allowed as long as every
/// `GAIN_SPAN` steps gain at least `MIN_GAIN`; a dependent and inconsistent
/// working set gains less and is given up after `GAIN_SPAN + 1` steps.
const MAX_REFINE: usize = 30;
const GAIN_SPAN: usize = 4;
const MIN_GAIN: f64 = 4.0;
pub(crate) const REFINE_TOL: f64 = 1e-12;
/// Relative tolerances of the optimality checks: a row outside `W` may be
/// violated by `FEAS_TOL·(1 + |b_r|)`, a multiplier on `W` may be
/// `−DUAL_TOL·max(1, ‖q‖∞)` (it is then set to zero, which leaves a
/// stationarity error of that size; a floor relative to ‖z‖∞ would let
/// large stationarity errors through when the multipliers are large).
pub(crate) const FEAS_TOL: f64 = 1e-9;
const DUAL_TOL: f64 = 1e-11;

/// Where a KKT entry's value comes from.
#[derive(Clone, Copy)]
enum Src {
    /// `P`'s value at this position.
    P(usize),
    /// `A`'s value at this position, of row `r`.
    A(usize, usize),
    /// The diagonal of row `r`.
    Diag(usize),
}

/// The outcome of one working-set solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Outcome {
    /// The solution is the QP's.
    Optimal,
    /// This many rows changed sides: violated rows outside the working set
    /// joined it, rows with a wrong-sign multiplier left it.
    Flipped(usize),
}

/// The factorisation failed or the refinement did not converge (a singular
/// working set, or `P` not positive definite).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Singular;

/// The KKT matrix `[P Aᵀ; A −D]` of a QP in Clarabel's form, its symbolic
/// factorisation and the work vectors of its solves.
pub(crate) struct WorkingSetKkt {
    nv: usize,
    nrows: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    src: Vec<Src>,
    vals: Vec<f64>,
    signs: Vec<i8>,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    buffer: MemBuffer,
    rhs: Vec<f64>,
    sol: Vec<f64>,
    res: Vec<f64>,
    /// `|K₀||x|` during the refinement, then `A x`.
    mag: Vec<f64>,
    /// The static ε of the last factorisation.
    eps: f64,
    /// Step and multipliers of the last successful solve.
    pub x: Vec<f64>,
    pub z: Vec<f64>,
}

impl WorkingSetKkt {
    /// Symbolic analysis of the KKT pattern of `P` (upper triangle, `nv`
    /// columns) and `A` (`nrows` × `nv`). `None` if faer rejects it.
    pub fn new(p: &Csc, a: &Csc) -> Option<WorkingSetKkt> {
        let (nv, nrows) = (p.n, a.m);
        let dim = nv + nrows;
        // A's entries by row, each row's sorted by column.
        let mut by_row: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nrows];
        for col in 0..a.n {
            for pos in a.colptr[col]..a.colptr[col + 1] {
                by_row[a.rowval[pos]].push((col, pos));
            }
        }
        let mut colptr = Vec::with_capacity(dim + 1);
        let mut rowval = Vec::new();
        let mut src = Vec::new();
        colptr.push(0);
        for col in 0..nv {
            for pos in p.colptr[col]..p.colptr[col + 1] {
                rowval.push(p.rowval[pos]);
                src.push(Src::P(pos));
            }
            colptr.push(rowval.len());
        }
        for (r, entries) in by_row.iter().enumerate() {
            for &(col, pos) in entries {
                rowval.push(col);
                src.push(Src::A(pos, r));
            }
            rowval.push(nv + r);
            src.push(Src::Diag(r));
            colptr.push(rowval.len());
        }
        let sym = SymbolicSparseColMatRef::new_checked(dim, dim, &colptr, None, &rowval);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Upper,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .ok()?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let mut signs = vec![1i8; dim];
        for s in signs.iter_mut().skip(nv) {
            *s = -1;
        }
        Some(WorkingSetKkt {
            nv,
            nrows,
            l_values: vec![0.0; symbolic.len_val()],
            vals: vec![0.0; rowval.len()],
            colptr,
            rowval,
            src,
            signs,
            symbolic,
            buffer: MemBuffer::new(req),
            rhs: vec![0.0; dim],
            sol: vec![0.0; dim],
            res: vec![0.0; dim],
            mag: vec![0.0; dim],
            eps: EPS,
            x: vec![0.0; nv],
            z: vec![0.0; nrows],
        })
    }

    /// The equality-constrained QP on `working` as it is, without the
    /// optimality test: the step and the multipliers (zero outside `W`,
    /// whatever their signs) in [`WorkingSetKkt::x`] and
    /// [`WorkingSetKkt::z`]. A second-order correction is this QP on the
    /// working set of the QP it corrects (Nocedal & Wright §18.3): only the
    /// constants differ.
    pub fn solve_as_is(&mut self, qp: QpRef, working: &[bool]) -> Result<(), Singular> {
        self.solve_equality(qp, working)?;
        let (x, z) = self.sol.split_at(self.nv);
        self.x.copy_from_slice(x);
        for (zo, (zi, &w)) in self.z.iter_mut().zip(z.iter().zip(working)) {
            *zo = if w { *zi } else { 0.0 };
        }
        Ok(())
    }

    /// Factors the KKT matrix of `working` and solves it, refined against
    /// the ε = 0 system; the solution is left in `sol`. `Singular` if the
    /// factorisation fails or the refinement does not converge.
    fn solve_equality(&mut self, qp: QpRef, working: &[bool]) -> Result<(), Singular> {
        let (p, a, q, b) = (qp.p, qp.a, qp.q, qp.b);
        for eps in [EPS, EPS_RETRY] {
            if self.factor(p, a, working, eps).is_err() {
                continue;
            }
            let nv = self.nv;
            for i in 0..nv {
                self.rhs[i] = -q[i];
            }
            for r in 0..self.nrows {
                self.rhs[nv + r] = if working[r] { b[r] } else { 0.0 };
            }
            if self.refined_solve(working).is_ok() {
                return Ok(());
            }
        }
        Err(Singular)
    }

    /// Numeric LDLᵀ factorisation of the KKT matrix of `working`, with
    /// `−eps` on the working rows' diagonal, into the preallocated storage,
    /// where it stays until the next one.
    fn factor(&mut self, p: &Csc, a: &Csc, working: &[bool], eps: f64) -> Result<(), Singular> {
        self.eps = eps;
        for (v, s) in self.vals.iter_mut().zip(&self.src) {
            *v = match *s {
                Src::P(pos) => p.nzval[pos],
                Src::A(pos, r) if working[r] => a.nzval[pos],
                Src::A(..) => 0.0,
                Src::Diag(r) if working[r] => -eps,
                Src::Diag(_) => -1.0,
            };
        }
        let dim = self.nv + self.nrows;
        let sym = SymbolicSparseColMatRef::new_checked(dim, dim, &self.colptr, None, &self.rowval);
        let mat = SparseColMatRef::new(sym, &self.vals);
        let reg = LdltRegularization {
            dynamic_regularization_signs: Some(&self.signs),
            dynamic_regularization_delta: DYN_DELTA,
            dynamic_regularization_epsilon: DYN_EPS,
        };
        self.symbolic
            .factorize_numeric_ldlt::<f64>(
                &mut self.l_values,
                mat,
                Side::Upper,
                reg,
                Par::Seq,
                MemStack::new(&mut self.buffer),
                Default::default(),
            )
            .map(|_| ())
            .map_err(|_| Singular)
    }

    /// `v ← K⁻¹ v` by the last factorisation ([`WorkingSetKkt::factor`]),
    /// without refinement (`v` has length `nv + nrows` and is zero on the
    /// rows outside the factored working set). The static ε of the
    /// working rows perturbs the result by O(ε) relative: a search
    /// direction's accuracy, not a solution's. `Singular` if it is not
    /// finite.
    pub fn solve_in_place(&mut self, v: &mut [f64]) -> Result<(), Singular> {
        let ldlt = LdltRef::new(&self.symbolic, &self.l_values);
        let dim = v.len();
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(v, dim, 1),
            Par::Seq,
            MemStack::new(&mut self.buffer),
        );
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(Singular)
        }
    }

    /// The solution `[x; z]` of the last solve on a working set (as
    /// [`WorkingSetKkt::solve`] left it, before its optimality test).
    pub fn last_solution(&self) -> &[f64] {
        &self.sol
    }

    /// `sol = K⁻¹ rhs` by the last factorisation, refined against K₀.
    fn refined_solve(&mut self, working: &[bool]) -> Result<(), Singular> {
        let nv = self.nv;
        let dim = nv + self.nrows;
        let ldlt = LdltRef::new(&self.symbolic, &self.l_values);
        // Solve, then refine against K₀.
        self.sol.copy_from_slice(&self.rhs);
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.sol, dim, 1),
            Par::Seq,
            MemStack::new(&mut self.buffer),
        );
        // Converged when each block's residual (stationarity rows,
        // constraint rows) is at round-off level against that block's
        // largest term, max_i (|K₀||x| + |rhs|)_i, as Clarabel's
        // residuals are relative to their largest terms. (One scale for
        // both blocks would let a large `b` excuse stationarity residuals;
        // a scale of ‖q‖∞ alone is below the round-off of large entries of
        // P such as ρ·J_AᵀJ_A; a componentwise test fails rows whose terms
        // all vanish.)
        let mut converged = false;
        // The relative residuals of the last `GAIN_SPAN` steps.
        let mut last = [f64::INFINITY; GAIN_SPAN];
        for step in 0..MAX_REFINE {
            let (res, mag) = (&mut self.res, &mut self.mag);
            multiply(
                (&self.colptr, &self.rowval, &self.vals),
                nv,
                (working, self.eps),
                &self.sol,
                res,
                mag,
            );
            let (mut rx, mut sx, mut rc, mut sc) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for (i, ((r, h), m)) in res.iter_mut().zip(&self.rhs).zip(mag.iter()).enumerate() {
                *r = h - *r;
                if i < nv {
                    rx = rx.max(r.abs());
                    sx = sx.max(m + h.abs());
                } else {
                    rc = rc.max(r.abs());
                    sc = sc.max(m + h.abs());
                }
            }
            // (f64::max drops NaN, so the solution itself is tested.)
            if self.sol.iter().any(|v| !v.is_finite()) || !(rx.is_finite() && rc.is_finite()) {
                return Err(Singular);
            }
            // At least one step: the first solve's error from ε is of the
            // order of the tolerance.
            if rx <= REFINE_TOL * sx && rc <= REFINE_TOL * sc && step > 0 {
                converged = true;
                break;
            }
            let rel = (rx / sx).max(rc / sc);
            if step > GAIN_SPAN && rel * MIN_GAIN > last[step % GAIN_SPAN] {
                break;
            }
            last[step % GAIN_SPAN] = rel;
            ldlt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(res, dim, 1),
                Par::Seq,
                MemStack::new(&mut self.buffer),
            );
            for (s, r) in self.sol.iter_mut().zip(res.iter()) {
                *s += r;
            }
        }
        if converged {
            Ok(())
        } else {
            Err(Singular)
        }
    }

    /// Solves the QP `min ½dᵀPd + qᵀd, A d + s = b, s ∈ {0}^n_zero × R₊`
    /// on the working set (`working[r]`; rows below `n_zero` must be in
    /// it). If optimal, the step and the multipliers (zero outside `W`) are
    /// in [`WorkingSetKkt::x`] and [`WorkingSetKkt::z`]; otherwise the rows
    /// that violate optimality change sides in `working`, the update of the
    /// primal-dual active-set method (Hintermüller, Ito & Kunisch 2003).
    pub fn solve(&mut self, qp: QpRef, working: &mut [bool]) -> Result<Outcome, Singular> {
        self.solve_equality(qp, working)?;
        let (a, q, b, n_zero) = (qp.a, qp.q, qp.b, qp.n_zero);
        let nv = self.nv;
        // Optimality on the rows: feasibility outside W, signs on W.
        let (x, z) = self.sol.split_at(nv);
        let zmin = dual_floor(q);
        let ax = &mut self.mag[..self.nrows];
        ax.iter_mut().for_each(|v| *v = 0.0);
        for col in 0..a.n {
            for pos in a.colptr[col]..a.colptr[col + 1] {
                ax[a.rowval[pos]] += a.nzval[pos] * x[col];
            }
        }
        let mut flipped = 0;
        for r in n_zero..self.nrows {
            let flip = if working[r] {
                z[r] < zmin
            } else {
                relative_violation(ax[r], b[r]) > FEAS_TOL
            };
            if flip {
                working[r] = !working[r];
                flipped += 1;
            }
        }
        if flipped > 0 {
            return Ok(Outcome::Flipped(flipped));
        }
        store_solution((&mut self.x, &mut self.z), x, z, working, n_zero);
        Ok(Outcome::Optimal)
    }
}

/// The smallest multiplier an inequality row of `W` may have in the
/// optimality test: `−DUAL_TOL·max(1, ‖q‖∞)`.
pub(crate) fn dual_floor(q: &[f64]) -> f64 {
    -DUAL_TOL * q.iter().fold(1.0f64, |m, v| m.max(v.abs()))
}

/// By how much a row's `a_rᵀx` (`ax`) exceeds its side `b`, relative to
/// `1 + |b|`: a row outside `W` fails the optimality test above
/// [`FEAS_TOL`].
pub(crate) fn relative_violation(ax: f64, b: f64) -> f64 {
    (ax - b) / (1.0 + b.abs())
}

/// Stores an optimal `(x, z)` on `working` into `(x_out, z_out)`: the
/// multipliers outside `W` are zero, those of its inequality rows at least
/// zero (the test allows [`dual_floor`]), the equality rows' keep their
/// sign.
pub(crate) fn store_solution(
    (x_out, z_out): (&mut [f64], &mut [f64]),
    x: &[f64],
    z: &[f64],
    working: &[bool],
    n_zero: usize,
) {
    x_out.copy_from_slice(x);
    for (r, (zo, (zi, &w))) in z_out.iter_mut().zip(z.iter().zip(working)).enumerate() {
        *zo = match (w, r < n_zero) {
            (false, _) => 0.0,
            (true, true) => *zi,
            (true, false) => zi.max(0.0),
        };
    }
}

/// `out = K₀ v` and `mag = |K₀| |v|`, with `K₀` the KKT matrix (upper CSC
/// `colptr`, `rowval`, `vals`) without the static ε of the working rows
/// (`(working, ε)`).
fn multiply(
    (colptr, rowval, vals): (&[usize], &[usize], &[f64]),
    nv: usize,
    (working, eps): (&[bool], f64),
    v: &[f64],
    out: &mut [f64],
    mag: &mut [f64],
) {
    out.iter_mut().for_each(|o| *o = 0.0);
    mag.iter_mut().for_each(|o| *o = 0.0);
    for col in 0..colptr.len() - 1 {
        for k in colptr[col]..colptr[col + 1] {
            let (row, val) = (rowval[k], vals[k]);
            out[row] += val * v[col];
            mag[row] += (val * v[col]).abs();
            if row != col {
                out[col] += val * v[row];
                mag[col] += (val * v[row]).abs();
            }
        }
    }
    for (r, &w) in working.iter().enumerate() {
        if w {
            let e = eps * v[nv + r];
            out[nv + r] += e;
            mag[nv + r] -= e.abs();
        }
    }
}

/// Primal-dual working-set rounds tried before Clarabel on the elastic QP,
/// where the dual active-set method does not apply (each one sparse LDLᵀ).
const WORKING_SET_ROUNDS: usize = 6;

/// The working-set method on the QPs of one pattern: the rows active at the
/// previous solution and the KKT solver of the pattern.
pub(crate) struct WorkingSetQp {
    /// Rows active at the last solution: the next solve's working set.
    pub working: Option<Vec<bool>>,
    /// The KKT solver, built on first use (`None` inside if its symbolic
    /// analysis failed).
    kkt: Option<Option<WorkingSetKkt>>,
}

impl WorkingSetQp {
    pub fn new() -> WorkingSetQp {
        WorkingSetQp {
            working: None,
            kkt: None,
        }
    }

    /// Whether there is a working set (a previous solution) and the KKT
    /// solver, built here on first use (its symbolic analysis may fail).
    pub fn ready(&mut self, qp: &ConicQp) -> bool {
        if self.working.is_none() {
            return false;
        }
        self.kkt
            .get_or_insert_with(|| WorkingSetKkt::new(&qp.p, &qp.a))
            .is_some()
    }

    /// Whether the KKT solver has been built.
    pub fn has_kkt(&self) -> bool {
        matches!(self.kkt, Some(Some(_)))
    }

    /// The equality-constrained QP on the working set as it is (no flips,
    /// no optimality test; the working set is kept): a second-order
    /// correction's step ([`WorkingSetKkt::solve_as_is`]). `false` if there
    /// is no working set or its KKT matrix is singular.
    pub fn solve_as_is(&mut self, qp: &ConicQp) -> bool {
        if !self.ready(qp) {
            return false;
        }
        let (Some(Some(kkt)), Some(working)) = (self.kkt.as_mut(), self.working.as_ref()) else {
            return false;
        };
        kkt.solve_as_is(qp.data(), working).is_ok()
    }
}

impl QpSolver for WorkingSetQp {
    /// The QP solved from the working set: `Solved` when that gave its
    /// solution (the working set updated), `Failed` when another method has
    /// to solve it. With `P` positive definite (no elastic slacks): one
    /// primal-dual round, then, if rows have to change sides, the dual
    /// active-set method from the same working set (dual_active_set.rs) on
    /// the round's factorisation. In the elastic form (`P` only
    /// semidefinite): up to [`WORKING_SET_ROUNDS`] primal-dual rounds.
    fn solve(&mut self, qp: &ConicQp) -> QpStatus {
        if !self.ready(qp) {
            return QpStatus::Failed;
        }
        let (Some(Some(kkt)), Some(working)) = (self.kkt.as_mut(), self.working.as_mut()) else {
            return QpStatus::Failed;
        };
        let data = qp.data();
        let solved = if qp.positive_definite() {
            let start = working.to_vec();
            match kkt.solve(data, working) {
                Ok(Outcome::Optimal) => true,
                outcome => {
                    let factored = matches!(outcome, Ok(Outcome::Flipped(_)));
                    working.copy_from_slice(&start);
                    dual_active_set::solve(kkt, data, working, factored)
                }
            }
        } else {
            (0..WORKING_SET_ROUNDS)
                .map(|_| kkt.solve(data, working))
                .find(|o| !matches!(o, Ok(Outcome::Flipped(_))))
                .is_some_and(|o| matches!(o, Ok(Outcome::Optimal)))
        };
        if solved {
            QpStatus::Solved
        } else {
            QpStatus::Failed
        }
    }

    fn solution(&self) -> (&[f64], &[f64]) {
        match self.kkt.as_ref() {
            Some(Some(k)) => (&k.x, &k.z),
            _ => (&[], &[]),
        }
    }

    fn iterations(&self) -> usize {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `min ½(x₀² + x₁²) − x₀ − x₁` with `x₀ + x₁ = 1` (zero cone) and
    /// `x₀ ≤ 0.2` (nonnegative row `0.2 − x₀ ≥ 0`). By hand (Lagrange):
    /// with the bound active, x = (0.2, 0.8); the equality's multiplier
    /// from the second stationarity row is `1 − x₁ = 0.2`, and the bound's
    /// from the first, `1 − x₀ − 0.2 = 0.6`.
    fn problem() -> (Csc, Csc, Vec<f64>, Vec<f64>) {
        let p = Csc::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
        // Rows: 0: x₀ + x₁ = 1; 1: x₀ + s = 0.2.
        let a = Csc::new(2, 2, vec![0, 2, 3], vec![0, 1, 0], vec![1.0, 1.0, 1.0]);
        (p, a, vec![-1.0, -1.0], vec![1.0, 0.2])
    }

    #[test]
    fn right_working_set_gives_the_hand_solution() {
        // Tolerance 1e-12: the refinement's target on an exact system.
        let (p, a, q, b) = problem();
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let mut w = [true, true];
        assert_eq!(
            k.solve(QpRef::new(&p, &a, &q, &b, 1), &mut w),
            Ok(Outcome::Optimal)
        );
        for (got, want) in k.x.iter().zip([0.2, 0.8]) {
            assert!((got - want).abs() < 1e-12, "{:?}", k.x);
        }
        for (got, want) in k.z.iter().zip([0.2, 0.6]) {
            assert!((got - want).abs() < 1e-12, "{:?}", k.z);
        }
    }

    #[test]
    fn wrong_working_sets_flip_to_the_right_one() {
        let (p, a, q, b) = problem();
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        // Without the bound the minimiser x = (0.5, 0.5) violates it: it
        // joins, and the next solve is the hand solution.
        let mut w = [true, false];
        assert_eq!(
            k.solve(QpRef::new(&p, &a, &q, &b, 1), &mut w),
            Ok(Outcome::Flipped(1))
        );
        assert_eq!(w, [true, true]);
        assert_eq!(
            k.solve(QpRef::new(&p, &a, &q, &b, 1), &mut w),
            Ok(Outcome::Optimal)
        );
        assert!((k.x[0] - 0.2).abs() < 1e-12);
        // With the bound at 0.9 instead, holding it active gives x = (0.9,
        // 0.1), equality multiplier 0.9 and bound multiplier
        // 1 − 0.9 − 0.9 = −0.8 < 0: it leaves, and the hand solution
        // (0.5, 0.5) follows with a zero bound multiplier.
        let b = vec![1.0, 0.9];
        assert_eq!(
            k.solve(QpRef::new(&p, &a, &q, &b, 1), &mut w),
            Ok(Outcome::Flipped(1))
        );
        assert_eq!(w, [true, false]);
        assert_eq!(
            k.solve(QpRef::new(&p, &a, &q, &b, 1), &mut w),
            Ok(Outcome::Optimal)
        );
        assert!(
            (k.x[0] - 0.5).abs() < 1e-12 && k.z[1] == 0.0,
            "{:?} {:?}",
            k.x,
            k.z
        );
    }

    #[test]
    fn as_is_keeps_a_non_optimal_working_set() {
        // The bound at 0.9 held active (the second case above): by hand
        // x = (0.9, 0.1), multipliers 0.9 (equality) and −0.8 (bound), kept
        // with its wrong sign, and the working set unchanged. Tolerance
        // 1e-12 (the refinement's target).
        let (p, a, q, _) = problem();
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let w = [true, true];
        assert_eq!(
            k.solve_as_is(QpRef::new(&p, &a, &q, &[1.0, 0.9], 0), &w),
            Ok(())
        );
        for (got, want) in k.x.iter().zip([0.9, 0.1]) {
            assert!((got - want).abs() < 1e-12, "{:?}", k.x);
        }
        for (got, want) in k.z.iter().zip([0.9, -0.8]) {
            assert!((got - want).abs() < 1e-12, "{:?}", k.z);
        }
        // Inconsistent rows stay singular (x₀ + x₁ = 1 and = 2).
        let a2 = Csc::new(2, 2, vec![0, 2, 4], vec![0, 1, 0, 1], vec![1.0; 4]);
        let mut k2 = WorkingSetKkt::new(&p, &a2).unwrap();
        let r = k2.solve_as_is(
            QpRef::new(&p, &a2, &[0.0, 0.0], &[1.0, 2.0], 0),
            &[true, true],
        );
        assert_eq!(r, Err(Singular));
    }

    #[test]
    fn dependent_working_rows_are_singular() {
        // x₀ + x₁ = 1 and x₀ + x₁ = 2: no solution.
        let p = Csc::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
        let a = Csc::new(2, 2, vec![0, 2, 4], vec![0, 1, 0, 1], vec![1.0; 4]);
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let r = k.solve(
            QpRef::new(&p, &a, &[0.0, 0.0], &[1.0, 2.0], 2),
            &mut [true, true],
        );
        assert_eq!(r, Err(Singular));
        // So is a non-finite solution (a NaN in q) ...
        let r = k.solve(
            QpRef::new(&p, &a, &[f64::NAN, 0.0], &[1.0, 2.0], 1),
            &mut [true, false],
        );
        assert_eq!(r, Err(Singular));
        // ... and the same solver serves the next QP (its work vectors
        // survive the early returns): with the second row an inequality
        // x₀ + x₁ ≤ 2 left out, min ½‖x‖² on x₀ + x₁ = 1 is (0.5, 0.5) by
        // symmetry.
        let mut w = [true, false];
        let r = k.solve(QpRef::new(&p, &a, &[0.0, 0.0], &[1.0, 2.0], 1), &mut w);
        assert_eq!(r, Ok(Outcome::Optimal));
        assert!((k.x[0] - 0.5).abs() < 1e-12 && (k.x[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn nearly_dependent_consistent_rows_are_solved() {
        // x₀ + x₁ = 1 and x₀ + (1 + δ) x₁ = 1 + δ/2 hold at x = (0.5, 0.5)
        // only: the solution of min ½‖x‖² on them, by hand. With δ small the
        // rows are nearly dependent (smallest singular value ≈ δ/2), the
        // multipliers grow like 1/δ, and the refinement against the static
        // ε = 1e-10 converges slowly and not monotonically; it must still
        // reach its tolerance. Tolerance on x: each block's residual is at
        // most 1e-12 of its largest term (≈ 2 for the rows, ≈ 2/δ for
        // stationarity), and an error along the nearly dependent direction
        // moves x by that over δ/2: a few times 1e-12/δ, so 1e-11/δ.
        for delta in [1e-4, 1.2e-5, 1e-6] {
            let p = Csc::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
            let a = Csc::new(
                2,
                2,
                vec![0, 2, 4],
                vec![0, 1, 0, 1],
                vec![1.0, 1.0, 1.0, 1.0 + delta],
            );
            let mut k = WorkingSetKkt::new(&p, &a).unwrap();
            let b = [1.0, 1.0 + 0.5 * delta];
            let r = k.solve(QpRef::new(&p, &a, &[0.0, 0.0], &b, 2), &mut [true, true]);
            assert_eq!(r, Ok(Outcome::Optimal), "delta {delta}");
            for x in &k.x {
                assert!((x - 0.5).abs() < 1e-11 / delta, "delta {delta}: {:?}", k.x);
            }
        }
    }
}
