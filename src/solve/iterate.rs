//! What an NLP method iterates on: the problem's bounds (fixed), the
//! iterate (point, function values, derivatives and multipliers), and the
//! unscaled [`Solution`] made from them when the solve ends.

use super::kkt::{kkt, Kkt, KktInput};
use super::qp::QpData;
use super::scaled::Scaled;
use super::solution::{Info, Solution, Status};
use super::vecops::{all_finite, grad_lagrangian};

/// Variable and constraint bounds and the Jacobian pattern of the scaled
/// problem.
pub(crate) struct Bounds {
    pub xl: Vec<f64>,
    pub xu: Vec<f64>,
    pub gl: Vec<f64>,
    pub gu: Vec<f64>,
    pub jr: Vec<usize>,
    pub jc: Vec<usize>,
}

impl Bounds {
    /// The data every QP of the problem shares.
    pub fn qp_data(&self) -> QpData<'_> {
        QpData {
            n: self.xl.len(),
            m: self.gl.len(),
            jac_rows: &self.jr,
            jac_cols: &self.jc,
            xl: &self.xl,
            xu: &self.xu,
            gl: &self.gl,
            gu: &self.gu,
        }
    }
}

/// One iterate of the scaled problem: `x`, `f(x)`, `∇f(x)`, `c(x)`, the
/// Jacobian values and the multipliers `(λ, z_L, z_U)`.
pub(crate) struct Iterate {
    pub x: Vec<f64>,
    pub f: f64,
    pub g: Vec<f64>,
    pub c: Vec<f64>,
    pub jac: Vec<f64>,
    pub lam: Vec<f64>,
    pub zl: Vec<f64>,
    pub zu: Vec<f64>,
}

impl Iterate {
    /// Whether the function values and derivatives are all finite.
    pub fn finite(&self) -> bool {
        self.f.is_finite() && all_finite(&self.g) && all_finite(&self.c) && all_finite(&self.jac)
    }

    /// The objective, its gradient, the constraints and the Jacobian at `x`.
    pub fn evaluate(&mut self, p: &mut Scaled) {
        self.f = p.objective(&self.x);
        p.gradient(&self.x, &mut self.g);
        p.constraints(&self.x, &mut self.c);
        p.jacobian(&self.x, &mut self.jac);
    }

    /// `∇f + Jᵀλ` for the multipliers `lam` into `out`.
    pub fn grad_lagrangian(&self, b: &Bounds, lam: &[f64], out: &mut [f64]) {
        grad_lagrangian(&b.jr, &b.jc, &self.jac, &self.g, lam, out);
    }

    /// The KKT residuals at `x` with multipliers `(lambda, z_lower,
    /// z_upper)`, given `grad_lag = ∇f + Jᵀλ`.
    pub fn residuals(&self, p: &Scaled, b: &Bounds, grad_lag: &[f64], mult: Multipliers) -> Kkt {
        kkt(&KktInput {
            x: &self.x,
            xl: &b.xl,
            xu: &b.xu,
            c: &self.c,
            gl: &b.gl,
            gu: &b.gu,
            grad_lag,
            lambda: mult.lambda,
            z_lower: mult.z_lower,
            z_upper: mult.z_upper,
            dx: &p.dx,
            sf: p.sf,
            sc: &p.sc,
        })
    }
}

/// Borrowed multipliers `(λ, z_L, z_U)`.
#[derive(Clone, Copy)]
pub(crate) struct Multipliers<'a> {
    pub lambda: &'a [f64],
    pub z_lower: &'a [f64],
    pub z_upper: &'a [f64],
}

/// Unscales the iterate into a [`Solution`] with `status`.
pub(crate) fn finish(
    p: &mut Scaled,
    status: Status,
    iterations: usize,
    it: &Iterate,
    r: Kkt,
) -> Solution {
    let (n, m) = (p.n, p.m);
    let mut x = vec![0.0; n];
    p.to_unscaled(&it.x, &mut x);
    let constraints: Vec<f64> = (0..m).map(|j| it.c[j] / p.sc[j]).collect();
    let lambda: Vec<f64> = (0..m).map(|j| it.lam[j] * p.sc[j] / p.sf).collect();
    let z_lower: Vec<f64> = (0..n).map(|i| it.zl[i] / (p.dx[i] * p.sf)).collect();
    let z_upper: Vec<f64> = (0..n).map(|i| it.zu[i] / (p.dx[i] * p.sf)).collect();
    Solution {
        status,
        x,
        lambda,
        z_lower,
        z_upper,
        constraints,
        objective: it.f / p.sf,
        message: None,
        info: Info {
            iterations,
            constraint_violation: r.inf_pr_unscaled,
            inf_du: r.inf_du_unscaled,
            kkt_error: r.error,
            ..p.info.clone()
        },
    }
}

/// The solution of a problem that could not be started.
pub(crate) fn invalid(n: usize, m: usize, message: String) -> Solution {
    Solution {
        status: Status::InvalidProblem,
        x: vec![f64::NAN; n],
        lambda: vec![0.0; m],
        z_lower: vec![0.0; n],
        z_upper: vec![0.0; n],
        constraints: vec![f64::NAN; m],
        objective: f64::NAN,
        message: Some(message),
        info: Info {
            constraint_violation: f64::NAN,
            inf_du: f64::NAN,
            kkt_error: f64::NAN,
            ..Info::default()
        },
    }
}
