//! Warm starts, evaluation counts and the log sink.

use crate::support::{dense, sqp, Hs071};
use mdl::solve::{PrintLevel, Sqp, SqpSettings, Status, WarmStart};
use std::sync::{Arc, Mutex};

#[test]
fn warm_start_from_solution_converges_at_once() {
    let mut nlp = dense::<Hs071>();
    let mut sqp = Sqp::new(sqp()).expect("valid");
    let cold = sqp.solve(&mut nlp);
    assert_eq!(cold.status, Status::Solved);
    let start = WarmStart {
        x: cold.x.clone(),
        lambda: Some(cold.lambda.clone()),
        z_lower: Some(cold.z_lower.clone()),
        z_upper: Some(cold.z_upper.clone()),
    };
    let warm = sqp.solve_from(&mut nlp, &start);
    eprintln!(
        "cold {} iterations, warm {} iterations",
        cold.info.iterations, warm.info.iterations
    );
    assert_eq!(warm.status, Status::Solved);
    // Started at a KKT point with its multipliers: at most one step.
    assert!(
        warm.info.iterations <= 1,
        "{} iterations",
        warm.info.iterations
    );
    assert!((warm.objective - 17.014_017_3).abs() / 17.014_017_3 < 1e-7);
    // Multiplier signs (IPOPT convention): x1 = 1 sits on its lower bound
    // and the product constraint (>= 25) is active at its lower side.
    assert!(cold.z_lower[0] > 0.1 && cold.lambda[0] < 0.0);
}

#[test]
fn counts_and_log_lines() {
    let mut nlp = dense::<Hs071>();
    let lines = Arc::new(Mutex::new(Vec::<String>::new()));
    let sink = lines.clone();
    let mut sqp = Sqp::new(SqpSettings {
        print_level: PrintLevel::Iterations,
        ..sqp()
    })
    .expect("valid");
    sqp.set_log_sink(move |l| sink.lock().expect("lock").push(l.to_string()));
    let sol = sqp.solve(&mut nlp);
    assert_eq!(sol.status, Status::Solved);
    let lines = lines.lock().expect("lock");
    // Header, one line per iterate (0..=iterations), summary.
    assert_eq!(lines.len(), sol.info.iterations + 3, "{lines:?}");
    assert!(lines[0].contains("inf_pr") && lines[0].contains("inf_du"));
    let st = &sol.info;
    // One Hessian and one Jacobian per iteration (plus the start); at least
    // one objective per iteration.
    assert_eq!(st.n_hess, sol.info.iterations);
    assert_eq!(st.n_jac, sol.info.iterations + 1);
    assert!(st.n_obj > sol.info.iterations && st.n_qp >= sol.info.iterations);
    assert!(st.time_total >= st.time_qp);
}

#[test]
fn wrong_warm_start_length_is_invalid_problem() {
    let mut nlp = dense::<Hs071>();
    let mut sqp = Sqp::new(sqp()).expect("valid");
    let sol = sqp.solve_from(
        &mut nlp,
        &WarmStart {
            x: vec![1.0; 3],
            ..WarmStart::default()
        },
    );
    assert_eq!(sol.status, Status::InvalidProblem);
    assert!(sol.message.is_some());
}
