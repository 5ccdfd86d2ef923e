//! A result folder is written as a whole: a solve killed (SIGKILL) at any
//! point of its run, or two solves of different models into one folder at
//! once, leave the folder holding one whole result — every file of one run,
//! consistent with each other, and no file of an earlier model. The
//! reference is the content of the files themselves (model name, objective
//! and phases of `solution.json` against `report.md`, the figures, the CSV
//! and the manifest).

use super::{mdl, temp_dir};
use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A second small model, with another name and another phase than the
/// brachistochrone, so that a mix of the two results shows.
const RAMP: &str = "model ramp
phase cruise {
    time    t [s] initial 0 duration in [0.5, 10] guess 2
    state   x [m] initial 0 final 1
    control u [m/s] in [0.1, 2] guess 1
    der x = u
    transcription radau(segments = 6, order = 3)
}
minimize cruise.duration
";

/// `mdl solve MODEL --quiet --out OUT`, not yet started.
fn solve_cmd(model: &Path, out: &Path) -> Command {
    let mut c = mdl();
    c.arg("solve")
        .arg(model)
        .args(["--quiet", "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

/// The names of the visible files in `dir`, sorted.
fn visible(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .expect("read the folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect()
}

/// Asserts that `dir` holds one whole result of one of `models`, and
/// returns its model name.
fn assert_whole(dir: &Path, models: &[&str]) -> String {
    let v = super::solution(dir);
    let model = v["model"].as_str().expect("model").to_string();
    assert!(models.contains(&model.as_str()), "model {model}");
    let phases: Vec<&str> = v["phases"]
        .as_array()
        .expect("phases")
        .iter()
        .map(|p| p["name"].as_str().expect("phase name"))
        .collect();
    let mut want: BTreeSet<String> = ["solution.json", "timeseries.csv", "report.md"]
        .into_iter()
        .map(String::from)
        .collect();
    want.extend(phases.iter().map(|p| format!("{p}.svg")));
    assert_eq!(visible(dir), want, "files of {}", dir.display());
    let manifest = std::fs::read_to_string(dir.join(".mdl-result")).expect("manifest");
    let listed: BTreeSet<String> = manifest.lines().map(String::from).collect();
    assert_eq!(listed, want, "manifest");
    let report = std::fs::read_to_string(dir.join("report.md")).expect("report.md");
    assert!(report.starts_with(&format!("# {model}\n")), "{report}");
    // The objective in its display unit (a time in seconds for these models).
    let objective = v["objective"].as_f64().expect("objective");
    assert_eq!(v["objective_unit"]["display"]["unit"], "s");
    assert!(
        report.contains(&format!("| objective | {objective:.8} s |")),
        "report.md of another run:\n{report}"
    );
    for p in &phases {
        assert!(report.contains(&format!("![{p}.svg]({p}.svg)")), "{report}");
    }
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).expect("csv");
    let nodes = v["phases"][0]["history"]["time"]
        .as_array()
        .expect("time")
        .len();
    assert_eq!(csv.lines().count(), nodes + 1, "timeseries.csv rows");
    assert!(csv.lines().skip(1).all(|l| l.starts_with(phases[0])));
    model
}

/// Kills a solve of RAMP into a folder holding a brachistochrone result at
/// delays spread over its run (most near its end, where the files are
/// written); after each kill the folder holds one of the two whole results.
/// The next run cleans what the killed ones left.
#[test]
fn a_killed_solve_leaves_one_whole_result() {
    let base = temp_dir("killed");
    let ramp = base.join("ramp.mdl");
    std::fs::write(&ramp, RAMP).expect("write model");
    let out = base.join("out");
    let brach = Path::new("models/brachistochrone.mdl");
    assert!(solve_cmd(brach, &out).status().expect("runs").success());
    assert_eq!(assert_whole(&out, &["brachistochrone"]), "brachistochrone");
    let t = Instant::now();
    assert!(solve_cmd(&ramp, &out).status().expect("runs").success());
    let full = t.elapsed();
    assert_eq!(assert_whole(&out, &["ramp"]), "ramp");
    let mut seen = BTreeSet::new();
    for i in 0..40u32 {
        let model = if i % 2 == 0 { &ramp } else { brach };
        let delay = full.mul_f64(0.5 + 0.7 * f64::from(i) / 40.0);
        let mut child = solve_cmd(model, &out).spawn().expect("spawns");
        std::thread::sleep(delay);
        let _ = child.kill();
        let _ = child.wait();
        seen.insert(assert_whole(&out, &["ramp", "brachistochrone"]));
    }
    assert!(solve_cmd(&ramp, &out).status().expect("runs").success());
    assert_whole(&out, &["ramp"]);
    let left: Vec<String> = std::fs::read_dir(&base)
        .expect("read")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".out.") && n != ".out.lock")
        .collect();
    assert!(left.is_empty(), "leftovers of killed runs: {left:?}");
    let _ = std::fs::remove_dir_all(&base);
}

/// Two solves of different models into one folder at once, 12 times: the
/// folder holds one whole result each time, of a run that succeeded; a run
/// that found the folder busy says so, naming the folder and the other run.
#[test]
fn two_solves_into_one_folder_leave_one_whole_result() {
    let base = temp_dir("concurrent");
    let ramp = base.join("ramp.mdl");
    std::fs::write(&ramp, RAMP).expect("write model");
    let out = base.join("out");
    let brach = Path::new("models/brachistochrone.mdl");
    let mut refused = 0;
    for i in 0..12 {
        let (first, second) = if i % 2 == 0 {
            (brach, ramp.as_path())
        } else {
            (ramp.as_path(), brach)
        };
        let a = solve_cmd(first, &out).spawn().expect("spawns");
        std::thread::sleep(Duration::from_millis(i * 3));
        let b = solve_cmd(second, &out).spawn().expect("spawns");
        let mut ok = vec![];
        for (child, model) in [(a, first), (b, second)] {
            let r = child.wait_with_output().expect("waits");
            let name = if model == brach {
                "brachistochrone"
            } else {
                "ramp"
            };
            if r.status.success() {
                ok.push(name);
            } else {
                let err = String::from_utf8_lossy(&r.stderr);
                // The pid is named unless the other run was refused in the
                // moment between taking the lock and writing it.
                assert!(
                    err.contains("another mdl run")
                        && err.contains(&format!("is writing {}", out.display())),
                    "{err}"
                );
                refused += 1;
            }
        }
        assert!(!ok.is_empty(), "neither run wrote");
        assert_whole(&out, &ok);
    }
    eprintln!("{refused} of 24 runs found the folder busy");
    let _ = std::fs::remove_dir_all(&base);
}

/// A folder that another command wrote into keeps those files (a PTMS
/// graph stays listed in the report); a folder holding a file mdl does not
/// write is refused before the solve, and an `--out` that cannot be created
/// is reported before the solve starts.
#[test]
fn foreign_and_unwritable_folders_are_reported_before_the_solve() {
    let base = temp_dir("foreign");
    let out = base.join("out");
    let brach = Path::new("models/brachistochrone.mdl");
    assert!(solve_cmd(brach, &out).status().expect("runs").success());
    std::fs::write(out.join("graph.svg"), "<svg/>").expect("write");
    assert!(solve_cmd(brach, &out).status().expect("runs").success());
    assert!(out.join("graph.svg").exists());
    let report = std::fs::read_to_string(out.join("report.md")).expect("report");
    assert!(report.contains("![graph.svg](graph.svg)"), "{report}");
    std::fs::write(out.join("notes.txt"), "mine").expect("write");
    let r = solve_cmd(brach, &out).output().expect("runs");
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && err.contains("`notes.txt`"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).expect("kept"),
        "mine"
    );
    // A file where a parent folder should be: the error comes before any
    // solver output (the iteration log would be on stdout without --quiet).
    let blocked = base.join("file");
    std::fs::write(&blocked, "x").expect("write");
    let r = mdl()
        .args(["solve", "models/brachistochrone.mdl", "--out"])
        .arg(blocked.join("out"))
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && err.contains("cannot write results to"),
        "{err}"
    );
    assert!(
        r.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&r.stdout)
    );
    let _ = std::fs::remove_dir_all(&base);
}
