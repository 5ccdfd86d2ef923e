//! Multiplier polishing: exact least-squares multipliers on the active set of
//! a (nearly) converged iterate.
//!
//! The QP multipliers carry the interior-point solver's accuracy: Clarabel's
//! static regularisation (1e-8) on a Hessian that holds `ρ J_AᵀJ_A` with
//! a large ρ leaves dual residuals that the SQP removes only linearly, a
//! small fraction per iteration. With the active
//! set fixed, the multipliers of a KKT point solve a linear least-squares
//! problem; solving it by a sparse QR (faer) gives them to round-off, as
//! active-set codes obtain them from their working-set factorisation (SNOPT,
//! Gill, Murray & Saunders 2005, §2.4).
//!
//! With `F` the variables not at an active bound and `A` the equality rows
//! and the inequality rows at an active side:
//!
//! ```text
//! λ_A = argmin ‖ (∇f + J_Aᵀ λ_A)_F ‖₂,     z_i = ±(∇f + J_Aᵀ λ_A)_i  (i ∉ F)
//! ```
//!
//! The result is used only if every multiplier has the sign its side needs;
//! rows and bounds with the wrong sign leave the active set and the problem
//! is solved again (a few rounds). The caller also checks that the KKT
//! error decreased.

use faer::linalg::solvers::SolveLstsq;
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;

/// The active set: `row_side[j]` is `0` (inactive), `1` (upper side),
/// `-1` (lower side) or `2` (equality); `bound_side[i]` likewise for the
/// bounds, `2` for a fixed variable.
pub(crate) struct ActiveSet<'a> {
    pub row_side: &'a [i8],
    pub bound_side: &'a [i8],
}

/// The first derivatives at the iterate: `n` variables, the constraint Jacobian as
/// triplets and the objective gradient `g`.
#[derive(Clone, Copy)]
pub(crate) struct Gradients<'a> {
    pub n: usize,
    pub jac_rows: &'a [usize],
    pub jac_cols: &'a [usize],
    pub jac: &'a [f64],
    pub g: &'a [f64],
}

/// Polished `(λ, z_L, z_U)`, or `None` (no active rows, a failed
/// factorisation, more active rows than free variables, wrong signs left
/// after [`MAX_DROP_ROUNDS`] rounds).
pub(crate) fn polish_multipliers(
    d: &Gradients,
    set: &ActiveSet,
) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut row_side = set.row_side.to_vec();
    let mut bound_side = set.bound_side.to_vec();
    for _ in 0..MAX_DROP_ROUNDS {
        let set = ActiveSet {
            row_side: &row_side,
            bound_side: &bound_side,
        };
        match polish_on(d, &set)? {
            Polished::Done(l, zl, zu) => return Some((l, zl, zu)),
            Polished::WrongSign { rows, bounds } => {
                for j in rows {
                    row_side[j] = 0;
                }
                for i in bounds {
                    bound_side[i] = 0;
                }
            }
        }
    }
    None
}

/// Rounds of [`polish_multipliers`]: each drops the rows and bounds whose
/// multiplier came out with the wrong sign (weakly active ones, whose true
/// multiplier is ~0, which the interior-point QP cannot resolve under
/// `ρ J_AᵀJ_A`) and solves again, as an active-set method leaves its
/// working set (Nocedal & Wright, Algorithm 16.3).
const MAX_DROP_ROUNDS: usize = 4;

/// The outcome of one least-squares solve on a fixed active set.
enum Polished {
    Done(Vec<f64>, Vec<f64>, Vec<f64>),
    /// The active rows and bounds whose multiplier has the wrong sign.
    WrongSign {
        rows: Vec<usize>,
        bounds: Vec<usize>,
    },
}

fn polish_on(d: &Gradients, set: &ActiveSet) -> Option<Polished> {
    let Gradients {
        n,
        jac_rows,
        jac_cols,
        jac,
        g,
    } = *d;
    let m = set.row_side.len();
    // Free variables and active rows, renumbered.
    let mut col_of = vec![usize::MAX; n];
    let mut nf = 0;
    for i in 0..n {
        if set.bound_side[i] == 0 {
            col_of[i] = nf;
            nf += 1;
        }
    }
    let mut row_of = vec![usize::MAX; m];
    let mut na = 0;
    for j in 0..m {
        if set.row_side[j] != 0 {
            row_of[j] = na;
            na += 1;
        }
    }
    if na == 0 || na > nf {
        return None;
    }
    // The tall matrix J_AFᵀ (nf × na).
    let triplets: Vec<Triplet<usize, usize, f64>> = jac_rows
        .iter()
        .zip(jac_cols)
        .zip(jac)
        .filter(|((&j, &i), _)| row_of[j] != usize::MAX && col_of[i] != usize::MAX)
        .map(|((&j, &i), &v)| Triplet::new(col_of[i], row_of[j], v))
        .collect();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(nf, na, &triplets).ok()?;
    let qr = a.sp_qr().ok()?;
    let mut rhs = Mat::<f64>::zeros(nf, 1);
    for i in 0..n {
        if col_of[i] != usize::MAX {
            rhs[(col_of[i], 0)] = -g[i];
        }
    }
    qr.solve_lstsq_in_place(rhs.as_mut());
    let mut lam = vec![0.0; m];
    for j in 0..m {
        if row_of[j] != usize::MAX {
            let v = rhs[(row_of[j], 0)];
            if !v.is_finite() {
                return None;
            }
            lam[j] = v;
        }
    }
    // Signs: the upper side needs λ ≥ 0, the lower side λ ≤ 0.
    let wrong_rows: Vec<usize> = (0..m)
        .filter(|&j| {
            matches!(set.row_side[j], 1 if lam[j] < 0.0)
                || matches!(set.row_side[j], -1 if lam[j] > 0.0)
        })
        .collect();
    // Bound multipliers from the residual of the bounded components.
    let mut r = g.to_vec();
    for ((&j, &i), &v) in jac_rows.iter().zip(jac_cols).zip(jac) {
        r[i] += v * lam[j];
    }
    let (mut zl, mut zu) = (vec![0.0; n], vec![0.0; n]);
    let mut wrong_bounds = vec![];
    for i in 0..n {
        match set.bound_side[i] {
            // ∇f + Jᵀλ − z_L = 0 at a lower bound.
            -1 => {
                if r[i] < 0.0 {
                    wrong_bounds.push(i);
                }
                zl[i] = r[i];
            }
            1 => {
                if r[i] > 0.0 {
                    wrong_bounds.push(i);
                }
                zu[i] = -r[i];
            }
            // Fixed variable: either sign.
            2 => {
                if r[i] >= 0.0 {
                    zl[i] = r[i];
                } else {
                    zu[i] = -r[i];
                }
            }
            _ => {}
        }
    }
    if wrong_rows.is_empty() && wrong_bounds.is_empty() {
        Some(Polished::Done(lam, zl, zu))
    } else {
        Some(Polished::WrongSign {
            rows: wrong_rows,
            bounds: wrong_bounds,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{polish_multipliers, ActiveSet, Gradients};

    /// min x0 + 2 x1 s.t. x0 + x1 = 1 (λ free), x1 ≥ 0 active (bound):
    /// ∇f + Jᵀλ − z = 0 gives λ = −1 from the free x0 and z_1 = 2 − 1 = 1
    /// (analytic). Tolerance 1e-12 (round-off of a 1 × 1 QR).
    #[test]
    fn recovers_the_analytic_multipliers() {
        let (rows, cols, jac) = (vec![0, 0], vec![0, 1], vec![1.0, 1.0]);
        let g = [1.0, 2.0];
        let d = Gradients {
            n: 2,
            jac_rows: &rows,
            jac_cols: &cols,
            jac: &jac,
            g: &g,
        };
        let set = ActiveSet {
            row_side: &[2],
            bound_side: &[0, -1],
        };
        let (lam, zl, zu) = polish_multipliers(&d, &set).expect("polish");
        assert!((lam[0] + 1.0).abs() < 1e-12, "{lam:?}");
        assert!((zl[1] - 1.0).abs() < 1e-12 && zu[1] == 0.0, "{zl:?} {zu:?}");
        // The wrong side (an upper bound on x1) gives a sign error: the bound
        // leaves the set and both variables are free, so λ minimises
        // ‖(1 + λ, 2 + λ)‖: λ = −1.5 (analytic), no bound multiplier.
        let wrong = ActiveSet {
            row_side: &[2],
            bound_side: &[0, 1],
        };
        let (lam, zl, zu) = polish_multipliers(&d, &wrong).expect("second round");
        assert!((lam[0] + 1.5).abs() < 1e-12, "{lam:?}");
        assert!(zl.iter().chain(&zu).all(|&z| z == 0.0), "{zl:?} {zu:?}");
        // A set with no active row gives None.
        let empty = ActiveSet {
            row_side: &[0],
            bound_side: &[0, 0],
        };
        assert!(polish_multipliers(&d, &empty).is_none());
    }
}
