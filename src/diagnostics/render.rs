//! The one place that renders diagnostics for people, with ariadne: the
//! code and message, `path:line:col`, the source line with the span
//! underlined, the labels, notes and hint. Plain mode (no colour, ASCII
//! drawing) is for tests, logs and non-terminals.

use super::{Diagnostic, Severity, SourceMap, Span};
use ariadne::{CharSet, Color, Config, IndexType, Label, Report, ReportKind};

/// Render every diagnostic in full (source excerpt, labels, notes, hint).
///
/// The source cache (every file split into lines) is built once for all of
/// `diags`, so the time is linear in their number.
pub fn render(sources: &SourceMap, diags: &[Diagnostic], color: bool) -> String {
    let mut cache = source_cache(sources);
    let mut out = String::new();
    for d in diags {
        out.push_str(&render_one(sources, &mut cache, d, color));
    }
    out
}

/// The ariadne cache of every file of `sources`, by displayed path.
fn source_cache(sources: &SourceMap) -> impl ariadne::Cache<String> + '_ {
    ariadne::sources(
        sources
            .files()
            .map(|(_, f)| (f.path.display().to_string(), f.text.as_str())),
    )
}

/// One line per diagnostic: `path:line:col: error[E001]: message`.
pub fn render_short(sources: &SourceMap, diags: &[Diagnostic]) -> String {
    let mut out = String::new();
    for d in diags {
        let loc = match d
            .primary_span()
            .or_else(|| d.labels.first().map(|l| l.span))
        {
            Some(s) if valid(sources, s) => format!("{}: ", sources.location(s)),
            _ => String::new(),
        };
        out.push_str(&format!(
            "{loc}{}[{}]: {}\n",
            severity_word(d.severity),
            d.code,
            d.message
        ));
    }
    out
}

fn severity_word(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

/// Does the span name a file of the map?
fn valid(sources: &SourceMap, s: Span) -> bool {
    sources.files().any(|(id, _)| id == s.file)
}

/// A byte range of `s` clamped to its file, at least one character wide
/// where the file allows, on a character boundary.
fn range(sources: &SourceMap, s: Span) -> std::ops::Range<usize> {
    let text = &sources.file(s.file).text;
    let mut start = (s.start as usize).min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let mut end = (s.end as usize).clamp(start, text.len());
    while !text.is_char_boundary(end) {
        end += 1;
    }
    if end == start && start < text.len() {
        end = start + text[start..].chars().next().map_or(0, char::len_utf8);
    }
    start..end
}

fn render_one(
    sources: &SourceMap,
    cache: &mut impl ariadne::Cache<String>,
    d: &Diagnostic,
    color: bool,
) -> String {
    let primary = d
        .primary_span()
        .or_else(|| d.labels.first().map(|l| l.span));
    let Some(primary) = primary.filter(|&s| valid(sources, s)) else {
        // No location: a plain message.
        let mut s = format!("{}[{}]: {}\n", severity_word(d.severity), d.code, d.message);
        for n in &d.notes {
            s.push_str(&format!("  = note: {n}\n"));
        }
        if let Some(h) = &d.hint {
            s.push_str(&format!("  = help: {h}\n"));
        }
        return s;
    };
    let path_of = |s: Span| sources.file(s.file).path.display().to_string();
    let kind = match d.severity {
        Severity::Error => ReportKind::Error,
        Severity::Warning => ReportKind::Warning,
    };
    let config = Config::default()
        .with_color(color)
        .with_index_type(IndexType::Byte)
        .with_char_set(if color {
            CharSet::Unicode
        } else {
            CharSet::Ascii
        });
    let mut b = Report::build(kind, (path_of(primary), range(sources, primary)))
        .with_config(config)
        .with_code(d.code)
        .with_message(&d.message);
    for (i, l) in d
        .labels
        .iter()
        .enumerate()
        .filter(|(_, l)| valid(sources, l.span))
    {
        let mut label = Label::new((path_of(l.span), range(sources, l.span)))
            .with_message(&l.message)
            .with_order(i as i32);
        if color {
            label = label.with_color(if l.primary { Color::Red } else { Color::Blue });
        }
        b = b.with_label(label);
    }
    for n in &d.notes {
        b = b.with_note(n);
    }
    if let Some(h) = &d.hint {
        b = b.with_help(h);
    }
    let mut buf = Vec::new();
    match b.finish().write(cache, &mut buf) {
        Ok(()) => String::from_utf8_lossy(&buf).into_owned(),
        Err(_) => render_short(sources, std::slice::from_ref(d)),
    }
}
