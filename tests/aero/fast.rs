//! The all-`f64` derivative path (`FastVlm`, one factorisation, hand-written local adjoints
//! of the Biot–Savart kernels) against the reference path (`Vlm` over `DualSVec64<10>`,
//! every kernel in dual arithmetic; itself checked against finite differences in
//! `tests/aero/derivs.rs`). Both are exact, so they agree to rounding: tolerance 1e-9
//! relative (to the largest derivative of the output, so that derivatives that are zero
//! by symmetry do not divide by ~0). Values: 1e-12 relative.

use mdl::aero::*;
use nalgebra::{Const, U1};
use num_dual::DualSVec64;

type D10 = DualSVec64<10>;

/// The baseline design ([`crate::design`]), each entry seeded with its own direction.
fn design() -> Vec<D10> {
    crate::design()
        .iter()
        .enumerate()
        .map(|(i, &v)| D10::from_re(v).derivative(i))
        .collect()
}

fn grad(v: &D10) -> [f64; 10] {
    let g = v.eps.unwrap_generic(Const::<10>, U1);
    std::array::from_fn(|i| g[i])
}

fn close(what: &str, fast: &D10, slow: &D10) {
    let rel = (fast.re - slow.re).abs() / slow.re.abs().max(1e-300);
    assert!(
        rel < 1e-12,
        "{what}: value {} vs {} ({rel:e})",
        fast.re,
        slow.re
    );
    let (gf, gs) = (grad(fast), grad(slow));
    let scale = gs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for k in 0..10 {
        let err = (gf[k] - gs[k]).abs() / scale;
        assert!(
            err < 1e-9,
            "{what}: d/dx{k} fast {} vs dual {} ({err:e})",
            gf[k],
            gs[k]
        );
    }
}

#[test]
fn fast_path_matches_dual_path_for_all_outputs() {
    let x = design();
    for (ns, nc) in [(20, 2), (8, 3)] {
        let pf = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
        let mesh = pf.mesh(ns, nc, Spacing::SineTip).unwrap();
        let slow = Vlm::new(mesh.clone()).unwrap();
        let fast = FastVlm::new(mesh).unwrap();
        close("S", &fast.area(), &slow.area());
        for a in [-2.0f64, 2.0, 6.0, 10.0] {
            let alpha = D10::from(a.to_radians());
            let (sf, ss) = (fast.analyse(alpha).unwrap(), slow.analyse(alpha).unwrap());
            close(&format!("CL({a})"), &sf.cl, &ss.cl);
            close(&format!("CDi({a})"), &sf.cdi, &ss.cdi);
            close(&format!("e({a})"), &sf.span_efficiency, &ss.span_efficiency);
            for (j, (p, q)) in sf.strips.iter().zip(&ss.strips).enumerate() {
                close(&format!("cl c strip {j} ({a})"), &p.cl_c, &q.cl_c);
            }
        }
    }
}

#[test]
fn fast_path_in_f64_gives_the_reference_values() {
    let mut x = explorer_baseline_chord().unwrap();
    x.extend([0.0; 5]);
    let pf = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
    let mesh = pf.mesh(20, 2, Spacing::SineTip).unwrap();
    let (slow, fast) = (Vlm::new(mesh.clone()).unwrap(), FastVlm::new(mesh).unwrap());
    for a in [2.0f64, 6.0] {
        let (sf, ss) = (
            fast.analyse(a.to_radians()).unwrap(),
            slow.analyse(a.to_radians()).unwrap(),
        );
        for (f, s) in [(sf.cl, ss.cl), (sf.cdi, ss.cdi)] {
            assert!((f - s).abs() < 1e-12 * s.abs(), "{f} vs {s}");
        }
    }
}

#[test]
fn fast_path_rejects_a_non_finite_angle() {
    let mut x = explorer_baseline_chord().unwrap();
    x.extend([0.0; 5]);
    let pf = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
    let fast = FastVlm::new(pf.mesh(4, 1, Spacing::SineTip).unwrap()).unwrap();
    assert!(matches!(
        fast.analyse(f64::NAN),
        Err(AeroError::NonFinite { .. })
    ));
}

/// `vlm_gradients` (runtime number of variables) against the reference dual path, same
/// tolerances as above.
#[test]
fn vlm_gradients_match_the_dual_path() {
    let x = design();
    let re: Vec<f64> = x.iter().map(|v| v.re).collect();
    let pf = Planform::explorer(re[..5].to_vec(), re[5..].to_vec()).unwrap();
    let g = vlm_gradients(&pf, 20, 2, Spacing::SineTip, 6f64.to_radians()).unwrap();
    let pfd = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
    let slow = Vlm::new(pfd.mesh(20, 2, Spacing::SineTip).unwrap()).unwrap();
    let s = slow.analyse(D10::from(6f64.to_radians())).unwrap();
    let as_dual = |v: &ShapeGradient| {
        let mut e = nalgebra::SVector::<f64, 10>::zeros();
        for (d, s) in e.iter_mut().zip(&v.gradient) {
            *d = *s;
        }
        D10::new(v.value, num_dual::Derivative::some(e))
    };
    close("CL", &as_dual(&g.cl), &s.cl);
    close("CDi", &as_dual(&g.cdi), &s.cdi);
    close("S", &as_dual(&g.area), &slow.area());
    close("e", &as_dual(&g.span_efficiency), &s.span_efficiency);
    assert_eq!(g.cl_c.len(), 20);
    for (a, b) in g.cl_c.iter().zip(&s.strips) {
        close("cl c", &as_dual(a), &b.cl_c);
    }
}

/// Geometry that moves in y too (the half span as direction 5, a tip twist as direction 6,
/// the chord control points as 0–4): the derivative sweep then keeps the y derivatives of
/// the leg and collocation points. Same reference and tolerances as above.
#[test]
fn fast_path_matches_dual_path_when_the_span_and_twist_vary() {
    let x = design();
    let half_span = D10::from_re(EXPLORER_HALF_SPAN).derivative(5);
    let shear: Vec<D10> = x[5..].iter().map(|v| D10::from(v.re)).collect();
    let pf = Planform::new(
        half_span,
        x[..5].to_vec(),
        shear,
        explorer_basis().unwrap(),
        0.0,
        0.0,
    )
    .unwrap();
    let tip_twist = D10::from_re(EXPLORER_TWIST_TIP).derivative(6);
    for (ns, nc) in [(12, 2), (5, 3)] {
        let mut s = pf.sections(ns, Spacing::SineTip).unwrap();
        let eta = Spacing::SineTip.stations(ns);
        s.twist = eta.iter().map(|e| tip_twist * *e).collect();
        let mesh = Mesh::from_sections(&s, nc).unwrap();
        let slow = Vlm::new(mesh.clone()).unwrap();
        let fast = FastVlm::new(mesh).unwrap();
        close("S", &fast.area(), &slow.area());
        for a in [-2.0f64, 6.0] {
            let alpha = D10::from(a.to_radians());
            let (sf, ss) = (fast.analyse(alpha).unwrap(), slow.analyse(alpha).unwrap());
            close(&format!("CL({a})"), &sf.cl, &ss.cl);
            close(&format!("CDi({a})"), &sf.cdi, &ss.cdi);
            for (j, (p, q)) in sf.strips.iter().zip(&ss.strips).enumerate() {
                close(&format!("cl c strip {j} ({a})"), &p.cl_c, &q.cl_c);
            }
        }
    }
}
