//! Benchmark B3 (speed): the B2 right-hand side over N nodes (N = 100, 1000,
//! 10000), the tape against the same maths written by hand in Rust.
//!
//! (a) values: `Tape::eval_batch::<f64>` vs the generic hand-written
//!     function evaluated with `f64` in a loop over the nodes;
//! (b) Jacobians: the coloured compressed `JacobianPlan::eval_batch` (values
//!     and the 18 structural non-zeros per node) vs the hand-written function
//!     evaluated with `DualSVec64<5>` (all five inputs at once) in a loop.
//!
//! Criterion reports each timing; after the criterion run, a short summary
//! measures the medians of 21 repetitions of each case itself and prints
//! the ratios tape/hand (target: both <= 2).
//!
//! Run briefly: `cargo bench --bench ad_b2_rhs -- --warm-up-time 1 --measurement-time 2`.

#[path = "../tests/ad/support/b2.rs"]
mod b2;

use b2::{build_tape, nodes, rhs, Tables};
use criterion::{BenchmarkId, Criterion};
use mdl::ad::{JacobianPlan, Tape};
use num_dual::DualSVec64;
use std::hint::black_box;
use std::time::Instant;

const SIZES: [usize; 3] = [100, 1000, 10000];

fn hand_values(t: &Tables, n: usize, x: &[f64], y: &mut [f64]) {
    for k in 0..n {
        let r = rhs(t, x[k], x[n + k], x[2 * n + k], x[3 * n + k], x[4 * n + k]);
        for j in 0..5 {
            y[j * n + k] = r[j];
        }
    }
}

fn hand_jacobian(t: &Tables, n: usize, x: &[f64], y: &mut [f64], jac: &mut [f64]) {
    for k in 0..n {
        let d = |i: usize| DualSVec64::<5>::from_re(x[i * n + k]).derivative(i);
        let r = rhs(t, d(0), d(1), d(2), d(3), d(4));
        for j in 0..5 {
            y[j * n + k] = r[j].re;
            if let Some(g) = &r[j].eps.0 {
                for i in 0..5 {
                    jac[(j * 5 + i) * n + k] = g[i];
                }
            }
        }
    }
}

struct Case {
    tables: Tables,
    tape: Tape,
    plan: JacobianPlan,
}

fn bench(c: &mut Criterion, case: &Case) {
    let mut g = c.benchmark_group("b2_values");
    for &n in &SIZES {
        let x = nodes(n);
        let mut y = vec![0.0; 5 * n];
        let mut work = Vec::new();
        g.bench_with_input(BenchmarkId::new("tape", n), &n, |b, &n| {
            b.iter(|| case.tape.eval_batch(n, black_box(&x), &mut y, &mut work))
        });
        g.bench_with_input(BenchmarkId::new("hand", n), &n, |b, &n| {
            b.iter(|| hand_values(&case.tables, n, black_box(&x), &mut y))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("b2_jacobian");
    for &n in &SIZES {
        let x = nodes(n);
        let mut y = vec![0.0; 5 * n];
        let mut vals = vec![0.0; case.plan.nnz() * n];
        let mut dense = vec![0.0; 25 * n];
        g.bench_with_input(BenchmarkId::new("tape", n), &n, |b, &n| {
            b.iter(|| {
                case.plan
                    .eval_batch(&case.tape, n, black_box(&x), &mut vals, &mut y)
            })
        });
        g.bench_with_input(BenchmarkId::new("hand", n), &n, |b, &n| {
            b.iter(|| hand_jacobian(&case.tables, n, black_box(&x), &mut y, &mut dense))
        });
    }
    g.finish();
}

/// Median wall time of `reps` runs of `f`, in seconds.
fn median(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[reps / 2]
}

fn summary(case: &Case) {
    println!("\nB3 speed summary (median of 21 runs; ratio = tape / hand, target <= 2)");
    println!(
        "{:>7} {:>12} {:>12} {:>7} {:>12} {:>12} {:>7}",
        "N", "f64 tape", "f64 hand", "ratio", "jac tape", "jac hand", "ratio"
    );
    for &n in &SIZES {
        let x = nodes(n);
        let mut y = vec![0.0; 5 * n];
        let mut work = Vec::new();
        let mut vals = vec![0.0; case.plan.nnz() * n];
        let mut dense = vec![0.0; 25 * n];
        let tv = median(21, || {
            case.tape.eval_batch(n, black_box(&x), &mut y, &mut work)
        });
        let hv = median(21, || hand_values(&case.tables, n, black_box(&x), &mut y));
        let tj = median(21, || {
            case.plan
                .eval_batch(&case.tape, n, black_box(&x), &mut vals, &mut y)
        });
        let hj = median(21, || {
            hand_jacobian(&case.tables, n, black_box(&x), &mut y, &mut dense)
        });
        println!(
            "{n:>7} {:>10.1}us {:>10.1}us {:>7.2} {:>10.1}us {:>10.1}us {:>7.2}",
            tv * 1e6,
            hv * 1e6,
            tv / hv,
            tj * 1e6,
            hj * 1e6,
            tj / hj
        );
    }
    println!(
        "tape: {} instructions ({} branch-guarded), {} slots; Jacobian: {} non-zeros, {} colours, width {}, {} sweep(s)",
        case.tape.n_instructions(),
        case.tape.n_guarded(),
        case.tape.n_slots(),
        case.plan.nnz(),
        case.plan.coloring().n_colors,
        case.plan.width(),
        case.plan.n_sweeps()
    );
}

fn main() {
    let tables = Tables::load();
    let tape = build_tape(&tables);
    let plan = JacobianPlan::new(&tape);
    let case = Case { tables, tape, plan };
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c, &case);
    c.final_summary();
    summary(&case);
}
