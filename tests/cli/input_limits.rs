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
