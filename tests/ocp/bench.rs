//! The problems of `models/bench/` that the SQP alone could not solve from
//! a straight-line guess, with default settings (the SQP hands a failed
//! solve over to the interior-point method) and with `method = ipm`, on
//! Radau and Gauss–Lobatto. References are the published answers in each
//! file's header: the brachistochrone 1.8016031 (analytic cycloid; 1e-5
//! relative), orbit raising r(tf) = 1.5252776 (Bryson & Ho 1975; 1e-3
//! relative), shuttle reentry θ(tf) = 34.1412° (Betts 2010, ex. 6.1; 1e-3
//! relative), the Goddard rocket h(tf) = 1.01283 (COPS 3.0; 1e-3 relative, by
//! the interior-point method on Radau). The models maximise, so the
//! objective is the negated answer.

use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ir::TranscriptionKind;
use mdl::ocp::transcribe::GridOverride;
use mdl::solve::{Method, PrintLevel};

fn solve(file: &str, kind: TranscriptionKind, method: Method) -> f64 {
    let m = Interpreter::from_file(file).unwrap_or_else(|e| panic!("{e}"));
    let mut o = SolveOptions {
        grid: GridOverride {
            kind: Some(kind),
            segments: None,
            order: None,
            ..GridOverride::default()
        },
        ..SolveOptions::default()
    };
    o.settings.print_level = PrintLevel::Silent;
    o.settings.method = method;
    let out = solve_model(&m.model, &o).expect("transcribes");
    eprintln!(
        "{file} {kind:?} {method:?}: {:?}, objective {}, {}",
        out.solution.status, out.solution.objective, out.solution.info
    );
    assert!(
        out.solution.status == mdl::solve::Status::Solved,
        "{file} {kind:?} {method:?}: {}",
        out.file.status
    );
    // The results hold the objective in the model's sense; the NLP
    // minimises the negated value of a `maximize`.
    let maximize = m.model.objective.as_ref().is_some_and(|o| o.maximize);
    let sign = if maximize { -1.0 } else { 1.0 };
    assert_eq!(out.file.objective, sign * out.solution.objective);
    out.solution.objective
}

fn relative(got: f64, answer: f64) -> f64 {
    ((got - answer) / answer).abs()
}

fn check(file: &str, answer: f64, tol: f64) {
    for kind in [TranscriptionKind::Radau, TranscriptionKind::GaussLobatto] {
        for method in [Method::Sqp, Method::Ipm] {
            let got = solve(file, kind, method);
            let err = relative(got, answer);
            assert!(
                err <= tol,
                "{file} {kind:?} {method:?}: {got} vs {answer} ({err:e})"
            );
        }
    }
}

#[test]
fn brachistochrone_on_160_segments() {
    check("models/bench/brachistochrone_160.mdl", 1.801_603_1, 1e-5);
}

#[test]
fn orbit_raising() {
    check("models/bench/orbit_raising.mdl", -1.525_277_6, 1e-3);
}

#[test]
fn shuttle_reentry_crossrange() {
    check(
        "models/bench/shuttle_reentry.mdl",
        -34.1412_f64.to_radians(),
        1e-3,
    );
}

#[test]
fn goddard_rocket_by_the_interior_point_method() {
    let file = "models/bench/goddard.mdl";
    let got = solve(file, TranscriptionKind::Radau, Method::Ipm);
    assert!(relative(got, -1.012_83) <= 1e-3, "{got}");
}
