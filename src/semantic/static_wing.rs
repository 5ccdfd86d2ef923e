//! `wing NAME { … }` inside a static block → [`ir::WingDef`].
//!
//! Fields (docs/language.md, "Static blocks"): `span` (a length: a constant or a scalar
//! design variable), `chord` and `xshear` (lengths), `twist` (an angle), each
//! `bspline(points, knots = [...])` (order from the multiplicity of the first knot; without
//! `knots` a clamped cubic with uniform interior knots, order `min(4, n)`), or
//! `linear(root, tip)`; `mesh = panels(spanwise = N, chordwise = M, spacing = cosine |
//! uniform)`. The control points are constants or design-variable elements.

use super::codes;
use super::scope::{Checker, Ctx, Val};
use super::units::{Dim, Unit};
use crate::diagnostics::{Diagnostic, Span};
use crate::interp::bspline::BSplineBasis;
use crate::ir::{self, ExprId, ExprNode, Source, SplineDef, VarRef, WingSpacing};
use crate::syntax::ast;
use crate::syntax::limits::{
    MAX_BSPLINE_ORDER, MAX_BSPLINE_POINTS, MAX_CHORDWISE_PANELS, MAX_PANELS, MAX_SPANWISE_PANELS,
};

fn dim_name(d: Dim) -> &'static str {
    if d == Dim::LENGTH {
        "a length"
    } else {
        "an angle"
    }
}

impl<'a> Checker<'a> {
    pub(super) fn bad_wing(&mut self, span: Span, msg: impl Into<String>, label: &str) {
        self.emit(Diagnostic::error(codes::STATIC_BAD_OBJECT, msg).with_primary(span, label));
    }

    /// A constant or a design-variable element.
    fn source_of(&mut self, id: ExprId, span: Span, what: &str) -> Option<Source> {
        if let Some(v) = self.b.as_const(id) {
            return Some(Source::Const(v));
        }
        if let ExprNode::Var(VarRef::Design(i)) = self.b.arena.get(id) {
            return Some(Source::Design(*i));
        }
        self.bad_wing(
            span,
            format!("{what} must be constants or elements of a design variable"),
            "an expression",
        );
        None
    }

    fn sources_of(
        &mut self,
        ctx: &mut Ctx,
        e: &ast::Expr,
        dim: Dim,
        what: &str,
    ) -> Option<Vec<Source>> {
        let t = self.lower(ctx, e)?;
        if t.dim != dim && !(t.bare && dim == Dim::NONE) {
            self.emit(
                Diagnostic::error(
                    codes::UNIT_MISMATCH,
                    format!("{what} must be {}, found {}", dim_name(dim), t.dim.show()),
                )
                .with_primary(e.span, t.dim.show()),
            );
            return None;
        }
        let ids = match &t.val {
            Val::S(x) => vec![*x],
            Val::V(v) => v.clone(),
        };
        ids.into_iter()
            .map(|id| self.source_of(id, e.span, what))
            .collect()
    }

    /// `bspline(points, knots = …, order = …)` or `linear(root, tip)`.
    fn spline_field(&mut self, ctx: &mut Ctx, f: &ast::Setting, dim: Dim) -> Option<SplineDef> {
        let what = format!("the {} control points", f.key.name);
        let ast::ExprKind::Call { callee, args } = &f.value.kind else {
            self.bad_wing(
                f.value.span,
                format!(
                    "`{}` must be `bspline(points, knots = [...])` or `linear(root, tip)`",
                    f.key.name
                ),
                "not a spline",
            );
            return None;
        };
        let fname = callee.segments.last().map_or("", |s| s.name.as_str());
        let positional: Vec<&ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
        match fname {
            "linear" => {
                if positional.len() != 2 || args.len() != 2 {
                    self.bad_wing(f.value.span, "`linear(root, tip)` takes two values", "here");
                    return None;
                }
                let r = self.sources_of(ctx, &positional[0].value, dim, &what)?;
                let t = self.sources_of(ctx, &positional[1].value, dim, &what)?;
                if r.len() != 1 || t.len() != 1 {
                    self.bad_wing(
                        f.value.span,
                        "`linear(root, tip)` takes two scalars",
                        "here",
                    );
                    return None;
                }
                Some(SplineDef::linear(r[0], t[0]))
            }
            "bspline" => self.bspline_field(ctx, f, args, &positional, dim, &what),
            _ => {
                self.bad_wing(
                    callee.span,
                    format!(
                        "`{}` must be `bspline(...)` or `linear(...)`, not `{fname}(...)`",
                        f.key.name
                    ),
                    "unknown spline",
                );
                None
            }
        }
    }

    /// `bspline(points, knots = [...], order = k)` of the field `f` (`args`
    /// all its arguments, `positional` the unnamed ones).
    fn bspline_field(
        &mut self,
        ctx: &mut Ctx,
        f: &ast::Setting,
        args: &[ast::Arg],
        positional: &[&ast::Arg],
        dim: Dim,
        what: &str,
    ) -> Option<SplineDef> {
        if positional.len() != 1 {
            self.bad_wing(
                f.value.span,
                "`bspline(points, knots = [...])` takes one vector of control points",
                "here",
            );
            return None;
        }
        let points = self.sources_of(ctx, &positional[0].value, dim, what)?;
        let mut knots = None;
        let mut order = None;
        for a in args.iter().filter(|a| a.name.is_some()) {
            let key = a.name.as_ref().map_or("", |n| n.name.as_str());
            match key {
                "knots" => {
                    let t = self.eval_const(ctx, &a.value, Some(Unit::ONE), None, "a knot")?;
                    let v: Vec<f64> = t.ids().iter().filter_map(|&i| self.b.as_const(i)).collect();
                    knots = Some((v, a.value.span));
                }
                "order" => {
                    let o = self.eval_count(ctx, &a.value, "a B-spline order")?;
                    if o > MAX_BSPLINE_ORDER {
                        self.bad_wing(
                            a.value.span,
                            format!(
                                "the {} B-spline has order {o}; the highest order is {MAX_BSPLINE_ORDER}",
                                f.key.name
                            ),
                            "this order",
                        );
                        return None;
                    }
                    order = Some(o)
                }
                _ => {
                    self.bad_wing(
                        a.span,
                        format!("`bspline` has no argument `{key}`"),
                        "unknown argument",
                    );
                    return None;
                }
            }
        }
        let n = points.len();
        if n > MAX_BSPLINE_POINTS {
            self.bad_wing(
                positional[0].value.span,
                format!(
                    "the {} B-spline has {n} control points, more than the limit of {MAX_BSPLINE_POINTS}",
                    f.key.name
                ),
                "too many control points",
            );
            return None;
        }
        let (knots, order, kspan) = match knots {
            Some((k, ks)) => {
                let mult = k.iter().take_while(|&&v| Some(&v) == k.first()).count();
                (k, order.unwrap_or(mult), ks)
            }
            None => {
                let o = order.unwrap_or(n.min(4));
                match BSplineBasis::clamped_uniform(n, o) {
                    Ok(b) => (b.knots().to_vec(), o, f.value.span),
                    Err(e) => {
                        self.bad_wing(
                            f.value.span,
                            format!("the {} B-spline: {e}", f.key.name),
                            "here",
                        );
                        return None;
                    }
                }
            }
        };
        if order > MAX_BSPLINE_ORDER {
            self.bad_wing(
                kspan,
                format!(
                    "the {} B-spline has order {order}; the highest order is {MAX_BSPLINE_ORDER}",
                    f.key.name
                ),
                "this order",
            );
            return None;
        }
        match BSplineBasis::new(knots.clone(), order) {
            Err(e) => {
                self.bad_wing(
                    kspan,
                    format!("the {} B-spline: {e}", f.key.name),
                    "bad knots",
                );
                None
            }
            Ok(b) if b.n_points() != n => {
                self.emit(
                    Diagnostic::error(
                        codes::STATIC_BAD_OBJECT,
                        format!(
                            "the {} has {n} control points, but its knots (order {order}) need {}",
                            f.key.name,
                            b.n_points()
                        ),
                    )
                    .with_primary(positional[0].value.span, format!("{n} control points"))
                    .with_label(kspan, format!("{} knots", knots.len()))
                    .with_hint("control points = number of knots − order"),
                );
                None
            }
            Ok(_) => Some(SplineDef {
                points,
                knots,
                order,
            }),
        }
    }

    /// `panels(spanwise = N, chordwise = M, spacing = cosine | uniform)`.
    fn mesh_field(
        &mut self,
        ctx: &mut Ctx,
        f: &ast::Setting,
    ) -> Option<(usize, usize, WingSpacing)> {
        let ast::ExprKind::Call { callee, args } = &f.value.kind else {
            self.bad_wing(
                f.value.span,
                "`mesh` must be `panels(spanwise = N, chordwise = M, spacing = cosine)`",
                "here",
            );
            return None;
        };
        if callee.segments.last().map(|s| s.name.as_str()) != Some("panels") {
            self.bad_wing(callee.span, "`mesh` must be `panels(...)`", "here");
            return None;
        }
        let (mut ns, mut nc, mut sp) = (20, 2, WingSpacing::Cosine);
        for a in args {
            let key = a.name.as_ref().map_or("", |n| n.name.as_str());
            match key {
                "spanwise" | "chordwise" => {
                    let n = self.eval_count(ctx, &a.value, "a panel count")?;
                    if n == 0 {
                        self.bad_wing(
                            a.value.span,
                            format!("the mesh needs at least one {key} panel"),
                            "no panels",
                        );
                        return None;
                    }
                    let max = if key == "spanwise" {
                        MAX_SPANWISE_PANELS
                    } else {
                        MAX_CHORDWISE_PANELS
                    };
                    if n > max {
                        self.bad_wing(
                            a.value.span,
                            format!("{n} {key} panels is more than the limit of {max}"),
                            "too many panels",
                        );
                        return None;
                    }
                    if key == "spanwise" {
                        ns = n
                    } else {
                        nc = n
                    }
                }
                "spacing" => match &a.value.kind {
                    ast::ExprKind::Ident(i) if i.name == "cosine" => sp = WingSpacing::Cosine,
                    ast::ExprKind::Ident(i) if i.name == "uniform" => sp = WingSpacing::Uniform,
                    _ => {
                        self.bad_wing(
                            a.value.span,
                            "`spacing` is `cosine` or `uniform`",
                            "unknown spacing",
                        );
                        return None;
                    }
                },
                _ => {
                    self.bad_wing(
                        a.span,
                        "`panels` takes `spanwise = N, chordwise = M, spacing = cosine | uniform`",
                        "unknown argument",
                    );
                    return None;
                }
            }
        }
        if ns * nc > MAX_PANELS {
            self.bad_wing(
                f.value.span,
                format!(
                    "{ns} x {nc} = {} panels is more than the limit of {MAX_PANELS}",
                    ns * nc
                ),
                "too many panels",
            );
            return None;
        }
        Some((ns, nc, sp))
    }

    /// Checks a `wing` object definition.
    pub(super) fn lower_wing(
        &mut self,
        ctx: &mut Ctx,
        block: &str,
        o: &ast::ObjectDef,
    ) -> Option<ir::WingDef> {
        let mut span = None;
        let zero = SplineDef::linear(Source::Const(0.0), Source::Const(0.0));
        let (mut chord, mut xshear, mut twist) = (None, zero.clone(), zero);
        let mut mesh = (20, 2, WingSpacing::Cosine);
        let mut ok = true;
        for f in &o.fields {
            match f.key.name.as_str() {
                "span" => {
                    let v = self.sources_of(ctx, &f.value, Dim::LENGTH, "the span");
                    match v.as_deref() {
                        Some([s]) => {
                            if let Source::Const(b) = s {
                                if !(b.is_finite() && *b > 0.0) {
                                    self.bad_wing(
                                        f.value.span,
                                        format!("the span is {b} m; it must be positive"),
                                        "not a positive span",
                                    );
                                    ok = false;
                                }
                            }
                            span = Some(*s)
                        }
                        Some(_) => {
                            self.bad_wing(f.value.span, "the span must be a scalar", "a vector");
                            ok = false;
                        }
                        None => ok = false,
                    }
                }
                "chord" => match self.spline_field(ctx, f, Dim::LENGTH) {
                    Some(s) => chord = Some(s),
                    None => ok = false,
                },
                "xshear" => match self.spline_field(ctx, f, Dim::LENGTH) {
                    Some(s) => xshear = s,
                    None => ok = false,
                },
                "twist" => match self.spline_field(ctx, f, Dim::NONE) {
                    Some(s) => twist = s,
                    None => ok = false,
                },
                "mesh" => match self.mesh_field(ctx, f) {
                    Some(m) => mesh = m,
                    None => ok = false,
                },
                other => {
                    self.bad_wing(
                        f.key.span,
                        format!("a wing has no field `{other}` (fields: span, chord, xshear, twist, mesh)"),
                        "unknown field",
                    );
                    ok = false;
                }
            }
        }
        for (name, missing) in [("span", span.is_none()), ("chord", chord.is_none())] {
            if missing && ok {
                self.bad_wing(
                    o.name.span,
                    format!("wing `{}` needs a `{name}`", o.name.name),
                    "incomplete wing",
                );
                ok = false;
            }
        }
        if !ok {
            return None;
        }
        Some(ir::WingDef {
            name: format!("{block}.{}", o.name.name),
            span: span?,
            chord: chord?,
            xshear,
            twist,
            n_span: mesh.0,
            n_chord: mesh.1,
            spacing: mesh.2,
            location: self.line_of(o.span),
            span_src: o.span,
        })
    }

    /// `path:line` of a span.
    pub(super) fn line_of(&self, span: Span) -> String {
        let f = self.sources.file(span.file);
        let (l, _) = f.line_col(span.start as usize);
        format!("{}:{l}", f.path.display())
    }
}
