//! The feasibility restoration phase (Wächter & Biegler 2006, §3.3): when
//! the filter line search finds no acceptable step, the interior-point
//! method itself is applied to
//!
//! ```text
//! minimise  ρ Σ (p_j + n_j) + ½ ζ ‖D_R (x − x_R)‖²
//! subject to  gl ≤ c(x) − p + n ≤ gu,   xl ≤ x ≤ xu,   p, n ≥ 0
//! ```
//!
//! (eq. 30, with the slacks of the inequalities kept inside the method),
//! `ρ = 1000`, `ζ = √μ`, `D_R = diag(min(1, 1/|x_R|))`, from `x_R` the
//! current point and `p`, `n` the closed-form minimisers of eq. 33 (so the
//! start is feasible for the restoration problem). It returns as soon as
//! the violation of the original constraints is below `κ_resto θ_R`
//! (`κ_resto = 0.9`); a solve of the restoration problem that converges
//! without that is a local minimiser of the violation: the problem is
//! declared infeasible.

use super::super::iterate::Bounds;
use super::super::multipliers::least_squares_multipliers;
use super::super::nlp::Nlp;
use super::super::scaled::Scaled;
use super::super::settings::{BarrierUpdate, PrintLevel, SqpSettings};
use super::super::sqp::{setup, WarmStart};
use super::{interior_start, iterate, Layout, State};
use std::time::Instant;

/// IPOPT's `resto_penalty_parameter` ρ.
const RHO: f64 = 1000.0;
/// IPOPT's `required_infeasibility_reduction` κ_resto.
const KAPPA_RESTO: f64 = 0.9;

/// How the restoration phase ended.
pub(crate) enum Outcome {
    /// The violation is reduced; the state is at the restored point.
    Restored { iterations: usize },
    /// The restoration problem converged at a point of positive violation.
    Infeasible,
    /// Its solve failed.
    Failed,
}

/// The restoration problem over the (already scaled) problem `p`:
/// variables `(x, p, n)`, constraints `c(x) − p + n`.
struct RestorationNlp<'p, 'a> {
    p: &'p mut Scaled<'a>,
    b: &'p Bounds,
    off: &'p [bool],
    xr: Vec<f64>,
    dr2: Vec<f64>,
    zeta: f64,
    start: Vec<f64>,
}

impl Nlp for RestorationNlp<'_, '_> {
    fn n(&self) -> usize {
        self.p.n + 2 * self.p.m
    }
    fn m(&self) -> usize {
        self.p.m
    }
    fn variable_bounds(&self, xl: &mut [f64], xu: &mut [f64]) {
        let (n, m) = (self.p.n, self.p.m);
        xl[..n].copy_from_slice(&self.b.xl);
        xu[..n].copy_from_slice(&self.b.xu);
        for j in 0..m {
            for k in [n + j, n + m + j] {
                xl[k] = 0.0;
                xu[k] = if self.off[j] { 0.0 } else { f64::INFINITY };
            }
        }
    }
    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]) {
        gl.copy_from_slice(&self.b.gl);
        gu.copy_from_slice(&self.b.gu);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }
    fn objective(&mut self, v: &[f64]) -> f64 {
        let (n, m) = (self.p.n, self.p.m);
        let pen: f64 = v[n..n + 2 * m].iter().sum();
        let prox: f64 = (0..n)
            .map(|i| self.dr2[i] * (v[i] - self.xr[i]).powi(2))
            .sum();
        RHO * pen + 0.5 * self.zeta * prox
    }
    fn gradient(&mut self, v: &[f64], g: &mut [f64]) {
        let (n, m) = (self.p.n, self.p.m);
        for i in 0..n {
            g[i] = self.zeta * self.dr2[i] * (v[i] - self.xr[i]);
        }
        g[n..n + 2 * m].iter_mut().for_each(|x| *x = RHO);
    }
    fn constraints(&mut self, v: &[f64], c: &mut [f64]) {
        let (n, m) = (self.p.n, self.p.m);
        self.p.constraints(&v[..n], c);
        for j in 0..m {
            c[j] += v[n + m + j] - v[n + j];
        }
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let (n, m) = (self.p.n, self.p.m);
        let mut r = self.b.jr.clone();
        let mut c = self.b.jc.clone();
        for j in 0..m {
            r.extend([j, j]);
            c.extend([n + j, n + m + j]);
        }
        (r, c)
    }
    fn jacobian_values(&mut self, v: &[f64], vals: &mut [f64]) {
        let nj = self.b.jr.len();
        self.p.jacobian(&v[..self.p.n], &mut vals[..nj]);
        for pair in vals[nj..].chunks_mut(2) {
            pair[0] = -1.0;
            pair[1] = 1.0;
        }
    }
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let mut r = self.p.hess_rows.clone();
        let mut c = self.p.hess_cols.clone();
        r.extend(0..self.p.n);
        c.extend(0..self.p.n);
        (r, c)
    }
    fn hessian_values(&mut self, v: &[f64], obj_factor: f64, lambda: &[f64], vals: &mut [f64]) {
        let (n, nh) = (self.p.n, self.p.hess_rows.len());
        self.p.hessian(&v[..n], 0.0, lambda, &mut vals[..nh]);
        for i in 0..n {
            vals[nh + i] = obj_factor * self.zeta * self.dr2[i];
        }
    }
}

/// The original violation `‖c(x) − s‖₁` at an iterate of the restoration
/// problem: `c(x) = c_R − n + p`, `s` the restoration problem's own slacks.
fn original_theta(outer: &Layout, inner: &Layout, st: &State) -> f64 {
    let (n, m) = (outer.n, outer.m);
    (0..m)
        .map(|j| {
            if outer.off[j] {
                return 0.0;
            }
            let c = st.it.c[j] + st.y[n + j] - st.y[n + m + j];
            let target = if outer.eq[j] {
                outer.lo[n + j]
            } else {
                st.y[inner.n + j]
            };
            (c - target).abs()
        })
        .sum()
}

/// Moves `st` to the restoration problem's iterate `ist` (layout `rl`):
/// `x` and the slacks with their bound multipliers, the functions there,
/// and least-squares constraint multipliers (0 if there are none).
fn adopt(
    p: &mut Scaled,
    b: &Bounds,
    l: &Layout,
    st: &mut State,
    rl: &Layout,
    ist: &State,
    s: &SqpSettings,
) {
    let (n, m) = (l.n, l.m);
    st.y[..n].copy_from_slice(&ist.y[..n]);
    st.zlo[..n].copy_from_slice(&ist.zlo[..n]);
    st.zhi[..n].copy_from_slice(&ist.zhi[..n]);
    for j in 0..m {
        if !l.eq[j] && !l.off[j] {
            st.y[n + j] = ist.y[rl.n + j];
            st.zlo[n + j] = ist.zlo[rl.n + j];
            st.zhi[n + j] = ist.zhi[rl.n + j];
        }
    }
    st.it.x.copy_from_slice(&st.y[..n]);
    st.it.evaluate(p);
    l.track_free_rows(&st.it.c, &mut st.y);
    st.it.lam =
        least_squares_multipliers(b, &st.it, s.multiplier_init_max).unwrap_or_else(|| vec![0.0; m]);
}

/// Runs the restoration phase from `st` (violation `theta`), and on success
/// moves `st` to the restored point with least-squares multipliers.
pub(crate) fn restore(
    p: &mut Scaled,
    b: &Bounds,
    l: &Layout,
    st: &mut State,
    theta: f64,
    s: &SqpSettings,
    t0: Instant,
) -> Outcome {
    let (n, m) = (l.n, l.m);
    let mu = st.mu;
    let xr = st.y[..n].to_vec();
    let dr2: Vec<f64> = xr
        .iter()
        .map(|x| (1.0 / x.abs().max(1.0)).powi(2))
        .collect();
    // p and n minimising ρ(p + n) − μ ln p − μ ln n with p − n = r (eq. 33).
    let mut start = xr.clone();
    start.resize(n + 2 * m, 0.0);
    let mut rmax: f64 = 0.0;
    for j in 0..m {
        if l.off[j] {
            continue;
        }
        let r = l.residual(&st.it.c, &st.y, j);
        rmax = rmax.max(r.abs());
        let a = (mu - RHO * r) / (2.0 * RHO);
        let nn = a + (a * a + mu * r / (2.0 * RHO)).sqrt();
        start[n + j] = r + nn;
        start[n + m + j] = nn;
    }
    let mut inner_s = s.clone();
    inner_s.automatic_scaling = false;
    inner_s.least_squares_multipliers = false;
    inner_s.print_level = PrintLevel::Silent;
    inner_s.ipm_mu_init = mu.max(rmax);
    inner_s.ipm_barrier = BarrierUpdate::Monotone;
    let ended = {
        let mut rnlp = RestorationNlp {
            p,
            b,
            off: &l.off,
            xr,
            dr2,
            zeta: mu.sqrt(),
            start: start.clone(),
        };
        let warm = WarmStart {
            x: start,
            ..WarmStart::default()
        };
        let (mut rp, rb, rit) = match setup::start(&mut rnlp, &warm, &inner_s) {
            Ok(v) => v,
            Err(_) => return Outcome::Failed,
        };
        let rl = Layout::new(&rb);
        let rst = interior_start(&mut rp, &rl, rit, &warm, &inner_s);
        let target = KAPPA_RESTO * theta;
        let stop = |il: &Layout, ist: &State| original_theta(l, il, ist) <= target;
        let ended = iterate(
            &mut rp,
            &rb,
            &rl,
            rst,
            &inner_s,
            t0,
            &mut |_| {},
            Some(&stop),
        );
        let reduced = original_theta(l, &rl, &ended.st) <= target;
        (ended, rl, reduced)
    };
    let (ended, rl, reduced) = ended;
    // Restored or not, the point moves to the restoration's last iterate:
    // after a converged restoration that is a local minimiser of the
    // violation, which is what an infeasible solve reports.
    if reduced || ended.status.is_success() {
        adopt(p, b, l, st, &rl, &ended.st, s);
    }
    if !reduced {
        return if ended.status.is_success() {
            Outcome::Infeasible
        } else {
            Outcome::Failed
        };
    }
    Outcome::Restored {
        iterations: ended.iterations,
    }
}
