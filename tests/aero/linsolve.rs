//! `solve_dual` (one real LU, derivative directions as extra right-hand sides) against an
//! independent computation: Cramer's rule for a 3 × 3 system evaluated directly in dual
//! arithmetic (so its derivatives are exact). Tolerance 1e-13 relative (rounding only).

use mdl::aero::{solve_dual, LinearSolveDual};
use nalgebra::{Const, Dyn, U1};
use num_dual::{Dual64, DualDVec64, DualNum, DualSVec64};

fn system<D: DualNum<Primitive = f64> + Copy>(p: D, q: D) -> (Vec<D>, Vec<D>) {
    let one = D::one();
    let a = vec![
        p * 2.0 + 3.0,
        one,
        q,
        one * 0.5,
        q.sin() + 4.0,
        one,
        p * q,
        one * 2.0,
        p + 5.0,
    ];
    (a, vec![p, q * q + 1.0, p.exp()])
}

fn det3<D: DualNum<Primitive = f64> + Copy>(m: &[D]) -> D {
    m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
        + m[2] * (m[3] * m[7] - m[4] * m[6])
}

fn cramer<D: DualNum<Primitive = f64> + Copy>(a: &[D], b: &[D]) -> Vec<D> {
    let d = det3(a);
    (0..3)
        .map(|c| {
            let mut m = a.to_vec();
            for r in 0..3 {
                m[r * 3 + c] = b[r];
            }
            det3(&m) / d
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-13 * (1.0 + b.abs())
}

#[test]
fn f64_and_dual64() {
    let (a, b) = system(0.3, -0.7);
    for (x, y) in solve_dual(&a, &b).unwrap().iter().zip(cramer(&a, &b)) {
        assert!(close(*x, y));
    }
    let (a, b) = system(Dual64::new(0.3, 1.0), Dual64::from(-0.7));
    for (x, y) in solve_dual(&a, &b).unwrap().iter().zip(cramer(&a, &b)) {
        assert!(close(x.re, y.re) && close(x.eps, y.eps), "{x} vs {y}");
    }
}

#[test]
fn static_and_dynamic_vector_duals() {
    let p = DualSVec64::<2>::from_re(0.3).derivative(0);
    let q = DualSVec64::<2>::from_re(-0.7).derivative(1);
    let (a, b) = system(p, q);
    for (x, y) in solve_dual(&a, &b).unwrap().iter().zip(cramer(&a, &b)) {
        let (gx, gy) = (
            x.eps.unwrap_generic(Const::<2>, U1),
            y.eps.unwrap_generic(Const::<2>, U1),
        );
        assert!(close(x.re, y.re) && close(gx[0], gy[0]) && close(gx[1], gy[1]));
    }
    // DualDVec64 is not Copy: build the same system by hand through clones.
    let p = DualDVec64::from_re(0.3).derivative(2, 0);
    let q = DualDVec64::from_re(-0.7).derivative(2, 1);
    let one = DualDVec64::from(1.0);
    let a = vec![
        p.clone() * 2.0 + 3.0,
        one.clone(),
        q.clone(),
        one.clone() * 0.5,
        q.clone().sin() + 4.0,
        one.clone(),
        p.clone() * q.clone(),
        one.clone() * 2.0,
        p.clone() + 5.0,
    ];
    let b = vec![p.clone(), q.clone() * q.clone() + 1.0, p.clone().exp()];
    let x = solve_dual(&a, &b).unwrap();
    let (ps, qs) = (
        DualSVec64::<2>::from_re(0.3).derivative(0),
        DualSVec64::<2>::from_re(-0.7).derivative(1),
    );
    let (as_, bs) = system(ps, qs);
    for (x, y) in x.iter().zip(cramer(&as_, &bs)) {
        let gx = x.eps.clone().unwrap_generic(Dyn(2), U1);
        let gy = y.eps.unwrap_generic(Const::<2>, U1);
        assert!(close(x.re, y.re) && close(gx[0], gy[0]) && close(gx[1], gy[1]));
    }
    assert_eq!(DualDVec64::n_directions(&x), 2);
}
