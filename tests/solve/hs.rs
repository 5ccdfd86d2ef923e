//! Hock–Schittkowski test problems (W. Hock & K. Schittkowski, "Test
//! Examples for Nonlinear Programming Codes", Lecture Notes in Economics and
//! Mathematical Systems 187, Springer 1981). Each test states the published
//! optimum f* (and x*) and checks status, f* to 1e-6 relative (absolute
//! 1e-8 when f* = 0) and x* to 1e-5 absolute unless said otherwise.
//! Starting points are the published ones (projected onto the bounds).

use crate::support::{check, k, sqp, Hs071, Problem};
use mdl::solve::{HessianMode, Method, Sqp, SqpSettings, Status};
use num_dual::DualNum;

const INF: f64 = f64::INFINITY;

fn exact() -> SqpSettings {
    sqp()
}

/// The interior-point method: run on every problem the exact-Hessian SQP
/// solves, with the same references and tolerances.
fn ipm() -> SqpSettings {
    SqpSettings {
        method: Method::Ipm,
        ..sqp()
    }
}

fn bfgs() -> SqpSettings {
    SqpSettings {
        hessian: HessianMode::Bfgs,
        ..sqp()
    }
}

// ---------------------------------------------------------------- hs071
const HS071_X: [f64; 4] = [1.0, 4.742_999_4, 3.821_150_3, 1.379_408_2];

fn hs071_with(settings: SqpSettings) {
    // f* = 17.0140173, x* = (1, 4.7429994, 3.8211503, 1.3794082) (HS 1981);
    // x* is published to 8 digits, so x is checked to 1e-6.
    check::<Hs071>(settings, 17.014_017_3, Some(&HS071_X), 1e-7, 1e-6, false);
}

#[test]
fn hs071_exact() {
    hs071_with(exact());
}

#[test]
fn hs071_ipm() {
    hs071_with(ipm());
}

#[test]
fn hs071_bfgs() {
    check::<Hs071>(bfgs(), 17.014_017_3, Some(&HS071_X), 1e-7, 1e-6, false);
}

// ---------------------------------------------------------------- hs006
struct Hs006;
impl Problem for Hs006 {
    const NAME: &'static str = "hs006";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![-1.2, 1.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![0.0])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (k::<D>(1.0) - x[0]).powi(2)
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![(x[1] - x[0] * x[0]) * 10.0]
    }
}

fn hs006_equality_only_with(settings: SqpSettings) {
    // f* = 0 at x* = (1, 1).
    check::<Hs006>(settings, 0.0, Some(&[1.0, 1.0]), 1e-8, 1e-5, false);
}

#[test]
fn hs006_equality_only() {
    hs006_equality_only_with(exact());
}

#[test]
fn hs006_equality_only_ipm() {
    hs006_equality_only_with(ipm());
}

// ---------------------------------------------------------------- hs007
struct Hs007;
impl Problem for Hs007 {
    const NAME: &'static str = "hs007";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![2.0, 2.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![0.0])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[0] * x[0] + 1.0).ln() - x[1]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![(x[0] * x[0] + 1.0).powi(2) + x[1] * x[1] - 4.0]
    }
}

fn hs007_equality_only_with(settings: SqpSettings) {
    // f* = −√3 at x* = (0, √3).
    let s3 = 3f64.sqrt();
    check::<Hs007>(settings, -s3, Some(&[0.0, s3]), 1e-8, 1e-5, false);
}

#[test]
fn hs007_equality_only() {
    hs007_equality_only_with(exact());
}

#[test]
fn hs007_equality_only_ipm() {
    hs007_equality_only_with(ipm());
}

#[test]
fn hs007_bfgs() {
    let s3 = 3f64.sqrt();
    check::<Hs007>(bfgs(), -s3, Some(&[0.0, s3]), 1e-8, 1e-5, false);
}

// ---------------------------------------------------------------- hs010
struct Hs010;
impl Problem for Hs010 {
    const NAME: &'static str = "hs010";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![-10.0, 10.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![INF])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        x[0] - x[1]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![x[0] * x[0] * (-3.0) + x[0] * x[1] * 2.0 - x[1] * x[1] + 1.0]
    }
}

fn hs010_inequality_with(settings: SqpSettings) {
    // f* = −1 at x* = (0, 1); linear objective, so the exact Hessian is
    // only the constraint curvature.
    check::<Hs010>(settings, -1.0, Some(&[0.0, 1.0]), 1e-8, 1e-5, false);
}

#[test]
fn hs010_inequality() {
    hs010_inequality_with(exact());
}

#[test]
fn hs010_inequality_ipm() {
    hs010_inequality_with(ipm());
}

// ---------------------------------------------------------------- hs011
struct Hs011;
impl Problem for Hs011 {
    const NAME: &'static str = "hs011";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![4.9, 0.1]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![INF])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![-x[0] * x[0] + x[1]]
    }
}

fn hs011_inequality_with(settings: SqpSettings) {
    // f* = −8.498464223 (HS 1981). With the constraint active, x2 = x1² and
    // x1 solves 2(x1 − 5) + 4x1³ = 0 (computed here by Newton's method;
    // the x1* printed in HS 1981 differs in the fourth decimal).
    let mut x1: f64 = 1.0;
    for _ in 0..50 {
        x1 -= (2.0 * (x1 - 5.0) + 4.0 * x1.powi(3)) / (2.0 + 12.0 * x1 * x1);
    }
    check::<Hs011>(
        settings,
        -8.498_464_223,
        Some(&[x1, x1 * x1]),
        1e-8,
        1e-6,
        false,
    );
}

#[test]
fn hs011_inequality() {
    hs011_inequality_with(exact());
}

#[test]
fn hs011_inequality_ipm() {
    hs011_inequality_with(ipm());
}

// ---------------------------------------------------------------- hs013
struct Hs013;
impl Problem for Hs013 {
    const NAME: &'static str = "hs013";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![-2.0, -2.0]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![INF, INF])
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![INF])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[0] - 2.0).powi(2) + x[1] * x[1]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![(k::<D>(1.0) - x[0]).powi(3) - x[1]]
    }
}

#[test]
fn hs013_degenerate() {
    // f* = 1 at x* = (1, 0). The LICQ fails at x* (the constraint gradient
    // is (0, −1), parallel to the bound x2 >= 0) and no KKT multipliers
    // exist. What happens: SQP converges linearly along the cusp with a
    // multiplier growing like 1/(1 − x1)²; once it passes
    // `elastic_lambda_max` the elastic QP takes over, and the iterates then
    // cycle within ~1e-3 of x* without a KKT point (dual infeasibility stays
    // O(1)) until `max_iter`. The cycle's size depends on how each QP shares
    // the multiplier between the constraint and the bound it is dependent
    // on: Clarabel's interior solution splits it, the dual active-set
    // method keeps one of the two rows (f = 0.99960 after 60 iterations with
    // Clarabel alone, 0.99841 with both). Accepted here: MaxIterations,
    // LineSearchFailed or an acceptable level, a feasible point (violation
    // <= 1e-6), f within 2e-3 of f* and x within 1e-2 of x*.
    let mut nlp = crate::support::dense::<Hs013>();
    let mut settings = SqpSettings {
        max_iter: 60,
        ..exact()
    };
    if std::env::var_os("SQP_LOG").is_some() {
        settings.print_level = mdl::solve::PrintLevel::Iterations;
    }
    let mut sqp = Sqp::new(settings).expect("valid settings");
    let sol = sqp.solve(&mut nlp);
    eprintln!(
        "hs013: {:?}, {} iterations, f = {:.10}",
        sol.status, sol.info.iterations, sol.objective
    );
    assert!(
        matches!(
            sol.status,
            Status::MaxIterations
                | Status::LineSearchFailed
                | Status::SolvedToAcceptableLevel
                | Status::Solved
        ),
        "status {:?}",
        sol.status
    );
    assert!(sol.info.constraint_violation <= 1e-6);
    assert!((sol.objective - 1.0).abs() <= 2e-3, "f = {}", sol.objective);
    assert!(
        (sol.x[0] - 1.0).abs() <= 1e-2 && sol.x[1].abs() <= 1e-2,
        "x = {:?}",
        sol.x
    );
}

// ---------------------------------------------------------------- hs014
struct Hs014;
impl Problem for Hs014 {
    const NAME: &'static str = "hs014";
    const N: usize = 2;
    const M: usize = 2;
    fn x0() -> Vec<f64> {
        vec![2.0, 2.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![0.0, INF])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![
            x[0] - x[1] * 2.0 + 1.0,
            -x[0] * x[0] / 4.0 - x[1] * x[1] + 1.0,
        ]
    }
}

fn hs014_mixed_with(settings: SqpSettings) {
    // f* = 9 − 2.875√7 at x* = ((√7 − 1)/2, (√7 + 1)/4).
    let s7 = 7f64.sqrt();
    let xs = [(s7 - 1.0) / 2.0, (s7 + 1.0) / 4.0];
    check::<Hs014>(settings, 9.0 - 2.875 * s7, Some(&xs), 1e-8, 1e-6, false);
}

#[test]
fn hs014_mixed() {
    hs014_mixed_with(exact());
}

#[test]
fn hs014_mixed_ipm() {
    hs014_mixed_with(ipm());
}

#[test]
fn hs014_bfgs() {
    let s7 = 7f64.sqrt();
    let xs = [(s7 - 1.0) / 2.0, (s7 + 1.0) / 4.0];
    check::<Hs014>(bfgs(), 9.0 - 2.875 * s7, Some(&xs), 1e-8, 1e-6, false);
}

// ---------------------------------------------------------------- hs015
struct Hs015;
impl Problem for Hs015 {
    const NAME: &'static str = "hs015";
    const N: usize = 2;
    const M: usize = 2;
    fn x0() -> Vec<f64> {
        vec![-2.0, 1.0]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (vec![-INF, -INF], vec![0.5, INF])
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![INF, INF])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[1] - x[0] * x[0]).powi(2) * 100.0 + (k::<D>(1.0) - x[0]).powi(2)
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![x[0] * x[1] - 1.0, x[0] + x[1] * x[1]]
    }
}

fn hs015_bounds_and_inequalities_with(settings: SqpSettings) {
    // f* = 306.5 at x* = (0.5, 2).
    check::<Hs015>(settings, 306.5, Some(&[0.5, 2.0]), 1e-8, 1e-6, false);
}

#[test]
fn hs015_bounds_and_inequalities() {
    hs015_bounds_and_inequalities_with(exact());
}

#[test]
fn hs015_bounds_and_inequalities_ipm() {
    hs015_bounds_and_inequalities_with(ipm());
}

// ---------------------------------------------------------------- hs021
struct Hs021;
impl Problem for Hs021 {
    const NAME: &'static str = "hs021";
    const N: usize = 2;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![-1.0, -1.0]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (vec![2.0, -50.0], vec![50.0, 50.0])
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![INF])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        x[0] * x[0] * 0.01 + x[1] * x[1] - 100.0
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![x[0] * 10.0 - x[1] - 10.0]
    }
}

fn hs021_bounds_with(settings: SqpSettings) {
    // f* = −99.96 at x* = (2, 0): the lower bound on x1 is active.
    check::<Hs021>(settings, -99.96, Some(&[2.0, 0.0]), 1e-8, 1e-6, false);
}

#[test]
fn hs021_bounds() {
    hs021_bounds_with(exact());
}

#[test]
fn hs021_bounds_ipm() {
    hs021_bounds_with(ipm());
}

#[test]
fn hs021_bfgs() {
    check::<Hs021>(bfgs(), -99.96, Some(&[2.0, 0.0]), 1e-8, 1e-6, false);
}

// ---------------------------------------------------------------- hs035
struct Hs035;
impl Problem for Hs035 {
    const NAME: &'static str = "hs035";
    const N: usize = 3;
    const M: usize = 1;
    fn x0() -> Vec<f64> {
        vec![0.5, 0.5, 0.5]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 3], vec![INF; 3])
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![INF])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        k::<D>(9.0) - x[0] * 8.0 - x[1] * 6.0 - x[2] * 4.0
            + x[0] * x[0] * 2.0
            + x[1] * x[1] * 2.0
            + x[2] * x[2]
            + x[0] * x[1] * 2.0
            + x[0] * x[2] * 2.0
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![k::<D>(3.0) - x[0] - x[1] - x[2] * 2.0]
    }
}

fn hs035_convex_qp_with(settings: SqpSettings, ftol: f64) {
    // f* = 1/9 at x* = (4/3, 7/9, 4/9).
    check::<Hs035>(
        settings,
        1.0 / 9.0,
        Some(&[4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]),
        ftol,
        1e-6,
        false,
    );
}

#[test]
fn hs035_convex_qp() {
    hs035_convex_qp_with(exact(), 1e-8);
}

#[test]
fn hs035_convex_qp_ipm() {
    // The interior-point method stops at μ = 2.5e-9 with two bounds and a
    // constraint active: f is then above f* by O(μ), 2.3e-8 relative here.
    hs035_convex_qp_with(ipm(), 1e-7);
}

// ---------------------------------------------------------------- hs039
struct Hs039;
impl Problem for Hs039 {
    const NAME: &'static str = "hs039";
    const N: usize = 4;
    const M: usize = 2;
    fn x0() -> Vec<f64> {
        vec![2.0; 4]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![0.0, 0.0])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        -x[0]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![
            x[1] - x[0].powi(3) - x[2] * x[2],
            x[0] * x[0] - x[1] - x[3] * x[3],
        ]
    }
}

fn hs039_equality_only_with(settings: SqpSettings) {
    // f* = −1 at x* = (1, 1, 0, 0).
    check::<Hs039>(
        settings,
        -1.0,
        Some(&[1.0, 1.0, 0.0, 0.0]),
        1e-8,
        1e-5,
        false,
    );
}

#[test]
fn hs039_equality_only() {
    hs039_equality_only_with(exact());
}

#[test]
fn hs039_equality_only_ipm() {
    hs039_equality_only_with(ipm());
}

// ---------------------------------------------------------------- hs040
struct Hs040;
impl Problem for Hs040 {
    const NAME: &'static str = "hs040";
    const N: usize = 4;
    const M: usize = 3;
    fn x0() -> Vec<f64> {
        vec![0.8; 4]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 3], vec![0.0; 3])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        -(x[0] * x[1] * x[2] * x[3])
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![
            x[0].powi(3) + x[1] * x[1] - 1.0,
            x[0] * x[0] * x[3] - x[2],
            x[3] * x[3] - x[1],
        ]
    }
}

fn hs040_equality_only_with(settings: SqpSettings) {
    // f* = −0.25 at x* = (2^(−1/3), 2^(−1/2), 2^(−11/12), 2^(−1/4)).
    let xs = [
        2f64.powf(-1.0 / 3.0),
        2f64.powf(-0.5),
        2f64.powf(-11.0 / 12.0),
        2f64.powf(-0.25),
    ];
    check::<Hs040>(settings, -0.25, Some(&xs), 1e-8, 1e-6, false);
}

#[test]
fn hs040_equality_only() {
    hs040_equality_only_with(exact());
}

#[test]
fn hs040_equality_only_ipm() {
    hs040_equality_only_with(ipm());
}

#[test]
fn hs040_bfgs() {
    let xs = [
        2f64.powf(-1.0 / 3.0),
        2f64.powf(-0.5),
        2f64.powf(-11.0 / 12.0),
        2f64.powf(-0.25),
    ];
    check::<Hs040>(bfgs(), -0.25, Some(&xs), 1e-8, 1e-6, false);
}

// ---------------------------------------------------------------- hs043
struct Hs043;
impl Problem for Hs043 {
    const NAME: &'static str = "hs043";
    const N: usize = 4;
    const M: usize = 3;
    fn x0() -> Vec<f64> {
        vec![0.0; 4]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 3], vec![INF; 3])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        x[0] * x[0] + x[1] * x[1] + x[2] * x[2] * 2.0 + x[3] * x[3]
            - x[0] * 5.0
            - x[1] * 5.0
            - x[2] * 21.0
            + x[3] * 7.0
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        let sq = |v: D| v * v;
        vec![
            k::<D>(8.0) - sq(x[0]) - sq(x[1]) - sq(x[2]) - sq(x[3]) - x[0] + x[1] - x[2] + x[3],
            k::<D>(10.0) - sq(x[0]) - sq(x[1]) * 2.0 - sq(x[2]) - sq(x[3]) * 2.0 + x[0] + x[3],
            k::<D>(5.0) - sq(x[0]) * 2.0 - sq(x[1]) - sq(x[2]) - x[0] * 2.0 + x[1] + x[3],
        ]
    }
}

fn hs043_rosen_suzuki_with(settings: SqpSettings) {
    // f* = −44 at x* = (0, 1, 2, −1).
    check::<Hs043>(
        settings,
        -44.0,
        Some(&[0.0, 1.0, 2.0, -1.0]),
        1e-8,
        1e-6,
        false,
    );
}

#[test]
fn hs043_rosen_suzuki() {
    hs043_rosen_suzuki_with(exact());
}

#[test]
fn hs043_rosen_suzuki_ipm() {
    hs043_rosen_suzuki_with(ipm());
}

// ---------------------------------------------------------------- hs046
struct Hs046;
impl Problem for Hs046 {
    const NAME: &'static str = "hs046";
    const N: usize = 5;
    const M: usize = 2;
    fn x0() -> Vec<f64> {
        vec![0.5 * 2f64.sqrt(), 1.75, 0.5, 2.0, 2.0]
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 2], vec![0.0; 2])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        (x[0] - x[1]).powi(2) + (x[2] - 1.0).powi(2) + (x[3] - 1.0).powi(4) + (x[4] - 1.0).powi(6)
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![
            x[0] * x[0] * x[3] + (x[3] - x[4]).sin() - 1.0,
            x[1] + x[2].powi(4) * x[3] * x[3] - 2.0,
        ]
    }
}

fn hs046_singular_hessian_at_solution_with(settings: SqpSettings) {
    // f* = 0 at x* = (1, 1, 1, 1, 1); the objective is flat to high order
    // there, so x* is only determined to about f^(1/6): x checked to 2e-2
    // and f to 1e-8 absolute.
    check::<Hs046>(settings, 0.0, Some(&[1.0; 5]), 1e-8, 2e-2, true);
}

#[test]
fn hs046_singular_hessian_at_solution() {
    hs046_singular_hessian_at_solution_with(exact());
}

#[test]
fn hs046_singular_hessian_at_solution_ipm() {
    hs046_singular_hessian_at_solution_with(ipm());
}

// ---------------------------------------------------------------- hs076
struct Hs076;
impl Problem for Hs076 {
    const NAME: &'static str = "hs076";
    const N: usize = 4;
    const M: usize = 3;
    fn x0() -> Vec<f64> {
        vec![0.5; 4]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 4], vec![INF; 4])
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 3], vec![INF; 3])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        x[0] * x[0] + x[1] * x[1] * 0.5 + x[2] * x[2] + x[3] * x[3] * 0.5 - x[0] * x[2]
            + x[2] * x[3]
            - x[0]
            - x[1] * 3.0
            + x[2]
            - x[3]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![
            k::<D>(5.0) - x[0] - x[1] * 2.0 - x[2] - x[3],
            k::<D>(4.0) - x[0] * 3.0 - x[1] - x[2] * 2.0 + x[3],
            x[1] + x[2] * 4.0 - 1.5,
        ]
    }
}

fn hs076_bounds_and_linear_inequalities_with(settings: SqpSettings) {
    // f* = −4.681818181 at x* = (0.2727273, 2.090909, 0, 0.5454545)
    // (= (3/11, 23/11, 0, 6/11)).
    let xs = [3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0];
    check::<Hs076>(settings, -4.681_818_181, Some(&xs), 1e-8, 1e-6, false);
}

#[test]
fn hs076_bounds_and_linear_inequalities() {
    hs076_bounds_and_linear_inequalities_with(exact());
}

#[test]
fn hs076_bounds_and_linear_inequalities_ipm() {
    hs076_bounds_and_linear_inequalities_with(ipm());
}

// ---------------------------------------------------------------- hs106
struct Hs106;
impl Problem for Hs106 {
    const NAME: &'static str = "hs106";
    const N: usize = 8;
    const M: usize = 6;
    fn x0() -> Vec<f64> {
        vec![5000.0, 5000.0, 5000.0, 200.0, 350.0, 150.0, 225.0, 425.0]
    }
    fn bounds() -> (Vec<f64>, Vec<f64>) {
        (
            vec![100.0, 1000.0, 1000.0, 10.0, 10.0, 10.0, 10.0, 10.0],
            vec![
                10000.0, 10000.0, 10000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0,
            ],
        )
    }
    fn cbounds() -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 6], vec![INF; 6])
    }
    fn scaling() -> Option<Vec<f64>> {
        Some(vec![
            1000.0, 1000.0, 1000.0, 100.0, 100.0, 100.0, 100.0, 100.0,
        ])
    }
    fn f<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> D {
        x[0] + x[1] + x[2]
    }
    fn c<D: DualNum<Primitive = f64> + Copy>(x: &[D]) -> Vec<D> {
        vec![
            k::<D>(1.0) - (x[3] + x[5]) * 0.0025,
            k::<D>(1.0) - (x[4] + x[6] - x[3]) * 0.0025,
            k::<D>(1.0) - (x[7] - x[4]) * 0.01,
            x[0] * x[5] - x[3] * 833.332_52 - x[0] * 100.0 + 83_333.333,
            x[1] * x[6] - x[4] * 1250.0 - x[1] * x[3] + x[3] * 1250.0,
            x[2] * x[7] - 1_250_000.0 - x[2] * x[4] + x[4] * 2500.0,
        ]
    }
}

fn hs106_badly_scaled_with(settings: SqpSettings) {
    // Heat-exchanger design, badly scaled (x from 10 to 10⁴). Published
    // f* = 7049.330923 (HS 1981); the more accurate value for these data is
    // 7049.24802 (Schittkowski 1987, "More Test Examples ...", and IPOPT),
    // checked to 1e-6 relative.
    check::<Hs106>(settings, 7049.248_02, None, 1e-6, 0.0, false);
}

#[test]
fn hs106_badly_scaled() {
    hs106_badly_scaled_with(exact());
}

#[test]
fn hs106_badly_scaled_ipm() {
    hs106_badly_scaled_with(ipm());
}
