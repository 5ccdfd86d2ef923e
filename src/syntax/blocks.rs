//! Blocks parsed entry by entry — `phase`, `static`, `component`, `graph` —
//! and phase variable attributes: pest pairs → AST.

use super::ast::*;
use super::expr::kids;
use super::parser::{Block, Cx, Rule};
use crate::diagnostics::{Diagnostic, Span};
use pest::iterators::Pair;

/// A parsed block head.
pub(crate) enum Head {
    Phase { name: Ident },
    Static { name: Ident },
    Component { name: Ident, params: Vec<CompParam> },
    Graph { name: Ident, phase: Ident },
}

/// A parsed block entry (short-lived: one at a time, so its size does not matter).
#[allow(clippy::large_enum_variant)]
pub(crate) enum Entry {
    Phase(PhaseEntry),
    Static(StaticEntry),
    Component(ComponentEntry),
    Graph(GraphEntry),
}

/// Which declaration a set of attributes belongs to (decides which are allowed).
#[derive(Clone, Copy)]
enum VarKind {
    Time,
    State,
    Control,
    Algebraic,
}

impl VarKind {
    fn word(self) -> &'static str {
        match self {
            VarKind::Time => "time",
            VarKind::State => "state",
            VarKind::Control => "control",
            VarKind::Algebraic => "algebraic",
        }
    }
    /// The attributes allowed on this kind (as written).
    fn allowed(self) -> &'static [&'static str] {
        match self {
            VarKind::Time => &["initial", "final", "duration", "guess", "ref"],
            VarKind::State => &[
                "initial",
                "final",
                "in",
                "guess",
                "ref",
                "ref0",
                "defect_ref",
            ],
            VarKind::Control => &[
                "initial", "final", "in", "guess", "ref", "ref0", "bspline", "nodes",
            ],
            VarKind::Algebraic => &["in", "guess", "ref", "ref0"],
        }
    }
}

impl<'t> Cx<'t> {
    // phase_head = { "phase" ~ ident ~ "{" } (and the static, component, graph heads)
    pub(crate) fn block_head(&self, kind: Block, p: Pair<'t, Rule>) -> Option<Head> {
        let mut it = kids(p).into_iter();
        let name = self.ident(it.next()?);
        Some(match kind {
            Block::Phase => Head::Phase { name },
            Block::Static => Head::Static { name },
            // component_head = { "component" ~ ident ~ "(" ~ comp_params? ~ ")" ~ "{" }
            Block::Component => {
                let mut params = Vec::new();
                for q in it {
                    // comp_param = { ident ~ unit? ~ ("=" ~ expr)? }
                    let span = self.span(&q);
                    let mut name = None;
                    let mut unit = None;
                    let mut default = None;
                    for r in q.into_inner() {
                        match r.as_rule() {
                            Rule::ident => name = Some(self.ident(r)),
                            Rule::unit => unit = Some(self.unit(r)),
                            _ => default = Some(self.expr(r)),
                        }
                    }
                    params.push(CompParam {
                        name: name?,
                        unit,
                        default,
                        span,
                    });
                }
                Head::Component { name, params }
            }
            // graph_head = { "graph" ~ ident ~ "in" ~ ident ~ "{" }
            Block::Graph => Head::Graph {
                name,
                phase: self.ident(it.next()?),
            },
        })
    }

    /// The AST item of a block from its head and entries.
    pub(crate) fn finish_block(&self, head: Head, entries: Vec<Entry>, span: Span) -> Item {
        match head {
            Head::Phase { name } => Item::Phase(Phase {
                name,
                entries: entries
                    .into_iter()
                    .filter_map(|e| {
                        if let Entry::Phase(x) = e {
                            Some(x)
                        } else {
                            None
                        }
                    })
                    .collect(),
                span,
            }),
            Head::Static { name } => Item::Static(StaticBlock {
                name,
                entries: entries
                    .into_iter()
                    .filter_map(|e| {
                        if let Entry::Static(x) = e {
                            Some(x)
                        } else {
                            None
                        }
                    })
                    .collect(),
                span,
            }),
            Head::Component { name, params } => Item::Component(ComponentDef {
                name,
                params,
                entries: entries
                    .into_iter()
                    .filter_map(|e| {
                        if let Entry::Component(x) = e {
                            Some(x)
                        } else {
                            None
                        }
                    })
                    .collect(),
                span,
            }),
            Head::Graph { name, phase } => Item::Graph(GraphBlock {
                name,
                phase,
                entries: entries
                    .into_iter()
                    .filter_map(|e| {
                        if let Entry::Graph(x) = e {
                            Some(x)
                        } else {
                            None
                        }
                    })
                    .collect(),
                span,
            }),
        }
    }

    /// One block entry (the inner pair of a `*_entry_line`).
    pub(crate) fn block_entry(&self, kind: Block, p: Pair<'t, Rule>) -> Option<Entry> {
        let before = self.error_count();
        let span = self.span(&p);
        let e = match kind {
            Block::Phase => self.phase_entry(p).map(Entry::Phase),
            Block::Static => self.static_entry(p).map(Entry::Static),
            Block::Component => self.component_entry(p).map(Entry::Component),
            Block::Graph => self.graph_entry(p).map(Entry::Graph),
        };
        if e.is_none() && self.error_count() == before {
            self.internal(span);
        }
        e
    }

    fn phase_entry(&self, p: Pair<'t, Rule>) -> Option<PhaseEntry> {
        let span = self.span(&p);
        Some(match p.as_rule() {
            // time_decl = { "time" ~ ident ~ unit? ~ var_attr* }
            Rule::time_decl => PhaseEntry::Time(self.var_decl(p, VarKind::Time)?),
            // state_decl = { "state" ~ ident ~ unit? ~ var_attr* }
            Rule::state_decl => PhaseEntry::State(self.var_decl(p, VarKind::State)?),
            // control_decl = { "control" ~ ident ~ unit? ~ var_attr* }
            Rule::control_decl => PhaseEntry::Control(self.var_decl(p, VarKind::Control)?),
            // algebraic_decl = { "algebraic" ~ ident ~ unit? ~ var_attr* }
            Rule::algebraic_decl => PhaseEntry::Algebraic(self.var_decl(p, VarKind::Algebraic)?),
            // param_decl = { "param" ~ ident ~ unit? ~ "=" ~ expr }
            Rule::param_decl => PhaseEntry::Param(self.param_decl(p)?),
            // let_decl = { "let" ~ ident ~ unit? ~ "=" ~ expr }
            Rule::let_decl => PhaseEntry::Let(self.let_decl(p)?),
            // der_eq = { "der" ~ ident ~ "=" ~ expr }
            Rule::der_eq => {
                let mut it = kids(p).into_iter();
                let state = self.ident(it.next()?);
                PhaseEntry::Der(DerEq {
                    state,
                    value: self.expr(it.next()?),
                    span,
                })
            }
            // solve_eq = { "solve" ~ ident ~ "from" ~ arith ~ "=" ~ arith }
            Rule::solve_eq => {
                let mut it = kids(p).into_iter();
                let var = self.ident(it.next()?);
                let lhs = self.expr(it.next()?);
                let rhs = self.expr(it.next()?);
                PhaseEntry::Solve(SolveEq {
                    var,
                    lhs,
                    rhs,
                    span,
                })
            }
            // path_con = { "path" ~ constraint_body }
            Rule::path_con => PhaseEntry::Path(self.constraint(self.first(p)?)),
            // boundary_con = { ("initial" | "final") ~ constraint_body }
            Rule::boundary_con => {
                let mut it = p.into_inner();
                let at = match it.next()?.as_rule() {
                    Rule::at_final => BoundaryAt::Final,
                    _ => BoundaryAt::Initial,
                };
                PhaseEntry::Boundary(BoundaryCon {
                    at,
                    constraint: self.constraint(it.next()?),
                    span,
                })
            }
            // output_decl = { "output" ~ ident ~ unit? ~ "=" ~ expr }
            Rule::output_decl => PhaseEntry::Output(self.output_decl(p)?),
            // transcription = { "transcription" ~ ident ~ "(" ~ args? ~ ")" }
            Rule::transcription => {
                let mut it = kids(p).into_iter();
                let method = self.ident(it.next()?);
                PhaseEntry::Transcription(Transcription {
                    method,
                    args: self.args(it),
                    span,
                })
            }
            _ => return None,
        })
    }

    fn var_decl(&self, p: Pair<'t, Rule>, kind: VarKind) -> Option<VarDecl> {
        let span = self.span(&p);
        let mut it = kids(p).into_iter();
        let name = self.ident(it.next()?);
        let mut unit = None;
        let mut a = VarAttrs::default();
        for q in it {
            let qspan = self.span(&q);
            let word = self.text[qspan.start as usize..]
                .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .next()
                .unwrap_or("");
            let rule = q.as_rule();
            if rule == Rule::unit {
                unit = Some(self.unit(q));
                continue;
            }
            let word = if rule == Rule::bounds_attr {
                "in"
            } else {
                word
            };
            if !kind.allowed().contains(&word) {
                let list: Vec<String> = kind.allowed().iter().map(|w| format!("`{w}`")).collect();
                self.report(
                    Diagnostic::error(
                        "E007",
                        format!("`{word}` is not allowed on a `{}` declaration", kind.word()),
                    )
                    .with_primary(qspan, "not allowed here")
                    .with_note(format!(
                        "a `{}` declaration takes {}",
                        kind.word(),
                        list.join(", ")
                    )),
                );
                continue;
            }
            match rule {
                // initial_attr = { "initial" ~ boundary_spec }
                Rule::initial_attr => {
                    let v = self.boundary_spec(self.first(q)?)?;
                    self.once(&mut a.initial, v, qspan, "initial");
                }
                // final_attr = { "final" ~ boundary_spec }
                Rule::final_attr => {
                    let v = self.boundary_spec(self.first(q)?)?;
                    self.once(&mut a.final_, v, qspan, "final");
                }
                // duration_attr = { "duration" ~ (free_range | boundary_spec) }
                Rule::duration_attr => {
                    let v = self.boundary_spec(self.first(q)?)?;
                    self.once(&mut a.duration, v, qspan, "duration");
                }
                // bounds_attr = { "in" ~ bounds }
                Rule::bounds_attr => {
                    let b = self.bounds(self.first(q)?);
                    self.once(&mut a.bounds, b, qspan, "in");
                }
                // guess_attr = { "guess" ~ (csv_source | history_source | arith ~ ("to" ~ arith)?) }
                Rule::guess_attr => {
                    let mut gi = kids(q).into_iter();
                    let first = gi.next()?;
                    let kind = match first.as_rule() {
                        Rule::csv_source => {
                            let mut it = kids(first).into_iter();
                            GuessKind::Csv {
                                path: self.string(it.next()?),
                                tcol: self.column(it.next()?),
                                col: self.column(it.next()?),
                            }
                        }
                        Rule::history_source => {
                            let mut it = kids(first).into_iter();
                            GuessKind::History {
                                results: self.ident(it.next()?),
                                series: self.ident(it.next()?),
                            }
                        }
                        _ => GuessKind::Values {
                            from: self.expr(first),
                            to: gi.next().map(|t| self.expr(t)),
                        },
                    };
                    self.once(&mut a.guess, Guess { kind, span: qspan }, qspan, "guess");
                }
                // ref_attr = { "ref" ~ arith }
                Rule::ref_attr => {
                    let r = self.expr(self.first(q)?);
                    self.once(&mut a.reference, r, qspan, "ref");
                }
                // ref0_attr = { "ref0" ~ arith }
                Rule::ref0_attr => {
                    let r = self.expr(self.first(q)?);
                    self.once(&mut a.ref0, r, qspan, "ref0");
                }
                // defect_ref_attr = { "defect_ref" ~ arith }
                Rule::defect_ref_attr => {
                    let r = self.expr(self.first(q)?);
                    self.once(&mut a.defect_ref, r, qspan, "defect_ref");
                }
                // control_param = { ("bspline" | "nodes") ~ "(" ~ args? ~ ")" }
                Rule::control_param => {
                    let mut ci = q.into_inner();
                    let pk = match ci.next()?.as_rule() {
                        Rule::bspline => ControlParamKind::Bspline,
                        _ => ControlParamKind::Nodes,
                    };
                    let cp = ControlParam {
                        kind: pk,
                        args: self.args(ci),
                        span: qspan,
                    };
                    self.once(&mut a.param, cp, qspan, "bspline/nodes");
                }
                _ => self.internal(qspan),
            }
        }
        Some(VarDecl {
            name,
            unit,
            attrs: a,
            span,
        })
    }

    // boundary_spec = { range_spec | free | arith }; free_range = { free ~ "in" ~ bounds }
    fn boundary_spec(&self, p: Pair<'t, Rule>) -> Option<BoundarySpec> {
        let span = self.span(&p);
        let inner = match p.as_rule() {
            Rule::boundary_spec => p.into_inner().next()?,
            _ => p, // free_range
        };
        let kind = match inner.as_rule() {
            Rule::range_spec | Rule::free_range => {
                let b = kids(inner)
                    .into_iter()
                    .find(|q| q.as_rule() == Rule::bounds)?;
                BoundaryKind::Range(self.bounds(b))
            }
            Rule::free => BoundaryKind::Free,
            _ => BoundaryKind::Fixed(self.expr(inner)),
        };
        Some(BoundarySpec { kind, span })
    }

    fn static_entry(&self, p: Pair<'t, Rule>) -> Option<StaticEntry> {
        let span = self.span(&p);
        Some(match p.as_rule() {
            Rule::let_decl => StaticEntry::Let(self.let_decl(p)?),
            Rule::param_decl => StaticEntry::Param(self.param_decl(p)?),
            Rule::constraint_item => StaticEntry::Constraint(self.constraint_item(p)?),
            Rule::output_decl => StaticEntry::Output(self.output_decl(p)?),
            // object_def = { ident ~ ident ~ "{" ~ settings ~ "}" }
            Rule::object_def => {
                let mut it = p.into_inner();
                let kind = self.ident(it.next()?);
                let name = self.ident(it.next()?);
                let fields = it.map(|s| self.setting(s)).collect();
                StaticEntry::Object(ObjectDef {
                    kind,
                    name,
                    fields,
                    span,
                })
            }
            _ => return None,
        })
    }

    fn component_entry(&self, p: Pair<'t, Rule>) -> Option<ComponentEntry> {
        let span = self.span(&p);
        Some(match p.as_rule() {
            // input_decl = { "input" ~ ident ~ unit? }
            Rule::input_decl => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let unit = it.next().map(|u| self.unit(u));
                ComponentEntry::Input(InputDecl { name, unit, span })
            }
            // vertex_decl = { "vertex" ~ ident ~ ":" ~ ident ~ vertex_attr* }
            Rule::vertex_decl => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let domain = self.ident(it.next()?);
                let mut v = VertexDecl {
                    name,
                    domain,
                    capacitance: None,
                    initial: None,
                    bounds: None,
                    span,
                };
                for q in it {
                    let qspan = self.span(&q);
                    match q.as_rule() {
                        // capacitance_attr = { "capacitance" ~ "=" ~ arith }
                        Rule::capacitance_attr => {
                            let e = self.expr(self.first(q)?);
                            self.once(&mut v.capacitance, e, qspan, "capacitance");
                        }
                        // vertex_initial = { "initial" ~ arith }
                        Rule::vertex_initial => {
                            let e = self.expr(self.first(q)?);
                            self.once(&mut v.initial, e, qspan, "initial");
                        }
                        // bounds_attr = { "in" ~ bounds }
                        _ => {
                            let b = self.bounds(self.first(q)?);
                            self.once(&mut v.bounds, b, qspan, "in");
                        }
                    }
                }
                ComponentEntry::Vertex(v)
            }
            // port_decl = { "port" ~ ident ~ ":" ~ ident ~ ("=" ~ ident)? }
            Rule::port_decl => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let domain = self.ident(it.next()?);
                let vertex = it.next().map(|v| self.ident(v));
                ComponentEntry::Port(PortDecl {
                    name,
                    domain,
                    vertex,
                    span,
                })
            }
            // edge_decl = { "edge" ~ ident ~ ":" ~ ident ~ "->" ~ ident ~ "=" ~ expr }
            Rule::edge_decl => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let from = self.ident(it.next()?);
                let to = self.ident(it.next()?);
                let flow = self.expr(it.next()?);
                ComponentEntry::Edge(EdgeDecl {
                    name,
                    from,
                    to,
                    flow,
                    span,
                })
            }
            Rule::output_decl => ComponentEntry::Output(self.output_decl(p)?),
            Rule::let_decl => ComponentEntry::Let(self.let_decl(p)?),
            Rule::param_decl => ComponentEntry::Param(self.param_decl(p)?),
            _ => return None,
        })
    }

    fn graph_entry(&self, p: Pair<'t, Rule>) -> Option<GraphEntry> {
        let span = self.span(&p);
        Some(match p.as_rule() {
            // instance = { ident ~ "=" ~ path ~ "(" ~ args? ~ ")" }
            Rule::instance => {
                let mut it = p.into_inner();
                let name = self.ident(it.next()?);
                let component = self.path(it.next()?);
                GraphEntry::Instance(Instance {
                    name,
                    component,
                    args: self.args(it),
                    span,
                })
            }
            // connect_decl = { "connect" ~ path ~ "->" ~ path }
            Rule::connect_decl => {
                let mut it = kids(p).into_iter();
                let from = self.path(it.next()?);
                let to = self.path(it.next()?);
                GraphEntry::Connect(ConnectDecl { from, to, span })
            }
            // external_decl = { "external" ~ ident ~ ":" ~ ident ~ "=" ~ expr }
            Rule::external_decl => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let domain = self.ident(it.next()?);
                let value = self.expr(it.next()?);
                GraphEntry::External(ExternalDecl {
                    name,
                    domain,
                    value,
                    span,
                })
            }
            // source_decl = { "source" ~ ident ~ ":" ~ path ~ "=" ~ expr }
            Rule::source_decl => {
                let mut it = kids(p).into_iter();
                let name = self.ident(it.next()?);
                let target = self.path(it.next()?);
                let value = self.expr(it.next()?);
                GraphEntry::Source(SourceDecl {
                    name,
                    target,
                    value,
                    span,
                })
            }
            Rule::let_decl => GraphEntry::Let(self.let_decl(p)?),
            _ => return None,
        })
    }
}
