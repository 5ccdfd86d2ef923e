//! A small lexical scanner used around the pest parser: it finds unterminated
//! strings and block comments (E002) and too-deep nesting (E011) before
//! parsing, skips the gaps between entries, computes the open-bracket stack at
//! an error, and finds the next line to resynchronise at after an error.
//!
//! It knows exactly as much of the lexical grammar as it needs: strings
//! (`"…"` on one line with `\` escapes), `//` and `/* */` comments, brackets.

use super::limits::MAX_NESTING;

/// A lexical problem found by [`scan`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LexIssue {
    /// A string opened at `start` that does not end on its line (ends at `end`).
    UnterminatedString { start: usize, end: usize },
    /// A `/*` at `start` with no `*/`.
    UnterminatedComment { start: usize },
    /// Brackets and `if`s nested deeper than [`MAX_NESTING`]: the bracket
    /// or `if` at this offset is one too many.
    TooDeep { at: usize },
}

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Offset just after a string starting at `i` (a `"`), or `Err(end of line)`.
fn skip_string(b: &[u8], i: usize) -> Result<usize, usize> {
    let mut j = i + 1;
    while j < b.len() {
        match b[j] {
            b'"' => return Ok(j + 1),
            b'\\' if j + 1 < b.len() && b[j + 1] != b'\n' => j += 2,
            b'\n' => return Err(j),
            _ => j += 1,
        }
    }
    Err(b.len())
}

/// Offset just after a block comment starting at `i` (`/*`), or `None` if unterminated.
fn skip_block_comment(b: &[u8], i: usize) -> Option<usize> {
    let mut j = i + 2;
    while j + 1 < b.len() {
        if b[j] == b'*' && b[j + 1] == b'/' {
            return Some(j + 2);
        }
        j += 1;
    }
    None
}

/// Offset of the end of the line containing `i` (the `\n` or the end of text).
fn line_end(b: &[u8], i: usize) -> usize {
    b[i.min(b.len())..]
        .iter()
        .position(|&c| c == b'\n')
        .map_or(b.len(), |p| i + p)
}

/// The nesting of brackets and `if`s at one point of the text, counted as
/// pest's recursion goes: each open bracket is a level, and so is each `if`
/// whose expression has not ended. An `if` ends (as far as this count goes)
/// at the `,` or closing bracket of its bracket, or at the end of its entry
/// (a `;`, or a newline in a block or at top level where the entry does not
/// continue on the next line).
struct Nesting {
    /// The open brackets, each with the `if`s counted inside it so far.
    open: Vec<(u8, usize)>,
    /// `if`s counted at top level.
    top_ifs: usize,
    /// Open brackets plus every counted `if`.
    total: usize,
}

impl Nesting {
    fn ifs(&mut self) -> &mut usize {
        match self.open.last_mut() {
            Some((_, n)) => n,
            None => &mut self.top_ifs,
        }
    }
    /// Forget the `if`s of the innermost level (its expression ended).
    fn end_expr(&mut self) {
        let n = std::mem::take(self.ifs());
        self.total -= n;
    }
    /// Does a newline end an entry here (not inside `(` or `[`)?
    fn newline_ends_entries(&self) -> bool {
        matches!(self.open.last(), None | Some((b'{', _)))
    }
}

/// Is `w` a word after which an expression continues on the next line?
fn continues_after(w: &str) -> bool {
    matches!(w, "then" | "else" | "and" | "or" | "not" | "if")
}

/// Does the next line (from `i`, after blank lines and comments) continue the
/// expression of the line before it? It does when it starts with an infix
/// operator, `then` or `else` (no entry starts with one).
fn next_line_continues(text: &str, i: usize) -> bool {
    let j = skip_gap_keep_semicolon(text, i);
    match text.as_bytes().get(j) {
        Some(b'+' | b'-' | b'*' | b'/' | b'^' | b'<' | b'>' | b'=' | b'!') => true,
        Some(_) => matches!(word_at(text, j), "then" | "else" | "and" | "or"),
        None => false,
    }
}

/// [`skip_gap`] without skipping `;` (which ends an entry).
fn skip_gap_keep_semicolon(text: &str, mut i: usize) -> usize {
    loop {
        let j = skip_inline(text, i);
        match text.as_bytes().get(j) {
            Some(b'\n') => i = j + 1,
            _ => return j,
        }
    }
}

/// Scan the whole text for unterminated strings and comments and too-deep
/// nesting (more than [`MAX_NESTING`] brackets and `if`s).
pub fn scan(text: &str) -> Vec<LexIssue> {
    let b = text.as_bytes();
    let mut issues = Vec::new();
    let mut nest = Nesting {
        open: Vec::new(),
        top_ifs: 0,
        total: 0,
    };
    let mut deep_reported = false;
    let mut too_deep = |nest: &Nesting, at: usize, issues: &mut Vec<LexIssue>| {
        if nest.total > MAX_NESTING && !deep_reported {
            issues.push(LexIssue::TooDeep { at });
            deep_reported = true;
        }
    };
    // Whether the last token seen lets the expression go on after a newline.
    let mut continues = false;
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' => {
                continues = false;
                match skip_string(b, i) {
                    Ok(j) => i = j,
                    Err(end) => {
                        issues.push(LexIssue::UnterminatedString { start: i, end });
                        i = end;
                    }
                }
            }
            b'/' if b.get(i + 1) == Some(&b'/') => i = line_end(b, i),
            b'/' if b.get(i + 1) == Some(&b'*') => match skip_block_comment(b, i) {
                Some(j) => i = j,
                None => {
                    issues.push(LexIssue::UnterminatedComment { start: i });
                    i = b.len();
                }
            },
            c @ (b'(' | b'[' | b'{') => {
                nest.open.push((c, 0));
                nest.total += 1;
                too_deep(&nest, i, &mut issues);
                continues = true;
                i += 1;
            }
            b')' | b']' | b'}' => {
                nest.end_expr();
                if nest.open.pop().is_some() {
                    nest.total -= 1;
                }
                continues = false;
                i += 1;
            }
            b',' | b';' => {
                nest.end_expr();
                continues = b[i] == b',';
                i += 1;
            }
            b'\n' => {
                if nest.newline_ends_entries() && !continues && !next_line_continues(text, i + 1) {
                    nest.end_expr();
                }
                i += 1;
            }
            c if c.is_ascii_alphanumeric() || c == b'_' => {
                let w = word_at(text, i);
                let len = w.len().max(1);
                if w == "if" {
                    *nest.ifs() += 1;
                    nest.total += 1;
                    too_deep(&nest, i, &mut issues);
                }
                continues = continues_after(w);
                i += len;
            }
            b' ' | b'\t' | b'\r' => i += 1,
            c => {
                continues = matches!(
                    c,
                    b'+' | b'-' | b'*' | b'/' | b'^' | b'<' | b'>' | b'=' | b'!'
                );
                i += 1;
            }
        }
    }
    issues
}

/// Skip spaces, tabs, newlines, `;` and comments from `i`; returns the next
/// offset holding something else (or the end of the text).
pub fn skip_gap(text: &str, mut i: usize) -> usize {
    let b = text.as_bytes();
    while i < b.len() {
        match b[i] {
            b' ' | b'\t' | b'\r' | b'\n' | b';' => i += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => i = line_end(b, i),
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = skip_block_comment(b, i).unwrap_or(b.len());
            }
            _ if text[i..].starts_with('\u{FEFF}') => i += '\u{FEFF}'.len_utf8(),
            _ => break,
        }
    }
    i
}

/// Skip only spaces, tabs and comments (not newlines) from `i`.
pub fn skip_inline(text: &str, mut i: usize) -> usize {
    let b = text.as_bytes();
    while i < b.len() {
        match b[i] {
            b' ' | b'\t' | b'\r' => i += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => i = line_end(b, i),
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = skip_block_comment(b, i).unwrap_or(b.len());
            }
            _ => break,
        }
    }
    i
}

/// The identifier-like word starting at `i` (empty if none).
pub fn word_at(text: &str, i: usize) -> &str {
    let b = text.as_bytes();
    let mut j = i;
    while j < b.len() && is_ident_char(b[j]) {
        j += 1;
    }
    &text[i..j]
}

/// The brackets opened between `from` and `to` and not closed, innermost
/// last, as (offset, bracket char).
pub fn open_brackets(text: &str, from: usize, to: usize) -> Vec<(usize, char)> {
    let b = text.as_bytes();
    let to = to.min(b.len());
    let mut stack = Vec::new();
    let mut i = from;
    while i < to {
        match b[i] {
            b'"' => i = skip_string(b, i).unwrap_or_else(|e| e),
            b'/' if b.get(i + 1) == Some(&b'/') => i = line_end(b, i),
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = skip_block_comment(b, i).unwrap_or(b.len());
            }
            c @ (b'(' | b'[' | b'{') => {
                stack.push((i, c as char));
                i += 1;
            }
            c @ (b')' | b']' | b'}') => {
                let open = match c {
                    b')' => '(',
                    b']' => '[',
                    _ => '{',
                };
                if stack.last().map(|&(_, o)| o) == Some(open) {
                    stack.pop();
                }
                i += 1;
            }
            _ => i += 1,
        }
    }
    stack
}

/// Where to resume after an error in the entry (or item) that starts at
/// `start`: the start of the first following line, outside any `{ }` opened
/// since `start`, whose first word satisfies `is_start` — or that begins
/// with `}` when `stop_at_close` (the end of the enclosing block). Returns the
/// end of the text if there is none.
pub fn resync(
    text: &str,
    start: usize,
    stop_at_close: bool,
    is_start: &dyn Fn(&str) -> bool,
) -> usize {
    let b = text.as_bytes();
    let mut depth: i64 = 0;
    let mut i = start;
    let mut at_line_start = false;
    while i < b.len() {
        if at_line_start {
            at_line_start = false;
            let j = skip_inline(text, i);
            if j < b.len() && depth <= 0 {
                if b[j] == b'}' && stop_at_close && depth == 0 {
                    return j;
                }
                let w = word_at(text, j);
                if !w.is_empty() && is_start(w) {
                    return j;
                }
            }
        }
        match b[i] {
            b'\n' => {
                at_line_start = true;
                i += 1;
            }
            b'"' => i = skip_string(b, i).unwrap_or_else(|e| e),
            b'/' if b.get(i + 1) == Some(&b'/') => i = line_end(b, i),
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = skip_block_comment(b, i).unwrap_or(b.len());
            }
            b'{' => {
                depth += 1;
                i += 1;
            }
            b'}' => {
                depth -= 1;
                if depth < 0 && stop_at_close {
                    // The block's own closing brace on the erroneous line.
                    return i;
                }
                depth = depth.max(0);
                i += 1;
            }
            _ => i += 1,
        }
    }
    b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_unterminated_string_and_comment() {
        let issues = scan("let a = \"abc\nlet b = 1 /* x");
        assert_eq!(
            issues,
            vec![
                LexIssue::UnterminatedString { start: 8, end: 12 },
                LexIssue::UnterminatedComment { start: 23 }
            ]
        );
    }

    #[test]
    fn resync_skips_nested_braces() {
        let t = "wing w {\n let x = 1\n}\nlet y = 2\n";
        assert_eq!(resync(t, 0, false, &|w| w == "let"), 22);
    }

    #[test]
    fn open_bracket_stack() {
        assert_eq!(open_brackets("f(a, [1, 2", 0, 10), vec![(1, '('), (5, '[')]);
    }
}
