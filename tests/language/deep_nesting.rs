//! Deep but legal nesting never overflows the stack: every construct the
//! grammar nests, nested 10^5 deep, gives one located E011 (or E113 for
//! chains of functions and definitions), and a tree at the limits goes
//! through checking, lowering, the tape and a solve. Everything runs on a
//! thread with a 2 MiB stack (what a spawned thread and the test harness
//! give; the `mdl` binary's main thread has 8 MiB).
//!
//! Reference: the error code and its location (line and column of the
//! bracket, `if`, operator or unit factor that passes the limit, counted in
//! the generated text), and the limits of `mdl::syntax::limits`.

use mdl::app::load_str;
use mdl::diagnostics::render::render;
use mdl::syntax::limits::{MAX_CHAIN, MAX_NESTING, MAX_TREE_DEPTH};
use proptest::prelude::*;
use std::path::Path;

/// How deep each construct is nested.
const N: usize = 100_000;

/// Runs `f` on a thread with a 2 MiB stack.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("no panic")
}

/// The (code, line, column) of every diagnostic of checking `src`, or the
/// empty list if it loads.
fn diagnostics(src: String) -> Vec<(&'static str, usize, usize)> {
    on_small_stack(move || match load_str("deep.mdl", &src, Path::new(".")) {
        Ok(_) => vec![],
        Err(f) => {
            let file = f.sources.files().next().expect("one file").1;
            f.diagnostics
                .iter()
                .map(|d| {
                    let s = d.primary_span().expect("located");
                    let (l, c) = file.line_col(s.start as usize);
                    (d.code, l, c)
                })
                .collect()
        }
    })
}

/// The (line, column) of the byte `offset` of `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
    (line, col)
}

/// The offset of the `n`-th (1-based) occurrence of `pat` in `text`.
fn nth(text: &str, pat: &str, n: usize) -> usize {
    text.match_indices(pat)
        .nth(n - 1)
        .unwrap_or_else(|| panic!("fewer than {n} `{pat}`"))
        .0
}

/// Asserts that `src` gives exactly one diagnostic, `code` at `offset`.
fn expect_one(what: &str, src: String, code: &str, offset: usize) {
    let (line, col) = line_col(&src, offset);
    let got = diagnostics(src);
    assert_eq!(got, vec![(code, line, col)], "{what}");
}

const HEAD: &str = "model deep\nconst v = [1, 2]\n";

#[test]
fn brackets_and_ifs_past_the_nesting_limit_are_e011_at_the_first_level_too_many() {
    let k = MAX_NESTING + 1;
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "if/else-if chain",
            format!("const x = {}0\n", "if 1 < 2 then 1 else ".repeat(N)),
            "if ",
        ),
        (
            "if/else-if chain over lines",
            format!("const x = 0 + {}0\n", "if 1 < 2 then 1\n  else ".repeat(N)),
            "if ",
        ),
        (
            "if in the condition",
            format!(
                "const x = {}1{}\n",
                "if ".repeat(N),
                " then 1 else 2".repeat(N)
            ),
            "if ",
        ),
        (
            "if in the then branch",
            format!(
                "const x = {}1{}\n",
                "if 1 < 2 then ".repeat(N),
                " else 2".repeat(N)
            ),
            "if ",
        ),
        (
            "parentheses",
            format!("const x = {}1{}\n", "(".repeat(N), ")".repeat(N)),
            "(",
        ),
        (
            "nested calls",
            format!("const x = {}1{}\n", "sin(".repeat(N), ")".repeat(N)),
            "(",
        ),
        (
            "nested vectors",
            format!("const x = {}1{}\n", "[".repeat(N), "]".repeat(N)),
            "[",
        ),
        (
            "index inside index",
            format!("const x = {}0{}\n", "v[".repeat(N), "]".repeat(N)),
            "[",
        ),
        (
            "parentheses in a unit",
            format!("const x = 1 [{}m{}]\n", "(".repeat(N), ")".repeat(N)),
            "(",
        ),
    ];
    for (what, body, pat) in cases {
        let src = format!("{HEAD}{body}");
        // The brackets of `HEAD` are closed; count from the body.
        let start = HEAD.len();
        // The unit's own `[` is the first level.
        let n = if what == "parentheses in a unit" {
            k - 1
        } else {
            k
        };
        let at = start + nth(&src[start..], pat, n);
        expect_one(what, src, "E011", at);
    }
}

#[test]
fn chains_past_the_tree_depth_are_e011_at_the_operator_that_passes_it() {
    let d = MAX_TREE_DEPTH as usize;
    let cases: Vec<(&str, String, &str, usize)> = vec![
        ("sum", format!("const x = 1{}\n", " + 1".repeat(N)), "+", d),
        (
            "product",
            format!("const x = 1{}\n", " * 1".repeat(N)),
            "*",
            d,
        ),
        (
            "conjunction",
            format!("const x = 1{}\n", " and 1".repeat(N)),
            "and",
            d,
        ),
        (
            "sum over lines",
            format!("const x = 1{}\n", " +\n 1".repeat(N)),
            "+",
            d,
        ),
        (
            "index chain",
            format!("const x = v{}\n", "[0]".repeat(N)),
            "[",
            d,
        ),
        (
            "unit factors",
            format!("const x = 1 [m{}]\n", "*m".repeat(N)),
            "*m",
            d,
        ),
        (
            "unit quotients",
            format!("const x = 1 [m{}]\n", "/s".repeat(N)),
            "/s",
            d,
        ),
    ];
    for (what, body, pat, n) in cases {
        let src = format!("{HEAD}{body}");
        let start = HEAD.len();
        let mut at = start + nth(&src[start..], pat, n);
        if pat.starts_with(['*', '/']) && what.starts_with("unit") {
            // The factor after the operator is pointed at.
            at += 1;
        }
        expect_one(what, src, "E011", at);
    }
}

#[test]
fn prefix_and_power_runs_past_the_chain_limit_are_e011_at_the_expression() {
    const { assert!(MAX_CHAIN < N) };
    let cases = [
        ("unary minus", format!("const x = {}1\n", "-".repeat(N))),
        ("not", format!("const x = {}1\n", "not ".repeat(N))),
        ("powers", format!("const x = 2{}\n", " ^ 1".repeat(N))),
    ];
    for (what, body) in cases {
        let src = format!("{HEAD}{body}");
        let at = HEAD.len() + "const x = ".len();
        expect_one(what, src, "E011", at);
    }
}

/// Asserts that `got` is one E113 and that it points at a use of a name
/// starting with `used` (a call of the next function, a use of the next definition).
fn assert_e113_on_a_use(what: &str, src: &str, got: &[(&str, usize, usize)], used: &str) {
    assert_eq!(got.len(), 1, "{what}: one diagnostic: {got:?}");
    let (code, line, col) = got[0];
    assert_eq!(code, "E113", "{what}");
    let text = src.lines().nth(line - 1).expect("line exists");
    assert!(
        text[col - 1..].starts_with(used),
        "{what}: points at a use of `{used}…`: {text} (col {col})"
    );
}

#[test]
fn chains_of_functions_and_definitions_past_the_lowering_budget_are_e113() {
    // Three times the budget (a chain of 10^5 definitions takes the checker
    // long for reasons unrelated to depth).
    let m = 3 * MAX_TREE_DEPTH as usize;
    let fns = format!(
        "fn f0(x) = x\n{}const z = f{}(1)\n",
        (1..m)
            .map(|i| format!("fn f{i}(x) = f{}(x) + 1\n", i - 1))
            .collect::<String>(),
        m - 1
    );
    let got = diagnostics(fns.clone());
    assert_e113_on_a_use("fn chain", &fns, &got, "f");
    // Each definition uses the next one, so lowering the first nests
    // through all of them.
    for kw in ["const", "let"] {
        let src = format!(
            "const p = 1\n{}{kw} c{m} = p\n",
            (0..m)
                .map(|i| format!("{kw} c{i} = c{} + p\n", i + 1))
                .collect::<String>()
        );
        let got = diagnostics(src.clone());
        assert_e113_on_a_use(kw, &src, &got, "c");
    }
}

#[test]
fn chains_of_definitions_in_order_are_legal() {
    // Each definition uses the one before, which is lowered already.
    let m = 3 * MAX_TREE_DEPTH as usize;
    let src = format!(
        "param p = 1\nlet c0 = p\n{}",
        (1..m)
            .map(|i| format!("let c{i} = c{} + p\n", i - 1))
            .collect::<String>()
    );
    assert_eq!(diagnostics(src), vec![]);
}

/// A one-phase model whose right-hand side carries `extra` (dimensionless,
/// in terms of the state `x` [m]).
fn phase_model(defs: &str, extra: &str) -> String {
    format!(
        "model deep\n{defs}phase p {{\n  time t [s] initial 0 duration in [0.5, 10] guess 1\n  state x [m] initial 0 final 1\n  control u [m/s] in [-2, 2] guess 1\n  der x = u + 1e-12 [m/s] * ({extra})\n  transcription radau(segments = 2, order = 3)\n}}\nminimize p.duration\n"
    )
}

#[test]
fn trees_at_the_limits_go_through_check_tape_and_solve() {
    let d = MAX_TREE_DEPTH as usize;
    // A sum just below the tree depth, nested in brackets and `if`s up to
    // the nesting limit (each level adding to the depth of the tree).
    let sum = format!(
        "x/(1 [m]){}",
        " + x/(1 [m])".repeat(d / 2 - 4 * MAX_NESTING)
    );
    let mut nested = sum;
    for k in 0..(MAX_NESTING / 2 - 2) {
        nested = if k % 2 == 0 {
            format!("({nested})")
        } else {
            format!("if x < 0 [m] then 0 else {nested}")
        };
    }
    // A chain of functions just below the lowering budget (each level is a
    // call and an addition).
    let chain = 900;
    let fns = format!(
        "fn g0(y) = y\n{}",
        (1..chain)
            .map(|i| format!("fn g{i}(y) = g{}(y) + y\n", i - 1))
            .collect::<String>()
    );
    for (what, defs, extra) in [
        ("deep sum", String::new(), nested),
        ("function chain", fns, format!("g{}(x/(1 [m]))", chain - 1)),
    ] {
        let src = phase_model(&defs, &extra);
        let status = on_small_stack(move || {
            let m = match mdl::api::Interpreter::from_str("deep.mdl", &src, ".") {
                Ok(m) => m,
                Err(e) => return format!("load error: {e}"),
            };
            match m.solve(&Default::default()) {
                Ok(o) => format!("{:?}", o.solution.status),
                Err(e) => format!("solve error: {e}"),
            }
        });
        assert_eq!(status, "Solved", "{what}");
    }
}

/// An expression built from `steps` (each a choice of how to wrap or widen
/// the expression so far): parentheses, unary minus, `if`, sums, products,
/// calls, powers, indexes of vectors, `and`/`or`, doubling.
fn grown(steps: &[u8]) -> String {
    let mut e = String::from("x");
    for &s in steps {
        e = match s % 10 {
            0 => format!("({e})"),
            1 => format!("-{e}"),
            2 => format!("if x < 1 then {e} else 1"),
            3 => format!("{e} + x"),
            4 => format!("x * {e}"),
            5 => format!("sin({e})"),
            6 => format!("{e}^2"),
            7 => format!("[{e}, 1][0]"),
            8 => format!("{e} > 0 or x < 1"),
            // Widen: the same expression twice (kept to a bounded length).
            _ if e.len() < 20_000 => format!("{e} + {e}"),
            _ => format!("{e} - x"),
        };
    }
    e
}

fn no_panic_located(e: String) -> Result<(), TestCaseError> {
    let src = format!("param x = 0.5\nconst y = 1\nlet z = {e}\nconstraint z <= 10\n");
    let outcome = on_small_stack(move || {
        std::panic::catch_unwind(|| match load_str("p.mdl", &src, Path::new(".")) {
            Ok(_) => Ok(()),
            Err(f) => {
                for d in &f.diagnostics {
                    if d.primary_span().is_none() || d.code == "E000" {
                        return Err(render(&f.sources, &f.diagnostics, false));
                    }
                }
                Ok(())
            }
        })
        .map_err(|_| "panic".to_string())
        .and_then(|r| r)
    });
    prop_assert!(outcome.is_ok(), "{:?}", outcome);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn deep_and_wide_expressions_load_or_give_a_located_error(
        steps in prop::collection::vec(any::<u8>(), 0..3000)
    ) {
        no_panic_located(grown(&steps))?;
    }
}
