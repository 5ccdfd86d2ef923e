//! The mesh error estimate and ph refinement (`ocp::mesh`, `driver::refine`).
//!
//! * The estimate against the true error of the brachistochrone, whose
//!   solution is the cycloid through (0, 10) and (10, 5) (analytic, its angle
//!   solved here by bisection to 1e-15; tf = 1.8016031 s): on three Radau
//!   grids the estimated and true largest relative state errors agree within
//!   a factor of 3 (the issue asks for the same order of magnitude), and both
//!   fall as the grid is refined.
//! * B2 refined from 5 Radau segments to 1e-6 (issue 20): converged, every
//!   segment within 1e-6, tf within 2e-5 (relative) of the uniform 120x3 grid's,
//!   with fewer NLP variables than the uniform 60x3 grid (1 079).
//! * The shuttle reentry refined from 10 segments to 1e-6: θ(tf) within
//!   1e-4 deg of 34.1412° (Betts 2010, example 6.1).
//! * A refinement that would need more segments than `max_segments` stops
//!   with `SegmentCap`; two linked phases are refined each on their own grid.

use mdl::api::Interpreter;
use mdl::driver::{grid_of, solve_model, SolveOptions};
use mdl::ir::SettingValue;
use mdl::ocp::transcribe::GridOverride;
use mdl::results::RefineOutcome;
use mdl::solve::{PrintLevel, Status};

const G: f64 = 9.80665;

fn options(segments: usize, settings: &[(&str, f64)]) -> SolveOptions {
    let mut o = SolveOptions {
        grid: GridOverride {
            segments: Some(segments),
            order: Some(3),
            ..GridOverride::default()
        },
        overrides: settings
            .iter()
            .map(|(k, v)| (k.to_string(), SettingValue::Number(*v)))
            .collect(),
        ..SolveOptions::default()
    };
    o.settings.print_level = PrintLevel::Silent;
    o
}

fn load(path: &str) -> Interpreter {
    Interpreter::from_file(path).unwrap_or_else(|e| panic!("{e}"))
}

/// The cycloid's final angle φf: `(φ − sin φ)/(1 − cos φ) = Δx/Δy = 2`, by
/// bisection on (0, 2π) where the left side increases.
fn cycloid_angle() -> f64 {
    let f = |p: f64| (p - p.sin()) / (1.0 - p.cos()) - 2.0;
    let (mut a, mut b) = (1e-3, 2.0 * std::f64::consts::PI - 1e-3);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

/// The largest relative error of the states (x, y, v) at the nodes against
/// the cycloid at the same share of the phase, over `1 + max |state|` as the
/// estimate scales it.
fn true_error(out: &mdl::driver::SolveOutcome) -> f64 {
    let pf = cycloid_angle();
    let r = 5.0 / (1.0 - pf.cos());
    let h = &out.file.phases[0].history;
    let exact = |s: f64| {
        let p = pf * s;
        let (x, y) = (r * (p - p.sin()), 10.0 - r * (1.0 - p.cos()));
        [x, y, (2.0 * G * (10.0 - y)).sqrt()]
    };
    let mut worst: f64 = 0.0;
    for (i, name) in ["x", "y", "v"].iter().enumerate() {
        let series = &h.series(name).expect("state").values;
        let scale = 1.0 + series.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (k, &t) in h.time.iter().enumerate() {
            let s = (t - h.t0) / h.duration;
            worst = worst.max((series[k] - exact(s)[i]).abs() / scale);
        }
    }
    worst
}

#[test]
fn the_estimate_follows_the_true_error_of_the_cycloid() {
    let m = load("models/brachistochrone.mdl");
    let pf = cycloid_angle();
    let tf_exact = pf * (5.0 / (1.0 - pf.cos()) / G).sqrt();
    // benchmarks.md gives it rounded, 1.80162 s.
    assert!((tf_exact - 1.80162).abs() < 2e-5, "tf = {tf_exact}");
    let mut last = (f64::INFINITY, f64::INFINITY);
    for segments in [4, 8, 16] {
        let out = solve_model(&m.model, &options(segments, &[])).expect("transcribes");
        assert_eq!(out.file.status, Status::Solved);
        let estimated = out.file.mesh_error[0].max_error;
        let truth = true_error(&out);
        eprintln!("{segments}x3: estimated {estimated:.3e}, true {truth:.3e}");
        let ratio = estimated / truth;
        assert!(
            (0.3..=3.0).contains(&ratio),
            "{segments}x3: estimated {estimated:.3e}, true {truth:.3e}"
        );
        assert!(estimated < last.0 && truth < last.1, "{segments}x3");
        last = (estimated, truth);
    }
}

#[test]
fn b2_refined_from_five_segments() {
    let m = load("models/min_time_climb.mdl");
    let uniform = solve_model(&m.model, &options(120, &[])).expect("transcribes");
    assert_eq!(uniform.file.status, Status::Solved);
    let reference = uniform.file.phases[0].tf;
    let out = solve_model(&m.model, &options(5, &[("refine", 1e-6)])).expect("transcribes");
    let r = out.file.refinement.as_ref().expect("a refinement record");
    eprintln!(
        "B2 refined: {:?}, {} passes, {} variables, tf {}, 120x3 tf {reference}",
        r.outcome,
        r.passes.len(),
        out.file.n_variables,
        out.file.phases[0].tf
    );
    assert_eq!(r.outcome, RefineOutcome::Converged);
    assert_eq!(out.file.status, Status::Solved);
    let last = r.passes.last().expect("passes");
    assert!(last.max_error <= 1e-6, "max error {}", last.max_error);
    assert_eq!(last.n_variables, out.file.n_variables);
    assert_eq!(r.passes[0].segments, 5);
    let tf = out.file.phases[0].tf;
    assert!(
        (tf - reference).abs() / reference < 2e-5,
        "tf {tf}, 120x3 {reference}"
    );
    assert!(out.file.n_variables < 1079, "{}", out.file.n_variables);
    // Restarting on the refined grid (its segment orders and ends are in the
    // file) is an exact restart.
    let mut again = options(5, &[]);
    again.grid = grid_of(&out.file);
    again.init = vec![out.file.clone()];
    let restart = solve_model(&m.model, &again).expect("transcribes");
    assert_eq!(restart.file.n_variables, out.file.n_variables);
    assert!(
        restart.file.iterations <= 3,
        "{} iterations",
        restart.file.iterations
    );
}

#[test]
fn shuttle_reentry_refined_from_ten_segments() {
    let m = load("models/bench/shuttle_reentry.mdl");
    let out = solve_model(&m.model, &options(10, &[("refine", 1e-6)])).expect("transcribes");
    let r = out.file.refinement.as_ref().expect("a refinement record");
    assert_eq!(r.outcome, RefineOutcome::Converged);
    let theta = out.file.objective.to_degrees();
    assert!((theta - 34.1412).abs() < 1e-4, "θ(tf) = {theta}°");
}

#[test]
fn refinement_stops_at_the_segment_cap() {
    let m = load("models/min_time_climb.mdl");
    let out = solve_model(
        &m.model,
        &options(5, &[("refine", 1e-8), ("max_segments", 10.0)]),
    )
    .expect("transcribes");
    let r = out.file.refinement.as_ref().expect("a refinement record");
    assert_eq!(r.outcome, RefineOutcome::SegmentCap);
    assert!(r.passes.iter().all(|p| p.segments <= 10));
    assert!(r.passes.last().expect("passes").max_error > 1e-8);
    assert_eq!(out.file.status, Status::Solved);
}

/// The brachistochrone in two linked phases, split at x = 5: each phase is
/// refined on its own grid and the total time is the cycloid's (within 1e-6).
#[test]
fn linked_phases_refine_each_on_its_own_grid() {
    let phase = |name: &str, x: &str, rest: &str, guess: &str| {
        format!(
            "phase {name} {{\n\
             time t [s] {rest}\n\
             state x [m] {x}\n\
             state y [m]{}\n\
             state v [m/s]{}\n\
             control theta [deg] in [0.01, 179.9] guess {guess}\n\
             der x = v * sin(theta)\n\
             der y = -v * cos(theta)\n\
             der v = g * cos(theta)\n\
             transcription radau(segments = 2, order = 3)\n\
             }}\n",
            if name == "a" {
                " initial 10"
            } else {
                " final 5"
            },
            if name == "a" { " initial 0" } else { "" },
        )
    };
    let text = format!(
        "model two_phases\nconst g = 9.80665 [m/s^2]\n{}{}\
         link a.x = b.x\nlink a.y = b.y\nlink a.v = b.v\nlink a.t = b.t\n\
         minimize final(b.t)\n",
        phase(
            "a",
            "initial 0 final 5",
            "initial 0 duration in [0.1, 10] guess 1",
            "5 to 60"
        ),
        phase(
            "b",
            "final 10",
            "initial in [0, 10] duration in [0.1, 10] guess 1",
            "60 to 100"
        ),
    );
    let m = Interpreter::from_str("two_phases.mdl", &text, ".").unwrap_or_else(|e| panic!("{e}"));
    let mut o = SolveOptions::default();
    o.settings.print_level = PrintLevel::Silent;
    o.overrides = vec![("refine".into(), SettingValue::Number(1e-7))];
    let out = m.solve(&o).expect("transcribes");
    let r = out.file.refinement.as_ref().expect("a refinement record");
    assert_eq!(r.outcome, RefineOutcome::Converged);
    assert_eq!(out.file.mesh_error.len(), 2);
    assert!(out.file.mesh_error.iter().all(|p| p.max_error <= 1e-7));
    let last = r.passes.last().expect("passes");
    assert_eq!(last.orders.len(), 2);
    assert!(
        last.orders.iter().flatten().any(|&n| n > 3),
        "{:?}",
        last.orders
    );
    let pf = cycloid_angle();
    let tf_exact = pf * (5.0 / (1.0 - pf.cos()) / G).sqrt();
    let tf = out.file.phases[1].tf;
    assert!(
        (tf - tf_exact).abs() < 1e-6,
        "tf = {tf}, cycloid {tf_exact}"
    );
}
