//! Benchmark B2, Bryson's minimum time to climb, from
//! `models/min_time_climb.mdl` and Dymos' linear initial guess. References
//! (benchmarks.md, two independent implementations with exactly these
//! interpolants): tf = 325.08 s (Radau 15x3), 325.78 s (Gauss–Lobatto 12x3),
//! 324.63 s (Radau 60x3); tolerance 0.1 %.

use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ir::TranscriptionKind;
use mdl::ocp::transcribe::GridOverride;
use mdl::solve::PrintLevel;

fn solve(kind: TranscriptionKind, segments: usize) -> mdl::driver::SolveOutcome {
    let m = Interpreter::from_file("models/min_time_climb.mdl").unwrap_or_else(|e| panic!("{e}"));
    let mut o = SolveOptions {
        grid: GridOverride {
            kind: Some(kind),
            segments: Some(segments),
            order: Some(3),
        },
        ..SolveOptions::default()
    };
    o.settings.print_level = PrintLevel::Silent;
    solve_model(&m.model, &o).expect("transcribes")
}

fn check(kind: TranscriptionKind, segments: usize, reference: f64, acceptable: bool) {
    let out = solve(kind, segments);
    if acceptable {
        assert!(
            out.solution.status.is_success(),
            "{kind:?} {segments}x3: {}",
            out.file.status
        );
    } else {
        assert_eq!(
            out.file.status,
            mdl::solve::Status::Solved,
            "{kind:?} {segments}x3"
        );
    }
    let tf = out.file.phases[0].tf;
    let rel = (tf - reference).abs() / reference;
    eprintln!(
        "{kind:?} {segments}x3: tf = {tf:.4} s ({} iterations), relative error {rel:.2e}",
        out.file.iterations
    );
    assert!(
        rel < 1e-3,
        "{kind:?} {segments}x3: tf = {tf}, reference {reference}"
    );
    assert!(out.file.constraint_violation < 1e-6);
}

#[test]
fn radau_15_segments() {
    check(TranscriptionKind::Radau, 15, 325.08, false);
}

#[test]
fn gauss_lobatto_12_segments() {
    check(TranscriptionKind::GaussLobatto, 12, 325.78, false);
}

/// On 60 segments the scaled dual infeasibility stalls near 3e-8 (the QP's
/// accuracy) with steps of 1e-12, so the solver ends at
/// `SolvedToAcceptableLevel`; the answer is checked all the same.
#[test]
fn radau_60_segments() {
    check(TranscriptionKind::Radau, 60, 324.63, true);
}
