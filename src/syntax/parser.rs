//! The driver: pest pairs → AST, item by item and block entry by block entry,
//! so that one run reports every independent syntax error of a file.
//!
//! Error recovery (after the scheme of rustc and PRQL: report, skip to a
//! synchronisation point, go on): an item or entry that fails to parse gives
//! one diagnostic; parsing resumes at the next line that starts with an item
//! keyword (top level) or an entry keyword / the block's `}` (inside a block).
//! Items or entries with an error are left out of the AST, so an AST that
//! comes with errors must not be lowered.

use super::ast::*;
use super::errors::translate;
use super::lex::{self, LexIssue};
use crate::diagnostics::{Diagnostic, FileId, SourceMap, Span};
use pest::iterators::Pair;
use pest::pratt_parser::PrattParser;
use pest::Parser;
use std::cell::{Cell, RefCell};

/// The pest parser generated from `grammar/mdl.pest`.
#[derive(pest_derive::Parser)]
#[grammar = "grammar/mdl.pest"]
pub struct MdlParser;

/// Words that start a top-level item.
pub(crate) const ITEM_KEYWORDS: &[&str] = &[
    "model",
    "import",
    "const",
    "param",
    "design",
    "let",
    "fn",
    "partial",
    "table",
    "solver",
    "phase",
    "static",
    "component",
    "graph",
    "link",
    "minimize",
    "maximize",
    "constraint",
    "results",
    "study",
];
/// Words that start a phase entry.
pub(crate) const PHASE_KEYWORDS: &[&str] = &[
    "time",
    "state",
    "control",
    "algebraic",
    "param",
    "let",
    "der",
    "solve",
    "path",
    "initial",
    "final",
    "output",
    "transcription",
];
/// Words that start a component entry.
pub(crate) const COMPONENT_KEYWORDS: &[&str] =
    &["input", "vertex", "port", "edge", "output", "let", "param"];

/// Parse one file of `sources` into an AST, with every syntax error found.
///
/// Never panics. The AST holds the items and entries that parsed cleanly.
pub fn parse(sources: &SourceMap, file: FileId) -> (File, Vec<Diagnostic>) {
    let text = sources.file(file).text.as_str();
    parse_text(text, file)
}

/// [`parse`] on a text directly (the file id only goes into the spans).
pub fn parse_text(text: &str, file: FileId) -> (File, Vec<Diagnostic>) {
    pest::set_error_detail(true);
    let cx = Cx::new(text, file);
    let mut items = Vec::new();
    for issue in &cx.lex_issues {
        cx.report_lex(issue);
    }
    if cx
        .lex_issues
        .iter()
        .any(|i| matches!(i, LexIssue::TooDeep { .. }))
    {
        // Too deep to parse safely: report that alone.
        let span = Span::new(file, 0, text.len());
        return (File { items, span }, cx.diags.into_inner());
    }
    let mut pos = 0;
    loop {
        pos = lex::skip_gap(text, pos);
        if pos >= text.len() {
            break;
        }
        pos = match lex::word_at(text, pos) {
            "phase" => cx.block(pos, Block::Phase, &mut items),
            "static" => cx.block(pos, Block::Static, &mut items),
            "component" => cx.block(pos, Block::Component, &mut items),
            "graph" => cx.block(pos, Block::Graph, &mut items),
            _ => cx.simple_item(pos, &mut items),
        };
    }
    let span = Span::new(file, 0, text.len());
    let mut diags = cx.diags.into_inner();
    diags.sort_by_key(|d| d.primary_span().map_or(0, |s| s.start));
    (File { items, span }, diags)
}

/// The block kinds parsed entry by entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Block {
    Phase,
    Static,
    Component,
    Graph,
}

impl Block {
    fn head_rule(self) -> Rule {
        match self {
            Block::Phase => Rule::phase_head,
            Block::Static => Rule::static_head,
            Block::Component => Rule::component_head,
            Block::Graph => Rule::graph_head,
        }
    }
    fn entry_rule(self) -> Rule {
        match self {
            Block::Phase => Rule::phase_entry_line,
            Block::Static => Rule::static_entry_line,
            Block::Component => Rule::component_entry_line,
            Block::Graph => Rule::graph_entry_line,
        }
    }
    /// Does a line starting with `word` start a new entry of this block?
    fn starts_entry(self, word: &str) -> bool {
        match self {
            Block::Phase => PHASE_KEYWORDS.contains(&word),
            Block::Component => COMPONENT_KEYWORDS.contains(&word),
            // Static objects and graph instances start with any name.
            Block::Static | Block::Graph => true,
        }
    }
    /// Is `word`, an item keyword, also an entry keyword of this block?
    fn own_keyword(self, word: &str) -> bool {
        match self {
            Block::Phase => PHASE_KEYWORDS.contains(&word),
            Block::Component => COMPONENT_KEYWORDS.contains(&word),
            Block::Static => ["let", "param", "constraint", "output"].contains(&word),
            Block::Graph => word == "let",
        }
    }
    pub(crate) fn describe(self) -> &'static str {
        match self {
            Block::Phase => "phase",
            Block::Static => "static block",
            Block::Component => "component",
            Block::Graph => "graph",
        }
    }
}

/// The parse context: the file text, the offset of the slice pest is
/// currently parsing, the diagnostics so far and the Pratt parser.
pub(crate) struct Cx<'t> {
    pub text: &'t str,
    pub file: FileId,
    /// Offset in `text` of the input slice the current pairs come from.
    pub base: Cell<usize>,
    pub diags: RefCell<Vec<Diagnostic>>,
    pub pratt: PrattParser<Rule>,
    /// Current nesting of expressions being walked (guards the stack).
    pub expr_depth: Cell<u32>,
    /// Depth of the tree of the expression walked last (see `limits`).
    pub last_depth: Cell<u32>,
    /// Whether E011 "expression too complex" was reported already.
    pub complex_reported: Cell<bool>,
    lex_issues: Vec<LexIssue>,
}

impl<'t> Cx<'t> {
    fn new(text: &'t str, file: FileId) -> Self {
        Cx {
            text,
            file,
            base: Cell::new(0),
            diags: RefCell::new(Vec::new()),
            pratt: super::expr::pratt(),
            expr_depth: Cell::new(0),
            last_depth: Cell::new(0),
            complex_reported: Cell::new(false),
            lex_issues: lex::scan(text),
        }
    }

    /// Record a diagnostic.
    pub fn report(&self, d: Diagnostic) {
        self.diags.borrow_mut().push(d);
    }

    /// Number of diagnostics so far (to drop an entry that produced some).
    pub fn error_count(&self) -> usize {
        self.diags.borrow().len()
    }

    /// A span from offsets in the whole text.
    pub fn span_at(&self, start: usize, end: usize) -> Span {
        Span::new(self.file, start, end)
    }

    /// The span of a pair, with trailing implicit whitespace and comments
    /// (which pest leaves inside rules that end in a repetition) trimmed.
    pub fn span(&self, p: &Pair<'t, Rule>) -> Span {
        let base = self.base.get();
        let s = p.as_span();
        Span::new(self.file, base + s.start(), base + self.trimmed_end(p))
    }

    fn trimmed_end(&self, p: &Pair<'t, Rule>) -> usize {
        let end = p.as_span().end();
        if let Some(last) = p.clone().into_inner().last() {
            let le = self.trimmed_end(&last);
            let input = p.as_span().get_input();
            if le <= end && lex::skip_inline(&input[le..end], 0) == end - le {
                return le;
            }
        }
        end
    }

    /// Parse `rule` on the text from `pos`; on failure, report the error
    /// (translated) and return `None`.
    fn run(&self, rule: Rule, pos: usize, entry_start: usize, ctx: &str) -> Option<Pair<'t, Rule>> {
        match MdlParser::parse(rule, &self.text[pos..]) {
            Ok(mut pairs) => {
                self.base.set(pos);
                pairs.next()
            }
            Err(e) => {
                if let Some(d) = translate(self, &e, pos, entry_start, ctx) {
                    self.report(d);
                }
                None
            }
        }
    }

    /// Is `at` inside (or at the end of the line of) an unterminated string
    /// or comment already reported?
    pub fn in_lex_issue(&self, at: usize) -> bool {
        self.lex_issues.iter().any(|i| match *i {
            LexIssue::UnterminatedString { start, end } => start <= at && at <= end,
            LexIssue::UnterminatedComment { start } => start <= at,
            LexIssue::TooDeep { .. } => false,
        })
    }

    /// Does an unterminated string or comment start between `from` and
    /// `at` (or contain `at`)? Errors there are its consequences.
    pub fn lex_issue_between(&self, from: usize, at: usize) -> bool {
        self.lex_issues.iter().any(|i| match *i {
            LexIssue::UnterminatedString { start, end } => {
                start <= at && (from <= start || at <= end)
            }
            LexIssue::UnterminatedComment { start } => start <= at,
            LexIssue::TooDeep { .. } => false,
        })
    }

    fn report_lex(&self, issue: &LexIssue) {
        let d = match *issue {
            LexIssue::UnterminatedString { start, end } => {
                Diagnostic::error("E002", "unterminated string")
                    .with_primary(
                        self.span_at(start, end),
                        "this string is not closed on its line",
                    )
                    .with_hint("close it with `\"`; strings cannot span lines")
            }
            LexIssue::UnterminatedComment { start } => {
                Diagnostic::error("E002", "unterminated block comment")
                    .with_primary(
                        self.span_at(start, start + 2),
                        "this `/*` has no matching `*/`",
                    )
                    .with_hint("close the comment with `*/`")
            }
            LexIssue::TooDeep { at } => Diagnostic::error(
                "E011",
                format!(
                    "brackets and `if`s nested more than {} deep",
                    super::limits::MAX_NESTING
                ),
            )
            .with_primary(self.span_at(at, at + 1), "too deep here")
            .with_note(
                "each open `(`, `[`, `{` and each `if` whose expression goes on is one level",
            )
            .with_hint("split the expression with `let`"),
        };
        self.report(d);
    }

    /// A non-block item at `pos`; returns where to continue.
    fn simple_item(&self, pos: usize, items: &mut Vec<Item>) -> usize {
        match self.run(Rule::item_line, pos, pos, "item") {
            Some(line) => {
                let end = pos + line.as_span().end();
                let before = self.error_count();
                if let Some(inner) = line.into_inner().next() {
                    let span = self.span(&inner);
                    match self.item(inner) {
                        Some(item) if self.error_count() == before => items.push(item),
                        Some(_) => {}
                        None if self.error_count() == before => self.internal(span),
                        None => {}
                    }
                }
                end
            }
            None => lex::resync(self.text, pos, false, &|w| ITEM_KEYWORDS.contains(&w)),
        }
    }

    /// A block item (`phase`, `static`, `component`, `graph`) at `pos`.
    fn block(&self, pos: usize, kind: Block, items: &mut Vec<Item>) -> usize {
        let Some(head) = self.run(kind.head_rule(), pos, pos, kind.describe()) else {
            return lex::resync(self.text, pos, false, &|w| ITEM_KEYWORDS.contains(&w));
        };
        let head_end = pos + head.as_span().end();
        let before = self.error_count();
        let head = self.block_head(kind, head);
        let head = if self.error_count() == before {
            head
        } else {
            None
        };
        let mut entries = Vec::new();
        let mut p = head_end;
        let mut unclosed_at = None;
        let close_end = loop {
            p = lex::skip_gap(self.text, p);
            if p >= self.text.len() {
                let open = head_end - 1;
                if !self.in_lex_issue(p) {
                    self.report(
                        Diagnostic::error(
                            "E006",
                            format!("unclosed `{{` of this {}", kind.describe()),
                        )
                        .with_primary(self.span_at(open, open + 1), "this `{` is never closed")
                        .with_hint("add `}` at the end of the block"),
                    );
                }
                break None;
            }
            if self.text.as_bytes()[p] == b'}' {
                break Some(p + 1);
            }
            // A top-level item where an entry should be: the `}` is missing.
            let w = lex::word_at(self.text, p);
            if ITEM_KEYWORDS.contains(&w) && !kind.own_keyword(w) {
                let open = head_end - 1;
                self.report(
                    Diagnostic::error("E006", format!("unclosed `{{` of this {}", kind.describe()))
                        .with_primary(self.span_at(open, open + 1), "this `{` is never closed")
                        .with_label(self.span_at(p, p + w.len()), "the next item starts here")
                        .with_hint("add `}` at the end of the block"),
                );
                unclosed_at = Some(p);
                break None;
            }
            match self.run(kind.entry_rule(), p, p, kind.describe()) {
                Some(line) => {
                    let end = p + line.as_span().end();
                    let n = self.error_count();
                    if let Some(inner) = line.into_inner().next() {
                        let e = self.block_entry(kind, inner);
                        if self.error_count() == n {
                            entries.extend(e);
                        }
                    }
                    p = end;
                }
                None => {
                    p = lex::resync(self.text, p, true, &|w| kind.starts_entry(w));
                }
            }
        };
        let end = close_end.or(unclosed_at).unwrap_or(self.text.len());
        // Entries with errors are left out; the block is kept unless its
        // head itself failed to convert.
        if let Some(head) = head {
            items.push(self.finish_block(head, entries, self.span_at(pos, end)));
        }
        end
    }
}
