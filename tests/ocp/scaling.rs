//! `ref0`, the scaling offset: the optimiser sees `(value − ref0) / ref`.
//!
//! * The scaled bounds and starting point of a state, a node-wise control, a
//!   B-spline control, an algebraic variable and a design variable are those
//!   of the definition (to 1e-12).
//! * Scaling changes the problem the optimiser sees, not its solution: the
//!   brachistochrone with every state, the control and the duration offset
//!   and scaled reaches the unscaled model's tf to 1e-8 relative, and both
//!   the analytic cycloid's 1.8016031 s to 1e-6 (the Radau 10x3 grid's error).

use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ocp::transcribe::{transcribe, GridOverride};
use mdl::solve::{Nlp, PrintLevel, Status};
use std::collections::HashMap;

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1.0),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn the_optimiser_sees_value_minus_ref0_over_ref() {
    let text = "design A [m^2] = 3 in [1, 5] ref 2 ref0 1
phase p {
    time t [s] initial 0 duration 4
    state h [km] initial 1 in [1, 21] ref 20 [km] ref0 1 [km]
    control u [m/s] in [-10, 30] ref 20 ref0 10 guess 10
    control w [1] bspline(points = 4) in [0, 2] ref0 1 guess 1.5
    algebraic z [m] in [0, 100] ref 50 ref0 50 guess 75
    der h = u + w * 1 [m/s] + A * 0 [1/(m*s)]
    solve z from 0 = z - 75 [m]
    transcription radau(segments = 2, order = 3)
}
minimize final(p.h)
";
    let m = Interpreter::from_str("scaled.mdl", text, ".").unwrap_or_else(|e| panic!("{e}"));
    let tr = transcribe(&m.model, &GridOverride::default()).unwrap_or_else(|e| panic!("{e}"));
    let n = tr.nlp.n();
    let (mut x0, mut xl, mut xu) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    tr.nlp.initial_point(&mut x0);
    tr.nlp.variable_bounds(&mut xl, &mut xu);
    let by_name: HashMap<String, usize> = (0..n).map(|i| (tr.nlp.variable_name(i), i)).collect();
    let var = |name: &str| by_name[name];
    // (value − ref0) / ref of the start and of each bound.
    let expect = |name: &str, start: f64, lo: f64, hi: f64| {
        let i = var(name);
        close(x0[i], start, 1e-12, &format!("{name} start"));
        close(xl[i], lo, 1e-12, &format!("{name} lower"));
        close(xu[i], hi, 1e-12, &format!("{name} upper"));
    };
    expect("A", (3.0 - 1.0) / 2.0, 0.0, 2.0);
    // h: the guess is the initial 1 km; [1, 21] km.
    expect("p.h[3]", 0.0, 0.0, 1.0);
    expect("p.u[0]", 0.0, -1.0, 1.0);
    expect("p.w.cp[0]", 0.5, -1.0, 1.0);
    expect("p.z[2]", 0.5, -1.0, 1.0);
    // The maps (over the full vector, fixed variables included) give back
    // the values: every phase input at the start is the guess (u = 10 m/s at
    // every node, w = 1.5, z = 75 m).
    let pm = &tr.phases[0];
    let full = tr.nlp.reduction().expand(&x0);
    let eval = |m: &mdl::ocp::structured::InputMap| mdl::ocp::transcribe::eval_map(m, &full);
    for k in 0..pm.nodes.len() {
        close(eval(&pm.controls[0][k]), 10.0, 1e-12, "u from its map");
        close(eval(&pm.controls[1][k]), 1.5, 1e-12, "w from its map");
        close(eval(&pm.algebraics[0][k]), 75.0, 1e-12, "z from its map");
    }
}

fn tf(text: &str) -> f64 {
    let m = Interpreter::from_str("b.mdl", text, ".").unwrap_or_else(|e| panic!("{e}"));
    let mut o = SolveOptions::default();
    o.settings.print_level = PrintLevel::Silent;
    let out = solve_model(&m.model, &o).expect("solves");
    assert_eq!(out.file.status, Status::Solved);
    out.file.objective
}

#[test]
fn ref0_changes_the_scaling_not_the_solution() {
    let plain = std::fs::read_to_string("models/brachistochrone.mdl").unwrap();
    let scaled = plain
        .replace(
            "state   x [m]       initial 0",
            "state   x [m]       ref 10 ref0 5 initial 0",
        )
        .replace(
            "state   y [m]       initial 10",
            "state   y [m]       ref 5 ref0 7.5 initial 10",
        )
        .replace(
            "state   v [m/s]     initial 0",
            "state   v [m/s]     ref 10 ref0 5 initial 0",
        )
        .replace(
            "in [0.01, 179.9] guess",
            "in [0.01, 179.9] ref 90 ref0 90 guess",
        );
    assert_eq!(
        scaled.matches("ref0").count(),
        4,
        "every replacement applied"
    );
    let (a, b) = (tf(&plain), tf(&scaled));
    close(b, a, 1e-8, "tf with ref0 against tf without");
    close(b, 1.8016031, 1e-6, "tf against the cycloid");
}
