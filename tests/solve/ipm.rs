//! Outcomes of the interior-point method (`method = ipm`) beyond the
//! Hock–Schittkowski optima of `hs.rs`: an infeasible problem ends
//! `Infeasible` through the restoration phase (`support::Disk`), an unbounded one
//! `DivergingIterates`.

use crate::support::{dense, Disk, Problem};
use mdl::solve::{Method, Nlp, Sqp, SqpSettings, Status};
use num_dual::DualNum;

fn ipm() -> SqpSettings {
    let mut s = SqpSettings {
        method: Method::Ipm,
        ..SqpSettings::default()
    };
    if std::env::var_os("SQP_LOG").is_some() {
        s.print_level = mdl::solve::PrintLevel::Iterations;
    }
    s
}

#[test]
fn an_infeasible_problem_ends_infeasible() {
    let mut nlp = dense::<Disk>();
    let sol = Sqp::new(ipm()).expect("valid").solve(&mut nlp);
    eprintln!("disk: {:?}, x = {:?}, {}", sol.status, sol.x, sol.info);
    assert_eq!(sol.status, Status::Infeasible);
    // The restoration phase stops at a local minimiser of the violation:
    // on the circle toward (1/√2, 1/√2), where `sum` is violated by
    // 3 − √2 (analytic); tolerance 1e-2, the restoration problem's
    // proximity term and barrier leave it short of the exact minimiser.
    let violated = sol.violated_constraints(&nlp as &dyn Nlp);
    assert!(
        violated.iter().any(|(name, _)| name == "sum"),
        "{violated:?}"
    );
    let sum = violated
        .iter()
        .find(|(name, _)| name == "sum")
        .map_or(0.0, |v| v.1);
    assert!((sum - (3.0 - 2f64.sqrt())).abs() < 1e-2, "{violated:?}");
}

/// min −x0 − x1 subject to x0 − x1 = 0, x ≥ 0: unbounded along x0 = x1.
struct Ray;
impl Problem for Ray {
    const NAME: &'static str = "ray";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![1.0, 1.0]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 2], vec![f64::INFINITY; 2])
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![0.0])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        -x[0] - x[1]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![x[0] - x[1]]
    }
}

#[test]
fn an_unbounded_problem_ends_diverging() {
    let mut nlp = dense::<Ray>();
    let sol = Sqp::new(ipm()).expect("valid").solve(&mut nlp);
    eprintln!("ray: {:?}, x = {:?}", sol.status, sol.x);
    assert_eq!(sol.status, Status::DivergingIterates);
    assert!(sol.x[0] > 1e7, "x = {:?}", sol.x);
}

/// Rosenbrock's function without constraints or bounds (m = 0): f* = 0 at
/// (1, 1) (analytic), from the classic start (−1.2, 1); f to 1e-12, x to
/// 1e-6.
struct Rosenbrock;
impl Problem for Rosenbrock {
    const NAME: &'static str = "rosenbrock";
    const N: usize = 2;
    const M: usize = 0;
    fn x0() -> Vec<f64> {
        vec![-1.2, 1.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![], vec![])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[1] - x[0] * x[0]).powi(2) * 100.0 + (-x[0] + 1.0).powi(2)
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(_x: &[D]) -> Vec<D> {
        vec![]
    }
}

#[test]
fn an_unconstrained_problem_is_solved() {
    let mut nlp = dense::<Rosenbrock>();
    let sol = Sqp::new(ipm()).expect("valid").solve(&mut nlp);
    eprintln!(
        "rosenbrock: {:?}, x = {:?}, {}",
        sol.status, sol.x, sol.info
    );
    assert_eq!(sol.status, Status::Solved);
    assert!(sol.objective.abs() <= 1e-12, "f = {}", sol.objective);
    assert!(
        (sol.x[0] - 1.0).abs() <= 1e-6 && (sol.x[1] - 1.0).abs() <= 1e-6,
        "{:?}",
        sol.x
    );
}
