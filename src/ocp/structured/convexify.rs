//! Structure-preserving convexification of the Lagrangian Hessian: the
//! mechanism lives here, where the block structure is known; the policy
//! (when to convexify, and how) belongs to the optimiser.
//!
//! The interface the optimiser drives:
//!
//! - [`StructuredNlp::set_convexify`] chooses what `Nlp::hessian_values`
//!   returns: the exact Hessian ([`Convexify::None`], the default) on the
//!   exact pattern, or every block's local Hessian made positive
//!   semidefinite ([`Convexify::Mirror`], [`Convexify::Project`]) on the
//!   dense-block pattern.
//! - With the exact default, the optimiser may ask for the projected blocks
//!   when it cannot convexify the exact Hessian itself:
//!   `Nlp::hessian_values_convexified` fills them in the pattern of
//!   `Nlp::hessian_structure_convexified` (the dense-block pattern, when it
//!   is wider than the exact one), reusing the blocks' second derivatives of
//!   the exact Hessian at the same `(x, obj_factor, λ)`.
//!
//! [`StructuredNlp::set_convexify`]: super::StructuredNlp::set_convexify

use super::BlockWork;

/// Structure-preserving convexification of the Lagrangian Hessian
/// (Verschueren, Zanon, Quirynen & Diehl 2017, "Sparsity preserving
/// convexification"): each block's local Hessian at each point is replaced
/// by a positive semidefinite one with the same eigenvectors. Since the NLP
/// Hessian is `Σ_k M_kᵀ H_k M_k`, it is then positive semidefinite too, and
/// the QP stays convex without a global `δI` shift that would damp every
/// direction alike.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Convexify {
    /// The exact Hessian (the optimiser convexifies it: augmented
    /// Lagrangian, else the projected blocks of
    /// `Nlp::hessian_values_convexified`, else a shift). The default: the
    /// free-final-time collocation Hessian is indefinite in the full space
    /// (bilinear duration × rate terms) but positive definite on the null
    /// space of the defect Jacobian near a solution, and convexifying each
    /// block always over-damps the duration direction, which leaves the
    /// optimiser only linear convergence on such problems.
    #[default]
    None,
    /// Eigenvalues λ → |λ| (mirroring).
    Mirror,
    /// Eigenvalues λ → max(λ, 0) (projection).
    Project,
}

/// Applies [`Convexify`] to `np` dense lower triangles of size `n`, stored
/// interleaved (`dense[e * np + k]`).
fn convexify_blocks(n: usize, np: usize, dense: &mut [f64], how: Convexify) {
    if n == 0 {
        return;
    }
    let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
    for k in 0..np {
        for i in 0..n {
            for j in 0..=i {
                let v = dense[(i * (i + 1) / 2 + j) * np + k];
                m[(i, j)] = v;
                m[(j, i)] = v;
            }
        }
        let eig = nalgebra::SymmetricEigen::new(m.clone());
        if eig.eigenvalues.iter().all(|&l| l >= 0.0) {
            continue;
        }
        let lam = eig.eigenvalues.map(|l| match how {
            Convexify::Mirror => l.abs(),
            _ => l.max(0.0),
        });
        let q = &eig.eigenvectors;
        let r = q * nalgebra::DMatrix::from_diagonal(&lam) * q.transpose();
        for i in 0..n {
            for j in 0..=i {
                dense[(i * (i + 1) / 2 + j) * np + k] = r[(i, j)];
            }
        }
    }
}

impl BlockWork {
    /// Copies the block's local Hessians (`hess`, pattern order) into their
    /// dense triangles and applies `how` to each point's triangle.
    pub(super) fn convexify(&mut self, np: usize, how: Convexify) {
        self.dense.iter_mut().for_each(|v| *v = 0.0);
        for (e, pos) in self.dense_pos.iter().enumerate() {
            if let Some(d) = pos {
                self.dense[d * np..(d + 1) * np].copy_from_slice(&self.hess[e * np..(e + 1) * np]);
            }
        }
        convexify_blocks(self.n_dense, np, &mut self.dense, how);
    }
}
