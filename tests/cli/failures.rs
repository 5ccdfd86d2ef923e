//! What a failed solve reports and leaves: an evaluation error names the
//! expression (file:line:col), the operation that was not finite and its
//! operands, the phase, node, time, variable values and SQP iteration; its
//! `solution.json` seeds the next solve; `mdl derivs` fails on values that
//! are not finite; an unbounded problem ends `DivergingIterates`. The
//! references are the texts and statuses themselves (the node of the zero
//! crossing follows from the linear guess on the grid).

use super::{mdl, solution, temp_dir};
use std::path::Path;

/// x goes linearly from 1 to -1 over the guess, through 0 at node 12 of
/// Radau 6×3 (t = 1 s): `1 / x` divides by 0 there.
const DIVISION: &str = "model division
phase p {
    time    t [s] initial 0 duration in [0.5, 10] guess 2
    state   x [m] initial 1 final -1
    state   w [m] initial 0
    control u [m/s] in [-5, 5] guess -1
    der x = u
    der w = 1 [m^2/s] / x
    transcription radau(segments = 6, order = 3)
}
minimize p.duration
";

/// The same crossing on Radau 5×3, where no node is at 0: `log` of the
/// negative values after it.
const LOG: &str = "model logarithm
phase p {
    time    t [s] initial 0 duration in [0.5, 10] guess 2
    state   x [m] initial 1 final -1
    state   w [m] initial 0
    control u [m/s] in [-5, 5] guess -1
    der x = u
    der w = log(x / 1 [m]) * 1 [m/s]
    transcription radau(segments = 5, order = 3)
}
minimize p.duration
";

/// Runs `mdl solve` on `text` (written as NAME.mdl in `dir`) into
/// `dir/NAME`; returns the exit code and stdout.
fn solve(dir: &Path, name: &str, text: &str, extra: &[&str]) -> (Option<i32>, String, String) {
    let model = dir.join(format!("{name}.mdl"));
    std::fs::write(&model, text).expect("write model");
    let r = mdl()
        .arg("solve")
        .arg(&model)
        .args(["--quiet", "--out"])
        .arg(dir.join(name))
        .args(extra)
        .output()
        .expect("runs");
    (
        r.status.code(),
        String::from_utf8_lossy(&r.stdout).into_owned(),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    )
}

#[test]
fn an_evaluation_error_names_the_expression_node_and_values() {
    let d = temp_dir("evaluation");
    let (code, out, _) = solve(&d, "division", DIVISION, &[]);
    assert_eq!(code, Some(3), "{out}");
    let v = solution(&d.join("division"));
    assert_eq!(v["status"], "EvaluationError");
    let msg = v["message"].as_str().expect("a message");
    for part in [
        "at SQP iteration 0",
        "`der w` (",
        "division.mdl:8:5",
        "`(1 / x)` is inf (operands 1.000000e0, 0.000000e0)",
        "in phase `p` at node 12 (t = 1.000000 s)",
        "x = 0.000000e0 m",
    ] {
        assert!(msg.contains(part), "no `{part}` in: {msg}");
    }
    assert!(out.contains(msg), "the console shows the message: {out}");
    let report = std::fs::read_to_string(d.join("division/report.md")).expect("report");
    assert!(report.contains(msg), "{report}");

    let (code, out, _) = solve(&d, "logarithm", LOG, &[]);
    assert_eq!(code, Some(3), "{out}");
    let msg = solution(&d.join("logarithm"))["message"]
        .as_str()
        .expect("a message")
        .to_string();
    for part in [
        "logarithm.mdl:8:5",
        "`log(x)` is NaN (operand -",
        "in phase `p` at node",
    ] {
        assert!(msg.contains(part), "no `{part}` in: {msg}");
    }
}

/// The `solution.json` of an evaluation error holds `null` where a value was
/// not finite; `--init` reads it (here into the corrected model, on the
/// same grid); a file whose variables are not finite is refused by name.
#[test]
fn a_failed_solve_seeds_the_next() {
    let d = temp_dir("seed");
    let (code, _, _) = solve(&d, "division", DIVISION, &[]);
    assert_eq!(code, Some(3));
    let failed = d.join("division/solution.json");
    let text = std::fs::read_to_string(&failed).expect("solution.json");
    assert!(
        text.contains("null"),
        "the failed solve has values that are not finite"
    );
    let fixed = DIVISION.replace("1 [m^2/s] / x", "x / 1 [s]");
    let init = failed.to_str().expect("utf8");
    let (code, out, err) = solve(&d, "fixed", &fixed, &["--init", init]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert_eq!(solution(&d.join("fixed"))["status"], "Solved");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["variables"][3] = serde_json::Value::Null;
    let broken = d.join("broken.json");
    std::fs::write(&broken, v.to_string()).expect("write");
    let (code, _, err) = solve(
        &d,
        "again",
        &fixed,
        &["--init", broken.to_str().expect("utf8")],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("holds a value that is not finite (`variables[3]` is NaN)"),
        "{err}"
    );
}

/// `sqrt(x - 3)` at x < 3: every value, AD derivative and difference is NaN;
/// each is listed with its point and the command exits 2 (the check could
/// not be made, which is not a disagreement).
#[test]
fn derivs_fails_on_values_that_are_not_finite() {
    let d = temp_dir("derivs-nan");
    let f = d.join("f.mdl");
    std::fs::write(&f, "fn f(x) = sqrt(x - 3)\n").expect("write");
    let r = mdl().arg("derivs").arg(&f).output().expect("runs");
    let out = String::from_utf8_lossy(&r.stdout);
    assert_eq!(r.status.code(), Some(2), "{out}");
    for part in [
        "not finite: value of `f`: f is NaN at point 0 (x = 1.250000e0)",
        "could not be checked (listed above)",
        "the check is incomplete",
    ] {
        assert!(out.contains(part), "no `{part}` in:\n{out}");
    }
}

/// minimize final(x) with der x = u, u free: unbounded below. The solve
/// stops when the scaled variables pass 1e8 (`diverging_iterates_tol`),
/// after about a dozen iterations instead of running to `max_iter`.
#[test]
fn an_unbounded_problem_ends_diverging() {
    let d = temp_dir("unbounded");
    let text = "model unbounded
phase p {
    time    t [s] initial 0 duration 1
    state   x [m] initial 0
    control u [m/s] guess 0
    der x = u
    transcription radau(segments = 5, order = 3)
}
minimize final(p.x) / 1 [m]
";
    let (code, out, _) = solve(&d, "unbounded", text, &[]);
    assert_eq!(code, Some(3), "{out}");
    let v = solution(&d.join("unbounded"));
    assert_eq!(v["status"], "DivergingIterates");
    let iterations = v["iterations"].as_u64().expect("iterations");
    assert!(iterations <= 20, "{iterations} iterations");
}
