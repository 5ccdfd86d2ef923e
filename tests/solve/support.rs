//! Shared test support: small problems written once, generic over the
//! number type, turned into a [`DenseNlp`] whose derivatives come from
//! num-dual (Dual64 for first, HyperDual64 for second derivatives).
#![allow(dead_code)]

use mdl::solve::{DenseNlp, Method, Solution, Sqp, SqpSettings, Status};
use num_dual::{Dual64, DualNum, HyperDual64};

/// A test problem with generic objective and constraints.
pub trait Problem {
    const NAME: &'static str;
    const N: usize;
    const M: usize;
    fn x0() -> Vec<f64>;
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (
            vec![f64::NEG_INFINITY; Self::N],
            vec![f64::INFINITY; Self::N],
        )
    }
    /// Constraint bounds.
    fn cbounds() -> (Vec<f64>, Vec<f64>);
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D;
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D>;
    fn names() -> Option<Vec<String>> {
        None
    }
    /// Variable scaling hint.
    fn scaling() -> Option<Vec<f64>> {
        None
    }
}

/// `k` as the dual type.
pub fn k<D: DualNum<Primitive = f64> + Copy>(v: f64) -> D {
    D::from(v)
}

fn lagrangian<P: Problem>(x: &[HyperDual64], sigma: f64, lam: &[f64]) -> HyperDual64 {
    let mut l = P::f(x) * sigma;
    for (cj, lj) in P::c(x).into_iter().zip(lam) {
        l += cj * *lj;
    }
    l
}

/// The problem with exact derivatives from dual numbers.
pub fn dense<P: Problem + 'static>() -> DenseNlp {
    let (n, m) = (P::N, P::M);
    let (xl, xu) = P::bounds();
    let (gl, gu) = P::cbounds();
    assert_eq!(gl.len(), m, "{}: constraint bounds length", P::NAME);
    DenseNlp {
        n,
        m,
        xl,
        xu,
        gl,
        gu,
        x0: P::x0(),
        f: Box::new(|x| P::f(x)),
        grad: Box::new(move |x, g| {
            for i in 0..n {
                let xd: Vec<Dual64> = (0..n)
                    .map(|j| Dual64::new(x[j], if i == j { 1.0 } else { 0.0 }))
                    .collect();
                g[i] = P::f(&xd).eps;
            }
        }),
        cons: Box::new(|x, c| c.copy_from_slice(&P::c(x))),
        jac: Box::new(move |x, jac| {
            for i in 0..n {
                let xd: Vec<Dual64> = (0..n)
                    .map(|j| Dual64::new(x[j], if i == j { 1.0 } else { 0.0 }))
                    .collect();
                for (j, cj) in P::c(&xd).iter().enumerate() {
                    jac[j * n + i] = cj.eps;
                }
            }
        }),
        hess: Box::new(move |x, sigma, lam, h| {
            let mut idx = 0;
            for r in 0..n {
                for c in 0..=r {
                    let xd: Vec<HyperDual64> = (0..n)
                        .map(|j| {
                            HyperDual64::new(
                                x[j],
                                if j == r { 1.0 } else { 0.0 },
                                if j == c { 1.0 } else { 0.0 },
                                0.0,
                            )
                        })
                        .collect();
                    h[idx] = lagrangian::<P>(&xd, sigma, lam).eps1eps2;
                    idx += 1;
                }
            }
        }),
        constraint_names: P::names(),
        scaling: P::scaling(),
    }
}

/// The SQP's default settings, without the hand-over to the interior-point
/// method (these tests are about the SQP).
pub fn sqp() -> SqpSettings {
    SqpSettings {
        method: Method::Sqp,
        method_fallback: false,
        ..SqpSettings::default()
    }
}

/// Solves `P` and checks status, objective (relative `ftol` on `fstar`, or
/// absolute when `fstar == 0`) and point (absolute `xtol`).
pub fn check<P: Problem + 'static>(
    settings: SqpSettings,
    fstar: f64,
    xstar: Option<&[f64]>,
    ftol: f64,
    xtol: f64,
    accept_acceptable: bool,
) -> Solution {
    let mut nlp = dense::<P>();
    let mut settings = settings;
    if std::env::var_os("SQP_LOG").is_some() {
        settings.print_level = mdl::solve::PrintLevel::Iterations;
    }
    let mut sqp = Sqp::new(settings).expect("valid settings");
    let sol = sqp.solve(&mut nlp);
    eprintln!(
        "{}: {:?}, f = {:.10}, {}",
        P::NAME,
        sol.status,
        sol.objective,
        sol.info
    );
    let ok_status = sol.status == Status::Solved
        || (accept_acceptable && sol.status == Status::SolvedToAcceptableLevel);
    assert!(ok_status, "{}: status {:?}", P::NAME, sol.status);
    let ferr = if fstar == 0.0 {
        (sol.objective - fstar).abs()
    } else {
        ((sol.objective - fstar) / fstar).abs()
    };
    assert!(
        ferr <= ftol,
        "{}: f = {} vs f* = {} (err {:e})",
        P::NAME,
        sol.objective,
        fstar,
        ferr
    );
    if let Some(xs) = xstar {
        for (i, (a, b)) in sol.x.iter().zip(xs).enumerate() {
            assert!((a - b).abs() <= xtol, "{}: x[{i}] = {a} vs {b}", P::NAME);
        }
    }
    sol
}

/// hs071 (Hock & Schittkowski 1981): min x0 x3 (x0 + x1 + x2) + x2 subject to
/// x0 x1 x2 x3 >= 25, x0² + x1² + x2² + x3² = 40, 1 <= x <= 5, from (1, 5, 5, 1);
/// f* = 17.0140173.
pub struct Hs071;
impl Problem for Hs071 {
    const NAME: &'static str = "hs071";
    const N: usize = 4;
    const M: usize = 2;
    fn x0() -> Vec<f64> {
        vec![1.0, 5.0, 5.0, 1.0]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (vec![1.0; 4], vec![5.0; 4])
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![25.0, 40.0], vec![f64::INFINITY, 40.0])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![
            x[0] * x[1] * x[2] * x[3],
            x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3],
        ]
    }
}

/// x² + y² <= 1 and x + y >= 3 cannot both hold. The ℓ1 violation
/// max(0, x²+y²−1) + max(0, 3−x−y) is smallest on the circle at
/// (1/√2, 1/√2), where only `sum` is violated, by 3 − √2 (analytic).
pub struct Disk;
impl Problem for Disk {
    const NAME: &'static str = "disk";
    const N: usize = 2;
    const M: usize = 2;
    fn x0() -> Vec<f64> {
        vec![0.0, 0.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![f64::NEG_INFINITY, 3.0], vec![1.0, f64::INFINITY])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[0] - 0.3).powi(2) + (x[1] + 0.2).powi(2)
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![x[0] * x[0] + x[1] * x[1], x[0] + x[1]]
    }
    fn names() -> Option<Vec<String>> {
        Some(vec!["circle".into(), "sum".into()])
    }
}
