//! The `mdl` command end to end: exit codes, located errors, result files.
//! References: the model files' own contents (hand-counted lines), and the
//! B1 answer tf = 1.80162 s (benchmarks.md).

use crate::{mdl, temp_dir};

#[test]
fn check_prints_a_summary() {
    let out = mdl()
        .args(["check", "models/min_time_climb.mdl"])
        .output()
        .expect("runs");
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("phase climb: 5 states, 1 control"), "{s}");
    assert!(s.contains("structural non-zeros"), "{s}");
}

#[test]
fn a_broken_file_gives_a_located_error_and_exit_code_1() {
    let d = temp_dir("broken");
    let f = d.join("bad.mdl");
    std::fs::write(&f, "const a = 1 [m]\nconst b = 2 [s]\nconst c = a + b\n").expect("write");
    let out = mdl()
        .args(["check", f.to_str().expect("utf8")])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("E201"), "{e}");
    assert!(e.contains("bad.mdl:3:"), "the error names line 3: {e}");
}

#[test]
fn solve_writes_results_and_simulate_reads_them() {
    let d = temp_dir("solve");
    let out = mdl()
        .args([
            "solve",
            "models/brachistochrone.mdl",
            "--quiet",
            "--out",
            d.to_str().expect("utf8"),
        ])
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let json = std::fs::read_to_string(d.join("solution.json")).expect("solution.json");
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    assert_eq!(v["status"], "Solved");
    let tf = v["phases"][0]["tf"].as_f64().expect("tf");
    assert!((tf - 1.80162).abs() < 1e-4, "tf = {tf}");
    for key in [
        "objective",
        "iterations",
        "solve_time_s",
        "design",
        "constraints",
    ] {
        assert!(v.get(key).is_some(), "solution.json has no `{key}`");
    }
    let csv = std::fs::read_to_string(d.join("timeseries.csv")).expect("timeseries.csv");
    assert!(csv
        .lines()
        .next()
        .expect("header")
        .starts_with("phase,time [s],x [m],y [m],v [m/s],theta"));
    assert!(d.join("descent.svg").exists());
    let sol = d.join("solution.json");
    let sim = mdl()
        .args([
            "simulate",
            "models/brachistochrone.mdl",
            "--solution",
            sol.to_str().expect("utf8"),
            "--out",
            d.to_str().expect("utf8"),
        ])
        .output()
        .expect("runs");
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    assert!(String::from_utf8_lossy(&sim.stdout).contains("max |simulated - collocated|"));
    assert!(d.join("simulation.csv").exists());
}

#[test]
fn help_for_every_subcommand() {
    for sub in ["check", "derivs", "solve", "simulate"] {
        let out = mdl().args([sub, "--help"]).output().expect("runs");
        assert!(out.status.success(), "mdl {sub} --help");
    }
}

/// `mdl sweep` on the Explorer wing of vehicle.mdl (spec/explorer.md §2):
/// 17 angles from −2 to 14 deg; the fit reproduces the VLM at its own angles
/// (2 and 6 deg) to 1e-9 relative, and the fitted lift slope is the baseline's
/// 5.7753 /rad (README figure, from `mdl::aero` directly).
#[test]
fn sweep_writes_the_accuracy_study() {
    let dir = temp_dir("sweep");
    let r = mdl()
        .args(["sweep", "models/explorer/vehicle.mdl", "--out"])
        .arg(&dir)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        r.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(stdout.contains("CL_alpha = 5.775"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).expect("csv");
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), 17);
    for r in rows.iter().filter(|r| r[0] == 2.0 || r[0] == 6.0) {
        assert!(
            r[5].abs() < 1e-9 && r[6].abs() < 1e-9,
            "fit angle row {r:?}"
        );
    }
    assert!(std::fs::read_to_string(dir.join("sweep.svg"))
        .expect("svg")
        .contains("<svg"));
}

/// A reader that has gone away (`mdl solve … | head`, the pipe closed before mdl prints)
/// ends the command by SIGPIPE, as it ends `cat`: no panic (exit code 101) and no panic
/// message. Reference: the POSIX default action of SIGPIPE (terminate).
#[cfg(target_os = "linux")]
#[test]
fn a_closed_pipe_ends_the_command_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    let d = temp_dir("closed-pipe");
    let mut child = mdl()
        .args(["solve", "models/brachistochrone.mdl", "--out"])
        .arg(d.join("out"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(101), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.signal(), Some(13), "{:?} {err}", out.status);
}

/// `mdl check` on a sequence file checks every study; a study whose earlier
/// results are not there yet is a warning (W305) with everything else
/// checked: an error elsewhere in it is still found (E201), and `mdl solve`
/// still refuses to run without the results (E305).
#[test]
fn check_takes_sequence_files_and_results_not_there_yet() {
    let d = temp_dir("check_sequence");
    let first = std::fs::read_to_string("models/brachistochrone.mdl").expect("read");
    std::fs::write(d.join("first.mdl"), &first).expect("write");
    let second = |extra: &str| {
        format!(
            "model second\nresults first = \"out/first\"\n\
             table x1(t [s]) [m] = history(first, descent.x) using linear\n\
             phase p {{\n time t [s] initial 0 duration result(first, descent.duration)\n\
             state x [m] initial 0\n control u [m/s] in [-10, 10]\n der x = u - x1(t) * 0 [1/s]\n\
             transcription radau(segments = 4, order = 3)\n}}\nminimize final(p.x)\n{extra}"
        )
    };
    std::fs::write(d.join("second.mdl"), second("")).expect("write");
    std::fs::write(
        d.join("seq.mdl"),
        "model seq\nstudy first = \"first.mdl\"\nstudy second = \"second.mdl\" with (first = first)\n",
    )
    .expect("write");
    let run = |args: &[&str]| {
        let o = mdl().args(args).current_dir(&d).output().expect("runs");
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).to_string(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let (code, out, err) = run(&["check", "seq.mdl"]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(
        out.contains("== study 2/2: second") && out.contains("phase p: 1 state"),
        "{out}"
    );
    assert!(out.contains("2 studies check"), "{out}");
    assert!(
        err.contains("W305") && err.contains("not there yet"),
        "{err}"
    );
    // The model alone: the same warning; its other errors are found.
    let (code, _, err) = run(&["check", "second.mdl"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("W305"), "{err}");
    std::fs::write(d.join("second.mdl"), second("constraint 1 [m] <= 2 [s]\n")).expect("write");
    let (code, _, err) = run(&["check", "seq.mdl"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("E201") && err.contains("second"), "{err}");
    // A solve needs the numbers.
    std::fs::write(d.join("second.mdl"), second("")).expect("write");
    let (code, _, err) = run(&["solve", "second.mdl", "--out", "o2"]);
    assert_ne!(code, Some(0), "{err}");
    assert!(err.contains("E305"), "{err}");
}
