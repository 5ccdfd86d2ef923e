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
//! a dense solve with `S` (at most [`MAX_BORDER`] rows). The working set
//! found is then solved afresh, by its own factorisation, and checked by
//! the optimality test of [`WorkingSetKkt::solve`], so a solution taken
//! from here meets the same tolerances as one from the rounds.

use clarabel::algebra::CscMatrix;
use nalgebra::{DMatrix, DVector};

use super::working_set::{Outcome, WorkingSetKkt, FEAS_TOL};

/// Working-set changes allowed (about a K₀ solve each).
const MAX_CHANGES: usize = 250;
/// Largest border `C` (rows added to or released from `W₀`).
const MAX_BORDER: usize = 150;
/// Factorisations tried for a dual-feasible start (rows of the previous
/// working set with negative multipliers leave after each).
const START_PASSES: usize = 3;
/// Verifying solves of a working set found, each followed by more
/// iterations if it moved a row.
const RESTARTS: usize = 3;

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
fn rows_of(a: &CscMatrix<f64>) -> Vec<Vec<(usize, f64)>> {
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

    /// Turns `u = K₀⁻¹ f` into the bordered system's solution `y` in place
    /// and returns the border's unknowns `w`; `None` if `S` is singular.
    fn correct(&self, rows: &[Vec<(usize, f64)>], nv: usize, u: &mut [f64]) -> Option<Vec<f64>> {
        let k = self.cols.len();
        if k == 0 {
            return Some(Vec::new());
        }
        let g = DVector::from_iterator(k, self.cols.iter().map(|&c| Self::col_dot(c, rows, nv, u)));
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
/// just failed). `true` when the working set found passed
/// [`WorkingSetKkt::solve`]'s optimality test: the solution is then in
/// `kkt.x`, `kkt.z` and the working set in `working`. `false` on a
/// singular matrix, an infeasible QP, or the change limits. If the test
/// moves a row (the directions are not refined, so a row at its bound
/// with a multiplier of zero can be misjudged), the method continues from
/// that working set's own solution, up to [`RESTARTS`] times.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve(
    kkt: &mut WorkingSetKkt,
    p: &CscMatrix<f64>,
    a: &CscMatrix<f64>,
    q: &[f64],
    b: &[f64],
    n_zero: usize,
    working: &mut [bool],
    factored: bool,
) -> bool {
    let rows = rows_of(a);
    let mut factored = factored;
    let mut changes = 0;
    for _ in 0..RESTARTS {
        let qp = Qp {
            p,
            a,
            q,
            b,
            n_zero,
            rows: &rows,
        };
        if !find_working_set(kkt, &qp, working, factored, &mut changes) {
            return false;
        }
        let found = working.to_vec();
        match kkt.solve(p, a, q, b, n_zero, working) {
            Ok(Outcome::Optimal) => return true,
            Ok(Outcome::Flipped(_)) => working.copy_from_slice(&found),
            Err(_) => return false,
        }
        factored = true;
    }
    false
}

/// The QP's data, with `A` by rows.
struct Qp<'a> {
    p: &'a CscMatrix<f64>,
    a: &'a CscMatrix<f64>,
    q: &'a [f64],
    b: &'a [f64],
    n_zero: usize,
    rows: &'a [Vec<(usize, f64)>],
}

/// The dual active-set iterations from `working` (as [`solve`]), the
/// working set found left in `working`; `false` on failure. `changes`
/// counts the working-set changes over the restarts.
fn find_working_set(
    kkt: &mut WorkingSetKkt,
    qp: &Qp,
    working: &mut [bool],
    factored: bool,
    changes: &mut usize,
) -> bool {
    let Qp {
        p,
        a,
        q,
        b,
        n_zero,
        rows,
    } = *qp;
    let (nv, nrows) = (a.n, a.m);
    let dim = nv + nrows;

    // A dual-feasible start: the given working set without the rows whose
    // multipliers come out negative, or the equalities alone.
    let mut w0 = working.to_vec();
    let mut solved = factored;
    let mut passes = 0;
    loop {
        if !solved && kkt.solve_as_is(p, a, q, b, &w0).is_err() {
            if w0[n_zero..].iter().all(|w| !w) {
                return false;
            }
            w0[n_zero..].iter_mut().for_each(|w| *w = false);
            continue;
        }
        solved = false;
        let z = &kkt.last_solution()[nv..];
        let negative: Vec<usize> = (n_zero..nrows).filter(|&r| w0[r] && z[r] < 0.0).collect();
        if negative.is_empty() {
            break;
        }
        passes += 1;
        if passes >= START_PASSES {
            w0[n_zero..].iter_mut().for_each(|w| *w = false);
        } else {
            negative.iter().for_each(|&r| w0[r] = false);
        }
    }
    let sol = kkt.last_solution();
    let (x0, z0) = sol.split_at(nv);
    let (mut x, mut z) = (x0.to_vec(), z0.to_vec());
    let mut cur = w0.clone();
    let mut border = Bordered {
        cols: Vec::new(),
        k0_inv_c: Vec::new(),
        s: Vec::new(),
    };
    let mut u = vec![0.0; dim];
    let mut dz = vec![0.0; nrows];

    loop {
        // The most violated row outside W (relative to its right side).
        let mut add: Option<(usize, f64)> = None;
        for r in n_zero..nrows {
            if !cur[r] {
                let v = (row_dot(&rows[r], &x) - b[r]) / (1.0 + b[r].abs());
                if v > FEAS_TOL && add.is_none_or(|(_, best)| v > best) {
                    add = Some((r, v));
                }
            }
        }
        let Some((pr, _)) = add else { break };
        let mut zp = 0.0;
        loop {
            if *changes >= MAX_CHANGES || border.cols.len() >= MAX_BORDER {
                return false;
            }
            *changes += 1;
            u.iter_mut().for_each(|v| *v = 0.0);
            for &(j, v) in &rows[pr] {
                u[j] = -v;
            }
            if kkt.solve_in_place(&mut u).is_err() {
                return false;
            }
            // `u` = K₀⁻¹ f, kept for the border column of `p`.
            let k0_inv_f = u.clone();
            let Some(wb) = border.correct(rows, nv, &mut u) else {
                return false;
            };
            // The multipliers' direction on W.
            dz.iter_mut().for_each(|v| *v = 0.0);
            for r in 0..nrows {
                if w0[r] && cur[r] {
                    dz[r] = u[nv + r];
                }
            }
            for (&c, &wi) in border.cols.iter().zip(&wb) {
                if let Border::Added(r) = c {
                    dz[r] = wi;
                }
            }
            let dx = &u[..nv];
            let rate = row_dot(&rows[pr], dx);
            let scale = 1.0 + u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let dependent = dx.iter().all(|v| v.abs() <= 1e-13 * scale) || rate >= 0.0;
            let viol = row_dot(&rows[pr], &x) - b[pr];
            let t_full = if dependent {
                f64::INFINITY
            } else {
                viol.max(0.0) / -rate
            };
            let mut t_part = f64::INFINITY;
            let mut leave = None;
            for r in n_zero..nrows {
                if cur[r] && dz[r] < 0.0 {
                    let t = z[r].max(0.0) / -dz[r];
                    if t < t_part {
                        t_part = t;
                        leave = Some(r);
                    }
                }
            }
            if !t_full.is_finite() && leave.is_none() {
                // No multiplier can give way: the QP is infeasible.
                return false;
            }
            let t = t_full.min(t_part);
            for (xi, di) in x.iter_mut().zip(dx) {
                *xi += t * di;
            }
            for r in 0..nrows {
                if cur[r] {
                    z[r] += t * dz[r];
                }
            }
            zp += t;
            if t_full <= t_part {
                cur[pr] = true;
                z[pr] = zp;
                match border.cols.iter().position(|&c| c == Border::Released(pr)) {
                    Some(i) => border.remove(i),
                    None => {
                        // K₀⁻¹ [a_p; 0] = −K₀⁻¹ f.
                        let col = k0_inv_f.iter().map(|v| -v).collect();
                        border.push(Border::Added(pr), col, rows, nv);
                    }
                }
                break;
            }
            let Some(k) = leave else { return false };
            cur[k] = false;
            z[k] = 0.0;
            match border.cols.iter().position(|&c| c == Border::Added(k)) {
                Some(i) => border.remove(i),
                None => {
                    let mut col = vec![0.0; dim];
                    col[nv + k] = 1.0;
                    if kkt.solve_in_place(&mut col).is_err() {
                        return false;
                    }
                    border.push(Border::Released(k), col, rows, nv);
                }
            }
        }
    }

    working.copy_from_slice(&cur);
    true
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
    fn problem(b0: f64) -> (CscMatrix<f64>, CscMatrix<f64>, Vec<f64>, Vec<f64>) {
        let p = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
        let a = CscMatrix::new(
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
        assert!(solve(&mut k, &p, &a, &q, &b, 0, &mut w, false));
        assert_hand_solution(&k, &w);
    }

    #[test]
    fn a_singular_start_falls_back_to_the_equalities() {
        // All three rows at once (three in two dimensions): singular, so
        // the method starts from no row and reaches the same solution.
        let (p, a, q, b) = problem(1.0);
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let mut w = [true, true, true];
        assert!(solve(&mut k, &p, &a, &q, &b, 0, &mut w, false));
        assert_hand_solution(&k, &w);
    }

    #[test]
    fn an_infeasible_qp_is_refused() {
        // min ½x₀² with x₀ ≤ −1 and x₀ ≥ 2 (the row −x₀ ≤ −2): at x = 0
        // the second is the more violated (2/3 against 1/2, relative) and
        // joins; the first is then dependent on it, and its multiplier
        // would have to fall: no row can give way, so the QP is refused.
        let p = CscMatrix::new(1, 1, vec![0, 1], vec![0], vec![1.0]);
        let a = CscMatrix::new(2, 1, vec![0, 2], vec![0, 1], vec![1.0, -1.0]);
        let mut k = WorkingSetKkt::new(&p, &a).unwrap();
        let mut w = [false, false];
        assert!(!solve(
            &mut k,
            &p,
            &a,
            &[0.0],
            &[-1.0, -2.0],
            0,
            &mut w,
            false
        ));
    }
}
