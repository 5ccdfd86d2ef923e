//! PTMS components: structure and units checked (graphs are checked in
//! `graph_inst.rs` and lowered into their phase in `graph_lower.rs`).
//!
//! Every edge carries a power (W) from its `from` to its `to` end
//! (spec/explorer.md §4: C x' = −M̄ P + D Pᵉ), so a vertex's capacitance has
//! the unit J per unit of its domain's value.

use super::codes;
use super::scope::{Checker, Ctx, Scope, Sym, Symbol, Typed};
use super::suggest::did_you_mean;
use super::units::{Dim, Unit};
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, SymbolKind, VarRef};
use crate::syntax::ast;
use std::collections::HashMap;

const DOMAINS: &[&str] = &[
    "temperature",
    "voltage",
    "current",
    "angular_velocity",
    "torque",
    "soc",
    "energy",
    "power",
    "pressure",
    "mass_flow",
];

pub(super) const POWER: Dim = Dim([2, 1, -3, 0, 0, 0, 0]);
const ENERGY: Dim = Dim([2, 1, -2, 0, 0, 0, 0]);

fn domain_dim(d: &str) -> Option<Dim> {
    Some(match d {
        "temperature" => Dim::TEMPERATURE,
        "voltage" => Dim([2, 1, -3, -1, 0, 0, 0]),
        "current" => Dim::CURRENT,
        "angular_velocity" => Dim([0, 0, -1, 0, 0, 0, 0]),
        "torque" => ENERGY,
        "soc" => Dim::NONE,
        "energy" => ENERGY,
        "power" => POWER,
        "pressure" => Dim([-1, 1, -2, 0, 0, 0, 0]),
        "mass_flow" => Dim([0, 1, -1, 0, 0, 0, 0]),
        _ => return None,
    })
}

/// What a graph needs to know about a checked component.
pub struct CompInfo {
    /// Index into `Model::components`.
    pub ir: usize,
    /// `(name, kind, dim, has_default)` per symbol.
    pub symbols: Vec<(String, SymbolKind, Dim, bool)>,
    /// `(name, domain, vertex symbol)` per port.
    pub ports: Vec<(String, String)>,
    pub vertices: Vec<String>,
    /// `(name, dim)` per output, in the order of `Component::outputs`.
    pub outputs: Vec<(String, Dim)>,
}

#[allow(clippy::too_many_arguments)]
fn add_sym(
    ck: &mut Checker<'_>,
    names: &mut HashMap<String, Symbol>,
    syms: &mut Vec<ir::ComponentSymbol>,
    info: &mut CompInfo,
    ctx: &mut Ctx,
    name: &ast::Ident,
    kind: SymbolKind,
    dim: Dim,
    default: Option<ir::ExprId>,
) -> usize {
    Checker::declare_in(
        &mut ck.diags,
        names,
        &name.name,
        Symbol {
            sym: Sym::Alias,
            span: name.span,
        },
    );
    let i = syms.len();
    syms.push(ir::ComponentSymbol {
        name: name.name.clone(),
        kind,
        unit: dim.to_string(),
        default,
    });
    info.symbols
        .push((name.name.clone(), kind, dim, default.is_some()));
    let leaf = ck.b.var(VarRef::Arg(i));
    ctx.locals
        .push((name.name.clone(), Typed::scalar(leaf, dim)));
    i
}

impl<'a> Checker<'a> {
    pub(super) fn domain(&mut self, id: &ast::Ident) -> Option<Dim> {
        let d = domain_dim(&id.name);
        if d.is_none() {
            let mut e = Diagnostic::error(
                codes::UNKNOWN_DOMAIN,
                format!("unknown domain `{}`", id.name),
            )
            .with_primary(id.span, "not a domain")
            .with_note(format!("domains: {}", DOMAINS.join(", ")));
            if let Some(s) = did_you_mean(&id.name, DOMAINS.iter().copied()) {
                e = e.with_hint(format!("did you mean `{s}`?"));
            }
            self.emit(e);
        }
        d
    }

    pub(super) fn expect_dim(
        &mut self,
        what: &str,
        span: Span,
        found: Dim,
        want: Dim,
    ) -> Option<()> {
        if found == want {
            return Some(());
        }
        self.emit(
            Diagnostic::error(
                codes::UNIT_MISMATCH,
                format!(
                    "unit mismatch in {what}: expected `{}`, found `{}`",
                    want.show(),
                    found.show()
                ),
            )
            .with_primary(span, format!("this has unit `{}`", found.show())),
        );
        None
    }

    pub fn lower_component(&mut self, c: &'a ast::ComponentDef, scope: &Scope) {
        let mut names: HashMap<String, Symbol> = HashMap::new();
        let mut syms: Vec<ir::ComponentSymbol> = vec![];
        let mut info = CompInfo {
            ir: 0,
            symbols: vec![],
            ports: vec![],
            vertices: vec![],
            outputs: vec![],
        };
        let mut ctx = Ctx::in_scope(scope);
        // Parameters (header and body), inputs, vertices, unbound ports.
        for p in &c.params {
            let u = self.unit_of(p.unit.as_ref()).ok().flatten();
            let def = p.default.as_ref().and_then(|e| {
                let r = self.lower_scalar_bare(&mut ctx, e)?;
                let (id, d) = match u {
                    Some(u) if r.2 => (
                        self.b
                            .as_const(r.0)
                            .map_or(r.0, |v| self.b.konst(u.to_si(v))),
                        u.dim,
                    ),
                    _ => (r.0, r.1),
                };
                if let Some(u) = u {
                    self.expect_dim(
                        &format!("the default of `{}`", p.name.name),
                        e.span,
                        d,
                        u.dim,
                    )?;
                }
                Some((id, d))
            });
            let dim = u.map(|u| u.dim).or(def.map(|d| d.1)).unwrap_or(Dim::NONE);
            add_sym(
                self,
                &mut names,
                &mut syms,
                &mut info,
                &mut ctx,
                &p.name,
                SymbolKind::Param,
                dim,
                def.map(|d| d.0),
            );
        }
        let mut vertex_sym = HashMap::new();
        // An unknown domain makes every unit check of the component meaningless.
        let mut poisoned = false;
        for e in &c.entries {
            match e {
                ast::ComponentEntry::Param(d) => {
                    let u = self.unit_of(d.unit.as_ref()).ok().flatten();
                    let r = self.lower_scalar_bare(&mut ctx, &d.value);
                    let dim = u.map(|u| u.dim).or(r.map(|r| r.1)).unwrap_or(Dim::NONE);
                    add_sym(
                        self,
                        &mut names,
                        &mut syms,
                        &mut info,
                        &mut ctx,
                        &d.name,
                        SymbolKind::Param,
                        dim,
                        r.map(|r| r.0),
                    );
                }
                ast::ComponentEntry::Input(i) => {
                    let u = self
                        .unit_of(i.unit.as_ref())
                        .ok()
                        .flatten()
                        .unwrap_or(Unit::ONE);
                    add_sym(
                        self,
                        &mut names,
                        &mut syms,
                        &mut info,
                        &mut ctx,
                        &i.name,
                        SymbolKind::Input,
                        u.dim,
                        None,
                    );
                }
                ast::ComponentEntry::Vertex(v) => {
                    let dim = self.domain(&v.domain);
                    poisoned |= dim.is_none();
                    let dim = dim.unwrap_or(Dim::NONE);
                    let s = add_sym(
                        self,
                        &mut names,
                        &mut syms,
                        &mut info,
                        &mut ctx,
                        &v.name,
                        SymbolKind::Vertex,
                        dim,
                        None,
                    );
                    vertex_sym.insert(v.name.name.clone(), (s, dim, v.domain.name.clone()));
                    info.vertices.push(v.name.name.clone());
                }
                _ => {}
            }
        }
        for e in &c.entries {
            if let ast::ComponentEntry::Port(p) = e {
                let dim = self.domain(&p.domain);
                if p.vertex.is_none() {
                    add_sym(
                        self,
                        &mut names,
                        &mut syms,
                        &mut info,
                        &mut ctx,
                        &p.name,
                        SymbolKind::Port,
                        dim.unwrap_or(Dim::NONE),
                        None,
                    );
                } else {
                    Self::declare_in(
                        &mut self.diags,
                        &mut names,
                        &p.name.name,
                        Symbol {
                            sym: Sym::Alias,
                            span: p.name.span,
                        },
                    );
                }
            }
        }
        // Lets, in order, as further local bindings.
        for e in &c.entries {
            if let ast::ComponentEntry::Let(l) = e {
                if let Some(t) = self.lower(&mut ctx, &l.value) {
                    ctx.locals.push((l.name.name.clone(), t));
                }
            }
        }
        let mut vertices = vec![];
        let mut ports = vec![];
        let mut edges = vec![];
        let mut outputs = vec![];
        let mut touched: HashMap<String, bool> = HashMap::new();
        for e in c.entries.iter().filter(|_| !poisoned) {
            match e {
                ast::ComponentEntry::Vertex(v) => {
                    let Some(&(symbol, dim, _)) = vertex_sym.get(&v.name.name) else {
                        continue;
                    };
                    let cap = v.capacitance.as_ref().and_then(|e| {
                        let (id, d) = self.lower_scalar(&mut ctx, e)?;
                        let zero = self.b.as_const(id) == Some(0.0);
                        if !zero {
                            self.expect_dim(
                                &format!("the capacitance of `{}`", v.name.name),
                                e.span,
                                d,
                                ENERGY.div(dim),
                            )?;
                        }
                        Some(id)
                    });
                    let init = v.initial.as_ref().and_then(|e| {
                        let (id, d) = self.lower_scalar(&mut ctx, e)?;
                        self.expect_dim(
                            &format!("the initial value of `{}`", v.name.name),
                            e.span,
                            d,
                            dim,
                        )?;
                        Some(id)
                    });
                    let unit = Unit {
                        dim,
                        scale: 1.0,
                        offset: 0.0,
                    };
                    let bounds = v
                        .bounds
                        .as_ref()
                        .and_then(|b| self.eval_bounds(&mut ctx, b, Some(unit), None))
                        .map(|b| (b.lower, b.upper));
                    vertices.push(ir::VertexDef {
                        name: v.name.name.clone(),
                        domain: v.domain.name.clone(),
                        symbol,
                        capacitance: cap,
                        initial: init,
                        bounds,
                        span: v.span,
                    });
                }
                ast::ComponentEntry::Port(p) => {
                    let vertex = p.vertex.as_ref().and_then(|vn| {
                        match info.vertices.iter().position(|n| *n == vn.name) {
                            Some(i) => {
                                touched.insert(vn.name.clone(), true);
                                let vd = vertex_sym
                                    .get(&vn.name)
                                    .map(|v| v.2.clone())
                                    .unwrap_or_default();
                                if vd != p.domain.name && domain_dim(&p.domain.name).is_some() {
                                    self.emit(
                                        Diagnostic::error(
                                            codes::DOMAIN_MISMATCH,
                                            format!(
                                                "port `{}` is `{}` but vertex `{}` is `{vd}`",
                                                p.name.name, p.domain.name, vn.name
                                            ),
                                        )
                                        .with_primary(vn.span, format!("a `{vd}` vertex")),
                                    );
                                }
                                Some(i)
                            }
                            None => {
                                self.endpoint_error(&vn.name, vn.span, &info.vertices, "vertex");
                                None
                            }
                        }
                    });
                    let symbol = syms
                        .iter()
                        .position(|s| s.name == p.name.name && s.kind == SymbolKind::Port);
                    info.ports
                        .push((p.name.name.clone(), p.domain.name.clone()));
                    ports.push(ir::PortDef {
                        name: p.name.name.clone(),
                        domain: p.domain.name.clone(),
                        vertex,
                        symbol,
                        span: p.span,
                    });
                }
                ast::ComponentEntry::Edge(ed) => {
                    let ends: Vec<String> = info
                        .vertices
                        .iter()
                        .cloned()
                        .chain(info.ports.iter().map(|p| p.0.clone()))
                        .chain(c.entries.iter().filter_map(|x| {
                            if let ast::ComponentEntry::Port(p) = x {
                                Some(p.name.name.clone())
                            } else {
                                None
                            }
                        }))
                        .collect();
                    let mut ok = true;
                    for end in [&ed.from, &ed.to] {
                        if ends.contains(&end.name) {
                            touched.insert(end.name.clone(), true);
                        } else {
                            self.endpoint_error(&end.name, end.span, &ends, "vertex or port");
                            ok = false;
                        }
                    }
                    let flow = self.lower_scalar(&mut ctx, &ed.flow).and_then(|(id, d)| {
                        self.expect_dim(
                            &format!("the power flow of edge `{}`", ed.name.name),
                            ed.flow.span,
                            d,
                            POWER,
                        )?;
                        Some(id)
                    });
                    if let (true, Some(flow)) = (ok, flow) {
                        edges.push(ir::EdgeDef {
                            name: ed.name.name.clone(),
                            from: ed.from.name.clone(),
                            to: ed.to.name.clone(),
                            flow,
                            flow_text: self.text(ed.flow.span).to_string(),
                            span: ed.span,
                        });
                    }
                }
                ast::ComponentEntry::Output(o) => {
                    if let Some((id, d)) = self.lower_scalar(&mut ctx, &o.value) {
                        outputs.push((o.name.name.clone(), id));
                        info.outputs.push((o.name.name.clone(), d));
                    }
                }
                _ => {}
            }
        }
        for v in &vertices {
            if !touched.contains_key(&v.name) {
                self.emit(
                    Diagnostic::warning(
                        codes::UNTOUCHED_VERTEX,
                        format!(
                            "vertex `{}` of `{}` is not touched by any edge or port",
                            v.name, c.name.name
                        ),
                    )
                    .with_primary(v.span, "isolated vertex")
                    .with_hint("connect it with an edge, bind a port to it, or remove it"),
                );
            }
        }
        self.model.components.push(ir::Component {
            name: c.name.name.clone(),
            symbols: syms,
            vertices,
            ports,
            edges,
            outputs,
            span: c.span,
        });
        info.ir = self.model.components.len() - 1;
        let k = self
            .components
            .iter()
            .position(|x| std::ptr::eq(*x, c))
            .unwrap_or(0);
        self.comp_infos.insert(k, info);
    }

    fn endpoint_error(&mut self, name: &str, span: Span, cands: &[String], what: &str) {
        let mut d = Diagnostic::error(codes::EDGE_ENDPOINT, format!("unknown {what} `{name}`"))
            .with_primary(span, format!("not a {what} of this component"));
        if let Some(s) = did_you_mean(name, cands.iter().map(|s| s.as_str())) {
            d = d.with_hint(format!("did you mean `{s}`?"));
        } else if !cands.is_empty() {
            d = d.with_note(format!("known: {}", cands.join(", ")));
        }
        self.emit(d);
    }
}
