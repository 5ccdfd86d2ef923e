//! The nonlinear program interface, in the style of IPOPT's `TNLP`
//! (Wächter & Biegler 2006): every quantity is written in place into
//! caller-owned buffers, and the sparsity patterns of the Jacobian and of the
//! Hessian of the Lagrangian are fixed once, before the first evaluation.
//!
//! The problem is
//!
//! ```text
//! minimise f(x)  subject to  gl <= c(x) <= gu,  xl <= x <= xu
//! ```
//!
//! with `gl[j] == gu[j]` meaning an equality and `±inf` meaning "no bound".
//! The Lagrangian is `L = obj_factor * f + Σ lambda_j c_j`; bound multipliers
//! follow IPOPT's convention `∇f + Jᵀλ − z_L + z_U = 0`.

/// A smooth nonlinear program with sparse first and second derivatives.
pub trait Nlp {
    /// Number of variables.
    fn n(&self) -> usize;
    /// Number of constraints.
    fn m(&self) -> usize;
    /// Writes the variable bounds (`±inf` allowed).
    fn variable_bounds(&self, xl: &mut [f64], xu: &mut [f64]);
    /// Writes the constraint bounds (`gl == gu`: equality; `±inf` allowed).
    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]);
    /// Writes the starting point.
    fn initial_point(&self, x: &mut [f64]);
    /// The objective `f(x)`.
    fn objective(&mut self, x: &[f64]) -> f64;
    /// Writes the objective gradient `∇f(x)`.
    fn gradient(&mut self, x: &[f64], g: &mut [f64]);
    /// Writes the constraint values `c(x)`.
    fn constraints(&mut self, x: &[f64], c: &mut [f64]);
    /// The Jacobian pattern as `(rows, cols)` triplets; fixed for the whole
    /// solve. Repeated entries are summed.
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>);
    /// Writes the Jacobian values in the order of [`Nlp::jacobian_structure`].
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]);
    /// The pattern of the lower triangle (`row >= col`) of the Hessian of the
    /// Lagrangian; fixed. Repeated entries are summed.
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>);
    /// Hessian of `obj_factor * f + Σ lambda_i c_i`, in the order of
    /// [`Nlp::hessian_structure`].
    fn hessian_values(&mut self, x: &[f64], obj_factor: f64, lambda: &[f64], vals: &mut [f64]);
    /// Optional: a positive semidefinite *structure-preserving* substitute
    /// for the Hessian of the Lagrangian, in the pattern of
    /// [`Nlp::hessian_structure_convexified`] (or of
    /// [`Nlp::hessian_structure`] if that is `None`), used by the SQP only
    /// when the exact Hessian cannot be convexified on the null space of the
    /// equality constraints (see `regularise.rs`). Returns `false` (the
    /// default) if the problem offers none.
    fn hessian_values_convexified(
        &mut self,
        _x: &[f64],
        _obj_factor: f64,
        _lambda: &[f64],
        _vals: &mut [f64],
    ) -> bool {
        false
    }
    /// Optional: the lower-triangle pattern of
    /// [`Nlp::hessian_values_convexified`] when it is wider than
    /// [`Nlp::hessian_structure`] (convexifying may fill entries that are
    /// zero in the exact Hessian); fixed. `None` (the default): the same
    /// pattern. The SQP then keeps a second QP on this pattern for the
    /// iterations that need it, and the exact, sparser one for the others.
    fn hessian_structure_convexified(&self) -> Option<(Vec<usize>, Vec<usize>)> {
        None
    }
    /// A name for variable `i`, used in logs and reports.
    fn variable_name(&self, i: usize) -> String {
        format!("x[{i}]")
    }
    /// A name for constraint `j`, used in logs and reports.
    fn constraint_name(&self, j: usize) -> String {
        format!("c[{j}]")
    }
    /// Optional hint: a per-variable scale (typical magnitude), `None` =
    /// automatic.
    fn variable_scaling(&self) -> Option<Vec<f64>> {
        None
    }
}
