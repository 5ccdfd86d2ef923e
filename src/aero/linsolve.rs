//! Dense linear solves for dual-number systems through ONE real factorisation.
//!
//! For `A(p) x(p) = b(p)` the derivative in any direction satisfies
//! `A₀ ẋ = ḃ − Ȧ x₀` (differentiate the identity; Griewank & Walther, "Evaluating
//! Derivatives", 2nd ed., §15.1), so the real part `A₀` is factored once (faer's dense LU with
//! partial pivoting) and every derivative direction is a further right-hand side of the same
//! factorisation. The residual `r = b − A x₀`, evaluated in dual arithmetic with `x₀` a real
//! vector, has real part ≈ 0 and derivative part exactly `ḃ − Ȧ x₀`, so the helper needs no
//! knowledge of how `A` was built.
//!
//! Design choice: num-dual's types do not expose their derivative parts through
//! [`DualNum`], so the split into real part and directions is a small trait of this module,
//! [`LinearSolveDual`], implemented for `f64` (no directions), [`Dual64`] (one),
//! [`DualSVec64<N>`] (N, all solved as one N-column right-hand side) and [`DualDVec64`]
//! (as many as it carries). The vortex lattice itself never looks at derivative parts.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Mat, MatMut, Par};
use nalgebra::{DVector, SVector};
use num_dual::{Derivative, Dual64, DualDVec64, DualNum, DualSVec64, DualVec};

use super::error::AeroError;

/// A dual number whose derivative directions can be read out and written back as `f64`.
pub trait LinearSolveDual: DualNum<Primitive = f64> + Clone {
    /// The number of derivative directions carried by `values` (0 when none carries any).
    fn n_directions(values: &[Self]) -> usize;
    /// Writes the first `out.len()` derivative parts (zeros where the number carries none).
    fn derivative_parts(&self, out: &mut [f64]);
    /// Builds the number from its real part and its derivative parts.
    fn from_parts(re: f64, eps: &[f64]) -> Self;
}

impl LinearSolveDual for f64 {
    fn n_directions(_: &[Self]) -> usize {
        0
    }
    fn derivative_parts(&self, out: &mut [f64]) {
        out.fill(0.0);
    }
    fn from_parts(re: f64, _: &[f64]) -> Self {
        re
    }
}

impl LinearSolveDual for Dual64 {
    fn n_directions(values: &[Self]) -> usize {
        usize::from(!values.is_empty())
    }
    fn derivative_parts(&self, out: &mut [f64]) {
        out.fill(0.0);
        if let Some(o) = out.first_mut() {
            *o = self.eps;
        }
    }
    fn from_parts(re: f64, eps: &[f64]) -> Self {
        Dual64::new(re, eps.first().copied().unwrap_or(0.0))
    }
}

impl<const N: usize> LinearSolveDual for DualSVec64<N> {
    fn n_directions(values: &[Self]) -> usize {
        if values.iter().any(|v| v.eps.0.is_some()) {
            N
        } else {
            0
        }
    }
    fn derivative_parts(&self, out: &mut [f64]) {
        out.fill(0.0);
        if let Some(e) = &self.eps.0 {
            for (o, v) in out.iter_mut().zip(e.iter()) {
                *o = *v;
            }
        }
    }
    fn from_parts(re: f64, eps: &[f64]) -> Self {
        let mut e = SVector::<f64, N>::zeros();
        for (d, s) in e.iter_mut().zip(eps) {
            *d = *s;
        }
        DualVec::new(re, Derivative::some(e))
    }
}

impl LinearSolveDual for DualDVec64 {
    fn n_directions(values: &[Self]) -> usize {
        values
            .iter()
            .filter_map(|v| v.eps.0.as_ref().map(|e| e.len()))
            .max()
            .unwrap_or(0)
    }
    fn derivative_parts(&self, out: &mut [f64]) {
        out.fill(0.0);
        if let Some(e) = &self.eps.0 {
            for (o, v) in out.iter_mut().zip(e.iter()) {
                *o = *v;
            }
        }
    }
    fn from_parts(re: f64, eps: &[f64]) -> Self {
        DualVec::new(re, Derivative::some(DVector::from_column_slice(eps)))
    }
}

/// A dual matrix with its real part factored once (dense LU, partial pivoting, faer).
///
/// faer runs sequentially here (`Par::Seq`): the lattices are small (tens to hundreds of
/// panels), where a thread pool costs more than it saves, and the optimiser may run several
/// analyses side by side.
pub struct DualLu<D> {
    n: usize,
    /// Row-major `n × n` dual entries (needed for the `Ȧ x₀` term of every solve).
    a: Vec<D>,
    /// `L` (unit lower, strictly below the diagonal) and `U` (on and above) in one matrix.
    lu: Mat<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
}

impl<D: LinearSolveDual> DualLu<D> {
    /// Factors the real part of the row-major `n × n` matrix `a`.
    ///
    /// Returns [`AeroError::SingularMatrix`] when a pivot of `U` is zero or not finite.
    pub fn new(a: Vec<D>, n: usize) -> Result<Self, AeroError> {
        if a.len() != n * n {
            return Err(AeroError::Dimension(format!(
                "the matrix has {} entries, but n = {n} needs {}",
                a.len(),
                n * n
            )));
        }
        let a0 = Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j].re());
        if let Some((i, v)) = (0..n * n)
            .map(|k| (k, a[k].re()))
            .find(|(_, v)| !v.is_finite())
        {
            return Err(AeroError::NonFinite {
                what: format!("influence coefficient {i}"),
                value: v,
            });
        }
        let mut lu = a0;
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let mut buf = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            Par::Seq,
            Default::default(),
        ));
        factor::lu_in_place(
            lu.as_mut(),
            &mut perm,
            &mut perm_inv,
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        );
        let scale = (0..n).map(|i| lu[(i, i)].abs()).fold(0.0, f64::max);
        for i in 0..n {
            let p = lu[(i, i)];
            if !p.is_finite() || p.abs() <= 1e-14 * scale || scale == 0.0 {
                return Err(AeroError::SingularMatrix { pivot: i, value: p });
            }
        }
        Ok(Self {
            n,
            a,
            lu,
            perm,
            perm_inv,
        })
    }

    /// Solves `A₀ X = R` in place for all columns of `R` (one real factorisation, many
    /// right-hand sides).
    pub fn solve_real_in_place(&self, rhs: MatMut<'_, f64>) {
        let n = self.n;
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let mut buf = MemBuffer::new(solve::solve_in_place_scratch::<usize, f64>(
            n,
            rhs.ncols(),
            Par::Seq,
        ));
        solve::solve_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            rhs,
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }

    /// Solves the transposed system `A₀ᵀ X = R` in place (adjoint solves).
    pub fn solve_real_transpose_in_place(&self, rhs: MatMut<'_, f64>) {
        let n = self.n;
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let mut buf = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f64>(
            n,
            rhs.ncols(),
            Par::Seq,
        ));
        solve::solve_transpose_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            rhs,
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }

    /// The order of the system.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Solves `A x = b` with derivatives: one real solve for `x₀`, then one multi-column solve
    /// of `A₀ ẋ = ḃ − Ȧ x₀` for all derivative directions at once (none for `f64`).
    pub fn solve(&self, b: &[D]) -> Result<Vec<D>, AeroError> {
        let n = self.n;
        if b.len() != n {
            return Err(AeroError::Dimension(format!(
                "the right-hand side has {} entries, but the matrix order is {n}",
                b.len()
            )));
        }
        let mut x0 = Mat::<f64>::from_fn(n, 1, |i, _| b[i].re());
        self.solve_real_in_place(x0.as_mut());
        let x0: Vec<f64> = (0..n).map(|i| x0[(i, 0)]).collect();
        if let Some((i, v)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AeroError::NonFinite {
                what: format!("circulation {i}"),
                value: *v,
            });
        }
        // r = b − A x₀: real part ≈ 0, derivative part = ḃ − Ȧ x₀.
        let r: Vec<D> = (0..n)
            .map(|i| {
                let row = &self.a[i * n..(i + 1) * n];
                let ax = row
                    .iter()
                    .zip(&x0)
                    .fold(D::zero(), |acc, (aij, xj)| acc + aij.clone() * *xj);
                b[i].clone() - ax
            })
            .collect();
        let nd = D::n_directions(&r);
        if nd == 0 {
            return Ok(x0.iter().map(|&v| D::from_parts(v, &[])).collect());
        }
        let mut rhs = Mat::<f64>::zeros(n, nd);
        let mut buf = vec![0.0; nd];
        for (i, ri) in r.iter().enumerate() {
            ri.derivative_parts(&mut buf);
            for (k, v) in buf.iter().enumerate() {
                rhs[(i, k)] = *v;
            }
        }
        self.solve_real_in_place(rhs.as_mut());
        Ok((0..n)
            .map(|i| {
                for (k, v) in buf.iter_mut().enumerate() {
                    *v = rhs[(i, k)];
                }
                D::from_parts(x0[i], &buf)
            })
            .collect())
    }
}

/// Solves the dense row-major system `A x = b` for any [`LinearSolveDual`] type, factoring the
/// real part once (see the module documentation).
pub fn solve_dual<D: LinearSolveDual>(a: &[D], b: &[D]) -> Result<Vec<D>, AeroError> {
    let n = b.len();
    DualLu::new(a.to_vec(), n)?.solve(b)
}
