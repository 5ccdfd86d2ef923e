//! Sequence files (`mdl run`): the steps of a sequential design, one per line.
//!
//! ```text
//! model sequential
//! study vehicle = "vehicle.mdl"                                // study 1
//! study ptms_sizing = "ptms_sizing.mdl" with (vehicle = vehicle) // study 2 reads study 1
//! ```
//!
//! Each `study NAME = "model.mdl"` solves that model (path relative to the
//! sequence file) into `OUT/NAME`; `with (r = s)` binds the model's
//! `results r` to the output of the earlier study `s`.

use super::{codes, sort_dedup, Failed};
use crate::diagnostics::{Diagnostic, SourceMap};
use crate::syntax::ast;
use std::path::{Path, PathBuf};

/// One step of a sequence.
#[derive(Clone, Debug)]
pub struct Study {
    pub name: String,
    /// The model file, relative to the current directory.
    pub model: PathBuf,
    /// `(results name in the model, earlier study)`.
    pub bindings: Vec<(String, String)>,
}

/// A checked sequence file.
pub struct Sequence {
    pub sources: SourceMap,
    pub name: String,
    pub studies: Vec<Study>,
}

/// Reads and checks a sequence file: only `model` and `study` lines; study
/// names unique; every binding names an earlier study; model files exist.
pub fn load_sequence(path: &Path) -> Result<Sequence, Failed> {
    let mut sources = SourceMap::new();
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            return Err(Failed {
                sources,
                diagnostics: vec![Diagnostic::error(
                    codes::IMPORT_MISSING,
                    format!("cannot read `{}`: {e}", path.display()),
                )],
            })
        }
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let id = sources.add(path, text);
    let (file, mut diags) = crate::syntax::parse(&sources, id);
    let mut name = String::new();
    let mut studies: Vec<(Study, crate::diagnostics::Span)> = vec![];
    for item in &file.items {
        match item {
            ast::Item::Model(m) => name = m.name.name.clone(),
            ast::Item::Study(s) => {
                if let Some((_, prev)) = studies.iter().find(|(x, _)| x.name == s.name.name) {
                    diags.push(
                        Diagnostic::error(
                            codes::DUPLICATE,
                            format!("study `{}` is declared twice", s.name.name),
                        )
                        .with_primary(s.name.span, "second declaration")
                        .with_label(*prev, "first declaration"),
                    );
                    continue;
                }
                let model = dir.join(&s.path.value);
                if !model.is_file() {
                    diags.push(
                        Diagnostic::error(
                            codes::IMPORT_MISSING,
                            format!(
                                "study `{}`: no model file `{}`",
                                s.name.name,
                                model.display()
                            ),
                        )
                        .with_primary(s.path.span, "this file")
                        .with_note("model paths are relative to the sequence file"),
                    );
                }
                let mut bindings = vec![];
                for (r, earlier) in &s.bindings {
                    if !studies.iter().any(|(x, _)| x.name == earlier.name) {
                        let names: Vec<&str> =
                            studies.iter().map(|(x, _)| x.name.as_str()).collect();
                        let mut d = Diagnostic::error(
                            codes::UNKNOWN_NAME,
                            format!("`{}` is not an earlier study", earlier.name),
                        )
                        .with_primary(earlier.span, "bound here")
                        .with_note("a study can read only the studies above it");
                        if let Some(x) = super::suggest::did_you_mean(&earlier.name, names) {
                            d = d.with_hint(format!("did you mean `{x}`?"));
                        }
                        diags.push(d);
                    }
                    bindings.push((r.name.clone(), earlier.name.clone()));
                }
                studies.push((
                    Study {
                        name: s.name.name.clone(),
                        model,
                        bindings,
                    },
                    s.name.span,
                ));
            }
            other => diags.push(
                Diagnostic::error(
                    codes::WRONG_KIND,
                    "a sequence file holds only `study` lines",
                )
                .with_primary(other.span(), "not a study")
                .with_hint("model items belong in the model files the studies name"),
            ),
        }
    }
    if studies.is_empty() && !diags.iter().any(Diagnostic::is_error) {
        diags.push(
            Diagnostic::error(codes::WRONG_KIND, "the sequence file names no study")
                .with_hint("add `study NAME = \"model.mdl\"` lines"),
        );
    }
    if diags.iter().any(Diagnostic::is_error) {
        sort_dedup(&mut diags);
        return Err(Failed {
            sources,
            diagnostics: diags,
        });
    }
    Ok(Sequence {
        sources,
        name,
        studies: studies.into_iter().map(|(s, _)| s).collect(),
    })
}
