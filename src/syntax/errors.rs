//! Translation of pest errors into diagnostics a person can read.
//!
//! pest reports the rules (and literal tokens) it tried at the furthest
//! position it reached; they are mapped to words (`an expression`, `a unit
//! like [m/s]`, `` `=` ``) and classified into the stable codes of
//! [`super::codes`]: E001 unexpected token, E005 keyword used as a name,
//! E006 unclosed bracket.

use super::keywords::KEYWORDS;
use super::lex;
use super::parser::{Cx, Rule};
use crate::diagnostics::{Diagnostic, Span};
use pest::error::{Error, ErrorVariant, InputLocation};

/// What is expected, in words; `None` for rules not worth naming.
fn describe(r: Rule) -> Option<&'static str> {
    use Rule::*;
    Some(match r {
        ident | path | sized_name => "a name",
        expr | arith | quantity | number | inf | string | if_expr | call | kw_callee | paren
        | vector | neg | not => "an expression",
        unit => "a unit like `[m/s]`",
        add | sub | mul | div | pow | le | ge | eq | ne | lt | gt | and | or | field | index => {
            "an operator"
        }
        bounds => "bounds `[lo, hi]`",
        integer => "an integer",
        setting => "a setting `name = value`",
        arg => "an argument",
        initial_attr | final_attr | duration_attr | bounds_attr | guess_attr | ref_attr
        | defect_ref_attr | control_param => {
            "an attribute (`initial`, `final`, `in`, `guess`, `ref`, …)"
        }
        capacitance_attr | vertex_initial => "a vertex attribute (`capacitance`, `initial`, `in`)",
        model_item | import_item | const_item | design_item | fn_item | partial_item
        | table_item | solver_item | link_item | objective_item | constraint_item => {
            "an item (`const`, `param`, `design`, `let`, `fn`, `table`, `phase`, `minimize`, …)"
        }
        time_decl | state_decl | control_decl | algebraic_decl | der_eq | solve_eq | path_con
        | boundary_con | transcription => {
            "a phase entry (`state`, `control`, `der`, `path`, `initial`, `final`, …)"
        }
        param_decl | let_decl | output_decl => "an entry (`let`, `param`, `output`, …)",
        object_def => "an object definition like `wing w { … }`",
        input_decl | vertex_decl | port_decl | edge_decl => {
            "a component entry (`input`, `vertex`, `port`, `edge`, …)"
        }
        instance | connect_decl | external_decl | source_decl => {
            "a graph entry (`name = component(…)`, `connect`, `external`, `source`)"
        }
        table_arg | fn_param | comp_param => "a parameter name",
        csv_source | csv2d_source | data_source => {
            "a table source (`csv(…)`, `csv2d(…)`, `data(…)`)"
        }
        free | free_range | range_spec => "`free` or `in [lo, hi]`",
        extrapolate => "`extrapolate`",
        minimize => "`minimize`",
        maximize => "`maximize`",
        at_initial => "`initial`",
        at_final => "`final`",
        bspline => "`bspline`",
        nodes => "`nodes`",
        EOI => "the end of the line",
        kw_model => "`model`",
        kw_import => "`import`",
        kw_as => "`as`",
        kw_using => "`using`",
        kw_from => "`from`",
        kw_to => "`to`",
        kw_in => "`in`",
        kw_then => "`then`",
        kw_else => "`else`",
        kw_d => "`d`",
        kw_capacitance => "`capacitance`",
        _ => return None,
    })
}

/// A keyword that starts an item or entry, described by the context.
fn describe_start(r: Rule, ctx: &str) -> Option<&'static str> {
    use Rule::*;
    let starts = matches!(
        r,
        kw_model
            | kw_import
            | kw_const
            | kw_param
            | kw_design
            | kw_let
            | kw_fn
            | kw_partial
            | kw_table
            | kw_solver
            | kw_link
            | minimize
            | maximize
            | kw_constraint
            | kw_time
            | kw_state
            | kw_control
            | kw_algebraic
            | kw_der
            | kw_solve
            | kw_path
            | at_initial
            | at_final
            | kw_output
            | kw_transcription
            | kw_input
            | kw_vertex
            | kw_port
            | kw_edge
            | kw_connect
            | kw_external
            | kw_source
            | object_def
            | instance
            | item_line
            | phase_entry_line
            | static_entry_line
            | component_entry_line
            | graph_entry_line
    );
    if !starts {
        return None;
    }
    Some(match ctx {
        "phase" => "a phase entry (`state`, `control`, `der`, `path`, `initial`, `final`, …)",
        "static block" => {
            "a static entry (`let`, `param`, `constraint`, `output` or `KIND NAME { … }`)"
        }
        "component" => {
            "a component entry (`input`, `vertex`, `port`, `edge`, `output`, `let`, `param`)"
        }
        "graph" => "a graph entry (`NAME = COMPONENT(…)`, `connect`, `external`, `source`, `let`)",
        _ => "an item (`const`, `param`, `design`, `let`, `fn`, `table`, `phase`, `minimize`, …)",
    })
}

/// A literal token of the grammar, in words.
fn describe_token(t: &str) -> String {
    match t {
        "\n" | "\r\n" | ";" => "the end of the line".into(),
        "=" => "`=`".into(),
        t => format!("`{t}`"),
    }
}

/// What the text at `at` is, for "found …".
fn found_at(text: &str, at: usize) -> (String, usize) {
    if at >= text.len() {
        return ("the end of the file".into(), 0);
    }
    let rest = &text[at..];
    if rest.starts_with('\n') || rest.starts_with("\r\n") {
        return ("the end of the line".into(), 0);
    }
    let w = lex::word_at(text, at);
    if !w.is_empty() {
        // A number-like or word token.
        let mut end = at + w.len();
        let b = text.as_bytes();
        while end < b.len() && (b[end] == b'.' || b[end].is_ascii_alphanumeric() || b[end] == b'_')
        {
            end += 1;
        }
        return (format!("`{}`", &text[at..end]), end - at);
    }
    let c = rest.chars().next().unwrap_or(' ');
    for op in ["<=", ">=", "==", "!=", "->"] {
        if rest.starts_with(op) {
            return (format!("`{op}`"), 2);
        }
    }
    if c.is_ascii_graphic() {
        (format!("`{c}`"), 1)
    } else {
        (format!("`{c}` (U+{:04X})", c as u32), c.len_utf8())
    }
}

/// The closing bracket of an opening one.
fn closer(c: char) -> char {
    match c {
        '(' => ')',
        '[' => ']',
        _ => '}',
    }
}

/// Join descriptions as "a, b or c".
fn join_or(items: &[String]) -> String {
    match items {
        [] => "something else".into(),
        [a] => a.clone(),
        _ => format!(
            "{} or {}",
            items[..items.len() - 1].join(", "),
            items[items.len() - 1]
        ),
    }
}

/// Translate a pest error from parsing the slice at `base` (an entry or item
/// starting at `entry_start`) in context `ctx` (`item`, `phase`, …).
/// `None` when the error is a consequence of an already reported
/// unterminated string or comment.
pub(crate) fn translate(
    cx: &Cx<'_>,
    e: &Error<Rule>,
    base: usize,
    entry_start: usize,
    ctx: &str,
) -> Option<Diagnostic> {
    let rel = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    // pest places the error at the furthest rule it tried; a literal token
    // (`:`, `=`, `->`) tried further on is the better place, and then the
    // rules tried at the rule position no longer apply.
    // Only done when pest could say nothing better than "this entry": the
    // rule position is the entry's start and punctuation was tried later.
    let attempts = e.parse_attempts();
    let punct_later = attempts.as_ref().is_some_and(|a| {
        a.max_position > rel
            && a.expected_tokens().iter().any(|t| {
                let t = t.to_string();
                matches!(
                    t.as_str(),
                    ":" | "=" | "->" | "(" | ")" | "," | "[" | "]" | "{" | "}"
                )
            })
    });
    let token_pos = match (&attempts, rel == 0 && punct_later) {
        (Some(a), true) => a.max_position,
        _ => rel,
    };
    let at = (base + token_pos).min(cx.text.len());
    if cx.lex_issue_between(entry_start, at) {
        return None;
    }
    let positives: Vec<Rule> = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } if token_pos == rel => positives.clone(),
        _ => Vec::new(),
    };
    // The literal tokens tried at the error's place.
    let tokens: Vec<String> = match &attempts {
        Some(a) if a.max_position + base == at => {
            a.expected_tokens().iter().map(|t| t.to_string()).collect()
        }
        _ => Vec::new(),
    };
    let expected = expected_words(&positives, &tokens, ctx);
    let (found, len) = found_at(cx.text, at);
    let span = cx.span_at(at, at + len);
    let word = lex::word_at(cx.text, at);
    let wants_name = positives
        .iter()
        .any(|r| matches!(r, Rule::ident | Rule::path | Rule::sized_name));
    let open = lex::open_brackets(cx.text, entry_start, at);
    if let Some(d) = unclosed_before(cx, &open, at, word, span) {
        return Some(d);
    }

    // E005: a reserved word where a name is expected.
    if wants_name && KEYWORDS.contains(&word) {
        return Some(
            Diagnostic::error(
                "E005",
                format!("`{word}` is a reserved word and cannot be used as a name"),
            )
            .with_primary(span, "reserved word")
            .with_note(format!("expected {}", join_or(&expected)))
            .with_hint(format!("choose another name, e.g. `{word}_` or `{word}1`")),
        );
    }
    if let Some(d) = unclosed_here(cx, &open, at, (span, &found), &expected) {
        return Some(d);
    }
    Some(unexpected(
        cx,
        (entry_start, at),
        (span, &found),
        expected,
        ctx,
    ))
}

/// What pest expected (the rules `positives`, the literal `tokens`), in words, the main expectation first
/// (units, operators and the end of the line last), without whitespace,
/// comment starters and forms another entry already covers.
fn expected_words(positives: &[Rule], tokens: &[String], ctx: &str) -> Vec<String> {
    let mut expected: Vec<String> = Vec::new();
    let mut push = |s: String| {
        if !expected.contains(&s) {
            expected.push(s);
        }
    };
    for r in positives {
        if let Some(d) = describe_start(*r, ctx).or_else(|| describe(*r)) {
            push(d.to_string());
        }
    }
    for t in tokens {
        if let Some(d) = describe_expected_token(t) {
            push(d);
        }
    }
    // Whitespace and comment starters are never what is missing.
    expected.retain(|s| {
        !matches!(
            s.as_str(),
            "` `" | "`\t`" | "`\r`" | "`\u{feff}`" | "`//`" | "`/*`"
        )
    });
    expected.retain(|s| s != "`_`");
    if expected.iter().any(|s| s.starts_with("a unit")) {
        expected.retain(|s| s != "`[`");
    }
    if expected.iter().any(|s| s == "an operator") {
        // `(`, `[`, `.` after a name are postfix forms: covered by "an operator".
        expected.retain(|s| !matches!(s.as_str(), "`(`" | "`[`" | "`.`"));
    }
    expected.sort_by_key(|s| match s.as_str() {
        "an operator" => 2,
        "the end of the line" => 3,
        x if x.starts_with("a unit") => 1,
        _ => 0,
    });
    expected
}

/// A literal token pest tried, in words; `None` for those not worth naming
/// (character ranges, built-in rules, words inside named rules, implicit
/// whitespace and comments).
fn describe_expected_token(token: &str) -> Option<String> {
    // Character ranges (`0..9`) and built-in rules are not worth naming.
    let is_range = token.chars().count() == 4
        && token.chars().nth(1) == Some('.')
        && token.chars().nth(2) == Some('.');
    if token == "BUILTIN_RULE" || is_range {
        return None;
    }
    // Tokens inside named rules are already described.
    if token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && token.len() > 1 {
        return None;
    }
    if matches!(
        token,
        "+" | "-" | "*" | "/" | "^" | "<" | ">" | "<=" | ">=" | "==" | "!=" | "." | "e" | "E"
    ) {
        return Some("an operator".into());
    }
    // Implicit whitespace and comments are never what is missing.
    if matches!(token, " " | "\t" | "\r" | "\u{feff}" | "//" | "/*") {
        return None;
    }
    Some(describe_token(token))
}

/// E006: a bracket left open on an earlier line, so that the parse ran
/// into the next item or entry (or the end of the file).
fn unclosed_before(
    cx: &Cx<'_>,
    open: &[(usize, char)],
    at: usize,
    word: &str,
    span: Span,
) -> Option<Diagnostic> {
    let &(o, c) = open.last()?;
    let line_of = |x: usize| cx.text[..x.min(cx.text.len())].matches('\n').count();
    let next_starts = word.is_empty() && cx.text[at..].starts_with('}')
        || super::parser::ITEM_KEYWORDS.contains(&word)
        || super::parser::PHASE_KEYWORDS.contains(&word)
        || super::parser::COMPONENT_KEYWORDS.contains(&word)
        || ["connect", "external", "source"].contains(&word)
        || at >= cx.text.len();
    if line_of(o) >= line_of(at) || !next_starts {
        return None;
    }
    let where_ = if at >= cx.text.len() {
        format!("the file ends here, still inside `{c}`")
    } else {
        format!("the next entry starts here, still inside `{c}`")
    };
    let close = closer(c);
    Some(
        Diagnostic::error("E006", format!("unclosed `{c}`"))
            .with_primary(cx.span_at(o, o + 1), format!("this `{c}` is never closed"))
            .with_label(span, where_)
            .with_hint(format!("add `{close}` at the end of the expression")),
    )
}

/// The error is at the end of a line (or of the file).
fn at_line_end(text: &str, at: usize) -> bool {
    at >= text.len() || text[at..].starts_with('\n') || text[at..].starts_with("\r\n")
}

/// E006: a bracket still open at the end of the line or of the file where
/// the error is, or the unclosed `[` of a unit (the unit rule is atomic, so
/// pest reports its start).
fn unclosed_here(
    cx: &Cx<'_>,
    open: &[(usize, char)],
    at: usize,
    (span, found): (Span, &str),
    expected: &[String],
) -> Option<Diagnostic> {
    if let (true, Some(&(o, c))) = (at_line_end(cx.text, at), open.last()) {
        let close = closer(c);
        let d = Diagnostic::error("E006", format!("unclosed `{c}`"))
            .with_primary(span, format!("expected `{close}` before {found}"))
            .with_label(cx.span_at(o, o + 1), format!("this `{c}` is not closed"))
            .with_note(format!("expected {}", join_or(expected)));
        let d = d.with_hint(format!(
            "add `{close}`; a line break inside brackets is allowed only after an operator or `,`"
        ));
        return Some(d);
    }
    if cx.text[at..].starts_with('[') && expected.iter().any(|s| s.starts_with("a unit")) {
        let eol = at + cx.text[at..].find('\n').unwrap_or(cx.text.len() - at);
        if !cx.text[at..eol].contains(']') {
            return Some(
                Diagnostic::error("E006", "unclosed `[`")
                    .with_primary(
                        cx.span_at(eol, eol),
                        "expected `]` before the end of the line",
                    )
                    .with_label(cx.span_at(at, at + 1), "this `[` is not closed")
                    .with_hint("close the unit with `]`, as in `[m/s]`"),
            );
        }
    }
    None
}

/// E001: an unexpected token, with what was expected (in the message when
/// there are few expectations, in a note otherwise) and a hint where one
/// is known.
fn unexpected(
    cx: &Cx<'_>,
    (entry_start, at): (usize, usize),
    (span, found): (Span, &str),
    mut expected: Vec<String>,
    ctx: &str,
) -> Diagnostic {
    let at_line_end = at_line_end(cx.text, at);
    if at_line_end || !lex::open_brackets(cx.text, entry_start, at).is_empty() {
        // The line does end here / cannot end inside brackets.
        expected.retain(|s| s != "the end of the line");
    }
    if expected.iter().any(|s| s == "an expression") {
        // What is missing is an operand; operators and strings are implied.
        expected.retain(|s| s != "an operator" && s != "`\"`" && s != "the end of the line");
    }
    let label = if at_line_end {
        "the line ends here".to_string()
    } else {
        format!("unexpected {found}")
    };
    let message = if expected.is_empty() {
        format!("unexpected {found}")
    } else if expected.len() <= 3 || at_line_end {
        format!("expected {}, found {found}", join_or(&expected))
    } else {
        format!("unexpected {found}")
    };
    let mut d = Diagnostic::error("E001", message).with_primary(span, label);
    if expected.len() > 3 && !at_line_end {
        d = d.with_note(format!("expected one of: {}", join_or(&expected)));
    }
    if let Some(h) = hint(cx.text, at, &expected, ctx) {
        d = d.with_hint(h);
    }
    d
}

/// A hint for a common mistake, where one is known.
fn hint(text: &str, at: usize, expected: &[String], ctx: &str) -> Option<String> {
    let rest = &text[at.min(text.len())..];
    let has = |s: &str| expected.iter().any(|e| e == s);
    if rest.starts_with('[') && has("`in`") {
        return Some("did you forget `in` before the bounds?".into());
    }
    if rest.starts_with('[') && expected.iter().any(|e| e.starts_with("an attribute")) {
        return Some("did you forget `in` before the bounds?".into());
    }
    if rest.starts_with('=') && !rest.starts_with("==") && has("an operator") && !has("`=`") {
        return Some(
            "to compare, use `==`; `=` only follows a declared name or a constraint's left side"
                .into(),
        );
    }
    if has("`=`") && !rest.starts_with('=') {
        return Some("did you forget `=`?".into());
    }
    if rest.chars().next().is_some_and(|c| !c.is_ascii()) {
        return Some("names and operators use ASCII characters only (letters, digits, `_`)".into());
    }
    if rest.starts_with(':') && rest[1..].starts_with('=') {
        return Some("write `=`, not `:=`".into());
    }
    if rest.starts_with('}') && ctx == "item" {
        return Some("this `}` has no matching `{`".into());
    }
    if rest.starts_with('{') && has("the end of the line") {
        return Some("a block (`phase`, `static`, `component`, `graph`, `solver`) must start with its keyword".into());
    }
    let w = lex::word_at(text, at);
    if ctx == "phase" && !w.is_empty() && expected.iter().any(|e| e.starts_with("a phase entry")) {
        return Some(format!(
            "`{w}` does not start a phase entry; did you mean `let {w} = …`?"
        ));
    }
    if ctx == "item" && !w.is_empty() && expected.iter().any(|e| e.starts_with("an item")) {
        return Some(format!(
            "`{w}` does not start an item; did you mean `let {w} = …` or `param {w} = …`?"
        ));
    }
    None
}
