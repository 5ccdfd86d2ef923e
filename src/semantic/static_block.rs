//! Static blocks: `static NAME { wing …; let a = vlm(w, alpha = …); let p = polar_fit(a, b);
//! let/param/constraint/output … }` lowered to ordinary expressions of design variables and
//! of synthetic primitive variables (see [`crate::ir::statics`] for the architecture).
//!
//! - A primitive (`a.CL`, `a.CDi`, `a.CDi_near`, `a.e`, `w.area`, `w.mac`, `w.AR`,
//!   `w.span`) used anywhere becomes one synthetic design variable `NAME.a.CL`, free, with
//!   its value at the initial design as initial value and (its magnitude) as scaling
//!   reference.
//! - `polar_fit(a1, a2)` is the paper's two-point fit (eqs. 5–13, `spec/explorer.md` §2)
//!   written out as expressions: `CL_alpha = (CL2 − CL1)/(α2 − α1)`,
//!   `CL0 = CL1 − α1 CL_alpha`, `k = (CDi2 − CDi1)/(CL2² − CL1²)`, `CD0 = CDi1 − k CL1²`.
//! - Blocks are lowered on first use of one of their outputs (from anywhere) or in file order.
//! - Checking evaluates nothing: the primitives' variables are declared with initial value 0
//!   and reference 1. Loading then evaluates each block at the initial design with its
//!   evaluator ([`crate::aero::static_eval`], see [`crate::app::load_file`]): the primitives start
//!   at their values, and a wing that cannot be meshed there (a negative chord, …) is the
//!   error [`static_eval_failed`], naming its line.

use super::codes;
use super::scope::{Checker, Ctx, Scope, Typed};
use super::units::Dim;
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, BinOp, Primitive, VarRef, Where};
use crate::syntax::ast;
use std::collections::HashMap;

/// Lowering state of one static block.
pub enum StaticState {
    Todo,
    InProgress,
    /// Outputs by name (`None` when the block had errors).
    Done(Option<HashMap<String, Typed>>),
}

/// The error of a static block that cannot be evaluated at the initial design (`msg` from
/// its evaluator, naming the model line), reported where loading evaluates the blocks.
pub fn static_eval_failed(block: &ir::StaticBlock, msg: String) -> Diagnostic {
    Diagnostic::error(
        codes::STATIC_EVAL,
        format!(
            "static block `{}` cannot be evaluated at the initial design",
            block.name
        ),
    )
    .with_primary(block.name_span, "evaluated here")
    .with_note(msg)
}

/// A declared static block.
pub struct StaticSlot<'a> {
    pub ast: &'a ast::StaticBlock,
    pub scope: Scope,
    pub state: StaticState,
}

/// What a name inside the block being lowered stands for.
#[derive(Clone)]
enum Object {
    Wing(usize),
    Analysis(usize),
    Polar(HashMap<&'static str, Typed>),
    /// An object whose definition had errors (uses of it report nothing more).
    Failed,
}

/// The block being lowered.
#[derive(Default)]
pub struct StaticFrame {
    name: String,
    objects: HashMap<String, Object>,
    eval: ir::StaticEval,
    prims: HashMap<Primitive, Typed>,
}

fn prim_of(obj: &Object, field: &str) -> Option<(Primitive, Dim)> {
    let area = Dim::LENGTH.mul(Dim::LENGTH);
    Some(match (obj, field) {
        (Object::Wing(w), "area") => (Primitive::Area(*w), area),
        (Object::Wing(w), "mac") => (Primitive::Mac(*w), Dim::LENGTH),
        (Object::Wing(w), "AR") => (Primitive::AspectRatio(*w), Dim::NONE),
        (Object::Wing(w), "span") => (Primitive::Span(*w), Dim::LENGTH),
        (Object::Analysis(a), "CL") => (Primitive::Cl(*a), Dim::NONE),
        (Object::Analysis(a), "CDi") => (Primitive::Cdi(*a), Dim::NONE),
        (Object::Analysis(a), "CDi_near") => (Primitive::CdiNear(*a), Dim::NONE),
        (Object::Analysis(a), "e") => (Primitive::Efficiency(*a), Dim::NONE),
        _ => return None,
    })
}

fn fields_of(obj: &Object) -> &'static str {
    match obj {
        Object::Wing(_) => "area, mac, AR, span",
        Object::Analysis(_) => "CL, CDi, CDi_near, e, alpha",
        Object::Polar(_) => "CL_alpha, CL0, k, CD0",
        Object::Failed => "",
    }
}

impl<'a> Checker<'a> {
    /// Declares a static block (pass 1).
    pub(super) fn declare_static(&mut self, s: &'a ast::StaticBlock, scope: &Scope) {
        self.static_slots.push(StaticSlot {
            ast: s,
            scope: scope.clone(),
            state: StaticState::Todo,
        });
    }

    /// Lowers every static block not lowered yet (pass 3).
    pub(super) fn lower_all_statics(&mut self) {
        for k in 0..self.static_slots.len() {
            self.static_outputs(k, self.static_slots[k].ast.name.span);
        }
    }

    /// `NAME.field` where `NAME` is the static block declared at `decl`.
    pub(super) fn static_output(
        &mut self,
        decl: Span,
        field: &ast::Ident,
        span: Span,
    ) -> Option<Typed> {
        let k = self
            .static_slots
            .iter()
            .position(|s| s.ast.name.span == decl)?;
        let outs = self.static_outputs(k, span)?;
        let name = self.static_slots[k].ast.name.name.clone();
        match outs.get(&field.name) {
            Some(t) => Some(t.clone()),
            None => {
                let mut names: Vec<&String> = outs.keys().collect();
                names.sort();
                let list = names
                    .iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", ");
                self.emit(
                    Diagnostic::error(
                        codes::STATIC_UNAVAILABLE,
                        format!("static block `{name}` has no output `{}`", field.name),
                    )
                    .with_primary(field.span, "not an output")
                    .with_hint(format!("its outputs: {list}")),
                );
                None
            }
        }
    }

    fn static_outputs(&mut self, k: usize, use_span: Span) -> Option<HashMap<String, Typed>> {
        match &self.static_slots[k].state {
            StaticState::Done(v) => return v.clone(),
            StaticState::InProgress => {
                let name = self.static_slots[k].ast.name.name.clone();
                self.emit(
                    Diagnostic::error(
                        codes::CYCLE,
                        format!("static block `{name}` uses its own outputs"),
                    )
                    .with_primary(use_span, "this use closes the cycle"),
                );
                return None;
            }
            StaticState::Todo => {}
        }
        self.static_slots[k].state = StaticState::InProgress;
        let (ast, scope) = (self.static_slots[k].ast, self.static_slots[k].scope.clone());
        let r = self.lower_static_block(ast, &scope);
        self.static_slots[k].state = StaticState::Done(r.clone());
        r
    }

    /// `base.field` inside the block being lowered, when `base` is one of its objects.
    pub(super) fn static_member(
        &mut self,
        base: &str,
        field: &ast::Ident,
        span: Span,
    ) -> Option<Option<Typed>> {
        let obj = self.static_frames.last()?.objects.get(base)?.clone();
        if let Object::Failed = obj {
            return Some(None);
        }
        if let (Object::Analysis(a), "alpha") = (&obj, field.name.as_str()) {
            let alpha = self.static_frames.last()?.eval.analyses[*a].alpha;
            return Some(Some(Typed::scalar(self.b.konst(alpha), Dim::NONE)));
        }
        if let Object::Polar(fields) = &obj {
            if let Some(t) = fields.get(field.name.as_str()) {
                return Some(Some(t.clone()));
            }
        }
        let Some((p, dim)) = prim_of(&obj, &field.name) else {
            self.emit(
                Diagnostic::error(
                    codes::STATIC_UNAVAILABLE,
                    format!("`{base}` has no field `{}`", field.name),
                )
                .with_primary(field.span, "unknown field")
                .with_hint(format!("its fields: {}", fields_of(&obj))),
            );
            return Some(None);
        };
        let frame = self.static_frames.last()?;
        if let Some(t) = frame.prims.get(&p) {
            return Some(Some(t.clone()));
        }
        let label = format!("{}.{base}.{}", frame.name, field.name);
        let design = self.model.designs.len();
        // Initial value and reference are the primitive's value at the initial design,
        // set when loading evaluates the block.
        self.model.designs.push(ir::DesignVar {
            name: label.clone(),
            group: label.clone(),
            index: None,
            init: 0.0,
            bounds: ir::Bounds::FREE,
            reference: 1.0,
            ref0: 0.0,
            unit: dim.si_text(),
            display: ir::DisplayUnit::si(dim.si_text()),
            span,
        });
        let t = Typed::scalar(self.b.var(VarRef::Design(design)), dim);
        let frame = self.static_frames.last_mut()?;
        frame.eval.uses.push(ir::PrimitiveUse {
            what: p,
            design,
            label,
        });
        frame.prims.insert(p, t.clone());
        Some(Some(t))
    }

    fn lower_static_block(
        &mut self,
        s: &'a ast::StaticBlock,
        scope: &Scope,
    ) -> Option<HashMap<String, Typed>> {
        self.static_frames.push(StaticFrame {
            name: s.name.name.clone(),
            ..StaticFrame::default()
        });
        let r = self.lower_static_entries(s, scope);
        let frame = self.static_frames.pop()?;
        let (mut outputs, output_exprs, objects) = r?;
        let names: Vec<String> = output_exprs
            .iter()
            .map(|o: &ir::Output| o.name.clone())
            .collect();
        self.model.statics.push(ir::StaticBlock {
            name: s.name.name.clone(),
            objects,
            outputs: names,
            output_exprs,
            eval: frame.eval,
            name_span: s.name.span,
            span: s.span,
        });
        outputs.shrink_to_fit();
        Some(outputs)
    }

    #[allow(clippy::type_complexity)]
    fn lower_static_entries(
        &mut self,
        s: &'a ast::StaticBlock,
        scope: &Scope,
    ) -> Option<(
        HashMap<String, Typed>,
        Vec<ir::Output>,
        Vec<(String, String)>,
    )> {
        let mut ctx = Ctx::in_scope(scope);
        let mut outputs = HashMap::new();
        let mut output_exprs = vec![];
        let mut objects = vec![];
        let mut declared: HashMap<String, super::scope::Symbol> = HashMap::new();
        let mut ok = true;
        let block = s.name.name.clone();
        for e in &s.entries {
            let id = match e {
                ast::StaticEntry::Object(o) => &o.name,
                ast::StaticEntry::Let(l) => &l.name,
                ast::StaticEntry::Param(p) => &p.name,
                ast::StaticEntry::Output(o) => &o.name,
                ast::StaticEntry::Constraint(_) => &s.name,
            };
            if !matches!(e, ast::StaticEntry::Constraint(_)) {
                let sym = super::scope::Symbol {
                    sym: super::scope::Sym::Alias,
                    span: id.span,
                };
                Self::declare_in(&mut self.diags, &mut declared, &id.name, sym);
            }
            match e {
                ast::StaticEntry::Object(o) => {
                    objects.push((o.kind.name.clone(), o.name.name.clone()));
                    if o.kind.name != "wing" {
                        self.bad_wing(
                            o.kind.span,
                            format!(
                                "unknown object kind `{}` (static blocks know `wing`)",
                                o.kind.name
                            ),
                            "unknown kind",
                        );
                        self.static_failed_object(&o.name.name);
                        ok = false;
                        continue;
                    }
                    match self.lower_wing(&mut ctx, &block, o) {
                        Some(w) => {
                            let frame = self.static_frames.last_mut()?;
                            frame.eval.wings.push(w);
                            let i = frame.eval.wings.len() - 1;
                            frame.objects.insert(o.name.name.clone(), Object::Wing(i));
                        }
                        None => {
                            self.static_failed_object(&o.name.name);
                            ok = false
                        }
                    }
                }
                ast::StaticEntry::Let(l) => {
                    let call = match &l.value.kind {
                        ast::ExprKind::Call { callee, args } => {
                            callee.segments.last().map(|c| (c.name.as_str(), args))
                        }
                        _ => None,
                    };
                    match call {
                        Some(("vlm", args)) => match self.lower_vlm(&mut ctx, l, args) {
                            Some(a) => {
                                let frame = self.static_frames.last_mut()?;
                                frame.eval.analyses.push(a);
                                let i = frame.eval.analyses.len() - 1;
                                frame
                                    .objects
                                    .insert(l.name.name.clone(), Object::Analysis(i));
                            }
                            None => {
                                self.static_failed_object(&l.name.name);
                                ok = false
                            }
                        },
                        Some(("polar_fit", args)) => match self.lower_polar(&mut ctx, l, args) {
                            Some(p) => {
                                let frame = self.static_frames.last_mut()?;
                                frame.objects.insert(l.name.name.clone(), Object::Polar(p));
                            }
                            None => {
                                self.static_failed_object(&l.name.name);
                                ok = false
                            }
                        },
                        _ => match self.value_with_unit(&mut ctx, &l.value, l.unit.as_ref()) {
                            Some(t) => ctx.locals.push((l.name.name.clone(), t)),
                            None => ok = false,
                        },
                    }
                }
                ast::StaticEntry::Param(p) => {
                    let unit = self.unit_of(p.unit.as_ref()).ok()?;
                    match self.eval_const(
                        &mut ctx,
                        &p.value,
                        unit,
                        p.unit.as_ref().map(|u| u.span),
                        "a `param` value",
                    ) {
                        Some(t) => ctx
                            .locals
                            .push((p.name.name.clone(), Typed { bare: false, ..t })),
                        None => ok = false,
                    }
                }
                ast::StaticEntry::Constraint(c) => {
                    match self.lower_constraint(&mut ctx, &c.constraint, Where::Path) {
                        Some(mut k) => {
                            k.label = format!("{block}: {}", k.label);
                            self.model.constraints.push(k)
                        }
                        None => ok = false,
                    }
                }
                ast::StaticEntry::Output(o) => {
                    match self.value_with_unit(&mut ctx, &o.value, o.unit.as_ref()) {
                        Some(t) => {
                            let unit = self.unit_of(o.unit.as_ref()).ok().flatten();
                            let unit_s = self.unit_display(o.unit.as_ref(), unit, t.dim);
                            let display = self.display_of(o.unit.as_ref(), unit, &unit_s);
                            if let super::scope::Val::S(id) = t.val {
                                output_exprs.push(ir::Output {
                                    name: o.name.name.clone(),
                                    unit: unit_s,
                                    display,
                                    expr: id,
                                });
                            } else {
                                self.emit(
                                    Diagnostic::error(
                                        codes::INDEX,
                                        "a static output must be a scalar",
                                    )
                                    .with_primary(o.value.span, "a vector"),
                                );
                                ok = false;
                                continue;
                            }
                            ctx.locals.push((o.name.name.clone(), t.clone()));
                            outputs.insert(o.name.name.clone(), t);
                        }
                        None => ok = false,
                    }
                }
            }
        }
        if !ok {
            return None;
        }
        Some((outputs, output_exprs, objects))
    }

    fn static_failed_object(&mut self, name: &str) {
        if let Some(f) = self.static_frames.last_mut() {
            f.objects.insert(name.to_string(), Object::Failed);
        }
    }

    /// `vlm(w, alpha = A)`.
    fn lower_vlm(
        &mut self,
        ctx: &mut Ctx,
        l: &ast::LetDecl,
        args: &[ast::Arg],
    ) -> Option<ir::AnalysisDef> {
        let mut wing = None;
        let mut alpha = None;
        for a in args {
            match (a.name.as_ref().map(|n| n.name.as_str()), &a.value.kind) {
                (None, ast::ExprKind::Ident(i)) if wing.is_none() => {
                    match self.static_frames.last()?.objects.get(&i.name) {
                        Some(Object::Wing(w)) => wing = Some(*w),
                        Some(Object::Failed) => return None,
                        _ => {
                            self.bad_wing(
                                a.value.span,
                                format!("`{}` is not a wing of this static block", i.name),
                                "not a wing",
                            );
                            return None;
                        }
                    }
                }
                (Some("alpha"), _) | (None, _) if alpha.is_none() && wing.is_some() => {
                    alpha = Some(self.eval_scalar(
                        ctx,
                        &a.value,
                        Some(super::units::Unit::ONE),
                        None,
                        "the angle of attack",
                    )?);
                }
                _ => {
                    self.bad_wing(
                        a.span,
                        "`vlm` takes a wing and `alpha = ANGLE`",
                        "unexpected argument",
                    );
                    return None;
                }
            }
        }
        let (Some(wing), Some(alpha)) = (wing, alpha) else {
            self.bad_wing(
                l.value.span,
                "`vlm` takes a wing and `alpha = ANGLE`: `vlm(w, alpha = 2 [deg])`",
                "incomplete",
            );
            return None;
        };
        Some(ir::AnalysisDef {
            name: l.name.name.clone(),
            wing,
            alpha,
        })
    }

    /// `polar_fit(a1, a2)`: paper eqs. 5–13 as expressions of the primitives.
    fn lower_polar(
        &mut self,
        _ctx: &mut Ctx,
        l: &ast::LetDecl,
        args: &[ast::Arg],
    ) -> Option<HashMap<&'static str, Typed>> {
        let names: Vec<&ast::Ident> = args
            .iter()
            .filter_map(|a| match (&a.name, &a.value.kind) {
                (None, ast::ExprKind::Ident(i)) => Some(i),
                _ => None,
            })
            .collect();
        if names.len() != 2 || args.len() != 2 {
            self.bad_wing(
                l.value.span,
                "`polar_fit(a1, a2)` takes two `vlm` analyses",
                "here",
            );
            return None;
        }
        let mut pts = vec![];
        for i in &names {
            let a = match self.static_frames.last()?.objects.get(&i.name) {
                Some(Object::Analysis(a)) => *a,
                Some(Object::Failed) => return None,
                _ => {
                    self.bad_wing(
                        i.span,
                        format!("`{}` is not a `vlm` analysis of this static block", i.name),
                        "not an analysis",
                    );
                    return None;
                }
            };
            let alpha = self.static_frames.last()?.eval.analyses[a].alpha;
            let mk = |f: &str| ast::Ident {
                name: f.into(),
                span: i.span,
            };
            let cl = self.static_member(&i.name, &mk("CL"), i.span)??;
            let cd = self.static_member(&i.name, &mk("CDi"), i.span)??;
            pts.push((alpha, cl.ids()[0], cd.ids()[0]));
        }
        let ((a1, cl1, cd1), (a2, cl2, cd2)) = (pts[0], pts[1]);
        if a1 == a2 {
            self.bad_wing(
                l.value.span,
                "the two analyses of `polar_fit` are at the same angle of attack",
                "undetermined fit",
            );
            return None;
        }
        let b = &mut self.b;
        let da = b.konst(a2 - a1);
        let dcl = b.binary(BinOp::Sub, cl2, cl1);
        let cla = b.binary(BinOp::Div, dcl, da);
        let a1k = b.konst(a1);
        let t = b.binary(BinOp::Mul, a1k, cla);
        let cl0 = b.binary(BinOp::Sub, cl1, t);
        let sq1 = b.binary(BinOp::Mul, cl1, cl1);
        let sq2 = b.binary(BinOp::Mul, cl2, cl2);
        let dsq = b.binary(BinOp::Sub, sq2, sq1);
        let dcd = b.binary(BinOp::Sub, cd2, cd1);
        let k = b.binary(BinOp::Div, dcd, dsq);
        let t = b.binary(BinOp::Mul, k, sq1);
        let cd0 = b.binary(BinOp::Sub, cd1, t);
        let mut m = HashMap::new();
        m.insert("CL_alpha", Typed::scalar(cla, Dim::NONE));
        m.insert("CL0", Typed::scalar(cl0, Dim::NONE));
        m.insert("k", Typed::scalar(k, Dim::NONE));
        m.insert("CD0", Typed::scalar(cd0, Dim::NONE));
        Some(m)
    }
}
