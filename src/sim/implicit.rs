//! Radau IIA of order 5 for stiff problems (Hairer & Wanner, *Solving Ordinary
//! Differential Equations II*, 2nd ed., §IV.5 and §IV.8, the RADAU5 scheme):
//!
//! * 3-stage collocation at `c = ((4 − √6)/10, (4 + √6)/10, 1)`; the coefficients
//!   `A` are computed from `c` by the simplifying conditions `C(3)`
//!   (`Σ_j a_ij c_j^{k−1} = c_i^k / k`), which define the collocation method.
//! * Stage equations in `Z_i = Y_i − y0`: `Z = h (A ⊗ I) F(Z)`, solved by simplified
//!   Newton with the real `3n × 3n` matrix `I − h A ⊗ J` (LU by nalgebra). RADAU5
//!   diagonalises `A` into one real and one complex `n × n` system instead; the
//!   result is the same, only the cost differs (here `O(27 n³)` a factorisation,
//!   fine for the tens of states of a phase). Newton stops by Hairer's
//!   `θ/(1 − θ) ‖ΔZ‖ ≤ κ` test (§IV.8, eq. 8.10), κ = max(10 ε / rtol, min(0.03, √rtol)).
//! * Starting values from the previous step's collocation polynomial.
//! * Error estimate (§IV.8, eq. 8.19–8.20): `err = (I − h γ0 J)^{-1} (γ0 h f(t0, y0)
//!   + Σ e_i Z_i)`, where `γ0` is the real eigenvalue of `A` and `e` makes the bracket
//!   `O(h⁴)` (`Σ e_i c_i = −γ0`, `Σ e_i c_i² = Σ e_i c_i³ = 0`, solved here); after a
//!   rejection or in the first step, one more filtering with `f(t0, y0 + err)`.
//! * Step size `h_new = h / clamp(err^{1/4} / fac, 1/8, 5)` with
//!   `fac = min(0.9, 0.9·(1 + 2·7)/(newton_iters + 2·7))`; tolerances are mapped as
//!   in RADAU5: `rtol' = 0.1 rtol^{2/3}`, `atol' = rtol'·atol/rtol`.
//! * Output between steps from the collocation polynomial through `y0, Y1, Y2, Y3`.
//!
//! The Jacobian `∂f/∂x` is the caller's closure, or forward differences with
//! `δ_j = √(ε · max(1e-5, |x_j|))`; it is re-evaluated after an accepted step unless
//! Newton converged fast (θ ≤ 1e-3), and after a Newton failure.

use nalgebra::{DMatrix, DVector, Dyn, Matrix3, Vector3, LU};

use super::{check_finite, scaled_rms, JacobianFn, Run, SimError, SimOptions, SimResult, SimStats};

/// The Radau IIA (order 5) coefficients and its error-estimate data.
#[derive(Clone, Debug, PartialEq)]
pub struct RadauTableau {
    pub c: [f64; 3],
    pub a: [[f64; 3]; 3],
    /// Real eigenvalue of `A` (`1/γ0 = 30/(6 + ∛81 − ∛9)`, Hairer & Wanner II §IV.8).
    pub gamma0: f64,
    /// Error-estimate weights `e` (see the module documentation).
    pub e: [f64; 3],
}

/// Radau IIA order 5 coefficients, computed from the nodes (see module docs).
pub fn radau_iia5_tableau() -> RadauTableau {
    let s6 = 6f64.sqrt();
    let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
    // Rows of A from C(3): V a_i = r_i with V[k][j] = c_j^k, r_i[k] = c_i^{k+1}/(k+1).
    let v = Matrix3::from_fn(|k, j| c[j].powi(k as i32));
    let lu = v.lu();
    let mut a = [[0.0; 3]; 3];
    for (i, row) in a.iter_mut().enumerate() {
        let r = Vector3::from_fn(|k, _| c[i].powi(k as i32 + 1) / (k as f64 + 1.0));
        // V is a Vandermonde matrix on distinct nodes: never singular.
        let x = lu.solve(&r).unwrap_or_else(Vector3::zeros);
        *row = [x[0], x[1], x[2]];
    }
    let gamma0 = (6.0 + 81f64.cbrt() - 9f64.cbrt()) / 30.0;
    let m = Matrix3::from_fn(|k, i| c[i].powi(k as i32 + 1));
    let rhs = Vector3::new(-gamma0, 0.0, 0.0);
    let e = m.lu().solve(&rhs).unwrap_or_else(Vector3::zeros);
    RadauTableau {
        c,
        a,
        gamma0,
        e: [e[0], e[1], e[2]],
    }
}

/// The collocation polynomial of an accepted step: values at `t + (0, c1, c2, 1)·h`.
struct Colloc {
    t: f64,
    h: f64,
    s: [f64; 4],
    y: [Vec<f64>; 4],
}

impl Colloc {
    fn eval(&self, tq: f64) -> Vec<f64> {
        let th = (tq - self.t) / self.h;
        let n = self.y[0].len();
        let mut out = vec![0.0; n];
        for j in 0..4 {
            let mut l = 1.0;
            for k in 0..4 {
                if k != j {
                    l *= (th - self.s[k]) / (self.s[j] - self.s[k]);
                }
            }
            for (o, yj) in out.iter_mut().zip(&self.y[j]) {
                *o += l * yj;
            }
        }
        out
    }
}

/// Integrate the (stiff) system `x' = f(t, x)` from `(t0, x0)` with Radau IIA(5);
/// `jac(t, x, J)` gives `∂f/∂x` (finite differences when `None`). Returns the states
/// at `t_out` (strictly increasing, `≥ t0`).
pub fn integrate(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    mut jac: Option<JacobianFn<'_>>,
    t0: f64,
    x0: &[f64],
    t_out: &[f64],
    opts: &SimOptions,
) -> Result<SimResult, SimError> {
    let tab = radau_iia5_tableau();
    // RADAU5's tolerance transformation.
    let mut io = opts.clone();
    io.rtol = 0.1 * opts.rtol.powf(2.0 / 3.0);
    io.atol = io.rtol * opts.atol / opts.rtol;
    let fnewt = (10.0 * f64::EPSILON / io.rtol).max(0.03f64.min(io.rtol.sqrt()));
    let Some((mut run, mut f0)) = Run::start(&mut f, t0, x0, t_out, opts, (3, &io))? else {
        return Ok(Run::empty());
    };
    let n = x0.len();
    let mut y = x0.to_vec();
    let mut jm = DMatrix::<f64>::zeros(n, n);
    let mut need_jac = true;
    let mut jac_current = false;
    let mut prev: Option<Colloc> = None;
    let mut first = true;
    let mut last_rejected = false;
    let mut faccon: f64 = 1.0;

    while run.pending() {
        let last = run.attempt(opts.max_steps)?;
        let (t, h) = (run.t, run.h);
        if need_jac {
            jacobian(&mut f, &mut jac, (t, &y, &f0), &mut jm, &mut run.stats)?;
            need_jac = false;
            jac_current = true;
        }
        // Newton matrix I − h A ⊗ J and error matrix I − h γ0 J.
        let lu_big = newton_matrix(&tab, h, &jm).lu();
        let lu_e = DMatrix::from_fn(n, n, |a, b| {
            (if a == b { 1.0 } else { 0.0 }) - h * tab.gamma0 * jm[(a, b)]
        })
        .lu();
        run.stats.lu_decomps += 2;
        let stage = Stage {
            tab: &tab,
            t,
            h,
            y: &y,
        };
        let mut z = stage.starting_values(prev.as_ref());
        faccon = faccon.max(f64::EPSILON).powf(0.8);
        let newton = simplified_newton(&mut f, &stage, &mut z, &lu_big, (&io, fnewt), &mut faccon);
        run.stats.f_evals += 3 * newton.rate_sweeps;
        run.stats.newton_iters += newton.iters;
        if let Some(nf) = newton.nonfinite {
            run.nonfinite = Some(nf);
        }
        if !newton.converged {
            run.stats.rejected += 1;
            last_rejected = true;
            run.h *= 0.5;
            faccon = 1.0;
            if !jac_current {
                need_jac = true;
            }
            continue;
        }
        let y1: Vec<f64> = (0..n).map(|j| y[j] + z[2][j]).collect();
        let err_v = error_vector(&stage, &z, &f0, &lu_e);
        let mut err = scaled_rms(&err_v, &y, &y1, &io);
        if err >= 1.0 && (first || last_rejected) {
            // One more filtering, with f(t, y + err).
            let yp: Vec<f64> = (0..n).map(|j| y[j] + err_v[j]).collect();
            let mut fp = vec![0.0; n];
            f(t, &yp, &mut fp);
            run.stats.f_evals += 1;
            err = scaled_rms(&error_vector(&stage, &z, &fp, &lu_e), &y, &y1, &io);
        }
        if !err.is_finite() {
            err = 1e6;
        }
        let fac =
            SAFE.min(SAFE * (1.0 + 2.0 * NIT as f64) / (newton.iters as f64 + 2.0 * NIT as f64));
        let quot = (err.powf(0.25) / fac).clamp(0.125, 5.0);
        let mut h_new = h / quot;
        if err < 1.0 {
            run.nonfinite = None;
            run.stats.accepted += 1;
            let t_new = run.t_new(last);
            let col = stage.polynomial(&z, t_new);
            run.record(t_new, &y1, |tq| col.eval(tq));
            check_finite(&y1, "state", t_new)?;
            run.t = t_new;
            y = y1;
            f(run.t, &y, &mut f0);
            run.stats.f_evals += 1;
            check_finite(&f0, "rate", run.t)?;
            prev = Some(col);
            h_new = h_new.min(opts.h_max);
            if last_rejected {
                h_new = h_new.min(h);
            }
            first = false;
            last_rejected = false;
            need_jac = newton.iters >= 2 && newton.theta > 1e-3;
            jac_current = false;
            run.h = h_new;
        } else {
            run.stats.rejected += 1;
            run.h = if first { 0.1 * h } else { h_new };
            last_rejected = true;
        }
    }
    Ok(run.finish())
}

/// Most simplified-Newton iterations of a step, and the safety factor of
/// the step-size control (RADAU5's `nit` and `safe`).
const NIT: usize = 7;
const SAFE: f64 = 0.9;

/// One step's collocation problem: the tableau, the step `(t, h)` and its
/// starting point `y`.
struct Stage<'s> {
    tab: &'s RadauTableau,
    t: f64,
    h: f64,
    y: &'s [f64],
}

impl Stage<'_> {
    /// `F(Z)`: the rates at the stages `y + z_i`; `Err((component, t))` at
    /// the first non-finite rate.
    fn rates(
        &self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]),
        z: &[Vec<f64>],
        fz: &mut [Vec<f64>],
        ytmp: &mut [f64],
    ) -> Result<(), (usize, f64)> {
        for (i, fzi) in fz.iter_mut().enumerate() {
            let ti = self.point(i, z, ytmp);
            f(ti, ytmp, fzi);
            if let Some(j) = fzi.iter().position(|v| !v.is_finite()) {
                return Err((j, ti));
            }
        }
        Ok(())
    }

    /// Starting values of the stages: from the previous step's collocation
    /// polynomial, zero in the first step.
    fn starting_values(&self, prev: Option<&Colloc>) -> Vec<Vec<f64>> {
        let (tab, t, h, y) = (self.tab, self.t, self.h, self.y);
        match prev {
            Some(p) => (0..3)
                .map(|i| {
                    let v = p.eval(t + tab.c[i] * h);
                    v.iter().zip(y).map(|(a, b)| a - b).collect()
                })
                .collect(),
            None => vec![vec![0.0; y.len()]; 3],
        }
    }

    /// The collocation polynomial of the accepted step ending at `t_new`.
    fn polynomial(&self, z: &[Vec<f64>], t_new: f64) -> Colloc {
        let (y, n) = (self.y, self.y.len());
        Colloc {
            t: self.t,
            h: t_new - self.t,
            s: [0.0, self.tab.c[0], self.tab.c[1], 1.0],
            y: [
                y.to_vec(),
                (0..n).map(|j| y[j] + z[0][j]).collect(),
                (0..n).map(|j| y[j] + z[1][j]).collect(),
                (0..n).map(|j| y[j] + z[2][j]).collect(),
            ],
        }
    }

    /// Stage `i`'s point `y + z_i` into `ytmp`; returns its time.
    fn point(&self, i: usize, z: &[Vec<f64>], ytmp: &mut [f64]) -> f64 {
        for j in 0..self.y.len() {
            ytmp[j] = self.y[j] + z[i][j];
        }
        self.t + self.tab.c[i] * self.h
    }

    /// The residual `−Z + h (A ⊗ I) F(Z)` of the stage equations.
    fn residual(&self, z: &[Vec<f64>], fz: &[Vec<f64>]) -> DVector<f64> {
        let (n, tab, h) = (self.y.len(), self.tab, self.h);
        DVector::from_fn(3 * n, |r, _| {
            let (i, a) = (r / n, r % n);
            -z[i][a] + h * (0..3).map(|k| tab.a[i][k] * fz[k][a]).sum::<f64>()
        })
    }
}

/// The Newton matrix `I − h A ⊗ J` of the stage equations.
fn newton_matrix(tab: &RadauTableau, h: f64, jm: &DMatrix<f64>) -> DMatrix<f64> {
    let n = jm.nrows();
    DMatrix::from_fn(3 * n, 3 * n, |r, c| {
        let (i, a) = (r / n, r % n);
        let (k, b) = (c / n, c % n);
        let id = if r == c { 1.0 } else { 0.0 };
        id - h * tab.a[i][k] * jm[(a, b)]
    })
}

/// How the simplified Newton iteration of a step ended.
struct Newton {
    converged: bool,
    /// Iterations taken (solves with the Newton matrix).
    iters: usize,
    /// Sweeps of the three stage rates that completed.
    rate_sweeps: usize,
    /// Last contraction rate `‖ΔZ_k‖ / ‖ΔZ_{k−1}‖`.
    theta: f64,
    /// Where a stage rate was non-finite.
    nonfinite: Option<(usize, f64)>,
}

/// Simplified Newton on the stage equations from the starting values `z`,
/// stopped by Hairer's `θ/(1 − θ) ‖ΔZ‖ ≤ κ` test (`κ = fnewt`) or after
/// [`NIT`] iterations; gives up when the iteration diverges (`θ ≥ 0.99`).
fn simplified_newton(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    stage: &Stage<'_>,
    z: &mut [Vec<f64>],
    lu_big: &LU<f64, Dyn, Dyn>,
    (io, fnewt): (&SimOptions, f64),
    faccon: &mut f64,
) -> Newton {
    let n = stage.y.len();
    let mut res = Newton {
        converged: false,
        iters: 0,
        rate_sweeps: 0,
        theta: 1.0,
        nonfinite: None,
    };
    let mut dn_old = 0.0;
    let mut fz = vec![vec![0.0; n]; 3];
    let mut ytmp = vec![0.0; n];
    while res.iters < NIT {
        if let Err(nf) = stage.rates(f, z, &mut fz, &mut ytmp) {
            res.nonfinite = Some(nf);
            break;
        }
        res.rate_sweeps += 1;
        let g = stage.residual(z, &fz);
        let Some(dz) = lu_big.solve(&g) else {
            break;
        };
        res.iters += 1;
        for r in 0..3 * n {
            z[r / n][r % n] += dz[r];
        }
        let dzv: Vec<f64> = dz.iter().copied().collect();
        let yy: Vec<f64> = (0..3 * n).map(|r| stage.y[r % n]).collect();
        let dn = scaled_rms(&dzv, &yy, &yy, io);
        if !dn.is_finite() {
            break;
        }
        if res.iters >= 2 {
            res.theta = dn / dn_old;
            if res.theta >= 0.99 {
                break;
            }
            *faccon = res.theta / (1.0 - res.theta);
        }
        if *faccon * dn <= fnewt {
            res.converged = true;
            break;
        }
        dn_old = dn;
    }
    res
}

/// The error estimate of a converged step (§IV.8, eq. 8.19–8.20),
/// `(I − h γ0 J)^{-1} (γ0 h fv + Σ e_i Z_i)` with `fv = f(t, y)`, or with
/// the rate at `y + err` for the filtered estimate; infinite where the
/// error matrix is singular.
fn error_vector(
    stage: &Stage<'_>,
    z: &[Vec<f64>],
    fv: &[f64],
    lu_e: &LU<f64, Dyn, Dyn>,
) -> Vec<f64> {
    let (tab, h, n) = (stage.tab, stage.h, stage.y.len());
    let ez: Vec<f64> = (0..n)
        .map(|j| (0..3).map(|i| tab.e[i] * z[i][j]).sum::<f64>())
        .collect();
    let raw = DVector::from_fn(n, |j, _| tab.gamma0 * h * fv[j] + ez[j]);
    lu_e.solve(&raw)
        .map(|v| v.iter().copied().collect())
        .unwrap_or_else(|| vec![f64::INFINITY; n])
}

/// `∂f/∂x` at `(t, y)` into `jm`: the caller's closure, or forward
/// differences from `f0 = f(t, y)`; an error if an entry is not finite.
fn jacobian(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    jac: &mut Option<JacobianFn<'_>>,
    (t, y, f0): (f64, &[f64], &[f64]),
    jm: &mut DMatrix<f64>,
    stats: &mut SimStats,
) -> Result<(), SimError> {
    match jac.as_mut() {
        Some(jf) => jf(t, y, jm),
        None => fd_jacobian(f, t, y, f0, jm, stats),
    }
    stats.jac_evals += 1;
    if let Some(k) = jm.iter().position(|v| !v.is_finite()) {
        return Err(SimError::NonFinite {
            what: "rate",
            component: k % y.len().max(1),
            t,
        });
    }
    Ok(())
}

/// Forward-difference Jacobian (column j perturbs `x_j` by `√(ε max(1e-5, |x_j|))`).
fn fd_jacobian(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    y: &[f64],
    f0: &[f64],
    jm: &mut DMatrix<f64>,
    stats: &mut SimStats,
) {
    let n = y.len();
    let mut yp = y.to_vec();
    let mut fp = vec![0.0; n];
    for j in 0..n {
        let delta = (f64::EPSILON * 1e-5f64.max(y[j].abs())).sqrt();
        yp[j] = y[j] + delta;
        f(t, &yp, &mut fp);
        stats.f_evals += 1;
        for i in 0..n {
            jm[(i, j)] = (fp[i] - f0[i]) / delta;
        }
        yp[j] = y[j];
    }
}

/// `steps` equal Radau IIA(5) steps from `(t0, x0)` to `t_end`, Newton solved to
/// 1e-14 (relative) with a finite-difference Jacobian; for order checks.
pub fn integrate_fixed(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    t0: f64,
    x0: &[f64],
    t_end: f64,
    steps: usize,
) -> Result<Vec<f64>, SimError> {
    let h = super::fixed_step(t0, x0, t_end, steps)?;
    let tab = radau_iia5_tableau();
    let n = x0.len();
    let mut y = x0.to_vec();
    let mut f0 = vec![0.0; n];
    let mut jm = DMatrix::zeros(n, n);
    let mut stats = SimStats::default();
    for s in 0..steps {
        let t = t0 + s as f64 * h;
        f(t, &y, &mut f0);
        fd_jacobian(&mut f, t, &y, &f0, &mut jm, &mut stats);
        let lu = newton_matrix(&tab, h, &jm).lu();
        let stage = Stage {
            tab: &tab,
            t,
            h,
            y: &y,
        };
        let mut z = vec![vec![0.0; n]; 3];
        let mut fz = vec![vec![0.0; n]; 3];
        let mut ytmp = vec![0.0; n];
        for _ in 0..50 {
            for (i, fzi) in fz.iter_mut().enumerate() {
                let ti = stage.point(i, &z, &mut ytmp);
                f(ti, &ytmp, fzi);
            }
            let g = stage.residual(&z, &fz);
            let dz = lu.solve(&g).ok_or(SimError::StepSizeUnderflow { t, h })?;
            let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for r in 0..3 * n {
                z[r / n][r % n] += dz[r];
            }
            if dz.amax() <= 1e-14 * scale {
                break;
            }
        }
        for j in 0..n {
            y[j] += z[2][j];
        }
        check_finite(&y, "state", t + h)?;
    }
    Ok(y)
}
