//! Primal-dual interior-point method, the algorithm of IPOPT (Wächter &
//! Biegler, "On the implementation of an interior-point filter line-search
//! algorithm for large-scale nonlinear programming", Math. Program. 106,
//! 2006; equation numbers below are theirs):
//!
//! - Inequalities `gl ≤ c(x) ≤ gu` get slacks `s`, `c(x) − s = 0`; bounds
//!   on `x` and `s` enter the barrier problem
//!   `min φ_μ = f − μ Σ ln(x − xl) − μ Σ ln(xu − x) − …` (eq. 3), with
//!   IPOPT's damping `κ_d μ` on one-sided bounds. Fixed variables are
//!   removed from the step.
//! - Each iteration solves the primal-dual Newton system (eq. 13) with the
//!   slack block eliminated (see [`linear`]), with IPOPT's inertia
//!   correction (§3.1, Algorithm IC): `δ_w` is raised until the matrix has
//!   `n` positive and `m` negative pivots, so that the step is a descent
//!   direction of the barrier problem in the null space of `J`.
//! - Fraction-to-the-boundary rule `τ = max(τ_min, 1 − μ)` for the primal
//!   and (separately) the bound-multiplier steps (eq. 15).
//! - Filter line search on `(θ, φ_μ)`, `θ = ‖c(x) − s‖₁`, with the
//!   switching rule, Armijo f-type steps and second-order corrections
//!   (§2.3–2.4, see [`super::filter`]).
//! - Barrier update: monotone Fiacco–McCormick (eq. 7, `κ_μ = 0.2`,
//!   `θ_μ = 1.5`) once the barrier problem is solved to `κ_ε μ`; or
//!   adaptive (Nocedal, Wächter & Waltz 2009, LOQO's rule
//!   `μ = σ · avg(z·gap)` with `σ = 0.1 min(0.05 (1 − ξ)/ξ, 2)³`), which
//!   falls back to the monotone rule while the KKT error does not decrease.
//! - Bound multipliers are kept within `κ_Σ` of `μ/gap` (eq. 16).
//! - When the line search cannot find an acceptable step, a feasibility
//!   restoration phase (§3.3, see [`restoration`]) minimises the constraint
//!   violation near the current point and returns to the filter.
//! - Termination on the same scaled KKT error and unscaled tolerances as
//!   the SQP (see [`super::kkt`]), so both methods report the same
//!   measure, and IPOPT's diverging-iterates test.
//!
//! It works on the scaled problem of [`super::scaled`] and shares the
//! SQP's start (scaling, least-squares multipliers), filter, KKT
//! residuals and [`Solution`] assembly.

mod linear;
mod restoration;

use super::filter::{Filter, Verdict};
use super::iterate::{finish, Bounds, Iterate, Multipliers};
use super::kkt::Kkt;
use super::log::{header, IterationInfo};
use super::nlp::Nlp;
use super::scaled::Scaled;
use super::settings::{BarrierUpdate, PrintLevel, SqpSettings};
use super::solution::{Solution, Status};
use super::sqp::{setup, termination, Sqp, WarmStart};
use linear::{Inertia, KktSystem};
use std::time::Instant;

/// IPOPT's `kappa_d`: damping of one-sided bounds in the barrier function.
const KAPPA_D: f64 = 1e-5;
/// IPOPT's `kappa_soc`: a second-order correction must reduce θ by this.
const KAPPA_SOC: f64 = 0.99;
/// IPOPT's `max_soc`.
const MAX_SOC: usize = 4;
/// IPOPT's `barrier_tol_factor` κ_ε.
const KAPPA_EPS: f64 = 10.0;
/// IPOPT's `mu_linear_decrease_factor` κ_μ and `mu_superlinear_decrease_power` θ_μ.
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
/// Static regularisation δ_c of the equality rows (removed by refinement),
/// and the largest it is raised to (×100 at a time) when the line search
/// finds no acceptable step: a larger δ_c makes the refinement stop
/// earlier on an ill-conditioned system, which damps the step in the
/// directions of nearly dependent constraints. It falls back ×10 per
/// accepted step.
const DELTA_C: f64 = 1e-7;
const DELTA_C_MAX: f64 = 1e-3;
/// IPOPT's `jacobian_regularization_value`, for a singular matrix:
/// `δ_c = 1e-8 μ^{1/4}`.
const DELTA_C_SINGULAR: f64 = 1e-8;
/// Iterations the adaptive barrier update may go without a sufficient
/// decrease of the KKT error (by `ADAPTIVE_DECREASE`) before it switches to
/// the monotone rule (IPOPT's `adaptive_mu_kkterror_red_iters`, `_fact`).
const ADAPTIVE_ITERS: usize = 4;
const ADAPTIVE_DECREASE: f64 = 0.9999;

/// Where each bounded quantity of the primal vector `y = (x, s)` sits and
/// how the constraints are classified.
pub(crate) struct Layout {
    pub n: usize,
    pub m: usize,
    /// `xl = xu`: the variable is a constant.
    pub fixed: Vec<bool>,
    /// `gl = gu`.
    pub eq: Vec<bool>,
    /// No bound at all: the row is decoupled and its multiplier is 0.
    pub off: Vec<bool>,
    /// Bounds of `y` (length `n + m`; slacks of equality rows unused).
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub has_lo: Vec<bool>,
    pub has_hi: Vec<bool>,
}

impl Layout {
    pub fn new(b: &Bounds) -> Layout {
        let (n, m) = (b.xl.len(), b.gl.len());
        let fixed: Vec<bool> = (0..n).map(|i| b.xl[i] == b.xu[i]).collect();
        let eq: Vec<bool> = (0..m).map(|j| b.gl[j] == b.gu[j]).collect();
        let off: Vec<bool> = (0..m)
            .map(|j| !b.gl[j].is_finite() && !b.gu[j].is_finite())
            .collect();
        let lo: Vec<f64> = b.xl.iter().chain(&b.gl).copied().collect();
        let hi: Vec<f64> = b.xu.iter().chain(&b.gu).copied().collect();
        let used = |k: usize| if k < n { !fixed[k] } else { !eq[k - n] };
        let has_lo = (0..n + m).map(|k| used(k) && lo[k].is_finite()).collect();
        let has_hi = (0..n + m).map(|k| used(k) && hi[k].is_finite()).collect();
        Layout {
            n,
            m,
            fixed,
            eq,
            off,
            lo,
            hi,
            has_lo,
            has_hi,
        }
    }

    /// `c_j(x) − s_j` (inequalities), `c_j − gl_j` (equalities), 0 (rows off).
    pub fn residual(&self, c: &[f64], y: &[f64], j: usize) -> f64 {
        if self.off[j] {
            0.0
        } else if self.eq[j] {
            c[j] - self.lo[self.n + j]
        } else {
            c[j] - y[self.n + j]
        }
    }

    /// `θ = ‖c(x) − s‖₁` at `(c, y)`.
    pub fn theta(&self, c: &[f64], y: &[f64]) -> f64 {
        (0..self.m).map(|j| self.residual(c, y, j).abs()).sum()
    }

    /// Sets the slacks of the rows without bounds to `c`: they only track it.
    pub fn track_free_rows(&self, c: &[f64], y: &mut [f64]) {
        for j in 0..self.m {
            if self.off[j] {
                y[self.n + j] = c[j];
            }
        }
    }

    /// The value an interior point takes for `v` (IPOPT's `bound_push` and
    /// `bound_frac`, §3.6): at least `κ₁ max(1, |l|)` and `κ₂ (u − l)`
    /// inside each bound.
    fn push(&self, k: usize, v: f64, push: f64) -> f64 {
        let (l, u) = (self.lo[k], self.hi[k]);
        match (self.has_lo[k], self.has_hi[k]) {
            (true, true) => {
                let pl = (push * l.abs().max(1.0)).min(push * (u - l));
                let pu = (push * u.abs().max(1.0)).min(push * (u - l));
                if l + pl < u - pu {
                    v.clamp(l + pl, u - pu)
                } else {
                    0.5 * (l + u)
                }
            }
            (true, false) => v.max(l + push * l.abs().max(1.0)),
            (false, true) => v.min(u - push * u.abs().max(1.0)),
            (false, false) => v,
        }
    }
}

/// The iterate of the interior-point method: the SQP's [`Iterate`] (whose
/// `x` is the first `n` entries of `y`) plus the slacks and the bound
/// multipliers of the whole primal vector.
pub(crate) struct State {
    pub it: Iterate,
    /// `(x, s)`.
    pub y: Vec<f64>,
    pub zlo: Vec<f64>,
    pub zhi: Vec<f64>,
    pub mu: f64,
}

impl State {
    /// The barrier function `φ_μ` at `(f, y)` (`NaN` outside the bounds).
    pub fn barrier(&self, l: &Layout, f: f64, y: &[f64]) -> f64 {
        let mu = self.mu;
        let mut phi = f;
        for k in 0..y.len() {
            let (dl, du) = (y[k] - l.lo[k], l.hi[k] - y[k]);
            match (l.has_lo[k], l.has_hi[k]) {
                (true, true) => phi -= mu * (dl.ln() + du.ln()),
                (true, false) => phi += mu * (KAPPA_D * dl - dl.ln()),
                (false, true) => phi += mu * (KAPPA_D * du - du.ln()),
                (false, false) => {}
            }
        }
        if phi.is_nan() {
            f64::NAN
        } else {
            phi
        }
    }

    /// The barrier terms' gradient at `y`, entry `k`.
    fn barrier_gradient(&self, l: &Layout, k: usize) -> f64 {
        let mu = self.mu;
        let (dl, du) = (self.y[k] - l.lo[k], l.hi[k] - self.y[k]);
        match (l.has_lo[k], l.has_hi[k]) {
            (true, true) => -mu / dl + mu / du,
            (true, false) => mu * (KAPPA_D - 1.0 / dl),
            (false, true) => -mu * (KAPPA_D - 1.0 / du),
            (false, false) => 0.0,
        }
    }

    /// `Σ_k = z_lo/(y − lo) + z_hi/(hi − y)`.
    fn sigma(&self, l: &Layout, k: usize) -> f64 {
        let mut s = 0.0;
        if l.has_lo[k] {
            s += self.zlo[k] / (self.y[k] - l.lo[k]);
        }
        if l.has_hi[k] {
            s += self.zhi[k] / (l.hi[k] - self.y[k]);
        }
        s
    }

    /// Copies `x` and the bound multipliers of `x` into the iterate, with
    /// the multipliers of fixed variables made from `∇f + Jᵀλ` (their
    /// bounds are both active), and returns the KKT residuals.
    fn residuals(&mut self, p: &Scaled, b: &Bounds, l: &Layout, gradl: &mut [f64]) -> Kkt {
        let n = l.n;
        self.it.x.copy_from_slice(&self.y[..n]);
        self.it.grad_lagrangian(b, &self.it.lam, gradl);
        for i in 0..n {
            if l.fixed[i] {
                self.it.zl[i] = gradl[i].max(0.0);
                self.it.zu[i] = (-gradl[i]).max(0.0);
            } else {
                self.it.zl[i] = self.zlo[i];
                self.it.zu[i] = self.zhi[i];
            }
        }
        let mult = Multipliers {
            lambda: &self.it.lam,
            z_lower: &self.it.zl,
            z_upper: &self.it.zu,
        };
        self.it.residuals(p, b, gradl, mult)
    }

    /// The optimality error of the barrier problem (eq. 5 with μ):
    /// stationarity in `x` and `s`, `‖c − s‖∞` and `‖z·gap − μ‖∞`, the
    /// first and last divided by IPOPT's `s_d`.
    fn barrier_error(&self, l: &Layout, gradl: &[f64], mu: f64) -> f64 {
        let (n, m) = (l.n, l.m);
        let (mut du, mut pr, mut co, mut l1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for k in 0..n + m {
            let stat = if k < n {
                if l.fixed[k] {
                    0.0
                } else {
                    gradl[k] - self.zlo[k] + self.zhi[k]
                }
            } else if l.eq[k - n] || l.off[k - n] {
                0.0
            } else {
                -self.it.lam[k - n] - self.zlo[k] + self.zhi[k]
            };
            du = du.max(stat.abs());
            if l.has_lo[k] {
                co = co.max((self.zlo[k] * (self.y[k] - l.lo[k]) - mu).abs());
                l1 += self.zlo[k];
            }
            if l.has_hi[k] {
                co = co.max((self.zhi[k] * (l.hi[k] - self.y[k]) - mu).abs());
                l1 += self.zhi[k];
            }
        }
        for j in 0..m {
            pr = pr.max(l.residual(&self.it.c, &self.y, j).abs());
            l1 += self.it.lam[j].abs();
        }
        let s_d = (l1 / (m + 2 * n).max(1) as f64).max(100.0) / 100.0;
        (du / s_d).max(pr).max(co / s_d)
    }

    /// LOQO's barrier parameter (Vanderbei & Shanno 1999) at the iterate:
    /// `σ · avg`, `avg` the average complementarity product, `ξ` the
    /// smallest over `avg`, `σ = 0.1 min(0.05 (1 − ξ)/ξ, 2)³`.
    fn loqo_mu(&self, l: &Layout) -> f64 {
        let (mut sum, mut min, mut count) = (0.0, f64::INFINITY, 0usize);
        for k in 0..self.y.len() {
            for (has, prod) in [
                (l.has_lo[k], self.zlo[k] * (self.y[k] - l.lo[k])),
                (l.has_hi[k], self.zhi[k] * (l.hi[k] - self.y[k])),
            ] {
                if has {
                    sum += prod;
                    min = f64::min(min, prod);
                    count += 1;
                }
            }
        }
        if count == 0 {
            return 0.0;
        }
        let avg = sum / count as f64;
        let xi = (min / avg).clamp(1e-300, 1.0);
        let sigma = 0.1 * (0.05 * (1.0 - xi) / xi).min(2.0).powi(3);
        sigma * avg
    }
}

/// A search direction: the primal step, `dλ`, the bound-multiplier steps.
struct Direction {
    dy: Vec<f64>,
    dlam: Vec<f64>,
    dzlo: Vec<f64>,
    dzhi: Vec<f64>,
}

impl Direction {
    fn new(n: usize, m: usize) -> Direction {
        Direction {
            dy: vec![0.0; n + m],
            dlam: vec![0.0; m],
            dzlo: vec![0.0; n + m],
            dzhi: vec![0.0; n + m],
        }
    }
}

/// The Newton system at one iterate: the factored matrix, the slack
/// elimination's data and the right-hand side's stationarity part.
struct Newton {
    kkt: KktSystem,
    hess: Vec<f64>,
    sigma: Vec<f64>,
    e: Vec<f64>,
    perturb: Vec<bool>,
    /// `D_j = Σ_s + δ_w` and `r̃_s,j = −λ_j + ∇_s(barrier)` of the
    /// inequality rows.
    dslack: Vec<f64>,
    rs: Vec<f64>,
    /// `−(∇f + Jᵀλ + ∇_x(barrier))` of the non-fixed variables.
    rx: Vec<f64>,
    rhs: Vec<f64>,
    /// The remembered `δ_w` (IPOPT's `δ_w^last`) and the one of this step.
    delta_last: f64,
    delta_w: f64,
    /// The static `δ_c` in use (see [`DELTA_C`]).
    delta_c: f64,
}

impl Newton {
    /// Builds, factors and corrects the inertia of the system at `st`.
    /// `false` if no `δ_w ≤ delta_max` gives the right inertia.
    fn factor(&mut self, p: &mut Scaled, l: &Layout, st: &State, s: &SqpSettings) -> bool {
        let (n, m) = (l.n, l.m);
        p.hessian(&st.it.x, 1.0, &st.it.lam, &mut self.hess);
        let t = Instant::now();
        for i in 0..n {
            self.sigma[i] = st.sigma(l, i);
        }
        let mut delta_w = 0.0;
        let mut delta_c = self.delta_c;
        let ok = loop {
            for j in 0..m {
                self.perturb[j] = l.eq[j];
                if !l.eq[j] && !l.off[j] {
                    self.dslack[j] = st.sigma(l, n + j) + delta_w;
                    self.e[j] = 1.0 / self.dslack[j];
                }
            }
            let inertia = self.kkt.factor(
                &self.hess,
                &st.it.jac,
                &self.sigma,
                delta_w,
                &self.e,
                (delta_c, &self.perturb),
                (&l.fixed, &l.off),
            );
            if inertia == Inertia::Correct {
                break true;
            }
            if inertia == Inertia::Singular {
                delta_c = delta_c.max(DELTA_C_SINGULAR * st.mu.powf(0.25));
            }
            delta_w = if delta_w == 0.0 {
                if self.delta_last == 0.0 {
                    s.delta_init
                } else {
                    (self.delta_last / 3.0).max(s.delta_min)
                }
            } else if self.delta_last == 0.0 {
                100.0 * delta_w
            } else {
                s.delta_growth * delta_w
            };
            if delta_w > s.delta_max {
                break false;
            }
        };
        if ok && delta_w > 0.0 {
            self.delta_last = delta_w;
        }
        self.delta_w = delta_w;
        p.info.time_regularisation += t.elapsed().as_secs_f64();
        ok
    }

    /// The right-hand side's parts that do not depend on the constraint
    /// values: stationarity of `x` and the slack terms.
    fn stationarity(&mut self, b: &Bounds, l: &Layout, st: &State, gradl: &mut [f64]) {
        let (n, m) = (l.n, l.m);
        st.it.grad_lagrangian(b, &st.it.lam, gradl);
        for i in 0..n {
            self.rx[i] = if l.fixed[i] {
                0.0
            } else {
                -(gradl[i] + st.barrier_gradient(l, i))
            };
        }
        for j in 0..m {
            self.rs[j] = if l.eq[j] || l.off[j] {
                0.0
            } else {
                -st.it.lam[j] + st.barrier_gradient(l, n + j)
            };
        }
    }

    /// Solves for the direction whose constraint rows are `J dx − ds = −r`
    /// (`r` the constraint residuals to remove), into `d`. `false` if the
    /// solve is not finite.
    fn direction(
        &mut self,
        p: &mut Scaled,
        l: &Layout,
        st: &State,
        r: &[f64],
        d: &mut Direction,
    ) -> bool {
        let (n, m) = (l.n, l.m);
        let t = Instant::now();
        self.rhs[..n].copy_from_slice(&self.rx);
        for j in 0..m {
            self.rhs[n + j] = if l.off[j] {
                st.it.lam[j]
            } else if l.eq[j] {
                -r[j]
            } else {
                -r[j] - self.rs[j] / self.dslack[j]
            };
        }
        let ok = self.kkt.solve(&mut self.rhs);
        p.info.time_qp += t.elapsed().as_secs_f64();
        if !ok {
            return false;
        }
        d.dy[..n].copy_from_slice(&self.rhs[..n]);
        d.dlam.copy_from_slice(&self.rhs[n..]);
        for j in 0..m {
            d.dy[n + j] = if l.eq[j] || l.off[j] {
                0.0
            } else {
                (d.dlam[j] - self.rs[j]) / self.dslack[j]
            };
        }
        bound_multiplier_steps(l, st, d);
        true
    }
}

/// `dz_lo = μ/(y − lo) − z_lo − Σ_lo dy`, `dz_hi = μ/(hi − y) − z_hi + Σ_hi dy`.
fn bound_multiplier_steps(l: &Layout, st: &State, d: &mut Direction) {
    let mu = st.mu;
    for k in 0..st.y.len() {
        d.dzlo[k] = if l.has_lo[k] {
            let gap = st.y[k] - l.lo[k];
            (mu - st.zlo[k] * (gap + d.dy[k])) / gap
        } else {
            0.0
        };
        d.dzhi[k] = if l.has_hi[k] {
            let gap = l.hi[k] - st.y[k];
            (mu - st.zhi[k] * (gap - d.dy[k])) / gap
        } else {
            0.0
        };
    }
}

/// The largest `α ≤ 1` keeping `v + α dv` at least the fraction `1 − τ` of
/// its distance to each bound, for the primal step.
fn primal_step_bound(l: &Layout, y: &[f64], dy: &[f64], tau: f64) -> f64 {
    let mut a: f64 = 1.0;
    for k in 0..y.len() {
        if l.has_lo[k] && dy[k] < 0.0 {
            a = a.min(-tau * (y[k] - l.lo[k]) / dy[k]);
        }
        if l.has_hi[k] && dy[k] > 0.0 {
            a = a.min(tau * (l.hi[k] - y[k]) / dy[k]);
        }
    }
    a
}

/// The same for the bound multipliers (which stay positive).
fn dual_step_bound(st: &State, d: &Direction, tau: f64) -> f64 {
    let mut a: f64 = 1.0;
    for (z, dz) in [(&st.zlo, &d.dzlo), (&st.zhi, &d.dzhi)] {
        for k in 0..z.len() {
            if dz[k] < 0.0 {
                a = a.min(-tau * z[k] / dz[k]);
            }
        }
    }
    a
}

/// A trial point: `y`, the functions there, θ and φ_μ.
struct Trial {
    y: Vec<f64>,
    f: f64,
    c: Vec<f64>,
    theta: f64,
    phi: f64,
}

impl Trial {
    fn evaluate(&mut self, p: &mut Scaled, l: &Layout, st: &State) {
        self.f = p.objective(&self.y[..l.n]);
        p.constraints(&self.y[..l.n], &mut self.c);
        for j in 0..l.m {
            if l.off[j] {
                self.y[l.n + j] = self.c[j];
            }
        }
        self.theta = l.theta(&self.c, &self.y);
        self.phi = if self.f.is_finite() && self.c.iter().all(|v| v.is_finite()) {
            st.barrier(l, self.f, &self.y)
        } else {
            f64::NAN
        };
    }
}

/// How the line search ended.
enum Search {
    /// A step was accepted: its length, the trials, and whether it was a
    /// second-order correction.
    Accepted {
        alpha: f64,
        trials: usize,
        soc: bool,
    },
    /// No acceptable step above `α_min`.
    Failed,
}

/// The filter's verdict on `trial` reached from `(θ, φ)` with step length
/// `alpha` along a direction of slope `gd`; an h-type acceptance adds the
/// current point to the filter.
fn filter_accepts(
    filter: &mut Filter,
    (theta, phi): (f64, f64),
    trial: &Trial,
    (alpha, gd): (f64, f64),
    eta: f64,
) -> bool {
    match filter.test((theta, phi), (trial.theta, trial.phi), alpha, gd, eta) {
        Verdict::Reject => false,
        Verdict::FType => true,
        Verdict::HType => {
            filter.augment(theta, phi);
            true
        }
    }
}

/// The filter line search (§2.3) with second-order corrections (§2.4).
/// On acceptance the trial point is left in `trial` and `d` holds the
/// direction that reached it.
#[allow(clippy::too_many_arguments)]
fn line_search(
    p: &mut Scaled,
    l: &Layout,
    st: &State,
    newton: &mut Newton,
    filter: &mut Filter,
    d: &mut Direction,
    trial: &mut Trial,
    tau: f64,
    s: &SqpSettings,
) -> Search {
    let (n, m) = (l.n, l.m);
    let theta = l.theta(&st.it.c, &st.y);
    let phi = st.barrier(l, st.it.f, &st.y);
    let gd: f64 = (0..n + m)
        .map(|k| {
            let g = if k < n { st.it.g[k] } else { 0.0 };
            (g + st.barrier_gradient(l, k)) * d.dy[k]
        })
        .sum();
    let alpha_max = primal_step_bound(l, &st.y, &d.dy, tau);
    let alpha_min = filter.alpha_min(gd, theta);
    let mut alpha = alpha_max;
    let mut trials = 0;
    while alpha >= alpha_min {
        trials += 1;
        for k in 0..n + m {
            trial.y[k] = st.y[k] + alpha * d.dy[k];
        }
        trial.evaluate(p, l, st);
        if filter_accepts(filter, (theta, phi), trial, (alpha, gd), s.armijo) {
            return Search::Accepted {
                alpha,
                trials,
                soc: false,
            };
        }
        if trials == 1
            && trial.theta >= theta
            && s.second_order_correction
            && trial.theta.is_finite()
        {
            if let Some(a) = second_order_correction(
                p,
                l,
                st,
                newton,
                filter,
                d,
                trial,
                (theta, phi),
                (alpha_max, gd),
                tau,
                s,
            ) {
                return Search::Accepted {
                    alpha: a,
                    trials,
                    soc: true,
                };
            }
        }
        alpha *= 0.5;
    }
    Search::Failed
}

/// Up to [`MAX_SOC`] second-order corrections of the rejected full step
/// (§2.4): the constraint part of the right-hand side becomes
/// `c_soc = α c_soc + (c(x + α d) − s)`, with the same matrix. Returns the
/// correction's step length when one is accepted (`d` and `trial` then
/// hold it).
#[allow(clippy::too_many_arguments)]
fn second_order_correction(
    p: &mut Scaled,
    l: &Layout,
    st: &State,
    newton: &mut Newton,
    filter: &mut Filter,
    d: &mut Direction,
    trial: &mut Trial,
    (theta, phi): (f64, f64),
    (alpha_max, gd): (f64, f64),
    tau: f64,
    s: &SqpSettings,
) -> Option<f64> {
    let (n, m) = (l.n, l.m);
    let mut csoc: Vec<f64> = (0..m)
        .map(|j| alpha_max * l.residual(&st.it.c, &st.y, j) + l.residual(&trial.c, &trial.y, j))
        .collect();
    let mut theta_old = trial.theta;
    let mut ds = Direction::new(n, m);
    for _ in 0..MAX_SOC {
        if !newton.direction(p, l, st, &csoc, &mut ds) {
            return None;
        }
        let alpha_soc = primal_step_bound(l, &st.y, &ds.dy, tau);
        for k in 0..n + m {
            trial.y[k] = st.y[k] + alpha_soc * ds.dy[k];
        }
        trial.evaluate(p, l, st);
        if filter_accepts(filter, (theta, phi), trial, (alpha_max, gd), s.armijo) {
            std::mem::swap(d, &mut ds);
            p.info.n_soc_accepted += 1;
            return Some(alpha_soc);
        }
        if !(trial.theta <= KAPPA_SOC * theta_old) {
            return None;
        }
        theta_old = trial.theta;
        for j in 0..m {
            csoc[j] = alpha_soc * csoc[j] + l.residual(&trial.c, &trial.y, j);
        }
    }
    None
}

/// Moves to the accepted trial point: `y`, `λ += α dλ`, `z += α_z dz`
/// (kept within `κ_Σ` of `μ/gap`, eq. 16), the functions and derivatives.
fn accept(
    p: &mut Scaled,
    l: &Layout,
    st: &mut State,
    d: &Direction,
    trial: &Trial,
    (alpha, tau): (f64, f64),
    s: &SqpSettings,
) -> bool {
    let n = l.n;
    let alpha_z = dual_step_bound(st, d, tau);
    st.y.copy_from_slice(&trial.y);
    for (lam, dl) in st.it.lam.iter_mut().zip(&d.dlam) {
        *lam += alpha * dl;
    }
    let kappa = s.ipm_kappa_sigma;
    let mu = st.mu;
    for k in 0..st.y.len() {
        if l.has_lo[k] {
            let gap = st.y[k] - l.lo[k];
            let z = st.zlo[k] + alpha_z * d.dzlo[k];
            st.zlo[k] = z.clamp(mu / (kappa * gap), kappa * mu / gap);
        }
        if l.has_hi[k] {
            let gap = l.hi[k] - st.y[k];
            let z = st.zhi[k] + alpha_z * d.dzhi[k];
            st.zhi[k] = z.clamp(mu / (kappa * gap), kappa * mu / gap);
        }
    }
    st.it.x.copy_from_slice(&st.y[..n]);
    st.it.f = trial.f;
    st.it.c.copy_from_slice(&trial.c);
    p.gradient(&st.it.x, &mut st.it.g);
    p.jacobian(&st.it.x, &mut st.it.jac);
    st.it.finite()
}

/// The first iterate of the interior-point method: `x` pushed into the
/// interior of its bounds, the slacks at `c(x)` pushed into theirs, bound
/// multipliers `bound_mult_init` (IPOPT: 1) unless warm-started.
fn interior_start(
    p: &mut Scaled,
    l: &Layout,
    mut it: Iterate,
    start: &WarmStart,
    s: &SqpSettings,
) -> State {
    let (n, m) = (l.n, l.m);
    let mut y = vec![0.0; n + m];
    for i in 0..n {
        y[i] = if l.fixed[i] {
            l.lo[i]
        } else {
            l.push(i, it.x[i], s.ipm_bound_push)
        };
    }
    if y[..n] != it.x[..] {
        it.x.copy_from_slice(&y[..n]);
        it.evaluate(p);
    }
    for j in 0..m {
        y[n + j] = if l.eq[j] {
            l.lo[n + j]
        } else {
            l.push(n + j, it.c[j], s.ipm_bound_push)
        };
    }
    let mut zlo = vec![0.0; n + m];
    let mut zhi = vec![0.0; n + m];
    for k in 0..n + m {
        if l.has_lo[k] {
            zlo[k] = 1.0;
        }
        if l.has_hi[k] {
            zhi[k] = 1.0;
        }
    }
    // Warm-started bound multipliers of x (the setup scaled them).
    if start.z_lower.is_some() || start.z_upper.is_some() {
        for i in 0..n {
            if l.has_lo[i] && start.z_lower.is_some() {
                zlo[i] = it.zl[i].max(s.ipm_mu_init);
            }
            if l.has_hi[i] && start.z_upper.is_some() {
                zhi[i] = it.zu[i].max(s.ipm_mu_init);
            }
        }
    }
    // Slack multipliers from warm-started λ (λ = z_hi − z_lo).
    if start.lambda.is_some() {
        for j in 0..m {
            let k = n + j;
            let lam = it.lam[j];
            if l.has_lo[k] && lam < 0.0 {
                zlo[k] = (-lam).max(s.ipm_mu_init);
            }
            if l.has_hi[k] && lam > 0.0 {
                zhi[k] = lam.max(s.ipm_mu_init);
            }
        }
    }
    for j in 0..m {
        if l.off[j] {
            it.lam[j] = 0.0;
        }
    }
    l.track_free_rows(&it.c, &mut y);
    State {
        it,
        y,
        zlo,
        zhi,
        mu: s.ipm_mu_init,
    }
}

/// How [`iterate`] ended: the status, the iterations, the last state and
/// its KKT residuals.
pub(crate) struct Ended {
    pub status: Status,
    pub iterations: usize,
    pub st: State,
    pub kkt: Kkt,
}

/// Receives each iteration's log data.
pub(crate) type Report<'a> = &'a mut dyn FnMut(&IterationInfo);
/// Ends the iteration early when it returns `true` at an iterate (the
/// restoration phase's return test).
pub(crate) type Stop<'a> = &'a dyn Fn(&Layout, &State) -> bool;

/// The interior-point method on `nlp` from `start`.
pub(crate) fn run(opt: &mut Sqp, nlp: &mut dyn Nlp, start: &WarmStart, t0: Instant) -> Solution {
    let mut s = opt.settings().clone();
    s.multiplier_init_max = s.ipm_multiplier_init_max;
    let (mut p, b, it) = match setup::start(nlp, start, &s) {
        Ok(v) => v,
        Err(sol) => return *sol,
    };
    if !it.finite() {
        return finish(&mut p, Status::EvaluationError, 0, &it, Kkt::default());
    }
    let l = Layout::new(&b);
    let st = interior_start(&mut p, &l, it, start, &s);
    opt.emit(PrintLevel::Iterations, &header());
    let ended = iterate(
        &mut p,
        &b,
        &l,
        st,
        &s,
        t0,
        &mut |info| opt.report(info),
        None,
    );
    finish(
        &mut p,
        ended.status,
        ended.iterations,
        &ended.st.it,
        ended.kkt,
    )
}

/// The iteration from `st`; with `stop`, without restoration phase (the
/// restoration problem's own solve).
#[allow(clippy::too_many_arguments)]
pub(crate) fn iterate(
    p: &mut Scaled,
    b: &Bounds,
    l: &Layout,
    mut st: State,
    s: &SqpSettings,
    t0: Instant,
    report: Report,
    stop: Option<Stop>,
) -> Ended {
    let (n, m) = (l.n, l.m);
    let ended = |status, iterations, st, kkt| Ended {
        status,
        iterations,
        st,
        kkt,
    };
    let Some(kkt) = KktSystem::new(n, m, (&p.hess_rows, &p.hess_cols), (&b.jr, &b.jc)) else {
        return ended(Status::NumericalError, 0, st, Kkt::default());
    };
    let mut newton = Newton {
        kkt,
        hess: vec![0.0; p.hess_rows.len()],
        sigma: vec![0.0; n],
        e: vec![0.0; m],
        perturb: vec![false; m],
        dslack: vec![1.0; m],
        rs: vec![0.0; m],
        rx: vec![0.0; n],
        rhs: vec![0.0; n + m],
        delta_last: 0.0,
        delta_w: 0.0,
        delta_c: DELTA_C,
    };
    let mut gradl = vec![0.0; n];
    let mut d = Direction::new(n, m);
    let mut trial = Trial {
        y: vec![0.0; n + m],
        f: 0.0,
        c: vec![0.0; m],
        theta: 0.0,
        phi: 0.0,
    };
    let theta0 = l.theta(&st.it.c, &st.y);
    let mut filter = Filter::new(theta0, 1e4);
    let mut info = IterationInfo {
        iter: 0,
        objective: 0.0,
        inf_pr: 0.0,
        inf_du: 0.0,
        penalty: st.mu,
        step_norm: 0.0,
        delta: 0.0,
        rho_aug: 0.0,
        alpha: 0.0,
        qp_iterations: 0,
        qp_working_set: false,
        ls_trials: 0,
        soc: false,
        elastic: false,
        feasibility: false,
    };
    let mut adaptive = s.ipm_barrier == BarrierUpdate::Adaptive;
    let mut kkt_history: Vec<f64> = Vec::new();
    let mut acceptable = 0usize;
    let mu_min = s.tol / 10.0;
    let mut iter = 0usize;
    loop {
        let r = st.residuals(p, b, l, &mut gradl);
        info.iter = iter;
        info.objective = st.it.f / p.sf;
        info.inf_pr = r.inf_pr_unscaled;
        info.inf_du = r.inf_du;
        info.penalty = st.mu;
        report(&info);
        if let Some(status) = termination(&r, &st.it.x, iter, &mut acceptable, s, t0) {
            return ended(status, iter, st, r);
        }
        if iter > 0 && stop.is_some_and(|f| f(l, &st)) {
            return ended(Status::Solved, iter, st, r);
        }
        // Barrier parameter.
        if adaptive {
            kkt_history.push(r.error);
            let k = kkt_history.len();
            let stalled = k > ADAPTIVE_ITERS
                && r.error > ADAPTIVE_DECREASE * kkt_history[k - 1 - ADAPTIVE_ITERS];
            if stalled {
                adaptive = false;
            } else {
                st.mu = st.loqo_mu(l).clamp(mu_min, 1e5);
            }
        }
        if !adaptive {
            while st.mu > mu_min && st.barrier_error(l, &gradl, st.mu) <= KAPPA_EPS * st.mu {
                st.mu = mu_min.max((KAPPA_MU * st.mu).min(st.mu.powf(THETA_MU)));
                filter.clear();
            }
        }
        let tau = s.ipm_tau_min.max(1.0 - st.mu);
        iter += 1;
        newton.stationarity(b, l, &st, &mut gradl);
        let res: Vec<f64> = (0..m).map(|j| l.residual(&st.it.c, &st.y, j)).collect();
        let searched = loop {
            let searched =
                if newton.factor(p, l, &st, s) && newton.direction(p, l, &st, &res, &mut d) {
                    line_search(
                        p,
                        l,
                        &st,
                        &mut newton,
                        &mut filter,
                        &mut d,
                        &mut trial,
                        tau,
                        s,
                    )
                } else {
                    Search::Failed
                };
            match searched {
                Search::Failed if newton.delta_c < DELTA_C_MAX => newton.delta_c *= 100.0,
                Search::Accepted { .. } => {
                    newton.delta_c = (newton.delta_c / 10.0).max(DELTA_C);
                    break searched;
                }
                Search::Failed => break searched,
            }
        };
        info.delta = newton.delta_w;
        match searched {
            Search::Accepted { alpha, trials, soc } => {
                info.step_norm = d.dy[..n].iter().fold(0.0f64, |a, v| a.max(v.abs())) * alpha;
                info.alpha = alpha;
                info.ls_trials = trials;
                info.soc = soc;
                info.feasibility = false;
                if !accept(p, l, &mut st, &d, &trial, (alpha, tau), s) {
                    return ended(Status::EvaluationError, iter, st, r);
                }
            }
            Search::Failed => {
                if r.error <= s.acceptable_tol {
                    return ended(Status::SolvedToAcceptableLevel, iter, st, r);
                }
                if stop.is_some() {
                    return ended(Status::LineSearchFailed, iter, st, r);
                }
                let theta = l.theta(&st.it.c, &st.y);
                let phi = st.barrier(l, st.it.f, &st.y);
                match restoration::restore(p, b, l, &mut st, theta, s, t0) {
                    restoration::Outcome::Restored { iterations } => {
                        info.feasibility = true;
                        info.ls_trials = iterations;
                        info.soc = false;
                        info.alpha = 1.0;
                        filter.augment(theta, phi);
                    }
                    outcome => {
                        let status = if matches!(outcome, restoration::Outcome::Infeasible) {
                            Status::Infeasible
                        } else {
                            Status::LineSearchFailed
                        };
                        let r = st.residuals(p, b, l, &mut gradl);
                        return ended(status, iter, st, r);
                    }
                }
            }
        }
    }
}
