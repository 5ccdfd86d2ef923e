//! The start of a solve: the warm start and the bounds are checked, the
//! problem is scaled (variable hints, then IPOPT's gradient-based function
//! scaling at the starting point), the starting point is projected onto the
//! box and the multipliers are initialised (given, or least squares).

use super::super::iterate::{invalid, Bounds, Iterate};
use super::super::multipliers::least_squares_multipliers;
use super::super::nlp::Nlp;
use super::super::scaled::Scaled;
use super::super::settings::SqpSettings;
use super::super::solution::Solution;
use super::WarmStart;

/// The scaled problem, its bounds and the first iterate; or the
/// `InvalidProblem` solution saying what is wrong.
pub(crate) fn start<'a>(
    nlp: &'a mut dyn Nlp,
    start: &WarmStart,
    s: &SqpSettings,
) -> Result<(Scaled<'a>, Bounds, Iterate), Box<Solution>> {
    let (n, m) = (nlp.n(), nlp.m());
    check_warm_start(start, n, m)?;
    let mut xl = vec![0.0; n];
    let mut xu = vec![0.0; n];
    let mut gl = vec![0.0; m];
    let mut gu = vec![0.0; m];
    nlp.variable_bounds(&mut xl, &mut xu);
    nlp.constraint_bounds(&mut gl, &mut gu);
    if let Some(i) = (0..n).find(|&i| xl[i].is_nan() || xu[i].is_nan() || xl[i] > xu[i]) {
        let message = format!(
            "variable {} has bounds [{}, {}]",
            nlp.variable_name(i),
            xl[i],
            xu[i]
        );
        return Err(Box::new(invalid(n, m, message)));
    }
    if let Some(j) = (0..m).find(|&j| gl[j].is_nan() || gu[j].is_nan() || gl[j] > gu[j]) {
        let message = format!(
            "constraint {} has bounds [{}, {}]",
            nlp.constraint_name(j),
            gl[j],
            gu[j]
        );
        return Err(Box::new(invalid(n, m, message)));
    }
    let mut p = Scaled::new(nlp).map_err(|e| Box::new(invalid(n, m, e)))?;
    let x = scaled_start(&p, &start.x, &mut xl, &mut xu);
    let mut b = Bounds {
        xl,
        xu,
        gl,
        gu,
        jr: p.jac_rows.clone(),
        jc: p.jac_cols.clone(),
    };
    let mut it = first_iterate(&mut p, x, s);
    for j in 0..m {
        b.gl[j] *= p.sc[j];
        b.gu[j] *= p.sc[j];
    }
    initial_multipliers(&p, &b, &mut it, start, s);
    Ok((p, b, it))
}

/// The warm start's lengths.
fn check_warm_start(start: &WarmStart, n: usize, m: usize) -> Result<(), Box<Solution>> {
    if start.x.len() != n {
        let message = format!("starting point has {} entries, expected {n}", start.x.len());
        return Err(Box::new(invalid(n, m, message)));
    }
    for (name, v, len) in [
        ("lambda", &start.lambda, m),
        ("z_lower", &start.z_lower, n),
        ("z_upper", &start.z_upper, n),
    ] {
        if let Some(v) = v {
            if v.len() != len {
                let message = format!("warm-start {name} has {} entries, expected {len}", v.len());
                return Err(Box::new(invalid(n, m, message)));
            }
        }
    }
    Ok(())
}

/// Scales the bounds in place and returns the scaled starting point,
/// projected onto the box (a non-finite entry goes to a finite bound, else
/// 0).
fn scaled_start(p: &Scaled, x0: &[f64], xl: &mut [f64], xu: &mut [f64]) -> Vec<f64> {
    let mut x = vec![0.0; x0.len()];
    for i in 0..x.len() {
        let d = p.dx[i];
        xl[i] /= d;
        xu[i] /= d;
        x[i] = (x0[i] / d).clamp(xl[i], xu[i]);
        if !x[i].is_finite() {
            x[i] = if xl[i].is_finite() {
                xl[i]
            } else if xu[i].is_finite() {
                xu[i]
            } else {
                0.0
            };
        }
    }
    x
}

/// The functions and derivatives at `x`, after which the function scaling
/// is chosen (automatic scaling) and applied to them.
fn first_iterate(p: &mut Scaled, x: Vec<f64>, s: &SqpSettings) -> Iterate {
    let (n, m) = (p.n, p.m);
    let mut f = p.objective(&x);
    let mut g = vec![0.0; n];
    let mut c = vec![0.0; m];
    let mut jac = vec![0.0; p.jac_rows.len()];
    p.gradient(&x, &mut g);
    p.constraints(&x, &mut c);
    p.jacobian(&x, &mut jac);
    if s.automatic_scaling {
        p.set_function_scaling(
            s.scaling_max_gradient,
            s.scaling_min_value,
            &mut f,
            &mut g,
            &mut c,
            &mut jac,
        );
    }
    Iterate {
        x,
        f,
        g,
        c,
        jac,
        lam: vec![0.0; m],
        zl: vec![0.0; n],
        zu: vec![0.0; n],
    }
}

/// The warm start's multipliers, scaled; else least-squares constraint
/// multipliers (IPOPT's initialisation) when enabled.
fn initial_multipliers(
    p: &Scaled,
    b: &Bounds,
    it: &mut Iterate,
    start: &WarmStart,
    s: &SqpSettings,
) {
    let (n, m) = (p.n, p.m);
    if let Some(l) = &start.lambda {
        for j in 0..m {
            it.lam[j] = l[j] * p.sf / p.sc[j];
        }
    }
    if start.lambda.is_none() && s.least_squares_multipliers {
        if let Some(l) = least_squares_multipliers(b, it, s.multiplier_init_max) {
            it.lam = l;
        }
    }
    if let Some(z) = &start.z_lower {
        for i in 0..n {
            it.zl[i] = z[i].max(0.0) * p.dx[i] * p.sf;
        }
    }
    if let Some(z) = &start.z_upper {
        for i in 0..n {
            it.zu[i] = z[i].max(0.0) * p.dx[i] * p.sf;
        }
    }
}
