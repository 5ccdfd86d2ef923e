//! Top-level items (everything but the blocks parsed entry by entry):
//! pest pairs → AST.

use super::ast::*;
use super::expr::kids;
use super::parser::{Cx, Rule};
use crate::diagnostics::{Diagnostic, Span};
use pest::iterators::Pair;

impl<'t> Cx<'t> {
    /// One simple item (the inner pair of `item_line`). `None` only on an
    /// internal error (reported).
    pub(crate) fn item(&self, p: Pair<'t, Rule>) -> Option<Item> {
        let span = self.span(&p);
        let rule = p.as_rule();
        let item = match rule {
            // model_item = { "model" ~ ident }
            Rule::model_item => Item::Model(ModelDecl {
                name: self.ident(self.first(p)?),
                span,
            }),
            // import_item = { "import" ~ string ~ ("as" ~ ident)? }
            Rule::import_item => {
                let mut it = kids(p).into_iter();
                let path = self.string(it.next()?);
                let alias = it.next().map(|a| self.ident(a));
                Item::Import(Import { path, alias, span })
            }
            // const_item = { "const" ~ ident ~ unit? ~ "=" ~ expr }
            Rule::const_item => {
                let (name, unit, value) = self.named_value(p)?;
                Item::Const(ConstDecl {
                    name,
                    unit,
                    value,
                    span,
                })
            }
            // param_decl = { "param" ~ ident ~ unit? ~ "=" ~ expr }
            Rule::param_decl => Item::Param(self.param_decl(p)?),
            // let_decl = { "let" ~ ident ~ unit? ~ "=" ~ expr }
            Rule::let_decl => Item::Let(self.let_decl(p)?),
            // design_item = { "design" ~ sized_name ~ unit? ~ "=" ~ expr ~ design_attr* }
            Rule::design_item => Item::Design(self.design(p)?),
            // fn_item = { "fn" ~ ident ~ "(" ~ fn_params? ~ ")" ~ unit? ~ "=" ~ expr }
            Rule::fn_item => {
                let mut name = None;
                let mut params = Vec::new();
                let mut unit = None;
                let mut body = None;
                for q in kids(p) {
                    match q.as_rule() {
                        Rule::ident => name = Some(self.ident(q)),
                        // fn_param = { ident ~ unit? }
                        Rule::fn_param => {
                            let pspan = self.span(&q);
                            let mut it = q.into_inner();
                            let pname = self.ident(it.next()?);
                            let punit = it.next().map(|u| self.unit(u));
                            params.push(FnParam {
                                name: pname,
                                unit: punit,
                                span: pspan,
                            });
                        }
                        Rule::unit => unit = Some(self.unit(q)),
                        _ => body = Some(self.expr(q)),
                    }
                }
                Item::Fn(FnDecl {
                    name: name?,
                    params,
                    unit,
                    body: body?,
                    span,
                })
            }
            // partial_item = { "partial" ~ "d" ~ "(" ~ ident ~ ")" ~ "/" ~ "d" ~ "(" ~ ident ~ ")" ~ "=" ~ expr }
            Rule::partial_item => {
                let mut it = kids(p).into_iter();
                let of = self.ident(it.next()?);
                let wrt = self.ident(it.next()?);
                let value = self.expr(it.next()?);
                Item::Partial(PartialDecl {
                    of,
                    wrt,
                    value,
                    span,
                })
            }
            // table_item = { "table" ~ ident ~ "(" ~ table_arg,* ~ ")" ~ unit? ~ "=" ~ table_source ~ "using" ~ ident ~ "extrapolate"? }
            Rule::table_item => Item::Table(self.table(p)?),
            // solver_item = { "solver" ~ "{" ~ settings ~ "}" }
            Rule::solver_item => {
                let settings = kids(p).into_iter().map(|s| self.setting(s)).collect();
                Item::Solver(SolverBlock { settings, span })
            }
            // link_item = { "link" ~ arith ~ "=" ~ arith }
            Rule::link_item => {
                let mut it = kids(p).into_iter();
                let lhs = self.expr(it.next()?);
                let rhs = self.expr(it.next()?);
                Item::Link(LinkDecl { lhs, rhs, span })
            }
            // objective_item = { ("minimize" | "maximize") ~ expr }
            Rule::objective_item => {
                let mut it = p.into_inner();
                let sense = match it.next()?.as_rule() {
                    Rule::maximize => Sense::Maximize,
                    _ => Sense::Minimize,
                };
                Item::Objective(Objective {
                    sense,
                    expr: self.expr(it.next()?),
                    span,
                })
            }
            // constraint_item = { "constraint" ~ constraint_body }
            Rule::constraint_item => Item::Constraint(self.constraint_item(p)?),
            // results_item = { "results" ~ ident ~ "=" ~ string }
            Rule::results_item => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let path = self.string(it.next()?);
                Item::Results(ResultsDecl { name, path, span })
            }
            // needs_item = { "needs" ~ need ~ ("," ~ need)* }
            Rule::needs_item => Item::Needs(NeedsDecl {
                needs: kids(p)
                    .into_iter()
                    .map(|q| self.need(q))
                    .collect::<Option<_>>()?,
                span,
            }),
            // study_item = { "study" ~ ident ~ "=" ~ string ~ ("with" ~ "(" ~ binding,* ~ ")")? }
            Rule::study_item => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let path = self.string(it.next()?);
                let mut bindings = vec![];
                for b in it {
                    let mut bi = kids(b).into_iter();
                    let r = self.ident(bi.next()?);
                    let s = self.ident(bi.next()?);
                    bindings.push((r, s));
                }
                Item::Study(StudyDecl {
                    name,
                    path,
                    bindings,
                    span,
                })
            }
            _ => {
                self.internal(span);
                return None;
            }
        };
        Some(item)
    }

    /// Report a parse tree the grammar does not allow (a bug, never input).
    pub(crate) fn internal(&self, span: crate::diagnostics::Span) {
        self.report(
            Diagnostic::error("E000", "internal parser error: unexpected parse tree")
                .with_primary(span, "here")
                .with_note("this is a bug in mdl's parser; please report it"),
        );
    }

    /// The first meaningful child (reports an internal error if missing).
    pub(crate) fn first(&self, p: Pair<'t, Rule>) -> Option<Pair<'t, Rule>> {
        let span = self.span(&p);
        let f = kids(p).into_iter().next();
        if f.is_none() {
            self.internal(span);
        }
        f
    }

    /// `KW ident unit? = expr` → (name, unit, value).
    pub(crate) fn named_value(&self, p: Pair<'t, Rule>) -> Option<(Ident, Option<Unit>, Expr)> {
        let span = self.span(&p);
        let mut name = None;
        let mut unit = None;
        let mut value = None;
        for q in kids(p) {
            match q.as_rule() {
                Rule::ident => name = Some(self.ident(q)),
                Rule::unit => unit = Some(self.unit(q)),
                _ => value = Some(self.expr(q)),
            }
        }
        match (name, value) {
            (Some(n), Some(v)) => Some((n, unit, v)),
            _ => {
                self.internal(span);
                None
            }
        }
    }

    pub(crate) fn param_decl(&self, p: Pair<'t, Rule>) -> Option<ParamDecl> {
        let span = self.span(&p);
        let (name, unit, value) = self.named_value(p)?;
        Some(ParamDecl {
            name,
            unit,
            value,
            span,
        })
    }

    pub(crate) fn let_decl(&self, p: Pair<'t, Rule>) -> Option<LetDecl> {
        let span = self.span(&p);
        let (name, unit, value) = self.named_value(p)?;
        Some(LetDecl {
            name,
            unit,
            value,
            span,
        })
    }

    // output_decl = { "output" ~ ident ~ unit? ~ "=" ~ expr }
    pub(crate) fn output_decl(&self, p: Pair<'t, Rule>) -> Option<OutputDecl> {
        let span = self.span(&p);
        let (name, unit, value) = self.named_value(p)?;
        Some(OutputDecl {
            name,
            unit,
            value,
            span,
        })
    }

    // constraint_item = { "constraint" ~ constraint_body }
    pub(crate) fn constraint_item(&self, p: Pair<'t, Rule>) -> Option<ConstraintItem> {
        let span = self.span(&p);
        let body = self.first(p)?;
        Some(ConstraintItem {
            constraint: self.constraint(body),
            span,
        })
    }

    fn design(&self, p: Pair<'t, Rule>) -> Option<DesignDecl> {
        let span = self.span(&p);
        let mut it = kids(p).into_iter();
        // sized_name = ${ ident ~ ("[" ~ (integer | ident) ~ "]")? }
        let mut sn = it.next()?.into_inner();
        let name = self.ident(sn.next()?);
        let size = sn.next().map(|s| match s.as_rule() {
            Rule::integer => self.integer_expr(s),
            _ => {
                let id = self.ident(s);
                Expr {
                    span: id.span,
                    kind: ExprKind::Ident(id),
                }
            }
        });
        let mut unit = None;
        let mut value = None;
        let mut bounds: Option<Bounds> = None;
        let mut reference: Option<Expr> = None;
        let mut ref0: Option<Expr> = None;
        for q in it {
            let qspan = self.span(&q);
            match q.as_rule() {
                Rule::unit => unit = Some(self.unit(q)),
                // bounds_attr = { "in" ~ bounds }
                Rule::bounds_attr => {
                    let b = self.bounds(self.first(q)?);
                    self.once(&mut bounds, b, qspan, "in");
                }
                // ref_attr = { "ref" ~ arith }
                Rule::ref_attr => {
                    let r = self.expr(self.first(q)?);
                    self.once(&mut reference, r, qspan, "ref");
                }
                // ref0_attr = { "ref0" ~ arith }
                Rule::ref0_attr => {
                    let r = self.expr(self.first(q)?);
                    self.once(&mut ref0, r, qspan, "ref0");
                }
                _ => value = Some(self.expr(q)),
            }
        }
        Some(DesignDecl {
            name,
            size,
            unit,
            value: value?,
            bounds,
            reference,
            ref0,
            span,
        })
    }

    /// Store an attribute, reporting E008 if it was already given.
    pub(crate) fn once<T>(
        &self,
        slot: &mut Option<T>,
        v: T,
        at: crate::diagnostics::Span,
        what: &str,
    ) {
        if slot.is_some() {
            self.report(
                Diagnostic::error("E008", format!("`{what}` is given twice"))
                    .with_primary(at, "second time here")
                    .with_hint(format!("remove one of the `{what}` attributes")),
            );
        } else {
            *slot = Some(v);
        }
    }

    fn table(&self, p: Pair<'t, Rule>) -> Option<TableDecl> {
        let span = self.span(&p);
        let mut name = None;
        let mut args = Vec::new();
        let mut unit = None;
        let mut source = None;
        let mut method = None;
        let mut extrapolate = false;
        for q in kids(p) {
            let qspan = self.span(&q);
            match q.as_rule() {
                Rule::ident if name.is_none() => name = Some(self.ident(q)),
                Rule::ident => method = Some(self.ident(q)),
                // table_arg = { ident ~ unit? }
                Rule::table_arg => {
                    let mut it = q.into_inner();
                    let an = self.ident(it.next()?);
                    let au = it.next().map(|u| self.unit(u));
                    args.push(TableArg {
                        name: an,
                        unit: au,
                        span: qspan,
                    });
                }
                Rule::unit => unit = Some(self.unit(q)),
                Rule::extrapolate => extrapolate = true,
                // csv_source = { "csv" ~ "(" ~ string ~ "," ~ column ~ "," ~ column ~ ")" }
                Rule::csv_source => {
                    let mut it = kids(q).into_iter();
                    let path = self.string(it.next()?);
                    let xcol = self.column(it.next()?);
                    let ycol = self.column(it.next()?);
                    source = Some(TableSource {
                        kind: TableSourceKind::Csv { path, xcol, ycol },
                        span: qspan,
                    });
                }
                // csv2d_source = { "csv2d" ~ "(" ~ string ~ ")" }
                Rule::csv2d_source => {
                    let path = self.string(self.first(q)?);
                    source = Some(TableSource {
                        kind: TableSourceKind::Csv2d { path },
                        span: qspan,
                    });
                }
                // data_source = { "data" ~ "(" ~ expr ~ "," ~ expr ~ ")" }
                // history_source = { "history" ~ "(" ~ ident ~ "," ~ path ~ ")" }
                Rule::history_source => {
                    let mut it = kids(q).into_iter();
                    let results = self.ident(it.next()?);
                    let series = self.ident(it.next()?);
                    source = Some(TableSource {
                        kind: TableSourceKind::History { results, series },
                        span: qspan,
                    });
                }
                Rule::data_source => {
                    let mut it = kids(q).into_iter();
                    let xs = self.expr(it.next()?);
                    let ys = self.expr(it.next()?);
                    source = Some(TableSource {
                        kind: TableSourceKind::Data { xs, ys },
                        span: qspan,
                    });
                }
                _ => self.internal(qspan),
            }
        }
        Some(TableDecl {
            name: name?,
            args,
            unit,
            source: source?,
            method: method?,
            extrapolate,
            span,
        })
    }

    // need = { path ~ unit? }: `A_gen [m^2]` or `climb.v [m/s]`
    fn need(&self, q: Pair<'t, Rule>) -> Option<Need> {
        let span = self.span(&q);
        let mut it = q.into_inner();
        let path = it.next()?;
        let pspan = self.span(&path);
        let (phase, name) = match path.as_str().split_once('.') {
            Some((ph, v)) => {
                let split = pspan.start + ph.len() as u32;
                let phase = Ident {
                    name: ph.to_string(),
                    span: Span {
                        end: split,
                        ..pspan
                    },
                };
                let name = Ident {
                    name: v.to_string(),
                    span: Span {
                        start: split + 1,
                        ..pspan
                    },
                };
                (Some(phase), name)
            }
            None => (None, self.ident(path)),
        };
        Some(Need {
            phase,
            name,
            unit: it.next().map(|u| self.unit(u)),
            span,
        })
    }

    // column = _{ ident | string }
    pub(crate) fn column(&self, p: Pair<'t, Rule>) -> Ident {
        match p.as_rule() {
            Rule::string => {
                let s = self.string(p);
                Ident {
                    name: s.value,
                    span: s.span,
                }
            }
            _ => self.ident(p),
        }
    }
}
