//! Exact Hessians of CL, CDi and S (`vlm_hessians`) against central differences of the
//! exact gradient (`FastVlm` over `DualSVec64<10>`, itself equal to the dual path of
//! `tests/aero/fast.rs` and to finite differences in `tests/aero/derivs.rs`).
//!
//! Reference: the fourth-order stencil `(−g(x+2h) + 8g(x+h) − 8g(x−h) + g(x−2h))/12h`,
//! h = 1e-3 (truncation O(h⁴) ≈ 1e-12, rounding ≈ 1e-12/h ≈ 1e-9 relative). Tolerance: 1e-6
//! relative to the largest entry of the Hessian row, or to 1e-6 times the largest gradient
//! entry when the row is smaller (S is linear in the chord, its Hessian is 0 and the
//! differences are rounding noise of ~1e-13). Value and gradient: 1e-10 relative to the exact first-order path;
//! symmetry: 1e-10 relative.

use crate::design;
use mdl::aero::*;
use nalgebra::{Const, U1};
use num_dual::DualSVec64;

type D10 = DualSVec64<10>;
const ALPHA_DEG: f64 = 6.0;
const H: f64 = 1e-3;

/// (S, CL, CDi) with their exact gradients from the first-order path.
fn gradients(x: &[f64], ns: usize, nc: usize) -> [(f64, [f64; 10]); 3] {
    let xd: Vec<D10> = x
        .iter()
        .enumerate()
        .map(|(i, &v)| D10::from_re(v).derivative(i))
        .collect();
    let pf = Planform::explorer(xd[..5].to_vec(), xd[5..].to_vec()).unwrap();
    let vlm = FastVlm::new(pf.mesh(ns, nc, Spacing::SineTip).unwrap()).unwrap();
    let s = vlm.analyse(D10::from(ALPHA_DEG.to_radians())).unwrap();
    [vlm.area(), s.cl, s.cdi].map(|v| {
        let g = v.eps.unwrap_generic(Const::<10>, U1);
        (v.re, std::array::from_fn(|i| g[i]))
    })
}

fn check(ns: usize, nc: usize) {
    let x = design();
    let pf = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
    let t = std::time::Instant::now();
    let h = vlm_hessians(&pf, ns, nc, Spacing::SineTip, ALPHA_DEG.to_radians()).unwrap();
    println!("vlm_hessians {ns}x{nc}: {:?}", t.elapsed());
    let exact = gradients(&x, ns, nc);
    let fd: Vec<[[f64; 10]; 3]> = (0..10)
        .map(|k| {
            let at = |d: f64| {
                let mut y = x.clone();
                y[k] += d;
                gradients(&y, ns, nc)
            };
            let (p2, p1, m1, m2) = (at(2.0 * H), at(H), at(-H), at(-2.0 * H));
            std::array::from_fn(|o| {
                std::array::from_fn(|j| {
                    (-p2[o].1[j] + 8.0 * p1[o].1[j] - 8.0 * m1[o].1[j] + m2[o].1[j]) / (12.0 * H)
                })
            })
        })
        .collect();
    for (o, (name, out)) in [("S", &h.area), ("CL", &h.cl), ("CDi", &h.cdi)]
        .into_iter()
        .enumerate()
    {
        let (v, g) = exact[o];
        assert!((out.value - v).abs() <= 1e-12 * v.abs(), "{name} value");
        let gs = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..10 {
            assert!(
                (out.gradient[j] - g[j]).abs() <= 1e-10 * gs,
                "{name} grad {j}"
            );
        }
        let hs = out.hessian.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = 0.0f64;
        for j in 0..10 {
            let row = (0..10).fold(0.0f64, |m, k| m.max(fd[k][o][j].abs()));
            for k in 0..10 {
                let e = (out.h(j, k) - fd[k][o][j]).abs() / row.max(1e-6 * gs);
                worst = worst.max(e);
                assert!(
                    e < 1e-6,
                    "{name} H[{j}][{k}] = {} vs FD {} (rel {e:e})",
                    out.h(j, k),
                    fd[k][o][j]
                );
                assert!((out.h(j, k) - out.h(k, j)).abs() <= 1e-10 * hs.max(1e-300));
            }
        }
        println!("{name}: max |H| {hs:.3e}, worst rel. deviation from FD {worst:.2e}");
    }
}

#[test]
fn hessians_match_differences_of_the_exact_gradient_20x2() {
    check(20, 2);
}

#[test]
fn hessians_match_differences_of_the_exact_gradient_6x3() {
    check(6, 3);
}

#[test]
fn hessians_reject_bad_input() {
    let x = design();
    let pf = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
    assert!(vlm_hessians(&pf, 20, 2, Spacing::SineTip, f64::NAN).is_err());
    assert!(matches!(
        vlm_hessians(&pf, 0, 2, Spacing::SineTip, 0.1),
        Err(AeroError::NoPanels { .. })
    ));
    let mut neg = pf.clone();
    neg.chord_cp[4] = -1.0;
    assert!(matches!(
        vlm_hessians(&neg, 20, 2, Spacing::SineTip, 0.1),
        Err(AeroError::NonPositiveChord { .. })
    ));
}
