//! Benchmark B2, Bryson's minimum time to climb, from
//! `models/min_time_climb.mdl` and Dymos' linear initial guess. References
//! (benchmarks.md, two independent implementations with exactly these
//! interpolants): tf = 325.08 s (Radau 15x3), 325.78 s (Gauss–Lobatto 12x3),
//! 324.63 s (Radau 60x3); tolerance 0.1 %. The interior-point method is held
//! to 1e-6 of Dymos' and CasADi + IPOPT's 325.0793191 s on Radau 15x3; the
//! SQP reaches another local minimum there, 325.0873 s (2.5e-5 above). The
//! other tests use the default method.

use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ir::TranscriptionKind;
use mdl::ocp::transcribe::GridOverride;
use mdl::solve::{Method, PrintLevel};

fn solve(kind: TranscriptionKind, segments: usize, method: Method) -> mdl::driver::SolveOutcome {
    let m = Interpreter::from_file("models/min_time_climb.mdl").unwrap_or_else(|e| panic!("{e}"));
    let mut o = SolveOptions {
        grid: GridOverride {
            kind: Some(kind),
            segments: Some(segments),
            order: Some(3),
            ..GridOverride::default()
        },
        ..SolveOptions::default()
    };
    o.settings.print_level = PrintLevel::Silent;
    o.settings.method = method;
    solve_model(&m.model, &o).expect("transcribes")
}

fn check(kind: TranscriptionKind, segments: usize, reference: f64) {
    check_with(kind, segments, (reference, 1e-3), Method::Auto);
}

fn check_with(
    kind: TranscriptionKind,
    segments: usize,
    (reference, tol): (f64, f64),
    method: Method,
) {
    let out = solve(kind, segments, method);
    assert_eq!(
        out.file.status,
        mdl::solve::Status::Solved,
        "{kind:?} {segments}x3"
    );
    let tf = out.file.phases[0].tf;
    let rel = (tf - reference).abs() / reference;
    eprintln!(
        "{kind:?} {segments}x3: tf = {tf:.4} s ({} iterations), relative error {rel:.2e}",
        out.file.iterations
    );
    assert!(
        rel < tol,
        "{kind:?} {segments}x3: tf = {tf}, reference {reference}"
    );
    assert!(out.file.constraint_violation < 1e-6);
}

#[test]
fn radau_15_segments() {
    check(TranscriptionKind::Radau, 15, 325.08);
}

#[test]
fn radau_15_segments_sqp() {
    check_with(TranscriptionKind::Radau, 15, (325.08, 1e-3), Method::Sqp);
}

#[test]
fn radau_15_segments_ipm_matches_dymos() {
    check_with(
        TranscriptionKind::Radau,
        15,
        (325.079_319_1, 1e-6),
        Method::Ipm,
    );
}

#[test]
fn gauss_lobatto_12_segments() {
    check(TranscriptionKind::GaussLobatto, 12, 325.78);
}

#[test]
fn radau_60_segments() {
    check(TranscriptionKind::Radau, 60, 324.63);
}
