//! Input text that is not a model: a file that is not UTF-8 is named with the
//! place of its first bad byte, and many errors render in linear time.
//!
//! Reference: the byte offset, line and column of the bad byte, counted in
//! the generated file; the error count and locations of the generated errors.

use mdl::diagnostics::render::render;
use mdl::diagnostics::{Diagnostic, SourceMap, Span};

#[test]
fn a_file_that_is_not_utf8_names_the_line_column_and_byte_of_the_bad_byte() {
    let dir = std::env::temp_dir().join(format!("mdl-lang-{}-latin1", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("latin1.mdl");
    // `é` in Latin-1 (0xE9) on line 3, after 14 characters.
    let mut bytes = b"model t\nconst a = 1\nconst b = \"caf".to_vec();
    bytes.push(0xE9);
    bytes.extend_from_slice(b"\"\n");
    std::fs::write(&path, &bytes).expect("write");
    let Err(f) = mdl::app::load_file(&path) else {
        panic!("a Latin-1 file does not load");
    };
    assert_eq!(f.diagnostics.len(), 1);
    let d = &f.diagnostics[0];
    assert_eq!(d.code, "E107");
    assert!(d.message.contains("latin1.mdl"), "{}", d.message);
    assert!(
        d.message
            .contains("byte 0xE9 at line 3, column 15 (byte offset 34)"),
        "{}",
        d.message
    );
    assert!(d.hint.as_deref().unwrap_or("").contains("UTF-8"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ten_thousand_errors_render_each_with_its_line() {
    let n = 10_000;
    let text: String = (0..n).map(|i| format!("const c{i} = x{i}\n")).collect();
    let mut sm = SourceMap::new();
    let id = sm.add("many.mdl", text.clone());
    let mut diags = Vec::new();
    let mut off = 0;
    for (i, line) in text.lines().enumerate() {
        let at = off + line.find('x').expect("x");
        diags.push(
            Diagnostic::error("E101", format!("unknown name `x{i}`"))
                .with_primary(Span::new(id, at, at + 1 + i.to_string().len()), "here"),
        );
        off += line.len() + 1;
    }
    let out = render(&sm, &diags, false);
    assert_eq!(out.matches("[E101] Error").count(), n);
    for i in [0, 1, n / 2, n - 1] {
        assert!(
            out.contains(&format!("many.mdl:{}:", i + 1)),
            "error {i} is located on its line"
        );
        assert!(out.contains(&format!("unknown name `x{i}`")));
    }
}
