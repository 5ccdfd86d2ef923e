//! The QP subproblem of SQP, in the conic form that every QP method reads:
//!
//! ```text
//! minimise ½ dᵀHd + gᵀd [+ ρ Σ slacks]
//! subject to gl <= c + J d [+ p − q] <= gu,  xl <= x + d <= xu  [p, q >= 0]
//! ```
//!
//! Equalities (and fixed variables) become zero-cone rows, every finite
//! inequality side and variable bound a nonnegative-cone row; infinite
//! bounds have no row. The bracketed terms are the *elastic* form (SNOPT's
//! elastic mode, Gill, Murray & Saunders 2005; Nocedal & Wright §18.2
//! eq. 18.12): each constraint gets the slacks it needs (`p` to raise `c`,
//! `q` to lower it) penalised by `ρ`, so the QP is always feasible.
//!
//! Two methods stand behind the [`QpSolver`] trait: Clarabel's interior
//! point (`clarabel_qp.rs`, the only file that imports clarabel) and the
//! working-set method on one sparse LDLᵀ (`working_set.rs`, with the dual
//! active-set method of `dual_active_set.rs`). [`Qp`] holds the data on a
//! fixed pattern, updated in place every iteration, and chooses between
//! them.

mod clarabel_qp;
mod csc;
mod dual_active_set;
mod working_set;

use std::sync::atomic::Ordering;

use clarabel_qp::{ClarabelOptions, ClarabelQp};
use csc::Csc;
use working_set::WorkingSetQp;

/// The problem side of a QP family (scaled problem): sizes, the Jacobian
/// pattern and the bounds, shared by every Hessian pattern.
pub(crate) struct QpData<'a> {
    pub n: usize,
    pub m: usize,
    pub jac_rows: &'a [usize],
    pub jac_cols: &'a [usize],
    pub xl: &'a [f64],
    pub xu: &'a [f64],
    pub gl: &'a [f64],
    pub gu: &'a [f64],
}

/// Fixed data of the QP family: the problem side and the patterns of `P`.
pub(crate) struct QpPattern<'a> {
    pub data: &'a QpData<'a>,
    /// Hessian pattern (either triangle; mapped to the upper one).
    pub hess_rows: &'a [usize],
    pub hess_cols: &'a [usize],
    /// Further upper-triangle entries `(row <= col)` of `P`.
    pub extra_p: &'a [(usize, usize)],
}

impl<'a> QpData<'a> {
    /// The QP pattern of a Hessian pattern plus further `P` entries.
    pub fn pattern(
        &'a self,
        hess_rows: &'a [usize],
        hess_cols: &'a [usize],
        extra_p: &'a [(usize, usize)],
    ) -> QpPattern<'a> {
        QpPattern {
            data: self,
            hess_rows,
            hess_cols,
            extra_p,
        }
    }
}

/// What a row of `A d + s = b` stands for.
#[derive(Clone, Copy)]
enum Row {
    ConEq(usize),
    ConUp(usize),
    ConLo(usize),
    VarFix(usize),
    VarUp(usize),
    VarLo(usize),
    SlackNonneg,
}

/// Outcome of one QP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum QpStatus {
    Solved,
    Infeasible,
    Failed,
}

/// The QP in conic form: `min ½xᵀPx + qᵀx` subject to `Ax + s = b`, with
/// `s` in the zero cone for the first `n_zero` rows and nonnegative for the
/// rest; `P` upper triangular. `n` of its variables are the step's (the
/// others elastic slacks).
pub(crate) struct ConicQp {
    pub p: Csc,
    pub a: Csc,
    pub q: Vec<f64>,
    pub b: Vec<f64>,
    pub n_zero: usize,
    pub n: usize,
}

/// The conic QP's data, borrowed: what the working-set methods read.
#[derive(Clone, Copy)]
pub(crate) struct QpRef<'a> {
    pub p: &'a Csc,
    pub a: &'a Csc,
    pub q: &'a [f64],
    pub b: &'a [f64],
    pub n_zero: usize,
}

impl<'a> QpRef<'a> {
    pub fn new(p: &'a Csc, a: &'a Csc, q: &'a [f64], b: &'a [f64], n_zero: usize) -> Self {
        QpRef { p, a, q, b, n_zero }
    }
}

impl ConicQp {
    /// The data, borrowed.
    pub fn data(&self) -> QpRef<'_> {
        QpRef::new(&self.p, &self.a, &self.q, &self.b, self.n_zero)
    }

    /// Whether `P` covers every variable with curvature (no elastic
    /// slacks), so that the working-set KKT matrix is quasi-definite.
    pub fn positive_definite(&self) -> bool {
        self.p.n == self.n
    }
}

/// A method for the conic QP.
pub(crate) trait QpSolver {
    /// Solves `qp` from its current data.
    fn solve(&mut self, qp: &ConicQp) -> QpStatus;
    /// Primal `x` and dual `z` of the last solve (conic variables and rows).
    fn solution(&self) -> (&[f64], &[f64]);
    /// Iterations of the last solve (0 for a direct solve).
    fn iterations(&self) -> usize;
}

/// One QP family with fixed pattern; outputs are left in the public buffers.
pub(crate) struct Qp {
    n: usize,
    cq: ConicQp,
    hess_pos: Vec<usize>,
    diag_pos: Vec<usize>,
    /// (jacobian triplet, nz position in A, sign)
    jac_targets: Vec<(usize, usize, f64)>,
    rows: Vec<Row>,
    xl: Vec<f64>,
    xu: Vec<f64>,
    gl: Vec<f64>,
    gu: Vec<f64>,
    clarabel: ClarabelQp,
    ws: WorkingSetQp,
    /// Largest elastic slack of the last solution.
    max_slack: f64,
    /// Step `d`.
    pub d: Vec<f64>,
    /// Constraint multipliers.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers.
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers.
    pub z_upper: Vec<f64>,
    /// Interior-point iterations of the last solve.
    pub iterations: usize,
    /// `true` when the last solve had to build the Clarabel problem.
    pub rebuilt: bool,
    /// `true` when the last solve was the working-set one
    /// ([`Qp::solve_on_working_set`]).
    pub on_working_set: bool,
    /// Clarabel's status of the last solve, for messages.
    pub last_status: String,
    /// Whether the last working-set attempt gave the QP's solution.
    pub working_set_solved_last: bool,
}

fn fixed(lo: f64, hi: f64) -> bool {
    lo == hi && lo.is_finite()
}

/// The rows of the conic form: zero cone first (equalities, fixed
/// variables), then the nonnegative cone (finite inequality sides and
/// bounds, then one row per elastic slack); with the number of zero-cone
/// rows and the elastic slacks `(constraint, sign)`: `p` (+1, raises `c`)
/// where a lower side exists, `q` (−1) where an upper side exists.
fn conic_rows(d: &QpData, elastic: bool) -> (Vec<Row>, usize, Vec<(usize, f64)>) {
    let (n, m) = (d.n, d.m);
    let mut rows = Vec::new();
    for j in 0..m {
        if fixed(d.gl[j], d.gu[j]) {
            rows.push(Row::ConEq(j));
        }
    }
    for i in 0..n {
        if fixed(d.xl[i], d.xu[i]) {
            rows.push(Row::VarFix(i));
        }
    }
    let n_zero = rows.len();
    for j in 0..m {
        if !fixed(d.gl[j], d.gu[j]) {
            if d.gu[j] < f64::INFINITY {
                rows.push(Row::ConUp(j));
            }
            if d.gl[j] > f64::NEG_INFINITY {
                rows.push(Row::ConLo(j));
            }
        }
    }
    for i in 0..n {
        if !fixed(d.xl[i], d.xu[i]) {
            if d.xu[i] < f64::INFINITY {
                rows.push(Row::VarUp(i));
            }
            if d.xl[i] > f64::NEG_INFINITY {
                rows.push(Row::VarLo(i));
            }
        }
    }
    let mut slacks = Vec::new();
    if elastic {
        for j in 0..m {
            if d.gl[j] > f64::NEG_INFINITY {
                slacks.push((j, 1.0));
            }
            if d.gu[j] < f64::INFINITY {
                slacks.push((j, -1.0));
            }
        }
        for _ in 0..slacks.len() {
            rows.push(Row::SlackNonneg);
        }
    }
    (rows, n_zero, slacks)
}

/// The pattern of `A` (Jacobian entries zero until
/// [`Qp::set_jacobian`]), with the Jacobian's targets `(triplet, position
/// in A, sign)`.
fn assemble_a(
    d: &QpData,
    rows: &[Row],
    slacks: &[(usize, f64)],
) -> (Csc, Vec<(usize, usize, f64)>) {
    let (n, m, n_rows) = (d.n, d.m, rows.len());
    let nv = n + slacks.len();
    // Rows of each constraint / variable, for assembling A.
    let mut con_rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    let mut entries: Vec<(usize, usize, Option<usize>, f64)> = Vec::new(); // (col,row,jac k,val)
    let mut slack_row = n_rows - slacks.len();
    for (r, row) in rows.iter().enumerate() {
        match *row {
            Row::ConEq(j) | Row::ConUp(j) => con_rows[j].push((r, 1.0)),
            Row::ConLo(j) => con_rows[j].push((r, -1.0)),
            Row::VarFix(i) | Row::VarUp(i) => entries.push((i, r, None, 1.0)),
            Row::VarLo(i) => entries.push((i, r, None, -1.0)),
            Row::SlackNonneg => {}
        }
    }
    for (k, (&j, &i)) in d.jac_rows.iter().zip(d.jac_cols).enumerate() {
        for &(r, s) in &con_rows[j] {
            entries.push((i, r, Some(k), s));
        }
    }
    for (s, &(j, sign)) in slacks.iter().enumerate() {
        let col = n + s;
        for &(r, rs) in &con_rows[j] {
            entries.push((col, r, None, rs * sign));
        }
        entries.push((col, slack_row, None, -1.0));
        slack_row += 1;
    }
    entries.sort_by_key(|e| (e.0, e.1));
    let mut colptr = vec![0usize; nv + 1];
    let mut rowval = Vec::with_capacity(entries.len());
    let mut nzval = Vec::with_capacity(entries.len());
    let mut jac_targets = Vec::new();
    let mut last: Option<(usize, usize)> = None;
    for &(col, row, k, val) in &entries {
        if last != Some((col, row)) {
            rowval.push(row);
            nzval.push(if k.is_some() { 0.0 } else { val });
            colptr[col + 1] += 1;
            last = Some((col, row));
        }
        if let Some(k) = k {
            jac_targets.push((k, rowval.len() - 1, val));
        }
    }
    for c in 0..nv {
        colptr[c + 1] += colptr[c];
    }
    (Csc::new(n_rows, nv, colptr, rowval, nzval), jac_targets)
}

/// The pattern of `P` (`nv` columns): the upper triangle of the Hessian
/// pattern plus the full diagonal of the step's variables and the extra
/// entries; with the position of each Hessian entry and of each diagonal
/// entry in its values.
fn assemble_p(pat: &QpPattern, nv: usize) -> (Csc, Vec<usize>, Vec<usize>) {
    let n = pat.data.n;
    let mut pent: Vec<(usize, usize, Option<usize>)> = Vec::new(); // (col,row,k)
    for i in 0..n {
        pent.push((i, i, None));
    }
    for (k, (&r, &c)) in pat.hess_rows.iter().zip(pat.hess_cols).enumerate() {
        pent.push((r.max(c), r.min(c), Some(k)));
    }
    for &(r, c) in pat.extra_p {
        pent.push((r.max(c), r.min(c), None));
    }
    pent.sort_by_key(|e| (e.0, e.1));
    let mut pcolptr = vec![0usize; nv + 1];
    let mut prowval = Vec::new();
    let mut hess_pos = vec![0usize; pat.hess_rows.len()];
    let mut diag_pos = vec![0usize; n];
    let mut last: Option<(usize, usize)> = None;
    for &(col, row, k) in &pent {
        if last != Some((col, row)) {
            prowval.push(row);
            pcolptr[col + 1] += 1;
            last = Some((col, row));
        }
        let pos = prowval.len() - 1;
        match k {
            Some(k) => hess_pos[k] = pos,
            None if row == col => diag_pos[col] = pos,
            None => {}
        }
    }
    for c in 0..nv {
        pcolptr[c + 1] += pcolptr[c];
    }
    let pnnz = prowval.len();
    (
        Csc::new(nv, nv, pcolptr, prowval, vec![0.0; pnnz]),
        hess_pos,
        diag_pos,
    )
}

impl Qp {
    /// Builds the patterns (no Clarabel call yet). `elastic` adds slacks.
    /// `refine` enables Clarabel's iterative refinement of each KKT solve,
    /// `equilibrate` its Ruiz equilibration.
    pub fn new(
        pat: &QpPattern,
        elastic: bool,
        max_iter: u32,
        tol: f64,
        refine: bool,
        equilibrate: bool,
    ) -> Qp {
        let (n, m) = (pat.data.n, pat.data.m);
        let (rows, n_zero, slacks) = conic_rows(pat.data, elastic);
        let n_rows = rows.len();
        let (a, jac_targets) = assemble_a(pat.data, &rows, &slacks);
        let nv = n + slacks.len();
        let (p, hess_pos, diag_pos) = assemble_p(pat, nv);
        let options = ClarabelOptions {
            max_iter,
            tol,
            refine,
            equilibrate,
        };
        let mut q = vec![0.0; nv];
        for v in q.iter_mut().skip(n) {
            *v = 1.0;
        }
        Qp {
            n,
            cq: ConicQp {
                p,
                a,
                q,
                b: vec![0.0; n_rows],
                n_zero,
                n,
            },
            hess_pos,
            diag_pos,
            jac_targets,
            rows,
            xl: pat.data.xl.to_vec(),
            xu: pat.data.xu.to_vec(),
            gl: pat.data.gl.to_vec(),
            gu: pat.data.gu.to_vec(),
            clarabel: ClarabelQp::new(n_zero, n_rows, &options),
            ws: WorkingSetQp::new(),
            max_slack: 0.0,
            d: vec![0.0; n],
            lambda: vec![0.0; m],
            z_lower: vec![0.0; n],
            z_upper: vec![0.0; n],
            iterations: 0,
            rebuilt: false,
            on_working_set: false,
            last_status: String::new(),
            working_set_solved_last: false,
        }
    }

    /// Sets `P = H + δI` from Hessian values in the pattern order.
    pub fn set_hessian(&mut self, hess: &[f64], delta: f64) {
        self.cq.p.nzval.iter_mut().for_each(|v| *v = 0.0);
        for (k, &pos) in self.hess_pos.iter().enumerate() {
            self.cq.p.nzval[pos] += hess[k];
        }
        for &pos in &self.diag_pos {
            self.cq.p.nzval[pos] += delta;
        }
    }

    /// Sets the linear term `g` (and the elastic penalty `rho` on slacks).
    pub fn set_gradient(&mut self, g: &[f64], rho: f64) {
        self.cq.q[..self.n].copy_from_slice(g);
        for v in self.cq.q[self.n..].iter_mut() {
            *v = rho;
        }
    }

    /// Sets the Jacobian values (pattern order).
    pub fn set_jacobian(&mut self, jac: &[f64]) {
        for &(_, pos, _) in &self.jac_targets {
            self.cq.a.nzval[pos] = 0.0;
        }
        for &(k, pos, s) in &self.jac_targets {
            self.cq.a.nzval[pos] += s * jac[k];
        }
    }

    /// Sets the constant parts from constraint values `c` and the point `x`.
    pub fn set_constant(&mut self, c: &[f64], x: &[f64]) {
        for (r, row) in self.rows.iter().enumerate() {
            self.cq.b[r] = match *row {
                Row::ConEq(j) => self.gl[j] - c[j],
                Row::ConUp(j) => self.gu[j] - c[j],
                Row::ConLo(j) => c[j] - self.gl[j],
                Row::VarFix(i) => self.xl[i] - x[i],
                Row::VarUp(i) => self.xu[i] - x[i],
                Row::VarLo(i) => x[i] - self.xl[i],
                Row::SlackNonneg => 0.0,
            };
        }
    }

    /// Drops the Clarabel problem so that the next solve rebuilds it (new
    /// equilibration from the current data).
    pub fn reset(&mut self) {
        self.clarabel.reset();
    }

    /// Solves the QP with the current data, by Clarabel.
    pub fn solve(&mut self) -> QpStatus {
        self.on_working_set = false;
        if !self.prepare_clarabel() {
            return QpStatus::Failed;
        }
        self.clarabel.run();
        self.clarabel_result()
    }

    /// Solves the QP on the last solution's working set (as
    /// [`Qp::solve_on_working_set`]) and by Clarabel at the same time, on
    /// two threads. When the working set gives the solution, Clarabel is
    /// stopped at its next interior-point iteration (its termination
    /// callback); otherwise Clarabel's solution is taken. The result is
    /// the same as trying the working set first and Clarabel after (the
    /// working set is always waited for, so it does not depend on timing),
    /// but working-set rounds that fail cost no wall time.
    pub fn solve_concurrently(&mut self) -> QpStatus {
        if !self.ws.ready(&self.cq) {
            return self.solve();
        }
        self.on_working_set = false;
        if !self.prepare_clarabel() {
            return QpStatus::Failed;
        }
        let (cq, ws, clarabel) = (&self.cq, &mut self.ws, &mut self.clarabel);
        let stop = clarabel.stop_flag();
        let optimal = std::thread::scope(|scope| {
            let rounds = scope.spawn(move || {
                let optimal = ws.solve(cq) == QpStatus::Solved;
                stop.store(optimal, Ordering::Relaxed);
                optimal
            });
            clarabel.run();
            // A panic in the rounds counts as their failure.
            rounds.join().unwrap_or(false)
        });
        self.working_set_solved_last = optimal;
        if optimal {
            self.accept_working_set();
            QpStatus::Solved
        } else {
            self.clarabel_result()
        }
    }

    /// Hands the current data to Clarabel (in place, or by building its
    /// problem); `false` on a setup error, whose text is `last_status`.
    fn prepare_clarabel(&mut self) -> bool {
        let prepared = self.clarabel.prepare(&self.cq);
        self.rebuilt = self.clarabel.rebuilt;
        if !prepared {
            self.last_status = self.clarabel.last_status.clone();
        }
        prepared
    }

    /// The outcome of Clarabel's last run, its solution unpacked and its
    /// active rows kept as the next working set.
    fn clarabel_result(&mut self) -> QpStatus {
        let status = self.clarabel.status();
        self.iterations = self.clarabel.iterations();
        self.last_status = self.clarabel.last_status.clone();
        if status != QpStatus::Solved {
            return status;
        }
        self.ws.working = self.clarabel.active_rows(self.cq.n_zero);
        let (x, z) = self.clarabel.solution();
        let (x, z) = (x.to_vec(), z.to_vec());
        self.unpack(&x, &z);
        status
    }

    /// Tries the QP on the last solution's active rows (working_set.rs):
    /// `true` if that gave the QP's solution (left in the public buffers),
    /// `false` if Clarabel has to solve it. In the elastic form the slacks
    /// have no curvature, so `P` is only semidefinite: the KKT matrix may
    /// then be singular, which the refinement detects, and a solution that
    /// passes the checks is still optimal (the QP is convex).
    pub fn solve_on_working_set(&mut self) -> bool {
        self.on_working_set = false;
        if !self.ws.ready(&self.cq) {
            return false;
        }
        let solved = self.ws.solve(&self.cq) == QpStatus::Solved;
        self.working_set_solved_last = solved;
        if !solved {
            return false;
        }
        self.accept_working_set();
        true
    }

    /// The equality-constrained QP on the last solution's working set as it
    /// is (no flips, no optimality test; the working set is kept): a
    /// second-order correction's step. `false` if there is no working set
    /// or its KKT matrix is singular.
    pub fn solve_as_is_on_working_set(&mut self) -> bool {
        self.on_working_set = false;
        if !self.ws.solve_as_is(&self.cq) {
            return false;
        }
        self.accept_working_set();
        true
    }

    /// Takes the working-set solution as the QP's.
    fn accept_working_set(&mut self) {
        if !self.ws.has_kkt() {
            return;
        }
        let (x, z) = self.ws.solution();
        let (x, z) = (x.to_vec(), z.to_vec());
        self.unpack(&x, &z);
        self.iterations = 0;
        self.on_working_set = true;
        self.last_status = "Solved on the working set".to_string();
    }

    /// The step and the multipliers from a solution `(x, z)` of the
    /// conic form.
    fn unpack(&mut self, x: &[f64], z: &[f64]) {
        self.d.copy_from_slice(&x[..self.n]);
        self.max_slack = x[self.n..].iter().fold(0.0, |a: f64, v| a.max(*v));
        self.lambda.iter_mut().for_each(|v| *v = 0.0);
        self.z_lower.iter_mut().for_each(|v| *v = 0.0);
        self.z_upper.iter_mut().for_each(|v| *v = 0.0);
        for (r, row) in self.rows.iter().enumerate() {
            let z = z[r];
            match *row {
                Row::ConEq(j) | Row::ConUp(j) => self.lambda[j] += z,
                Row::ConLo(j) => self.lambda[j] -= z,
                Row::VarFix(i) => {
                    if z > 0.0 {
                        self.z_upper[i] = z
                    } else {
                        self.z_lower[i] = -z
                    }
                }
                Row::VarUp(i) => self.z_upper[i] = z,
                Row::VarLo(i) => self.z_lower[i] = z,
                Row::SlackNonneg => {}
            }
        }
    }
}

impl Qp {
    /// The upper-triangular CSC pattern and values of `P` over the first `n`
    /// variables: `(colptr, rowval, values)`.
    pub fn p_upper(&self) -> (&[usize], &[usize], &[f64]) {
        let nnz = self.cq.p.colptr[self.n];
        (
            &self.cq.p.colptr[..=self.n],
            &self.cq.p.rowval[..nnz],
            &self.cq.p.nzval[..nnz],
        )
    }

    /// Position of upper entry `(row <= col)` in `P`'s values.
    pub fn p_position(&self, row: usize, col: usize) -> Option<usize> {
        let (s, e) = (self.cq.p.colptr[col], self.cq.p.colptr[col + 1]);
        self.cq.p.rowval[s..e]
            .binary_search(&row)
            .ok()
            .map(|i| s + i)
    }

    /// Positions of the diagonal entries in `P`'s values.
    pub fn diag_positions(&self) -> Vec<usize> {
        self.diag_pos.clone()
    }

    /// `P += scale · v` (`v` on the pattern over the first `n` variables).
    pub fn add_scaled(&mut self, v: &[f64], scale: f64) {
        for (p, a) in self.cq.p.nzval.iter_mut().zip(v) {
            *p += scale * a;
        }
    }

    /// Adds `delta` to the diagonal of `P`.
    pub fn add_diagonal(&mut self, delta: f64) {
        for &pos in &self.diag_pos {
            self.cq.p.nzval[pos] += delta;
        }
    }

    /// Copies `P` (same pattern over the first `n` variables) from `other`.
    pub fn copy_hessian_from(&mut self, other: &Qp) {
        let nnz = other.cq.p.colptr[other.n];
        self.cq.p.nzval[..nnz].copy_from_slice(&other.cq.p.nzval[..nnz]);
    }

    /// Largest elastic slack of the last solve (0 for the plain form).
    pub fn max_slack(&self) -> f64 {
        self.max_slack
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `min ½‖d‖² + gᵀd` with `d₀ + d₁ = 1`, `−10 ≤ d₀ ≤ 2` and
    /// `−10 ≤ d₁ ≤ u₁`.
    fn qp(u1: f64) -> Qp {
        let (jr, jc) = (vec![0, 0], vec![0, 1]);
        let (xl, xu) = (vec![-10.0, -10.0], vec![2.0, u1]);
        let (gl, gu) = (vec![1.0], vec![1.0]);
        let data = QpData {
            n: 2,
            m: 1,
            jac_rows: &jr,
            jac_cols: &jc,
            xl: &xl,
            xu: &xu,
            gl: &gl,
            gu: &gu,
        };
        let mut q = Qp::new(&data.pattern(&[], &[], &[]), false, 50, 1e-10, false, true);
        q.set_hessian(&[], 1.0);
        q.set_jacobian(&[1.0, 1.0]);
        q.set_constant(&[0.0], &[0.0, 0.0]);
        q
    }

    /// The concurrent solve gives what the sequential one gives: the
    /// working set's solution when it is optimal (Clarabel stopped), else
    /// Clarabel's. Reference: the hand solution (Lagrange) for g = (−1, −3)
    /// and u₁ = 0.5: the minimiser on the line, d = (−0.5, 1.5), violates
    /// d₁ ≤ 0.5, so d = (0.5, 0.5); stationarity d + g + λ(1, 1) + z(0, 1)
    /// = 0 gives λ = 0.5 and z = 2. Tolerance 1e-8 for Clarabel's
    /// solutions (its tolerance 1e-10 on these unit-sized data), 1e-12 for
    /// the working set's (refined to 1e-12).
    #[test]
    fn concurrent_solve_matches_the_hand_solution() {
        let mut a = qp(0.5);
        a.set_gradient(&[-1.0, -3.0], 0.0);
        assert_eq!(a.solve(), QpStatus::Solved);
        assert!(
            (a.d[0] - 0.5).abs() < 1e-8 && (a.d[1] - 0.5).abs() < 1e-8,
            "{:?}",
            a.d
        );
        // Same QP again: its working set is optimal.
        assert_eq!(a.solve_concurrently(), QpStatus::Solved);
        assert!(a.on_working_set);
        assert!(
            (a.d[0] - 0.5).abs() < 1e-12 && (a.d[1] - 0.5).abs() < 1e-12,
            "{:?}",
            a.d
        );
        assert!((a.lambda[0] - 0.5).abs() < 1e-12, "{:?}", a.lambda);
        assert!((a.z_upper[1] - 2.0).abs() < 1e-12, "{:?}", a.z_upper);
        // With g = (−3, −1) the bound leaves: d = (1.5, −0.5) on the line;
        // the working set holding d₁ = 0.5 gives a wrong-sign multiplier,
        // its flip the solution (either way the hand solution).
        a.set_gradient(&[-3.0, -1.0], 0.0);
        assert_eq!(a.solve_concurrently(), QpStatus::Solved);
        assert!(
            (a.d[0] - 1.5).abs() < 1e-8 && (a.d[1] + 0.5).abs() < 1e-8,
            "{:?}",
            a.d
        );
        // With d₁ ≤ −20 below d₁ ≥ −10 the QP is infeasible: the working
        // set (all rows) fails and Clarabel's status comes through.
        let mut b = qp(-20.0);
        b.set_gradient(&[0.0, 0.0], 0.0);
        b.ws.working = Some(vec![true; b.rows.len()]);
        assert_eq!(b.solve_concurrently(), QpStatus::Infeasible);
        assert!(!b.on_working_set);
    }
}
