//! Whole-solve benchmarks of B1 (brachistochrone) and B2 (Bryson's minimum
//! time to climb): iterations, wall time and its split (derivatives, QP,
//! regularisation, rest), and the B1 scaling study (5 to 160 segments):
//! wall time and time per iteration against the number of NLP variables.
//!
//! `cargo bench --bench solve` prints a table after criterion's own output.
//! For experiments (`cargo bench --bench solve -- nomatch` skips criterion):
//! - `SOLVE_BENCH_CASES=B2` runs only the table rows whose name contains it;
//! - `SOLVE_BENCH_REPS=1` sets the best-of count (default 3);
//! - `SOLVE_BENCH_SQP="line_search=merit,qp_tol=1e-8"` overrides SQP
//!   settings (see `sqp_override`).

use criterion::{criterion_group, Criterion};
use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ir::TranscriptionKind;
use mdl::ocp::transcribe::GridOverride;
use mdl::solve::{PrintLevel, SettingValue, SqpSettings};
use std::time::Duration;

fn options(kind: TranscriptionKind, segments: usize, order: usize) -> SolveOptions {
    let mut o = SolveOptions {
        grid: GridOverride {
            kind: Some(kind),
            segments: Some(segments),
            order: Some(order),
        },
        ..SolveOptions::default()
    };
    o.settings.print_level = PrintLevel::Silent;
    if let Ok(spec) = std::env::var("SOLVE_BENCH_SQP") {
        sqp_override(&mut o.settings, &spec);
    }
    o
}

/// Applies `name=value,...` to the SQP settings by the settings table
/// (experiments only; panics on a typo so that a misspelt run is not
/// mistaken for a measurement).
fn sqp_override(s: &mut SqpSettings, spec: &str) {
    for item in spec.split(',').filter(|t| !t.trim().is_empty()) {
        let (k, v) = item
            .split_once('=')
            .unwrap_or_else(|| panic!("SOLVE_BENCH_SQP: `{item}` is not name=value"));
        let v = v.trim();
        let value = match (v.parse::<f64>(), v) {
            (Ok(x), _) => SettingValue::Number(x),
            (_, "true" | "false") => SettingValue::Bool(v == "true"),
            _ => SettingValue::Text(v.to_string()),
        };
        s.set(k.trim(), &value)
            .unwrap_or_else(|e| panic!("SOLVE_BENCH_SQP: {e}"));
    }
}

fn load(path: &str) -> Interpreter {
    Interpreter::from_file(path).unwrap_or_else(|e| panic!("{path} does not check:\n{e}"))
}

fn bench_solves(c: &mut Criterion) {
    let b1 = load("models/brachistochrone.mdl");
    let b2 = load("models/min_time_climb.mdl");
    let mut g = c.benchmark_group("solve");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("B1 radau 10x3", |b| {
        b.iter(|| {
            solve_model(&b1.model, &options(TranscriptionKind::Radau, 10, 3)).expect("solves")
        })
    });
    g.bench_function("B2 radau 15x3", |b| {
        b.iter(|| {
            solve_model(&b2.model, &options(TranscriptionKind::Radau, 15, 3)).expect("solves")
        })
    });
    g.finish();
}

fn report() {
    let b1 = load("models/brachistochrone.mdl");
    let b2 = load("models/min_time_climb.mdl");
    println!(
        "\n{:<34} {:>6} {:>6} {:>10} {:>9} {:>9} {:>9} {:>9} {:>11} {:>12}",
        "case",
        "n",
        "iters",
        "tf [s]",
        "total ms",
        "deriv ms",
        "QP ms",
        "reg ms",
        "other ms",
        "ms/iter"
    );
    let only = std::env::var("SOLVE_BENCH_CASES").unwrap_or_default();
    let reps: usize = std::env::var("SOLVE_BENCH_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let run = |name: &str, m: &Interpreter, o: SolveOptions| {
        if !name.contains(only.as_str()) {
            return;
        }
        // Best of `reps` to damp the noise of a shared machine.
        let mut best: Option<mdl::driver::SolutionFile> = None;
        for _ in 0..reps.max(1) {
            let out = solve_model(&m.model, &o).expect("solves");
            if best
                .as_ref()
                .is_none_or(|b| out.file.solve_time_s < b.solve_time_s)
            {
                best = Some(out.file);
            }
        }
        let f = best.expect("ran");
        let t = &f.timings;
        println!(
            "{:<34} {:>6} {:>6} {:>10.4} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>11.1} {:>12.3}   {}",
            name,
            f.n_variables,
            f.iterations,
            f.phases[0].tf,
            1e3 * f.solve_time_s,
            1e3 * t.derivatives_s,
            1e3 * t.qp_s,
            1e3 * t.regularisation_s,
            1e3 * (t.other_s + t.transcription_s),
            1e3 * f.solve_time_s / f.iterations.max(1) as f64,
            f.status
        );
    };
    run(
        "B1 radau 10x3",
        &b1,
        options(TranscriptionKind::Radau, 10, 3),
    );
    run(
        "B1 gauss-lobatto 10x3",
        &b1,
        options(TranscriptionKind::GaussLobatto, 10, 3),
    );
    run(
        "B2 radau 15x3",
        &b2,
        options(TranscriptionKind::Radau, 15, 3),
    );
    run(
        "B2 gauss-lobatto 12x3",
        &b2,
        options(TranscriptionKind::GaussLobatto, 12, 3),
    );
    run(
        "B2 radau 60x3",
        &b2,
        options(TranscriptionKind::Radau, 60, 3),
    );
    for s in [5, 10, 20, 40, 80, 160] {
        run(
            &format!("B1 scaling radau {s}x3"),
            &b1,
            options(TranscriptionKind::Radau, s, 3),
        );
    }
}

criterion_group!(benches, bench_solves);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    report();
}
