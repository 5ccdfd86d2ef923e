//! Reading the root file and following its imports (paths relative to the
//! importing file; each file is read once; a cycle is an error).

use super::codes;
use crate::diagnostics::{Diagnostic, FileId, SourceMap};
use crate::syntax::ast;
use std::path::{Path, PathBuf};

/// One parsed file and the alias its items are declared under.
pub struct Module {
    pub file: FileId,
    pub ast: ast::File,
    pub alias: Option<String>,
    /// Directory that relative paths in this file start from.
    pub dir: PathBuf,
}

/// Parses `root` and, depth first, every file it imports. Syntax errors of
/// every file go to `diags`.
pub fn collect(
    sources: &mut SourceMap,
    diags: &mut Vec<Diagnostic>,
    root: FileId,
    dir: &Path,
) -> Vec<Module> {
    let mut out = vec![];
    let root_canon = canonical(&sources.file(root).path.clone(), dir);
    let mut seen = std::collections::HashSet::from([root_canon.clone()]);
    let mut stack = vec![root_canon];
    let mut st = State {
        stack: &mut stack,
        seen: &mut seen,
        out: &mut out,
    };
    visit(sources, diags, root, dir.to_path_buf(), None, &mut st);
    out
}

fn canonical(p: &Path, dir: &Path) -> PathBuf {
    let full = if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p.file_name().unwrap_or(p.as_os_str()))
    };
    std::fs::canonicalize(&full).unwrap_or(full)
}

/// Files being imported (canonical paths, for cycles), files already read, the result.
struct State<'s> {
    stack: &'s mut Vec<PathBuf>,
    seen: &'s mut std::collections::HashSet<PathBuf>,
    out: &'s mut Vec<Module>,
}

/// `dir` is the importing file's directory as the user would write it (for
/// messages and the source map); canonical paths only identify files.
fn visit(
    sources: &mut SourceMap,
    diags: &mut Vec<Diagnostic>,
    file: FileId,
    dir: PathBuf,
    alias: Option<String>,
    st: &mut State<'_>,
) {
    let (ast, mut d) = crate::syntax::parse(sources, file);
    diags.append(&mut d);
    let imports: Vec<ast::Import> = ast
        .items
        .iter()
        .filter_map(|i| {
            if let ast::Item::Import(x) = i {
                Some(x.clone())
            } else {
                None
            }
        })
        .collect();
    st.out.push(Module {
        file,
        ast,
        alias: alias.clone(),
        dir: dir.clone(),
    });
    for im in imports {
        let target = dir.join(&im.path.value);
        let Ok(canon) = std::fs::canonicalize(&target) else {
            diags.push(
                Diagnostic::error(
                    codes::IMPORT_MISSING,
                    format!("cannot find imported file `{}`", target.display()),
                )
                .with_primary(im.path.span, "no such file")
                .with_note("import paths are relative to the directory of the importing file"),
            );
            continue;
        };
        if let Some(pos) = st.stack.iter().position(|p| *p == canon) {
            let chain: Vec<String> = st.stack[pos..]
                .iter()
                .chain(std::iter::once(&canon))
                .map(|p| {
                    p.file_name().map_or_else(
                        || p.display().to_string(),
                        |f| f.to_string_lossy().into_owned(),
                    )
                })
                .collect();
            diags.push(
                Diagnostic::error(codes::IMPORT_CYCLE, "import cycle")
                    .with_primary(im.span, "this import leads back to a file being imported")
                    .with_note(format!("cycle: {}", chain.join(" -> ")))
                    .with_hint("move the shared items into a third file that both import"),
            );
            continue;
        }
        if !st.seen.insert(canon.clone()) {
            continue; // already loaded (diamond import): its items are declared once
        }
        let text = match super::source_text::read_text(&target, "imported ") {
            Ok(t) => t,
            Err(e) => {
                let mut d = Diagnostic::error(codes::IMPORT_MISSING, e.message)
                    .with_primary(im.path.span, "unreadable");
                if let Some(h) = e.hint {
                    d = d.with_hint(h);
                }
                diags.push(d);
                continue;
            }
        };
        let id = sources.add(target.clone(), text);
        let sub_dir = target
            .parent()
            .map_or_else(|| dir.clone(), Path::to_path_buf);
        st.stack.push(canon);
        visit(
            sources,
            diags,
            id,
            sub_dir,
            im.alias.as_ref().map(|a| a.name.clone()).or(alias.clone()),
            st,
        );
        st.stack.pop();
    }
}
