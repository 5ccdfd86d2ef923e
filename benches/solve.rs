//! Whole-solve benchmarks of B1 (brachistochrone), B2 (Bryson's minimum
//! time to climb) and the problems of `models/bench/`, each by the SQP
//! (default settings: failed solves handed over to the interior-point
//! method) and by the interior-point method: status, objective,
//! iterations, wall time and its split (derivatives, QP or KKT solves,
//! regularisation or factorisation, rest), and the B1 scaling study (5 to
//! 320 segments): time per iteration against the number of NLP variables.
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
use mdl::solve::{Method, PrintLevel, SettingValue, SqpSettings};
use std::time::Duration;

fn options(kind: TranscriptionKind, segments: usize, order: usize) -> SolveOptions {
    let mut o = SolveOptions {
        grid: GridOverride {
            kind: Some(kind),
            segments: Some(segments),
            order: Some(order),
            ..GridOverride::default()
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

/// One row of the table: a model on a grid (`None`: the file's own) by
/// one method.
struct Case {
    name: String,
    file: &'static str,
    grid: Option<(TranscriptionKind, usize)>,
}

fn report() {
    println!(
        "\n{:<34} {:>4} {:>6} {:>6} {:>16} {:>9} {:>9} {:>9} {:>9} {:>11} {:>9}  status",
        "case",
        "meth",
        "n",
        "iters",
        "objective",
        "total ms",
        "deriv ms",
        "KKT ms",
        "reg ms",
        "other ms",
        "ms/iter"
    );
    let only = std::env::var("SOLVE_BENCH_CASES").unwrap_or_default();
    let reps: usize = std::env::var("SOLVE_BENCH_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let radau = TranscriptionKind::Radau;
    let gl = TranscriptionKind::GaussLobatto;
    let case = |name: &str, file, grid| Case {
        name: name.to_string(),
        file,
        grid,
    };
    let mut cases = vec![
        case(
            "B1 radau 10x3",
            "models/brachistochrone.mdl",
            Some((radau, 10)),
        ),
        case(
            "B1 gauss-lobatto 10x3",
            "models/brachistochrone.mdl",
            Some((gl, 10)),
        ),
        case(
            "B2 radau 15x3",
            "models/min_time_climb.mdl",
            Some((radau, 15)),
        ),
        case(
            "B2 gauss-lobatto 12x3",
            "models/min_time_climb.mdl",
            Some((gl, 12)),
        ),
        case(
            "B2 radau 60x3",
            "models/min_time_climb.mdl",
            Some((radau, 60)),
        ),
        case(
            "B2 radau 120x3",
            "models/min_time_climb.mdl",
            Some((radau, 120)),
        ),
    ];
    for (name, file) in [
        ("goddard", "models/bench/goddard.mdl"),
        ("orbit raising", "models/bench/orbit_raising.mdl"),
        ("shuttle reentry", "models/bench/shuttle_reentry.mdl"),
        (
            "shuttle reentry q<=70",
            "models/bench/shuttle_reentry_heating.mdl",
        ),
    ] {
        cases.push(case(&format!("{name} radau"), file, None));
        cases.push(case(&format!("{name} gauss-lobatto"), file, Some((gl, 0))));
    }
    for s in [5, 10, 20, 40, 80, 160, 320] {
        cases.push(case(
            &format!("B1 scaling radau {s}x3"),
            "models/brachistochrone.mdl",
            Some((radau, s)),
        ));
    }
    for c in cases.iter().filter(|c| c.name.contains(only.as_str())) {
        let m = load(c.file);
        for method in [Method::Sqp, Method::Ipm] {
            let mut o = match c.grid {
                Some((kind, 0)) => {
                    let mut o = options(kind, 1, 3);
                    o.grid.segments = None;
                    o.grid.order = None;
                    o
                }
                Some((kind, s)) => options(kind, s, 3),
                None => {
                    let mut o = options(radau, 1, 3);
                    o.grid = GridOverride::default();
                    o
                }
            };
            o.settings.method = method;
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
                "{:<34} {:>4} {:>6} {:>6} {:>16.10} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>11.1} {:>9.3}  {}",
                c.name,
                method.label(),
                f.n_variables,
                f.iterations,
                f.objective,
                1e3 * f.solve_time_s,
                1e3 * t.derivatives_s,
                1e3 * t.qp_s,
                1e3 * t.regularisation_s,
                1e3 * (t.other_s + t.transcription_s),
                1e3 * f.solve_time_s / f.iterations.max(1) as f64,
                f.status
            );
        }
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
