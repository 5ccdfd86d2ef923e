//! Expressions, names, literals, bounds, arguments and constraints:
//! pest pairs → AST.
//!
//! Operator precedence is resolved with pest's Pratt parser (Pratt 1973,
//! "Top down operator precedence"); the table, lowest first, is that of
//! docs/language.md: `or`; `and`; `not`; comparisons; `+ -`; `* /`; unary
//! `-`; `^` (right-associative); postfix field and index. `if … then … else`
//! is a primary whose `else` branch extends as far as it can, which gives it
//! the lowest precedence.

use super::ast::*;
use super::keywords::is_noise;
use super::parser::{Cx, MdlParser, Rule};
use crate::diagnostics::Diagnostic;
use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};
use pest::Parser;

use super::limits::{MAX_CHAIN, MAX_NESTING, MAX_TREE_DEPTH};

/// The Pratt table.
pub(crate) fn pratt() -> PrattParser<Rule> {
    PrattParser::new()
        .op(Op::infix(Rule::or, Assoc::Left))
        .op(Op::infix(Rule::and, Assoc::Left))
        .op(Op::prefix(Rule::not))
        .op(Op::infix(Rule::lt, Assoc::Left)
            | Op::infix(Rule::le, Assoc::Left)
            | Op::infix(Rule::gt, Assoc::Left)
            | Op::infix(Rule::ge, Assoc::Left)
            | Op::infix(Rule::eq, Assoc::Left)
            | Op::infix(Rule::ne, Assoc::Left))
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
        .op(Op::prefix(Rule::neg))
        .op(Op::infix(Rule::pow, Assoc::Right))
        .op(Op::postfix(Rule::field) | Op::postfix(Rule::index))
}

/// The meaningful children of a pair (keyword tokens dropped).
pub(crate) fn kids<'t>(p: Pair<'t, Rule>) -> Vec<Pair<'t, Rule>> {
    p.into_inner().filter(|c| !is_noise(c.as_rule())).collect()
}

/// An operand during Pratt parsing: the expression and whether it was
/// written in parentheses (to tell `(a < b) < c` from `a < b < c`).
struct Ex {
    e: Expr,
    paren: bool,
    /// Depth of the tree `e` (a leaf is 1), kept at most [`MAX_TREE_DEPTH`].
    depth: u32,
}

/// Validate a lenient number token: `12`, `0.5`, `.5`, `5.`, `1e-3`, `2.5E+4`.
/// Returns `None` for anything else (`1.2.3`, `1e`, `12ab`).
pub(crate) fn parse_number(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let st = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - st
    };
    let int = digits(&mut i);
    let mut frac = 0;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        frac = digits(&mut i);
    }
    if int == 0 && frac == 0 {
        return None;
    }
    let mant_end = i;
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return None;
        }
    }
    if i != b.len() {
        return None;
    }
    // Normalise `.5` and `5.` for Rust's float parser.
    let mut norm = String::with_capacity(s.len() + 2);
    if int == 0 {
        norm.push('0');
    }
    norm.push_str(&s[..mant_end]);
    if frac == 0 && s[..mant_end].ends_with('.') {
        norm.push('0');
    }
    norm.push_str(&s[mant_end..]);
    norm.parse::<f64>().ok()
}

/// Why a number token is bad, as a hint.
fn number_hint(s: &str) -> String {
    if s.matches('.').count() > 1 {
        "a number has at most one decimal point".into()
    } else if s.ends_with(['e', 'E', '+', '-']) {
        "an exponent needs digits, as in `1e-3`".into()
    } else if let Some(pos) = s.find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E') {
        let (num, rest) = s.split_at(pos);
        format!("a number cannot run into a name; for a quantity write `{num} [{rest}]`")
    } else {
        "numbers look like `12`, `0.5`, `.5`, `1e-3`, `2.5E+4`".into()
    }
}

impl<'t> Cx<'t> {
    // ident = @{ !keyword ~ (ASCII_ALPHA | "_") ~ ident_char* }
    pub(crate) fn ident(&self, p: Pair<'t, Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(&p),
        }
    }

    // path = ${ ident ~ ("." ~ ident)* }   (also kw_callee, one segment)
    pub(crate) fn path(&self, p: Pair<'t, Rule>) -> Path {
        let span = self.span(&p);
        let segments = match p.as_rule() {
            Rule::path => p.into_inner().map(|i| self.ident(i)).collect(),
            _ => vec![self.ident(p)],
        };
        Path { segments, span }
    }

    // string = ${ "\"" ~ string_inner ~ "\"" }
    pub(crate) fn string(&self, p: Pair<'t, Rule>) -> StrLit {
        let span = self.span(&p);
        let inner = p.into_inner().next().map_or("", |i| i.as_str());
        let mut value = String::with_capacity(inner.len());
        let mut chars = inner.char_indices();
        while let Some((i, c)) = chars.next() {
            if c != '\\' {
                value.push(c);
                continue;
            }
            match chars.next() {
                Some((_, '"')) => value.push('"'),
                Some((_, '\\')) => value.push('\\'),
                Some((_, 'n')) => value.push('\n'),
                Some((_, 't')) => value.push('\t'),
                other => {
                    let at = span.start as usize + 1 + i;
                    let len = 1 + other.map_or(0, |(_, c)| c.len_utf8());
                    self.report(
                        Diagnostic::error("E012", "unknown escape sequence in string")
                            .with_primary(self.span_at(at, at + len), "not a known escape")
                            .with_hint("the escapes are `\\\"`, `\\\\`, `\\n`, `\\t`; write `\\\\` for a backslash"),
                    );
                }
            }
        }
        StrLit { value, span }
    }

    // number = @{ lenient number token }
    pub(crate) fn number(&self, p: &Pair<'t, Rule>) -> f64 {
        let s = p.as_str();
        match parse_number(s) {
            Some(v) if v.is_finite() => v,
            Some(_) => {
                self.report(
                    Diagnostic::error("E003", format!("number `{s}` is out of range"))
                        .with_primary(self.span(p), "too large for a 64-bit float")
                        .with_hint("use `inf` for infinity"),
                );
                f64::NAN
            }
            None => {
                self.report(
                    Diagnostic::error("E003", format!("bad number literal `{s}`"))
                        .with_primary(self.span(p), "not a number")
                        .with_hint(number_hint(s)),
                );
                f64::NAN
            }
        }
    }

    // integer = @{ ASCII_DIGIT+ }
    pub(crate) fn integer_expr(&self, p: Pair<'t, Rule>) -> Expr {
        let span = self.span(&p);
        let v = self.number(&p);
        Expr {
            kind: ExprKind::Number(v),
            span,
        }
    }

    /// An `expr` or `arith` pair → expression.
    pub(crate) fn expr(&self, p: Pair<'t, Rule>) -> Expr {
        self.pratt_expr(p).e
    }

    fn pratt_expr(&self, p: Pair<'t, Rule>) -> Ex {
        // Guard the stack: pest's Pratt parser recurses once per prefix
        // operator and per right-associative `^`, so bound those runs before
        // it starts; the depth of the tree is bounded as it is built
        // (`deepen`), and the nesting of sub-expressions by the lexical scan.
        let depth = self.expr_depth.get();
        let (mut run, mut max_run, mut pows) = (0usize, 0usize, 0usize);
        for q in p.clone().into_inner() {
            match q.as_rule() {
                Rule::neg | Rule::not => {
                    run += 1;
                    max_run = max_run.max(run);
                }
                Rule::pow => {
                    pows += 1;
                    run = 0;
                }
                _ => run = 0,
            }
        }
        if depth as usize > MAX_NESTING || max_run > MAX_CHAIN || pows > MAX_CHAIN {
            let span = self.span(&p);
            self.too_deep(span);
            return self.placeholder(span);
        }
        self.expr_depth.set(depth + 1);
        let r = self.pratt_walk(p);
        self.expr_depth.set(depth);
        self.last_depth.set(r.depth);
        r
    }

    /// Report E011 (once per file).
    fn too_deep(&self, span: crate::diagnostics::Span) {
        if !self.complex_reported.replace(true) {
            self.report(
                Diagnostic::error("E011", "expression too deeply nested or too long")
                    .with_primary(span, "the limit is reached here")
                    .with_note(format!(
                        "limits: {MAX_NESTING} nested brackets and `if`s, {MAX_CHAIN} prefix operators in a row or `^` in one expression, a tree {MAX_TREE_DEPTH} levels deep (a chain of {MAX_TREE_DEPTH} operators, indexes or unit factors)"
                    ))
                    .with_hint("split the expression with `let`"),
            );
        }
    }

    /// The stand-in for an expression that was not built (an error is reported).
    fn placeholder(&self, span: crate::diagnostics::Span) -> Ex {
        Ex {
            e: Expr {
                kind: ExprKind::Number(f64::NAN),
                span,
            },
            paren: false,
            depth: 1,
        }
    }

    /// A new node over children `child_depth` deep, or (E011) a placeholder
    /// once the tree would pass [`MAX_TREE_DEPTH`]; `at` is where to point.
    fn deepen(&self, e: Expr, child_depth: u32, at: crate::diagnostics::Span) -> Ex {
        if child_depth >= MAX_TREE_DEPTH {
            self.too_deep(at);
            return self.placeholder(e.span);
        }
        Ex {
            e,
            paren: false,
            depth: child_depth + 1,
        }
    }

    /// `self.expr(p)` with the depth of its tree.
    fn expr_depth_of(&self, p: Pair<'t, Rule>) -> (Expr, u32) {
        let e = self.pratt_expr(p);
        (e.e, e.depth)
    }

    fn pratt_walk(&self, p: Pair<'t, Rule>) -> Ex {
        self.pratt
            .map_primary(|q| self.primary(q))
            .map_prefix(|op, rhs| {
                let op_span = self.span(&op);
                let uop = match op.as_rule() {
                    Rule::not => UnaryOp::Not,
                    _ => UnaryOp::Neg,
                };
                let span = op_span.to(rhs.e.span);
                let kind = ExprKind::Unary {
                    op: uop,
                    operand: Box::new(rhs.e),
                };
                self.deepen(Expr { kind, span }, rhs.depth, op_span)
            })
            .map_postfix(|lhs, op| {
                let op_span = self.span(&op);
                let span = lhs.e.span.to(op_span);
                let base = Box::new(lhs.e);
                let mut depth = lhs.depth;
                let kind = match op.as_rule() {
                    // field = ${ "." ~ ident }
                    Rule::field => match op.into_inner().next() {
                        Some(f) => ExprKind::Field {
                            base,
                            field: self.ident(f),
                        },
                        None => unreachable_pair(self, op_span),
                    },
                    // index = { "[" ~ expr ~ "]" }
                    _ => match op.into_inner().next() {
                        Some(i) => {
                            let (index, d) = self.expr_depth_of(i);
                            depth = depth.max(d);
                            ExprKind::Index {
                                base,
                                index: Box::new(index),
                            }
                        }
                        None => unreachable_pair(self, op_span),
                    },
                };
                self.deepen(Expr { kind, span }, depth, op_span)
            })
            .map_infix(|lhs, op, rhs| self.infix(lhs, op, rhs))
            .parse(p.into_inner())
    }

    fn infix(&self, lhs: Ex, op: Pair<'t, Rule>, rhs: Ex) -> Ex {
        let span = lhs.e.span.to(rhs.e.span);
        let op_span = self.span(&op);
        let cmp = match op.as_rule() {
            Rule::lt => Some(CmpOp::Lt),
            Rule::le => Some(CmpOp::Le),
            Rule::gt => Some(CmpOp::Gt),
            Rule::ge => Some(CmpOp::Ge),
            Rule::eq => Some(CmpOp::Eq),
            Rule::ne => Some(CmpOp::Ne),
            _ => None,
        };
        let kind = if let Some(cop) = cmp {
            let chained = |x: &Ex| !x.paren && matches!(x.e.kind, ExprKind::Compare { .. });
            if chained(&lhs) || chained(&rhs) {
                self.report(
                    Diagnostic::error("E009", "comparisons cannot be chained")
                        .with_primary(self.span(&op), "second comparison here")
                        .with_label(span, "in this expression")
                        .with_hint(
                            "write `a < b and b < c`; in a constraint, `lo <= e <= hi` is allowed",
                        ),
                );
            }
            ExprKind::Compare {
                op: cop,
                lhs: Box::new(lhs.e),
                rhs: Box::new(rhs.e),
            }
        } else {
            let bop = match op.as_rule() {
                Rule::add => BinOp::Add,
                Rule::sub => BinOp::Sub,
                Rule::mul => BinOp::Mul,
                Rule::div => BinOp::Div,
                Rule::pow => BinOp::Pow,
                Rule::and => BinOp::And,
                _ => BinOp::Or,
            };
            ExprKind::Binary {
                op: bop,
                lhs: Box::new(lhs.e),
                rhs: Box::new(rhs.e),
            }
        };
        let depth = lhs.depth.max(rhs.depth);
        self.deepen(Expr { kind, span }, depth, op_span)
    }

    fn primary(&self, p: Pair<'t, Rule>) -> Ex {
        let span = self.span(&p);
        let mut paren = false;
        // The depth of the deepest child (0 for a leaf).
        let mut depth = 0;
        let kind = match p.as_rule() {
            // quantity = { number ~ unit }
            Rule::quantity => {
                let mut it = p.into_inner();
                match (it.next(), it.next()) {
                    (Some(n), Some(u)) => ExprKind::Quantity {
                        value: self.number(&n),
                        unit: self.unit(u),
                    },
                    _ => {
                        return Ex {
                            e: Expr {
                                kind: unreachable_pair(self, span),
                                span,
                            },
                            paren,
                            depth: 1,
                        }
                    }
                }
            }
            // number = @{ … }
            Rule::number => ExprKind::Number(self.number(&p)),
            // inf = @{ "inf" }
            Rule::inf => ExprKind::Number(f64::INFINITY),
            // string = ${ "\"" ~ string_inner ~ "\"" }
            Rule::string => ExprKind::Str(self.string(p).value),
            // if_expr = { "if" ~ expr ~ "then" ~ expr ~ "else" ~ expr }
            Rule::if_expr => {
                let mut it = kids(p).into_iter().map(|q| {
                    let (e, d) = self.expr_depth_of(q);
                    depth = depth.max(d);
                    Box::new(e)
                });
                match (it.next(), it.next(), it.next()) {
                    (Some(cond), Some(then), Some(else_)) => ExprKind::If { cond, then, else_ },
                    _ => unreachable_pair(self, span),
                }
            }
            // call = { callee ~ "(" ~ args? ~ ")" }
            Rule::call => {
                let mut it = p.into_inner();
                match it.next() {
                    Some(c) => ExprKind::Call {
                        callee: self.path(c),
                        args: it
                            .map(|a| {
                                let a = self.arg(a);
                                depth = depth.max(self.last_depth.get());
                                a
                            })
                            .collect(),
                    },
                    None => unreachable_pair(self, span),
                }
            }
            // ident
            Rule::ident => ExprKind::Ident(self.ident(p)),
            // paren = { "(" ~ expr ~ ")" }
            Rule::paren => match p.into_inner().next() {
                Some(inner) => {
                    paren = true;
                    let (e, d) = self.expr_depth_of(inner);
                    // Parentheses add no node: the tree is the inner one.
                    return Ex {
                        e: Expr { kind: e.kind, span },
                        paren,
                        depth: d,
                    };
                }
                None => unreachable_pair(self, span),
            },
            // vector = { "[" ~ (expr ~ ("," ~ expr)*)? ~ "]" }
            Rule::vector => ExprKind::Vector(
                p.into_inner()
                    .map(|q| {
                        let (e, d) = self.expr_depth_of(q);
                        depth = depth.max(d);
                        e
                    })
                    .collect(),
            ),
            _ => unreachable_pair(self, span),
        };
        self.deepen(Expr { kind, span }, depth, span)
    }

    // arg = { (ident ~ "=")? ~ expr }
    pub(crate) fn arg(&self, p: Pair<'t, Rule>) -> Arg {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let first = it.next();
        let second = it.next();
        match (first, second) {
            (Some(name), Some(value)) => Arg {
                name: Some(self.ident(name)),
                value: self.expr(value),
                span,
            },
            (Some(value), None) => Arg {
                name: None,
                value: self.expr(value),
                span,
            },
            _ => Arg {
                name: None,
                value: Expr {
                    kind: unreachable_pair(self, span),
                    span,
                },
                span,
            },
        }
    }

    /// The `arg` pairs among `it`.
    pub(crate) fn args(&self, it: impl Iterator<Item = Pair<'t, Rule>>) -> Vec<Arg> {
        it.filter(|p| p.as_rule() == Rule::arg)
            .map(|p| self.arg(p))
            .collect()
    }

    // bounds = { "[" ~ expr ~ "," ~ expr ~ "]" }
    pub(crate) fn bounds(&self, p: Pair<'t, Rule>) -> Bounds {
        let span = self.span(&p);
        let mut it = p.into_inner();
        match (it.next(), it.next()) {
            (Some(lo), Some(hi)) => Bounds {
                lo: self.expr(lo),
                hi: self.expr(hi),
                span,
            },
            _ => {
                let e = Expr {
                    kind: unreachable_pair(self, span),
                    span,
                };
                Bounds {
                    lo: e.clone(),
                    hi: e,
                    span,
                }
            }
        }
    }

    // setting = { ident ~ "=" ~ expr }
    pub(crate) fn setting(&self, p: Pair<'t, Rule>) -> Setting {
        let span = self.span(&p);
        let mut it = p.into_inner();
        match (it.next(), it.next()) {
            (Some(k), Some(v)) => Setting {
                key: self.ident(k),
                value: self.expr(v),
                span,
            },
            _ => Setting {
                key: Ident {
                    name: String::new(),
                    span,
                },
                value: Expr {
                    kind: unreachable_pair(self, span),
                    span,
                },
                span,
            },
        }
    }

    // constraint_body = { arith ~ (cmp_op ~ arith ~ (cmp_op ~ arith)? | "in" ~ bounds | "=" ~ arith) }
    pub(crate) fn constraint(&self, p: Pair<'t, Rule>) -> Constraint {
        let span = self.span(&p);
        let parts = kids(p);
        let cmp_of = |q: &Pair<'t, Rule>| match q.as_rule() {
            Rule::lt => Some(CmpOp::Lt),
            Rule::le => Some(CmpOp::Le),
            Rule::gt => Some(CmpOp::Gt),
            Rule::ge => Some(CmpOp::Ge),
            Rule::eq => Some(CmpOp::Eq),
            Rule::ne => Some(CmpOp::Ne),
            _ => None,
        };
        let mut ops = Vec::new();
        let mut exprs = Vec::new();
        let mut bounds = None;
        for q in parts {
            if let Some(op) = cmp_of(&q) {
                ops.push((op, self.span(&q)));
            } else if q.as_rule() == Rule::bounds {
                bounds = Some(self.bounds(q));
            } else {
                exprs.push(self.expr(q));
            }
        }
        let ne_error = |at| {
            self.report(
                Diagnostic::error("E010", "`!=` cannot be a constraint")
                    .with_primary(at, "not a constraint operator")
                    .with_hint("constraints use `<=`, `>=`, `<`, `>`, `=` or `in [lo, hi]`"),
            )
        };
        let mut ex = exprs.into_iter();
        let kind = match (ex.next(), ex.next(), ex.next(), bounds, ops.as_slice()) {
            (Some(expr), None, None, Some(bounds), []) => ConstraintKind::In { expr, bounds },
            (Some(lhs), Some(rhs), None, None, []) => ConstraintKind::Compare {
                lhs,
                op: CmpOp::Eq,
                rhs,
            },
            (Some(lhs), Some(rhs), None, None, &[(op, at)]) => {
                if op == CmpOp::Ne {
                    ne_error(at);
                }
                ConstraintKind::Compare { lhs, op, rhs }
            }
            (Some(a), Some(b), Some(c), None, &[(op1, at1), (op2, at2)]) => {
                let up = |o| matches!(o, CmpOp::Le | CmpOp::Lt);
                let down = |o| matches!(o, CmpOp::Ge | CmpOp::Gt);
                let flip = |o| match o {
                    CmpOp::Ge => CmpOp::Le,
                    CmpOp::Gt => CmpOp::Lt,
                    o => o,
                };
                if up(op1) && up(op2) {
                    ConstraintKind::Chain {
                        lo: a,
                        lo_op: op1,
                        expr: b,
                        hi_op: op2,
                        hi: c,
                    }
                } else if down(op1) && down(op2) {
                    ConstraintKind::Chain {
                        lo: c,
                        lo_op: flip(op2),
                        expr: b,
                        hi_op: flip(op1),
                        hi: a,
                    }
                } else {
                    self.report(
                        Diagnostic::error("E010", "a chained constraint must go one way")
                            .with_primary(at1.to(at2), "these comparisons point different ways")
                            .with_hint("write `lo <= e <= hi` (or `hi >= e >= lo`)"),
                    );
                    ConstraintKind::Chain {
                        lo: a,
                        lo_op: op1,
                        expr: b,
                        hi_op: op2,
                        hi: c,
                    }
                }
            }
            _ => {
                let e = Expr {
                    kind: unreachable_pair(self, span),
                    span,
                };
                ConstraintKind::Compare {
                    lhs: e.clone(),
                    op: CmpOp::Eq,
                    rhs: e,
                }
            }
        };
        Constraint { kind, span }
    }

    // unit = ${ "[" ~ unit_text ~ "]" }, then unit_root = { SOI ~ unit_expr ~ EOI } on the text
    pub(crate) fn unit(&self, p: Pair<'t, Rule>) -> Unit {
        let span = self.span(&p);
        let one = Unit {
            kind: UnitKind::One,
            span,
        };
        let Some(text_pair) = p.into_inner().next() else {
            return one;
        };
        let text = text_pair.as_str();
        let off = self.base.get() + text_pair.as_span().start();
        if text.trim().is_empty() {
            self.report(
                Diagnostic::error("E004", "empty unit")
                    .with_primary(span, "no unit inside the brackets")
                    .with_hint("write `[1]` for a dimensionless quantity"),
            );
            return one;
        }
        if text.contains(',') {
            self.report(
                Diagnostic::error("E004", format!("`[{}]` is not a unit", text.trim()))
                    .with_primary(span, "read as a unit because it follows a number or a name")
                    .with_hint("did you forget `in` before the bounds?"),
            );
            return one;
        }
        match MdlParser::parse(Rule::unit_root, text) {
            Ok(mut pairs) => {
                let root = pairs
                    .next()
                    .and_then(|r| r.into_inner().find(|q| q.as_rule() == Rule::unit_expr));
                match root {
                    Some(e) => {
                        let (mut u, _) = self.unit_expr(e, off);
                        u.span = span;
                        u
                    }
                    None => one,
                }
            }
            Err(e) => {
                let at = match e.location {
                    pest::error::InputLocation::Pos(p) => p,
                    pest::error::InputLocation::Span((s, _)) => s,
                };
                let found = text[at.min(text.len())..].chars().next();
                let what = match found {
                    Some(c) => format!("unexpected `{c}` in unit"),
                    None => "unit ends too early".to_string(),
                };
                let at = off + at;
                let end = at + found.map_or(0, |c| c.len_utf8());
                self.report(
                    Diagnostic::error("E004", format!("bad unit `[{}]`", text.trim()))
                        .with_primary(self.span_at(at, end.max(at)), what)
                        .with_note("a unit is names like `m`, `kg`, `degC` combined with `*` (or a space), `/`, integer powers `^2` and parentheses, or `1`")
                        .with_hint("for example `[m/s^2]`, `[W/(m^2*K)]`, `[kg m]`, `[1]`"),
                );
                one
            }
        }
    }

    /// The span of a unit pair parsed from a unit text starting at `off`.
    fn unit_span(&self, p: &Pair<'t, Rule>, off: usize) -> crate::diagnostics::Span {
        let s = p.as_span();
        let trimmed = p.as_str().trim_end();
        self.span_at(off + s.start(), off + s.start() + trimmed.len())
    }

    // unit_expr = { unit_pow ~ ((unit_mul | unit_div)? ~ unit_pow)* }
    // Returns the unit and the depth of its tree, kept at most `MAX_TREE_DEPTH`
    // (E011 past it).
    fn unit_expr(&self, p: Pair<'t, Rule>, off: usize) -> (Unit, u32) {
        let mut acc: Option<(Unit, u32)> = None;
        let mut pending_div = false;
        for q in p.into_inner() {
            match q.as_rule() {
                Rule::unit_mul => pending_div = false,
                Rule::unit_div => pending_div = true,
                _ => {
                    let (u, du) = self.unit_pow(q, off);
                    acc = Some(match acc {
                        None => (u, du),
                        Some((a, da)) if da.max(du) >= MAX_TREE_DEPTH => {
                            self.too_deep(u.span);
                            (a, da)
                        }
                        Some((a, da)) => {
                            let span = a.span.to(u.span);
                            let kind = if pending_div {
                                UnitKind::Div(Box::new(a), Box::new(u))
                            } else {
                                UnitKind::Mul(Box::new(a), Box::new(u))
                            };
                            (Unit { kind, span }, da.max(du) + 1)
                        }
                    });
                    pending_div = false;
                }
            }
        }
        acc.unwrap_or((
            Unit {
                kind: UnitKind::One,
                span: self.span_at(off, off),
            },
            1,
        ))
    }

    // unit_pow = { unit_atom ~ ("^" ~ unit_int)? }
    fn unit_pow(&self, p: Pair<'t, Rule>, off: usize) -> (Unit, u32) {
        let span = self.unit_span(&p, off);
        let mut it = p.into_inner();
        let Some(atom) = it.next() else {
            return (
                Unit {
                    kind: UnitKind::One,
                    span,
                },
                1,
            );
        };
        let (base, depth) = match atom.as_rule() {
            // unit_one = @{ "1" }
            Rule::unit_one => (
                Unit {
                    kind: UnitKind::One,
                    span: self.unit_span(&atom, off),
                },
                1,
            ),
            // unit_name = @{ (ASCII_ALPHA | "_") ~ ident_char* }
            Rule::unit_name => (
                Unit {
                    kind: UnitKind::Name(atom.as_str().to_string()),
                    span: self.unit_span(&atom, off),
                },
                1,
            ),
            // "(" ~ unit_expr ~ ")"
            _ => self.unit_expr(atom, off),
        };
        match it.next() {
            Some(exp) => {
                let n = match exp.as_str().parse::<i32>() {
                    Ok(n) => n,
                    Err(_) => {
                        self.report(
                            Diagnostic::error(
                                "E004",
                                format!("unit power `{}` is out of range", exp.as_str()),
                            )
                            .with_primary(self.unit_span(&exp, off), "too large"),
                        );
                        1
                    }
                };
                if depth >= MAX_TREE_DEPTH {
                    self.too_deep(span);
                    return (base, depth);
                }
                (
                    Unit {
                        kind: UnitKind::Pow(Box::new(base), n),
                        span,
                    },
                    depth + 1,
                )
            }
            None => (base, depth),
        }
    }
}

/// A pair that the grammar guarantees is missing: report an internal error
/// (never expected) instead of panicking.
pub(crate) fn unreachable_pair(cx: &Cx<'_>, span: crate::diagnostics::Span) -> ExprKind {
    cx.report(
        Diagnostic::error("E000", "internal parser error: unexpected parse tree")
            .with_primary(span, "here")
            .with_note("this is a bug in mdl's parser; please report it"),
    );
    ExprKind::Number(f64::NAN)
}
