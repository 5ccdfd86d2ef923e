//! Re-integration of a solution: adaptive Runge–Kutta, and an implicit method for stiff phases.
//!
//! * [`rk45`]: Dormand–Prince 5(4) with PI step control and 4th-order dense output
//!   (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5, II.6).
//! * [`implicit`]: Radau IIA of order 5 with simplified Newton, embedded error
//!   estimate and collocation dense output (Hairer & Wanner, *Solving ODEs II*, §IV.8).
//!
//! Both integrate `x' = f(t, x)` from `t0` and return the state at the requested
//! output times. The right-hand side is a closure `f(t, x, dx)` writing `dx`.
//!
//! **DAEs**: a semi-explicit DAE `x' = f(t, x, z)`, `0 = g(t, x, z)` is integrated by
//! letting the closure solve `g = 0` for `z` (Newton, warm-started from the last
//! `z` it kept) before evaluating `f`; nothing else is needed. The closure must then
//! be deterministic to the solver tolerance, or step control sees noise; for the
//! implicit method, a finite-difference Jacobian through the inner solve needs the
//! inner tolerance well below `sqrt(eps)` relative (or pass an exact Jacobian).
//!
//! Errors ([`SimError`]) are for bad input and for integrations that cannot proceed
//! (step size underflow, step budget, non-finite values), each saying where.

pub mod implicit;
pub mod rk45;

use nalgebra::DMatrix;
use thiserror::Error;

/// Which integrator [`integrate`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimMethod {
    /// Explicit Dormand–Prince 5(4) ([`rk45`]).
    Rk45,
    /// Implicit Radau IIA order 5 ([`implicit`]), for stiff problems.
    RadauIIA5,
}

/// Integrator settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Relative tolerance (> 0).
    pub rtol: f64,
    /// Absolute tolerance (≥ 0); the error of component j is measured against
    /// `atol + rtol · |x_j|`.
    pub atol: f64,
    /// Initial step; `None` chooses it (Hairer–Nørsett–Wanner I, §II.4).
    pub h0: Option<f64>,
    /// Largest step allowed (> 0; `f64::INFINITY` for none).
    pub h_max: f64,
    /// Largest number of attempted (accepted + rejected) steps.
    pub max_steps: usize,
    pub method: SimMethod,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            rtol: 1e-8,
            atol: 1e-10,
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 100_000,
            method: SimMethod::Rk45,
        }
    }
}

impl SimOptions {
    /// Check the settings; every integrator calls this first.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |m: &str| Err(SimError::InvalidOptions(m.to_string()));
        if !(self.rtol > 0.0 && self.rtol.is_finite()) {
            return bad("rtol must be a positive finite number");
        }
        if !(self.atol >= 0.0 && self.atol.is_finite()) {
            return bad("atol must be a non-negative finite number");
        }
        if let Some(h0) = self.h0 {
            if !(h0 > 0.0 && h0.is_finite()) {
                return bad("h0 must be positive and finite");
            }
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return bad("h_max must be positive");
        }
        if self.max_steps == 0 {
            return bad("max_steps must be at least 1");
        }
        Ok(())
    }
}

/// Work counters of one integration.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SimStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (error test or Newton failure).
    pub rejected: usize,
    /// Right-hand-side evaluations (including those for finite-difference Jacobians).
    pub f_evals: usize,
    /// Jacobian evaluations (implicit method).
    pub jac_evals: usize,
    /// LU factorisations (implicit method).
    pub lu_decomps: usize,
    /// Newton iterations (implicit method).
    pub newton_iters: usize,
}

/// States at the output times.
#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    /// The output times (a copy of `t_out`).
    pub t: Vec<f64>,
    /// `x[k]` is the state at `t[k]`.
    pub x: Vec<Vec<f64>>,
    pub stats: SimStats,
}

#[derive(Clone, Debug, PartialEq, Error)]
pub enum SimError {
    #[error("invalid integrator options: {0}")]
    InvalidOptions(String),
    #[error("invalid input: {0}")]
    InvalidInput(String),
    #[error(
        "step size underflow at t = {t} (h = {h:e}): the problem may be stiff or singular there"
    )]
    StepSizeUnderflow { t: f64, h: f64 },
    #[error("maximum number of steps ({max_steps}) reached at t = {t}")]
    MaxSteps { t: f64, max_steps: usize },
    #[error("non-finite {what} in component {component} at t = {t}")]
    NonFinite {
        /// `"state"` or `"rate"`.
        what: &'static str,
        component: usize,
        t: f64,
    },
}

/// Jacobian closure of the implicit method: `jac(t, x, J)` writes `J = ∂f/∂x`
/// (`n × n`).
pub type JacobianFn<'a> = &'a mut dyn FnMut(f64, &[f64], &mut DMatrix<f64>);

/// Integrate with `opts.method`; `jac` is used by the implicit method only (a
/// finite-difference Jacobian when `None`).
pub fn integrate(
    f: impl FnMut(f64, &[f64], &mut [f64]),
    jac: Option<JacobianFn<'_>>,
    t0: f64,
    x0: &[f64],
    t_out: &[f64],
    opts: &SimOptions,
) -> Result<SimResult, SimError> {
    match opts.method {
        SimMethod::Rk45 => rk45::integrate(f, t0, x0, t_out, opts),
        SimMethod::RadauIIA5 => implicit::integrate(f, jac, t0, x0, t_out, opts),
    }
}

/// Shared input checks: finite `t0`, `x0`; `t_out` finite, strictly increasing,
/// `≥ t0`.
pub(crate) fn check_input(t0: f64, x0: &[f64], t_out: &[f64]) -> Result<(), SimError> {
    let bad = |m: String| Err(SimError::InvalidInput(m));
    if !t0.is_finite() {
        return bad(format!("t0 = {t0} is not finite"));
    }
    if let Some(j) = x0.iter().position(|v| !v.is_finite()) {
        return bad(format!("initial state component {j} is not finite"));
    }
    if let Some(k) = t_out.iter().position(|v| !v.is_finite()) {
        return bad(format!("output time {k} is not finite"));
    }
    if let Some(&first) = t_out.first() {
        if first < t0 {
            return bad(format!("first output time {first} is before t0 = {t0}"));
        }
    }
    if let Some(k) = t_out.windows(2).position(|w| w[1] <= w[0]) {
        return bad(format!(
            "output times must be strictly increasing (entries {k} and {})",
            k + 1
        ));
    }
    Ok(())
}

/// The input checks of a fixed-step integration of `steps` steps from `t0`
/// to `t_end` (at least one), and its step size.
pub(crate) fn fixed_step(t0: f64, x0: &[f64], t_end: f64, steps: usize) -> Result<f64, SimError> {
    check_input(t0, x0, &[t_end])?;
    if steps == 0 {
        return Err(SimError::InvalidInput("steps must be at least 1".into()));
    }
    Ok((t_end - t0) / steps as f64)
}

/// Error if any entry of `v` is not finite.
pub(crate) fn check_finite(v: &[f64], what: &'static str, t: f64) -> Result<(), SimError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(component) => Err(SimError::NonFinite { what, component, t }),
        None => Ok(()),
    }
}

/// RMS norm `sqrt(mean((v_j / sk_j)²))` with `sk_j = atol + rtol · max(|a_j|, |b_j|)`.
pub(crate) fn scaled_rms(v: &[f64], a: &[f64], b: &[f64], opts: &SimOptions) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let s: f64 = v
        .iter()
        .zip(a.iter().zip(b))
        .map(|(vi, (ai, bi))| {
            let sk = opts.atol + opts.rtol * ai.abs().max(bi.abs());
            let q = if sk > 0.0 {
                vi / sk
            } else {
                *vi / f64::MIN_POSITIVE
            };
            q * q
        })
        .sum();
    (s / v.len() as f64).sqrt()
}

/// Initial step size (Hairer, Nørsett & Wanner I, §II.4, "starting step size"), for
/// a method of order `order`; `f0 = f(t0, x0)`, at most `span`. Costs one
/// evaluation of `f` (inside the span).
pub(crate) fn initial_step(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    (t0, span): (f64, f64),
    x0: &[f64],
    f0: &[f64],
    order: i32,
    opts: &SimOptions,
    stats: &mut SimStats,
) -> f64 {
    let zeros = vec![0.0; x0.len()];
    let d0 = scaled_rms(x0, x0, &zeros, opts);
    let d1 = scaled_rms(f0, x0, &zeros, opts);
    let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(span).min(opts.h_max);
    let x1: Vec<f64> = x0.iter().zip(f0).map(|(x, d)| x + h0 * d).collect();
    let mut f1 = vec![0.0; x0.len()];
    f(t0 + h0, &x1, &mut f1);
    stats.f_evals += 1;
    let diff: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| (a - b) / h0).collect();
    let d2 = scaled_rms(&diff, x0, &zeros, opts);
    let dm = d1.max(d2);
    let h1 = if !dm.is_finite() {
        h0 * 1e-3
    } else if dm <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dm).powf(1.0 / (order as f64 + 1.0))
    };
    (100.0 * h0).min(h1).min(span).min(opts.h_max)
}

/// The checks both integrators make before each step attempt: the step
/// budget, and a step size shrunk to round-off (reported as a non-finite
/// rate when that is why it shrank).
pub(crate) fn check_step(
    attempts: usize,
    max_steps: usize,
    t: f64,
    h: f64,
    span: f64,
    nonfinite: Option<(usize, f64)>,
) -> Result<(), SimError> {
    if attempts >= max_steps {
        return Err(SimError::MaxSteps { t, max_steps });
    }
    if h.is_nan() || h <= 10.0 * f64::EPSILON * t.abs().max(1e-10 * span) {
        if let Some((component, t)) = nonfinite {
            return Err(SimError::NonFinite {
                what: "rate",
                component,
                t,
            });
        }
        return Err(SimError::StepSizeUnderflow { t, h });
    }
    Ok(())
}

/// What both adaptive integrators keep between step attempts besides their
/// own stages: the current time and step size, the output times still to
/// be filled, the step budget and the counters.
pub(crate) struct Run<'t> {
    pub t: f64,
    pub h: f64,
    pub t_end: f64,
    t0: f64,
    t_out: &'t [f64],
    out: Vec<Vec<f64>>,
    idx: usize,
    attempts: usize,
    /// Where a stage rate was last non-finite (cleared by an accepted step),
    /// reported if the step size then shrinks to round-off.
    pub nonfinite: Option<(usize, f64)>,
    pub stats: SimStats,
}

impl<'t> Run<'t> {
    /// The start of an integration: validates the options and the input,
    /// records the outputs at `t0`, evaluates `f(t0, x0)` (returned) and
    /// picks the first step size (`opts.h0`, or [`initial_step`] for a
    /// method of order `order` under the tolerances of `tol`). `None` when
    /// there are no output times.
    pub(crate) fn start(
        f: &mut impl FnMut(f64, &[f64], &mut [f64]),
        t0: f64,
        x0: &[f64],
        t_out: &'t [f64],
        opts: &SimOptions,
        (order, tol): (i32, &SimOptions),
    ) -> Result<Option<(Run<'t>, Vec<f64>)>, SimError> {
        opts.validate()?;
        check_input(t0, x0, t_out)?;
        let mut stats = SimStats::default();
        let mut out = Vec::with_capacity(t_out.len());
        let mut idx = 0;
        while idx < t_out.len() && t_out[idx] == t0 {
            out.push(x0.to_vec());
            idx += 1;
        }
        let Some(&t_end) = t_out.last() else {
            return Ok(None);
        };
        let mut f0 = vec![0.0; x0.len()];
        f(t0, x0, &mut f0);
        stats.f_evals += 1;
        check_finite(&f0, "rate", t0)?;
        let h = match opts.h0 {
            Some(h0) => h0.min(opts.h_max),
            None => initial_step(f, (t0, t_end - t0), x0, &f0, order, tol, &mut stats),
        };
        let run = Run {
            t: t0,
            h,
            t_end,
            t0,
            t_out,
            out,
            idx,
            attempts: 0,
            nonfinite: None,
            stats,
        };
        Ok(Some((run, f0)))
    }

    /// The result of an integration without output times.
    pub(crate) fn empty() -> SimResult {
        SimResult {
            t: vec![],
            x: vec![],
            stats: SimStats::default(),
        }
    }

    /// Output times are left to fill.
    pub(crate) fn pending(&self) -> bool {
        self.idx < self.t_out.len()
    }

    /// Before each step attempt: the checks of [`check_step`], and the step
    /// cut to end at `t_end` when it (nearly) reaches it; `true` for that
    /// last step.
    pub(crate) fn attempt(&mut self, max_steps: usize) -> Result<bool, SimError> {
        let span = self.t_end - self.t0;
        check_step(
            self.attempts,
            max_steps,
            self.t,
            self.h,
            span,
            self.nonfinite,
        )?;
        self.attempts += 1;
        let last = self.t + 1.01 * self.h >= self.t_end;
        if last {
            self.h = self.t_end - self.t;
        }
        Ok(last)
    }

    /// The end of the step attempted (exactly `t_end` for the last one).
    pub(crate) fn t_new(&self, last: bool) -> f64 {
        if last {
            self.t_end
        } else {
            self.t + self.h
        }
    }

    /// Records the outputs in `(t, t_new]` of an accepted step: `y_new` at
    /// `t_new` itself, the step's interpolant `dense` before it.
    pub(crate) fn record(&mut self, t_new: f64, y_new: &[f64], dense: impl Fn(f64) -> Vec<f64>) {
        while self.idx < self.t_out.len() && self.t_out[self.idx] <= t_new {
            let tq = self.t_out[self.idx];
            self.out.push(if tq == t_new {
                y_new.to_vec()
            } else {
                dense(tq)
            });
            self.idx += 1;
        }
    }

    pub(crate) fn finish(self) -> SimResult {
        SimResult {
            t: self.t_out.to_vec(),
            x: self.out,
            stats: self.stats,
        }
    }
}
