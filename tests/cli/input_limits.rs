//! Bad input through the `mdl` binary: deep nesting and sizes past the
//! limits end in a located error and exit code 1 or 2, never an abort
//! (134, a signal). Reference: the error code and location (`file:line:col`).

use crate::{mdl, temp_dir};

/// Runs `mdl ARGS` and returns (exit code, stderr); fails on a signal.
fn run(args: &[&str]) -> (i32, String) {
    let out = mdl().args(args).output().expect("runs");
    let code = out.status.code().expect("exits, not killed by a signal");
    (code, String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn deep_nesting_through_mdl_check_is_a_located_error() {
    let d = temp_dir("deep-nesting");
    let n = 100_000;
    let cases = [
        (
            "if.mdl",
            format!("const x = {}0\n", "if 1 < 2 then 1 else ".repeat(n)),
            "E011",
            1,
        ),
        (
            "index.mdl",
            format!("const v = [1]\nconst x = v{}\n", "[0]".repeat(n)),
            "E011",
            2,
        ),
        (
            "unit.mdl",
            format!("const x = 1 [m{}]\n", "*m".repeat(n)),
            "E011",
            1,
        ),
        (
            "paren.mdl",
            format!("const x = {}1{}\n", "(".repeat(n), ")".repeat(n)),
            "E011",
            1,
        ),
    ];
    for (name, text, code, line) in cases {
        let f = d.join(name);
        std::fs::write(&f, text).expect("write");
        let (status, err) = run(&["check", f.to_str().expect("utf8")]);
        assert_eq!(status, 1, "{name}: {}", &err[..err.len().min(300)]);
        assert!(err.contains(code), "{name}");
        assert!(err.contains(&format!("{name}:{line}:")), "{name}: located");
    }
}

#[test]
fn segments_past_the_limit_are_an_error_before_anything_is_allocated() {
    let d = temp_dir("segments-limit");
    let (status, err) = run(&[
        "solve",
        "models/brachistochrone.mdl",
        "--segments",
        "1000000000",
        "--out",
        d.join("o").to_str().expect("utf8"),
    ]);
    assert_eq!(status, 2, "{err}");
    assert!(err.contains("outside 1 to 2000"), "{err}");
    let text = std::fs::read_to_string("models/brachistochrone.mdl")
        .expect("model")
        .replace("segments = 10", "segments = 1000000000");
    let f = d.join("seg.mdl");
    std::fs::write(&f, text).expect("write");
    let (status, err) = run(&["check", f.to_str().expect("utf8")]);
    assert_eq!(status, 1, "{err}");
    assert!(err.contains("E408"), "{err}");
    assert!(err.contains("seg.mdl:18:36"), "{err}");
}

#[test]
fn bad_sweep_angles_are_a_usage_error_before_the_model_is_loaded() {
    let d = temp_dir("sweep-limits");
    let out = d.join("o");
    let out = out.to_str().expect("utf8");
    let cases = [
        ("0", "the sweep step is 0 deg; it must be positive"),
        ("-1", "the sweep step is -1 deg; it must be positive"),
        (
            "nan",
            "the sweep step is NaN deg; it must be a finite number",
        ),
        (
            "inf",
            "the sweep step is inf deg; it must be a finite number",
        ),
        ("1e-9", "more than the limit of 10000"),
    ];
    for (step, msg) in cases {
        let (status, err) = run(&[
            "sweep",
            "models/explorer/wing_drag_min.mdl",
            "--step",
            step,
            "--out",
            out,
        ]);
        assert_eq!(status, 2, "--step {step}: {err}");
        assert!(err.contains(msg), "--step {step}: {err}");
        assert!(!err.contains("dimension mismatch"), "--step {step}: {err}");
    }
    let (status, err) = run(&[
        "sweep",
        "models/explorer/wing_drag_min.mdl",
        "--from",
        "5",
        "--to",
        "1",
        "--out",
        out,
    ]);
    assert_eq!(status, 2, "{err}");
    assert!(
        err.contains("the sweep ends at 1 deg, below its start 5 deg"),
        "{err}"
    );
    assert!(
        !out.is_empty() && !std::path::Path::new(out).exists(),
        "nothing written"
    );
}

#[test]
fn a_wing_mesh_past_the_limit_through_mdl_check_is_a_located_error() {
    let d = temp_dir("panels-limit");
    let text = std::fs::read_to_string("models/explorer/wing_drag_min.mdl")
        .expect("model")
        .replace("spanwise = 20", "spanwise = 1000000");
    let f = d.join("panels.mdl");
    std::fs::write(&f, text).expect("write");
    let (status, err) = run(&["check", f.to_str().expect("utf8")]);
    assert_eq!(status, 1, "{err}");
    assert!(err.contains("E602"), "{err}");
    assert!(err.contains("panels.mdl:26:34"), "{err}");
    assert!(err.contains("more than the limit of 1000"), "{err}");
}
