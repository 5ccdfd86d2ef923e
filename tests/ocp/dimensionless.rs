//! A dimensionless phase, `time t [1]`: min ∫₀¹ u² dt with x' = u,
//! x(0) = 0, x(1) = 1 has u ≡ 1 and J = 1 (analytic; the collocation is
//! exact for this problem, tolerance 1e-8). Without `[1]` the time is in
//! seconds and the `der` mismatch says so.

use mdl::api::Interpreter;
use mdl::driver::SolveOptions;
use mdl::solve::PrintLevel;

fn model(time: &str) -> String {
    format!(
        "model dimensionless\n\
         phase p {{\n\
         {time} initial 0 duration 1\n\
         state x [1] initial 0 final 1\n\
         control u [1] guess 0\n\
         der x = u\n\
         transcription radau(segments = 5, order = 3)\n\
         }}\n\
         minimize integral(p, u^2)\n"
    )
}

#[test]
fn a_dimensionless_time_solves() {
    let m = Interpreter::from_str("dimensionless.mdl", &model("time t [1]"), ".")
        .unwrap_or_else(|e| panic!("{e}"));
    let mut o = SolveOptions::default();
    o.settings.print_level = PrintLevel::Silent;
    let out = m.solve(&o).expect("transcribes");
    assert_eq!(out.solution.status, mdl::solve::Status::Solved);
    assert!(
        (out.solution.objective - 1.0).abs() < 1e-8,
        "J = {}",
        out.solution.objective
    );
}

#[test]
fn a_time_in_seconds_with_dimensionless_rates_says_how_to_write_it() {
    let e = match Interpreter::from_str("dimensionless.mdl", &model("time t"), ".") {
        Ok(_) => panic!("a dimensionless rate of a time in seconds checks"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("E201") && e.contains("`der x`"), "{e}");
    assert!(e.contains("write `time t [1]`"), "{e}");
    assert!(e.contains("dimensionless.mdl:6:"), "{e}");
}
