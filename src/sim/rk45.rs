//! Dormand–Prince 5(4) (Dormand & Prince 1980, "A family of embedded Runge–Kutta
//! formulae", J. Comp. Appl. Math. 6) as in Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I* (2nd ed.): the 7-stage FSAL tableau (Table
//! 5.2 of §II.5), error `‖h Σ e_i k_i‖` in the RMS norm, the PI step-size controller
//! of §II.4/IV.2 (exponent 0.2 − 0.75β, β = 0.04, safety 0.9, factor bounds
//! [0.2, 10]) and Dormand & Prince's continuous 4th-order extension (§II.6) for the
//! output times.

use super::{check_finite, scaled_rms, Run, SimError, SimOptions, SimResult};

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    // Row 7 = the 5th-order weights b (FSAL).
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// `e = b − b̂` (5th minus 4th order weights).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Dense-output coefficients of the 4th-order continuous extension (HNW I §II.6).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// One Dormand–Prince step from `(t, y)` with `k[0] = f(t, y)`: fills `k[1..7]`
/// (`k[6] = f(t + h, y_new)`) and `y_new`.
fn step(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    y: &[f64],
    h: f64,
    k: &mut [Vec<f64>; 7],
    y_new: &mut [f64],
) {
    let n = y.len();
    let mut tmp = vec![0.0; n];
    for s in 1..7 {
        for j in 0..n {
            let mut acc = 0.0;
            for (r, kr) in k.iter().enumerate().take(s) {
                acc += A[s][r] * kr[j];
            }
            tmp[j] = y[j] + h * acc;
        }
        if s == 6 {
            y_new.copy_from_slice(&tmp);
        }
        f(t + C[s] * h, &tmp, &mut k[s]);
    }
}

/// The PI step-size controller (HNW I §IV.2): safety factor, bounds of
/// the step-size quotient `h / h_new`, and `β`; the error's exponent is
/// `0.2 − 0.75 β`.
const SAFE: f64 = 0.9;
const FACC1: f64 = 5.0;
const FACC2: f64 = 0.1;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;

/// Integrate `x' = f(t, x)` from `(t0, x0)`; returns the states at `t_out`
/// (strictly increasing, `≥ t0`).
pub fn integrate(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    t0: f64,
    x0: &[f64],
    t_out: &[f64],
    opts: &SimOptions,
) -> Result<SimResult, SimError> {
    let Some((mut run, f0)) = Run::start(&mut f, t0, x0, t_out, opts, (5, opts))? else {
        return Ok(Run::empty());
    };
    let n = x0.len();
    let mut y = x0.to_vec();
    let mut k: [Vec<f64>; 7] = std::array::from_fn(|_| vec![0.0; n]);
    k[0] = f0;
    let mut facold: f64 = 1e-4;
    let mut last_rejected = false;
    let mut y_new = vec![0.0; n];
    let mut err_v = vec![0.0; n];
    while run.pending() {
        let last = run.attempt(opts.max_steps)?;
        let (t, h) = (run.t, run.h);
        step(&mut f, t, &y, h, &mut k, &mut y_new);
        run.stats.f_evals += 6;
        for j in 0..n {
            err_v[j] = h * (0..7).map(|s| E[s] * k[s][j]).sum::<f64>();
        }
        let err = scaled_rms(&err_v, &y, &y_new, opts);
        if !err.is_finite() {
            // A stage left the region where f is finite: retry much shorter.
            run.nonfinite = (1..7).find_map(|s| {
                k[s].iter()
                    .position(|v| !v.is_finite())
                    .map(|j| (j, t + C[s] * h))
            });
            run.stats.rejected += 1;
            last_rejected = true;
            run.h *= 0.1;
            continue;
        }
        let fac11 = err.powf(EXPO1);
        if err <= 1.0 {
            run.nonfinite = None;
            run.stats.accepted += 1;
            let t_new = run.t_new(last);
            run.record(t_new, &y_new, |tq| dense(&y, &y_new, &k, h, (tq - t) / h));
            check_finite(&y_new, "state", t_new)?;
            check_finite(&k[6], "rate", t_new)?;
            let mut fac = fac11 / facold.powf(BETA);
            fac = (fac / SAFE).clamp(FACC2, FACC1);
            let mut h_new = (h / fac).min(opts.h_max);
            if last_rejected {
                h_new = h_new.min(h);
            }
            facold = err.max(1e-4);
            last_rejected = false;
            run.t = t_new;
            std::mem::swap(&mut y, &mut y_new);
            let k7 = k[6].clone();
            k[0].copy_from_slice(&k7);
            run.h = h_new;
        } else {
            run.stats.rejected += 1;
            last_rejected = true;
            run.h /= FACC1.min(fac11 / SAFE);
        }
    }
    Ok(run.finish())
}

/// Continuous extension at `t + θh` (HNW I §II.6, eq. 6.12 form as in DOPRI5):
/// `y + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ) r5)))`.
fn dense(y: &[f64], y_new: &[f64], k: &[Vec<f64>; 7], h: f64, theta: f64) -> Vec<f64> {
    let th1 = 1.0 - theta;
    (0..y.len())
        .map(|j| {
            let r2 = y_new[j] - y[j];
            let r3 = h * k[0][j] - r2;
            let r4 = r2 - h * k[6][j] - r3;
            let r5 = h * (0..7).map(|s| D[s] * k[s][j]).sum::<f64>();
            y[j] + theta * (r2 + th1 * (r3 + theta * (r4 + th1 * r5)))
        })
        .collect()
}

/// `steps` equal Dormand–Prince steps (5th-order solution, no error control) from
/// `(t0, x0)` to `t_end`; for order-of-accuracy checks and fixed-grid replays.
pub fn integrate_fixed(
    mut f: impl FnMut(f64, &[f64], &mut [f64]),
    t0: f64,
    x0: &[f64],
    t_end: f64,
    steps: usize,
) -> Result<Vec<f64>, SimError> {
    let h = super::fixed_step(t0, x0, t_end, steps)?;
    let n = x0.len();
    let mut y = x0.to_vec();
    let mut y_new = vec![0.0; n];
    let mut k: [Vec<f64>; 7] = std::array::from_fn(|_| vec![0.0; n]);
    for i in 0..steps {
        let t = t0 + i as f64 * h;
        f(t, &y, &mut k[0]);
        step(&mut f, t, &y, h, &mut k, &mut y_new);
        check_finite(&y_new, "state", t + h)?;
        std::mem::swap(&mut y, &mut y_new);
    }
    Ok(y)
}
