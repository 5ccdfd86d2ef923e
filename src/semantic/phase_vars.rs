//! Phase variables (time, states, controls, algebraics), control
//! parameterisations, transcriptions, and the phase right-hand side listed
//! as an [`ir::Function`].

use super::codes;
use super::scope::{Checker, Ctx};
use super::units::Unit;
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, Bounds, ExprId, VarRef, Where};
use crate::syntax::ast;
use crate::syntax::limits::{MAX_BSPLINE_ORDER, MAX_BSPLINE_POINTS, MAX_ORDER, MAX_SEGMENTS};
use std::collections::HashMap;

impl<'a> Checker<'a> {
    pub(super) fn lower_time(
        &mut self,
        ctx: &mut Ctx,
        v: &ast::VarDecl,
        u: Unit,
    ) -> Option<ir::TimeSpec> {
        let us = v.unit.as_ref().map(|u| u.span);
        let a = &v.attrs;
        let t0 = match &a.initial {
            None => Bounds::fixed(0.0),
            b => self.boundary(ctx, b.as_ref(), u, us)?,
        };
        if a.final_.is_some() || a.bounds.is_some() {
            let span = a
                .final_
                .as_ref()
                .map(|f| f.span)
                .or(a.bounds.as_ref().map(|b| b.span))
                .unwrap_or(v.span);
            self.emit(
                Diagnostic::error(
                    codes::BAD_TIME,
                    "the phase time takes `initial` and `duration`, not `final` or `in`",
                )
                .with_primary(span, "not allowed on `time`")
                .with_hint("write `duration in [a, b]`"),
            );
            return None;
        }
        let Some(dspec) = &a.duration else {
            self.emit(
                Diagnostic::error(
                    codes::BAD_TIME,
                    format!("the time `{}` has no duration", v.name.name),
                )
                .with_primary(v.span, "no `duration`")
                .with_hint("add `duration V` (fixed) or `duration in [a, b]` (free)"),
            );
            return None;
        };
        let mut duration = self.boundary(ctx, Some(dspec), u.as_difference(), us)?;
        if matches!(dspec.kind, ast::BoundaryKind::Free) {
            duration = Bounds {
                lower: 0.0,
                upper: f64::INFINITY,
            };
        }
        if duration.lower < 0.0 || duration.upper <= 0.0 {
            self.emit(
                Diagnostic::error(codes::BAD_TIME, "a phase duration must be positive")
                    .with_primary(
                        dspec.span,
                        format!("allows [{}, {}]", duration.lower, duration.upper),
                    ),
            );
            return None;
        }
        let duration_guess = match &a.guess {
            Some(ast::Guess {
                kind: ast::GuessKind::Values { from, to: None },
                ..
            }) => self.eval_scalar(ctx, from, Some(u.as_difference()), us, "a guess")?,
            Some(g) => {
                self.emit(
                    Diagnostic::error(codes::BAD_TIME, "a time's guess is one duration")
                        .with_primary(g.span, "not a single value")
                        .with_hint("write `guess 100 [s]`: the phase's duration"),
                );
                return None;
            }
            None if duration.upper.is_finite() => 0.5 * (duration.lower + duration.upper),
            None => {
                self.emit(
                    Diagnostic::error(
                        codes::BAD_TIME,
                        "an unbounded free duration needs a `guess`",
                    )
                    .with_primary(dspec.span, "no finite upper bound")
                    .with_hint("add `guess 100 [s]` or an upper bound"),
                );
                return None;
            }
        };
        let t0_guess = Self::default_guess(t0, Bounds::FREE, Bounds::FREE).start();
        let reference = self.reference(ctx, a.reference.as_ref(), u, us)?;
        let unit = if u.dim.is_dimensionless() { "1" } else { "s" };
        // Without a unit the time is in seconds, shown as such.
        let display = match v.unit {
            Some(_) => self.display_of(v.unit.as_ref(), Some(u), unit),
            None => ir::DisplayUnit::si(unit),
        };
        Some(ir::TimeSpec {
            name: v.name.name.clone(),
            t0,
            t0_guess,
            duration,
            duration_guess,
            reference,
            unit: unit.into(),
            display,
        })
    }

    pub(super) fn var_bounds(
        &mut self,
        ctx: &mut Ctx,
        v: &ast::VarDecl,
        u: Unit,
    ) -> Option<Bounds> {
        let us = v.unit.as_ref().map(|u| u.span);
        match &v.attrs.bounds {
            Some(b) => self.eval_bounds(ctx, b, Some(u), us),
            None => Some(Bounds::FREE),
        }
    }

    pub(super) fn lower_state(
        &mut self,
        ctx: &mut Ctx,
        v: &ast::VarDecl,
        i: usize,
        rate: Option<(Option<ExprId>, Span)>,
    ) -> Option<ir::State> {
        let p = ctx.scope.phase?;
        let u = self.phases[p].states[i].1;
        let us = v.unit.as_ref().map(|u| u.span);
        let a = &v.attrs;
        let bounds = self.var_bounds(ctx, v, u);
        let initial = self.boundary(ctx, a.initial.as_ref(), u, us);
        let final_ = self.boundary(ctx, a.final_.as_ref(), u, us);
        let (bounds, initial, final_) = (bounds?, initial?, final_?);
        let bspan = a.bounds.as_ref().map_or(v.span, |b| b.span);
        let s1 = self.check_within(
            a.initial.as_ref().map_or(v.span, |b| b.span),
            &format!("the initial value of `{}`", v.name.name),
            initial,
            bounds,
            bspan,
        );
        let s2 = self.check_within(
            a.final_.as_ref().map_or(v.span, |b| b.span),
            &format!("the final value of `{}`", v.name.name),
            final_,
            bounds,
            bspan,
        );
        let guess = match &a.guess {
            Some(g) => self.guess(ctx, g, u, us)?,
            None => Self::default_guess(initial, final_, bounds),
        };
        let reference = self.reference(ctx, a.reference.as_ref(), u, us)?;
        let ref0 = self.ref0(ctx, a.ref0.as_ref(), u, us)?;
        let defect_ref = match &a.defect_ref {
            Some(_) => self.reference(ctx, a.defect_ref.as_ref(), u, us)?,
            None => reference,
        };
        if let Some(cp) = &a.param {
            self.emit(
                Diagnostic::error(
                    codes::CONTROL_PARAM,
                    "only a control has a parameterisation",
                )
                .with_primary(cp.span, "on a state"),
            );
            return None;
        }
        let Some(rate) = rate else {
            self.emit(
                Diagnostic::error(
                    codes::NO_DER,
                    format!("state `{}` has no `der` equation", v.name.name),
                )
                .with_primary(v.name.span, "declared here")
                .with_hint(format!("add `der {} = ...`", v.name.name)),
            );
            return None;
        };
        let (rate, rate_span) = rate;
        let rate = rate?; // its equation failed (already reported)
        s1?;
        s2?;
        let unit = self.unit_display(v.unit.as_ref(), Some(u), u.dim);
        let display = self.display_of(v.unit.as_ref(), Some(u), &unit);
        Some(ir::State {
            name: v.name.name.clone(),
            unit,
            display,
            bounds,
            initial,
            final_,
            guess,
            reference,
            ref0,
            defect_ref,
            rate,
            span: v.span,
            rate_span,
        })
    }

    pub(super) fn lower_control(
        &mut self,
        ctx: &mut Ctx,
        v: &ast::VarDecl,
        i: usize,
        cons: &mut Vec<ir::Constraint>,
    ) -> Option<ir::Control> {
        let p = ctx.scope.phase?;
        let u = self.phases[p].controls[i].1;
        let us = v.unit.as_ref().map(|u| u.span);
        let a = &v.attrs;
        let bounds = self.var_bounds(ctx, v, u)?;
        let initial = self.boundary(ctx, a.initial.as_ref(), u, us)?;
        let final_ = self.boundary(ctx, a.final_.as_ref(), u, us)?;
        let leaf = self.b.var(VarRef::Control(i));
        for (b, at, spec) in [
            (initial, Where::Initial, &a.initial),
            (final_, Where::Final, &a.final_),
        ] {
            if b.lower.is_finite() || b.upper.is_finite() {
                let span = spec.as_ref().map_or(v.span, |s| s.span);
                let label = format!(
                    "{} {}",
                    if at == Where::Initial {
                        "initial"
                    } else {
                        "final"
                    },
                    self.text(span)
                );
                cons.push(ir::Constraint {
                    label,
                    expr: leaf,
                    bounds: b,
                    at,
                    reference: 1.0,
                    span,
                });
            }
        }
        let guess = match &a.guess {
            Some(g) => self.guess(ctx, g, u, us)?,
            None => Self::default_guess(initial, final_, bounds),
        };
        let bspan = a.bounds.as_ref().map_or(v.span, |b| b.span);
        if let Some(g) = &a.guess {
            for &x in &guess.values {
                if x < bounds.lower || x > bounds.upper {
                    self.out_of_bounds(
                        g.span,
                        &format!("the guess of `{}`", v.name.name),
                        x,
                        bounds,
                        bspan,
                    );
                    return None;
                }
            }
        }
        let reference = self.reference(ctx, a.reference.as_ref(), u, us)?;
        let ref0 = self.ref0(ctx, a.ref0.as_ref(), u, us)?;
        let param = match &a.param {
            None => ir::ControlParam::NodeWise {
                continuity: true,
                rate_continuity: true,
            },
            Some(cp) => self.control_param(ctx, cp)?,
        };
        let unit = self.unit_display(v.unit.as_ref(), Some(u), u.dim);
        let display = self.display_of(v.unit.as_ref(), Some(u), &unit);
        Some(ir::Control {
            name: v.name.name.clone(),
            unit,
            display,
            bounds,
            param,
            guess,
            reference,
            ref0,
            span: v.span,
        })
    }

    pub(super) fn control_param(
        &mut self,
        ctx: &mut Ctx,
        cp: &ast::ControlParam,
    ) -> Option<ir::ControlParam> {
        let allowed: &[&str] = match cp.kind {
            ast::ControlParamKind::Nodes => &["continuity", "rate_continuity"],
            ast::ControlParamKind::Bspline => &["points", "order"],
        };
        let args = self.named_args(cp.args.as_slice(), allowed, "the control parameterisation")?;
        match cp.kind {
            ast::ControlParamKind::Nodes => {
                let c = match args.get("continuity") {
                    Some(e) => self.eval_flag(e)?,
                    None => true,
                };
                let r = match args.get("rate_continuity") {
                    Some(e) => self.eval_flag(e)?,
                    None => true,
                };
                Some(ir::ControlParam::NodeWise {
                    continuity: c,
                    rate_continuity: r,
                })
            }
            ast::ControlParamKind::Bspline => {
                let Some(pe) = args.get("points") else {
                    self.emit(
                        Diagnostic::error(
                            codes::CONTROL_PARAM,
                            "`bspline(...)` needs `points = N`",
                        )
                        .with_primary(cp.span, "no `points`"),
                    );
                    return None;
                };
                let points = self.eval_count(ctx, pe, "`points`")?;
                if points > MAX_BSPLINE_POINTS {
                    self.emit(
                        Diagnostic::error(
                            codes::CONTROL_PARAM,
                            format!(
                                "{points} B-spline points is more than the limit of {MAX_BSPLINE_POINTS}"
                            ),
                        )
                        .with_primary(pe.span, "too many points")
                        .with_hint("tens of points describe a control history; use more segments for accuracy"),
                    );
                    return None;
                }
                let order = match args.get("order") {
                    Some(e) => self.eval_count(ctx, e, "`order`")?,
                    None => 4,
                };
                let ospan = args.get("order").map_or(cp.span, |e| e.span);
                if order == 0 || order > MAX_BSPLINE_ORDER {
                    self.emit(
                        Diagnostic::error(
                            codes::CONTROL_PARAM,
                            format!(
                                "bad B-spline order {order}: the order must be from 1 to {MAX_BSPLINE_ORDER}"
                            ),
                        )
                        .with_primary(ospan, "this order")
                        .with_note("the order is the degree + 1: 4 is cubic, 1 piecewise constant"),
                    );
                    return None;
                }
                if points < order {
                    self.emit(
                        Diagnostic::error(codes::CONTROL_PARAM, format!("a B-spline of order {order} needs at least {order} points, found {points}"))
                            .with_primary(cp.span, "too few points")
                            .with_note("order 4 is cubic; `points` >= `order` >= 1"),
                    );
                    return None;
                }
                Some(ir::ControlParam::BSpline { points, order })
            }
        }
    }

    /// Named arguments, each at most once, from an allowed list.
    pub fn named_args<'e>(
        &mut self,
        args: &'e [ast::Arg],
        allowed: &[&str],
        what: &str,
    ) -> Option<HashMap<String, &'e ast::Expr>> {
        let mut m = HashMap::new();
        let mut ok = true;
        for a in args {
            let Some(n) = &a.name else {
                self.emit(
                    Diagnostic::error(codes::BAD_ARG, format!("{what} takes named arguments"))
                        .with_primary(a.span, "positional argument")
                        .with_note(format!("expected: {}", allowed.join(", "))),
                );
                ok = false;
                continue;
            };
            if !allowed.contains(&n.name.as_str()) {
                let mut d = Diagnostic::error(
                    codes::BAD_ARG,
                    format!("unknown argument `{}` for {what}", n.name),
                )
                .with_primary(n.span, "unknown")
                .with_note(format!("expected: {}", allowed.join(", ")));
                if let Some(s) = super::suggest::did_you_mean(&n.name, allowed.iter().copied()) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                }
                self.emit(d);
                ok = false;
                continue;
            }
            if m.insert(n.name.clone(), &a.value).is_some() {
                self.emit(
                    Diagnostic::error(codes::BAD_ARG, format!("`{}` given twice", n.name))
                        .with_primary(a.span, "again"),
                );
                ok = false;
            }
        }
        ok.then_some(m)
    }

    /// `true`/`false` (or 1/0).
    pub fn eval_flag(&mut self, e: &ast::Expr) -> Option<bool> {
        match &e.kind {
            ast::ExprKind::Ident(i) if i.name == "true" => Some(true),
            ast::ExprKind::Ident(i) if i.name == "false" => Some(false),
            ast::ExprKind::Number(v) if *v == 0.0 || *v == 1.0 => Some(*v == 1.0),
            _ => {
                self.emit(
                    Diagnostic::error(codes::BAD_ARG, "expected `true` or `false`")
                        .with_primary(e.span, "not a flag"),
                );
                None
            }
        }
    }

    pub(super) fn lower_algebraic(
        &mut self,
        ctx: &mut Ctx,
        v: &ast::VarDecl,
        i: usize,
        residual: Option<Option<ExprId>>,
    ) -> Option<ir::Algebraic> {
        let p = ctx.scope.phase?;
        let u = self.phases[p].algebraics[i].1;
        let us = v.unit.as_ref().map(|u| u.span);
        let bounds = self.var_bounds(ctx, v, u)?;
        let guess = match &v.attrs.guess {
            Some(g) => self.guess(ctx, g, u, us)?,
            None => Self::default_guess(Bounds::FREE, Bounds::FREE, bounds),
        };
        let reference = self.reference(ctx, v.attrs.reference.as_ref(), u, us)?;
        let ref0 = self.ref0(ctx, v.attrs.ref0.as_ref(), u, us)?;
        let Some(residual) = residual else {
            self.emit(
                Diagnostic::error(
                    codes::NO_SOLVE,
                    format!(
                        "algebraic variable `{}` has no `solve` equation",
                        v.name.name
                    ),
                )
                .with_primary(v.name.span, "declared here")
                .with_hint(format!("add `solve {} from 0 = ...`", v.name.name)),
            );
            return None;
        };
        let residual = residual?; // its equation failed (already reported)
        let unit = self.unit_display(v.unit.as_ref(), Some(u), u.dim);
        let display = self.display_of(v.unit.as_ref(), Some(u), &unit);
        Some(ir::Algebraic {
            name: v.name.name.clone(),
            unit,
            display,
            bounds,
            guess,
            reference,
            ref0,
            residual,
            residual_ref: 1.0,
            span: v.span,
        })
    }

    pub(super) fn lower_transcription(
        &mut self,
        ctx: &mut Ctx,
        t: &ast::Transcription,
    ) -> Option<ir::Transcription> {
        let kind = match t.method.name.as_str() {
            "radau" => ir::TranscriptionKind::Radau,
            "gauss_lobatto" => ir::TranscriptionKind::GaussLobatto,
            m => {
                let mut d =
                    Diagnostic::error(codes::TRANSCRIPTION, format!("unknown transcription `{m}`"))
                        .with_primary(t.method.span, "expected `radau` or `gauss_lobatto`");
                if let Some(s) = super::suggest::did_you_mean(m, ["radau", "gauss_lobatto"]) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                }
                self.emit(d);
                return None;
            }
        };
        let args = self.named_args(
            &t.args,
            &["segments", "order", "segment_ends"],
            "`transcription`",
        )?;
        let Some(se) = args.get("segments") else {
            self.emit(
                Diagnostic::error(codes::TRANSCRIPTION, "`transcription` needs `segments = N`")
                    .with_primary(t.span, "no `segments`"),
            );
            return None;
        };
        let segments = self.eval_count(ctx, se, "`segments`")?;
        if segments == 0 {
            self.emit(
                Diagnostic::error(codes::TRANSCRIPTION, "at least one segment is needed")
                    .with_primary(se.span, "0 segments"),
            );
            return None;
        }
        if segments > MAX_SEGMENTS {
            self.emit(
                Diagnostic::error(
                    codes::TRANSCRIPTION,
                    format!("{segments} segments is more than the limit of {MAX_SEGMENTS}"),
                )
                .with_primary(se.span, "too many segments")
                .with_hint("use a higher `order` or fewer segments; tens are usually enough"),
            );
            return None;
        }
        let order = match args.get("order") {
            Some(e) => self.eval_count(ctx, e, "`order`")?,
            None => 3,
        };
        let ospan = args.get("order").map_or(t.span, |e| e.span);
        if order > MAX_ORDER {
            self.emit(
                Diagnostic::error(
                    codes::TRANSCRIPTION,
                    format!("bad transcription order {order}: the highest order is {MAX_ORDER}"),
                )
                .with_primary(ospan, "this order")
                .with_hint("use more segments instead of a higher order"),
            );
            return None;
        }
        if order == 0
            || (kind == ir::TranscriptionKind::GaussLobatto && (order < 3 || order % 2 == 0))
        {
            let why = if kind == ir::TranscriptionKind::GaussLobatto {
                "Gauss-Lobatto needs an odd order >= 3"
            } else {
                "the order must be at least 1"
            };
            self.emit(
                Diagnostic::error(
                    codes::TRANSCRIPTION,
                    format!("bad transcription order {order}: {why}"),
                )
                .with_primary(ospan, "this order"),
            );
            return None;
        }
        let segment_ends = match args.get("segment_ends") {
            None => None,
            Some(e) => {
                let v = self.eval_const(ctx, e, Some(Unit::ONE), None, "`segment_ends`")?;
                let xs: Vec<f64> = v.ids().iter().filter_map(|&i| self.b.as_const(i)).collect();
                let increasing = xs.windows(2).all(|w| w[0] < w[1]);
                if xs.len() != segments + 1
                    || !increasing
                    || xs.first() != Some(&-1.0)
                    || xs.last() != Some(&1.0)
                {
                    self.emit(
                        Diagnostic::error(
                            codes::TRANSCRIPTION,
                            format!(
                                "`segment_ends` must be {} increasing values from -1 to 1",
                                segments + 1
                            ),
                        )
                        .with_primary(e.span, format!("{} values given", xs.len())),
                    );
                    return None;
                }
                Some(xs)
            }
        };
        Some(ir::Transcription {
            kind,
            segments,
            order,
            segment_ends,
            segment_orders: None,
        })
    }

    /// The phase right-hand side as a [`ir::Function`] of (time, states,
    /// controls, algebraics, params, then the phase start, duration and the
    /// design variables its equations read), for `mdl derivs` and the
    /// embedding API. A design variable is an input here because the NLP
    /// treats it as one: its derivative enters the collocation Jacobian; the
    /// synthetic variables of static-block primitives (`aero.a1.CL`) are
    /// inputs like the others (the block itself is checked apart).
    pub fn phase_function(&self, p: usize, ph: &ir::Phase) -> ir::Function {
        let mut inputs = vec![(ph.time.name.clone(), VarRef::Time)];
        let mut input_bounds = vec![finite(
            ph.time.t0,
            Bounds {
                lower: 0.0,
                upper: ph.time.duration.upper.min(1e3),
            },
        )];
        for (i, s) in ph.states.iter().enumerate() {
            inputs.push((s.name.clone(), VarRef::State(i)));
            input_bounds.push(finite(s.bounds, around(s.guess.range())));
        }
        for (i, c) in ph.controls.iter().enumerate() {
            inputs.push((c.name.clone(), VarRef::Control(i)));
            input_bounds.push(finite(c.bounds, around(c.guess.range())));
        }
        for (i, a) in ph.algebraics.iter().enumerate() {
            inputs.push((a.name.clone(), VarRef::Algebraic(i)));
            input_bounds.push(finite(a.bounds, around(a.guess.range())));
        }
        for (i, q) in self.model.params.iter().enumerate() {
            inputs.push((q.name.clone(), VarRef::Param(i)));
            input_bounds.push(around((q.value, q.value)));
        }
        let mut outputs: Vec<(String, ExprId)> = ph
            .states
            .iter()
            .map(|s| (format!("der({})", s.name), s.rate))
            .collect();
        outputs.extend(
            ph.algebraics
                .iter()
                .map(|a| (format!("residual({})", a.name), a.residual)),
        );
        // Leaves of the equations that are not inputs yet: the design
        // variables, in the order of `Model::designs`, then t0 and the duration.
        let roots: Vec<ExprId> = outputs.iter().map(|o| o.1).collect();
        let mut read = ir::ops::leaves(&self.b.arena, &roots).unwrap_or_default();
        read.sort_by_key(|v| match v {
            VarRef::Design(i) => (0, *i),
            VarRef::T0 => (1, 0),
            _ => (2, 0),
        });
        for v in read {
            match v {
                VarRef::Design(i) => {
                    let Some(d) = self.model.designs.get(i) else {
                        continue;
                    };
                    inputs.push((d.name.clone(), v));
                    input_bounds.push(finite(d.bounds, around((d.init, d.init))));
                }
                VarRef::T0 => {
                    inputs.push((format!("{}.t0", ph.name), v));
                    input_bounds.push(finite(ph.time.t0, around((0.0, 0.0))));
                }
                VarRef::Duration => {
                    inputs.push((format!("{}.duration", ph.name), v));
                    let g = ph.time.duration_guess;
                    input_bounds.push(finite(ph.time.duration, around((g, g))));
                }
                _ => {}
            }
        }
        ir::Function {
            name: ph.name.clone(),
            inputs,
            input_bounds,
            outputs,
            phase: Some(p),
            span: ph.span,
        }
    }
}

/// `b` where finite, else `fallback`.
fn finite(b: Bounds, fallback: Bounds) -> Bounds {
    if b.lower.is_finite() && b.upper.is_finite() && b.lower < b.upper {
        b
    } else if b.lower.is_finite() && b.upper.is_finite() {
        fallback
    } else {
        let lower = if b.lower.is_finite() {
            b.lower
        } else {
            fallback.lower.min(b.upper - 1.0)
        };
        let upper = if b.upper.is_finite() {
            b.upper
        } else {
            fallback.upper.max(b.lower + 1.0)
        };
        Bounds { lower, upper }
    }
}

/// A range around a guess: ±50 % of its magnitude (at least ±1).
fn around(g: (f64, f64)) -> Bounds {
    let lo = g.0.min(g.1);
    let hi = g.0.max(g.1);
    let w = (0.5 * lo.abs().max(hi.abs())).max(1.0);
    Bounds {
        lower: lo - w,
        upper: hi + w,
    }
}
