//! The examples of README.md and docs/language.md against the real thing, so
//! they cannot drift from it:
//!
//! * every README block that starts with a command line (`$ mdl …` or
//!   `$ cargo run --release -- …`) is run with this build's `mdl`; each line of
//!   the block that is not `…` must appear in the real output, in order. Numbers
//!   agree to 1e-6 relative or 1e-9 absolute (a residual of 1e-14 is rounding
//!   on another CPU's vector units); wall times are not compared (lines
//!   starting `time:`, and the last field of a method's `…, 2.225 s` line);
//! * the README's tour is `models/brachistochrone.mdl` as it is;
//! * every `mdl` block of docs/language.md parses (lines holding `…`, which
//!   stand for elided text, are left out); the Rust block of the README is a
//!   doctest (`src/lib.rs`).

use crate::{mdl, temp_path};

/// The fenced blocks of a Markdown text: (info string, body lines).
fn blocks(md: &str) -> Vec<(String, Vec<String>)> {
    let mut out = vec![];
    let mut open: Option<(String, Vec<String>)> = None;
    for line in md.lines() {
        match (line.strip_prefix("```"), open.take()) {
            (Some(_), Some(b)) => out.push(b),
            (Some(info), None) => open = Some((info.trim().to_string(), vec![])),
            (None, Some(mut b)) => {
                b.1.push(line.to_string());
                open = Some(b);
            }
            (None, None) => {}
        }
    }
    out
}

/// Whether two lines agree: the same words, numbers within the tolerance.
fn same_line(want: &str, got: &str) -> bool {
    let (w, g): (Vec<&str>, Vec<&str>) = (
        want.split_whitespace().collect(),
        got.split_whitespace().collect(),
    );
    if w.len() != g.len() {
        return false;
    }
    w.iter().zip(&g).all(|(a, b)| {
        let num = |t: &str| t.trim_end_matches([',', ')']).parse::<f64>().ok();
        match (num(a), num(b)) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 + 1e-6 * x.abs().max(y.abs()),
            _ => a == b,
        }
    })
}

/// The part of a line that is compared: without a wall time.
fn comparable(line: &str) -> Option<String> {
    let t = line.trim_end();
    if t.trim_start().starts_with("time:") {
        return None;
    }
    if t.contains(" after ") && t.ends_with(" s") {
        return t.rfind(", ").map(|i| t[..i].to_string());
    }
    Some(t.to_string())
}

#[test]
fn the_readme_commands_print_what_the_readme_shows() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let mut ran = 0;
    for (_, body) in blocks(&readme) {
        let Some(command) = body.first().and_then(|l| l.strip_prefix("$ ")) else {
            continue;
        };
        let args: Vec<&str> = command.split_whitespace().collect();
        let args = match args.as_slice() {
            ["mdl", rest @ ..] => rest.to_vec(),
            ["cargo", "run", "--release", "--", rest @ ..] => rest.to_vec(),
            _ => panic!("a README command that is not `mdl …`: {command}"),
        };
        // Results go to a fresh directory, named as the README names it.
        let out = args
            .iter()
            .position(|a| *a == "--out")
            .map(|i| args[i + 1].to_string());
        let dir = temp_path(&format!("readme{ran}"));
        let mut cmd = mdl();
        for a in &args {
            match &out {
                Some(o) if a == o => cmd.arg(&dir),
                _ => cmd.arg(a),
            };
        }
        let run = cmd.output().unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&run.stderr),
            String::from_utf8_lossy(&run.stdout)
        );
        let text = match &out {
            Some(o) => text.replace(&dir.display().to_string(), o),
            None => text,
        };
        let got: Vec<String> = text.lines().filter_map(comparable).collect();
        let mut at = 0;
        for want in body[1..].iter().filter(|l| l.trim() != "…") {
            let Some(want) = comparable(want) else {
                continue;
            };
            match got[at..].iter().position(|g| same_line(&want, g)) {
                Some(k) => at += k + 1,
                None => panic!(
                    "`{command}`: the README shows\n  {want}\nwhich is not in the real output \
                     (after line {at}):\n{text}"
                ),
            }
        }
        ran += 1;
    }
    assert!(ran >= 2, "{ran} README commands run");
}

#[test]
fn the_readme_tour_is_the_brachistochrone_model() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let file = std::fs::read_to_string("models/brachistochrone.mdl").unwrap();
    let tour = blocks(&readme)
        .into_iter()
        .find(|(_, b)| b.iter().any(|l| l == "model brachistochrone"))
        .expect("the tour block");
    assert_eq!(tour.1, file.lines().collect::<Vec<_>>());
}

#[test]
fn the_language_reference_examples_parse() {
    let doc = std::fs::read_to_string("docs/language.md").unwrap();
    let mut parsed = 0;
    for (info, body) in blocks(&doc) {
        if info != "mdl" {
            continue;
        }
        let text: Vec<&str> = body
            .iter()
            .map(String::as_str)
            .filter(|l| !l.contains('…'))
            .collect();
        let text = text.join("\n");
        let (_, diags) = mdl::syntax::parse_text(&text, mdl::diagnostics::FileId(0));
        assert!(
            diags.is_empty(),
            "a docs/language.md example does not parse:\n{text}\n{diags:?}"
        );
        parsed += 1;
    }
    assert!(parsed >= 6, "{parsed} examples parsed");
}
