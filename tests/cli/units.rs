//! Results in the units the model declares (issue 19): the console summary,
//! report.md, timeseries.csv, the plots and simulation.csv show values in the
//! declared units; solution.json keeps SI values and records both units.
//!
//! The model (UNITS below) has closed-form answers: with the duration free in
//! [1, 2] min and `maximize final(p.T)` for `der T = 1 [K/min]`, the duration is
//! its bound, 2 min; then h(t) = 1000 ft + 100 ft/min · t (1200 ft at the end),
//! T(t) = 20 degC + 1 K/min · t (22 degC), u = 2 kW (a path equality) and
//! A = 20 ft² (a model constraint). The exact conversions: ft = 0.3048 m,
//! ft² = 0.09290304 m², degC = K − 273.15, min = 60 s, kW = 1000 W.

use crate::{mdl, solution, temp_dir};
use std::path::{Path, PathBuf};

const UNITS: &str = "model units

design A [ft^2] = 10 in [1, 100]
constraint A == 20 [ft^2]

phase p {
    time t [min] initial 0 duration in [1, 2] guess 1.5
    state h [ft] initial 1000 in [0, 5000] ref 1000
    state T [degC] initial 20 in [0, 100] ref 10
    control u [kW] in [0, 10] guess 5
    der h = 100 [ft/min]
    der T = 1 [K/min]
    path u == 2 [kW]
    output P [kW] = u
    output Q = u
    transcription radau(segments = 4, order = 3)
}

maximize final(p.T)
";

/// A wing whose span is declared in feet and fixed at 50 ft by a constraint:
/// the projected area of the linear chord 1 m to 0.5 m is exactly
/// 15.24 m · 0.75 m = 11.43 m² = 123.031496… ft².
const WING: &str = "model wing_units

design span [ft] = 60 in [30, 80]
constraint span == 50 [ft]

static aero {
    wing w {
        span = span
        chord = linear(1 [m], 0.5 [m])
        mesh = panels(spanwise = 4, chordwise = 1)
    }
    let a1 = vlm(w, alpha = 4 [deg])
    output CL = a1.CL
    output S [ft^2] = w.area
}

minimize aero.CL
";

const FT: f64 = 0.3048;

/// Writes `text` as `name.mdl` in a fresh folder and solves it into `out`
/// there; returns the folder, the result folder and what the solve printed.
fn solve(name: &str, text: &str, extra: &[&str]) -> (PathBuf, PathBuf, String) {
    let dir = temp_dir(name);
    let model = dir.join(format!("{name}.mdl"));
    std::fs::write(&model, text).expect("model written");
    let out = dir.join("out");
    let r = mdl()
        .arg("solve")
        .arg(&model)
        .args(["--quiet", "--out"])
        .arg(&out)
        .args(extra)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(
        r.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    (dir, out, stdout)
}

/// The CSV's header cells and its rows of numbers (the phase column dropped).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .skip(1)
                .map(|c| c.parse().expect("a number"))
                .collect()
        })
        .collect();
    (header, rows)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// The SI values of series `name` of the first phase of a solution file.
fn si_series<'a>(v: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    let h = &v["phases"][0]["history"];
    ["states", "controls", "algebraics", "outputs"]
        .iter()
        .flat_map(|g| h[*g].as_array().expect("series group"))
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("no series {name}"))
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// timeseries.csv: the header names the declared units (a rate as the state's
/// unit per the time's, an output without a unit in SI), and every value is
/// the SI value of solution.json in that unit: (SI − offset) / scale to 1e-12
/// relative (the CSV keeps 15 significant digits), against the exact factors.
#[test]
fn timeseries_is_in_the_declared_units() {
    let (_dir, out, _) = solve("units-csv", UNITS, &[]);
    let (header, rows) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(
        header,
        [
            "phase",
            "time [min]",
            "h [ft]",
            "T [degC]",
            "u [kW]",
            "der(h) [ft/min]",
            "der(T) [degC/min]",
            "P [kW]",
            "Q [W]"
        ]
    );
    let v = solution(&out);
    let time = numbers(&v["phases"][0]["history"]["time"]);
    assert_eq!(rows.len(), time.len());
    // (column, series, display from SI)
    type FromSi = fn(f64) -> f64;
    let conv: [(usize, &str, FromSi); 7] = [
        (1, "h", |m| m / FT),
        (2, "T", |k| k - 273.15),
        (3, "u", |w| w / 1000.0),
        (4, "der(h)", |ms| ms / (FT / 60.0)),
        (5, "der(T)", |ks| ks * 60.0),
        (6, "P", |w| w / 1000.0),
        (7, "Q", |w| w),
    ];
    for (k, row) in rows.iter().enumerate() {
        assert!(rel(row[0], time[k] / 60.0) <= 1e-12 || time[k] == 0.0);
        for (col, name, f) in conv {
            let si = numbers(&si_series(&v, name)["values"])[k];
            let want = f(si);
            assert!(
                (row[col] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{name} at node {k}: {} against {want}",
                row[col]
            );
        }
    }
    // The closed form at the end (tolerance 1e-6: the duration sits at its
    // bound to the interior-point method's tolerance), and the rates and the
    // power at every node (the collocation is exact for these linear states).
    let last = rows.last().expect("rows");
    assert!((last[0] - 2.0).abs() < 1e-6, "tf = {} min", last[0]);
    assert!((last[1] - 1200.0).abs() < 1e-4, "h(tf) = {} ft", last[1]);
    assert!((last[2] - 22.0).abs() < 1e-6, "T(tf) = {} degC", last[2]);
    for row in &rows {
        assert!((row[4] - 100.0).abs() < 1e-9, "der(h) = {} ft/min", row[4]);
        assert!((row[5] - 1.0).abs() < 1e-9, "der(T) = {} degC/min", row[5]);
        assert!((row[3] - 2.0).abs() < 1e-6, "u = {} kW", row[3]);
    }
    // The first row: h(0) = 1000 ft is 304.8 m exactly in SI.
    assert_eq!(rows[0][1], 1000.0);
    assert!(rel(numbers(&si_series(&v, "h")["values"])[0], 304.8) <= 1e-15);
}

/// solution.json: SI values, `values_in` says so, and every value has its SI
/// unit and its display unit (text, scale, offset): the exact factors above.
#[test]
fn solution_json_keeps_si_and_records_both_units() {
    let (_dir, out, _) = solve("units-json", UNITS, &[]);
    let v = solution(&out);
    assert_eq!(v["values_in"], "SI");
    let unit = |s: &serde_json::Value| {
        (
            s["unit"].as_str().expect("unit").to_string(),
            s["display"]["unit"].as_str().expect("display").to_string(),
            s["display"]["scale"].as_f64().expect("scale"),
            s["display"]["offset"].as_f64().expect("offset"),
        )
    };
    let u =
        |a: &str, b: &str, scale: f64, offset: f64| (a.to_string(), b.to_string(), scale, offset);
    assert_eq!(unit(si_series(&v, "h")), u("m", "ft", FT, 0.0));
    assert_eq!(unit(si_series(&v, "T")), u("K", "degC", 1.0, 273.15));
    assert_eq!(unit(si_series(&v, "u")), u("W", "kW", 1000.0, 0.0));
    assert_eq!(
        unit(si_series(&v, "der(h)")),
        u("m/s", "ft/min", FT / 60.0, 0.0)
    );
    assert_eq!(
        unit(si_series(&v, "der(T)")),
        u("K/s", "degC/min", 1.0 / 60.0, 0.0)
    );
    assert_eq!(unit(si_series(&v, "Q")), u("W", "W", 1.0, 0.0));
    let h = &v["phases"][0]["history"];
    assert_eq!(h["time_unit"], "s");
    assert_eq!(h["time_display"]["unit"], "min");
    assert_eq!(h["time_display"]["scale"], 60.0);
    // Values are SI: T(tf) = 295.15 K, h(tf) = 1200 ft = 365.76 m, tf = 120 s
    // (tolerances as in the CSV test).
    let t = numbers(&si_series(&v, "T")["values"]);
    assert!((t.last().expect("T") - 295.15).abs() < 1e-6);
    let hv = numbers(&si_series(&v, "h")["values"]);
    assert!((hv.last().expect("h") - 365.76).abs() < 1e-4 * FT);
    assert!((v["phases"][0]["tf"].as_f64().expect("tf") - 120.0).abs() < 1e-4);
    // The objective is final(p.T): SI in K, shown in degC.
    assert!((v["objective"].as_f64().expect("objective") - 295.15).abs() < 1e-6);
    assert_eq!(unit(&v["objective_unit"]), u("K", "degC", 1.0, 273.15));
    // The design variable: 20 ft^2 = 1.8580608 m^2 in SI, its units by name.
    assert!((v["design"]["A"].as_f64().expect("A") - 20.0 * FT * FT).abs() < 1e-9);
    assert_eq!(unit(&v["units"]["A"]), u("m^2", "ft^2", FT * FT, 0.0));
}

/// The console summary and report.md: the objective, the times and the
/// design in the declared units (the objective's SI value beside it, as the
/// iteration log prints it). References: the closed form above, printed to
/// the summary's precision.
#[test]
fn summary_and_report_are_in_the_declared_units() {
    let (_dir, out, stdout) = solve("units-summary", UNITS, &[]);
    let line = |prefix: &str| {
        stdout
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` line in\n{stdout}"))
            .to_string()
    };
    // objective: 22.0000000000 degC (295.1500000000 K); tolerance 1e-6.
    let o = line("objective: ");
    let w: Vec<&str> = o.split_whitespace().collect();
    assert_eq!((w[2], w[4]), ("degC", "K)"), "{o}");
    assert!(
        (w[1].parse::<f64>().expect("value") - 22.0).abs() < 1e-6,
        "{o}"
    );
    assert!((w[3].trim_start_matches('(').parse::<f64>().expect("SI") - 295.15).abs() < 1e-6);
    assert_eq!(
        line("phase p: "),
        "phase p: t0 = 0.000000 min, duration = 2.000000 min, tf = 2.000000 min (radau 4x3)"
    );
    assert_eq!(line("  A = "), "  A = 20.000000 ft^2");
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(
        report.contains("| objective | 22.00000000 degC |"),
        "{report}"
    );
    assert!(
        report.contains("| phase `p` | tf = 2.0000 min, duration 2.0000 min (radau 4x3) |"),
        "{report}"
    );
    assert!(
        report.contains("## Design variables\n\n| name | value | unit |\n|---|---|---|\n| `A` | 20.000000 | ft^2 |\n"),
        "{report}"
    );
}

/// The numbers of the tick labels and the texts of an SVG written by plotters.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>').map(|(_, r)| r))
        .filter_map(|r| r.split_once("</text>").map(|(t, _)| t.trim().to_string()))
        .collect()
}

/// The phase plot: each panel's caption names the declared unit, the time
/// axis the time's, and the tick labels are in those units: h runs from 1000
/// to 1200 ft (304.8 to 365.76 m in SI) and T from 20 to 22 degC (293.15 to
/// 295.15 K), so some tick lies in [1000, 1250] and none in [280, 370].
/// `mdl simulate`'s CSV and plot use the same units.
#[test]
fn plots_and_simulation_are_in_the_declared_units() {
    let (dir, out, _) = solve("units-plot", UNITS, &[]);
    let svg = std::fs::read_to_string(out.join("p.svg")).expect("p.svg");
    let texts = svg_texts(&svg);
    for want in ["h [ft]", "T [degC]", "u [kW]", "time [min]"] {
        assert!(texts.iter().any(|t| t == want), "no `{want}` in {texts:?}");
    }
    assert!(!texts.iter().any(|t| t == "time [s]"), "{texts:?}");
    let ticks: Vec<f64> = texts.iter().filter_map(|t| t.parse().ok()).collect();
    assert!(
        ticks.iter().any(|&t| (1000.0..=1250.0).contains(&t)),
        "{ticks:?}"
    );
    assert!(
        !ticks.iter().any(|&t| (280.0..=370.0).contains(&t)),
        "{ticks:?}"
    );
    let sim = mdl()
        .arg("simulate")
        .arg(dir.join("units-plot.mdl"))
        .arg("--solution")
        .arg(out.join("solution.json"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let (header, rows) = read_csv(&out.join("simulation.csv"));
    assert_eq!(
        header,
        [
            "phase",
            "time [min]",
            "h simulated [ft]",
            "h collocated [ft]",
            "T simulated [degC]",
            "T collocated [degC]"
        ]
    );
    // The collocated columns are timeseries.csv's values (same nodes), 1e-12.
    let (_, ts) = read_csv(&out.join("timeseries.csv"));
    for (a, b) in rows.iter().zip(&ts) {
        assert!((a[0] - b[0]).abs() <= 1e-12 * b[0].abs().max(1.0));
        assert!((a[2] - b[1]).abs() <= 1e-12 * b[1].abs());
        assert!((a[4] - b[2]).abs() <= 1e-12 * b[2].abs());
    }
    let svg = std::fs::read_to_string(out.join("p_simulation.svg")).expect("svg");
    let texts = svg_texts(&svg);
    for want in ["h [ft]", "T [degC]", "time [min]"] {
        assert!(texts.iter().any(|t| t == want), "no `{want}` in {texts:?}");
    }
}

/// `--init` reads solution.json's SI values, whatever the display units: a
/// restart on the same grid is exact (the SQP from the solution's variables
/// and multipliers, at most 2 iterations) and ends at the same objective to
/// 1e-9, another grid is seeded with the SI histories, and a file written
/// before display units (their fields removed) seeds the same way.
#[test]
fn init_reads_si_values_back() {
    let (dir, out, _) = solve("units-init", UNITS, &[]);
    let first = solution(&out)["objective"].as_f64().expect("objective");
    let sol = out.join("solution.json");
    let again = dir.join("again");
    let r = mdl()
        .arg("solve")
        .arg(dir.join("units-init.mdl"))
        .args(["--quiet", "--out"])
        .arg(&again)
        .arg("--init")
        .arg(&sol)
        .output()
        .expect("runs");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v = solution(&again);
    assert!(
        v["iterations"].as_u64().expect("iterations") <= 2,
        "{}",
        v["iterations"]
    );
    assert!((v["objective"].as_f64().expect("objective") - first).abs() <= 1e-9 * first);
    // On another grid the phases are seeded from the histories: with no
    // iteration the result is the seed, whose h(tf) is the earlier SI value
    // 365.76 m (1200 ft), to 1e-6 relative (the IPM start moves the duration
    // inside its bound, the normalised time of the final node stays 1).
    let seeded = dir.join("seeded");
    let r = mdl()
        .arg("solve")
        .arg(dir.join("units-init.mdl"))
        .args([
            "--quiet",
            "--segments",
            "6",
            "--solver",
            "max_iter=0",
            "--out",
        ])
        .arg(&seeded)
        .arg("--init")
        .arg(&sol)
        .output()
        .expect("runs");
    assert_eq!(
        r.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let v = solution(&seeded);
    let h = numbers(&si_series(&v, "h")["values"]);
    assert!(rel(*h.last().expect("h"), 365.76) < 1e-6, "h(tf) = {h:?}");
    // The same file without any of the unit records.
    let mut old = solution(&out);
    strip_units(&mut old);
    let old_path = dir.join("old.json");
    std::fs::write(&old_path, old.to_string()).expect("written");
    let third = dir.join("third");
    let r = mdl()
        .arg("solve")
        .arg(dir.join("units-init.mdl"))
        .args(["--quiet", "--out"])
        .arg(&third)
        .arg("--init")
        .arg(&old_path)
        .output()
        .expect("runs");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v = solution(&third);
    assert!((v["objective"].as_f64().expect("objective") - first).abs() <= 1e-9 * first);
}

/// Removes every unit record a solution file gained with display units.
fn strip_units(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(o) => {
            for k in [
                "display",
                "time_display",
                "time_unit",
                "units",
                "objective_unit",
                "values_in",
                "static_fields",
            ] {
                o.remove(k);
            }
            o.values_mut().for_each(strip_units);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_units),
        _ => {}
    }
}

/// The static-block analysis fields (`aero.a1.CL`, NLP variables) are listed
/// apart from the design variables in solution.json, report.md and the
/// summary; the outputs in their declared units: S = 11.43 m² exactly (see
/// WING), shown as 123.031496 ft² (11.43 / 0.09290304, printed to 6 decimals).
#[test]
fn static_fields_are_not_design_variables() {
    let (_dir, out, stdout) = solve("units-wing", WING, &[]);
    let v = solution(&out);
    let design: Vec<&String> = v["design"].as_object().expect("design").keys().collect();
    assert_eq!(design, ["span"]);
    let fields: Vec<&String> = v["static_fields"]
        .as_object()
        .expect("static_fields")
        .keys()
        .collect();
    assert_eq!(fields, ["aero.a1.CL", "aero.w.area"]);
    let s = v["statics"]["aero.S"].as_f64().expect("aero.S");
    assert!(rel(s, 11.43) < 1e-12, "S = {s} m^2");
    assert_eq!(v["units"]["aero.S"]["display"]["unit"], "ft^2");
    assert_eq!(v["units"]["span"]["display"]["unit"], "ft");
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    let section = |title: &str| {
        report
            .split(&format!("## {title}\n"))
            .nth(1)
            .and_then(|r| r.split("\n## ").next())
            .unwrap_or_else(|| panic!("no section {title} in\n{report}"))
            .to_string()
    };
    let d = section("Design variables");
    assert!(d.contains("| `span` | 50.000000 | ft |"), "{d}");
    assert!(!d.contains("aero."), "{d}");
    assert!(section("Static-block outputs").contains("| `aero.S` | 123.031496 | ft^2 |"));
    let f = section("Static-block analysis fields");
    assert!(f.contains("`aero.a1.CL`") && f.contains("| `aero.w.area` | 11.430000 | m^2 |"));
    assert!(
        stdout.contains(
            "  span = 50.000000 ft\nstatic-block outputs:\n  aero.CL = 0.398704\n  aero.S = 123.031496 ft^2\nstatic-block analysis fields:\n  aero.a1.CL = 0.398704\n  aero.w.area = 11.430000 m^2\n"
        ),
        "{stdout}"
    );
}

/// A model reading timeseries.csv back (`guess csv(...)`, a `csv` table)
/// takes each column in the unit its header names: UNITS' h(t) in ft read
/// into a state declared in m is 304.8 m + 0.508 m/s · t (100 ft/min), which
/// linear interpolation reproduces at every node; with no iteration the
/// result is the guess, to 1e-8 relative (the guess's times are stretched to
/// the phase, and UNITS' duration is 2 min to the interior-point method's
/// tolerance, a few 1e-9 relative; ft against m would be a factor 3.28). A column of another dimension is
/// E201 and an unknown unit E202, each at the column's name.
#[test]
fn csv_columns_are_read_in_their_header_units() {
    let (dir, out, _) = solve("units-reread", UNITS, &[]);
    let csv = out.join("timeseries.csv");
    let model = |h_col: &str, unit: &str| {
        format!(
            "model reread
table h_ft(t [s]) [m] = csv(\"{csv}\", \"time [min]\", \"h [ft]\") using linear
phase p {{
    time t [s] initial 0 duration 120
    state h {unit} initial 304.8 in [0, 2000] guess csv(\"{csv}\", \"time [min]\", \"{h_col}\")
    state e [m*s] initial 0
    der h = 0.508 [m/s]
    der e = h - h_ft(t)
    transcription radau(segments = 5, order = 3)
}}
minimize final(p.e)
",
            csv = csv.display()
        )
    };
    let path = dir.join("reread.mdl");
    std::fs::write(&path, model("h [ft]", "[m]")).expect("written");
    let seeded = dir.join("seeded");
    let r = mdl()
        .arg("solve")
        .arg(&path)
        .args(["--quiet", "--solver", "max_iter=0", "--out"])
        .arg(&seeded)
        .output()
        .expect("runs");
    assert_eq!(
        r.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let v = solution(&seeded);
    let time = numbers(&v["phases"][0]["history"]["time"]);
    let h = numbers(&si_series(&v, "h")["values"]);
    for (t, h) in time.iter().zip(&h) {
        let want = 304.8 + 0.508 * t;
        assert!(rel(*h, want) < 1e-8, "h({t}) = {h} m, want {want}");
    }
    // The table of the same column: e' = h - h_ft(t) is 0 at every node, so
    // the final e of a solve is 0 (to the solver's tolerance, 1e-6 m s).
    let solved = dir.join("solved");
    let r = mdl()
        .arg("solve")
        .arg(&path)
        .args(["--quiet", "--out"])
        .arg(&solved)
        .output()
        .expect("runs");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let e = numbers(&si_series(&solution(&solved), "e")["values"]);
    assert!(e.iter().all(|x| x.abs() < 1e-6), "e = {e:?}");
    for (col, unit, code, says) in [
        (
            "h [ft]",
            "[K]",
            "E201",
            "the column `h [ft]` is in `ft` (m), where `K` is expected",
        ),
        (
            "h [furlong]",
            "[m]",
            "E202",
            "the column `h [furlong]` names no known unit",
        ),
    ] {
        std::fs::write(&path, model(col, unit)).expect("written");
        let r = mdl().arg("check").arg(&path).output().expect("runs");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{col} as {unit} was accepted");
        assert!(
            err.contains(&format!("[{code}] Error: {says}")),
            "{col}: {err}"
        );
        assert!(
            err.contains("reread.mdl:5:"),
            "{col}: not located on line 5: {err}"
        );
    }
}
