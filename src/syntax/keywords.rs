//! The words of the language, in one table: which are reserved (never a
//! name; docs/language.md, "Keywords") and which grammar token each is read
//! as where the token itself carries no information once its rule is known
//! (the AST walker drops those). The grammar's `keyword` rule spells the
//! reserved words for pest; a test below checks that it accepts exactly the
//! reserved words of this table.

use super::parser::Rule;

/// Reserved: never a name.
const R: bool = true;
/// A word of one construct only (`duration`, `d`), usable as a name.
const C: bool = false;

/// `(word, reserved, dropped token)` for every keyword of the language.
/// `None` where the parser reads the token (`minimize` or `maximize`,
/// `free`, `inf`, …) or the word is an operator (`and`, `or`, `not`).
const WORDS: &[(&str, bool, Option<Rule>)] = &[
    ("model", R, Some(Rule::kw_model)),
    ("import", R, Some(Rule::kw_import)),
    ("as", R, Some(Rule::kw_as)),
    ("const", R, Some(Rule::kw_const)),
    ("param", R, Some(Rule::kw_param)),
    ("design", R, Some(Rule::kw_design)),
    ("let", R, Some(Rule::kw_let)),
    ("fn", R, Some(Rule::kw_fn)),
    ("partial", R, Some(Rule::kw_partial)),
    ("table", R, Some(Rule::kw_table)),
    ("using", R, Some(Rule::kw_using)),
    ("extrapolate", R, None),
    ("csv", R, Some(Rule::kw_csv)),
    ("csv2d", R, Some(Rule::kw_csv2d)),
    ("data", R, Some(Rule::kw_data)),
    ("history", R, Some(Rule::kw_history)),
    ("results", R, Some(Rule::kw_results)),
    ("study", R, Some(Rule::kw_study)),
    ("with", R, Some(Rule::kw_with)),
    ("solver", R, Some(Rule::kw_solver)),
    ("phase", R, Some(Rule::kw_phase)),
    ("time", R, Some(Rule::kw_time)),
    ("state", R, Some(Rule::kw_state)),
    ("control", R, Some(Rule::kw_control)),
    ("algebraic", R, Some(Rule::kw_algebraic)),
    ("der", R, Some(Rule::kw_der)),
    ("solve", R, Some(Rule::kw_solve)),
    ("from", R, Some(Rule::kw_from)),
    ("path", R, Some(Rule::kw_path)),
    ("initial", R, Some(Rule::kw_initial)),
    ("final", R, Some(Rule::kw_final)),
    ("duration", C, Some(Rule::kw_duration)),
    ("free", R, None),
    ("guess", R, Some(Rule::kw_guess)),
    ("to", R, Some(Rule::kw_to)),
    ("ref", R, Some(Rule::kw_ref)),
    ("ref0", C, Some(Rule::kw_ref0)),
    ("needs", C, Some(Rule::kw_needs)),
    ("defect_ref", R, Some(Rule::kw_defect_ref)),
    ("in", R, Some(Rule::kw_in)),
    ("output", R, Some(Rule::kw_output)),
    ("transcription", R, Some(Rule::kw_transcription)),
    ("static", R, Some(Rule::kw_static)),
    ("component", R, Some(Rule::kw_component)),
    ("graph", R, Some(Rule::kw_graph)),
    ("vertex", R, Some(Rule::kw_vertex)),
    ("edge", R, Some(Rule::kw_edge)),
    ("port", R, Some(Rule::kw_port)),
    ("input", R, Some(Rule::kw_input)),
    ("external", R, Some(Rule::kw_external)),
    ("source", R, Some(Rule::kw_source)),
    ("connect", R, Some(Rule::kw_connect)),
    ("capacitance", R, Some(Rule::kw_capacitance)),
    ("link", R, Some(Rule::kw_link)),
    ("minimize", R, None),
    ("maximize", R, None),
    ("constraint", R, Some(Rule::kw_constraint)),
    ("if", R, Some(Rule::kw_if)),
    ("then", R, Some(Rule::kw_then)),
    ("else", R, Some(Rule::kw_else)),
    ("and", R, None),
    ("or", R, None),
    ("not", R, None),
    ("inf", R, None),
    ("d", C, Some(Rule::kw_d)),
];

const fn count_reserved() -> usize {
    let (mut i, mut n) = (0, 0);
    while i < WORDS.len() {
        if WORDS[i].1 {
            n += 1;
        }
        i += 1;
    }
    n
}

const fn reserved<const N: usize>() -> [&'static str; N] {
    let mut out = [""; N];
    let (mut i, mut k) = (0, 0);
    while i < WORDS.len() {
        if WORDS[i].1 {
            out[k] = WORDS[i].0;
            k += 1;
        }
        i += 1;
    }
    out
}

/// Reserved words (docs/language.md, "Keywords").
pub const KEYWORDS: &[&str] = &reserved::<{ count_reserved() }>();

/// Keyword tokens that carry no information once the rule is known.
pub(crate) fn is_noise(r: Rule) -> bool {
    WORDS.iter().any(|&(_, _, t)| t == Some(r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::MdlParser;
    use pest::Parser;

    /// The whole of `text` is one `rule`.
    fn whole(rule: Rule, text: &str) -> bool {
        MdlParser::parse(rule, text).is_ok_and(|mut p| p.next().is_some_and(|p| p.as_str() == text))
    }

    #[test]
    fn grammar_reserves_exactly_the_reserved_words() {
        for &(w, reserved, token) in WORDS {
            assert_eq!(whole(Rule::keyword, w), reserved, "`keyword` and `{w}`");
            if let Some(t) = token {
                assert!(whole(t, w), "{t:?} does not read `{w}`");
            }
        }
    }
}
