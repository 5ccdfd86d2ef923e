//! Sizes a model sets past the limits of `mdl::syntax::limits` (wing panels,
//! B-spline control points and orders, design vectors) are one located error, reported
//! before the mesh or the parameterisation is built; and an error that
//! makes something else fail is reported once, not again as what failed
//! after it (a failed `duration` is not a missing `time`, a failed wing
//! is not a missing `solve` equation).
//!
//! Reference: the error code and its location (line and column in the
//! generated text, and `file:line:col` in the rendered message).

use mdl::app::load_str;
use mdl::diagnostics::render::render;
use mdl::syntax::limits::{
    MAX_BSPLINE_ORDER, MAX_BSPLINE_POINTS, MAX_CHORDWISE_PANELS, MAX_PANELS, MAX_SPANWISE_PANELS,
};
use std::path::Path;

const FILE: &str = "limits.mdl";

/// The (code, line, column) of every diagnostic of checking `src`, with
/// the rendered messages, or nothing if it loads.
fn diagnostics(src: &str) -> (Vec<(&'static str, usize, usize)>, String) {
    match load_str(FILE, src, Path::new(".")) {
        Ok(_) => (vec![], String::new()),
        Err(f) => {
            let file = f.sources.files().next().expect("one file").1;
            let got = f
                .diagnostics
                .iter()
                .map(|d| {
                    let s = d.primary_span().expect("located");
                    let (l, c) = file.line_col(s.start as usize);
                    (d.code, l, c)
                })
                .collect();
            (got, render(&f.sources, &f.diagnostics, false))
        }
    }
}

/// The (line, column) of the first `pat` in `text`.
fn at(text: &str, pat: &str) -> (usize, usize) {
    let offset = text.find(pat).unwrap_or_else(|| panic!("no `{pat}`"));
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
    (line, col)
}

/// Asserts that `src` gives exactly one diagnostic, `code` at the first
/// `pat`, whose message contains `msg`.
fn expect_one(what: &str, src: &str, code: &str, pat: &str, msg: &str) {
    let (line, col) = at(src, pat);
    let (got, text) = diagnostics(src);
    assert_eq!(got, vec![(code, line, col)], "{what}: {text}");
    assert!(
        text.contains(&format!("{FILE}:{line}:{col}")),
        "{what}: {text}"
    );
    assert!(text.contains(msg), "{what}: {text}");
}

/// A wing with `mesh` and a chord `chord` on a static block with one analysis.
fn wing(chord: &str, mesh: &str) -> String {
    format!(
        "model limits\n\
         design c[5] [m] = 1 in [0.1, 2]\n\
         static aero {{\n\
         \x20   wing w {{\n\
         \x20       span = 20 [m]\n\
         \x20       chord = {chord}\n\
         \x20       mesh = {mesh}\n\
         \x20   }}\n\
         \x20   let a = vlm(w, alpha = 2 [deg])\n\
         \x20   output CL = a.CL\n\
         }}\n\
         minimize -aero.CL\n"
    )
}

const CHORD: &str = "bspline(c, knots = [0, 0, 0, 0, 0.5, 1, 1, 1, 1])";

#[test]
fn wing_panels_past_the_limits_are_e602_at_the_count() {
    let ok = wing(CHORD, "panels(spanwise = 20, chordwise = 2)");
    assert_eq!(diagnostics(&ok).0, vec![], "the baseline loads");
    for n in [MAX_SPANWISE_PANELS + 1, 1_000_000, 1_000_000_000] {
        let src = wing(CHORD, &format!("panels(spanwise = {n}, chordwise = 1)"));
        let limit = format!("more than the limit of {MAX_SPANWISE_PANELS}");
        expect_one("spanwise", &src, "E602", &n.to_string(), &limit);
    }
    for n in [MAX_CHORDWISE_PANELS + 1, 1_000_000] {
        let src = wing(CHORD, &format!("panels(spanwise = 2, chordwise = {n})"));
        let limit = format!("more than the limit of {MAX_CHORDWISE_PANELS}");
        expect_one("chordwise", &src, "E602", &n.to_string(), &limit);
    }
    let nc = MAX_PANELS / MAX_SPANWISE_PANELS + 1;
    let src = wing(
        CHORD,
        &format!("panels(spanwise = {MAX_SPANWISE_PANELS}, chordwise = {nc})"),
    );
    let limit = format!("more than the limit of {MAX_PANELS}");
    expect_one("total", &src, "E602", "panels(", &limit);
}

#[test]
fn wing_bsplines_past_the_limits_are_e602() {
    let n = MAX_BSPLINE_POINTS + 1;
    let src = wing(CHORD, "panels(spanwise = 20, chordwise = 2)")
        .replace("design c[5] [m] = 1", &format!("design c[{n}] [m] = 1"))
        .replace(CHORD, "bspline(c)");
    let limit = format!("more than the limit of {MAX_BSPLINE_POINTS}");
    expect_one("points", &src, "E602", "c)", &limit);
    let o = MAX_BSPLINE_ORDER + 1;
    let src = wing(&format!("bspline(c, order = {o})"), "panels(spanwise = 20)");
    let limit = format!("the highest order is {MAX_BSPLINE_ORDER}");
    expect_one("order", &src, "E602", &format!("{o})"), &limit);
}

/// A phase whose control is parameterised by `param`.
fn phase(time: &str, param: &str) -> String {
    format!(
        "model limits\n\
         phase p {{\n\
         \x20   time t [s] initial 0 {time}\n\
         \x20   state x [m] initial 0 final 1\n\
         \x20   control u [m/s] in [-10, 10] {param}\n\
         \x20   der x = u\n\
         \x20   transcription radau(segments = 10, order = 3)\n\
         }}\n\
         minimize p.duration\n"
    )
}

#[test]
fn control_bsplines_past_the_limits_and_order_zero_are_e412_at_the_argument() {
    let d = "duration in [0.1, 10]";
    let ok = phase(d, "bspline(points = 6, order = 4)");
    assert_eq!(diagnostics(&ok).0, vec![], "the baseline loads");
    for n in [MAX_BSPLINE_POINTS + 1, 1_000_000, 1_000_000_000] {
        let src = phase(d, &format!("bspline(points = {n}, order = 4)"));
        let limit = format!("more than the limit of {MAX_BSPLINE_POINTS}");
        expect_one("points", &src, "E412", &n.to_string(), &limit);
    }
    for o in [0, MAX_BSPLINE_ORDER + 1] {
        let src = phase(d, &format!("bspline(points = 30, order = {o})"));
        let limit = format!("the order must be from 1 to {MAX_BSPLINE_ORDER}");
        expect_one("order", &src, "E412", &format!("{o})"), &limit);
    }
}

#[test]
fn a_failed_duration_is_not_also_a_missing_time() {
    let src = phase("duration in [1, inf]", "");
    expect_one(
        "duration",
        &src,
        "E402",
        "in [1, inf]",
        "an unbounded free duration needs a `guess`",
    );
    let src = phase("duration in [-1, 1]", "");
    expect_one(
        "negative",
        &src,
        "E402",
        "in [-1, 1]",
        "a phase duration must be positive",
    );
}

#[test]
fn a_failed_wing_is_not_also_a_missing_solve_equation() {
    let src = wing(CHORD, "panels(spanwise = 0, chordwise = 2)").replace(
        "minimize -aero.CL\n",
        "phase p {\n\
             \x20   time t [s] initial 0 duration in [0.1, 10]\n\
             \x20   state x [m] initial 0 final 1\n\
             \x20   algebraic z in [-10, 10]\n\
             \x20   der x = z * 1 [m/s]\n\
             \x20   solve z from z = aero.CL\n\
             \x20   transcription radau(segments = 10, order = 3)\n\
             }\n\
             minimize p.duration\n",
    );
    expect_one(
        "spanwise = 0",
        &src,
        "E602",
        "0, chordwise",
        "the mesh needs at least one spanwise panel",
    );
}

#[test]
fn a_design_vector_past_the_limit_is_e104_at_the_size() {
    let n = mdl::syntax::limits::MAX_DESIGN_SIZE;
    let ok = format!("model limits\ndesign x[{n}] = 0 in [0, 1]\nminimize x[0]\n");
    assert_eq!(diagnostics(&ok).0, vec![], "at the limit it loads");
    for m in [n + 1, 100_000_000, 1_000_000_000] {
        let src = format!("model limits\ndesign x[{m}] = 0 in [0, 1]\nminimize x[0]\n");
        let limit = format!("a design vector of {m} elements is more than the limit of {n}");
        expect_one("design", &src, "E104", &m.to_string(), &limit);
    }
}
