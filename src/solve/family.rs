//! One QP family of the SQP: a Hessian pattern and everything built on it —
//! the Clarabel problem (plain and elastic), the augmentation `J_AᵀJ_A` on
//! its `P` pattern, and the sparse-Cholesky regulariser with its symbolic
//! analysis.
//!
//! The solver keeps one family on the exact Hessian pattern and, when the
//! problem's structure-preserving convexification fills a wider pattern
//! ([`super::Nlp::hessian_structure_convexified`]), a second one built on
//! first use for the iterations that need it: the fill of a convexified
//! block (several times the exact pattern's entries) is paid for only where
//! it is used.

use super::qp::{Qp, QpData};
use super::regularise::{Augmentation, DeltaParams, Regulariser};
use super::settings::{HessianMode, SqpSettings};

/// The QPs, augmentation and regulariser of one Hessian pattern.
pub(crate) struct QpFamily {
    /// Hessian pattern (lower or upper triangle, as the problem gives it).
    pub hess_rows: Vec<usize>,
    pub hess_cols: Vec<usize>,
    /// Hessian values on that pattern.
    pub hvals: Vec<f64>,
    /// The augmentation's extra `P` entries.
    pub extra: Vec<(usize, usize)>,
    pub qp: Qp,
    /// The elastic QP, built on first use.
    pub eqp: Option<Qp>,
    pub aug: Option<Augmentation>,
    /// `None` for BFGS.
    pub reg: Option<Regulariser>,
}

impl QpFamily {
    /// Builds the family; `None` if the regulariser's symbolic analysis
    /// fails.
    pub fn new(
        d: &QpData,
        hess_rows: Vec<usize>,
        hess_cols: Vec<usize>,
        s: &SqpSettings,
    ) -> Option<QpFamily> {
        let use_aug = s.convexify_augmented && s.hessian == HessianMode::Exact;
        let extra = if use_aug {
            Augmentation::pattern(d.m, d.jac_rows, d.jac_cols, s.aug_max_row_nnz)
        } else {
            Vec::new()
        };
        let qp = Qp::new(
            &d.pattern(&hess_rows, &hess_cols, &extra),
            false,
            s.qp_max_iter,
            s.qp_tol,
            s.qp_refine,
            s.qp_equilibrate,
        );
        let aug = if use_aug {
            Augmentation::new(
                d.m,
                d.jac_rows,
                d.jac_cols,
                s.aug_max_row_nnz,
                qp.diag_positions(),
                qp.p_upper().2.len(),
                |r, c| qp.p_position(r, c),
            )
        } else {
            None
        };
        let reg = match s.hessian {
            HessianMode::Exact => {
                let (cp, rv, _) = qp.p_upper();
                let params = DeltaParams {
                    init: s.delta_init,
                    min: s.delta_min,
                    max: s.delta_max,
                    growth: s.delta_growth,
                };
                Some(Regulariser::new(cp, rv, params)?)
            }
            HessianMode::Bfgs => None,
        };
        Some(QpFamily {
            hvals: vec![0.0; hess_rows.len()],
            hess_rows,
            hess_cols,
            extra,
            qp,
            eqp: None,
            aug,
            reg,
        })
    }
}
