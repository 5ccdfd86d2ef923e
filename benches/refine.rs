//! Mesh refinement (issue 20): B2 from 5 Radau segments to 1e-6, the shuttle
//! reentry from 10 segments to 1e-6 and the Explorer coupled study to 1e-5,
//! each beside the uniform grids it is compared with, solved in the same
//! run: passes, segments (first -> last), NLP variables, the largest
//! segment error, the objective and the total time of all passes, and the
//! refined time as a ratio to the uniform grid's.
//!
//! `cargo bench --bench refine` prints the table after criterion's output;
//! `cargo bench --bench refine -- nomatch` prints only the table;
//! `REFINE_BENCH_CASES=B2` runs only the rows whose case contains it.

use criterion::{criterion_group, Criterion};
use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ir::SettingValue;
use mdl::ocp::transcribe::GridOverride;
use mdl::solve::PrintLevel;
use std::time::Duration;

fn load(path: &str) -> Interpreter {
    Interpreter::from_file(path).unwrap_or_else(|e| panic!("{path} does not check:\n{e}"))
}

/// Radau, `segments` of order 3 (or the model's grid for `None`), refined to
/// `refine` unless 0.
fn options(segments: Option<usize>, refine: f64) -> SolveOptions {
    let mut o = SolveOptions {
        grid: GridOverride {
            segments,
            order: segments.map(|_| 3),
            ..GridOverride::default()
        },
        ..SolveOptions::default()
    };
    if refine > 0.0 {
        o.overrides = vec![("refine".into(), SettingValue::Number(refine))];
    }
    o.settings.print_level = PrintLevel::Silent;
    o
}

fn bench_refine(c: &mut Criterion) {
    let b2 = load("models/min_time_climb.mdl");
    let shuttle = load("models/bench/shuttle_reentry.mdl");
    let mut g = c.benchmark_group("refine");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("B2 5 segments refined to 1e-6", |b| {
        b.iter(|| solve_model(&b2.model, &options(Some(5), 1e-6)).expect("solves"))
    });
    g.bench_function("B2 uniform 120x3", |b| {
        b.iter(|| solve_model(&b2.model, &options(Some(120), 0.0)).expect("solves"))
    });
    g.bench_function("shuttle 10 segments refined to 1e-6", |b| {
        b.iter(|| solve_model(&shuttle.model, &options(Some(10), 1e-6)).expect("solves"))
    });
    g.finish();
}

/// One row: a model on a grid, refined or not (uniform rows of a model come
/// before its refined row, which is timed against them).
struct Row {
    case: &'static str,
    file: &'static str,
    segments: Option<usize>,
    refine: f64,
}

fn report() {
    let rows = [
        ("B2 uniform 60x3", "min_time_climb", Some(60), 0.0),
        ("B2 uniform 120x3", "min_time_climb", Some(120), 0.0),
        ("B2 refined 5 -> 1e-6", "min_time_climb", Some(5), 1e-6),
        ("shuttle uniform 50x3", "bench/shuttle_reentry", None, 0.0),
        (
            "shuttle refined 10 -> 1e-6",
            "bench/shuttle_reentry",
            Some(10),
            1e-6,
        ),
        ("coupled uniform 20x3", "explorer/coupled", None, 0.0),
        ("coupled uniform 40x3", "explorer/coupled", Some(40), 0.0),
        ("coupled refined 20 -> 1e-5", "explorer/coupled", None, 1e-5),
    ]
    .map(|(case, file, segments, refine)| Row {
        case,
        file,
        segments,
        refine,
    });
    let only = std::env::var("REFINE_BENCH_CASES").unwrap_or_default();
    println!(
        "\n{:<28} {:>6} {:>10} {:>6} {:>10} {:>18} {:>9}  outcome",
        "case", "passes", "segments", "n", "max error", "objective", "total s"
    );
    let mut uniform_time = std::collections::HashMap::new();
    for r in rows.iter().filter(|r| r.case.contains(only.as_str())) {
        let m = load(&format!("models/{}.mdl", r.file));
        let out = solve_model(&m.model, &options(r.segments, r.refine)).expect("solves");
        let f = &out.file;
        let max_error = mdl::ocp::mesh::max_error(&f.mesh_error);
        let last = f.phases.iter().map(|p| p.segments).sum::<usize>();
        let (passes, first, total, outcome) = match &f.refinement {
            Some(x) => (
                x.passes.len(),
                x.passes.first().map_or(0, |p| p.segments),
                x.total_time_s,
                format!("{:?}", x.outcome),
            ),
            None => (1, last, f.solve_time_s, format!("{}", f.status)),
        };
        if r.refine == 0.0 {
            uniform_time.insert(r.case, total);
        }
        let ratio = rows
            .iter()
            .filter(|u| u.refine == 0.0 && u.file == r.file && r.refine > 0.0)
            .filter_map(|u| {
                uniform_time
                    .get(u.case)
                    .map(|t| format!("{}: {:.2}x", u.case, total / t))
            })
            .collect::<Vec<_>>();
        println!(
            "{:<28} {:>6} {:>10} {:>6} {:>10.2e} {:>18.10} {:>9.3}  {outcome} {}",
            r.case,
            passes,
            format!("{first} -> {last}"),
            f.n_variables,
            max_error,
            f.objective,
            total,
            if ratio.is_empty() {
                String::new()
            } else {
                format!("(time vs {})", ratio.join(", "))
            }
        );
    }
}

criterion_group!(benches, bench_refine);

fn main() {
    benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
    report();
}
