//! The three Explorer studies end to end on a coarse grid (8 segments of
//! order 3, Radau): study 1 (vehicle) then study 2 (PTMS sizing on study 1's
//! histories) by `mdl run`, and study 3 (coupled) by `mdl solve`, each from
//! the model's own linear guesses. Checks, per study: status `Solved`; every
//! constraint of `solution.json` within 1e-6 (scaled rows); `mdl simulate`
//! re-integrates the optimal trajectory within 5 % relative of the
//! collocated states (the tolerance is the discretisation error of 8 × 3
//! Radau on this climb: 1.6 % measured on v for study 1, far below on the
//! PTMS temperatures; on the 20 × 3 grid it is 10× smaller); and the
//! physics of the paper's finding: the coupled climb cannot be faster than
//! study 1's, which has no thermal constraints (tf₃ ≥ tf₁).

use crate::{mdl, solution, temp_path};
use std::path::Path;
use std::process::Command;

fn run(cmd: &mut Command) -> String {
    let r = cmd.output().expect("mdl runs");
    let stdout = String::from_utf8_lossy(&r.stdout).to_string();
    assert!(
        r.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    stdout
}

/// Status Solved and every constraint within 1e-6 (scaled).
fn check_solution(name: &str, v: &serde_json::Value) {
    assert_eq!(v["status"], "Solved", "{name}: {}", v["message"]);
    let worst = v["constraints"]
        .as_array()
        .expect("constraints listed")
        .iter()
        .map(|c| c["max_violation"].as_f64().expect("a number"))
        .fold(0.0f64, f64::max);
    assert!(worst <= 1e-6, "{name}: constraint violation {worst:e}");
}

/// The largest relative difference `mdl simulate` reports.
fn simulate(model: &str, dir: &Path, results: Option<&Path>) -> f64 {
    let mut cmd = mdl();
    cmd.args(["simulate", model, "--solution"])
        .arg(dir.join("solution.json"));
    if let Some(r) = results {
        cmd.arg("--results").arg(format!("vehicle={}", r.display()));
    }
    let out = run(&mut cmd);
    out.lines()
        .filter_map(|l| l.split("(relative ").nth(1))
        .map(|s| {
            s.trim_end_matches(')')
                .trim()
                .parse::<f64>()
                .expect("a number")
        })
        .fold(0.0f64, f64::max)
}

#[test]
fn sequential_and_coupled_studies_on_a_coarse_grid() {
    let out = temp_path("studies");
    run(mdl()
        .args([
            "run",
            "models/explorer/sequential.mdl",
            "--segments",
            "8",
            "--quiet",
            "--out",
        ])
        .arg(&out));
    run(mdl()
        .args([
            "solve",
            "models/explorer/coupled.mdl",
            "--segments",
            "8",
            "--quiet",
            "--out",
        ])
        .arg(out.join("coupled")));
    let (s1, s2, s3) = (
        solution(&out.join("vehicle")),
        solution(&out.join("ptms_sizing")),
        solution(&out.join("coupled")),
    );
    check_solution("study 1", &s1);
    check_solution("study 2", &s2);
    check_solution("study 3", &s3);

    let d1 = simulate("models/explorer/vehicle.mdl", &out.join("vehicle"), None);
    let d2 = simulate(
        "models/explorer/ptms_sizing.mdl",
        &out.join("ptms_sizing"),
        Some(&out.join("vehicle")),
    );
    let d3 = simulate("models/explorer/coupled.mdl", &out.join("coupled"), None);
    for (name, d) in [("study 1", d1), ("study 2", d2), ("study 3", d3)] {
        assert!(d <= 5e-2, "{name}: simulation differs by {d:e} (relative)");
    }

    let tf = |v: &serde_json::Value| v["phases"][0]["duration"].as_f64().expect("tf");
    let (tf1, tf3) = (tf(&s1), tf(&s3));
    assert!(tf3 >= tf1 - 1e-6, "coupled tf {tf3} < vehicle tf {tf1}");
    // Study 2 flies study 1's climb: the same duration.
    assert!((tf(&s2) - tf1).abs() <= 1e-9 * tf1);
}
