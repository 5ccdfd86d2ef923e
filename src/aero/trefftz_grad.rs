//! The Trefftz-plane induced drag of [`super::vlm`] (Katz & Plotkin, "Low-Speed
//! Aerodynamics", 2nd ed., §8.3 and §12.3: 2-D line vortices of strength
//! `σ_j = G_{j−1} − G_j` at the stations `y_j`, mirrored) in `f64` with its exact gradient
//! with respect to the strip circulations `G`, the stations `y` and the reference area by
//! hand-written reverse mode (Griewank & Walther, "Evaluating Derivatives", 2nd ed., §3.2),
//! then the derivative of any [`LinearSolveDual`] by the chain rule. The `O(n_span²)`
//! kernel runs once in `f64` instead of in `n`-direction dual arithmetic; the derivatives
//! cost `O(n_span n)`.

use super::linsolve::LinearSolveDual;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// `CDi = −(2/S) Σ_i G_i w_i (y_{i+1} − y_i)`, `w_i = Σ_j σ_j K_ij / 2π`,
/// `K_ij = 1/(ȳ_i − y_j) − 1/(ȳ_i + y_j)` (`ȳ_i` the strip midpoint; the same sums as
/// [`super::vlm::trefftz_strips`]) and its gradient `(∂/∂G, ∂/∂y, ∂/∂S)`.
pub(crate) fn trefftz_value_grad(
    g: &[f64],
    y: &[f64],
    area: f64,
) -> (f64, Vec<f64>, Vec<f64>, f64) {
    let ns = g.len();
    let sigma: Vec<f64> = (0..=ns)
        .map(|j| {
            let inboard = if j > 0 { g[j - 1] } else { 0.0 };
            let outboard = if j < ns { g[j] } else { 0.0 };
            inboard - outboard
        })
        .collect();
    let mut gg = vec![0.0; ns];
    let mut gy = vec![0.0; ns + 1];
    let mut gsigma = vec![0.0; ns + 1];
    let mut sum = 0.0;
    // ∂CDi/∂sum.
    let gsum = -2.0 / area;
    for i in 0..ns {
        let ym = (y[i] + y[i + 1]) * 0.5;
        let mut acc = 0.0;
        for j in 0..=ns {
            acc += sigma[j] * (1.0 / (ym - y[j]) - 1.0 / (ym + y[j]));
        }
        let w = acc / TWO_PI;
        let dy = y[i + 1] - y[i];
        sum += g[i] * w * dy;
        // Reverse: sum += G_i w_i Δy_i.
        gg[i] += gsum * w * dy;
        let gw = gsum * g[i] * dy;
        let gdy = gsum * g[i] * w;
        gy[i + 1] += gdy;
        gy[i] -= gdy;
        // w_i = Σ_j σ_j K_ij / 2π.
        let gk = gw / TWO_PI;
        let mut gym = 0.0;
        for j in 0..=ns {
            let (u, v) = (1.0 / (ym - y[j]), 1.0 / (ym + y[j]));
            gsigma[j] += gk * (u - v);
            // ∂K/∂ȳ = −u² + v², ∂K/∂y_j = u² + v².
            let s = gk * sigma[j];
            gym += s * (v * v - u * u);
            gy[j] += s * (u * u + v * v);
        }
        gy[i] += gym * 0.5;
        gy[i + 1] += gym * 0.5;
    }
    for j in 0..=ns {
        if j > 0 {
            gg[j - 1] += gsigma[j];
        }
        if j < ns {
            gg[j] -= gsigma[j];
        }
    }
    let cdi = -sum * 2.0 / area;
    (cdi, gg, gy, -cdi / area)
}

/// [`super::vlm::trefftz_strips`] for any [`LinearSolveDual`]: the value and gradient of
/// [`trefftz_value_grad`], times the derivative parts of `g`, `y` and `area`.
pub(crate) fn trefftz_strips_fast<D: LinearSolveDual + Copy>(g: &[D], y: &[D], area: D) -> D {
    let n = D::n_directions(g)
        .max(D::n_directions(y))
        .max(D::n_directions(&[area]));
    let gr: Vec<f64> = g.iter().map(|v| v.re()).collect();
    let yr: Vec<f64> = y.iter().map(|v| v.re()).collect();
    let (cdi, gg, gy, ga) = trefftz_value_grad(&gr, &yr, area.re());
    if n == 0 {
        return D::from(cdi);
    }
    let mut d = vec![0.0; n];
    let mut buf = vec![0.0; n];
    for (v, w) in g
        .iter()
        .zip(&gg)
        .chain(y.iter().zip(&gy))
        .chain([(&area, &ga)])
    {
        v.derivative_parts(&mut buf);
        for (dk, bk) in d.iter_mut().zip(&buf) {
            *dk += w * bk;
        }
    }
    D::from_parts(cdi, &d)
}
