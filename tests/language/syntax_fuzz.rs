//! Property tests: the parser never panics, on random strings or on random
//! soups of the language's own tokens, and every diagnostic it returns has a
//! primary span inside the text on character boundaries (so it can be
//! rendered), which the renderer then does without panicking.

use mdl::diagnostics::render::render;
use mdl::diagnostics::SourceMap;
use mdl::syntax::parse;
use proptest::prelude::*;

/// Tokens besides the reserved words (`mdl::syntax::KEYWORDS`).
fn tokens() -> Vec<&'static str> {
    mdl::syntax::KEYWORDS
        .iter()
        .chain(OTHER_TOKENS)
        .copied()
        .collect()
}

const OTHER_TOKENS: &[&str] = &[
    "duration", "bspline", "nodes", "x", "h", "v", "climb", "1", "0.5", ".5", "1e-3", "1.2.3",
    "1e", "\"p\"", "\"", "[m/s^2]", "[", "]", "(", ")", "{", "}", ",", ";", ":", "=", "==", "<=",
    ">=", "<", ">", "!=", "+", "-", "*", "/", "^", ".", "->", "\n", "\n", " ", "//c\n", "/*", "*/",
    "é", "$", "d",
];

fn check(text: String) -> Result<(), TestCaseError> {
    let mut sm = SourceMap::new();
    let id = sm.add("fuzz.mdl", text);
    let (_, diags) = parse(&sm, id);
    let t = &sm.file(id).text;
    for d in &diags {
        let s = d
            .primary_span()
            .ok_or_else(|| TestCaseError::fail("no primary span"))?;
        prop_assert!(
            s.start <= s.end && s.end as usize <= t.len(),
            "span {s:?} outside text"
        );
        prop_assert!(t.is_char_boundary(s.start as usize) && t.is_char_boundary(s.end as usize));
        prop_assert!(d.code != "E000", "internal error on {t:?}: {d:?}");
    }
    let _ = render(&sm, &diags, false);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_strings_never_panic(s in "\\PC{0,120}") {
        check(s)?;
    }

    #[test]
    fn token_soups_never_panic(idx in prop::collection::vec(0..tokens().len(), 0..60)) {
        let s: Vec<&str> = { let t = tokens(); idx.iter().map(|&i| t[i]).collect() };
        check(s.join(" "))?;
    }

    #[test]
    fn token_soups_in_a_phase_never_panic(idx in prop::collection::vec(0..tokens().len(), 0..40)) {
        let s: Vec<&str> = { let t = tokens(); idx.iter().map(|&i| t[i]).collect() };
        check(format!("phase p {{\n state x [m] initial 0\n {}\n der x = 1\n}}\n", s.join(" ")))?;
    }
}
