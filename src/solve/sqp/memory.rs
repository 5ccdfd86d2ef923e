//! The SQP's memory between iterations (CasADi's `Sqpmethod` keeps the
//! same apart from the problem): the QP families, the quasi-Newton matrix,
//! the merit and elastic penalties, the filter, the nonmonotone history,
//! the last iteration's log data and the work vectors.

use super::super::bfgs::Bfgs;
use super::super::family::QpFamily;
use super::super::filter::Filter;
use super::super::iterate::{Bounds, Iterate};
use super::super::log::IterationInfo;
use super::super::regularise::{Prediction, RhoParams};
use super::super::scaled::Scaled;
use super::super::settings::{HessianMode, SqpSettings};
use super::super::vecops::l1_violation;

/// The penalties: `mu` of the ℓ1 merit function (kept in `mu_saved`
/// while in elastic mode) and `rho` of the elastic QP.
pub(crate) struct Penalties {
    pub mu: f64,
    pub mu_saved: f64,
    pub elastic: bool,
    pub rho: f64,
}

impl Penalties {
    /// Enters elastic mode, with `rho` at least ten times the largest
    /// multiplier.
    pub fn enter_elastic(&mut self, lam_max: f64, rho_max: f64) {
        self.elastic = true;
        self.mu_saved = self.mu;
        self.rho = self.rho.max(10.0 * lam_max).min(rho_max);
    }

    /// Back to the plain QP and the merit penalty from before.
    pub fn leave_elastic(&mut self) {
        self.elastic = false;
        self.mu = self.mu_saved;
    }
}

/// Everything the iteration keeps that is not the iterate.
pub(crate) struct Memory {
    /// The QP family of the exact (or BFGS) pattern, and, built on first
    /// use, that of the convexified Hessian when its pattern is wider
    /// (family.rs).
    pub fams: Vec<QpFamily>,
    pub convexified_pattern: Option<(Vec<usize>, Vec<usize>)>,
    pub rho_params: RhoParams,
    pub active: Prediction,
    /// The QP's gradient (the objective's, or zero for a feasibility step,
    /// plus the augmentation's linear term).
    pub gq: Vec<f64>,
    pub bfgs: Option<Bfgs>,
    /// Whether the BFGS matrix was reset after the last failed line search.
    pub bfgs_restarted: bool,
    pub pen: Penalties,
    pub acceptable_count: usize,
    /// (f, ℓ1 violation) of the last iterates, for the nonmonotone test.
    pub history: Vec<(f64, f64)>,
    /// The ℓ1 violation at the starting point.
    pub viol_start: f64,
    pub filter: Filter,
    pub info: IterationInfo,
    /// Work vectors, allocated once.
    pub work: Work,
}

/// Work vectors of one iteration.
pub(crate) struct Work {
    pub gradl: Vec<f64>,
    /// The step and the QP's multipliers.
    pub d: Vec<f64>,
    pub lam_hat: Vec<f64>,
    pub zl_hat: Vec<f64>,
    pub zu_hat: Vec<f64>,
    pub jd: Vec<f64>,
    pub clin: Vec<f64>,
    pub x_trial: Vec<f64>,
    pub c_trial: Vec<f64>,
    pub x_old: Vec<f64>,
    pub g_old: Vec<f64>,
    pub jac_old: Vec<f64>,
    pub ybuf: Vec<f64>,
    pub sbuf: Vec<f64>,
}

impl Memory {
    /// The memory at the first iterate; `None` if the QP family of the
    /// Hessian pattern cannot be built.
    pub fn new(p: &Scaled, b: &Bounds, it: &Iterate, s: &SqpSettings) -> Option<Memory> {
        let (n, m, nj) = (p.n, p.m, b.jr.len());
        // Hessian pattern: the problem's, or dense for BFGS.
        let (hr, hc): (Vec<usize>, Vec<usize>) = match s.hessian {
            HessianMode::Exact => (p.hess_rows.clone(), p.hess_cols.clone()),
            HessianMode::Bfgs => {
                let mut r = Vec::with_capacity(n * (n + 1) / 2);
                let mut cc = Vec::with_capacity(n * (n + 1) / 2);
                for i in 0..n {
                    for j in 0..=i {
                        r.push(i);
                        cc.push(j);
                    }
                }
                (r, cc)
            }
        };
        let main_family = QpFamily::new(&b.qp_data(), hr, hc, s)?;
        let convexified_pattern = match s.hessian {
            HessianMode::Exact => p.hess_convexified.clone(),
            HessianMode::Bfgs => None,
        };
        let viol_start = l1_violation(&it.c, &b.gl, &b.gu);
        let mu = s.penalty_init;
        Some(Memory {
            fams: vec![main_family],
            convexified_pattern,
            rho_params: RhoParams {
                init: s.aug_init,
                max: s.aug_max,
                growth: s.aug_growth,
                fallback_max: s.aug_fallback_max_rho,
            },
            active: Prediction::new(m, n),
            gq: vec![0.0; n],
            bfgs: match s.hessian {
                HessianMode::Bfgs => Some(Bfgs::new(n)),
                HessianMode::Exact => None,
            },
            bfgs_restarted: false,
            pen: Penalties {
                mu,
                mu_saved: mu,
                elastic: false,
                rho: s.elastic_penalty,
            },
            acceptable_count: 0,
            history: Vec::with_capacity(s.nonmonotone_memory),
            viol_start,
            filter: Filter::new(viol_start, s.filter_theta_max),
            info: IterationInfo {
                iter: 0,
                objective: 0.0,
                inf_pr: 0.0,
                inf_du: 0.0,
                penalty: mu,
                step_norm: 0.0,
                delta: 0.0,
                rho_aug: 0.0,
                alpha: 0.0,
                qp_iterations: 0,
                qp_working_set: false,
                feasibility: false,
                ls_trials: 0,
                soc: false,
                elastic: false,
            },
            work: Work {
                gradl: vec![0.0; n],
                d: vec![0.0; n],
                lam_hat: vec![0.0; m],
                zl_hat: vec![0.0; n],
                zu_hat: vec![0.0; n],
                jd: vec![0.0; m],
                clin: vec![0.0; m],
                x_trial: vec![0.0; n],
                c_trial: vec![0.0; m],
                x_old: vec![0.0; n],
                g_old: vec![0.0; n],
                jac_old: vec![0.0; nj],
                ybuf: vec![0.0; n],
                sbuf: vec![0.0; n],
            },
        })
    }
}
