//! Calls: user functions (inlined), tables, the special forms `der`, `rate`,
//! `rate2`, `initial`, `final`, and the builtin library (math, vectors,
//! atmospheres).

use super::codes;
use super::scope::{Checker, Ctx, Sym, Typed, Val};
use super::units::{Dim, Unit};
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{BinOp, ExprId, UnOp, VarRef, Where};
use crate::syntax::ast;

/// Builtin names, for suggestions and the arity table.
pub const BUILTINS: &[&str] = &[
    "sqrt",
    "exp",
    "log",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "sinh",
    "cosh",
    "tanh",
    "abs",
    "atan2",
    "min",
    "max",
    "pow",
    "sum",
    "dot",
    "norm",
    "len",
    "us1976_T",
    "us1976_p",
    "us1976_rho",
    "us1976_a",
    "isa_T",
    "isa_p",
    "isa_rho",
    "isa_a",
    "result",
    "der",
    "rate",
    "rate2",
    "initial",
    "final",
];

fn unop(name: &str) -> Option<UnOp> {
    Some(match name {
        "sqrt" => UnOp::Sqrt,
        "exp" => UnOp::Exp,
        "log" => UnOp::Log,
        "sin" => UnOp::Sin,
        "cos" => UnOp::Cos,
        "tan" => UnOp::Tan,
        "asin" => UnOp::Asin,
        "acos" => UnOp::Acos,
        "atan" => UnOp::Atan,
        "sinh" => UnOp::Sinh,
        "cosh" => UnOp::Cosh,
        "tanh" => UnOp::Tanh,
        "abs" => UnOp::Abs,
        _ => return None,
    })
}

impl<'a> Checker<'a> {
    pub fn arity(&mut self, name: &str, expected: &str, found: usize, span: Span) {
        self.emit(
            Diagnostic::error(
                codes::ARITY,
                format!("`{name}` takes {expected}, found {found}"),
            )
            .with_primary(
                span,
                format!(
                    "{found} argument{} given",
                    if found == 1 { "" } else { "s" }
                ),
            ),
        );
    }

    fn no_named(&mut self, name: &str, args: &[ast::Arg]) -> Option<()> {
        if let Some(a) = args.iter().find(|a| a.name.is_some()) {
            self.emit(
                Diagnostic::error(codes::BAD_ARG, format!("`{name}` takes no named arguments"))
                    .with_primary(a.span, "named argument"),
            );
            return None;
        }
        Some(())
    }

    pub fn lower_call(
        &mut self,
        ctx: &mut Ctx,
        callee: &ast::Path,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        let name: String = callee
            .segments
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(".");
        if callee.segments.len() == 1 && !ctx.locals.iter().any(|(n, _)| *n == name) {
            if let Some(s) = self.lookup(ctx, &name) {
                return self.call_symbol(ctx, s.sym, &name, args, span, s.span);
            }
            return self.call_builtin(ctx, &name, args, span, callee.span);
        }
        match self.globals.get(&name).copied() {
            Some(s) => self.call_symbol(ctx, s.sym, &name, args, span, s.span),
            None => {
                self.unknown_name(ctx, &name, callee.span, BUILTINS);
                None
            }
        }
    }

    fn call_symbol(
        &mut self,
        ctx: &mut Ctx,
        sym: Sym,
        name: &str,
        args: &[ast::Arg],
        span: Span,
        def: Span,
    ) -> Option<Typed> {
        match sym {
            Sym::Fn(k) => self.call_user_fn(ctx, k, args, span),
            Sym::Table(k) => self.call_table(ctx, k, name, args, span),
            other => {
                self.emit(
                    Diagnostic::error(
                        codes::WRONG_KIND,
                        format!("`{name}` is {}, not a function", other.describe()),
                    )
                    .with_primary(span, "called here")
                    .with_label(def, "defined here"),
                );
                None
            }
        }
    }

    /// Inlines a user function: its body is checked with the parameters bound
    /// to the argument expressions (each argument's dimension must be the
    /// parameter's).
    fn call_user_fn(
        &mut self,
        ctx: &mut Ctx,
        k: usize,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        let (fname, params, decl, scope) = {
            let f = &self.fns[k];
            (
                f.decl.name.name.clone(),
                f.params.clone(),
                f.decl,
                f.scope.clone(),
            )
        };
        if args.len() != params.len() {
            let exp = format!(
                "{} argument{}",
                params.len(),
                if params.len() == 1 { "" } else { "s" }
            );
            self.arity(&fname, &exp, args.len(), span);
            return None;
        }
        let bound = self.bind_fn_args(ctx, &fname, &params, decl, args);
        let bound = bound.filter(|_| self.fns[k].ok)?;
        if self.fns[k].in_progress {
            self.emit(
                Diagnostic::error(codes::CYCLE, format!("function `{fname}` calls itself"))
                    .with_primary(span, "recursive call")
                    .with_hint("functions are inlined; recursion is not supported"),
            );
            return None;
        }
        let locals = params
            .iter()
            .map(|p| p.0.clone())
            .zip(bound.into_iter().flatten())
            .collect();
        let mut inner = Ctx {
            scope,
            locals,
            ..Ctx::default()
        };
        self.fns[k].in_progress = true;
        let r = self.lower(&mut inner, &decl.body);
        self.fns[k].in_progress = false;
        let mut r = r?;
        if let Some(u) = self.fns[k].result {
            if u.dim != r.dim {
                // Reported once at the declaration check; give no value here.
                return None;
            }
            r.dim = u.dim;
        }
        r.bare = false;
        Some(r)
    }

    /// The arguments of a call of a user function, bound to its parameters
    /// by position or name, each of the parameter's dimension; `None` if any
    /// is wrong (every argument is checked, so all the errors are reported).
    fn bind_fn_args(
        &mut self,
        ctx: &mut Ctx,
        fname: &str,
        params: &[(String, Unit)],
        decl: &ast::FnDecl,
        args: &[ast::Arg],
    ) -> Option<Vec<Option<Typed>>> {
        let mut bound: Vec<Option<Typed>> = vec![None; params.len()];
        let mut ok = true;
        for (i, a) in args.iter().enumerate() {
            let slot = match &a.name {
                Some(n) => match params.iter().position(|(p, _)| *p == n.name) {
                    Some(j) => j,
                    None => {
                        self.emit(
                            Diagnostic::error(
                                codes::BAD_ARG,
                                format!("`{fname}` has no parameter `{}`", n.name),
                            )
                            .with_primary(n.span, "unknown parameter")
                            .with_note(format!(
                                "parameters: {}",
                                params
                                    .iter()
                                    .map(|p| p.0.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )),
                        );
                        ok = false;
                        continue;
                    }
                },
                None => i,
            };
            let Some(t) = self.lower(ctx, &a.value) else {
                ok = false;
                continue;
            };
            let want = params[slot].1.dim;
            if t.dim != want {
                self.emit(
                    Diagnostic::error(
                        codes::UNIT_MISMATCH,
                        format!(
                            "argument `{}` of `{fname}` has unit `{}`, expected `{want}`",
                            params[slot].0, t.dim
                        ),
                    )
                    .with_primary(a.value.span, format!("this has unit `{}`", t.dim))
                    .with_label(
                        decl.params[slot].span,
                        format!("declared with unit `{want}`"),
                    ),
                );
                ok = false;
                continue;
            }
            if bound[slot].is_some() {
                self.emit(
                    Diagnostic::error(
                        codes::BAD_ARG,
                        format!("parameter `{}` given twice", params[slot].0),
                    )
                    .with_primary(a.span, "again here"),
                );
                ok = false;
            }
            bound[slot] = Some(t);
        }
        ok.then_some(bound)
    }

    fn call_table(
        &mut self,
        ctx: &mut Ctx,
        k: usize,
        name: &str,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        self.no_named(name, args)?;
        let n = self.tables[k].args.len();
        if args.len() != n {
            self.arity(
                name,
                &format!("{n} argument{}", if n == 1 { "" } else { "s" }),
                args.len(),
                span,
            );
            return None;
        }
        let mut xs = vec![];
        for (i, a) in args.iter().enumerate() {
            let (x, d) = self.lower_scalar(ctx, &a.value)?;
            let want = self.tables[k].args[i].dim;
            if d != want {
                self.emit(
                    Diagnostic::error(
                        codes::UNIT_MISMATCH,
                        format!(
                            "argument {} of table `{name}` has unit `{d}`, expected `{want}`",
                            i + 1
                        ),
                    )
                    .with_primary(a.value.span, format!("this has unit `{d}`")),
                );
                return None;
            }
            xs.push(x);
        }
        let t = self.tables[k].ir?;
        let out = self.tables[k].out.dim;
        let id = if n == 1 {
            self.b.table1(t, xs[0])
        } else {
            self.b.table2(t, xs[0], xs[1])
        };
        Some(Typed::scalar(id, out))
    }

    fn positional(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        args: &[ast::Arg],
        n: usize,
        span: Span,
    ) -> Option<Vec<Typed>> {
        self.no_named(name, args)?;
        if args.len() != n {
            self.arity(
                name,
                &format!("{n} argument{}", if n == 1 { "" } else { "s" }),
                args.len(),
                span,
            );
            return None;
        }
        let mut out = vec![];
        let mut ok = true;
        for a in args {
            match self.lower(ctx, &a.value) {
                Some(t) => out.push(t),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn phase_var_arg(
        &mut self,
        ctx: &Ctx,
        name: &str,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<(usize, &'static str, usize)> {
        if args.len() != 1 {
            self.arity(name, "1 argument", args.len(), span);
            return None;
        }
        let a = &args[0].value;
        let ast::ExprKind::Ident(id) = &a.kind else {
            self.emit(
                Diagnostic::error(
                    codes::NOT_A_STATE,
                    format!("`{name}(...)` takes a variable name"),
                )
                .with_primary(a.span, "expected a name"),
            );
            return None;
        };
        let Some(p) = ctx.scope.phase else {
            self.emit(
                Diagnostic::error(
                    codes::OUTSIDE_PHASE,
                    format!("`{name}(...)` is only available inside a phase"),
                )
                .with_primary(span, "outside a phase"),
            );
            return None;
        };
        match self.phases[p].symbols.get(&id.name).map(|s| s.sym) {
            Some(Sym::State(i)) => Some((p, "state", i)),
            Some(Sym::Control(i)) => Some((p, "control", i)),
            Some(_) => Some((p, "other", 0)),
            None => {
                self.unknown_name(ctx, &id.name, id.span, &[]);
                None
            }
        }
    }

    fn call_builtin(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        args: &[ast::Arg],
        span: Span,
        cspan: Span,
    ) -> Option<Typed> {
        if let Some(op) = unop(name) {
            return self.unary_builtin(ctx, op, name, args, span);
        }
        match name {
            "der" | "rate" | "rate2" => self.rate_builtin(ctx, name, args, span),
            "initial" | "final" => self.end_builtin(ctx, name, args, span),
            "atan2" => {
                let mut v = self.positional(ctx, name, args, 2, span)?;
                let (x, y) = (v.pop()?, v.pop()?);
                if x.dim != y.dim {
                    self.mismatch(
                        "`atan2`",
                        (args[0].value.span, y.dim),
                        (args[1].value.span, x.dim),
                    );
                    return None;
                }
                let mut r = self.zip(y, x, span, |b, p, q| b.binary(BinOp::Atan2, p, q))?;
                r.dim = Dim::NONE;
                Some(r)
            }
            "pow" => {
                let mut v = self.positional(ctx, name, args, 2, span)?;
                let (e, b) = (v.pop()?, v.pop()?);
                self.power(b, e, args[0].value.span, args[1].value.span)
            }
            "min" | "max" => self.min_max_builtin(ctx, name, args, span),
            "result" => self.result_value(args, span),
            "sum" | "norm" | "len" => self.reduce_builtin(ctx, name, args, span),
            "dot" => self.dot_builtin(ctx, args, span),
            _ if name.starts_with("us1976_") || name.starts_with("isa_") => {
                self.atmosphere_builtin(ctx, name, args, span, cspan)
            }
            "integral" => {
                self.emit(
                    Diagnostic::error(
                        codes::OBJECTIVE,
                        "`integral(...)` is only available as a term of the objective",
                    )
                    .with_primary(span, "not available here"),
                );
                None
            }
            _ => {
                self.unknown_builtin(ctx, name, cspan);
                None
            }
        }
    }

    /// `abs`, `sqrt` (of a unit with even exponents) and the functions of a
    /// dimensionless argument (`exp`, `sin`, …).
    fn unary_builtin(
        &mut self,
        ctx: &mut Ctx,
        op: UnOp,
        name: &str,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        let t = self.positional(ctx, name, args, 1, span)?.pop()?;
        let dim = match op {
            UnOp::Abs => t.dim,
            UnOp::Sqrt => match t.dim.sqrt() {
                Some(d) => d,
                None => {
                    self.emit(
                        Diagnostic::error(
                            codes::BAD_POWER,
                            format!("`sqrt` of a value with unit `{}`", t.dim),
                        )
                        .with_primary(args[0].value.span, "an odd power of a base unit")
                        .with_note(
                            "the square root of this unit is not a unit with integer exponents",
                        ),
                    );
                    return None;
                }
            },
            _ => {
                if !t.dim.is_dimensionless() {
                    self.not_dimensionless(
                        args[0].value.span,
                        t.dim,
                        &format!("the argument of `{name}`"),
                    );
                    return None;
                }
                Dim::NONE
            }
        };
        let bare = t.bare;
        let r = self.map_unary(t, op);
        Some(Typed { dim, bare, ..r })
    }

    /// `der(state)`, `rate(control)`, `rate2(control)`: the variable's unit
    /// per time (per time squared).
    fn rate_builtin(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        let (_, kind, i) = self.phase_var_arg(ctx, name, args, span)?;
        let p = ctx.scope.phase?;
        let t = self.phases[p].time_unit.map_or(Dim::TIME, |u| u.dim);
        let (ok_kind, v, d) = match (name, kind) {
            ("der", "state") => (
                true,
                VarRef::StateRate(i),
                self.phases[p].states[i].1.dim.div(t),
            ),
            ("rate", "control") => (
                true,
                VarRef::ControlRate(i),
                self.phases[p].controls[i].1.dim.div(t),
            ),
            ("rate2", "control") => (
                true,
                VarRef::ControlRate2(i),
                self.phases[p].controls[i].1.dim.div(t.powi(2)),
            ),
            _ => (false, VarRef::Time, Dim::NONE),
        };
        if !ok_kind {
            let want = if name == "der" {
                "a state"
            } else {
                "a control"
            };
            self.emit(
                Diagnostic::error(codes::NOT_A_STATE, format!("`{name}(...)` needs {want}"))
                    .with_primary(args[0].value.span, format!("not {want}")),
            );
            return None;
        }
        Some(Typed::scalar(self.b.var(v), d))
    }

    /// `initial(...)` / `final(...)` in the objective or a link: the end
    /// of the phase where the term is taken (one end per term).
    fn end_builtin(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        if !ctx.outside {
            self.emit(
                Diagnostic::error(
                    codes::OUTSIDE_PHASE,
                    format!("`{name}(...)` is only meaningful in the objective or a link"),
                )
                .with_primary(span, "not available here")
                .with_hint("inside a phase, write an `initial`/`final` constraint instead"),
            );
            return None;
        }
        let at = if name == "initial" {
            Where::Initial
        } else {
            Where::Final
        };
        if ctx.at.is_some_and(|a| a != at) {
            self.emit(
                Diagnostic::error(
                    codes::OBJECTIVE,
                    "one term mixes `initial(...)` and `final(...)`",
                )
                .with_primary(span, "here")
                .with_hint("write them as separate terms"),
            );
            return None;
        }
        ctx.at = Some(at);
        self.positional(ctx, name, args, 1, span)?.pop()
    }

    /// `min`/`max`: of one vector, its least/greatest element; otherwise
    /// element-wise over two or more arguments of one unit.
    fn min_max_builtin(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        self.no_named(name, args)?;
        let op = if name == "min" {
            BinOp::Min
        } else {
            BinOp::Max
        };
        let mut vals = vec![];
        for a in args {
            vals.push((self.lower(ctx, &a.value)?, a.value.span));
        }
        if vals.len() == 1 {
            if let Val::V(items) = &vals[0].0.val {
                let dim = vals[0].0.dim;
                let id = self.fold(items, op, span)?;
                return Some(Typed::scalar(id, dim));
            }
        }
        if vals.len() < 2 {
            self.arity(
                name,
                "at least 2 arguments (or one vector)",
                vals.len(),
                span,
            );
            return None;
        }
        let (mut acc, s0) = vals[0].clone();
        for (t, s) in vals.into_iter().skip(1) {
            if t.dim != acc.dim {
                self.mismatch(&format!("`{name}`"), (s0, acc.dim), (s, t.dim));
                return None;
            }
            let dim = acc.dim;
            acc = self.zip(acc, t, span, |b, x, y| b.binary(op, x, y))?;
            acc.dim = dim;
        }
        Some(acc)
    }

    /// `sum`, `norm` (Euclidean) and `len` of a vector.
    fn reduce_builtin(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        args: &[ast::Arg],
        span: Span,
    ) -> Option<Typed> {
        let t = self.positional(ctx, name, args, 1, span)?.pop()?;
        let items = t.ids();
        match name {
            "len" => Some(Typed {
                val: Val::S(self.b.konst(items.len() as f64)),
                dim: Dim::NONE,
                bare: false,
            }),
            "sum" => Some(Typed::scalar(self.fold(&items, BinOp::Add, span)?, t.dim)),
            _ => {
                let sq: Vec<ExprId> = items.iter().map(|&x| self.b.powi(x, 2)).collect();
                let s = self.fold(&sq, BinOp::Add, span)?;
                Some(Typed::scalar(self.b.unary(UnOp::Sqrt, s), t.dim))
            }
        }
    }

    /// `dot(x, y)` of two vectors of one length.
    fn dot_builtin(&mut self, ctx: &mut Ctx, args: &[ast::Arg], span: Span) -> Option<Typed> {
        let mut v = self.positional(ctx, "dot", args, 2, span)?;
        let (y, x) = (v.pop()?, v.pop()?);
        let dim = x.dim.mul(y.dim);
        let (xi, yi) = (x.ids(), y.ids());
        if xi.len() != yi.len() {
            self.emit(
                Diagnostic::error(
                    codes::INDEX,
                    format!("`dot` of vectors of lengths {} and {}", xi.len(), yi.len()),
                )
                .with_primary(span, "lengths differ"),
            );
            return None;
        }
        let prods: Vec<ExprId> = xi
            .iter()
            .zip(&yi)
            .map(|(&a, &b)| self.b.binary(BinOp::Mul, a, b))
            .collect();
        Some(Typed::scalar(self.fold(&prods, BinOp::Add, span)?, dim))
    }

    /// `us1976_*(h)` / `isa_*(h)` of a scalar altitude in `m`.
    fn atmosphere_builtin(
        &mut self,
        ctx: &mut Ctx,
        name: &str,
        args: &[ast::Arg],
        span: Span,
        cspan: Span,
    ) -> Option<Typed> {
        let h = self.positional(ctx, name, args, 1, span)?.pop()?;
        let Val::S(hid) = h.val else {
            self.emit(
                Diagnostic::error(codes::INDEX, "expected a scalar altitude")
                    .with_primary(args[0].value.span, "a vector"),
            );
            return None;
        };
        if h.dim != Dim::LENGTH {
            self.emit(
                Diagnostic::error(
                    codes::UNIT_MISMATCH,
                    format!("`{name}` takes an altitude in `m`, found `{}`", h.dim),
                )
                .with_primary(args[0].value.span, format!("this has unit `{}`", h.dim)),
            );
            return None;
        }
        match self.atmosphere_call(name, hid, cspan) {
            Some(t) => Some(t),
            None => {
                self.unknown_builtin(ctx, name, cspan);
                None
            }
        }
    }

    fn unknown_builtin(&mut self, ctx: &Ctx, name: &str, span: Span) {
        self.unknown_name(ctx, name, span, BUILTINS);
    }

    /// Left fold of a non-empty list with a binary operation.
    fn fold(&mut self, items: &[ExprId], op: BinOp, span: Span) -> Option<ExprId> {
        let Some((&first, rest)) = items.split_first() else {
            self.emit(
                Diagnostic::error(codes::INDEX, "empty vector")
                    .with_primary(span, "needs at least one element"),
            );
            return None;
        };
        Some(rest.iter().fold(first, |acc, &x| self.b.binary(op, acc, x)))
    }
}
