//! The broken-model corpus (`models/broken/*.mdl`): every file yields exactly
//! the diagnostic codes named on its first line (`// expect: E123 W456`), as
//! a multiset, without panicking; the rendered messages (plain text) are
//! snapshot-tested, since they are what users read.

use std::path::{Path, PathBuf};

fn corpus() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir("models/broken")
        .expect("models/broken exists")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mdl"))
        .collect();
    v.sort();
    v
}

fn expected(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("readable");
    let first = text.lines().next().unwrap_or("");
    let codes = first
        .strip_prefix("// expect:")
        .unwrap_or_else(|| panic!("{}: first line must be `// expect: CODES`", path.display()));
    let mut v: Vec<String> = codes.split_whitespace().map(str::to_string).collect();
    v.sort();
    v
}

/// Loads a file, catching panics: (codes, rendered diagnostics).
fn check(path: &Path) -> Result<(Vec<String>, String), String> {
    let p = path.to_path_buf();
    let r = std::panic::catch_unwind(move || match mdl::app::load_file(&p) {
        Ok(l) => (l.warnings, l.sources),
        Err(f) => (f.diagnostics, f.sources),
    });
    let (diags, sources) = r.map_err(|_| format!("{}: panicked", path.display()))?;
    let mut codes: Vec<String> = diags.iter().map(|d| d.code.to_string()).collect();
    codes.sort();
    Ok((
        codes,
        mdl::diagnostics::render::render(&sources, &diags, false),
    ))
}

#[test]
fn corpus_has_enough_files() {
    assert!(
        corpus().len() >= 30,
        "only {} broken models",
        corpus().len()
    );
}

#[test]
fn every_file_yields_its_expected_codes() {
    let mut failures = vec![];
    for path in corpus() {
        let want = expected(&path);
        match check(&path) {
            Ok((got, rendered)) if got != want => failures.push(format!(
                "{}: expected {want:?}, got {got:?}\n{rendered}",
                path.display()
            )),
            Ok(_) => {}
            Err(e) => failures.push(e),
        }
    }
    assert!(
        failures.is_empty(),
        "{} file(s) wrong:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn rendered_messages_snapshot() {
    for path in corpus() {
        let Ok((_, rendered)) = check(&path) else {
            continue;
        };
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("unnamed")
            .to_string();
        insta::assert_snapshot!(name, rendered);
    }
}
