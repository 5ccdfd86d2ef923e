//! Syntax errors: each input gives its stable code at the right line:col
//! (reference: the position of the offending text, counted by hand in the
//! input), all independent errors of a file are reported in one run, and the
//! rendered messages are snapshotted (insta) so that a change in what people
//! read is reviewed.

use mdl::diagnostics::render::{render, render_short};
use mdl::diagnostics::SourceMap;
use mdl::syntax::ast::Item;
use mdl::syntax::parse;

/// Parse `src`, check the (code, line, col) of every diagnostic, snapshot
/// the rendering, and return the number of items that parsed.
fn check(name: &str, src: &str, expected: &[(&str, usize, usize)]) -> Vec<Item> {
    let mut sm = SourceMap::new();
    let id = sm.add(format!("{name}.mdl"), src.to_string());
    let (file, diags) = parse(&sm, id);
    let got: Vec<(&str, usize, usize)> = diags
        .iter()
        .map(|d| {
            let s = d
                .primary_span()
                .expect("every syntax diagnostic has a primary span");
            let (l, c) = sm.file(id).line_col(s.start as usize);
            (d.code, l, c)
        })
        .collect();
    assert_eq!(
        got,
        expected,
        "diagnostics of {name}:\n{}",
        render(&sm, &diags, false)
    );
    insta::assert_snapshot!(name.to_string(), render(&sm, &diags, false));
    file.items
}

#[test]
fn unterminated_string() {
    check(
        "unterminated_string",
        "import \"lib/ptms.mdl\nconst a = 1\n",
        &[("E002", 1, 8)],
    );
}

#[test]
fn unterminated_block_comment() {
    // Everything after `/*` is inside the comment: one error, no cascade.
    check(
        "unterminated_comment",
        "const a = 1\n/* never closed\nconst b = 2\n",
        &[("E002", 2, 1)],
    );
}

#[test]
fn bad_numbers() {
    check("bad_number_dots", "const b = 1.2.3\n", &[("E003", 1, 11)]);
    check("bad_number_exponent", "let x = 1e + 2\n", &[("E003", 1, 9)]);
    check("bad_number_letters", "let x = 2m\n", &[("E003", 1, 9)]);
}

#[test]
fn missing_equals() {
    check("missing_equals", "const x 3\n", &[("E001", 1, 9)]);
}

#[test]
fn unbalanced_brackets() {
    check("unclosed_paren_eol", "let y = (1 + 2\n", &[("E006", 1, 9)]);
    // The `(` stays open into the next line, which starts a new item.
    check(
        "unclosed_paren_next_item",
        "let y = f(1, 2\nlet z = 3\n",
        &[("E006", 1, 10)],
    );
    check(
        "extra_close_paren",
        "let y = (1 + 2))\n",
        &[("E001", 1, 16)],
    );
    check("unclosed_unit", "param S [m^2 = 49.2\n", &[("E006", 1, 20)]);
}

#[test]
fn keyword_as_name() {
    check("keyword_const", "const in = 3\n", &[("E005", 1, 7)]);
    check(
        "keyword_state",
        "phase p {\n    state time [s]\n}\n",
        &[("E005", 2, 11)],
    );
}

#[test]
fn bad_units() {
    check(
        "bad_unit_trailing_div",
        "let z = 2 [m/]\n",
        &[("E004", 1, 14)],
    );
    check("bad_unit_power", "let z = 2 [m^x]\n", &[("E004", 1, 14)]);
    check("bad_unit_empty", "let z = 2 []\n", &[("E004", 1, 11)]);
    // Bounds written without `in` are read as a unit: the hint says so.
    check(
        "bounds_without_in",
        "design a = 1 [0, 1]\n",
        &[("E004", 1, 14)],
    );
}

#[test]
fn junk_tokens() {
    check("junk_dollar", "let w = 3 $ 4\n", &[("E001", 1, 11)]);
    check("junk_non_ascii", "let é = 2\n", &[("E001", 1, 5)]);
    check("junk_item", "stat x = 1\n", &[("E001", 1, 1)]);
}

#[test]
fn missing_closing_brace() {
    check(
        "missing_brace",
        "phase p {\n    der x = 1\n",
        &[("E006", 1, 9)],
    );
}

#[test]
fn attributes() {
    check(
        "attr_not_allowed",
        "phase p {\n    state q duration 5\n}\n",
        &[("E007", 2, 13)],
    );
    check(
        "attr_twice",
        "phase p {\n    state q [m] initial 1 initial 2\n}\n",
        &[("E008", 2, 27)],
    );
}

#[test]
fn comparisons_and_constraints() {
    check(
        "chained_comparison",
        "let k = a < b < c\n",
        &[("E009", 1, 15)],
    );
    check("ne_constraint", "constraint a != b\n", &[("E010", 1, 14)]);
    check(
        "mixed_chain",
        "constraint 0 <= a >= 1\n",
        &[("E010", 1, 14)],
    );
}

#[test]
fn bad_escape_and_depth() {
    check("bad_escape", "import \"a\\qb.mdl\"\n", &[("E012", 1, 10)]);
    let deep = format!("let x = {}1{}\n", "(".repeat(100), ")".repeat(100));
    check("too_deep", &deep, &[("E011", 1, 73)]);
}

#[test]
fn several_errors_in_one_file_are_all_reported() {
    let src = "\
model m
const a = 1.2.3
const b = 2
let c = (b +
design d [m] = 1 in [0, 1] ref
phase p {
    state x [m] initial 0
    der x = * 2
    control u in [0 1]
    der y = u
}
minimize p.duration
";
    let items = check(
        "several_errors",
        src,
        &[
            ("E003", 2, 11),
            ("E006", 4, 9),
            ("E001", 5, 31),
            ("E001", 8, 13),
            ("E001", 9, 21),
        ],
    );
    // The good items and entries are kept: model, const b, phase (2 entries), minimize.
    assert_eq!(items.len(), 4);
    let Item::Phase(p) = &items[2] else {
        panic!("expected the phase")
    };
    assert_eq!(p.entries.len(), 2);
}

#[test]
fn empty_file_is_fine() {
    assert!(check("empty", "", &[]).is_empty());
}

#[test]
fn short_rendering_is_one_line_each() {
    let mut sm = SourceMap::new();
    let id = sm.add("short.mdl", "const a = 1.2.3\nlet w = 3 $ 4\n".to_string());
    let (_, diags) = parse(&sm, id);
    assert_eq!(
        render_short(&sm, &diags),
        "short.mdl:1:11: error[E003]: bad number literal `1.2.3`\n\
         short.mdl:2:11: error[E001]: expected a unit like `[m/s]`, an operator or the end of the line, found `$`\n"
    );
}

#[test]
fn random_bytes_do_not_panic() {
    // A fixed pseudo-random byte sequence (xorshift), decoded lossily.
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let bytes: Vec<u8> = (0..4000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 56) as u8
        })
        .collect();
    let text = String::from_utf8_lossy(&bytes).into_owned();
    let mut sm = SourceMap::new();
    let id = sm.add("bytes.mdl", text);
    let (_, diags) = parse(&sm, id);
    assert!(!diags.is_empty());
    let _ = render(&sm, &diags, false);
}

#[test]
fn pathological_expressions_are_e011_not_a_stack_overflow() {
    // Each would nest the tree thousands deep; the limits (100 nested
    // sub-expressions, 64 chained `^`/prefix operators, 1000 operators) turn
    // them into one E011 each instead of overflowing the stack.
    let cases = [
        format!("let x = {}1\n", "-".repeat(20000)),
        format!("let x = {}1\n", "not ".repeat(20000)),
        format!("let x = 1{}\n", "^2".repeat(20000)),
        format!("let x = 1{}\n", "+2".repeat(50000)),
        format!(
            "let x = {}1{}\n",
            "if a then ".repeat(5000),
            " else 2".repeat(5000)
        ),
    ];
    for src in cases {
        let (_, d) = mdl::syntax::parse_text(&src, mdl::diagnostics::FileId(0));
        let codes: Vec<&str> = d.iter().map(|d| d.code).collect();
        assert_eq!(codes, ["E011"], "{}…", &src[..40]);
    }
    // Below the limits, the same shapes parse.
    let ok = format!(
        "let x = {}1\nlet y = 1{}\n",
        "-".repeat(60),
        "+2".repeat(900)
    );
    assert!(mdl::syntax::parse_text(&ok, mdl::diagnostics::FileId(0))
        .1
        .is_empty());
}

#[test]
fn bounds_without_in_on_a_state() {
    check(
        "bounds_without_in_state",
        "phase p {\n state h [m] [0, 1]\n}\n",
        &[("E001", 2, 14)],
    );
}

#[test]
fn errors_in_static_component_and_graph_blocks_are_all_reported() {
    let src = "\
static aero {
    wing w {
        span = 20 [m
    }
    let a1 = vlm(w, alpha = )
    output CLa = a1.CL_alpha
}
component c(A [m^2]) {
    vertex wall temperature
    edge e : wall -> = 1
    input q [W]
}
graph g in climb {
    p1 = c(A = 1
    connect p1.wall -> 
    external amb : temperature = 300 [K]
}
";
    let items = check(
        "block_errors",
        src,
        &[
            ("E006", 3, 19),
            ("E001", 5, 29),
            ("E001", 9, 17),
            ("E001", 10, 22),
            ("E006", 14, 11),
            ("E001", 15, 24),
        ],
    );
    let counts: Vec<usize> = items
        .iter()
        .map(|i| match i {
            Item::Static(s) => s.entries.len(),
            Item::Component(c) => c.entries.len(),
            Item::Graph(g) => g.entries.len(),
            _ => 99,
        })
        .collect();
    // The good entries survive: `output` in aero, `input` in c, `external` in g.
    assert_eq!(counts, [1, 1, 1]);
}

#[test]
fn colour_rendering_uses_ansi_escapes() {
    let mut sm = SourceMap::new();
    let id = sm.add("c.mdl", "const a = 1.2.3\n".to_string());
    let (_, diags) = parse(&sm, id);
    assert!(render(&sm, &diags, true).contains("\u{1b}["));
    assert!(!render(&sm, &diags, false).contains("\u{1b}["));
}

#[test]
fn missing_brace_before_the_next_item() {
    // The phase's `}` is missing; the objective after it is still parsed.
    let items = check(
        "missing_brace_next_item",
        "phase p {\n    der x = 1\nminimize p.duration\n",
        &[("E006", 1, 9)],
    );
    assert_eq!(items.len(), 2);
    assert!(matches!(&items[1], Item::Objective(_)));
}
