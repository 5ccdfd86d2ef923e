//! The benchmark model files load without errors and lower to the expected IR.

use crate::common::load_file;
use mdl::ir::{Bounds, ObjectiveTerm, TranscriptionKind, Where};
use std::path::Path;

#[test]
fn brachistochrone_lowers() {
    let l = load_file("models/brachistochrone.mdl");
    assert!(l.warnings.is_empty());
    let m = &l.model;
    assert_eq!(m.name, "brachistochrone");
    assert_eq!(m.phases.len(), 1);
    let p = &m.phases[0];
    assert_eq!(p.states.len(), 3);
    assert_eq!(p.controls.len(), 1);
    assert_eq!(p.time.t0, Bounds::fixed(0.0));
    assert_eq!(
        p.time.duration,
        Bounds {
            lower: 0.5,
            upper: 10.0
        }
    );
    assert_eq!(p.transcription.kind, TranscriptionKind::Radau);
    assert_eq!((p.transcription.segments, p.transcription.order), (10, 3));
    // theta in [0.01, 179.9] deg, converted exactly: deg = pi/180.
    let d = std::f64::consts::PI / 180.0;
    assert_eq!(
        p.controls[0].bounds,
        Bounds {
            lower: 0.01 * d,
            upper: 179.9 * d
        }
    );
    assert_eq!(p.states[0].initial, Bounds::fixed(0.0));
    assert_eq!(p.states[0].final_, Bounds::fixed(10.0));
    assert_eq!(p.states[1].final_, Bounds::fixed(5.0));
    assert_eq!(p.states[2].final_, Bounds::FREE);
    let obj = m.objective.as_ref().expect("objective");
    assert!(!obj.maximize);
    assert_eq!(obj.terms.len(), 1);
    assert!(
        matches!(obj.terms[0], ObjectiveTerm::Boundary { phase: 0, at: Where::Final, weight, .. } if weight == 1.0)
    );
}

#[test]
fn min_time_climb_lowers() {
    let l = load_file("models/min_time_climb.mdl");
    let m = &l.model;
    let p = &m.phases[0];
    assert_eq!(p.states.len(), 5);
    assert_eq!(p.controls.len(), 1);
    assert_eq!(m.tables.len(), 3);
    assert_eq!((p.transcription.segments, p.transcription.order), (15, 3));
    let d = std::f64::consts::PI / 180.0;
    assert_eq!(
        p.controls[0].bounds,
        Bounds {
            lower: -8.0 * d,
            upper: 8.0 * d
        }
    );
    assert_eq!(
        p.time.duration,
        Bounds {
            lower: 50.0,
            upper: 400.0
        }
    );
    assert_eq!(p.states[1].reference, 2e4);
    // Path Mach bounds and the final Mach equality.
    assert!(p.constraints.iter().any(|c| c.at == Where::Path
        && c.bounds
            == Bounds {
                lower: 0.1,
                upper: 1.8
            }));
    assert!(p
        .constraints
        .iter()
        .any(|c| c.at == Where::Final && c.bounds == Bounds::fixed(1.0)));
}

/// The sketch of DESIGN.md, verbatim: `duration free in [...]`, radians.
#[test]
fn design_sketch_lowers() {
    let src = "model brachistochrone\n\nconst g = 9.80665 [m/s^2]\n\nphase descent {\n\
    time    t [s]      duration free in [0.5, 10]\n    state   x [m]      initial 0    final 10\n\
    state   y [m]      initial 10   final 5\n    state   v [m/s]    initial 0\n\
    control theta [rad] in [0.01, 3.13]\n\n    der x = v * sin(theta)\n    der y = -v * cos(theta)\n\
    der v = g * cos(theta)\n\n    transcription radau(segments = 10, order = 3)\n}\n\nminimize descent.duration\n";
    let l = mdl::app::load_str("sketch.mdl", src, Path::new("models")).unwrap_or_else(|f| {
        panic!(
            "{}",
            mdl::diagnostics::render::render(&f.sources, &f.diagnostics, false)
        )
    });
    let p = &l.model.phases[0];
    assert_eq!(
        p.time.duration,
        Bounds {
            lower: 0.5,
            upper: 10.0
        }
    );
    // No guess given: the midpoint of the duration bounds.
    assert_eq!(p.time.duration_guess, 5.25);
    assert_eq!(
        p.controls[0].bounds,
        Bounds {
            lower: 0.01,
            upper: 3.13
        }
    );
    // x' = v sin(theta) evaluates like the formula: Mul(Var v, Sin(Var theta)).
    use mdl::ir::{BinOp, ExprNode, UnOp, VarRef};
    let e = &l.model.exprs;
    let ExprNode::Binary(BinOp::Mul, a, b) = e.get(p.states[0].rate) else {
        panic!("not a product")
    };
    assert_eq!(e.get(*a), &ExprNode::Var(VarRef::State(2)));
    let ExprNode::Unary(UnOp::Sin, c) = e.get(*b) else {
        panic!("not sin")
    };
    assert_eq!(e.get(*c), &ExprNode::Var(VarRef::Control(0)));
}

/// Every Explorer model checks without errors or warnings, and has the
/// variables spec/explorer.md §5 gives it (counted by hand from the spec:
/// study 1: h, v, r; gamma, P_s; alpha; study 3 adds the 6 PTMS states
/// (4 walls, tank, SOC), 4 PTMS controls, 6 graph algebraics (5 coolant
/// vertices, bus voltage) and eta).
#[test]
fn explorer_models_check() {
    let v = load_file("models/explorer/vehicle.mdl");
    let p = &v.model.phases[0];
    assert_eq!(
        (p.states.len(), p.controls.len(), p.algebraics.len()),
        (3, 2, 1)
    );
    assert!(v.warnings.is_empty(), "vehicle warnings");
    let c = load_file("models/explorer/coupled.mdl");
    let p = &c.model.phases[0];
    assert_eq!(
        (p.states.len(), p.controls.len(), p.algebraics.len()),
        (9, 6, 8)
    );
    assert!(c.warnings.is_empty(), "coupled warnings");
    load_file("models/explorer/ptms.mdl");
    load_file("models/explorer/wing_drag_min.mdl");
}

/// Study 2 without study 1's results: only the E305 at the `history` and
/// `result` uses, no consequences (a phase without its duration, ...).
#[test]
fn ptms_sizing_without_results_reports_only_the_cause() {
    let opts = mdl::semantic::LoadOptions {
        results: [(
            "vehicle".to_string(),
            std::path::PathBuf::from("no/such/dir"),
        )]
        .into_iter()
        .collect(),
        ..mdl::semantic::LoadOptions::default()
    };
    let Err(f) = mdl::app::load_file_with(
        std::path::Path::new("models/explorer/ptms_sizing.mdl"),
        &opts,
    ) else {
        panic!("ptms_sizing checked without study 1's results");
    };
    let codes: Vec<&str> = f
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code)
        .collect();
    assert!(
        !codes.is_empty() && codes.iter().all(|c| *c == "E305"),
        "{codes:?}"
    );
}
