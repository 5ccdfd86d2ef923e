//! Lowering of a checked PTMS graph into its phase.
//!
//! Every vertex of every instance becomes a phase variable named `inst.vertex`:
//! a state when its capacitance is not the constant 0, an algebraic variable
//! otherwise (a vertex without `capacitance` is algebraic too). The
//! component's expressions (in `VarRef::Arg` leaves) are instantiated by
//! substituting the instance's arguments (or the parameter defaults), the
//! vertex leaves and, for an unbound port, the value of the vertex it is
//! connected to. The instantiated vertices, edges and sources form a
//! [`PtmsGraph`], assembled by [`crate::ptms::assemble`] into
//! `C x' = −M̄ P + D Pᵉ` (paper eqs. 24–29, the graph-based framework of
//! Aksland & Alleyne): a state's rate is its row divided by its capacitance, an
//! algebraic variable's residual is its row (the vertex power balance, W).
//!
//! A connection joins a port bound to a vertex (or an external vertex) to an
//! unbound port; an edge ending at the unbound port ends at that vertex.

use super::codes;
use super::imports::Module;
use super::scope::{Checker, Ctx, Scope, Typed};
use super::suggest::did_you_mean;
use super::units::Dim;
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, Bounds, ExprId, ExprNode, VarRef};
use crate::ptms::{assemble, Domain, PtmsGraph};
use crate::syntax::ast;
use std::collections::HashMap;

/// One vertex of one instance, as a phase variable.
#[derive(Clone, Copy, Debug)]
pub(super) struct VSlot {
    pub leaf: ExprId,
    pub dynamic: bool,
}

/// What every instance of one graph is instantiated against.
pub(super) struct GraphParts<'g> {
    /// The phase the graph belongs to.
    pub phase: usize,
    /// `(instance name, component)` of each instance.
    pub names: &'g [(String, usize)],
    /// The phase variable of each vertex of each instance.
    pub slots: &'g [Vec<VSlot>],
    /// What each port of each instance is connected to.
    pub targets: &'g [Vec<Option<End>>],
    /// `(name, domain, definition)` of each external vertex.
    pub externals: &'g [(String, String, ir::ExternalDef)],
}

/// The end of an edge or the target of a port: a vertex of an instance
/// `(instance, vertex)` or external vertex `k` of the graph.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum End {
    Vertex(usize, usize),
    External(usize),
}

/// An edge of an instance with its ends resolved.
pub(super) struct BuiltEdge {
    name: String,
    tail: End,
    head: End,
    flow: ExprId,
    text: String,
    span: Span,
}

/// A vertex of an instance with its expressions instantiated.
pub(super) struct BuiltVertex {
    capacitance: Option<ExprId>,
    initial: Option<f64>,
    bounds: Option<(f64, f64)>,
    span: Span,
}

/// One instantiated instance.
pub(super) struct Built {
    vertices: Vec<BuiltVertex>,
    edges: Vec<BuiltEdge>,
    span: Span,
}

impl<'a> Checker<'a> {
    /// Checks every component, then lowers every graph (before the phases,
    /// whose equations may use a graph's members).
    pub(super) fn lower_components_and_graphs(&mut self, modules: &'a [Module]) {
        for pass in 0..2 {
            for m in modules {
                let scope = Scope {
                    phase: None,
                    module: m.alias.clone(),
                };
                for item in &m.ast.items {
                    match item {
                        ast::Item::Component(c) if pass == 0 => self.lower_component(c, &scope),
                        ast::Item::Graph(g) if pass == 1 => self.lower_graph(g, &scope),
                        _ => {}
                    }
                }
            }
        }
    }

    /// `inst.name` in a phase with a graph: `Some(value)` for a vertex value or
    /// an instance output, `Some(None)` (error reported) for an unknown member
    /// of an instance, `None` when `base` is not an instance of the phase's graphs.
    pub(super) fn graph_member(
        &mut self,
        ctx: &Ctx,
        base: &str,
        field: &str,
        span: Span,
    ) -> Option<Option<Typed>> {
        let p = ctx.scope.phase?;
        if ctx.locals.iter().any(|(n, _)| n == base) {
            return None;
        }
        if let Some(t) = self.graph_members.get(&(p, format!("{base}.{field}"))) {
            return Some(Some(t.clone()));
        }
        let prefix = format!("{base}.");
        let members: Vec<String> = self
            .graph_members
            .keys()
            .filter(|(q, n)| *q == p && n.starts_with(&prefix))
            .map(|(_, n)| n[prefix.len()..].to_string())
            .collect();
        if members.is_empty() {
            return None;
        }
        let mut d = Diagnostic::error(
            codes::UNKNOWN_NAME,
            format!("instance `{base}` has no vertex or output `{field}`"),
        )
        .with_primary(span, "unknown member");
        match did_you_mean(field, members.iter().map(|s| s.as_str())) {
            Some(s) => d = d.with_hint(format!("did you mean `{base}.{s}`?")),
            None => {
                let mut m = members;
                m.sort();
                d = d.with_note(format!("members of `{base}`: {}", m.join(", ")));
            }
        }
        self.emit(d);
        Some(None)
    }

    /// `P.inst.name` (in the objective, links, or phase `P` itself): a graph member
    /// of phase `P`, with the phase recorded as `P.x` records it. `None` when the
    /// expression is not of that form.
    pub(super) fn phase_graph_member(
        &mut self,
        ctx: &mut Ctx,
        base: &ast::Expr,
        field: &ast::Ident,
        span: Span,
    ) -> Option<Option<Typed>> {
        let ast::ExprKind::Field {
            base: pbase,
            field: inst,
        } = &base.kind
        else {
            return None;
        };
        let ast::ExprKind::Ident(pn) = &pbase.kind else {
            return None;
        };
        if ctx.locals.iter().any(|(n, _)| *n == pn.name) {
            return None;
        }
        let Some(super::scope::Sym::Phase(p)) = self.lookup(ctx, &pn.name).map(|s| s.sym) else {
            return None;
        };
        if ctx.outside {
            if ctx.used_phase.is_some_and(|q| q != p) {
                return None;
            }
            ctx.used_phase = Some(p);
            if ctx.at.is_none() && ctx.bare_phase_ref.is_none() {
                ctx.bare_phase_ref = Some(span);
            }
        } else if ctx.scope.phase != Some(p) {
            return None;
        }
        let inner = Ctx::in_scope(&Scope {
            phase: Some(p),
            module: None,
        });
        self.graph_member(&inner, &inst.name, &field.name, span)
    }

    /// Appends the states, algebraic variables and outputs of phase `p`'s graphs.
    pub(super) fn append_graph_vars(
        &self,
        p: usize,
        states: &mut Vec<ir::State>,
        algebraics: &mut Vec<ir::Algebraic>,
        outputs: &mut Vec<ir::Output>,
    ) {
        for g in self.model.graphs.iter().filter(|g| g.phase == p) {
            states.extend(g.states.iter().cloned());
            algebraics.extend(g.algebraics.iter().cloned());
            outputs.extend(g.outputs.iter().cloned());
        }
    }

    /// Assigns a phase state or algebraic variable to every vertex of every
    /// instance (`names`: instance name, component index), after the phase's
    /// own variables and those of earlier graphs of the phase.
    pub(super) fn allocate_vertices(
        &mut self,
        p: usize,
        names: &[(String, usize)],
    ) -> Vec<Vec<VSlot>> {
        let earlier = self.model.graphs.iter().filter(|g| g.phase == p);
        let mut ns =
            self.phases[p].states.len() + earlier.clone().map(|g| g.states.len()).sum::<usize>();
        let mut na =
            self.phases[p].algebraics.len() + earlier.map(|g| g.algebraics.len()).sum::<usize>();
        let mut out = vec![];
        for (name, comp) in names {
            let dims: Vec<Dim> = self
                .comp_infos
                .values()
                .find(|c| c.ir == *comp)
                .map(|c| c.symbols.iter().map(|s| s.2).collect())
                .unwrap_or_default();
            let verts: Vec<(String, Option<ExprId>, usize)> = self.model.components[*comp]
                .vertices
                .iter()
                .map(|v| (v.name.clone(), v.capacitance, v.symbol))
                .collect();
            let mut slots = vec![];
            for (vname, cap, sym) in verts {
                let dynamic = cap.is_some_and(|c| self.b.as_const(c) != Some(0.0));
                let leaf = if dynamic {
                    ns += 1;
                    self.b.var(VarRef::State(ns - 1))
                } else {
                    na += 1;
                    self.b.var(VarRef::Algebraic(na - 1))
                };
                let dim = dims.get(sym).copied().unwrap_or(Dim::NONE);
                self.graph_members
                    .insert((p, format!("{name}.{vname}")), Typed::scalar(leaf, dim));
                slots.push(VSlot { leaf, dynamic });
            }
            out.push(slots);
        }
        out
    }

    fn port_is_bound(&self, names: &[(String, usize)], (ii, pi): (usize, usize)) -> Option<String> {
        let c = &self.model.components[names[ii].1];
        c.ports[pi]
            .vertex
            .map(|v| format!("{}.{}", names[ii].0, c.vertices[v].name))
    }

    /// A port–port connection must join one port bound to a vertex and one unbound port.
    pub(super) fn check_port_pair(
        &mut self,
        c: &ast::ConnectDecl,
        x: (usize, usize),
        y: (usize, usize),
        names: &[(String, usize)],
    ) -> bool {
        let (bx, by) = (self.port_is_bound(names, x), self.port_is_bound(names, y));
        let msg = match (&bx, &by) {
            (Some(_), None) | (None, Some(_)) => return true,
            (Some(a), Some(b)) => format!(
                "both ports are bound to vertices (`{a}` and `{b}`); a connection joins a vertex to an unbound port"
            ),
            (None, None) => "neither port is bound to a vertex; a connection joins a vertex to an unbound port".to_string(),
        };
        self.emit(
            Diagnostic::error(codes::BAD_CONNECTION, msg)
                .with_primary(c.to.span, "this port")
                .with_label(c.from.span, "and this port")
                .with_hint("an unbound port (`port p : domain`) takes the value of the vertex it is connected to"),
        );
        false
    }

    /// An external vertex can only feed an unbound port.
    pub(super) fn check_external_port(
        &mut self,
        c: &ast::ConnectDecl,
        y: (usize, usize),
        names: &[(String, usize)],
    ) -> bool {
        let Some(v) = self.port_is_bound(names, y) else {
            return true;
        };
        let port = &self.model.components[names[y.0].1].ports[y.1].name;
        self.emit(
            Diagnostic::error(
                codes::BAD_CONNECTION,
                format!("port `{}.{port}` is bound to vertex `{v}`; an external vertex can only be connected to an unbound port", names[y.0].0),
            )
            .with_primary(c.span, "external to a vertex port"),
        );
        false
    }

    /// What every port of every instance stands for: its own vertex (bound
    /// ports) or the vertex it is connected to (unbound ports; `None` if unconnected).
    pub(super) fn port_targets(
        &self,
        names: &[(String, usize)],
        connections: &[ir::Connection],
        external_connections: &[(usize, (usize, usize))],
    ) -> Vec<Vec<Option<End>>> {
        let mut t: Vec<Vec<Option<End>>> = names
            .iter()
            .enumerate()
            .map(|(ii, (_, comp))| {
                self.model.components[*comp]
                    .ports
                    .iter()
                    .map(|p| p.vertex.map(|v| End::Vertex(ii, v)))
                    .collect()
            })
            .collect();
        for c in connections {
            let (a, b) = (c.from, c.to);
            match (t[a.0][a.1], t[b.0][b.1]) {
                (Some(v), None) => t[b.0][b.1] = Some(v),
                (None, Some(v)) => t[a.0][a.1] = Some(v),
                _ => {}
            }
        }
        for &(k, (ii, pi)) in external_connections {
            t[ii][pi] = Some(End::External(k));
        }
        t
    }

    /// `e` with the component leaves replaced by `map` (`None` where a leaf
    /// has no value), built through the folding builder.
    fn subst(
        &mut self,
        e: ExprId,
        map: &[Option<ExprId>],
        memo: &mut HashMap<ExprId, Option<ExprId>>,
    ) -> Option<ExprId> {
        if let Some(r) = memo.get(&e) {
            return *r;
        }
        let r = match self.b.arena.get(e).clone() {
            ExprNode::Const(_) => Some(e),
            ExprNode::Var(VarRef::Arg(i)) => map.get(i).copied().flatten(),
            ExprNode::Var(_) => Some(e),
            ExprNode::Unary(op, a) => {
                let a = self.subst(a, map, memo)?;
                Some(self.b.unary(op, a))
            }
            ExprNode::Binary(op, a, b) => {
                let a = self.subst(a, map, memo)?;
                let b = self.subst(b, map, memo)?;
                Some(self.b.binary(op, a, b))
            }
            ExprNode::Powi(a, n) => {
                let a = self.subst(a, map, memo)?;
                Some(self.b.powi(a, n))
            }
            ExprNode::Table1(t, a) => {
                let a = self.subst(a, map, memo)?;
                Some(self.b.table1(t, a))
            }
            ExprNode::Table2(t, a, b) => {
                let a = self.subst(a, map, memo)?;
                let b = self.subst(b, map, memo)?;
                Some(self.b.table2(t, a, b))
            }
            ExprNode::Select(c, a, b) => {
                let c = self.subst(c, map, memo)?;
                let a = self.subst(a, map, memo)?;
                let b = self.subst(b, map, memo)?;
                Some(self.b.select(c, a, b))
            }
        };
        memo.insert(e, r);
        r
    }

    /// The value of an expression of constants, parameters and tables (with
    /// the parameters' current values).
    fn constant_value(&self, e: ExprId) -> Option<f64> {
        if let Some(v) = self.b.as_const(e) {
            return Some(v);
        }
        let params = &self.model.params;
        let mut folder = ir::ops::Folder::new(&self.b.arena, &self.model.tables);
        let v = folder.value(e, &mut |v| match v {
            VarRef::Param(i) => Some(params.get(i).map_or(f64::NAN, |p| p.value)),
            _ => None,
        })?;
        Some(v).filter(|x| x.is_finite())
    }

    /// Instantiates instance `ii` of graph `g` (component `g.names[ii].1`): its outputs
    /// become graph members `inst.name` of phase `g.phase`; returns its vertices and edges.
    pub(super) fn instantiate(
        &mut self,
        g: &GraphParts,
        ii: usize,
        span: Span,
        args: &[(usize, ExprId)],
    ) -> Option<Built> {
        let (iname, comp) = (&g.names[ii].0, g.names[ii].1);
        let c = self.model.components[comp].clone();
        let out_dims: Vec<Dim> = self
            .comp_infos
            .values()
            .find(|x| x.ir == comp)
            .map(|x| x.outputs.iter().map(|o| o.1).collect())
            .unwrap_or_default();
        let mut map: Vec<Option<ExprId>> = vec![None; c.symbols.len()];
        for &(j, e) in args {
            map[j] = Some(e);
        }
        for (vi, v) in c.vertices.iter().enumerate() {
            map[v.symbol] = Some(g.slots[ii][vi].leaf);
        }
        if !self.bind_ports(g, ii, &c, span, &mut map) {
            return None;
        }
        // Parameter defaults, in declaration order (a default may use earlier parameters).
        let mut memo = HashMap::new();
        for (j, s) in c.symbols.iter().enumerate() {
            if map[j].is_none() && s.kind == ir::SymbolKind::Param {
                if let Some(d) = s.default {
                    memo.clear();
                    map[j] = self.subst(d, &map, &mut memo);
                }
            }
        }
        memo.clear();
        let vertices = self.build_vertices(g, ii, &c, span, &map, &mut memo)?;
        let end_of = |name: &str| -> Option<End> {
            if let Some(vi) = c.vertices.iter().position(|v| v.name == name) {
                return Some(End::Vertex(ii, vi));
            }
            let pi = c.ports.iter().position(|p| p.name == name)?;
            g.targets[ii][pi]
        };
        let mut edges = vec![];
        for e in &c.edges {
            let (Some(tail), Some(head)) = (end_of(&e.from), end_of(&e.to)) else {
                return None;
            };
            let flow = self.subst(e.flow, &map, &mut memo)?;
            edges.push(BuiltEdge {
                name: format!("{iname}.{}", e.name),
                tail,
                head,
                flow,
                text: e.flow_text.clone(),
                span: e.span,
            });
        }
        for (k, (oname, e)) in c.outputs.iter().enumerate() {
            let x = self.subst(*e, &map, &mut memo)?;
            let dim = out_dims.get(k).copied().unwrap_or(Dim::NONE);
            self.graph_members
                .insert((g.phase, format!("{iname}.{oname}")), Typed::scalar(x, dim));
        }
        Some(Built {
            vertices,
            edges,
            span,
        })
    }

    /// Binds each port symbol of instance `ii` to the value of the vertex its port is
    /// connected to; `false` (after reporting it) when a port is unconnected.
    fn bind_ports(
        &mut self,
        g: &GraphParts,
        ii: usize,
        c: &ir::Component,
        span: Span,
        map: &mut [Option<ExprId>],
    ) -> bool {
        let iname = &g.names[ii].0;
        let value_of = |end: End| match end {
            End::Vertex(i, v) => g.slots[i][v].leaf,
            End::External(k) => g.externals[k].2.value,
        };
        let mut ok = true;
        for (pi, port) in c.ports.iter().enumerate() {
            match (port.symbol, g.targets[ii][pi]) {
                (Some(s), Some(t)) => map[s] = Some(value_of(t)),
                (Some(_), None) => {
                    self.emit(
                        Diagnostic::error(
                            codes::BAD_CONNECTION,
                            format!(
                                "port `{}` of `{iname}` (a `{}`) is not connected",
                                port.name, c.name
                            ),
                        )
                        .with_primary(span, "this instance")
                        .with_label(port.span, "an unbound port, declared here")
                        .with_hint(format!(
                            "add `connect OTHER.port -> {iname}.{}` (a vertex port or an external)",
                            port.name
                        )),
                    );
                    ok = false;
                }
                _ => {}
            }
        }
        ok
    }

    /// The vertices of instance `ii` with their capacitances and initial values
    /// instantiated (a dynamic vertex must not get a zero capacitance, an initial value
    /// must be a constant).
    fn build_vertices(
        &mut self,
        g: &GraphParts,
        ii: usize,
        c: &ir::Component,
        span: Span,
        map: &[Option<ExprId>],
        memo: &mut HashMap<ExprId, Option<ExprId>>,
    ) -> Option<Vec<BuiltVertex>> {
        let iname = &g.names[ii].0;
        let mut vertices = vec![];
        for (vi, v) in c.vertices.iter().enumerate() {
            let cap = match v.capacitance {
                Some(e) if g.slots[ii][vi].dynamic => Some(self.subst(e, map, memo)?),
                _ => None,
            };
            if cap.is_some_and(|e| self.b.as_const(e) == Some(0.0)) {
                self.emit(
                    Diagnostic::error(
                        codes::GRAPH_ASSEMBLY,
                        format!(
                            "the capacitance of `{iname}.{}` is zero for this instance",
                            v.name
                        ),
                    )
                    .with_primary(span, "this instance")
                    .with_label(v.span, "a dynamic vertex")
                    .with_hint("write `capacitance = 0` in the component for an algebraic vertex"),
                );
                return None;
            }
            let initial = match v.initial {
                Some(e) => {
                    let x = self.subst(e, map, memo)?;
                    match self.constant_value(x) {
                        Some(val) => Some(val),
                        None => {
                            self.emit(
                                Diagnostic::error(
                                    codes::GRAPH_ASSEMBLY,
                                    format!("the initial value of `{iname}.{}` is not a constant", v.name),
                                )
                                .with_primary(span, "this instance")
                                .with_label(v.span, "vertex declared here")
                                .with_hint("an initial value may use numbers, constants, parameters and tables"),
                            );
                            return None;
                        }
                    }
                }
                None => None,
            };
            vertices.push(BuiltVertex {
                capacitance: cap,
                initial,
                bounds: v.bounds,
                span: v.span,
            });
        }
        Some(vertices)
    }

    /// Builds the [`PtmsGraph`] of a checked graph, assembles it and records
    /// the phase variables and outputs it adds in `def`.
    pub(super) fn assemble_graph(
        &mut self,
        def: &mut ir::GraphDef,
        names: &[(String, usize)],
        slots: &[Vec<VSlot>],
        built: Vec<Built>,
    ) {
        let p = def.phase;
        let mut g = PtmsGraph::new();
        let vname = |c: &Self, end: End| -> String {
            match end {
                End::Vertex(i, v) => format!(
                    "{}.{}",
                    names[i].0, c.model.components[names[i].1].vertices[v].name
                ),
                End::External(k) => def.externals[k].name.clone(),
            }
        };
        let mut order: Vec<(usize, usize)> = vec![];
        for (ii, b) in built.iter().enumerate() {
            let comp = names[ii].1;
            for (vi, v) in b.vertices.iter().enumerate() {
                let name = vname(self, End::Vertex(ii, vi));
                let domain = &self.model.components[comp].vertices[vi].domain;
                let Some(dom) = Domain::from_keyword(domain) else {
                    return;
                };
                let leaf = slots[ii][vi].leaf;
                let r = match v.capacitance {
                    Some(cap) => g.add_vertex(&self.b.arena, &name, dom, cap, leaf),
                    None => g.add_algebraic(&mut self.b.arena, &name, dom, leaf),
                };
                if let Err(e) = r {
                    self.assembly_error(e.to_string(), b.span);
                    return;
                }
                order.push((ii, vi));
            }
        }
        for x in &def.externals {
            let Some(dom) = Domain::from_keyword(&x.domain) else {
                return;
            };
            if let Err(e) = g.add_external(&mut self.b.arena, &x.name, dom, x.value) {
                self.assembly_error(e.to_string(), def.span);
                return;
            }
        }
        let mut flow_text = vec![];
        for b in &built {
            for e in &b.edges {
                let (t, h) = (vname(self, e.tail), vname(self, e.head));
                if let Err(err) = g.add_edge(&e.name, &t, &h, e.flow) {
                    self.assembly_error(err.to_string(), e.span);
                    return;
                }
                flow_text.push(e.text.clone());
            }
        }
        for s in &def.sources {
            let name = vname(self, End::Vertex(s.instance, s.vertex));
            if let Err(e) = g.add_source(&s.name, &name, s.value) {
                self.assembly_error(e.to_string(), def.span);
                return;
            }
        }
        let asm = assemble(&g, &mut self.b.arena);
        for (k, &(ii, vi)) in order.iter().enumerate() {
            let id = crate::ptms::VertexId(k);
            let v = &built[ii].vertices[vi];
            let name = g.vertices[k].name.clone();
            // The domain's SI unit (`K`, `V`, `1`), as the states of a phase display theirs.
            let unit = g.vertices[k].domain.unit().to_string();
            let display = ir::DisplayUnit::si(unit.clone());
            let bounds = v
                .bounds
                .map_or(Bounds::FREE, |(lower, upper)| Bounds { lower, upper });
            let initial = v.initial.map_or(Bounds::FREE, Bounds::fixed);
            if self
                .check_within(
                    built[ii].span,
                    &format!("the initial value of `{name}`"),
                    initial,
                    bounds,
                    v.span,
                )
                .is_none()
            {
                return;
            }
            let guess = Self::default_guess(initial, Bounds::FREE, bounds);
            let reference = g.vertices[k].domain.reference();
            if let Some(rate) = asm.rate_of(id) {
                def.states.push(ir::State {
                    name,
                    unit,
                    display,
                    bounds,
                    initial,
                    final_: Bounds::FREE,
                    guess,
                    reference,
                    ref0: 0.0,
                    defect_ref: reference,
                    rate,
                    span: built[ii].span,
                    rate_span: built[ii].span,
                });
            } else if let Some(residual) = asm.residual_of(id) {
                def.algebraics.push(ir::Algebraic {
                    name,
                    unit,
                    display,
                    bounds,
                    guess,
                    reference,
                    ref0: 0.0,
                    residual,
                    residual_ref: crate::ptms::Domain::BALANCE_REF,
                    span: built[ii].span,
                });
            }
        }
        for (iname, comp) in names {
            let outs = self.model.components[*comp].outputs.clone();
            for (oname, _) in outs {
                let key = (p, format!("{iname}.{oname}"));
                if let Some(t) = self.graph_members.get(&key) {
                    if let super::scope::Val::S(expr) = t.val {
                        def.outputs.push(ir::Output {
                            name: key.1.clone(),
                            unit: t.dim.si_text(),
                            display: ir::DisplayUnit::si(t.dim.si_text()),
                            expr,
                        });
                    }
                }
            }
        }
        def.flow_text = flow_text;
        def.ptms = Some(g);
    }

    fn assembly_error(&mut self, msg: String, span: Span) {
        self.emit(
            Diagnostic::error(
                codes::GRAPH_ASSEMBLY,
                format!("cannot assemble the graph: {msg}"),
            )
            .with_primary(span, "here"),
        );
    }
}
