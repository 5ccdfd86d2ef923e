//! The dual active-set method of Goldfarb & Idnani (1983) for a strictly
//! convex QP in Clarabel's form, on one sparse factorisation and a dense
//! Schur complement: what finds the working set when the previous QP's
//! one is too far from the new QP's for the primal-dual rounds
//! (working_set.rs), which become singular after their first flip when
//! tens of rows change sides at once.
//!
//! ```text
//! minimise ½ dᵀPd + qᵀd   subject to   a_rᵀd = b_r (r < n_zero),  a_rᵀd ≤ b_r
//! ```
//!
//! The method keeps the minimiser `x` of the QP on a working set `W`, with
//! multipliers `z ≥ 0` on its inequality rows (dual feasible), and adds
//! the most violated row `p`: its multiplier grows by `t` along
//!
//! ```text
//! [P  A_Wᵀ] [dx]   [−a_p]
//! [A_W  0 ] [dz] = [  0 ],     a_pᵀdx = −dxᵀP dx < 0,
//! ```
//!
//! until `p` holds (a full step; `p` joins `W`) or a multiplier of `W`
//! reaches zero first (a partial step; that row leaves `W` and the same
//! `p` continues). A row dependent on `W` gives `dx = 0` and only partial
//! steps, so `W` stays linearly independent; with none possible the QP is
//! infeasible. Each change increases the dual objective, so no working set
//! repeats and the method ends (Goldfarb & Idnani 1983, Theorem 2).
//!
//! The KKT matrix `K₀` of the starting working set `W₀` is factored once
//! (working_set.rs). A later `W = W₀ − D + N` is its bordered system
//! (Gill, Murray, Saunders & Wright 1990; Bartlett & Biegler's QPSchur,
//! 2006): a row `i ∈ N` adds the column `cᵢ = [a_i; 0]` (its multiplier is
//! the border's unknown), a row `j ∈ D` the column `e_j` on its multiplier's
//! row (which then must vanish, so `j` is released):
//!
//! ```text
//! [K₀  C] [y]   [f]        S w = Cᵀ K₀⁻¹ f,   y = K₀⁻¹ f − (K₀⁻¹ C) w,
//! [Cᵀ  0] [w] = [0],       S = Cᵀ K₀⁻¹ C.
//! ```
//!
//! Each change costs one solve with `K₀` (two when a row of `W₀` leaves) and
//! a dense solve with `S` (at most [`MAX_BORDER`] rows); the directions are
//! not refined. The solution on the working set found is then refined
//! against that working set's own KKT system (the bordered system as the
//! approximate inverse) and checked with the tolerances of
//! [`WorkingSetKkt::solve`], so a solution taken from here meets the same
//! ones as a solution from the rounds; if the refinement does not converge,
//! the working set's own factorisation decides.

use super::csc::Csc;
use super::QpRef;
use nalgebra::{DMatrix, DVector};

use super::working_set::{
    dual_floor, relative_violation, store_solution, Outcome, WorkingSetKkt, FEAS_TOL, REFINE_TOL,
};

/// Working-set changes allowed (about a K₀ solve each).
const MAX_CHANGES: usize = 250;
/// Largest border `C` (rows added to or released from `W₀`).
const MAX_BORDER: usize = 150;
/// Passes for a dual-feasible start (after each, the rows of the start
/// working set with negative multipliers are released and the point is
/// solved again on the bordered system).
const START_PASSES: usize = 3;
/// Times the refined solution may send the method on (a row it shows
/// violated, or a multiplier below the tolerance: the directions are not
/// refined, so a row at its bound with a zero multiplier can be misjudged).
const RESTARTS: usize = 3;
/// Corrections of the final refinement.
const MAX_REFINE: usize = 10;

/// A border column.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Border {
    /// A row outside `W₀` that joined `W`.
    Added(usize),
    /// A row of `W₀` that left `W`.
    Released(usize),
}

/// The bordered system: its columns, `K₀⁻¹ C` and `S = Cᵀ K₀⁻¹ C`.
struct Bordered {
    cols: Vec<Border>,
    k0_inv_c: Vec<Vec<f64>>,
    s: Vec<Vec<f64>>,
}

/// Rows of `A` as `(column, value)` lists.
fn rows_of(a: &Csc) -> Vec<Vec<(usize, f64)>> {
    let mut rows = vec![Vec::new(); a.m];
    for col in 0..a.n {
        for pos in a.colptr[col]..a.colptr[col + 1] {
            rows[a.rowval[pos]].push((col, a.nzval[pos]));
        }
    }
    rows
}

fn row_dot(row: &[(usize, f64)], x: &[f64]) -> f64 {
    row.iter().map(|&(j, v)| v * x[j]).sum()
}

impl Bordered {
    /// `cᵀ v` for the border column `c`.
    fn col_dot(c: Border, rows: &[Vec<(usize, f64)>], nv: usize, v: &[f64]) -> f64 {
        match c {
            Border::Added(r) => row_dot(&rows[r], v),
            Border::Released(r) => v[nv + r],
        }
    }

    fn push(&mut self, c: Border, k0_inv_c: Vec<f64>, rows: &[Vec<(usize, f64)>], nv: usize) {
        let new: Vec<f64> = self
            .cols
            .iter()
            .map(|&ci| Self::col_dot(ci, rows, nv, &k0_inv_c))
            .collect();
        for (row, v) in self.s.iter_mut().zip(&new) {
            row.push(*v);
        }
        let mut last = new;
        last.push(Self::col_dot(c, rows, nv, &k0_inv_c));
        self.s.push(last);
        self.cols.push(c);
        self.k0_inv_c.push(k0_inv_c);
    }

    fn remove(&mut self, i: usize) {
        self.cols.remove(i);
        self.k0_inv_c.remove(i);
        self.s.remove(i);
        for row in self.s.iter_mut() {
            row.remove(i);
        }
    }

    /// Turns `u = K₀⁻¹ f` into the solution `y` of the bordered system
    /// with right side `[f; h]` (`h = 0` if `None`) in place and returns
    /// the border's unknowns `w`; `None` if `S` is singular.
    fn correct(
        &self,
        rows: &[Vec<(usize, f64)>],
        nv: usize,
        u: &mut [f64],
        h: Option<&[f64]>,
    ) -> Option<Vec<f64>> {
        let k = self.cols.len();
        if k == 0 {
            return Some(Vec::new());
        }
        let g = DVector::from_iterator(
            k,
            self.cols
                .iter()
                .enumerate()
                .map(|(i, &c)| Self::col_dot(c, rows, nv, u) - h.map_or(0.0, |h| h[i])),
        );
        let s = DMatrix::from_fn(k, k, |i, j| self.s[i][j]);
        let w = s.lu().solve(&g)?;
        if w.iter().any(|v| !v.is_finite()) {
            return None;
        }
        for (wi, col) in w.iter().zip(&self.k0_inv_c) {
            for (ui, ci) in u.iter_mut().zip(col) {
                *ui -= wi * ci;
            }
        }
        Some(w.iter().copied().collect())
    }
}

/// Solves the QP from the working set `working` (rows below `n_zero`
/// must be in it; `P` positive definite). `factored`: `kkt` holds the
/// factorisation of `working` and its solution (a primal-dual round on it
/// just failed). `true` when the working set found passed the optimality
/// test of [`WorkingSetKkt::solve`] (its tolerances) after its solution
/// was refined against its own KKT system: the solution is then in
/// `kkt.x`, `kkt.z` and the working set in `working`. `false` on a
/// singular matrix, an infeasible QP, or the limits.
pub(crate) fn solve(
    kkt: &mut WorkingSetKkt,
    data: QpRef,
    working: &mut [bool],
    factored: bool,
) -> bool {
    let (p, a, q, b, n_zero) = (data.p, data.a, data.q, data.b, data.n_zero);
    let rows = rows_of(a);
    let qp = Qp {
        p,
        a,
        q,
        b,
        n_zero,
        rows: &rows,
    };
    // From the given working set, else from the equalities alone.
    let mut solved = factored;
    for from_equalities in [false, true] {
        if from_equalities {
            if working[n_zero..].iter().all(|w| !w) {
                return false;
            }
            working[n_zero..].iter_mut().for_each(|w| *w = false);
            solved = false;
        }
        if !solved && kkt.solve_as_is(data, working).is_err() {
            continue;
        }
        let Some(mut dual) = Dual::start(kkt, &qp, working) else {
            continue;
        };
        return dual.run(kkt, working);
    }
    false
}

/// The QP's data, with `A` by rows.
struct Qp<'a> {
    p: &'a Csc,
    a: &'a Csc,
    q: &'a [f64],
    b: &'a [f64],
    n_zero: usize,
    rows: &'a [Vec<(usize, f64)>],
}

/// The method's state: `x` minimises the QP on `cur` with multipliers `z`
/// (zero outside `cur`, nonnegative on its inequality rows); `K₀` is the
/// KKT matrix of `w0`.
struct Dual<'a> {
    qp: &'a Qp<'a>,
    nv: usize,
    w0: Vec<bool>,
    cur: Vec<bool>,
    x: Vec<f64>,
    z: Vec<f64>,
    border: Bordered,
    changes: usize,
}

impl<'a> Dual<'a> {
    /// The start from the working set `w0` just solved by `kkt`: its rows
    /// with negative multipliers are released (border columns, the point
    /// re-solved) until none is left. `None` if that does not settle in
    /// [`START_PASSES`] passes or a solve fails.
    fn start(kkt: &mut WorkingSetKkt, qp: &'a Qp<'a>, w0: &[bool]) -> Option<Dual<'a>> {
        let nv = qp.a.n;
        let sol0 = kkt.last_solution().to_vec();
        let mut dual = Dual {
            qp,
            nv,
            w0: w0.to_vec(),
            cur: w0.to_vec(),
            x: sol0[..nv].to_vec(),
            z: sol0[nv..].to_vec(),
            border: Bordered {
                cols: Vec::new(),
                k0_inv_c: Vec::new(),
                s: Vec::new(),
            },
            changes: 0,
        };
        for _ in 0..START_PASSES {
            let negative = dual.negative_rows(0.0);
            if negative.is_empty() {
                return Some(dual);
            }
            for r in negative {
                if !dual.release(kkt, r) {
                    return None;
                }
            }
            // The minimiser on the smaller set: the bordered system with
            // the start's right side, K₀⁻¹ f = sol0.
            let mut y = sol0.clone();
            let w = dual.border.correct(qp.rows, nv, &mut y, None)?;
            dual.x.copy_from_slice(&y[..nv]);
            let mut z = std::mem::take(&mut dual.z);
            dual.multipliers_on_w(&y, &w, &mut z);
            dual.z = z;
        }
        dual.negative_rows(0.0).is_empty().then_some(dual)
    }

    /// Adds violated rows until none is left, refines, tests; rows that
    /// the refined solution shows violated or with wrong-sign multipliers
    /// continue the method (up to [`RESTARTS`] times).
    fn run(&mut self, kkt: &mut WorkingSetKkt, working: &mut [bool]) -> bool {
        let qp = self.qp;
        let zmin = dual_floor(qp.q);
        for _ in 0..=RESTARTS {
            while let Some(r) = self.most_violated() {
                if !self.add_row(kkt, r) {
                    return false;
                }
            }
            if !self.refine(kkt) {
                // Refinement too slow on the bordered system: the working
                // set's own factorisation decides.
                working.copy_from_slice(&self.cur);
                return matches!(
                    kkt.solve(QpRef::new(qp.p, qp.a, qp.q, qp.b, qp.n_zero), working),
                    Ok(Outcome::Optimal)
                );
            }
            let negative = self.negative_rows(zmin);
            if negative.is_empty() && self.most_violated().is_none() {
                let out = (&mut kkt.x[..], &mut kkt.z[..]);
                store_solution(out, &self.x, &self.z, &self.cur, qp.n_zero);
                working.copy_from_slice(&self.cur);
                return true;
            }
            for r in negative {
                if !self.release(kkt, r) {
                    return false;
                }
            }
        }
        false
    }

    /// The multipliers on W of the bordered system's solution `(y, w)`:
    /// `y`'s on the rows of `W₀` still in W, `w`'s on the added rows, zero
    /// elsewhere.
    fn multipliers_on_w(&self, y: &[f64], w: &[f64], out: &mut [f64]) {
        for (r, o) in out.iter_mut().enumerate() {
            *o = if self.w0[r] && self.cur[r] {
                y[self.nv + r]
            } else {
                0.0
            };
        }
        for (&c, &wi) in self.border.cols.iter().zip(w) {
            if let Border::Added(r) = c {
                out[r] = wi;
            }
        }
    }

    /// Inequality rows of the working set with multipliers below `zmin`.
    fn negative_rows(&self, zmin: f64) -> Vec<usize> {
        (self.qp.n_zero..self.cur.len())
            .filter(|&r| self.cur[r] && self.z[r] < zmin)
            .collect()
    }

    /// The most violated row outside W (relative to its right side).
    fn most_violated(&self) -> Option<usize> {
        let qp = self.qp;
        let mut best: Option<(usize, f64)> = None;
        for r in qp.n_zero..self.cur.len() {
            if !self.cur[r] {
                let v = relative_violation(row_dot(&qp.rows[r], &self.x), qp.b[r]);
                if v > FEAS_TOL && best.is_none_or(|(_, m)| v > m) {
                    best = Some((r, v));
                }
            }
        }
        best.map(|(r, _)| r)
    }

    /// Row `r` leaves W (its multiplier is zero or set to zero).
    fn release(&mut self, kkt: &mut WorkingSetKkt, r: usize) -> bool {
        self.cur[r] = false;
        self.z[r] = 0.0;
        match self.border.cols.iter().position(|&c| c == Border::Added(r)) {
            Some(i) => self.border.remove(i),
            None => {
                let mut col = vec![0.0; self.nv + self.cur.len()];
                col[self.nv + r] = 1.0;
                if kkt.solve_in_place(&mut col).is_err() {
                    return false;
                }
                self.border
                    .push(Border::Released(r), col, self.qp.rows, self.nv);
            }
        }
        true
    }

    /// Goldfarb–Idnani steps on the violated row `pr` until it joins W:
    /// partial steps release the rows whose multipliers reach zero first.
    /// `false` if the QP is infeasible, a solve fails or a limit is hit.
    fn add_row(&mut self, kkt: &mut WorkingSetKkt, pr: usize) -> bool {
        let (qp, nv, nrows) = (self.qp, self.nv, self.cur.len());
        let mut u = vec![0.0; nv + nrows];
        let mut dz = vec![0.0; nrows];
        let mut zp = 0.0;
        loop {
            if self.changes >= MAX_CHANGES || self.border.cols.len() >= MAX_BORDER {
                return false;
            }
            self.changes += 1;
            u.iter_mut().for_each(|v| *v = 0.0);
            for &(j, v) in &qp.rows[pr] {
                u[j] = -v;
            }
            if kkt.solve_in_place(&mut u).is_err() {
                return false;
            }
            // `u` = K₀⁻¹ f, kept for the border column of `p`.
            let k0_inv_f = u.clone();
            let Some(wb) = self.border.correct(qp.rows, nv, &mut u, None) else {
                return false;
            };
            // The multipliers' direction on W.
            self.multipliers_on_w(&u, &wb, &mut dz);
            let dx = &u[..nv];
            let rate = row_dot(&qp.rows[pr], dx);
            let scale = 1.0 + u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let dependent = dx.iter().all(|v| v.abs() <= 1e-13 * scale) || rate >= 0.0;
            let viol = row_dot(&qp.rows[pr], &self.x) - qp.b[pr];
            let t_full = if dependent {
                f64::INFINITY
            } else {
                viol.max(0.0) / -rate
            };
            let mut t_part = f64::INFINITY;
            let mut leave = None;
            for r in qp.n_zero..nrows {
                if self.cur[r] && dz[r] < 0.0 {
                    let t = self.z[r].max(0.0) / -dz[r];
                    if t < t_part {
                        t_part = t;
                        leave = Some(r);
                    }
                }
            }
            let t = t_full.min(t_part);
            if !t.is_finite() {
                // No multiplier can give way: the QP is infeasible.
                return false;
            }
            for (xi, di) in self.x.iter_mut().zip(dx) {
                *xi += t * di;
            }
            for r in 0..nrows {
                if self.cur[r] {
                    self.z[r] += t * dz[r];
                }
            }
            zp += t;
            if t_full <= t_part {
                self.cur[pr] = true;
                self.z[pr] = zp;
                match self
                    .border
                    .cols
                    .iter()
                    .position(|&c| c == Border::Released(pr))
                {
                    Some(i) => self.border.remove(i),
                    None => {
                        // K₀⁻¹ [a_p; 0] = −K₀⁻¹ f.
                        let col = k0_inv_f.iter().map(|v| -v).collect();
                        self.border.push(Border::Added(pr), col, qp.rows, nv);
                    }
                }
                return true;
            }
            let Some(k) = leave else { return false };
            if !self.release(kkt, k) {
                return false;
            }
        }
    }

    /// Iterative refinement of `(x, z)` against the KKT system of W itself
    /// (no ε), with the bordered system as the approximate inverse, to the
    /// residual test of [`WorkingSetKkt`]'s refinement: each block's
    /// residual at most [`REFINE_TOL`] of its largest term. `false` if
    /// [`MAX_REFINE`] corrections do not reach it.
    fn refine(&mut self, kkt: &mut WorkingSetKkt) -> bool {
        let (qp, nv, nrows) = (self.qp, self.nv, self.cur.len());
        let mut f = vec![0.0; nv + nrows];
        let mut mag = vec![0.0; nv];
        let mut dz = vec![0.0; nrows];
        for _ in 0..=MAX_REFINE {
            // f = [−q − P x − A_Wᵀ z; b_W − A_W x] and its largest terms.
            let (fx, fc) = f.split_at_mut(nv);
            for i in 0..nv {
                fx[i] = -qp.q[i];
                mag[i] = qp.q[i].abs();
            }
            let p = qp.p;
            for col in 0..p.n {
                for pos in p.colptr[col]..p.colptr[col + 1] {
                    let (row, v) = (p.rowval[pos], p.nzval[pos]);
                    fx[row] -= v * self.x[col];
                    mag[row] += (v * self.x[col]).abs();
                    if row != col {
                        fx[col] -= v * self.x[row];
                        mag[col] += (v * self.x[row]).abs();
                    }
                }
            }
            let (mut rc, mut sc) = (0.0f64, 0.0f64);
            for r in 0..nrows {
                fc[r] = 0.0;
                if !self.cur[r] {
                    continue;
                }
                let mut ax = 0.0;
                let mut m = qp.b[r].abs();
                for &(j, v) in &qp.rows[r] {
                    ax += v * self.x[j];
                    m += (v * self.x[j]).abs();
                    fx[j] -= v * self.z[r];
                    mag[j] += (v * self.z[r]).abs();
                }
                fc[r] = qp.b[r] - ax;
                rc = rc.max(fc[r].abs());
                sc = sc.max(m);
            }
            let rx = fx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let sx = mag.iter().fold(0.0f64, |m, v| m.max(*v));
            if !(rx.is_finite() && rc.is_finite()) {
                return false;
            }
            if rx <= REFINE_TOL * sx && rc <= REFINE_TOL * sc {
                return true;
            }
            // The border rows' right sides: the added rows' residuals
            // (their K₀ rows are decoupled), zero for the released ones.
            let h: Vec<f64> = self
                .border
                .cols
                .iter()
                .map(|&c| match c {
                    Border::Added(r) => fc[r],
                    Border::Released(_) => 0.0,
                })
                .collect();
            for r in 0..nrows {
                if !(self.w0[r] && self.cur[r]) {
                    fc[r] = 0.0;
                }
            }
            if kkt.solve_in_place(&mut f).is_err() {
                return false;
            }
            let Some(w) = self.border.correct(qp.rows, nv, &mut f, Some(&h)) else {
                return false;
            };
            for (xi, d) in self.x.iter_mut().zip(&f[..nv]) {
                *xi += d;
            }
            self.multipliers_on_w(&f, &w, &mut dz);
            for (zi, d) in self.z.iter_mut().zip(&dz) {
                *zi += d;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `min ½((x₀ − 2)² + x₁²)`, i.e. `P = I`, `q = (−2, 0)`, with the rows
    /// `x₀ ≤ 1`, `−x₁ ≤ −0.5` and `x₀ + x₁ ≤ 1.2`. By hand: with the last
    /// two active, `x = (0.7, 0.5)`; stationarity `x + q + Aᵀz = 0` gives
    /// `z₂ = 2 − 0.7 = 1.3` and `z₁ = 0.5 + z₂ = 1.8`, both positive, and
    /// the first row holds (0.7 ≤ 1): the solution (the QP is strictly
    /// convex, so it is unique).
    fn problem(b0: f64) -> (Csc, Csc, Vec<f64>, Vec<f64>) {
        let p = Csc::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
        let a = Csc::new(
            3,
            2,
            vec![0, 2, 4],
            vec![0, 2, 1, 2],
            vec![1.0, 1.0, -1.0, 1.0],
        );
        (p, a, vec![-2.0, 0.0], vec![b0, -0.5, 1.2])
    }

    fn assert_hand_solution(k: &WorkingSetKkt, w: &[bool]) {
        // Tolerance 1e-12: the final solve's refinement target.
        assert_eq!(w, [false, true, true]);
        for (got, want) in k.x.iter().zip([0.7, 0.5]) {
            assert!((got - want).abs() < 1e-12, "x {:?}", k.x);
        }
        for (got, want) in k.z.iter().zip([0.0, 1.8, 1.3]) {
            assert!((got - want).abs() < 1e-12, "z {:?}", k.z);
        }
    }

    #[test]
    fn a_dependent_row_releases_a_row_of_the_start() {
        // From W₀ = {x₀ ≤ 1}: x = (1, 0), z₀ = 1 (dual feasible). Then
        // x₁ ≥ 0.5 joins (full step), and x₀ + x₁ ≤ 1.2, violated at
        // (1, 0.5), is dependent on the two: a partial step releases
        // x₀ ≤ 1 (a border column on the factored W₀), then a full step
        // adds it, ending at the hand solution.
        let (p, a, q, b) = problem(1.0);
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let mut w = [true, false, false];
        assert!(solve(&mut k, QpRef::new(&p, &a, &q, &b, 0), &mut w, false));
        assert_hand_solution(&k, &w);
    }

    #[test]
    fn a_singular_start_falls_back_to_the_equalities() {
        // All three rows at once (three in two dimensions): singular, so
        // the method starts from no row and reaches the same solution.
        let (p, a, q, b) = problem(1.0);
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let mut w = [true, true, true];
        assert!(solve(&mut k, QpRef::new(&p, &a, &q, &b, 0), &mut w, false));
        assert_hand_solution(&k, &w);
    }

    #[test]
    fn an_infeasible_qp_is_refused() {
        // min ½x₀² with x₀ ≤ −1 and x₀ ≥ 2 (the row −x₀ ≤ −2): at x = 0
        // the second is the more violated (2/3 against 1/2, relative) and
        // joins; the first is then dependent on it, and its multiplier
        // would have to fall: no row can give way, so the QP is refused.
        let p = Csc::new(1, 1, vec![0, 1], vec![0], vec![1.0]);
        let a = Csc::new(2, 1, vec![0, 2], vec![0, 1], vec![1.0, -1.0]);
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let mut w = [false, false];
        let qp = QpRef::new(&p, &a, &[0.0], &[-1.0, -2.0], 0);
        assert!(!solve(&mut k, qp, &mut w, false));
    }
}
