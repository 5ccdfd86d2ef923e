//! `mdl trade` and `mdl gather` end to end on the coupled Explorer study at
//! 5 segments: a sharded run gathers to the single run's table, a killed
//! run resumes with the missing cases only, failed and malformed cases.

use super::{mdl, temp_path};
use std::collections::BTreeMap;
use std::path::Path;

const MODEL: &str = "models/explorer/coupled.mdl";

/// The coarse study of the tests: 3 × 2 cases, 3 chains of 2.
const SETS: [&str; 4] = [
    "--set",
    "A_hx.upper=0.25:1:3",
    "--set",
    "theta_mot_max=363.15,383.15",
];

fn trade(out: &Path, extra: &[&str]) -> std::process::Output {
    mdl()
        .arg("trade")
        .arg(MODEL)
        .args(SETS)
        .args(["--segments", "5", "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .expect("mdl runs")
}

/// The table without its `time_s` column (the wall time, the one
/// measurement in it).
fn table_without_time(dir: &Path) -> String {
    let csv = std::fs::read_to_string(dir.join("cases.csv")).expect("cases.csv");
    csv.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.pop();
            f.join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Each finished case's `case.json` text, by case folder.
fn records(dir: &Path) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let Ok(rd) = std::fs::read_dir(dir.join("cases")) else {
        return m;
    };
    // Hidden entries are the staging folders of cases being written.
    for e in rd.flatten() {
        if e.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        if let Ok(t) = std::fs::read_to_string(e.path().join("case.json")) {
            m.insert(e.file_name().to_string_lossy().into_owned(), t);
        }
    }
    m
}

/// Four shards in four processes at once, gathered, give the single run's
/// table bit for bit in every value but the wall time (reference: the
/// single run, exact equality of the text; every value is written in its
/// shortest round-trip form). Every case is Solved and the warm starts
/// took fewer iterations than the cold ones.
#[test]
fn four_shards_gather_to_the_single_runs_table() {
    let single = temp_path("trade-single");
    let o = trade(&single, &[]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains("6 cases: 6 Solved"), "{text}");
    assert!(text.contains("the warm starts saved about"), "{text}");
    let md = std::fs::read_to_string(single.join("cases.md")).expect("cases.md");
    assert!(md.contains("Statuses: 6 Solved."), "{md}");
    for f in [
        "objective_vs_A_hx.upper.svg",
        "objective_vs_theta_mot_max.svg",
    ] {
        let svg = std::fs::read_to_string(single.join(f)).expect("plot");
        assert!(svg.starts_with("<svg"), "{f}");
    }

    let sharded = temp_path("trade-sharded");
    let children: Vec<_> = (0..4)
        .map(|i| {
            mdl()
                .arg("trade")
                .arg(MODEL)
                .args(SETS)
                .args(["--segments", "5", "--quiet", "--jobs", "1", "--out"])
                .arg(&sharded)
                .args(["--shard", &format!("{i}/4")])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("mdl starts")
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().expect("shard ends");
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(
        !sharded.join("cases.csv").exists(),
        "a shard writes no table"
    );
    let o = mdl().arg("gather").arg(&sharded).output().expect("gather");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(table_without_time(&sharded), table_without_time(&single));
    let _ = std::fs::remove_dir_all(&single);
    let _ = std::fs::remove_dir_all(&sharded);
}

/// A run killed after its first case is resumed: the cases written before
/// the kill are kept unchanged (their case.json byte for byte), only the
/// others are solved, and the table is the one of an uninterrupted run
/// (reference: the uninterrupted run, exact equality but the wall time).
/// Gathering before the resume names the missing cases and exits 3.
#[test]
fn a_killed_run_resumes_with_the_missing_cases_only() {
    let out = temp_path("trade-killed");
    let mut child = mdl()
        .arg("trade")
        .arg(MODEL)
        .args(SETS)
        .args(["--segments", "5", "--quiet", "--jobs", "1", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("mdl starts");
    // Kill as soon as the first case is written (poll, no timing assertion).
    let mut waited = 0;
    while records(&out).is_empty() && waited < 60_000 {
        std::thread::sleep(std::time::Duration::from_millis(5));
        waited += 5;
    }
    let _ = child.kill();
    let _ = child.wait();
    let before = records(&out);
    assert!(!before.is_empty(), "no case was written within 60 s");
    assert!(
        before.len() < 6,
        "the run finished before it was killed: nothing to resume"
    );
    let o = mdl().arg("gather").arg(&out).output().expect("gather");
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not written yet"));

    let o = trade(&out, &["--resume", "--jobs", "1"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let want = format!(
        "6 cases of 6 in this run ({} solved, {} kept)",
        6 - before.len(),
        before.len()
    );
    assert!(text.contains(&want), "{text}");
    let after = records(&out);
    for (k, v) in &before {
        assert_eq!(after.get(k), Some(v), "case {k} was solved again");
    }
    let fresh = temp_path("trade-fresh");
    let o = trade(&fresh, &["--jobs", "1"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(table_without_time(&out), table_without_time(&fresh));
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&fresh);
}

/// A case that does not solve is recorded with its status and the others
/// still run (exit code 3); a case with inconsistent bounds is recorded as
/// an Error with the reason. A Latin hypercube of 3 runs 3 cases.
/// (References: the statuses the solver and the bounds check give.)
#[test]
fn failed_cases_are_recorded_and_the_study_goes_on() {
    let out = temp_path("trade-failed");
    let o = mdl()
        .arg("trade")
        .arg(MODEL)
        .args(["--set", "A_hx.lower=0.1", "--set", "A_hx.upper=0.05,1"])
        .args([
            "--segments",
            "5",
            "--quiet",
            "--solver",
            "max_iter=3",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("mdl runs");
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out.join("cases.csv")).expect("cases.csv");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2);
    assert!(rows[0].contains(",Error,"), "{}", rows[0]);
    assert!(rows[1].contains(",MaxIterations,"), "{}", rows[1]);
    let rec = std::fs::read_to_string(out.join("cases/0000/case.json")).expect("case.json");
    assert!(
        rec.contains("lower bound 0.1 above upper bound 0.05"),
        "{rec}"
    );

    let lhs = temp_path("trade-lhs");
    let o = mdl()
        .arg("trade")
        .arg(MODEL)
        .args([
            "--set",
            "theta_mot_max=363.15:383.15",
            "--lhs",
            "3",
            "--seed",
            "7",
        ])
        .args([
            "--segments",
            "5",
            "--quiet",
            "--solver",
            "max_iter=3",
            "--out",
        ])
        .arg(&lhs)
        .output()
        .expect("mdl runs");
    assert_eq!(o.status.code(), Some(3));
    let csv = std::fs::read_to_string(lhs.join("cases.csv")).expect("cases.csv");
    assert_eq!(csv.lines().count(), 4, "{csv}");
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&lhs);
}

/// Bad input is refused before anything runs, each with a message that
/// says what was expected (exit 1 for the plan, 2 for usage).
#[test]
fn malformed_studies_are_refused_clearly() {
    let out = temp_path("trade-bad");
    let cases: [(&[&str], &str); 5] = [
        (
            &["--set", "nope=1:2:3"],
            "no parameter or design bound `nope`",
        ),
        (
            &["--set", "A_hx=0.1:1:3"],
            "sweep its bounds as `A_hx.lower`",
        ),
        (&["--set", "theta_mot_max=1:2:x"], "the number of points"),
        (&["--set", "theta_mot_max=1:2"], "needs --lhs N"),
        (
            &["--set", "theta_mot_max=1:2:2", "--shard", "4/4"],
            "expected i/N",
        ),
    ];
    for (args, want) in cases {
        let o = mdl()
            .arg("trade")
            .arg(MODEL)
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("mdl runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    assert!(!out.join("cases").exists());
    // A second study into the folder of another is refused.
    let o = trade(&out, &["--emit-sbatch", "4"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let script = std::fs::read_to_string(out.join("study.sbatch")).expect("script");
    assert!(script.contains("#SBATCH --array=0-3"), "{script}");
    assert!(
        script.contains("--shard ${SLURM_ARRAY_TASK_ID}/4 --resume"),
        "{script}"
    );
    let o = mdl()
        .arg("trade")
        .arg(MODEL)
        .args(["--set", "theta_mot_max=1:2:2", "--out"])
        .arg(&out)
        .output()
        .expect("mdl runs");
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds another study"));
    let _ = std::fs::remove_dir_all(&out);
}
