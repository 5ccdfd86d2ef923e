//! Sequential studies: `results` / `history(...)` / `result(...)` and `mdl run`.
//!
//! The test sequence (tests/data/sequence/) solves the brachistochrone (B1)
//! and then integrates its x(t) over its duration in a second model that reads
//! study 1's results. Reference: the cycloid through (0, 10) and (10, 5),
//! x = R(θ − sin θ), θ = t √(g/R), θ_f = 3.5083687685 (from
//! (θ − sin θ)/(1 − cos θ) = 2), R = 5/(1 − cos θ_f) = 2.5859996084 m, so
//! ∫₀^tf x dt = R √(R/g) (θ_f²/2 + cos θ_f − 1) = 5.6050690453 m s
//! (computed independently in double precision).

use crate::{mdl, solution, temp_path};

fn objective(dir: &std::path::Path) -> f64 {
    solution(dir)["objective"]
        .as_f64()
        .expect("objective is a number")
}

const AREA: f64 = 5.605_069_045_3;

#[test]
fn run_solves_the_studies_in_order_and_hands_over_the_history() {
    let out = temp_path("run");
    let r = mdl()
        .args([
            "run",
            "tests/data/sequence/sequence.mdl",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        r.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(stdout.contains("study 1/2: descent") && stdout.contains("study 2/2: area"));
    // Study 1: B1's published tf within 1e-4 (benchmarks.md).
    assert!((objective(&out.join("descent")) - 1.8016).abs() < 1e-4);
    // Study 2: the area under the collocated x(t), against the cycloid's
    // closed form; tolerance 1e-5 relative (10×3 Radau on both studies, the
    // same nodes, so the history is read exactly at the nodes).
    let a = objective(&out.join("area"));
    assert!(((a - AREA) / AREA).abs() < 1e-5, "area {a} vs {AREA}");
    // The reports: each study's report.md, and the side-by-side summary.
    let report = std::fs::read_to_string(out.join("area/report.md")).expect("report.md");
    assert!(report.contains("| status | Solved |") && report.contains("![area.svg](area.svg)"));
    let summary = std::fs::read_to_string(out.join("summary.md")).expect("summary.md");
    assert!(summary.contains("| | descent | area |"), "{summary}");
    assert!(summary.contains(&format!("{a:.6}")), "{summary}");
}

#[test]
fn solve_reads_results_given_on_the_command_line() {
    let out = temp_path("sequence");
    let first = out.join("first");
    let r = mdl()
        .args(["solve", "models/brachistochrone.mdl", "--quiet", "--out"])
        .arg(&first)
        .output()
        .expect("runs");
    assert!(r.status.success());
    let r = mdl()
        .args([
            "solve",
            "tests/data/sequence/area_under_x.mdl",
            "--quiet",
            "--out",
        ])
        .arg(out.join("second"))
        .arg("--results")
        .arg(format!("first={}", first.display()))
        .output()
        .expect("runs");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let a = objective(&out.join("second"));
    assert!(((a - AREA) / AREA).abs() < 1e-5, "area {a} vs {AREA}");
    // Without the binding the default directory does not exist: E305 at the
    // `history(...)` call, exit code 1, nothing written.
    let r = mdl()
        .args([
            "solve",
            "tests/data/sequence/area_under_x.mdl",
            "--quiet",
            "--out",
        ])
        .arg(out.join("third"))
        .output()
        .expect("runs");
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("E305") && err.contains("area_under_x.mdl:6:35"),
        "{err}"
    );
    assert!(!out.join("third").exists());
}

#[test]
fn a_bad_sequence_file_gives_located_errors() {
    let out = temp_path("bad-sequence");
    let r = mdl()
        .args(["run", "tests/data/sequence/bad_sequence.mdl", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("`desent` is not an earlier study"), "{err}");
    assert!(err.contains("bad_sequence.mdl:2:47"), "{err}");
    assert!(
        err.contains("a sequence file holds only `study` lines"),
        "{err}"
    );
    assert!(!out.exists(), "nothing is solved when the file is bad");
}
