//! Initial guesses beyond the straight line: `guess [a, b, c]` (equally
//! spaced values), `guess csv(file, t, col)` and `guess history(study,
//! phase.var)`. The references are the guesses' own definitions: the NLP's
//! starting point at every node of the grid must equal the piecewise-linear
//! guess at the node's normalised time, written out here, to 1e-12 relative
//! (only rounding: unit conversion and interpolation).

use mdl::api::Interpreter;
use mdl::ocp::transcribe::{transcribe, GridOverride};
use mdl::solve::Nlp;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const FT: f64 = 0.3048;

/// An empty directory under the system temp dir for this process and `name`.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mdl-guess-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The starting point of the transcribed model by variable name (SI: every
/// variable in these models has `ref 1` in SI), and the normalised time of
/// each node of the first phase with the index of its control value (Radau
/// has none at the phase's end).
fn start(m: &Interpreter) -> (HashMap<String, f64>, Vec<f64>, Vec<Option<usize>>) {
    let tr = transcribe(&m.model, &GridOverride::default()).unwrap_or_else(|e| panic!("{e}"));
    let n = tr.nlp.n();
    let mut x = vec![0.0; n];
    tr.nlp.initial_point(&mut x);
    let s = tr.phases[0].nodes.iter().map(|nd| nd.s).collect();
    let q = tr.phases[0].grid.control_input_of_node.clone();
    (
        (0..n).map(|i| (tr.nlp.variable_name(i), x[i])).collect(),
        s,
        q,
    )
}

/// Compares `var` at every node that has a variable with `want(s)` (the
/// variable of node `k` is `var[index(k)]`); returns how many were compared.
fn compare(
    x0: &HashMap<String, f64>,
    s: &[f64],
    var: &str,
    index: impl Fn(usize) -> Option<usize>,
    want: impl Fn(f64) -> f64,
) -> usize {
    let mut compared = 0;
    for (k, &sk) in s.iter().enumerate() {
        if let Some(&v) = index(k).and_then(|i| x0.get(&format!("{var}[{i}]"))) {
            close(v, want(sk), &format!("{var} at node {k} (s = {sk})"));
            compared += 1;
        }
    }
    compared
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-12 * b.abs().max(1.0),
        "{what}: {a} vs {b}"
    );
}

fn model(dir: &Path, guesses: &str) -> Interpreter {
    let text = format!(
        "phase p {{
    time t [s] initial 0 duration 8
    state x [ft] ref 1 [m] {guesses}
    control u [m/s] in [-100, 100] ref 1 guess csv(\"u.csv\", \"time\", u)
    der x = u
    transcription radau(segments = 4, order = 3)
}}
minimize final(p.x)
"
    );
    Interpreter::from_str("guess.mdl", &text, dir).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn equally_spaced_values_and_a_csv_column_are_piecewise_linear_in_time() {
    let dir = temp_dir("csv");
    // Times in the phase time's unit (s), values in the variable's (m/s); the
    // rows span 2..6 s, mapped onto the phase's 0..8 s.
    std::fs::write(
        dir.join("u.csv"),
        "# a guess for u\ntime,u\n2,1\n4,5\n6,-3\n",
    )
    .unwrap();
    let m = model(&dir, "guess [0, 30, 10]");
    let (x0, s, q) = start(&m);
    let x = |s: f64| {
        FT * if s <= 0.5 {
            60.0 * s
        } else {
            30.0 - 40.0 * (s - 0.5)
        }
    };
    // The CSV's times 2, 4, 6 s are at s = 0, 1/2, 1.
    let u = |s: f64| {
        if s <= 0.5 {
            1.0 + 8.0 * s
        } else {
            5.0 - 16.0 * (s - 0.5)
        }
    };
    // Radau 4x3: 13 state nodes, 12 control nodes (none at the end).
    assert_eq!(compare(&x0, &s, "p.x", Some, x), 13);
    assert_eq!(compare(&x0, &s, "p.u", |k| q[k], u), 12);
}

#[test]
fn a_guess_in_a_users_unit_is_converted() {
    let dir = temp_dir("unit");
    std::fs::write(dir.join("u.csv"), "time,u\n0,0\n8,0\n").unwrap();
    let m = model(&dir, "guess 100 to 300 [ft]");
    let (x0, s, _) = start(&m);
    assert_eq!(
        compare(&x0, &s, "p.x", Some, |s| FT * (100.0 + 200.0 * s)),
        13
    );
}

#[test]
fn bad_guesses_are_located_errors() {
    let dir = temp_dir("bad");
    std::fs::write(dir.join("u.csv"), "time,u\n0,0\n8,0\n").unwrap();
    let err = |guesses: &str| -> String {
        match Interpreter::from_str("guess.mdl", &model_text_with(guesses), &dir) {
            Ok(_) => panic!("`{guesses}` was accepted"),
            Err(e) => e.to_string(),
        }
    };
    // A vector with `to`, a missing column, a missing file.
    let e = err("guess [0, 1] to 3");
    assert!(
        e.contains("takes no `to`") && e.contains("guess.mdl:"),
        "{e}"
    );
    let e = err("guess []");
    assert!(e.contains("is empty") && e.contains("guess.mdl:"), "{e}");
    let e = err("guess csv(\"u.csv\", \"time\", x)");
    assert!(
        e.contains("bad guess data in `u.csv`") && e.contains("x"),
        "{e}"
    );
    let e = err("guess csv(\"none.csv\", \"time\", x)");
    assert!(e.contains("cannot read data file"), "{e}");
}

fn model_text_with(guesses: &str) -> String {
    format!(
        "phase p {{
    time t [s] initial 0 duration 8
    state x [ft] {guesses}
    control u [m/s] in [-100, 100]
    der x = u
}}
minimize final(p.x)
"
    )
}

/// `guess history(study, p.var)`: the first study's solution on the same grid
/// seeds the second study at exactly the nodes it was solved at.
#[test]
fn a_history_guess_reproduces_an_earlier_solution_at_its_nodes() {
    let dir = temp_dir("history");
    let out = dir.join("first");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_mdl"))
        .args(["solve", "models/brachistochrone.mdl", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let first = mdl::results::read_solution(&out.join("solution.json")).unwrap();
    let text = std::fs::read_to_string("models/brachistochrone.mdl")
        .unwrap()
        .replace(
            "initial 10 final 5",
            "initial 10 final 5 ref 1 guess history(first, descent.y)",
        )
        .replace(
            "model brachistochrone",
            "model second\nresults first = \"first\"",
        );
    let m = Interpreter::from_str("second.mdl", &text, &dir).unwrap_or_else(|e| panic!("{e}"));
    let (x0, s, _) = start(&m);
    let y = &first.phases[0].history.states[1];
    assert_eq!(y.name, "y");
    // The history's rows are the unique nodes of the same grid, so its values
    // are those of the nodes at the same normalised times. Node 0 is fixed
    // (eliminated); with `ref 1` the start is y itself.
    let t = &first.phases[0].history.time;
    let (t0, tf) = (t[0], t[t.len() - 1]);
    let want = |sk: f64| {
        let i = t
            .iter()
            .position(|&ti| ((ti - t0) / (tf - t0) - sk).abs() < 1e-12)
            .unwrap_or_else(|| panic!("no history row at s = {sk}"));
        y.values[i]
    };
    let compared = compare(&x0, &s, "descent.y", Some, want);
    assert!(compared >= 29, "{compared} nodes compared");
}
