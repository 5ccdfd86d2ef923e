//! Both line searches of the SQP (filter, Wächter & Biegler 2006; ℓ1 merit,
//! Nocedal & Wright Algorithm 18.3) on problems with known solutions, and
//! the multipliers they return.

use crate::support::{check, k, sqp, Problem};
use mdl::solve::{LineSearch, SqpSettings};
use num_dual::DualNum;

/// Nocedal & Wright, *Numerical Optimization* 2nd ed., Example 15.4 (the
/// Maratos example): min 2(x₁² + x₂² − 1) − x₁ s.t. x₁² + x₂² = 1.
/// Solution x* = (1, 0), f* = −1, λ* = −3/2 (∇f = (4x₁ − 1, 4x₂),
/// ∇c = (2x₁, 2x₂): 3 + 2λ = 0 at x*). Started near the solution on the
/// circle, where full SQP steps increase both f and |c| (Maratos effect).
struct MaratosCircle;
impl Problem for MaratosCircle {
    const NAME: &'static str = "maratos";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        let t: f64 = 0.3;
        vec![t.cos(), t.sin()]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![1.0], vec![1.0])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[0] * x[0] + x[1] * x[1] - k::<D>(1.0)) * 2.0 - x[0]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![x[0] * x[0] + x[1] * x[1]]
    }
}

fn with(ls: LineSearch) -> SqpSettings {
    SqpSettings {
        line_search: ls,
        ..sqp()
    }
}

#[test]
fn maratos_example_both_line_searches() {
    // Reference: analytic x* = (1, 0), f* = −1, λ* = −1.5 (N&W Ex. 15.4).
    // Tolerances: f to 1e-10 relative, x to 1e-6, λ to 1e-6.
    for ls in [LineSearch::Filter, LineSearch::Merit] {
        let sol = check::<MaratosCircle>(with(ls), -1.0, Some(&[1.0, 0.0]), 1e-10, 1e-6, false);
        assert!(
            (sol.lambda[0] + 1.5).abs() <= 1e-6,
            "{ls:?}: λ = {}",
            sol.lambda[0]
        );
        assert!(
            sol.info.iterations <= 20,
            "{ls:?}: {} iterations",
            sol.info.iterations
        );
    }
}

/// Rosenbrock's function on the unit disc (an inequality that is active at
/// the solution), the classic MATLAB `fmincon` example: min 100(x₂ − x₁²)² +
/// (1 − x₁)² s.t. x₁² + x₂² ≤ 1, from (−1.9, 2) (outside the disc).
/// Reference x* = (0.786415, 0.617698), f* = 0.0456748 (computed here from
/// the KKT conditions on the circle x = (cos t, sin t): f'(t) = 0 solved by
/// bisection to 1e-12, see `disc_reference`).
struct RosenbrockDisc;
impl Problem for RosenbrockDisc {
    const NAME: &'static str = "rosenbrock-disc";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![-1.9, 2.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![f64::NEG_INFINITY], vec![1.0])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[1] - x[0] * x[0]).powi(2) * 100.0 + (k::<D>(1.0) - x[0]).powi(2)
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![x[0] * x[0] + x[1] * x[1]]
    }
}

/// The constrained minimiser of Rosenbrock's function on the unit circle
/// near t = 0.67 rad, by bisection on d/dt f(cos t, sin t).
fn disc_reference() -> (f64, [f64; 2]) {
    let f = |t: f64| {
        let (x, y) = (t.cos(), t.sin());
        100.0 * (y - x * x).powi(2) + (1.0 - x).powi(2)
    };
    let df = |t: f64| (f(t + 1e-7) - f(t - 1e-7)) / 2e-7;
    let (mut a, mut b) = (0.5, 0.8);
    assert!(df(a) < 0.0 && df(b) > 0.0, "bracket");
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if df(m) < 0.0 {
            a = m
        } else {
            b = m
        }
    }
    let t = 0.5 * (a + b);
    (f(t), [t.cos(), t.sin()])
}

#[test]
fn rosenbrock_on_disc_both_line_searches() {
    // Reference: `disc_reference` (independent 1-D computation); its
    // central-difference derivative limits t to ~1e-8, so x is checked to
    // 1e-6 and f to 1e-8 relative.
    let (fstar, xstar) = disc_reference();
    assert!((fstar - 0.045_674_8).abs() < 1e-6, "reference f* = {fstar}");
    for ls in [LineSearch::Filter, LineSearch::Merit] {
        let sol = check::<RosenbrockDisc>(with(ls), fstar, Some(&xstar), 1e-8, 1e-6, false);
        // The constraint is active with a positive multiplier.
        assert!((sol.constraints[0] - 1.0).abs() <= 1e-8);
        assert!(sol.lambda[0] > 0.0, "{ls:?}: λ = {}", sol.lambda[0]);
    }
}
