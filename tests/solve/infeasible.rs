//! Infeasible problems: the SQP must end with `Status::Infeasible` and name
//! the violated constraints.

use crate::support::{dense, sqp, Disk};
use mdl::solve::{Nlp, Sqp, SqpSettings, Status};

#[test]
fn disk_and_halfplane_is_infeasible() {
    let mut nlp = dense::<Disk>();
    let mut settings = sqp();
    if std::env::var_os("SQP_LOG").is_some() {
        settings.print_level = mdl::solve::PrintLevel::Iterations;
    }
    let mut sqp = Sqp::new(settings).expect("valid settings");
    let sol = sqp.solve(&mut nlp);
    eprintln!(
        "disk: {:?} after {} iterations, x = {:?}",
        sol.status, sol.info.iterations, sol.x
    );
    assert_eq!(sol.status, Status::Infeasible);
    let violated = sol.violated_constraints(&nlp as &dyn Nlp);
    eprintln!("violated: {violated:?}");
    // `sum` is violated by 3 − √2 at the least-violation point (tolerance
    // 1e-3: the elastic penalty is finite); the circle holds to 1e-6.
    assert_eq!(violated.len(), 1, "{violated:?}");
    assert_eq!(violated[0].0, "sum");
    assert!(
        (violated[0].1 - (3.0 - 2f64.sqrt())).abs() < 1e-3,
        "{violated:?}"
    );
}

/// Crossed bounds are bad input: `InvalidProblem` with a message, no panic.
#[test]
fn crossed_bounds_are_reported() {
    let mut nlp = dense::<Disk>();
    nlp.xl = vec![1.0, 0.0];
    nlp.xu = vec![0.0, 1.0];
    let sol = Sqp::new(sqp()).expect("valid").solve(&mut nlp);
    assert_eq!(sol.status, Status::InvalidProblem);
    assert!(sol.message.as_deref().unwrap_or("").contains("x[0]"));
}

/// Invalid settings are errors from `Sqp::new`.
#[test]
fn invalid_settings_are_rejected() {
    let bad = SqpSettings { tol: -1.0, ..sqp() };
    assert!(bad.validate().is_err());
    assert!(Sqp::new(bad).is_err());
    let bad = SqpSettings {
        backtrack: 1.5,
        ..sqp()
    };
    assert!(Sqp::new(bad).is_err());
    assert!(SqpSettings::default().validate().is_ok());
}
