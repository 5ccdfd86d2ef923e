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

/// A component's symbols while it is checked: the names declared, the IR
/// symbols, what graphs learn of it, and the local bindings its expressions
/// see.
struct CompSyms {
    names: HashMap<String, Symbol>,
    syms: Vec<ir::ComponentSymbol>,
    info: CompInfo,
    ctx: Ctx,
    /// `vertex name -> (symbol, dim, domain)`.
    vertex_sym: HashMap<String, (usize, Dim, String)>,
}

/// The checked body of a component: what goes into `ir::Component`, and the
/// vertices an edge or a port touches.
#[derive(Default)]
struct CompBody {
    vertices: Vec<ir::VertexDef>,
    ports: Vec<ir::PortDef>,
    edges: Vec<ir::EdgeDef>,
    outputs: Vec<(String, ir::ExprId)>,
    touched: HashMap<String, bool>,
}

/// Declares a symbol of the component: a name, an IR symbol, an entry of
/// [`CompInfo::symbols`] and a local binding (an argument leaf).
fn add_sym(
    ck: &mut Checker<'_>,
    cs: &mut CompSyms,
    name: &ast::Ident,
    kind: SymbolKind,
    dim: Dim,
    default: Option<ir::ExprId>,
) -> usize {
    Checker::declare_in(
        &mut ck.diags,
        &mut cs.names,
        &name.name,
        Symbol {
            sym: Sym::Alias,
            span: name.span,
        },
    );
    let i = cs.syms.len();
    cs.syms.push(ir::ComponentSymbol {
        name: name.name.clone(),
        kind,
        unit: dim.to_string(),
        default,
    });
    cs.info
        .symbols
        .push((name.name.clone(), kind, dim, default.is_some()));
    let leaf = ck.b.var(VarRef::Arg(i));
    cs.ctx
        .locals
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
        let mut cs = CompSyms {
            names: HashMap::new(),
            syms: vec![],
            info: CompInfo {
                ir: 0,
                symbols: vec![],
                ports: vec![],
                vertices: vec![],
                outputs: vec![],
            },
            ctx: Ctx::in_scope(scope),
            vertex_sym: HashMap::new(),
        };
        // Parameters (header and body), inputs, vertices, unbound ports.
        for p in &c.params {
            self.component_header_param(&mut cs, p);
        }
        // An unknown domain makes every unit check of the component meaningless.
        let mut poisoned = false;
        for e in &c.entries {
            poisoned |= self.component_symbol(&mut cs, e);
        }
        for e in &c.entries {
            if let ast::ComponentEntry::Port(p) = e {
                self.component_port_symbol(&mut cs, p);
            }
        }
        // Lets, in order, as further local bindings.
        for e in &c.entries {
            if let ast::ComponentEntry::Let(l) = e {
                if let Some(t) = self.lower(&mut cs.ctx, &l.value) {
                    cs.ctx.locals.push((l.name.name.clone(), t));
                }
            }
        }
        let mut body = CompBody::default();
        if !poisoned {
            for e in &c.entries {
                self.component_entry(&mut cs, &mut body, c, e);
            }
        }
        self.warn_untouched(c, &body);
        self.model.components.push(ir::Component {
            name: c.name.name.clone(),
            symbols: cs.syms,
            vertices: body.vertices,
            ports: body.ports,
            edges: body.edges,
            outputs: body.outputs,
            span: c.span,
        });
        let mut info = cs.info;
        info.ir = self.model.components.len() - 1;
        let k = self
            .components
            .iter()
            .position(|x| std::ptr::eq(*x, c))
            .unwrap_or(0);
        self.comp_infos.insert(k, info);
    }

    /// A parameter of the component's header, with its default converted
    /// to SI by its unit.
    fn component_header_param(&mut self, cs: &mut CompSyms, p: &ast::CompParam) {
        let u = self.unit_of(p.unit.as_ref()).ok().flatten();
        let def = p.default.as_ref().and_then(|e| {
            let r = self.lower_scalar_bare(&mut cs.ctx, e)?;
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
        add_sym(self, cs, &p.name, SymbolKind::Param, dim, def.map(|d| d.0));
    }

    /// The symbol of a body parameter, an input or a vertex; `true` if a
    /// vertex has an unknown domain.
    fn component_symbol(&mut self, cs: &mut CompSyms, e: &ast::ComponentEntry) -> bool {
        match e {
            ast::ComponentEntry::Param(d) => {
                let u = self.unit_of(d.unit.as_ref()).ok().flatten();
                let r = self.lower_scalar_bare(&mut cs.ctx, &d.value);
                let dim = u.map(|u| u.dim).or(r.map(|r| r.1)).unwrap_or(Dim::NONE);
                add_sym(self, cs, &d.name, SymbolKind::Param, dim, r.map(|r| r.0));
            }
            ast::ComponentEntry::Input(i) => {
                let u = self
                    .unit_of(i.unit.as_ref())
                    .ok()
                    .flatten()
                    .unwrap_or(Unit::ONE);
                add_sym(self, cs, &i.name, SymbolKind::Input, u.dim, None);
            }
            ast::ComponentEntry::Vertex(v) => {
                let dim = self.domain(&v.domain);
                let unknown = dim.is_none();
                let dim = dim.unwrap_or(Dim::NONE);
                let s = add_sym(self, cs, &v.name, SymbolKind::Vertex, dim, None);
                cs.vertex_sym
                    .insert(v.name.name.clone(), (s, dim, v.domain.name.clone()));
                cs.info.vertices.push(v.name.name.clone());
                return unknown;
            }
            _ => {}
        }
        false
    }

    /// A port: an argument symbol if it is unbound, a name only if it is
    /// bound to a vertex.
    fn component_port_symbol(&mut self, cs: &mut CompSyms, p: &ast::PortDecl) {
        let dim = self.domain(&p.domain);
        if p.vertex.is_none() {
            add_sym(
                self,
                cs,
                &p.name,
                SymbolKind::Port,
                dim.unwrap_or(Dim::NONE),
                None,
            );
        } else {
            Self::declare_in(
                &mut self.diags,
                &mut cs.names,
                &p.name.name,
                Symbol {
                    sym: Sym::Alias,
                    span: p.name.span,
                },
            );
        }
    }

    /// One entry of the component's body, once every symbol is known.
    fn component_entry(
        &mut self,
        cs: &mut CompSyms,
        body: &mut CompBody,
        c: &ast::ComponentDef,
        e: &ast::ComponentEntry,
    ) {
        match e {
            ast::ComponentEntry::Vertex(v) => {
                if let Some(vd) = self.component_vertex(cs, v) {
                    body.vertices.push(vd);
                }
            }
            ast::ComponentEntry::Port(p) => {
                let pd = self.component_port(cs, body, p);
                body.ports.push(pd);
            }
            ast::ComponentEntry::Edge(ed) => {
                if let Some(edge) = self.component_edge(cs, body, c, ed) {
                    body.edges.push(edge);
                }
            }
            ast::ComponentEntry::Output(o) => {
                if let Some((id, d)) = self.lower_scalar(&mut cs.ctx, &o.value) {
                    body.outputs.push((o.name.name.clone(), id));
                    cs.info.outputs.push((o.name.name.clone(), d));
                }
            }
            _ => {}
        }
    }

    /// A vertex: its capacitance (J per unit of its domain), initial value
    /// and bounds.
    fn component_vertex(
        &mut self,
        cs: &mut CompSyms,
        v: &ast::VertexDecl,
    ) -> Option<ir::VertexDef> {
        let &(symbol, dim, _) = cs.vertex_sym.get(&v.name.name)?;
        let ctx = &mut cs.ctx;
        let cap = v.capacitance.as_ref().and_then(|e| {
            let (id, d) = self.lower_scalar(ctx, e)?;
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
            let (id, d) = self.lower_scalar(ctx, e)?;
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
            .and_then(|b| self.eval_bounds(ctx, b, Some(unit), None))
            .map(|b| (b.lower, b.upper));
        Some(ir::VertexDef {
            name: v.name.name.clone(),
            domain: v.domain.name.clone(),
            symbol,
            capacitance: cap,
            initial: init,
            bounds,
            span: v.span,
        })
    }

    /// A port: the vertex it is bound to (of its domain) and its symbol.
    fn component_port(
        &mut self,
        cs: &mut CompSyms,
        body: &mut CompBody,
        p: &ast::PortDecl,
    ) -> ir::PortDef {
        let vertex = p.vertex.as_ref().and_then(|vn| {
            let Some(i) = cs.info.vertices.iter().position(|n| *n == vn.name) else {
                self.endpoint_error(&vn.name, vn.span, &cs.info.vertices, "vertex");
                return None;
            };
            body.touched.insert(vn.name.clone(), true);
            let vd = cs
                .vertex_sym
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
        });
        let symbol = cs
            .syms
            .iter()
            .position(|s| s.name == p.name.name && s.kind == SymbolKind::Port);
        cs.info
            .ports
            .push((p.name.name.clone(), p.domain.name.clone()));
        ir::PortDef {
            name: p.name.name.clone(),
            domain: p.domain.name.clone(),
            vertex,
            symbol,
            span: p.span,
        }
    }

    /// An edge: its two ends (vertices or ports) and its power flow (W).
    fn component_edge(
        &mut self,
        cs: &mut CompSyms,
        body: &mut CompBody,
        c: &ast::ComponentDef,
        ed: &ast::EdgeDecl,
    ) -> Option<ir::EdgeDef> {
        let ends: Vec<String> = cs
            .info
            .vertices
            .iter()
            .cloned()
            .chain(cs.info.ports.iter().map(|p| p.0.clone()))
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
                body.touched.insert(end.name.clone(), true);
            } else {
                self.endpoint_error(&end.name, end.span, &ends, "vertex or port");
                ok = false;
            }
        }
        let flow = self
            .lower_scalar(&mut cs.ctx, &ed.flow)
            .and_then(|(id, d)| {
                self.expect_dim(
                    &format!("the power flow of edge `{}`", ed.name.name),
                    ed.flow.span,
                    d,
                    POWER,
                )?;
                Some(id)
            });
        let flow = flow.filter(|_| ok)?;
        Some(ir::EdgeDef {
            name: ed.name.name.clone(),
            from: ed.from.name.clone(),
            to: ed.to.name.clone(),
            flow,
            flow_text: self.text(ed.flow.span).to_string(),
            span: ed.span,
        })
    }

    /// Warns of each vertex that no edge or port touches.
    fn warn_untouched(&mut self, c: &ast::ComponentDef, body: &CompBody) {
        for v in &body.vertices {
            if !body.touched.contains_key(&v.name) {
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
