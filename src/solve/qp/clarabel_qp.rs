//! The QP by Clarabel (Goulart & Chen 2024), the only file that knows
//! about it: an interior-point method for the conic form.
//!
//! The Clarabel problem is built once, on the first solve (its
//! equilibration is computed from that first data and kept, as Clarabel's
//! `update_*` API requires), and afterwards only `P`, `q`, `A` and `b` are
//! overwritten in place: the KKT sparsity pattern, its AMD ordering and the
//! symbolic LDLᵀ factorisation are reused for every later QP. Presolve is
//! off (it would forbid updates) and structural zeros are kept.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use super::csc::Csc;
use super::{ConicQp, QpSolver, QpStatus};

/// Clarabel's tolerances and options for the QPs of one family.
pub(crate) struct ClarabelOptions {
    pub max_iter: u32,
    pub tol: f64,
    /// Iterative refinement of each KKT solve.
    pub refine: bool,
    /// Ruiz equilibration of the data.
    pub equilibrate: bool,
}

/// Clarabel on the QPs of one pattern.
pub(crate) struct ClarabelQp {
    settings: DefaultSettings<f64>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
    /// Set to stop Clarabel at its next iteration (its termination
    /// callback reads it).
    stop: Arc<AtomicBool>,
    /// `true` when the last preparation had to build the solver.
    pub rebuilt: bool,
    /// Clarabel's status of the last solve (or its setup error), for
    /// messages.
    pub last_status: String,
    iterations: usize,
}

fn csc(m: &Csc) -> CscMatrix<f64> {
    CscMatrix::new(
        m.m,
        m.n,
        m.colptr.clone(),
        m.rowval.clone(),
        m.nzval.clone(),
    )
}

impl ClarabelQp {
    /// For a conic form whose first `n_zero` of `n_rows` rows are the zero
    /// cone and the rest the nonnegative cone.
    pub fn new(n_zero: usize, n_rows: usize, o: &ClarabelOptions) -> ClarabelQp {
        let mut cones = Vec::new();
        if n_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_zero));
        }
        if n_rows > n_zero {
            cones.push(SupportedConeT::NonnegativeConeT(n_rows - n_zero));
        }
        let settings = DefaultSettings::<f64> {
            verbose: false,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            max_iter: o.max_iter,
            tol_gap_abs: o.tol,
            tol_gap_rel: o.tol,
            tol_feas: o.tol,
            tol_ktratio: o.tol.max(1e-10),
            iterative_refinement_enable: o.refine,
            equilibrate_enable: o.equilibrate,
            ..DefaultSettings::default()
        };
        ClarabelQp {
            settings,
            cones,
            solver: None,
            stop: Arc::new(AtomicBool::new(false)),
            rebuilt: false,
            last_status: String::new(),
            iterations: 0,
        }
    }

    /// Drops the Clarabel problem so that the next solve rebuilds it (new
    /// equilibration from the current data).
    pub fn reset(&mut self) {
        self.solver = None;
    }

    /// The flag that stops a running solve at its next iteration.
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// Updates Clarabel's data in place, or builds the solver (first solve,
    /// or an update refused). `false` on a setup error.
    pub fn prepare(&mut self, qp: &ConicQp) -> bool {
        self.rebuilt = false;
        let updated = match self.solver.as_mut() {
            Some(s) => {
                s.update_P(&qp.p.nzval).is_ok()
                    && s.update_q(&qp.q).is_ok()
                    && s.update_A(&qp.a.nzval).is_ok()
                    && s.update_b(&qp.b).is_ok()
            }
            None => false,
        };
        if !updated {
            match DefaultSolver::new(
                &csc(&qp.p),
                &qp.q,
                &csc(&qp.a),
                &qp.b,
                &self.cones,
                self.settings.clone(),
            ) {
                Ok(mut s) => {
                    let stop = self.stop.clone();
                    s.set_termination_callback(move |_| stop.load(Ordering::Relaxed));
                    self.solver = Some(s);
                }
                Err(e) => {
                    self.last_status = format!("setup error: {e:?}");
                    return false;
                }
            }
            self.rebuilt = true;
        }
        self.stop.store(false, Ordering::Relaxed);
        true
    }

    /// Runs the prepared solver.
    pub fn run(&mut self) {
        if let Some(solver) = self.solver.as_mut() {
            solver.solve();
        }
    }

    /// The outcome of the last run: `Solved` only with a finite solution.
    pub fn status(&mut self) -> QpStatus {
        let Some(solver) = self.solver.as_ref() else {
            return QpStatus::Failed;
        };
        let sol = &solver.solution;
        self.iterations = sol.iterations as usize;
        self.last_status = format!("{:?}", sol.status);
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return QpStatus::Infeasible
            }
            _ => return QpStatus::Failed,
        }
        if sol.x.iter().any(|v| !v.is_finite()) {
            return QpStatus::Failed;
        }
        QpStatus::Solved
    }

    /// The rows active at the last solution: the zero cone, and the rows
    /// whose multiplier exceeds their slack (strict complementarity decides
    /// at an interior-point solution).
    pub fn active_rows(&self, n_zero: usize) -> Option<Vec<bool>> {
        let sol = &self.solver.as_ref()?.solution;
        Some(
            (0..sol.z.len())
                .map(|r| r < n_zero || sol.z[r] > sol.s[r])
                .collect(),
        )
    }
}

impl QpSolver for ClarabelQp {
    fn solve(&mut self, qp: &ConicQp) -> QpStatus {
        if !self.prepare(qp) {
            return QpStatus::Failed;
        }
        self.run();
        self.status()
    }

    fn solution(&self) -> (&[f64], &[f64]) {
        match self.solver.as_ref() {
            Some(s) => (&s.solution.x, &s.solution.z),
            None => (&[], &[]),
        }
    }

    fn iterations(&self) -> usize {
        self.iterations
    }
}
