//! `mdl derivs` end to end: every model in `models/` agrees, a wrong declared
//! partial is named and exits 1, a check that cannot run exits 2.
//!
//! The tolerance is the command's default: an entry agrees when its absolute
//! or its relative error is at most 1e-6 (AD against Ridders-extrapolated
//! finite differences; a declared partial against AD). The references: for
//! the models, the finite differences of the model's own functions; for the
//! declared partials, derivatives by hand (d(½ρv²S·cd)/d(cd) = ½ρv²S, not
//! ½ρv²S·cd); for the kink, the slopes 1 and 2 on either side of x = 1.

use crate::{mdl, temp_dir, temp_path};
use std::path::{Path, PathBuf};
use std::process::Output;

/// `mdl derivs ARGS…`: (exit code, stdout, stderr).
fn derivs(args: &[&str]) -> (Option<i32>, String, String) {
    let r: Output = mdl().arg("derivs").args(args).output().expect("runs");
    (
        r.status.code(),
        String::from_utf8_lossy(&r.stdout).into_owned(),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    )
}

/// Every `.mdl` file under `dir`, sorted.
fn mdl_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("read models/") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            mdl_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "mdl") {
            out.push(p);
        }
    }
    out.sort();
}

/// The number `N` of the summary line `N entries of …`.
fn entries(stdout: &str) -> usize {
    let mut total = 0;
    for line in stdout.lines() {
        if let Some((n, _)) = line.split_once(" entries of ") {
            total += n.parse::<usize>().expect("a count");
        }
    }
    total
}

/// `mdl derivs` on every model in `models/` except the broken-model corpus
/// (`models/broken/`, files that must not load; tests/language checks their
/// error codes). The Explorer studies that read study 1's results read them
/// from a `mdl run models/explorer/sequential.mdl` on a coarse grid (5
/// segments: the check evaluates the model's functions at points, and the
/// histories only supply table data, so the grid's accuracy does not
/// matter). A library file with nothing to check alone (models/lib/ptms.mdl,
/// components only) must say so, and a model that is checked must import it.
#[test]
fn every_model_in_models_agrees() {
    let seq = temp_path("derivs-sequential");
    let r = mdl()
        .args([
            "run",
            "models/explorer/sequential.mdl",
            "--segments",
            "5",
            "--quiet",
            "--out",
        ])
        .arg(&seq)
        .output()
        .expect("runs");
    assert!(
        seq.join("vehicle/solution.json").is_file(),
        "mdl run wrote no study 1: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let seq_s = seq.to_str().expect("utf8").to_string();
    let vehicle = format!("vehicle={}", seq.join("vehicle").display());
    let mut files = Vec::new();
    mdl_files(Path::new("models"), &mut files);
    files.retain(|f| !f.starts_with("models/broken"));
    assert!(files.len() >= 18, "{files:?}");
    let texts: Vec<String> = files
        .iter()
        .map(|f| std::fs::read_to_string(f).expect("read"))
        .collect();
    // The files whose check agrees, and the library files with nothing to
    // check alone (components only), checked where a graph instances them.
    let mut checked: Vec<usize> = Vec::new();
    let mut through_importers: Vec<usize> = Vec::new();
    for (k, f) in files.iter().enumerate() {
        let text = &texts[k];
        let path = f.to_str().expect("utf8");
        let mut args = vec![path];
        if text.lines().any(|l| l.starts_with("study ")) {
            args.extend(["--sequence-dir", &seq_s]);
        } else if let Some(l) = text.lines().find(|l| l.starts_with("results ")) {
            assert!(
                l.starts_with("results vehicle ="),
                "{path} reads results this test does not write: {l}"
            );
            args.extend(["--results", &vehicle]);
        }
        let t = std::time::Instant::now();
        let (code, out, err) = derivs(&args);
        let secs = t.elapsed().as_secs_f64();
        assert_eq!(code, Some(0), "{path}:\n{out}{err}");
        if out.contains("nothing to check") {
            assert!(
                out.contains("declares no `model`: a library file"),
                "{path}:\n{out}"
            );
            through_importers.push(k);
            continue;
        }
        assert!(out.contains("all agree"), "{path}:\n{out}");
        let n = entries(&out);
        assert!(n > 0, "{path}: no entry checked:\n{out}");
        let largest = out
            .lines()
            .filter(|l| l.starts_with("largest error"))
            .collect::<Vec<_>>()
            .join("; ");
        eprintln!("{path}: {n} entries in {secs:.2} s; {largest}");
        checked.push(k);
    }
    // Each library file with nothing to check alone is imported by a checked one.
    for &k in &through_importers {
        let name = files[k].file_name().expect("name").to_str().expect("utf8");
        let imported = checked.iter().any(|&i| {
            texts[i]
                .lines()
                .any(|l| l.starts_with("import ") && l.contains(&format!("{name}\"")))
        });
        assert!(
            imported,
            "{} is imported by no checked model",
            files[k].display()
        );
    }
    let aside: Vec<&Path> = through_importers
        .iter()
        .map(|&k| files[k].as_path())
        .collect();
    assert_eq!(aside, [Path::new("models/lib/ptms.mdl")], "set aside");
}

const DRAG: &str = "model partials
param S = 2 [m^2]
fn drag(rho [kg/m^3], v [m/s], cd) [N] = 0.5 * rho * v^2 * S * cd
partial d(drag)/d(v) = rho * v * S * cd
partial d(drag)/d(cd) = 0.5 * rho * v^2 * S
";

/// The two partials by hand agree; the same model with d(drag)/d(cd)
/// multiplied by cd once too often exits 1 and names `drag` and `cd` on
/// every point's row, and only there.
#[test]
fn a_wrong_declared_partial_is_named_and_exits_1() {
    let d = temp_dir("derivs-partial");
    let good = d.join("good.mdl");
    std::fs::write(&good, DRAG).expect("write");
    let (code, out, err) = derivs(&[good.to_str().expect("utf8")]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("; 8 declared partial values"), "{out}");
    let bad = d.join("bad.mdl");
    std::fs::write(&bad, DRAG.replace("v^2 * S\n", "v^2 * S * cd\n")).expect("write");
    let (code, out, err) = derivs(&[bad.to_str().expect("utf8")]);
    assert_eq!(code, Some(1), "{out}{err}");
    let flagged: Vec<&str> = out.lines().filter(|l| l.contains("<--")).collect();
    assert_eq!(flagged.len(), 4, "one row per point:\n{out}");
    for l in &flagged {
        let cols: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(cols[..3], ["drag", "drag", "cd"], "{l}");
        assert!(l.ends_with("<-- declared disagrees with AD"), "{l}");
    }
    assert!(out.contains("4 entries disagree"), "{out}");
}

/// `if x < 1.25 then x else 2 x - 1.25` at its initial point x = 1.25 (a
/// function's arguments are checked in [0.5, 2], from the middle): AD takes
/// the `else` side (slope 2), the central difference sees 1.5, the forward
/// difference 2; the entry agrees by the forward difference and says so.
#[test]
fn at_a_kink_ad_agrees_with_the_side_it_takes() {
    let d = temp_dir("derivs-kink");
    let f = d.join("kink.mdl");
    std::fs::write(&f, "fn f(x) = if x < 1.25 then x else 2 * x - 1.25\n").expect("write");
    let (code, out, err) = derivs(&[f.to_str().expect("utf8")]);
    assert_eq!(code, Some(0), "{out}{err}");
    let row = out
        .lines()
        .find(|l| l.starts_with("f ") && l.contains("forward"))
        .unwrap_or_else(|| panic!("no forward row:\n{out}"));
    let cols: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cols[..4], ["f", "f", "x", "0"], "{row}");
    let ad: f64 = cols[4].parse().expect("AD");
    assert!((ad - 2.0).abs() <= 1e-12, "{row}");
    assert!(
        out.contains("compared with a one-sided difference"),
        "{out}"
    );
}

/// What cannot be checked exits 2, with the reason on standard error: a
/// missing file, a model with an error (located), a library file using a
/// name it does not declare (a note says it is one), a malformed `--results`,
/// a sequence whose earlier results are not there (the note says how to
/// write them), `--sequence-dir` on a model file.
#[test]
fn a_check_that_cannot_run_exits_2() {
    let d = temp_dir("derivs-cannot");
    let missing = d.join("missing.mdl");
    let (code, _, err) = derivs(&[missing.to_str().expect("utf8")]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("missing.mdl"), "{err}");
    assert!(err.contains("the derivative check could not run"), "{err}");

    let broken = d.join("broken.mdl");
    std::fs::write(
        &broken,
        "const a = 1 [m]\nconst b = 2 [s]\nfn f(x) = x * (a + b)\n",
    )
    .expect("write");
    let (code, _, err) = derivs(&[broken.to_str().expect("utf8")]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("E201") && err.contains("broken.mdl:3:"),
        "{err}"
    );

    let library = d.join("library.mdl");
    std::fs::write(&library, "fn g(x) = x * A_importer\n").expect("write");
    let (code, _, err) = derivs(&[library.to_str().expect("utf8")]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("E101"), "{err}");
    assert!(
        err.contains("declares no `model`: a library file, written to be imported; declare what it reads from its importer with `needs`"),
        "{err}"
    );

    let (code, _, err) = derivs(&["tests/data/sequence/area_under_x.mdl", "--results", "first"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("expected NAME=DIR"), "{err}");

    let empty = temp_dir("derivs-no-results");
    let (code, out, err) = derivs(&[
        "tests/data/sequence/sequence.mdl",
        "--sequence-dir",
        empty.to_str().expect("utf8"),
    ]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        out.contains(
            "sequence tests/data/sequence/sequence.mdl: descent agrees, area not run; exit code 2"
        ),
        "{out}"
    );
    assert!(err.contains("E305"), "{err}");
    assert!(
        err.contains("study `area` needs the results of study `descent`: write them with `mdl run tests/data/sequence/sequence.mdl --out DIR`"),
        "{err}"
    );

    let (code, _, err) = derivs(&[
        "models/brachistochrone.mdl",
        "--sequence-dir",
        empty.to_str().expect("utf8"),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--sequence-dir applies to a sequence file"),
        "{err}"
    );
}
