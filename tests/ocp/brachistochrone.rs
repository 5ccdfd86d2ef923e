//! Benchmark B1 from `models/brachistochrone.mdl`: tf = 1.80162 s (analytic
//! cycloid, benchmarks.md) within 1e-4 with Radau and Gauss–Lobatto on 10
//! segments of order 3; the re-integrated ODE (Dormand–Prince, rtol 1e-10)
//! agrees with the collocated states within 1e-3 (relative to each state's
//! magnitude); a solve seeded with `--init` from the solution converges at
//! once.

use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ir::TranscriptionKind;
use mdl::ocp::transcribe::GridOverride;
use mdl::solve::PrintLevel;

fn opts(kind: TranscriptionKind) -> SolveOptions {
    let mut o = SolveOptions {
        grid: GridOverride {
            kind: Some(kind),
            segments: Some(10),
            order: Some(3),
            ..GridOverride::default()
        },
        ..SolveOptions::default()
    };
    o.settings.print_level = PrintLevel::Silent;
    o
}

#[test]
fn brachistochrone_radau_and_gauss_lobatto() {
    let m = Interpreter::from_file("models/brachistochrone.mdl").unwrap_or_else(|e| panic!("{e}"));
    for kind in [TranscriptionKind::Radau, TranscriptionKind::GaussLobatto] {
        let out = solve_model(&m.model, &opts(kind)).expect("transcribes");
        assert!(
            out.solution.status.is_success(),
            "{kind:?}: {}",
            out.file.status
        );
        let tf = out.file.phases[0].tf;
        assert!((tf - 1.80162).abs() < 1e-4, "{kind:?}: tf = {tf}");
        // Every constraint holds.
        assert!(
            out.file.constraint_violation < 1e-8,
            "{kind:?}: violation {}",
            out.file.constraint_violation
        );
        // Simulation agrees with the collocation.
        let sim = mdl::api::simulate(&m.model, &out.file, 1e-10, false).expect("simulates");
        assert!(
            sim.max_rel_diff() < 1e-3,
            "{kind:?}: simulation differs by {}",
            sim.max_rel_diff()
        );
        // Warm start from the solution file: converges immediately.
        let mut o = opts(kind);
        o.init = vec![out.file.clone()];
        let again = solve_model(&m.model, &o).expect("transcribes");
        assert!(again.solution.status.is_success());
        assert!(
            again.file.iterations <= 2,
            "{kind:?}: warm start took {} iterations",
            again.file.iterations
        );
        assert!((again.file.phases[0].tf - tf).abs() < 1e-8);
    }
}

/// The stiff (implicit Radau IIA) integrator gives the same comparison.
#[test]
fn brachistochrone_simulation_with_the_implicit_integrator() {
    let m = Interpreter::from_file("models/brachistochrone.mdl").unwrap_or_else(|e| panic!("{e}"));
    let out = solve_model(&m.model, &opts(TranscriptionKind::Radau)).expect("transcribes");
    let sim = mdl::api::simulate(&m.model, &out.file, 1e-9, true).expect("simulates");
    assert!(
        sim.max_rel_diff() < 1e-3,
        "simulation differs by {}",
        sim.max_rel_diff()
    );
}

/// A solution seeded onto a finer grid (interpolated) solves to the same tf.
#[test]
fn init_from_a_coarser_grid() {
    let m = Interpreter::from_file("models/brachistochrone.mdl").unwrap_or_else(|e| panic!("{e}"));
    let coarse = solve_model(&m.model, &opts(TranscriptionKind::Radau)).expect("transcribes");
    let mut o = opts(TranscriptionKind::Radau);
    o.grid.segments = Some(20);
    o.init = vec![coarse.file.clone()];
    let fine = solve_model(&m.model, &o).expect("transcribes");
    assert!(fine.solution.status.is_success());
    assert!((fine.file.phases[0].tf - 1.80162).abs() < 1e-4);
}
