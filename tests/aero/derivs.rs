//! Exact shape derivatives of the vortex lattice and the polar fit (benchmarks.md B4):
//! forward-mode AD with `DualSVec64<10>` (chord and x-shear control points at once) against
//! central finite differences of the `f64` analysis.
//!
//! Tolerance: 1e-6 relative on every entry above a noise floor of 1e-7 times the largest
//! entry of its row. Reference: the fourth-order central difference
//! `(−f(x+2h) + 8 f(x+h) − 8 f(x−h) + f(x−2h)) / 12h` with h = 1e-3 (control points are
//! O(1) m): truncation error O(h⁴) ≈ 1e-12 and rounding error O(κ ε / h) ≈ 1e-11 relative.
//! (The second-order stencil with h = 1e-6 has rounding noise of ~1e-9 absolute from the
//! linear solve, too much for the smallest shear derivatives, ~1e-4.)

use crate::design;
use mdl::aero::*;
use nalgebra::{Const, U1};
use num_dual::DualSVec64;

type D10 = DualSVec64<10>;
const ALPHA: [f64; 3] = [2.0, 6.0, 10.0];
const H: f64 = 1e-3;

/// (CL, CDi) at the three angles and S, for a design vector of any dual type.
fn outputs<D: LinearSolveDual + Copy>(x: &[D]) -> Vec<D> {
    let pf = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
    let vlm = Vlm::new(pf.mesh(20, 2, Spacing::SineTip).unwrap()).unwrap();
    let mut out = vec![vlm.area()];
    for a in ALPHA {
        let s = vlm.analyse(D::from(a.to_radians())).unwrap();
        out.push(s.cl);
        out.push(s.cdi);
    }
    let fit =
        PolarFit::from_vlm(&vlm, 2f64.to_radians(), 6f64.to_radians(), EXPLORER_CD_PAR).unwrap();
    out.extend([fit.cl_alpha, fit.cl0, fit.k, fit.cd0_vlm]);
    out
}

const NAMES: [&str; 11] = [
    "S", "CL(2)", "CDi(2)", "CL(6)", "CDi(6)", "CL(10)", "CDi(10)", "CL_alpha", "CL0", "k",
    "CD0_vlm",
];

fn ad_jacobian() -> Vec<[f64; 10]> {
    let x: Vec<D10> = design()
        .iter()
        .enumerate()
        .map(|(i, &v)| D10::from_re(v).derivative(i))
        .collect();
    outputs(&x)
        .into_iter()
        .map(|o| {
            let g = o.eps.unwrap_generic(Const::<10>, U1);
            std::array::from_fn(|i| g[i])
        })
        .collect()
}

fn fd_jacobian() -> Vec<[f64; 10]> {
    let x0 = design();
    let mut jac = vec![[0.0; 10]; NAMES.len()];
    for i in 0..10 {
        let at = |t: f64| {
            let mut x = x0.clone();
            x[i] += t;
            outputs(&x)
        };
        let (fp2, fp, fm, fm2) = (at(2.0 * H), at(H), at(-H), at(-2.0 * H));
        for (r, row) in jac.iter_mut().enumerate() {
            row[i] = (-fp2[r] + 8.0 * fp[r] - 8.0 * fm[r] + fm2[r]) / (12.0 * H);
        }
    }
    jac
}

#[test]
fn shape_derivatives_match_central_differences() {
    let x: Vec<D10> = design()
        .iter()
        .enumerate()
        .map(|(i, &v)| D10::from_re(v).derivative(i))
        .collect();
    let values: Vec<f64> = outputs(&x).iter().map(|o| o.re).collect();
    // The dual run's real parts are the f64 analysis exactly (same arithmetic on values).
    let plain = outputs(&design());
    for (a, b) in values.iter().zip(&plain) {
        assert!((a - b).abs() <= 1e-14 * b.abs().max(1e-300), "{a} vs {b}");
    }
    let (ad, fd) = (ad_jacobian(), fd_jacobian());
    let mut worst = 0.0f64;
    for (r, name) in NAMES.iter().enumerate() {
        let scale = fd[r].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        println!("d{name:8}/d[c0..c4, s0..s4] = {:+.4e}", Dbg(&ad[r]));
        for i in 0..10 {
            if fd[r][i].abs() < 1e-7 * scale {
                // Below the noise floor (dS/d shear is exactly 0): absolute check instead.
                assert!((ad[r][i] - fd[r][i]).abs() < 1e-6 * scale, "{name} {i}");
                continue;
            }
            let rel = (ad[r][i] - fd[r][i]).abs() / fd[r][i].abs();
            worst = worst.max(rel);
            assert!(
                rel < 1e-6,
                "d{name}/dx{i}: AD {} FD {} rel {rel:.2e}",
                ad[r][i],
                fd[r][i]
            );
        }
    }
    println!("largest relative AD-FD difference: {worst:.2e}");
}

struct Dbg<'a>(&'a [f64; 10]);
impl std::fmt::LowerExp for Dbg<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for v in self.0 {
            std::fmt::LowerExp::fmt(v, f)?;
            write!(f, " ")?;
        }
        Ok(())
    }
}

/// The area derivative has a closed form: S = 2 Σ_strips Δy (c_j cos θ_j + c_{j+1} cos θ_{j+1})/2
/// is linear in the chord control points, so dS/dP_i = 2 Σ Δy (N_i(η_j) cos θ_j + N_i(η_{j+1}) cos θ_{j+1})/2
/// exactly (1e-12 relative), and dS/d(shear) = 0 exactly.
#[test]
fn area_derivative_closed_form() {
    let ad = &ad_jacobian()[0];
    let basis = explorer_basis().unwrap();
    let eta = Spacing::SineTip.stations(20);
    let theta = |e: f64| EXPLORER_TWIST_TIP * e;
    for i in 0..5 {
        let exact: f64 = eta
            .windows(2)
            .map(|w| {
                let dy = 10.0 * (w[1] - w[0]);
                dy * (basis.eval(w[0])[i] * theta(w[0]).cos()
                    + basis.eval(w[1])[i] * theta(w[1]).cos())
            })
            .sum();
        assert!(
            (ad[i] - exact).abs() < 1e-12 * exact.abs(),
            "dS/dc{i}: {} vs {exact}",
            ad[i]
        );
        assert_eq!(ad[5 + i], 0.0);
    }
}
