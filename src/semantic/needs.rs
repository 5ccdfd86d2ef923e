//! A library's interface: `needs A_gen [m^2], climb.v [m/s]` lists the names
//! it reads from the model that imports it.
//!
//! - Checked alone (the library is the root file), each need stands in as a
//!   placeholder: a model-level name as a `param` of value 1 in its unit, the
//!   names of a phase as the controls of a placeholder phase of that name
//!   (1 s long, one Radau segment). Everything else of the library is checked
//!   as usual, so a name it reads without declaring it is still E101.
//! - Imported, each need must be defined by the importing model with the
//!   dimension written (E114 otherwise, at the need); the errors that would
//!   only repeat a missing need (the library's own uses of the name) are
//!   left out.

use super::codes;
use super::imports::Module;
use super::scope::{Checker, Ctx, Scope};
use super::unit_expr::resolve_unit;
use crate::diagnostics::{Diagnostic, FileId, Span};
use crate::syntax::ast;

/// Replaces the `needs` items of the root file by their placeholders.
pub fn stand_in(file: &mut ast::File) {
    let mut phases: Vec<ast::Phase> = vec![];
    let mut items = Vec::with_capacity(file.items.len());
    for item in std::mem::take(&mut file.items) {
        let ast::Item::Needs(n) = item else {
            items.push(item);
            continue;
        };
        for need in n.needs {
            match &need.phase {
                None => items.push(ast::Item::Param(ast::ParamDecl {
                    name: need.name.clone(),
                    unit: need.unit.clone(),
                    value: number(1.0, need.span),
                    span: need.span,
                })),
                Some(ph) => {
                    let k = match phases.iter().position(|p| p.name.name == ph.name) {
                        Some(k) => k,
                        None => {
                            phases.push(placeholder_phase(ph));
                            phases.len() - 1
                        }
                    };
                    phases[k]
                        .entries
                        .push(ast::PhaseEntry::Control(ast::VarDecl {
                            name: need.name.clone(),
                            unit: need.unit.clone(),
                            attrs: ast::VarAttrs::default(),
                            span: need.span,
                        }));
                }
            }
        }
    }
    for p in &mut phases {
        unclash_time(p);
    }
    items.extend(phases.into_iter().map(ast::Item::Phase));
    file.items = items;
}

fn number(v: f64, span: Span) -> ast::Expr {
    ast::Expr {
        kind: ast::ExprKind::Number(v),
        span,
    }
}

/// A phase `name` of 1 s on one Radau segment, its time named so as not to
/// clash with the needs (`t`, else `t_`, …).
fn placeholder_phase(name: &ast::Ident) -> ast::Phase {
    let span = name.span;
    let fixed = |v: f64| {
        Some(ast::BoundarySpec {
            kind: ast::BoundaryKind::Fixed(number(v, span)),
            span,
        })
    };
    let arg = |n: &str, v: f64| ast::Arg {
        name: Some(ast::Ident {
            name: n.into(),
            span,
        }),
        value: number(v, span),
        span,
    };
    ast::Phase {
        name: name.clone(),
        entries: vec![
            ast::PhaseEntry::Time(ast::VarDecl {
                name: ast::Ident {
                    name: "t".into(),
                    span,
                },
                unit: None,
                attrs: ast::VarAttrs {
                    initial: fixed(0.0),
                    duration: fixed(1.0),
                    ..ast::VarAttrs::default()
                },
                span,
            }),
            ast::PhaseEntry::Transcription(ast::Transcription {
                method: ast::Ident {
                    name: "radau".into(),
                    span,
                },
                args: vec![arg("segments", 1.0), arg("order", 3.0)],
                span,
            }),
        ],
        span,
    }
}

/// Renames a placeholder phase's time while a need has its name.
fn unclash_time(p: &mut ast::Phase) {
    let names: Vec<String> = p
        .entries
        .iter()
        .filter_map(|e| match e {
            ast::PhaseEntry::Control(v) => Some(v.name.name.clone()),
            _ => None,
        })
        .collect();
    if let Some(ast::PhaseEntry::Time(t)) = p.entries.first_mut() {
        while names.contains(&t.name.name) {
            t.name.name.push('_');
        }
    }
}

impl<'a> Checker<'a> {
    /// Checks the `needs` of every imported library against the model; the
    /// names found missing, for [`drop_repeats`].
    pub fn check_needs(&mut self, modules: &[Module], root: FileId) -> Vec<String> {
        let mut missing = vec![];
        for m in modules.iter().filter(|m| m.file != root) {
            let library = self.sources.file(m.file).path.display().to_string();
            for item in &m.ast.items {
                let ast::Item::Needs(n) = item else { continue };
                for need in &n.needs {
                    if let Some(name) = self.check_need(need, m, &library) {
                        missing.push(name);
                    }
                }
            }
        }
        missing
    }

    /// Checks one need; the name (as the library's errors spell it) when it
    /// is missing.
    fn check_need(&mut self, need: &ast::Need, m: &Module, library: &str) -> Option<String> {
        let written = match &need.unit {
            Some(u) => match resolve_unit(u) {
                Ok(u) => u.dim,
                Err(d) => {
                    self.emit(d);
                    return None;
                }
            },
            None => super::units::Dim::NONE,
        };
        let shown = |need: &ast::Need| match &need.phase {
            Some(p) => format!("{}.{}", p.name, need.name.name),
            None => need.name.name.clone(),
        };
        let phase = match &need.phase {
            None => None,
            Some(p) => match self.phases.iter().position(|s| s.name == p.name) {
                Some(k) => Some(k),
                None => {
                    self.emit(
                        Diagnostic::error(
                            codes::NEEDS,
                            format!(
                                "`{library}` needs a phase `{}`, which the model does not define",
                                p.name
                            ),
                        )
                        .with_primary(need.span, "needed here")
                        .with_hint(format!(
                            "declare `phase {} {{ … }}` in the model that imports it",
                            p.name
                        )),
                    );
                    return Some(p.name.clone());
                }
            },
        };
        let scope = Scope {
            phase,
            module: m.alias.clone(),
        };
        let mut ctx = Ctx::in_scope(&scope);
        if self.lookup(&ctx, &need.name.name).is_none() {
            let kind = if phase.is_some() {
                "a state, control, algebraic variable, `let` or `param` of the phase"
            } else {
                "a `param`, `const`, `let` or design variable"
            };
            self.emit(
                Diagnostic::error(
                    codes::NEEDS,
                    format!(
                        "`{library}` needs `{}`, which the model does not define",
                        shown(need)
                    ),
                )
                .with_primary(need.span, "needed here")
                .with_hint(format!("declare it as {kind}")),
            );
            return Some(need.name.name.clone());
        }
        let e = ast::Expr {
            kind: ast::ExprKind::Ident(need.name.clone()),
            span: need.span,
        };
        let (_, dim) = self.lower_scalar(&mut ctx, &e)?;
        if dim != written {
            self.emit(
                Diagnostic::error(
                    codes::NEEDS,
                    format!(
                        "`{library}` needs `{}` in `{}`, but the model's `{}` is in `{}`",
                        shown(need),
                        written.show(),
                        need.name.name,
                        dim.show()
                    ),
                )
                .with_primary(need.span, "needed with this dimension"),
            );
        }
        None
    }
}

/// Leaves out the errors that only repeat a missing need: "unknown name `X`"
/// and "unknown phase `X`" for a name `X` reported missing.
pub fn drop_repeats(diags: &mut Vec<Diagnostic>, missing: &[String]) {
    diags.retain(|d| {
        !missing.iter().any(|n| {
            d.code != codes::NEEDS
                && (d.message == format!("unknown name `{n}`")
                    || d.message == format!("unknown phase `{n}`"))
        })
    });
}
