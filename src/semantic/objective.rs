//! The objective (a linear combination of terms with constant weights),
//! links between phases, model-level constraints, solver settings, user
//! functions and declared partials.

use super::codes;
use super::scope::{Checker, Ctx, Scope, Sym, Typed};
use super::units::Dim;
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, Bounds, VarRef, Where};
use crate::syntax::ast;

impl<'a> Checker<'a> {
    /// Tries to read `e` as a constant weight (no diagnostics if it is not one).
    fn try_weight(&mut self, e: &ast::Expr, scope: &Scope) -> Option<(f64, Dim)> {
        let mark = self.diags.len();
        let mut ctx = Ctx {
            outside: true,
            ..Ctx::in_scope(scope)
        };
        let r = self.lower_scalar(&mut ctx, e);
        self.diags.truncate(mark);
        let (id, dim) = r?;
        if ctx.used_phase.is_some() {
            return None;
        }
        self.b.as_const(id).map(|v| (v, dim))
    }

    /// Splits `e` into `weight * term` pieces along `+`, `-`, unary minus and
    /// multiplication/division by constants.
    fn split_terms<'e>(
        &mut self,
        e: &'e ast::Expr,
        w: f64,
        wd: Dim,
        scope: &Scope,
        out: &mut Vec<(f64, Dim, &'e ast::Expr)>,
    ) {
        use ast::ExprKind as K;
        match &e.kind {
            K::Binary {
                op: ast::BinOp::Add,
                lhs,
                rhs,
            } => {
                self.split_terms(lhs, w, wd, scope, out);
                self.split_terms(rhs, w, wd, scope, out);
            }
            K::Binary {
                op: ast::BinOp::Sub,
                lhs,
                rhs,
            } => {
                self.split_terms(lhs, w, wd, scope, out);
                self.split_terms(rhs, -w, wd, scope, out);
            }
            K::Unary {
                op: ast::UnaryOp::Neg,
                operand,
            } => self.split_terms(operand, -w, wd, scope, out),
            K::Binary {
                op: ast::BinOp::Mul,
                lhs,
                rhs,
            } => {
                if let Some((c, d)) = self.try_weight(lhs, scope) {
                    self.split_terms(rhs, w * c, wd.mul(d), scope, out);
                } else if let Some((c, d)) = self.try_weight(rhs, scope) {
                    self.split_terms(lhs, w * c, wd.mul(d), scope, out);
                } else {
                    out.push((w, wd, e));
                }
            }
            K::Binary {
                op: ast::BinOp::Div,
                lhs,
                rhs,
            } => match self.try_weight(rhs, scope) {
                Some((c, d)) if c != 0.0 => self.split_terms(lhs, w / c, wd.div(d), scope, out),
                _ => out.push((w, wd, e)),
            },
            _ => out.push((w, wd, e)),
        }
    }

    fn phase_by_name(&mut self, ctx: &Ctx, id: &ast::Ident) -> Option<usize> {
        match self.lookup(ctx, &id.name).map(|s| s.sym) {
            Some(Sym::Phase(p)) => Some(p),
            _ => {
                let names: Vec<String> = self.phases.iter().map(|p| p.name.clone()).collect();
                let mut d =
                    Diagnostic::error(codes::UNKNOWN_NAME, format!("unknown phase `{}`", id.name))
                        .with_primary(id.span, "not a phase");
                if let Some(s) =
                    super::suggest::did_you_mean(&id.name, names.iter().map(|s| s.as_str()))
                {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                } else if !names.is_empty() {
                    d = d.with_note(format!("phases: {}", names.join(", ")));
                }
                self.emit(d);
                None
            }
        }
    }

    /// One objective term (`weight * term`), with its dimension.
    fn objective_term(
        &mut self,
        term: &ast::Expr,
        w: f64,
        scope: &Scope,
    ) -> Option<(ir::ObjectiveTerm, Dim)> {
        if let ast::ExprKind::Call { callee, args } = &term.kind {
            if callee.segments.len() == 1 && callee.segments[0].name == "integral" {
                if args.len() != 2 {
                    self.arity(
                        "integral",
                        "2 arguments (a phase and an expression)",
                        args.len(),
                        term.span,
                    );
                    return None;
                }
                let ast::ExprKind::Ident(pid) = &args[0].value.kind else {
                    self.emit(
                        Diagnostic::error(
                            codes::OBJECTIVE,
                            "the first argument of `integral` must be a phase name",
                        )
                        .with_primary(args[0].span, "not a phase name"),
                    );
                    return None;
                };
                let p = self.phase_by_name(&Ctx::in_scope(scope), pid)?;
                let mut ctx = Ctx::in_scope(&Scope {
                    phase: Some(p),
                    module: scope.module.clone(),
                });
                let (expr, dim) = self.lower_scalar(&mut ctx, &args[1].value)?;
                let t = self.phases[p].time_unit.map_or(Dim::TIME, |u| u.dim);
                return Some((
                    ir::ObjectiveTerm::Integral {
                        phase: p,
                        expr,
                        weight: w,
                    },
                    dim.mul(t),
                ));
            }
        }
        let mut ctx = Ctx {
            outside: true,
            ..Ctx::in_scope(scope)
        };
        let (expr, dim) = self.lower_scalar(&mut ctx, term)?;
        match ctx.used_phase {
            None => Some((ir::ObjectiveTerm::Static { expr, weight: w }, dim)),
            Some(phase) => {
                if ctx.at.is_none() {
                    if let Some(s) = ctx.bare_phase_ref {
                        let t = self.text(s).to_string();
                        self.emit(
                            Diagnostic::error(
                                codes::OUTSIDE_PHASE,
                                format!("`{t}` is a phase variable: say at which end"),
                            )
                            .with_primary(s, "a value over the whole phase")
                            .with_hint(format!(
                                "write `final({t})` or `initial({t})`, or `integral(...)`"
                            )),
                        );
                        return None;
                    }
                }
                let at = ctx.at.unwrap_or(Where::Final);
                Some((
                    ir::ObjectiveTerm::Boundary {
                        phase,
                        at,
                        expr,
                        weight: w,
                    },
                    dim,
                ))
            }
        }
    }

    pub fn lower_objective(&mut self, o: &ast::Objective, scope: &Scope) {
        if let Some(prev) = &self.model.objective {
            let ps = prev.span;
            self.emit(
                Diagnostic::error(codes::OBJECTIVE, "more than one objective")
                    .with_primary(o.span, "second objective")
                    .with_label(ps, "first objective")
                    .with_hint("combine them into one weighted sum"),
            );
            return;
        }
        let mut pieces = vec![];
        self.split_terms(&o.expr, 1.0, Dim::NONE, scope, &mut pieces);
        let mut terms = vec![];
        let mut first: Option<(Dim, Span)> = None;
        let mut ok = true;
        for (w, wd, e) in pieces {
            let Some((t, d)) = self.objective_term(e, w, scope) else {
                ok = false;
                continue;
            };
            let d = d.mul(wd);
            match first {
                None => first = Some((d, e.span)),
                Some((d0, s0)) if d0 != d => {
                    self.mismatch("the objective's terms", (s0, d0), (e.span, d));
                    ok = false;
                }
                _ => {}
            }
            terms.push(t);
        }
        if !ok {
            // Keep a record so a second objective is still reported.
            terms.clear();
        }
        let label = self
            .text(o.span)
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        let unit = first.map_or(Dim::NONE, |(d, _)| d).si_text();
        self.model.objective = Some(ir::Objective {
            maximize: o.sense == ast::Sense::Maximize,
            terms,
            label,
            display: ir::DisplayUnit::si(unit.clone()),
            unit,
            span: o.span,
        });
    }

    /// The unit the objective is shown in, once the phases are lowered: the
    /// declared unit of the variable when the objective is one with weight 1
    /// (`final(reentry.theta)`: `deg`), the phase's time unit when it is a
    /// time of one phase (`climb.duration`, `climb.tf`), else its SI unit.
    pub fn objective_display(&mut self) {
        let Some(o) = &self.model.objective else {
            return;
        };
        let m = &self.model;
        let arena = &self.b.arena;
        let leaf = |e: ir::ExprId| match arena.get(e) {
            ir::ExprNode::Var(v) => Some(*v),
            _ => None,
        };
        let display = match o.terms.as_slice() {
            [ir::ObjectiveTerm::Boundary {
                phase,
                expr,
                weight,
                ..
            }] => {
                let ph = &m.phases[*phase];
                let var = if *weight == 1.0 { leaf(*expr) } else { None };
                let of = |u: &str, d: &ir::DisplayUnit| Some((u.to_string(), d.clone()));
                match var {
                    Some(VarRef::State(i)) => of(&ph.states[i].unit, &ph.states[i].display),
                    Some(VarRef::Control(i)) => of(&ph.controls[i].unit, &ph.controls[i].display),
                    Some(VarRef::Algebraic(i)) => {
                        of(&ph.algebraics[i].unit, &ph.algebraics[i].display)
                    }
                    _ if o.unit == ph.time.unit && o.unit == "s" => {
                        of(&ph.time.unit, &ph.time.display)
                    }
                    _ => None,
                }
            }
            [ir::ObjectiveTerm::Static { expr, weight }] if *weight == 1.0 => match leaf(*expr) {
                Some(VarRef::Design(i)) => m
                    .designs
                    .get(i)
                    .map(|d| (d.unit.clone(), d.display.clone())),
                Some(VarRef::Param(i)) => {
                    m.params.get(i).map(|p| (p.unit.clone(), p.display.clone()))
                }
                _ => None,
            },
            _ => None,
        };
        // The variable's SI unit too: an angle's is `rad`, not `1`.
        if let (Some((unit, d)), Some(o)) = (display, &mut self.model.objective) {
            o.unit = unit;
            o.display = d;
        }
    }

    pub fn lower_link(&mut self, l: &ast::LinkDecl, scope: &Scope) {
        let mut a = Ctx {
            outside: true,
            ..Ctx::in_scope(scope)
        };
        let mut b = Ctx {
            outside: true,
            ..Ctx::in_scope(scope)
        };
        let x = self.lower_scalar(&mut a, &l.lhs);
        let y = self.lower_scalar(&mut b, &l.rhs);
        let (Some(x), Some(y)) = (x, y) else { return };
        if x.1 != y.1 {
            self.mismatch("a link", (l.lhs.span, x.1), (l.rhs.span, y.1));
            return;
        }
        let (Some(pa), Some(pb)) = (a.used_phase, b.used_phase) else {
            let s = if a.used_phase.is_none() {
                l.lhs.span
            } else {
                l.rhs.span
            };
            self.emit(
                Diagnostic::error(
                    codes::LINK,
                    "each side of a link must name a phase variable",
                )
                .with_primary(s, "no phase variable here")
                .with_hint("write `link a.x = b.x`"),
            );
            return;
        };
        if pa == pb {
            self.emit(
                Diagnostic::error(codes::LINK, "a link joins two different phases")
                    .with_primary(l.span, "both sides are the same phase"),
            );
            return;
        }
        // A link joins the end of one phase to the start of another: the left
        // side's end unless `initial(...)`/`final(...)` say otherwise.
        let reversed = match (a.at, b.at) {
            (None | Some(Where::Final), None | Some(Where::Initial)) => false,
            (Some(Where::Initial), None | Some(Where::Final)) | (None, Some(Where::Final)) => true,
            _ => {
                let end = |w: Option<Where>| match w {
                    Some(Where::Initial) => "start",
                    _ => "end",
                };
                self.emit(
                    Diagnostic::error(
                        codes::LINK,
                        format!(
                            "a link joins the end of one phase to the start of another; this one \
                             joins the {} of `{}` to the {} of `{}`",
                            end(a.at),
                            self.phases[pa].name,
                            end(b.at),
                            self.phases[pb].name
                        ),
                    )
                    .with_primary(l.span, "both sides at the same end")
                    .with_hint("write `link final(a.x) = initial(b.x)` (or `link a.x = b.x`)"),
                );
                return;
            }
        };
        let (from_phase, from, to_phase, to) = if reversed {
            (pb, y.0, pa, x.0)
        } else {
            (pa, x.0, pb, y.0)
        };
        if a.at.is_none() && b.at.is_none() && from_phase > to_phase {
            let (first, later) = (&self.phases[to_phase].name, &self.phases[from_phase].name);
            self.emit(
                Diagnostic::warning(
                    codes::LINK_ORDER,
                    format!(
                        "this link makes `{first}` start where `{later}` ends, but `{first}` is \
                         declared first"
                    ),
                )
                .with_primary(
                    l.span,
                    format!("the end of `{later}` = the start of `{first}`"),
                )
                .with_hint(format!(
                    "if `{first}` comes first in time, swap the sides; to keep this meaning, \
                     write `link final({later}.…) = initial({first}.…)`"
                )),
            );
        }
        let label = self
            .text(l.span)
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        self.model.linkages.push(ir::Linkage {
            from_phase,
            from,
            to_phase,
            to,
            label,
        });
    }

    pub fn lower_model_constraint(&mut self, c: &ast::ConstraintItem, scope: &Scope) {
        let mut ctx = Ctx::in_scope(scope);
        if let Some(k) = self.lower_constraint(&mut ctx, &c.constraint, Where::Path) {
            self.model.constraints.push(k);
        }
    }

    pub fn lower_solver(&mut self, s: &ast::SolverBlock, scope: &Scope) {
        for st in &s.settings {
            let v = match &st.value.kind {
                ast::ExprKind::Ident(i) if i.name == "true" || i.name == "false" => {
                    ir::SettingValue::Bool(i.name == "true")
                }
                ast::ExprKind::Ident(i)
                    if self.lookup(&Ctx::in_scope(scope), &i.name).is_none() =>
                {
                    ir::SettingValue::Text(i.name.clone())
                }
                ast::ExprKind::Str(s) => ir::SettingValue::Text(s.clone()),
                _ => {
                    let mut ctx = Ctx::in_scope(scope);
                    match self.eval_scalar(&mut ctx, &st.value, None, None, "a solver setting") {
                        Some(v) => ir::SettingValue::Number(v),
                        None => continue,
                    }
                }
            };
            if self
                .model
                .solver
                .entries
                .iter()
                .any(|(k, _)| *k == st.key.name)
            {
                self.emit(
                    Diagnostic::error(
                        codes::BAD_SETTING,
                        format!("solver setting `{}` given twice", st.key.name),
                    )
                    .with_primary(st.key.span, "again"),
                );
                continue;
            }
            self.model.solver.entries.push((st.key.name.clone(), v));
        }
    }

    /// Checks a user function once, with its parameters as `Arg` leaves, and
    /// lists it in `Model::functions`.
    pub fn check_fn(&mut self, k: usize) {
        let decl = self.fns[k].decl;
        let params = self.fns[k].params.clone();
        let locals: Vec<(String, Typed)> = params
            .iter()
            .enumerate()
            .map(|(i, (n, u))| (n.clone(), Typed::scalar(self.b.var(VarRef::Arg(i)), u.dim)))
            .collect();
        let mut ctx = Ctx {
            locals,
            ..Ctx::in_scope(&self.fns[k].scope)
        };
        self.fns[k].in_progress = true;
        let r = self.lower_scalar(&mut ctx, &decl.body);
        self.fns[k].in_progress = false;
        let Some((id, dim)) = r else {
            self.fns[k].ok = false;
            return;
        };
        if let Some(u) = self.fns[k].result {
            if u.dim != dim {
                self.emit(
                    Diagnostic::error(
                        codes::UNIT_MISMATCH,
                        format!(
                            "function `{}` is declared to return `{}`, its body has unit `{dim}`",
                            decl.name.name, u.dim
                        ),
                    )
                    .with_primary(decl.body.span, format!("this has unit `{dim}`"))
                    .with_label(
                        decl.unit.as_ref().map_or(decl.name.span, |u| u.span),
                        "declared result unit",
                    ),
                );
                self.fns[k].ok = false;
                return;
            }
        }
        self.fns[k].result_dim = Some(dim);
        let inputs = params
            .iter()
            .enumerate()
            .map(|(i, (n, _))| (n.clone(), VarRef::Arg(i)))
            .collect();
        // No declared range for function arguments: check points are drawn from [0.5, 2] (SI).
        let input_bounds = vec![
            Bounds {
                lower: 0.5,
                upper: 2.0
            };
            params.len()
        ];
        self.model.functions.push(ir::Function {
            name: decl.name.name.clone(),
            inputs,
            input_bounds,
            outputs: vec![(decl.name.name.clone(), id)],
            phase: None,
            span: decl.span,
        });
        self.fns[k].function = Some(self.model.functions.len() - 1);
    }

    /// `partial d(f)/d(x) = e`: `f` a user function, `x` one of its parameters.
    pub fn lower_partial(&mut self, d: &ast::PartialDecl, scope: &Scope) {
        let ctx0 = Ctx::in_scope(scope);
        let k = match self.lookup(&ctx0, &d.of.name).map(|s| s.sym) {
            Some(Sym::Fn(k)) => k,
            Some(s) => {
                self.emit(
                    Diagnostic::error(
                        codes::WRONG_KIND,
                        format!(
                            "`partial d({})`: `{}` is {}, not a function",
                            d.of.name,
                            d.of.name,
                            s.describe()
                        ),
                    )
                    .with_primary(d.of.span, "expected a function"),
                );
                return;
            }
            None => {
                self.unknown_name(&ctx0, &d.of.name, d.of.span, &[]);
                return;
            }
        };
        let params = self.fns[k].params.clone();
        let Some(j) = params.iter().position(|(n, _)| *n == d.wrt.name) else {
            let mut e = Diagnostic::error(
                codes::UNKNOWN_NAME,
                format!("function `{}` has no parameter `{}`", d.of.name, d.wrt.name),
            )
            .with_primary(d.wrt.span, "not a parameter");
            if let Some(s) =
                super::suggest::did_you_mean(&d.wrt.name, params.iter().map(|p| p.0.as_str()))
            {
                e = e.with_hint(format!("did you mean `{s}`?"));
            }
            self.emit(e);
            return;
        };
        let Some(function) = self.fns[k].function else {
            return;
        };
        let locals: Vec<(String, Typed)> = params
            .iter()
            .enumerate()
            .map(|(i, (n, u))| (n.clone(), Typed::scalar(self.b.var(VarRef::Arg(i)), u.dim)))
            .collect();
        let mut ctx = Ctx {
            locals,
            ..Ctx::in_scope(&self.fns[k].scope)
        };
        let Some((value, dim)) = self.lower_scalar(&mut ctx, &d.value) else {
            return;
        };
        let out = self.fns[k].result_dim;
        if let Some(od) = out {
            let want = od.div(params[j].1.dim);
            if want != dim {
                self.emit(
                    Diagnostic::error(
                        codes::UNIT_MISMATCH,
                        format!(
                            "`d({})/d({})` should have unit `{want}`, found `{dim}`",
                            d.of.name, d.wrt.name
                        ),
                    )
                    .with_primary(d.value.span, format!("this has unit `{dim}`")),
                );
                return;
            }
        }
        self.model.partials.push(ir::DeclaredPartial {
            function,
            output: 0,
            input: j,
            value,
            span: d.span,
        });
    }
}
