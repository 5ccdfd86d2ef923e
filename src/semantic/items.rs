//! Definitions checked on first use (`let`, `const`, `param`, `design`), with
//! cycle detection, and values written in a declared unit.
//!
//! Each definition is lowered once; every use shares its `ExprId`s.

use super::codes;
use super::scope::{Checker, Ctx, SlotKind, SlotState, Typed, Val};
use super::unit_expr::{resolve_unit, si_unit};
use super::units::{Dim, Unit};
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, VarRef};
use crate::syntax::ast;

impl<'a> Checker<'a> {
    /// Resolves an optional written unit; reports an unknown unit.
    pub fn unit_of(&mut self, u: Option<&ast::Unit>) -> Result<Option<Unit>, ()> {
        match u {
            None => Ok(None),
            Some(u) => match resolve_unit(u) {
                Ok(x) => Ok(Some(x)),
                Err(d) => {
                    self.emit(d);
                    Err(())
                }
            },
        }
    }

    /// The text of a written unit, without its brackets.
    fn unit_text(&self, u: &ast::Unit) -> String {
        self.text(u.span)
            .trim_start_matches('[')
            .trim_end_matches(']')
            .trim()
            .to_string()
    }

    /// The unit of a CSV column's values: the one its header names in
    /// brackets at its end (`h [ft]`, as timeseries.csv writes them), which
    /// must have the dimension of `declared`; else `declared`. An unknown unit
    /// there is E202 and another dimension E201, both at the column's name.
    pub(super) fn column_unit(&mut self, column: &ast::Ident, declared: Unit) -> Option<Unit> {
        let Some(text) = super::unit_expr::header_unit(&column.name) else {
            return Some(declared);
        };
        let Some(u) = super::unit_expr::unit_of_text(text) else {
            self.emit(
                Diagnostic::error(
                    codes::UNKNOWN_UNIT,
                    format!("the column `{}` names no known unit", column.name),
                )
                .with_primary(column.span, format!("`[{text}]` is not a unit"))
                .with_note("a column whose name ends in `[unit]` is read in that unit"),
            );
            return None;
        };
        if u.dim != declared.dim {
            self.emit(
                Diagnostic::error(
                    codes::UNIT_MISMATCH,
                    format!(
                        "the column `{}` is in `{text}` ({}), where `{}` is expected",
                        column.name,
                        u.dim.show(),
                        declared.dim.show()
                    ),
                )
                .with_primary(column.span, "a column of another quantity")
                .with_note("a column whose name ends in `[unit]` is read in that unit"),
            );
            return None;
        }
        Some(u)
    }

    /// The SI unit's name stored in the IR beside a value of a declared unit.
    pub fn unit_display(&self, u: Option<&ast::Unit>, resolved: Option<Unit>, dim: Dim) -> String {
        let text = u.map(|u| self.unit_text(u));
        si_unit(text.as_deref().zip(resolved), dim)
    }

    /// The unit a value is shown in: the declared one (its text and its
    /// conversion from SI), or `si` (the SI unit's name) when none was declared.
    pub fn display_of(
        &self,
        u: Option<&ast::Unit>,
        resolved: Option<Unit>,
        si: &str,
    ) -> ir::DisplayUnit {
        match (u, resolved) {
            (Some(u), Some(r)) => ir::DisplayUnit {
                unit: self.unit_text(u),
                scale: r.scale,
                offset: r.offset,
            },
            _ => ir::DisplayUnit::si(si),
        }
    }

    /// The value of definition `k`, lowering it on first use.
    pub fn slot_value(&mut self, k: usize, use_span: Span) -> Option<Typed> {
        match &self.slots[k].state {
            SlotState::Done(v) => return v.clone(),
            SlotState::InProgress => {
                let pos = self.slot_stack.iter().position(|&s| s == k).unwrap_or(0);
                let mut names: Vec<String> = self.slot_stack[pos..]
                    .iter()
                    .map(|&s| self.slots[s].name.clone())
                    .collect();
                names.push(self.slots[k].name.clone());
                let mut d = Diagnostic::error(
                    codes::CYCLE,
                    format!("`{}` is defined in terms of itself", self.slots[k].name),
                )
                .with_primary(use_span, "this use closes the cycle")
                .with_note(format!("cycle: {}", names.join(" -> ")));
                for &s in &self.slot_stack[pos..] {
                    d = d.with_label(
                        self.slots[s].span,
                        format!("`{}` defined here", self.slots[s].name),
                    );
                }
                self.emit(
                    d.with_hint("break the cycle: one of these must not depend on the others"),
                );
                return None;
            }
            SlotState::Todo => {}
        }
        self.slots[k].state = SlotState::InProgress;
        self.slot_stack.push(k);
        let v = self.eval_slot(k);
        self.slot_stack.pop();
        self.slots[k].state = SlotState::Done(v.clone());
        v
    }

    /// Forces every definition (so unused ones are checked too).
    pub fn check_all_slots(&mut self) {
        for k in 0..self.slots.len() {
            let span = self.slots[k].span;
            self.slot_value(k, span);
        }
    }

    /// A `let` (or a static block's `output`) value with an optional declared
    /// unit: a bare number takes the unit, otherwise the dimensions must agree.
    pub(super) fn value_with_unit(
        &mut self,
        ctx: &mut Ctx,
        e: &ast::Expr,
        unit: Option<&ast::Unit>,
    ) -> Option<Typed> {
        let u = self.unit_of(unit).ok()?;
        let t = self.lower(ctx, e)?;
        match u {
            Some(u) if t.bare && !u.dim.is_dimensionless() => Some(self.map_ids(
                Typed {
                    dim: u.dim,
                    bare: false,
                    ..t
                },
                |b, x| {
                    let v = b.as_const(x).unwrap_or(0.0);
                    b.konst(u.to_si(v))
                },
            )),
            Some(u) if u.dim != t.dim => {
                self.declared_mismatch(e.span, t.dim, u, unit?.span);
                None
            }
            _ => Some(Typed { bare: false, ..t }),
        }
    }

    fn eval_slot(&mut self, k: usize) -> Option<Typed> {
        let scope = self.slots[k].scope.clone();
        let mut ctx = Ctx::in_scope(&scope);
        let kind = self.slots[k].kind;
        let slot_name = self.slots[k].name.clone();
        match kind {
            SlotKind::Let(d) => self.value_with_unit(&mut ctx, &d.value, d.unit.as_ref()),
            SlotKind::Const(d) => {
                let unit = self.unit_of(d.unit.as_ref()).ok()?;
                let t = self.eval_const(
                    &mut ctx,
                    &d.value,
                    unit,
                    d.unit.as_ref().map(|u| u.span),
                    "a `const` value",
                )?;
                Some(Typed { bare: false, ..t })
            }
            SlotKind::Param(d) => {
                let unit = self.unit_of(d.unit.as_ref()).ok()?;
                let t = self.eval_const(
                    &mut ctx,
                    &d.value,
                    unit,
                    d.unit.as_ref().map(|u| u.span),
                    "a `param` value",
                )?;
                let Val::S(id) = t.val else {
                    self.emit(
                        Diagnostic::error(codes::INDEX, "a `param` must be a scalar")
                            .with_primary(d.value.span, "a vector")
                            .with_hint("use a `const` for a fixed vector"),
                    );
                    return None;
                };
                let value = self.b.as_const(id)?;
                let name = match scope.phase {
                    Some(p) => format!("{}.{}", self.phases[p].name, d.name.name),
                    None => slot_name.clone(),
                };
                let unit_s = self.unit_display(d.unit.as_ref(), unit, t.dim);
                let display = self.display_of(d.unit.as_ref(), unit, &unit_s);
                self.model.params.push(ir::Param {
                    name,
                    value,
                    unit: unit_s,
                    display,
                    span: d.span,
                });
                let i = self.model.params.len() - 1;
                Some(Typed::scalar(self.b.var(VarRef::Param(i)), t.dim))
            }
            SlotKind::Design(d) => self.eval_design(&mut ctx, d, &slot_name),
        }
    }

    pub fn declared_mismatch(&mut self, span: Span, found: Dim, unit: Unit, unit_span: Span) {
        let text = self.text(unit_span).to_string();
        self.emit(
            Diagnostic::error(
                codes::UNIT_MISMATCH,
                format!("unit mismatch: declared `{text}`, found `{}`", found.show()),
            )
            .with_primary(span, format!("this has unit `{}`", found.show()))
            .with_label(
                unit_span,
                format!("declared unit (`{}` in SI)", unit.dim.show()),
            ),
        );
    }

    /// A constant in a declared unit: bare numbers are in the unit, values
    /// with units must have its dimension; the result is in SI.
    pub fn eval_const(
        &mut self,
        ctx: &mut Ctx,
        e: &ast::Expr,
        unit: Option<Unit>,
        unit_span: Option<Span>,
        what: &str,
    ) -> Option<Typed> {
        let t = self.lower(ctx, e)?;
        let ids = t.ids();
        let mut vals = vec![];
        for id in &ids {
            match self.b.as_const(*id) {
                Some(v) => vals.push(v),
                None => {
                    self.emit(
                        Diagnostic::error(
                            codes::NOT_CONSTANT,
                            format!("{what} must be a constant"),
                        )
                        .with_primary(e.span, "depends on a variable or a parameter")
                        .with_hint("only numbers, quantities and `const`s can be used here"),
                    );
                    return None;
                }
            }
        }
        // Infinity is a value only where written (`inf`); otherwise it is an overflow.
        if vals.iter().any(|v| v.is_infinite()) && !self.text(e.span).contains("inf") {
            self.emit(
                Diagnostic::error(codes::BAD_NUMBER, format!("{what} overflows to infinity"))
                    .with_primary(e.span, "evaluates to infinity")
                    .with_hint(
                        "the largest finite value is about 1.8e308; write `inf` for no bound",
                    ),
            );
            return None;
        }
        if let Some(i) = vals.iter().position(|v| v.is_nan()) {
            self.emit(
                Diagnostic::error(codes::BAD_NUMBER, format!("{what} is not a number (NaN)"))
                    .with_primary(
                        e.span,
                        if ids.len() > 1 {
                            format!("element {i} evaluates to NaN")
                        } else {
                            "evaluates to NaN".into()
                        },
                    ),
            );
            return None;
        }
        let (vals, dim) = match unit {
            Some(u) if t.bare => (vals.iter().map(|&v| u.to_si(v)).collect(), u.dim),
            Some(u) if u.dim != t.dim => {
                match unit_span {
                    Some(us) => self.declared_mismatch(e.span, t.dim, u, us),
                    None => self.mismatch("a declaration", (e.span, u.dim), (e.span, t.dim)),
                }
                return None;
            }
            _ => (vals, t.dim),
        };
        let ids: Vec<_> = vals.iter().map(|&v| self.b.konst(v)).collect();
        let val = match t.val {
            Val::S(_) => Val::S(ids[0]),
            Val::V(_) => Val::V(ids),
        };
        Some(Typed {
            val,
            dim,
            bare: t.bare,
        })
    }

    /// A scalar constant in a declared unit (SI result).
    pub fn eval_scalar(
        &mut self,
        ctx: &mut Ctx,
        e: &ast::Expr,
        unit: Option<Unit>,
        unit_span: Option<Span>,
        what: &str,
    ) -> Option<f64> {
        let t = self.eval_const(ctx, e, unit, unit_span, what)?;
        match t.val {
            Val::S(id) => self.b.as_const(id),
            Val::V(_) => {
                self.emit(
                    Diagnostic::error(codes::INDEX, format!("{what} must be a scalar"))
                        .with_primary(e.span, "a vector"),
                );
                None
            }
        }
    }

    /// A non-negative integer constant (sizes, counts).
    pub fn eval_count(&mut self, ctx: &mut Ctx, e: &ast::Expr, what: &str) -> Option<usize> {
        let v = self.eval_scalar(ctx, e, Some(Unit::ONE), None, what)?;
        if v.fract() != 0.0 || !(0.0..=1e9).contains(&v) {
            self.emit(
                Diagnostic::error(
                    codes::BAD_NUMBER,
                    format!("{what} must be a non-negative integer, found {v}"),
                )
                .with_primary(e.span, "not a valid count"),
            );
            return None;
        }
        Some(v as usize)
    }

    /// `in [lo, hi]` in a declared unit; `lo > hi` is an error.
    pub fn eval_bounds(
        &mut self,
        ctx: &mut Ctx,
        b: &ast::Bounds,
        unit: Option<Unit>,
        us: Option<Span>,
    ) -> Option<ir::Bounds> {
        // One report per bounds: a second error there would most likely repeat the first.
        let lower = self.eval_scalar(ctx, &b.lo, unit, us, "a lower bound")?;
        let upper = self.eval_scalar(ctx, &b.hi, unit, us, "an upper bound")?;
        if lower > upper {
            self.bad_bounds(b.span, lower, upper);
            return None;
        }
        Some(ir::Bounds { lower, upper })
    }

    pub fn bad_bounds(&mut self, span: Span, lower: f64, upper: f64) {
        self.emit(
            Diagnostic::error(
                codes::BAD_BOUNDS,
                format!("empty bounds: lower {lower} is greater than upper {upper} (SI)"),
            )
            .with_primary(span, "lower > upper")
            .with_hint("swap the bounds"),
        );
    }

    pub fn out_of_bounds(&mut self, span: Span, what: &str, v: f64, b: ir::Bounds, bspan: Span) {
        self.emit(
            Diagnostic::error(
                codes::OUT_OF_BOUNDS,
                format!(
                    "{what} is outside its bounds: {v} is not in [{}, {}] (SI units)",
                    b.lower, b.upper
                ),
            )
            .with_primary(span, "outside the bounds")
            .with_label(bspan, "bounds given here"),
        );
    }

    fn eval_design(&mut self, ctx: &mut Ctx, d: &ast::DesignDecl, name: &str) -> Option<Typed> {
        let unit = self.unit_of(d.unit.as_ref()).ok()?;
        let us = d.unit.as_ref().map(|u| u.span);
        let size = match &d.size {
            Some(e) => {
                let n = self.eval_count(ctx, e, "a design vector size")?;
                if n == 0 {
                    self.emit(
                        Diagnostic::error(
                            codes::BAD_NUMBER,
                            "a design vector needs at least one element",
                        )
                        .with_primary(e.span, "size 0"),
                    );
                    return None;
                }
                if n > crate::syntax::limits::MAX_DESIGN_SIZE {
                    self.emit(
                        Diagnostic::error(
                            codes::BAD_NUMBER,
                            format!(
                                "a design vector of {n} elements is more than the limit of {}",
                                crate::syntax::limits::MAX_DESIGN_SIZE
                            ),
                        )
                        .with_primary(e.span, "too many elements"),
                    );
                    return None;
                }
                Some(n)
            }
            None => None,
        };
        let n = size.unwrap_or(1);
        let value = self.eval_const(ctx, &d.value, unit, us, "a design initial value");
        let bounds = match &d.bounds {
            Some(b) => {
                let lo = self.eval_const(ctx, &b.lo, unit, us, "a lower bound");
                let hi = self.eval_const(ctx, &b.hi, unit, us, "an upper bound");
                Some((lo?, hi?, b))
            }
            None => None,
        };
        let reference = match &d.reference {
            Some(r) => Some(self.eval_scalar(
                ctx,
                r,
                unit.map(Unit::as_difference),
                us,
                "a `ref` value",
            )?),
            None => None,
        };
        let ref0 = match &d.ref0 {
            Some(r) => Some(self.eval_scalar(ctx, r, unit, us, "a `ref0` value")?),
            None => None,
        };
        let value = value?;
        let dim = unit.map_or(value.dim, |u| u.dim);
        let spread = |c: &mut Self, t: &Typed, span: Span, what: &str| -> Option<Vec<f64>> {
            let v: Vec<f64> = t.ids().iter().filter_map(|&i| c.b.as_const(i)).collect();
            match (&t.val, v.len()) {
                (Val::S(_), _) => Some(vec![v[0]; n]),
                (Val::V(_), m) if m == n && size.is_some() => Some(v),
                (_, m) => {
                    c.emit(
                        Diagnostic::error(
                            codes::INDEX,
                            format!("{what} has {m} values, the design variable has {n}"),
                        )
                        .with_primary(span, format!("{m} values")),
                    );
                    None
                }
            }
        };
        let init = spread(self, &value, d.value.span, "the initial value")?;
        let (lo, hi) = match &bounds {
            Some((lo, hi, b)) => {
                if lo.dim != dim || hi.dim != dim {
                    let bad = if lo.dim != dim { lo.dim } else { hi.dim };
                    self.mismatch("design bounds", (d.value.span, dim), (b.span, bad));
                    return None;
                }
                (
                    spread(self, lo, b.lo.span, "the lower bound")?,
                    spread(self, hi, b.hi.span, "the upper bound")?,
                )
            }
            None => (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]),
        };
        let unit_s = self.unit_display(d.unit.as_ref(), unit, dim);
        let display = self.display_of(d.unit.as_ref(), unit, &unit_s);
        let start = self.model.designs.len();
        let mut ok = true;
        for i in 0..n {
            let bnd = ir::Bounds {
                lower: lo[i],
                upper: hi[i],
            };
            let bspan = bounds.as_ref().map_or(d.span, |b| b.2.span);
            if bnd.lower > bnd.upper {
                self.bad_bounds(bspan, bnd.lower, bnd.upper);
                ok = false;
            } else if init[i] < bnd.lower || init[i] > bnd.upper {
                let what = if size.is_some() {
                    format!("the initial value of `{name}[{i}]`")
                } else {
                    format!("the initial value of `{name}`")
                };
                self.out_of_bounds(d.value.span, &what, init[i], bnd, bspan);
                ok = false;
            }
            self.model.designs.push(ir::DesignVar {
                name: if size.is_some() {
                    format!("{name}[{i}]")
                } else {
                    name.to_string()
                },
                group: name.to_string(),
                index: size.map(|_| i),
                init: init[i],
                bounds: bnd,
                reference: reference.unwrap_or(1.0),
                ref0: ref0.unwrap_or(0.0),
                unit: unit_s.clone(),
                display: display.clone(),
                span: d.span,
            });
        }
        if !ok {
            return None;
        }
        let ids: Vec<_> = (start..start + n)
            .map(|i| self.b.var(VarRef::Design(i)))
            .collect();
        let val = if size.is_some() {
            Val::V(ids)
        } else {
            Val::S(ids[0])
        };
        Some(Typed {
            val,
            dim,
            bare: false,
        })
    }
}
