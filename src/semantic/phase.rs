//! Phases: declaring their variables, then checking their equations,
//! constraints and settings into an [`ir::Phase`].

use super::codes;
use super::scope::{
    Checker, Ctx, PhaseScope, Scope, Slot, SlotKind, SlotState, Sym, Symbol, Typed, Val,
};
use super::units::{Dim, Unit};
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, Bounds, ExprId, Where};
use crate::syntax::ast;
use std::collections::HashMap;

/// What the first pass over a phase's body gathers: the equations by
/// variable, the constraints and outputs, the transcription and the time,
/// and whether everything checked.
#[derive(Default)]
struct PhaseBody {
    /// `der` rates by state (`None` where the equation failed), with the equation's span.
    rates: HashMap<usize, (Option<ExprId>, Span)>,
    /// `solve` residuals by algebraic variable (`None` where the equation failed).
    residuals: HashMap<usize, Option<ExprId>>,
    /// First span of each equation (`der x`, `solve z`).
    eq_spans: HashMap<String, Span>,
    constraints: Vec<ir::Constraint>,
    outputs: Vec<ir::Output>,
    transcription: Option<ir::Transcription>,
    transcription_seen: bool,
    time: Option<ir::TimeSpec>,
    /// A `time` entry was checked (whether or not it checked out).
    time_seen: bool,
    ok: bool,
}

impl<'a> Checker<'a> {
    /// Declares phase `p`'s variables, `let`s and params (units resolved).
    pub fn declare_phase(&mut self, ph: &'a ast::Phase, module: &Option<String>) -> PhaseScope {
        let p = self.phases.len();
        let mut s = PhaseScope {
            name: ph.name.name.clone(),
            ..PhaseScope::default()
        };
        let scope = Scope {
            phase: Some(p),
            module: module.clone(),
        };
        for e in &ph.entries {
            let (name, sym) = match e {
                ast::PhaseEntry::Time(v) => {
                    if s.time_unit.is_some() {
                        self.emit(
                            Diagnostic::error(
                                codes::DUPLICATE,
                                format!("phase `{}` declares `time` twice", s.name),
                            )
                            .with_primary(v.span, "second `time`"),
                        );
                        continue;
                    }
                    let u = self
                        .unit_of(v.unit.as_ref())
                        .ok()
                        .flatten()
                        .unwrap_or(Unit::named("s").unwrap_or(Unit::ONE));
                    if u.dim != Dim::TIME && !u.dim.is_dimensionless() {
                        self.emit(
                            Diagnostic::error(
                                codes::UNIT_MISMATCH,
                                format!(
                                    "the time unit must be a time, or `1` for a dimensionless problem; found `{}`",
                                    u.dim
                                ),
                            )
                            .with_primary(
                                v.unit.as_ref().map_or(v.span, |u| u.span),
                                "not a unit of time",
                            ),
                        );
                    }
                    s.time_unit = Some(u);
                    (&v.name, Sym::Time)
                }
                ast::PhaseEntry::State(v)
                | ast::PhaseEntry::Control(v)
                | ast::PhaseEntry::Algebraic(v) => {
                    let u = self
                        .unit_of(v.unit.as_ref())
                        .ok()
                        .flatten()
                        .unwrap_or(Unit::ONE);
                    let entry = (v.name.name.clone(), u);
                    let sym = match e {
                        ast::PhaseEntry::State(_) => {
                            s.states.push(entry);
                            Sym::State(s.states.len() - 1)
                        }
                        ast::PhaseEntry::Control(_) => {
                            s.controls.push(entry);
                            Sym::Control(s.controls.len() - 1)
                        }
                        _ => {
                            s.algebraics.push(entry);
                            Sym::Algebraic(s.algebraics.len() - 1)
                        }
                    };
                    (&v.name, sym)
                }
                ast::PhaseEntry::Param(d) => {
                    (&d.name, self.new_slot(&d.name, SlotKind::Param(d), &scope))
                }
                ast::PhaseEntry::Let(d) => {
                    (&d.name, self.new_slot(&d.name, SlotKind::Let(d), &scope))
                }
                _ => continue,
            };
            Self::declare_in(
                &mut self.diags,
                &mut s.symbols,
                &name.name,
                Symbol {
                    sym,
                    span: name.span,
                },
            );
        }
        s
    }

    pub fn new_slot(&mut self, name: &ast::Ident, kind: SlotKind<'a>, scope: &Scope) -> Sym {
        self.slots.push(Slot {
            name: name.name.clone(),
            span: name.span,
            kind,
            scope: scope.clone(),
            state: SlotState::Todo,
        });
        Sym::Slot(self.slots.len() - 1)
    }

    /// A boundary value (`initial`/`final`) in a unit.
    pub(super) fn boundary(
        &mut self,
        ctx: &mut Ctx,
        b: Option<&ast::BoundarySpec>,
        u: Unit,
        us: Option<Span>,
    ) -> Option<Bounds> {
        match b.map(|b| &b.kind) {
            None | Some(ast::BoundaryKind::Free) => Some(Bounds::FREE),
            Some(ast::BoundaryKind::Fixed(e)) => self
                .eval_scalar(ctx, e, Some(u), us, "a boundary value")
                .map(Bounds::fixed),
            Some(ast::BoundaryKind::Range(r)) => self.eval_bounds(ctx, r, Some(u), us),
        }
    }

    /// A variable's guess (SI) from its `guess` attribute: a value, a line
    /// `a to b`, equally spaced values `[a, b, c]`, a CSV file's columns or
    /// an earlier study's history (`u` is the variable's unit).
    pub(super) fn guess(
        &mut self,
        ctx: &mut Ctx,
        g: &ast::Guess,
        u: Unit,
        us: Option<Span>,
    ) -> Option<ir::Guess> {
        match &g.kind {
            ast::GuessKind::Values { from, to } => {
                let first = self.eval_const(ctx, from, Some(u), us, "a guess")?;
                let values: Vec<f64> = first
                    .ids()
                    .iter()
                    .filter_map(|&i| self.b.as_const(i))
                    .collect();
                match (&first.val, to) {
                    (Val::S(_), None) => Some(ir::Guess::constant(values[0])),
                    (Val::S(_), Some(t)) => {
                        let b = self.eval_scalar(ctx, t, Some(u), us, "a guess")?;
                        Some(ir::Guess::line(values[0], b))
                    }
                    (Val::V(_), _) if values.is_empty() => {
                        self.emit(
                            Diagnostic::error(
                                codes::INDEX,
                                "a guess of values `[a, b, …]` is empty",
                            )
                            .with_primary(g.span, "no values")
                            .with_hint("write at least one value: `guess [a, b, c]`"),
                        );
                        None
                    }
                    (Val::V(_), None) => Some(ir::Guess::equally_spaced(values)),
                    (Val::V(_), _) => {
                        self.emit(
                            Diagnostic::error(
                                codes::INDEX,
                                "a guess of values `[a, b, …]` takes no `to`",
                            )
                            .with_primary(g.span, "values at equally spaced times, then `to`")
                            .with_hint("write `guess [a, b, c]` or `guess a to b`"),
                        );
                        None
                    }
                }
            }
            ast::GuessKind::Csv { path, tcol, col } => {
                let p = ctx.scope.phase?;
                let dir = self.phases[p].dir.clone();
                let tu = self.phases[p].time_unit.or(Unit::named("s"))?;
                let tu = self.column_unit(tcol, tu.as_difference());
                let u = self.column_unit(col, u);
                let (tu, u) = (tu?, u?);
                let text = self.read_data(&dir, path)?;
                match crate::interp::csv::read_columns(&text, &tcol.name, &col.name) {
                    Ok((t, v)) => {
                        let t: Vec<f64> = t.iter().map(|&x| tu.as_difference().to_si(x)).collect();
                        let v = v.iter().map(|&x| u.to_si(x)).collect();
                        Some(ir::Guess::at_times(&t, v))
                    }
                    Err(e) => {
                        self.emit(
                            Diagnostic::error(
                                codes::TABLE_DATA,
                                format!("bad guess data in `{}`: {e}", path.value),
                            )
                            .with_primary(g.span, "the guess comes from here")
                            .with_note(
                                "the time column is in the phase time's unit, the values in \
                                 the variable's declared unit, unless a column's name ends in \
                                 its unit (`h [ft]`)",
                            ),
                        );
                        None
                    }
                }
            }
            ast::GuessKind::History { results, series } => {
                let (t, v) = self.history_series(results, series)?;
                if t.is_empty() || v.iter().any(|x| !x.is_finite()) {
                    self.emit(
                        Diagnostic::error(
                            codes::RESULTS,
                            format!(
                                "the history `{}` of `{}` has no finite values to guess from",
                                series.name, results.name
                            ),
                        )
                        .with_primary(g.span, "the guess comes from here")
                        .with_hint("solve that study again, or write a `guess` of values"),
                    );
                    return None;
                }
                Some(ir::Guess::at_times(&t, v))
            }
        }
    }

    /// Default guess: the fixed end values, else the bounds' midpoint (or the
    /// finite bound), else 0.
    pub(super) fn default_guess(init: Bounds, fin: Bounds, bounds: Bounds) -> ir::Guess {
        let mid = |b: Bounds| match (b.lower.is_finite(), b.upper.is_finite()) {
            (true, true) => Some(0.5 * (b.lower + b.upper)),
            (true, false) => Some(b.lower),
            (false, true) => Some(b.upper),
            _ => None,
        };
        let whole = mid(bounds).unwrap_or(0.0);
        let a = mid(init).unwrap_or(whole);
        let b = mid(fin).unwrap_or(a);
        ir::Guess::line(a, b)
    }

    pub(super) fn check_within(
        &mut self,
        span: Span,
        what: &str,
        v: Bounds,
        b: Bounds,
        bspan: Span,
    ) -> Option<()> {
        if v.lower.is_finite() && v.lower == v.upper && (v.lower < b.lower || v.lower > b.upper) {
            self.out_of_bounds(span, what, v.lower, b, bspan);
            return None;
        }
        Some(())
    }

    /// A `ref` scaling reference, a difference in the variable's unit `u`
    /// (1 when absent).
    pub(super) fn reference(
        &mut self,
        ctx: &mut Ctx,
        e: Option<&ast::Expr>,
        u: Unit,
        us: Option<Span>,
    ) -> Option<f64> {
        self.scaling(ctx, e, u, us, false)
    }

    /// A `ref0` scaling offset, a value in the variable's unit `u` (0 when
    /// absent).
    pub(super) fn ref0(
        &mut self,
        ctx: &mut Ctx,
        e: Option<&ast::Expr>,
        u: Unit,
        us: Option<Span>,
    ) -> Option<f64> {
        self.scaling(ctx, e, u, us, true)
    }

    /// `ref` (a non-zero difference in `u`, its magnitude; 1 when absent) or,
    /// with `offset`, `ref0` (a finite value in `u`; 0 when absent).
    fn scaling(
        &mut self,
        ctx: &mut Ctx,
        e: Option<&ast::Expr>,
        u: Unit,
        us: Option<Span>,
        offset: bool,
    ) -> Option<f64> {
        let Some(e) = e else {
            return Some(if offset { 0.0 } else { 1.0 });
        };
        let (unit, what) = if offset {
            (u, "a `ref0` value")
        } else {
            (u.as_difference(), "a `ref` value")
        };
        let v = self.eval_scalar(ctx, e, Some(unit), us, what)?;
        if !v.is_finite() || (!offset && v == 0.0) {
            let (msg, label) = if offset {
                ("a scaling offset must be finite", "bad offset")
            } else {
                (
                    "a scaling reference must be finite and non-zero",
                    "bad reference",
                )
            };
            self.emit(
                Diagnostic::error(codes::BAD_NUMBER, format!("{msg}, found {v}"))
                    .with_primary(e.span, label),
            );
            return None;
        }
        Some(if offset { v } else { v.abs() })
    }

    /// Checks phase `p`'s body. Returns `None` if anything in it failed.
    pub fn lower_phase(
        &mut self,
        p: usize,
        ph: &'a ast::Phase,
        module: &Option<String>,
    ) -> Option<ir::Phase> {
        let mut ctx = Ctx::in_scope(&Scope {
            phase: Some(p),
            module: module.clone(),
        });
        let tu = self.phases[p]
            .time_unit
            .or(Unit::named("s"))
            .unwrap_or(Unit::ONE);
        let mut body = PhaseBody {
            ok: true,
            ..PhaseBody::default()
        };
        for e in &ph.entries {
            self.phase_entry(p, &mut ctx, tu, e, &mut body);
        }
        let (mut states, controls, mut algebraics) =
            self.phase_variables(p, &mut ctx, ph, &mut body);
        let Some(time) = body.time else {
            if body.time_seen {
                return None;
            }
            self.emit(
                Diagnostic::error(
                    codes::NO_TIME,
                    format!("phase `{}` has no `time` declaration", ph.name.name),
                )
                .with_primary(ph.name.span, "this phase")
                .with_hint("add e.g. `time t [s] initial 0 duration in [1, 100]`"),
            );
            return None;
        };
        let Some(transcription) = body.transcription else {
            if body.transcription_seen {
                return None;
            }
            self.emit(
                Diagnostic::error(
                    codes::TRANSCRIPTION,
                    format!("phase `{}` has no `transcription`", ph.name.name),
                )
                .with_primary(ph.name.span, "this phase")
                .with_hint("add e.g. `transcription radau(segments = 10, order = 3)`"),
            );
            return None;
        };
        if !body.ok {
            return None;
        }
        let mut outputs = body.outputs;
        self.append_graph_vars(p, &mut states, &mut algebraics, &mut outputs);
        Some(ir::Phase {
            name: ph.name.name.clone(),
            time,
            states,
            controls,
            algebraics,
            constraints: body.constraints,
            outputs,
            transcription,
            span: ph.span,
        })
    }

    /// One entry of a phase's body in the first pass: equations,
    /// constraints, outputs, the transcription and the time.
    fn phase_entry(
        &mut self,
        p: usize,
        ctx: &mut Ctx,
        tu: Unit,
        e: &ast::PhaseEntry,
        body: &mut PhaseBody,
    ) {
        let ok = match e {
            // der_eq = { "der" ~ ident ~ "=" ~ expr }
            ast::PhaseEntry::Der(d) => self.der_equation(p, ctx, tu.dim, d, body),
            // solve_eq = { "solve" ~ ident ~ "from" ~ arith ~ "=" ~ arith }
            ast::PhaseEntry::Solve(s) => self.solve_equation(p, ctx, s, body),
            ast::PhaseEntry::Path(c) => self
                .lower_constraint(ctx, c, Where::Path)
                .map(|c| body.constraints.push(c))
                .is_some(),
            ast::PhaseEntry::Boundary(b) => {
                let at = if b.at == ast::BoundaryAt::Initial {
                    Where::Initial
                } else {
                    Where::Final
                };
                self.lower_constraint(ctx, &b.constraint, at)
                    .map(|mut c| {
                        c.label = self
                            .text(b.span)
                            .split_whitespace()
                            .collect::<Vec<_>>()
                            .join(" ");
                        body.constraints.push(c)
                    })
                    .is_some()
            }
            ast::PhaseEntry::Output(o) => self
                .lower_output(ctx, o)
                .map(|o| body.outputs.push(o))
                .is_some(),
            ast::PhaseEntry::Transcription(t) => {
                body.transcription_seen = true;
                let mut ok = true;
                if body.transcription.is_some() {
                    self.emit(
                        Diagnostic::error(codes::DUPLICATE, "two `transcription` entries")
                            .with_primary(t.span, "second one"),
                    );
                    ok = false;
                }
                match self.lower_transcription(ctx, t) {
                    Some(t) => body.transcription = Some(t),
                    None => ok = false,
                }
                ok
            }
            ast::PhaseEntry::Time(v) if !body.time_seen => {
                body.time_seen = true;
                self.lower_time(ctx, v, tu)
                    .map(|t| body.time = Some(t))
                    .is_some()
            }
            _ => true,
        };
        body.ok &= ok;
    }

    /// Reports a second `kind` equation of one variable; `true` if this one
    /// is the first.
    fn first_equation(
        &mut self,
        body: &mut PhaseBody,
        kind: &str,
        var: &ast::Ident,
        span: Span,
    ) -> bool {
        let Some(prev) = body.eq_spans.insert(format!("{kind} {}", var.name), span) else {
            return true;
        };
        self.emit(
            Diagnostic::error(
                codes::DUPLICATE,
                format!("two `{kind}` equations for `{}`", var.name),
            )
            .with_primary(span, "second equation")
            .with_label(prev, "first equation"),
        );
        false
    }

    /// `der x = rate`: the rate of a state, in the state's unit per time.
    fn der_equation(
        &mut self,
        p: usize,
        ctx: &mut Ctx,
        tdim: Dim,
        d: &ast::DerEq,
        body: &mut PhaseBody,
    ) -> bool {
        if !self.first_equation(body, "der", &d.state, d.span) {
            return false;
        }
        let sym = self.phases[p].symbols.get(&d.state.name).map(|s| s.sym);
        let Some(Sym::State(i)) = sym else {
            self.not_var(ctx, &d.state, sym, "der", "a state");
            return false;
        };
        let want = self.phases[p].states[i].1.dim.div(tdim);
        match self.lower_scalar(ctx, &d.value) {
            Some((id, dim)) if dim == want => {
                body.rates.insert(i, (Some(id), d.span));
                true
            }
            Some((_, dim)) => {
                let mut diag = Diagnostic::error(
                    codes::UNIT_MISMATCH,
                    format!("unit mismatch in `der {}`: expected `{want}` (state unit per time), found `{dim}`", d.state.name),
                )
                .with_primary(d.value.span, format!("this has unit `{dim}`"))
                .with_label(d.state.span, format!("`der {}` has unit `{want}`", d.state.name));
                // A rate with the state's own unit: a dimensionless problem
                // written without `[1]` on its time.
                if tdim == Dim::TIME && dim == self.phases[p].states[i].1.dim {
                    diag = diag.with_hint(
                        "the phase's time is in seconds (`time t` without a unit means `[s]`); \
                         for a dimensionless problem write `time t [1]`",
                    );
                }
                self.emit(diag);
                body.rates.insert(i, (None, d.span));
                false
            }
            None => {
                body.rates.insert(i, (None, d.span));
                false
            }
        }
    }

    /// `solve z from lhs = rhs`: the residual `lhs − rhs` of an algebraic
    /// variable (both sides of one unit, or a left side of constant 0).
    fn solve_equation(
        &mut self,
        p: usize,
        ctx: &mut Ctx,
        s: &ast::SolveEq,
        body: &mut PhaseBody,
    ) -> bool {
        if !self.first_equation(body, "solve", &s.var, s.span) {
            return false;
        }
        let sym = self.phases[p].symbols.get(&s.var.name).map(|s| s.sym);
        let Some(Sym::Algebraic(i)) = sym else {
            self.not_var(ctx, &s.var, sym, "solve", "an algebraic variable");
            return false;
        };
        let a = self.lower_scalar(ctx, &s.lhs);
        let b = self.lower_scalar(ctx, &s.rhs);
        let (Some(a), Some(b)) = (a, b) else {
            body.residuals.insert(i, None);
            return false;
        };
        if a.1 != b.1 && self.b.as_const(a.0) != Some(0.0) {
            self.mismatch("a `solve` equation", (s.lhs.span, a.1), (s.rhs.span, b.1));
            body.residuals.insert(i, None);
            return false;
        }
        let r = self.b.binary(ir::BinOp::Sub, a.0, b.0);
        body.residuals.insert(i, Some(r));
        true
    }

    /// Variables, in declaration order (the index of a variable is its
    /// position among its kind, whether or not it checked), and the
    /// phase's `let`s as outputs.
    fn phase_variables(
        &mut self,
        p: usize,
        ctx: &mut Ctx,
        ph: &ast::Phase,
        body: &mut PhaseBody,
    ) -> (Vec<ir::State>, Vec<ir::Control>, Vec<ir::Algebraic>) {
        let mut states = vec![];
        let mut controls = vec![];
        let mut algebraics = vec![];
        let (mut ns, mut nc, mut na) = (0, 0, 0);
        for e in &ph.entries {
            match e {
                ast::PhaseEntry::State(v) => {
                    let r = self.lower_state(ctx, v, ns, body.rates.get(&ns).copied());
                    ns += 1;
                    match r {
                        Some(s) => states.push(s),
                        None => body.ok = false,
                    }
                }
                ast::PhaseEntry::Control(v) => {
                    let r = self.lower_control(ctx, v, nc, &mut body.constraints);
                    nc += 1;
                    match r {
                        Some(c) => controls.push(c),
                        None => body.ok = false,
                    }
                }
                ast::PhaseEntry::Algebraic(v) => {
                    let r = self.lower_algebraic(ctx, v, na, body.residuals.get(&na).copied());
                    na += 1;
                    match r {
                        Some(a) => algebraics.push(a),
                        None => body.ok = false,
                    }
                }
                ast::PhaseEntry::Let(d) => {
                    if let Some(o) = self.let_output(p, d) {
                        body.outputs.push(o);
                    }
                }
                _ => {}
            }
        }
        (states, controls, algebraics)
    }

    /// A phase `let` of a scalar value, as an output.
    fn let_output(&mut self, p: usize, d: &ast::LetDecl) -> Option<ir::Output> {
        let Some(Sym::Slot(k)) = self.phases[p].symbols.get(&d.name.name).map(|s| s.sym) else {
            return None;
        };
        let Some(Typed {
            val: Val::S(id),
            dim,
            ..
        }) = self.slot_value(k, d.name.span)
        else {
            return None;
        };
        let declared = self.unit_of(d.unit.as_ref()).ok().flatten();
        let unit = self.unit_display(d.unit.as_ref(), declared, dim);
        let display = self.display_of(d.unit.as_ref(), declared, &unit);
        Some(ir::Output {
            name: d.name.name.clone(),
            unit,
            display,
            expr: id,
        })
    }

    pub(super) fn not_var(
        &mut self,
        ctx: &Ctx,
        id: &ast::Ident,
        sym: Option<Sym>,
        eq: &str,
        want: &str,
    ) {
        match sym {
            None => self.unknown_name(ctx, &id.name, id.span, &[]),
            Some(s) => self.emit(
                Diagnostic::error(
                    codes::NOT_A_STATE,
                    format!(
                        "`{eq} {}`: `{}` is {}, not {want}",
                        id.name,
                        id.name,
                        s.describe()
                    ),
                )
                .with_primary(id.span, format!("not {want}")),
            ),
        }
    }

    pub(super) fn lower_output(
        &mut self,
        ctx: &mut Ctx,
        o: &ast::OutputDecl,
    ) -> Option<ir::Output> {
        let u = self.unit_of(o.unit.as_ref()).ok()?;
        let (id, dim) = self.lower_scalar(ctx, &o.value)?;
        if let Some(u) = u {
            if u.dim != dim {
                self.declared_mismatch(o.value.span, dim, u, o.unit.as_ref()?.span);
                return None;
            }
        }
        let unit = self.unit_display(o.unit.as_ref(), u, dim);
        let display = self.display_of(o.unit.as_ref(), u, &unit);
        Some(ir::Output {
            name: o.name.name.clone(),
            unit,
            display,
            expr: id,
        })
    }
}
