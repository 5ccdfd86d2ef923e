//! Checking and lowering one expression: dimension inference of every node
//! and construction of its (constant-folded) IR, in one walk.
//!
//! A walk returns `None` after reporting an error; callers then give up on
//! the enclosing expression silently, so one mistake gives one diagnostic.

use super::codes;
use super::scope::{Checker, Ctx, Sym, Symbol, Typed, Val};
use super::suggest::did_you_mean;
use super::unit_expr::resolve_unit;
use super::units::Dim;
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{BinOp, ExprId, UnOp, VarRef};
use crate::syntax::ast;
use crate::syntax::limits::MAX_LOWER_DEPTH;

impl<'a> Checker<'a> {
    /// `A dimension mismatch: expected X, found Y`, labelling both sides.
    pub fn mismatch(&mut self, what: &str, a: (Span, Dim), b: (Span, Dim)) {
        self.emit(
            Diagnostic::error(
                codes::UNIT_MISMATCH,
                format!(
                    "unit mismatch in {what}: `{}` and `{}`",
                    a.1.show(),
                    b.1.show()
                ),
            )
            .with_primary(b.0, format!("this has unit `{}`", b.1.show()))
            .with_label(a.0, format!("this has unit `{}`", a.1.show())),
        );
    }

    /// Checks and lowers `e`, within the depth budget
    /// ([`MAX_LOWER_DEPTH`]): inlined functions and `let`s or constants
    /// lowered on first use nest this walk deeper than the tree the parser
    /// bounded, so the nesting is counted here (E113 past it).
    pub fn lower(&mut self, ctx: &mut Ctx, e: &ast::Expr) -> Option<Typed> {
        if self.lower_depth >= MAX_LOWER_DEPTH {
            if !std::mem::replace(&mut self.depth_reported, true) {
                self.emit(
                    Diagnostic::error(
                        codes::TOO_DEEP,
                        format!(
                            "expression more than {MAX_LOWER_DEPTH} levels deep once functions and definitions are expanded"
                        ),
                    )
                    .with_primary(e.span, "the limit is reached here")
                    .with_note("each call of a `fn` expands its body in place, and a `let` or `const` brings in the expression that defines it")
                    .with_hint("break the chain of definitions or calls, e.g. with a `param` or a `design` variable"),
                );
            }
            return None;
        }
        self.lower_depth += 1;
        let r = self.lower_node(ctx, e);
        self.lower_depth -= 1;
        r
    }

    fn lower_node(&mut self, ctx: &mut Ctx, e: &ast::Expr) -> Option<Typed> {
        use ast::ExprKind as K;
        match &e.kind {
            // number = inf | decimal
            K::Number(v) => {
                self.check_literal(*v, e.span)?;
                Some(Typed {
                    val: Val::S(self.b.konst(*v)),
                    dim: Dim::NONE,
                    bare: true,
                })
            }
            // quantity = { number ~ unit }
            K::Quantity { value, unit } => {
                self.check_literal(*value, e.span)?;
                let u = match resolve_unit(unit) {
                    Ok(u) => u,
                    Err(d) => {
                        self.emit(d);
                        return None;
                    }
                };
                let v = u.to_si(*value);
                Some(Typed::scalar(self.b.konst(v), u.dim))
            }
            K::Str(_) => {
                self.emit(
                    Diagnostic::error(codes::WRONG_KIND, "a string is not a value")
                        .with_primary(e.span, "expected a number or an expression"),
                );
                None
            }
            K::Ident(id) => self.resolve_ident(ctx, id),
            K::Field { base, field } => self.lower_field(ctx, base, field, e.span),
            K::Index { base, index } => self.lower_index(ctx, base, index),
            K::Call { callee, args } => self.lower_call(ctx, callee, args, e.span),
            K::Unary { op, operand } => {
                let x = self.lower(ctx, operand)?;
                match op {
                    ast::UnaryOp::Neg => Some(self.map_unary(x, UnOp::Neg)),
                    ast::UnaryOp::Not => {
                        self.require_dimensionless(&x, operand.span, "`not`")?;
                        Some(self.map_unary(x, UnOp::Not))
                    }
                }
            }
            K::Binary { op, lhs, rhs } => self.lower_binary(ctx, *op, lhs, rhs),
            K::Compare { op, lhs, rhs } => {
                let a = self.lower(ctx, lhs)?;
                let b = self.lower(ctx, rhs)?;
                if a.dim != b.dim {
                    self.mismatch("a comparison", (lhs.span, a.dim), (rhs.span, b.dim));
                    return None;
                }
                let bop = match op {
                    ast::CmpOp::Lt => BinOp::Lt,
                    ast::CmpOp::Le => BinOp::Le,
                    ast::CmpOp::Gt => BinOp::Gt,
                    ast::CmpOp::Ge => BinOp::Ge,
                    ast::CmpOp::Eq => BinOp::Eq,
                    ast::CmpOp::Ne => BinOp::Ne,
                };
                let mut r = self.zip(a, b, e.span, |bd, x, y| bd.binary(bop, x, y))?;
                r.dim = Dim::NONE;
                Some(r)
            }
            // if_expr = { "if" ~ expr ~ "then" ~ expr ~ "else" ~ expr }
            K::If { cond, then, else_ } => {
                let c = self.lower_scalar(ctx, cond)?;
                let a = self.lower(ctx, then);
                let b = self.lower(ctx, else_);
                let (a, b) = (a?, b?);
                if !c.1.is_dimensionless() {
                    self.not_dimensionless(cond.span, c.1, "an `if` condition");
                    return None;
                }
                if a.dim != b.dim {
                    self.mismatch(
                        "the branches of `if`",
                        (then.span, a.dim),
                        (else_.span, b.dim),
                    );
                    return None;
                }
                let dim = a.dim;
                let mut r = self.zip(a, b, e.span, |bd, x, y| bd.select(c.0, x, y))?;
                r.dim = dim;
                Some(r)
            }
            // vector = { "[" ~ (expr ~ ("," ~ expr)*)? ~ "]" }
            K::Vector(items) => {
                let mut ids = vec![];
                let mut dim: Option<(Dim, Span)> = None;
                let mut bare = true;
                let mut ok = true;
                for it in items {
                    let Some((id, d, b)) = self.lower_scalar_bare(ctx, it) else {
                        ok = false;
                        continue;
                    };
                    bare &= b;
                    match dim {
                        None => dim = Some((d, it.span)),
                        Some((d0, s0)) if d0 != d => {
                            self.mismatch("a vector", (s0, d0), (it.span, d));
                            ok = false;
                        }
                        _ => {}
                    }
                    ids.push(id);
                }
                if !ok {
                    return None;
                }
                Some(Typed {
                    val: Val::V(ids),
                    dim: dim.map_or(Dim::NONE, |d| d.0),
                    bare,
                })
            }
        }
    }

    /// Rejects a literal that overflowed (`1e400`) or is not a number.
    fn check_literal(&mut self, v: f64, span: Span) -> Option<()> {
        if v.is_nan() || (v.is_infinite() && !self.text(span).trim_start().starts_with("inf")) {
            self.emit(
                Diagnostic::error(codes::BAD_NUMBER, "number out of range")
                    .with_primary(span, "this does not fit in a 64-bit float")
                    .with_hint(
                        "the largest finite value is about 1.8e308; write `inf` for no bound",
                    ),
            );
            return None;
        }
        Some(())
    }

    pub fn lower_scalar(&mut self, ctx: &mut Ctx, e: &ast::Expr) -> Option<(ExprId, Dim)> {
        self.lower_scalar_bare(ctx, e).map(|(a, b, _)| (a, b))
    }

    pub fn lower_scalar_bare(
        &mut self,
        ctx: &mut Ctx,
        e: &ast::Expr,
    ) -> Option<(ExprId, Dim, bool)> {
        let t = self.lower(ctx, e)?;
        match t.val {
            Val::S(id) => Some((id, t.dim, t.bare)),
            Val::V(v) => {
                self.emit(
                    Diagnostic::error(codes::INDEX, "expected a scalar, found a vector")
                        .with_primary(e.span, format!("this is a vector of {} values", v.len()))
                        .with_hint("index it (`v[0]`) or reduce it (`sum(v)`, `norm(v)`)"),
                );
                None
            }
        }
    }

    pub fn not_dimensionless(&mut self, span: Span, dim: Dim, what: &str) {
        self.emit(
            Diagnostic::error(
                codes::NOT_DIMENSIONLESS,
                format!("{what} must be dimensionless"),
            )
            .with_primary(span, format!("this has unit `{dim}`"))
            .with_hint("divide by a reference value to make it dimensionless"),
        );
    }

    pub fn require_dimensionless(&mut self, t: &Typed, span: Span, what: &str) -> Option<()> {
        if t.dim.is_dimensionless() {
            Some(())
        } else {
            self.not_dimensionless(span, t.dim, &format!("the operand of {what}"));
            None
        }
    }

    pub fn map_unary(&mut self, x: Typed, op: UnOp) -> Typed {
        let val = match x.val {
            Val::S(a) => Val::S(self.b.unary(op, a)),
            Val::V(v) => Val::V(v.into_iter().map(|a| self.b.unary(op, a)).collect()),
        };
        Typed {
            val,
            dim: x.dim,
            bare: x.bare,
        }
    }

    /// Element-wise combination with scalar broadcast; the result keeps `a`'s
    /// dimension (callers set it).
    pub fn zip(
        &mut self,
        a: Typed,
        b: Typed,
        span: Span,
        mut f: impl FnMut(&mut super::builder::Builder, ExprId, ExprId) -> ExprId,
    ) -> Option<Typed> {
        let bare = a.bare && b.bare;
        let val = match (a.val, b.val) {
            (Val::S(x), Val::S(y)) => Val::S(f(&mut self.b, x, y)),
            (Val::S(x), Val::V(v)) => Val::V(v.into_iter().map(|y| f(&mut self.b, x, y)).collect()),
            (Val::V(v), Val::S(y)) => Val::V(v.into_iter().map(|x| f(&mut self.b, x, y)).collect()),
            (Val::V(v), Val::V(w)) => {
                if v.len() != w.len() {
                    self.emit(
                        Diagnostic::error(
                            codes::INDEX,
                            format!("vectors of different lengths ({} and {})", v.len(), w.len()),
                        )
                        .with_primary(span, "in this operation"),
                    );
                    return None;
                }
                Val::V(
                    v.into_iter()
                        .zip(w)
                        .map(|(x, y)| f(&mut self.b, x, y))
                        .collect(),
                )
            }
        };
        Some(Typed {
            val,
            dim: a.dim,
            bare,
        })
    }

    fn lower_binary(
        &mut self,
        ctx: &mut Ctx,
        op: ast::BinOp,
        lhs: &ast::Expr,
        rhs: &ast::Expr,
    ) -> Option<Typed> {
        let span = lhs.span.to(rhs.span);
        let a = self.lower(ctx, lhs);
        let b = self.lower(ctx, rhs);
        let (a, b) = (a?, b?);
        match op {
            ast::BinOp::Add | ast::BinOp::Sub => {
                if a.dim != b.dim {
                    let what = if op == ast::BinOp::Add {
                        "an addition"
                    } else {
                        "a subtraction"
                    };
                    self.mismatch(what, (lhs.span, a.dim), (rhs.span, b.dim));
                    return None;
                }
                let bop = if op == ast::BinOp::Add {
                    BinOp::Add
                } else {
                    BinOp::Sub
                };
                self.zip(a, b, span, |bd, x, y| bd.binary(bop, x, y))
            }
            ast::BinOp::Mul | ast::BinOp::Div => {
                let dim = if op == ast::BinOp::Mul {
                    a.dim.mul(b.dim)
                } else {
                    a.dim.div(b.dim)
                };
                let bop = if op == ast::BinOp::Mul {
                    BinOp::Mul
                } else {
                    BinOp::Div
                };
                let mut r = self.zip(a, b, span, |bd, x, y| bd.binary(bop, x, y))?;
                r.dim = dim;
                Some(r)
            }
            ast::BinOp::And | ast::BinOp::Or => {
                self.require_dimensionless(&a, lhs.span, "`and`/`or`")?;
                self.require_dimensionless(&b, rhs.span, "`and`/`or`")?;
                let bop = if op == ast::BinOp::And {
                    BinOp::And
                } else {
                    BinOp::Or
                };
                self.zip(a, b, span, |bd, x, y| bd.binary(bop, x, y))
            }
            ast::BinOp::Pow => self.power(a, b, lhs.span, rhs.span),
        }
    }

    /// `a ^ b`: an integer constant exponent gives `Powi` and scales the
    /// dimension; a dimensioned base needs a constant exponent that keeps the
    /// exponents integer.
    pub fn power(&mut self, a: Typed, b: Typed, sa: Span, sb: Span) -> Option<Typed> {
        let Val::S(e) = b.val else {
            self.emit(
                Diagnostic::error(codes::INDEX, "the exponent must be a scalar")
                    .with_primary(sb, "a vector"),
            );
            return None;
        };
        if !b.dim.is_dimensionless() {
            self.not_dimensionless(sb, b.dim, "an exponent");
            return None;
        }
        let c = self.b.as_const(e);
        let bare = a.bare && b.bare;
        if let Some(c) = c {
            if c.fract() == 0.0 && c.abs() < 1e9 {
                let n = c as i32;
                let dim = a.dim.powi(n);
                let t = self.map_ids(a, |bd, x| bd.powi(x, n));
                return Some(Typed { dim, bare, ..t });
            }
            if !a.dim.is_dimensionless() {
                let twice = 2.0 * c;
                if twice.fract() == 0.0 {
                    if let Some(root) = a.dim.sqrt() {
                        let dim = root.powi(twice as i32);
                        let t = self.map_ids(a, |bd, x| bd.binary(BinOp::Pow, x, e));
                        return Some(Typed { dim, bare, ..t });
                    }
                }
                self.bad_power(sa, a.dim, &format!("the exponent {c} is not an integer"));
                return None;
            }
        } else if !a.dim.is_dimensionless() {
            self.bad_power(sa, a.dim, "the exponent is not a constant");
            return None;
        }
        let t = self.map_ids(a, |bd, x| bd.binary(BinOp::Pow, x, e));
        Some(Typed {
            dim: Dim::NONE,
            bare,
            ..t
        })
    }

    fn bad_power(&mut self, span: Span, dim: Dim, why: &str) {
        self.emit(
            Diagnostic::error(
                codes::BAD_POWER,
                format!("cannot raise a value with unit `{dim}` to this power"),
            )
            .with_primary(span, format!("this has unit `{dim}`"))
            .with_note(format!(
                "{why}; a dimensioned base needs an integer exponent"
            ))
            .with_hint("make the base dimensionless (divide by a reference value)"),
        );
    }

    pub fn map_ids(
        &mut self,
        t: Typed,
        mut f: impl FnMut(&mut super::builder::Builder, ExprId) -> ExprId,
    ) -> Typed {
        let val = match t.val {
            Val::S(x) => Val::S(f(&mut self.b, x)),
            Val::V(v) => Val::V(v.into_iter().map(|x| f(&mut self.b, x)).collect()),
        };
        Typed { val, ..t }
    }

    fn lower_index(&mut self, ctx: &mut Ctx, base: &ast::Expr, index: &ast::Expr) -> Option<Typed> {
        let v = self.lower(ctx, base);
        let i = self.lower_scalar(ctx, index);
        let (v, (i, idim)) = (v?, i?);
        let Val::V(items) = v.val else {
            self.emit(
                Diagnostic::error(codes::INDEX, "only a vector can be indexed")
                    .with_primary(base.span, "this is a scalar"),
            );
            return None;
        };
        let k = self.b.as_const(i);
        let Some(k) = k.filter(|k| k.fract() == 0.0 && idim.is_dimensionless()) else {
            self.emit(
                Diagnostic::error(codes::INDEX, "a vector index must be a constant integer")
                    .with_primary(index.span, "not a constant integer"),
            );
            return None;
        };
        if k < 0.0 || k as usize >= items.len() {
            self.emit(
                Diagnostic::error(codes::INDEX, format!("index {k} is out of range")).with_primary(
                    index.span,
                    format!(
                        "the vector has {} elements (0 to {})",
                        items.len(),
                        items.len().saturating_sub(1)
                    ),
                ),
            );
            return None;
        }
        Some(Typed {
            val: Val::S(items[k as usize]),
            dim: v.dim,
            bare: v.bare,
        })
    }

    /// Looks a name up in the current phase, then the module, then the model.
    pub fn lookup(&self, ctx: &Ctx, name: &str) -> Option<Symbol> {
        if let Some(p) = ctx.scope.phase {
            if let Some(s) = self.phases[p].symbols.get(name) {
                return Some(*s);
            }
        }
        if let Some(m) = &ctx.scope.module {
            if let Some(s) = self.globals.get(&format!("{m}.{name}")) {
                return Some(*s);
            }
        }
        self.globals.get(name).copied()
    }

    /// Every name visible from `ctx`, for suggestions.
    pub fn visible_names(&self, ctx: &Ctx) -> Vec<String> {
        let mut v: Vec<String> = ctx.locals.iter().map(|(n, _)| n.clone()).collect();
        if let Some(p) = ctx.scope.phase {
            v.extend(self.phases[p].symbols.keys().cloned());
        }
        v.extend(self.globals.keys().cloned());
        v.sort();
        v
    }

    pub fn unknown_name(&mut self, ctx: &Ctx, name: &str, span: Span, extra: &[&str]) {
        let names = self.visible_names(ctx);
        let mut d = Diagnostic::error(codes::UNKNOWN_NAME, format!("unknown name `{name}`"))
            .with_primary(span, "not defined here");
        let cands = names
            .iter()
            .map(|s| s.as_str())
            .chain(extra.iter().copied());
        if let Some(s) = did_you_mean(name, cands) {
            d = d.with_hint(format!("did you mean `{s}`?"));
        }
        self.emit(d);
    }

    fn resolve_ident(&mut self, ctx: &mut Ctx, id: &ast::Ident) -> Option<Typed> {
        if let Some((_, t)) = ctx.locals.iter().rev().find(|(n, _)| *n == id.name) {
            return Some(t.clone());
        }
        match self.lookup(ctx, &id.name) {
            Some(s) => self.sym_value(ctx, s, &id.name, id.span),
            // The one built-in constant; a model's own `pi` (found above) shadows it.
            None if id.name == "pi" => {
                Some(Typed::scalar(self.b.konst(std::f64::consts::PI), Dim::NONE))
            }
            None => {
                self.unknown_name(ctx, &id.name, id.span, &["pi"]);
                None
            }
        }
    }

    /// The value of a symbol used as an expression.
    pub fn sym_value(&mut self, ctx: &mut Ctx, s: Symbol, name: &str, span: Span) -> Option<Typed> {
        let p = ctx.scope.phase;
        let var = |c: &mut Self, v: VarRef, dim: Dim| Some(Typed::scalar(c.b.var(v), dim));
        match s.sym {
            Sym::Slot(k) => self.slot_value(k, span),
            Sym::Time => {
                let d = p
                    .and_then(|p| self.phases[p].time_unit)
                    .map_or(Dim::TIME, |u| u.dim);
                var(self, VarRef::Time, d)
            }
            Sym::State(i) => {
                let d = self.phases[p?].states[i].1.dim;
                var(self, VarRef::State(i), d)
            }
            Sym::Control(i) => {
                let d = self.phases[p?].controls[i].1.dim;
                var(self, VarRef::Control(i), d)
            }
            Sym::Algebraic(i) => {
                let d = self.phases[p?].algebraics[i].1.dim;
                var(self, VarRef::Algebraic(i), d)
            }
            other => {
                let hint = match other {
                    Sym::Fn(_) | Sym::Table(_) => format!("call it: `{name}(...)`"),
                    Sym::Phase(_) => {
                        format!("name one of its variables: `{name}.x`, `{name}.duration`")
                    }
                    _ => "use one of its members".to_string(),
                };
                self.emit(
                    Diagnostic::error(
                        codes::WRONG_KIND,
                        format!("`{name}` is {}, not a value", other.describe()),
                    )
                    .with_primary(span, "used as a value here")
                    .with_label(s.span, "defined here")
                    .with_hint(hint),
                );
                None
            }
        }
    }

    fn lower_field(
        &mut self,
        ctx: &mut Ctx,
        base: &ast::Expr,
        field: &ast::Ident,
        span: Span,
    ) -> Option<Typed> {
        let ast::ExprKind::Ident(b) = &base.kind else {
            if let Some(t) = self.phase_graph_member(ctx, base, field, span) {
                return t;
            }
            self.emit(
                Diagnostic::error(
                    codes::WRONG_KIND,
                    "only a phase, a static block or an import has members",
                )
                .with_primary(base.span, "this has no members"),
            );
            return None;
        };
        if let Some(t) = self.graph_member(ctx, &b.name, &field.name, span) {
            return t;
        }
        if let Some(r) = self.static_member(&b.name, field, span) {
            return r;
        }
        if ctx.locals.iter().any(|(n, _)| *n == b.name) {
            self.emit(
                Diagnostic::error(codes::WRONG_KIND, format!("`{}` has no members", b.name))
                    .with_primary(base.span, "a value"),
            );
            return None;
        }
        let Some(s) = self.lookup(ctx, &b.name) else {
            self.unknown_name(ctx, &b.name, b.span, &[]);
            return None;
        };
        match s.sym {
            Sym::Alias => {
                let full = format!("{}.{}", b.name, field.name);
                match self.globals.get(&full).copied() {
                    Some(s2) => self.sym_value(ctx, s2, &full, span),
                    None => {
                        self.unknown_name(ctx, &full, span, &[]);
                        None
                    }
                }
            }
            Sym::Phase(p) => self.phase_member(ctx, p, field, span),
            Sym::Static => self.static_output(s.span, field, span),
            other => {
                self.emit(
                    Diagnostic::error(
                        codes::WRONG_KIND,
                        format!("`{}` is {} and has no members", b.name, other.describe()),
                    )
                    .with_primary(span, "member access here"),
                );
                None
            }
        }
    }

    /// `P.x`, `P.duration`, `P.t0`, `P.tf`.
    fn phase_member(
        &mut self,
        ctx: &mut Ctx,
        p: usize,
        field: &ast::Ident,
        span: Span,
    ) -> Option<Typed> {
        let pname = self.phases[p].name.clone();
        if ctx.outside {
            if let Some(q) = ctx.used_phase.filter(|&q| q != p) {
                let other = self.phases[q].name.clone();
                self.emit(
                    Diagnostic::error(
                        codes::OUTSIDE_PHASE,
                        format!("one term uses both phase `{other}` and phase `{pname}`"),
                    )
                    .with_primary(span, format!("phase `{pname}` here"))
                    .with_hint("split the expression into one term per phase"),
                );
                return None;
            }
            ctx.used_phase = Some(p);
        } else if ctx.scope.phase != Some(p) {
            self.emit(
                Diagnostic::error(
                    codes::OUTSIDE_PHASE,
                    format!(
                        "`{pname}.{}` is a variable of phase `{pname}`, used outside it",
                        field.name
                    ),
                )
                .with_primary(span, "not available here")
                .with_hint(
                    "phase variables are usable inside their phase, in the objective and in links",
                ),
            );
            return None;
        }
        let t = self.phases[p].time_unit.map_or(Dim::TIME, |u| u.dim);
        match field.name.as_str() {
            "duration" => return Some(Typed::scalar(self.b.var(VarRef::Duration), t)),
            "t0" => return Some(Typed::scalar(self.b.var(VarRef::T0), t)),
            "tf" => {
                let a = self.b.var(VarRef::T0);
                let d = self.b.var(VarRef::Duration);
                return Some(Typed::scalar(self.b.binary(BinOp::Add, a, d), t));
            }
            _ => {}
        }
        if ctx.outside && ctx.at.is_none() && ctx.bare_phase_ref.is_none() {
            ctx.bare_phase_ref = Some(span);
        }
        match self.phases[p].symbols.get(&field.name).copied() {
            Some(s) => {
                let mut inner = Ctx {
                    scope: super::scope::Scope {
                        phase: Some(p),
                        module: None,
                    },
                    ..Ctx::default()
                };
                self.sym_value(&mut inner, s, &field.name, span)
            }
            None => {
                let names: Vec<String> = self.phases[p].symbols.keys().cloned().collect();
                let mut d = Diagnostic::error(
                    codes::UNKNOWN_NAME,
                    format!("phase `{pname}` has no variable `{}`", field.name),
                )
                .with_primary(field.span, "unknown member");
                let cands = names
                    .iter()
                    .map(|s| s.as_str())
                    .chain(["duration", "t0", "tf"]);
                if let Some(s) = did_you_mean(&field.name, cands) {
                    d = d.with_hint(format!("did you mean `{pname}.{s}`?"));
                }
                self.emit(d);
                None
            }
        }
    }
}
