//! Results of an earlier solve as model data: `results NAME = "dir"` names the
//! output directory of `mdl solve --out dir` (or of a study run by `mdl run`),
//! `table f(t [s]) [W] = history(NAME, climb.P) using linear` reads one of its
//! time histories, and `result(NAME, climb.duration)` one of its phase times.
//!
//! This is how a sequential design hands study 1's trajectory to study 2. The
//! directory is relative to the file that declares it; [`LoadOptions`] (and
//! `mdl solve --results NAME=DIR`, `mdl run`) rebind it.

use super::codes;
use super::scope::{Checker, Typed, Val};
use super::units::Dim;
use crate::diagnostics::{Diagnostic, Span};
use crate::interp::{Extrapolation, Method1, Table1D};
use crate::ir;
use crate::syntax::ast;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Options of a load beyond the file itself.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// `results` name → directory, overriding the path written in the model.
    pub results: BTreeMap<String, PathBuf>,
    /// Results that cannot be read are a warning (W305), and what would come
    /// from them stands in as placeholders (a history of 1 over [0, 1] s, a
    /// phase time of 1 s), so that everything else can be checked before the
    /// earlier study has run (`mdl check`); never for a solve.
    pub placeholder_results: bool,
}

/// One `results` declaration and, once read, its `solution.json`.
pub struct ResultsInfo {
    pub dir: PathBuf,
    pub span: Span,
    /// `None` until first use; `Some(Err)` after a failed read (reported once).
    pub solution: Option<Result<serde_json::Value, ()>>,
    /// The read failed and placeholders stand in ([`LoadOptions::placeholder_results`]).
    pub placeholder: bool,
}

impl<'a> Checker<'a> {
    /// Pass 1: records `results NAME = "dir"` (the binding in `opts` wins).
    pub fn declare_results(&mut self, r: &ast::ResultsDecl, file_dir: &Path) {
        if let Some(prev) = self.results.get(&r.name.name) {
            let prev = prev.span;
            self.emit(
                Diagnostic::error(
                    codes::DUPLICATE,
                    format!("`results {}` is declared twice", r.name.name),
                )
                .with_primary(r.name.span, "second declaration")
                .with_label(prev, "first declaration"),
            );
            return;
        }
        let dir = match self.load_options.results.get(&r.name.name) {
            Some(d) => d.clone(),
            None => file_dir.join(&r.path.value),
        };
        self.results.insert(
            r.name.name.clone(),
            ResultsInfo {
                dir,
                span: r.span,
                solution: None,
                placeholder: false,
            },
        );
    }

    /// The parsed `solution.json` of results `name`; errors are located at `at`.
    fn solution_of(&mut self, name: &ast::Ident) -> Option<serde_json::Value> {
        let Some(info) = self.results.get_mut(&name.name) else {
            let known: Vec<String> = self.results.keys().cloned().collect();
            let mut d = Diagnostic::error(
                codes::UNKNOWN_NAME,
                format!("no `results {}` is declared", name.name),
            )
            .with_primary(name.span, "unknown results")
            .with_hint(format!(
                "declare the directory of an earlier solve: `results {} = \"../out/study\"`",
                name.name
            ));
            if let Some(s) =
                super::suggest::did_you_mean(&name.name, known.iter().map(|s| s.as_str()))
            {
                d = d.with_hint(format!("did you mean `{s}`?"));
            }
            self.emit(d);
            return None;
        };
        if let Some(s) = &info.solution {
            return s.clone().ok();
        }
        let file = info.dir.join("solution.json");
        let read = std::fs::read_to_string(&file)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).map_err(|e| e.to_string()));
        let decl = info.span;
        match read {
            Ok(v) => {
                info.solution = Some(Ok(v.clone()));
                Some(v)
            }
            Err(e) if self.load_options.placeholder_results => {
                info.solution = Some(Err(()));
                info.placeholder = true;
                self.emit(
                    Diagnostic::warning(
                        codes::RESULTS_MISSING,
                        format!(
                            "the results `{}` are not there yet (`{}`): {e}",
                            name.name,
                            file.display()
                        ),
                    )
                    .with_primary(name.span, "first used here")
                    .with_label(decl, "declared here")
                    .with_note("everything else was checked; the values read from these results stand in as placeholders (their phases and series were not checked)")
                    .with_hint("solve the earlier study first (`mdl run` on the sequence), or point `--results NAME=DIR` at its output"),
                );
                None
            }
            Err(e) => {
                info.solution = Some(Err(()));
                self.emit(
                    Diagnostic::error(
                        codes::RESULTS,
                        format!("cannot read the results `{}` (`{}`): {e}", name.name, file.display()),
                    )
                    .with_primary(name.span, "these results are used here")
                    .with_label(decl, "declared here")
                    .with_hint("solve the earlier study first (`mdl solve MODEL --out DIR`), run the whole sequence with `mdl run`, or point `--results NAME=DIR` at its output"),
                );
                None
            }
        }
    }

    /// Whether placeholders stand in for the results `name`.
    fn placeholder(&self, name: &ast::Ident) -> bool {
        self.results.get(&name.name).is_some_and(|i| i.placeholder)
    }

    /// The phase object `phase` of a solution, or a located error.
    fn phase_of<'v>(
        &mut self,
        sol: &'v serde_json::Value,
        results: &ast::Ident,
        phase: &str,
        span: Span,
    ) -> Option<&'v serde_json::Value> {
        let phases = sol.get("phases").and_then(|p| p.as_array());
        let found = phases.and_then(|ps| {
            ps.iter()
                .find(|p| p.get("name").and_then(|n| n.as_str()) == Some(phase))
        });
        if found.is_none() {
            let names: Vec<&str> = phases
                .map(|ps| ps.iter().filter_map(|p| p.get("name")?.as_str()).collect())
                .unwrap_or_default();
            self.emit(
                Diagnostic::error(
                    codes::RESULTS,
                    format!("the results `{}` have no phase `{phase}`", results.name),
                )
                .with_primary(span, "not in these results")
                .with_note(format!("phases there: {}", names.join(", "))),
            );
        }
        found
    }

    /// A `solution.json` without a field that `mdl solve` always writes.
    fn malformed(&mut self, results: &ast::Ident, span: Span, what: &str) {
        self.emit(
            Diagnostic::error(
                codes::RESULTS,
                format!("the results `{}` have no {what}", results.name),
            )
            .with_primary(span, "needed here")
            .with_note("the solution.json was not written by this version of `mdl solve`; solve the earlier study again"),
        );
    }

    /// `history(NAME, phase.var)`: a 1-D table of `var` against time.
    pub fn history_table(
        &mut self,
        t: &ast::TableDecl,
        results: &ast::Ident,
        series: &ast::Ident,
        method: Method1,
        extrap: Extrapolation,
    ) -> Option<ir::Table> {
        let (xs, ys) = self.history_series(results, series)?;
        match Table1D::new(xs, ys, method, extrap) {
            Ok(tb) => Some(ir::Table::One(Arc::new(tb))),
            Err(e) => {
                self.emit(
                    Diagnostic::error(
                        codes::RESULTS,
                        format!(
                            "bad history `{}` for table `{}`: {e}",
                            series.name, t.name.name
                        ),
                    )
                    .with_primary(t.source.span, "the table's points come from here"),
                );
                None
            }
        }
    }

    /// The time history `phase.var` of the results `results` (SI): times
    /// strictly increasing and the values at them.
    pub fn history_series(
        &mut self,
        results: &ast::Ident,
        series: &ast::Ident,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let Some(sol) = self.solution_of(results) else {
            return self
                .placeholder(results)
                .then(|| (vec![0.0, 1.0], vec![1.0, 1.0]));
        };
        let Some((phase, var)) = series.name.split_once('.') else {
            self.emit(
                Diagnostic::error(
                    codes::RESULTS,
                    format!("`{}` does not name a phase variable", series.name),
                )
                .with_primary(series.span, "write `phase.variable`")
                .with_hint("for example `history(vehicle, climb.v)`"),
            );
            return None;
        };
        let ph = self.phase_of(&sol, results, phase, series.span)?;
        let Some(hist) = ph.get("history") else {
            self.malformed(results, series.span, "time histories");
            return None;
        };
        let nums = |v: &serde_json::Value| -> Vec<f64> {
            v.as_array()
                .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
                .unwrap_or_default()
        };
        let time = nums(hist.get("time").unwrap_or(&serde_json::Value::Null));
        let mut names = vec![];
        let mut values = None;
        for group in ["states", "controls", "algebraics", "outputs"] {
            for s in hist
                .get(group)
                .and_then(|g| g.as_array())
                .into_iter()
                .flatten()
            {
                let n = s.get("name").and_then(|n| n.as_str()).unwrap_or("");
                if n == var && values.is_none() {
                    values = s.get("values").map(nums);
                }
                names.push(n.to_string());
            }
        }
        let Some(y) = values else {
            let mut d = Diagnostic::error(
                codes::RESULTS,
                format!(
                    "phase `{phase}` of the results `{}` has no series `{var}`",
                    results.name
                ),
            )
            .with_primary(series.span, "not in these results");
            if let Some(s) = super::suggest::did_you_mean(var, names.iter().map(|s| s.as_str())) {
                d = d.with_hint(format!("did you mean `{phase}.{s}`?"));
            }
            self.emit(d.with_note(format!("series there: {}", names.join(", "))));
            return None;
        };
        // Histories are at unique nodes; drop a repeated time all the same (a
        // hand-edited file), keeping its first value.
        let mut xs = Vec::with_capacity(time.len());
        let mut ys = Vec::with_capacity(time.len());
        for (&x, &v) in time.iter().zip(&y) {
            if xs.last().is_some_and(|&l: &f64| x <= l) {
                continue;
            }
            xs.push(x);
            ys.push(v);
        }
        Some((xs, ys))
    }

    /// `result(NAME, phase.duration | phase.t0 | phase.tf)`: a time of an
    /// earlier solve, as a constant.
    pub fn result_value(&mut self, args: &[ast::Arg], span: Span) -> Option<Typed> {
        let ident_of = |e: &ast::Expr| -> Option<ast::Ident> {
            dotted(e).map(|name| ast::Ident { name, span: e.span })
        };
        let (Some(r), Some(what)) = (
            args.first().and_then(|a| ident_of(&a.value)),
            args.get(1).and_then(|a| ident_of(&a.value)),
        ) else {
            self.emit(
                Diagnostic::error(
                    codes::ARITY,
                    "`result` takes a results name and a phase time",
                )
                .with_primary(span, "here")
                .with_hint("for example `result(vehicle, climb.duration)`"),
            );
            return None;
        };
        if args.len() != 2 {
            self.arity("result", "2", args.len(), span);
            return None;
        }
        let Some((phase, field)) = what
            .name
            .split_once('.')
            .filter(|(_, f)| matches!(*f, "duration" | "t0" | "tf"))
        else {
            self.emit(
                Diagnostic::error(
                    codes::RESULTS,
                    format!("`result` reads a phase time, not `{}`", what.name),
                )
                .with_primary(what.span, "here")
                .with_hint("write `phase.duration`, `phase.t0` or `phase.tf`"),
            );
            return None;
        };
        let v = match self.solution_of(&r) {
            Some(sol) => {
                let ph = self.phase_of(&sol, &r, phase, what.span)?;
                let Some(v) = ph.get(field).and_then(|v| v.as_f64()) else {
                    self.malformed(&r, what.span, field);
                    return None;
                };
                v
            }
            None if self.placeholder(&r) => 1.0,
            None => return None,
        };
        Some(Typed {
            val: Val::S(self.b.konst(v)),
            dim: Dim::TIME,
            bare: false,
        })
    }
}

/// `a` or `a.b.c` written as an expression, as text.
fn dotted(e: &ast::Expr) -> Option<String> {
    match &e.kind {
        ast::ExprKind::Ident(i) => Some(i.name.clone()),
        ast::ExprKind::Field { base, field } => Some(format!("{}.{}", dotted(base)?, field.name)),
        _ => None,
    }
}
