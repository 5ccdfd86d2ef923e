//! PTMS graphs (instances, connections, externals, sources: structure and
//! units checked; the lowering into the phase is in `graph_lower.rs`) and
//! static blocks (names checked, not evaluated).

use super::codes;
use super::graph::POWER;
use super::graph_lower::GraphParts;
use super::scope::{Checker, Ctx, Scope, Sym, Symbol};
use super::suggest::did_you_mean;
use crate::diagnostics::{Diagnostic, Span};
use crate::ir::{self, SymbolKind};
use crate::syntax::ast;
use std::collections::HashMap;

/// What the first pass over a graph declares.
struct GraphDecls<'a> {
    /// Instance and external names.
    names: HashMap<String, Symbol>,
    /// `(name, component, entry)` per instance whose component is known.
    instances: Vec<(String, usize, &'a ast::Instance)>,
    /// `(name, domain, definition)` per external that checked.
    externals: Vec<(String, String, ir::ExternalDef)>,
}

/// The connections of a graph, and the first span of each connected port.
#[derive(Default)]
struct Wiring {
    connections: Vec<ir::Connection>,
    /// `(external, port)` pairs.
    external: Vec<(usize, (usize, usize))>,
    used_ports: HashMap<(String, String), Span>,
}

impl<'a> Checker<'a> {
    /// Checks graph `g` and lowers it into its phase (`graph_lower.rs`): the
    /// entries are taken in three passes, `let`s, instances' components and
    /// externals first, then connections, then instance arguments (which may
    /// use the vertices of every instance and the outputs of earlier ones) and
    /// sources.
    pub fn lower_graph(&mut self, g: &'a ast::GraphBlock, scope: &Scope) {
        let errors_before = self.diags.iter().filter(|d| d.is_error()).count();
        let Some(p) = self.graph_phase(g, scope) else {
            return;
        };
        let mut ctx = Ctx::in_scope(&Scope {
            phase: Some(p),
            module: scope.module.clone(),
        });
        let decls = self.graph_declarations(&mut ctx, g);
        let names: Vec<(String, usize)> =
            decls.instances.iter().map(|x| (x.0.clone(), x.1)).collect();
        let slots = self.allocate_vertices(p, &names);
        let mut wiring = Wiring::default();
        for e in &g.entries {
            if let ast::GraphEntry::Connect(c) = e {
                self.graph_connection(c, &names, &decls, &mut wiring);
            }
        }
        let (connections, external_connections) = (wiring.connections, wiring.external);
        let port_targets = self.port_targets(&names, &connections, &external_connections);
        // After an error in the structure, instantiating would only report its consequences.
        let sound = self.diags.iter().filter(|d| d.is_error()).count() == errors_before;
        let externals = decls.externals;
        let parts = GraphParts {
            phase: p,
            names: &names,
            slots: &slots,
            targets: &port_targets,
            externals: &externals,
        };
        let mut built = vec![];
        let mut inst_defs = vec![];
        for (ii, (name, comp, ast_inst)) in decls.instances.iter().enumerate() {
            let Some(args) = self.instance_args(&mut ctx, ast_inst, *comp) else {
                continue;
            };
            inst_defs.push(ir::InstanceDef {
                name: name.clone(),
                component: *comp,
                args: args.clone(),
                span: ast_inst.span,
            });
            if !sound {
                continue;
            }
            if let Some(b) = self.instantiate(&parts, ii, ast_inst.span, &args) {
                built.push(b);
            }
        }
        let sources = self.graph_sources(&mut ctx, g, &names);
        let mut def = ir::GraphDef {
            name: g.name.name.clone(),
            phase: p,
            instances: inst_defs,
            connections,
            externals: externals.into_iter().map(|x| x.2).collect(),
            sources,
            external_connections,
            ptms: None,
            flow_text: vec![],
            states: vec![],
            algebraics: vec![],
            outputs: vec![],
            span: g.span,
        };
        let errors_now = self.diags.iter().filter(|d| d.is_error()).count();
        if errors_now == errors_before && built.len() == names.len() {
            self.assemble_graph(&mut def, &names, &slots, built);
        }
        self.model.graphs.push(def);
    }

    /// The phase a graph belongs to (reported if unknown).
    fn graph_phase(&mut self, g: &ast::GraphBlock, scope: &Scope) -> Option<usize> {
        let ctx0 = Ctx::in_scope(scope);
        if let Some(Sym::Phase(p)) = self.lookup(&ctx0, &g.phase.name).map(|s| s.sym) {
            return Some(p);
        }
        let names: Vec<String> = self.phases.iter().map(|p| p.name.clone()).collect();
        let mut d = Diagnostic::error(
            codes::UNKNOWN_NAME,
            format!("unknown phase `{}`", g.phase.name),
        )
        .with_primary(g.phase.span, "not a phase");
        if let Some(s) = did_you_mean(&g.phase.name, names.iter().map(|s| s.as_str())) {
            d = d.with_hint(format!("did you mean `{s}`?"));
        }
        self.emit(d);
        None
    }

    /// The first pass over a graph: `let`s (as local bindings), instances
    /// with their components, and externals.
    fn graph_declarations(&mut self, ctx: &mut Ctx, g: &'a ast::GraphBlock) -> GraphDecls<'a> {
        let mut decls = GraphDecls {
            names: HashMap::new(),
            instances: vec![],
            externals: vec![],
        };
        for e in &g.entries {
            match e {
                ast::GraphEntry::Let(l) => {
                    if let Some(t) = self.lower(ctx, &l.value) {
                        ctx.locals.push((l.name.name.clone(), t));
                    }
                }
                ast::GraphEntry::Instance(i) => {
                    self.declare_graph_name(&mut decls, &i.name);
                    if let Some(k) = self.instance_component(ctx, i) {
                        decls.instances.push((i.name.name.clone(), k, i));
                    }
                }
                ast::GraphEntry::External(x) => {
                    self.declare_graph_name(&mut decls, &x.name);
                    if let Some(ext) = self.graph_external(ctx, x) {
                        decls.externals.push(ext);
                    }
                }
                _ => {}
            }
        }
        decls
    }

    fn declare_graph_name(&mut self, decls: &mut GraphDecls<'_>, name: &ast::Ident) {
        Self::declare_in(
            &mut self.diags,
            &mut decls.names,
            &name.name,
            Symbol {
                sym: Sym::Alias,
                span: name.span,
            },
        );
    }

    /// An external vertex: its value in its domain's unit.
    fn graph_external(
        &mut self,
        ctx: &mut Ctx,
        x: &ast::ExternalDecl,
    ) -> Option<(String, String, ir::ExternalDef)> {
        let dim = self.domain(&x.domain);
        let (Some(dim), Some((id, d))) = (dim, self.lower_scalar(ctx, &x.value)) else {
            return None;
        };
        self.expect_dim(&format!("external `{}`", x.name.name), x.value.span, d, dim)?;
        Some((
            x.name.name.clone(),
            x.domain.name.clone(),
            ir::ExternalDef {
                name: x.name.name.clone(),
                domain: x.domain.name.clone(),
                value: id,
            },
        ))
    }

    /// One `connect`: two ports of one domain, each connected once (an
    /// external vertex feeds any number), or an external and a port.
    fn graph_connection(
        &mut self,
        c: &ast::ConnectDecl,
        names: &[(String, usize)],
        decls: &GraphDecls<'_>,
        wiring: &mut Wiring,
    ) {
        let a = self.endpoint(&c.from, names, &decls.externals, &decls.names);
        let b = self.endpoint(&c.to, names, &decls.externals, &decls.names);
        let (Some(a), Some(b)) = (a, b) else { return };
        let mut ok = true;
        for (path, key) in [(&c.from, &a), (&c.to, &b)] {
            // An external vertex (ambient air, a shaft held at speed) feeds any number of ports.
            if key.3.is_none() {
                continue;
            }
            if let Some(prev) = wiring
                .used_ports
                .insert((key.0.clone(), key.1.clone()), path.span)
            {
                let label = self.text(path.span).to_string();
                self.emit(
                    Diagnostic::error(
                        codes::PORT_TWICE,
                        format!("port `{label}` is connected twice"),
                    )
                    .with_primary(path.span, "second connection")
                    .with_label(prev, "first connection")
                    .with_hint(
                        "a port takes one connection; add a junction component to split a flow",
                    ),
                );
                ok = false;
            }
        }
        if a.2 != b.2 {
            self.emit(
                Diagnostic::error(
                    codes::DOMAIN_MISMATCH,
                    format!("cannot connect a `{}` port to a `{}` port", a.2, b.2),
                )
                .with_primary(c.to.span, format!("a `{}` port", b.2))
                .with_label(c.from.span, format!("a `{}` port", a.2)),
            );
            ok = false;
        }
        if !ok {
            return;
        }
        match (a.3, b.3) {
            (Some(x), Some(y)) => {
                if self.check_port_pair(c, x, y, names) {
                    wiring.connections.push(ir::Connection {
                        from: x,
                        to: y,
                        span: c.span,
                    });
                }
            }
            (None, Some(y)) | (Some(y), None) => {
                let ext = if a.3.is_none() { &a.0 } else { &b.0 };
                let k = decls
                    .externals
                    .iter()
                    .position(|x| x.0 == *ext)
                    .unwrap_or(0);
                if self.check_external_port(c, y, names) {
                    wiring.external.push((k, y));
                }
            }
            (None, None) => {
                self.emit(
                    Diagnostic::error(
                        codes::BAD_CONNECTION,
                        "a connection between two external vertices changes nothing",
                    )
                    .with_primary(c.span, "two externals")
                    .with_hint("connect an external to an unbound port of an instance"),
                );
            }
        }
    }

    /// The graph's sources: a power (W) into a vertex of an instance.
    fn graph_sources(
        &mut self,
        ctx: &mut Ctx,
        g: &ast::GraphBlock,
        names: &[(String, usize)],
    ) -> Vec<ir::SourceDef> {
        let mut sources = vec![];
        for e in &g.entries {
            let ast::GraphEntry::Source(s) = e else {
                continue;
            };
            let target = self.source_target(&s.target, names);
            let v = self.lower_scalar(ctx, &s.value);
            if let (Some((inst, vertex)), Some((id, d))) = (target, v) {
                if self
                    .expect_dim(&format!("source `{}`", s.name.name), s.value.span, d, POWER)
                    .is_some()
                {
                    sources.push(ir::SourceDef {
                        name: s.name.name.clone(),
                        instance: inst,
                        vertex,
                        value: id,
                    });
                }
            }
        }
        sources
    }

    /// The component an instance names (by its index in `Model::components`).
    fn instance_component(&mut self, ctx: &Ctx, i: &ast::Instance) -> Option<usize> {
        let name: String = i
            .component
            .segments
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(".");
        let k = match self
            .lookup(ctx, &name)
            .or_else(|| self.globals.get(&name).copied())
            .map(|s| s.sym)
        {
            Some(Sym::Component(k)) => k,
            Some(s) => {
                self.emit(
                    Diagnostic::error(
                        codes::WRONG_KIND,
                        format!("`{name}` is {}, not a component", s.describe()),
                    )
                    .with_primary(i.component.span, "expected a component"),
                );
                return None;
            }
            None => {
                self.unknown_name(ctx, &name, i.component.span, &[]);
                return None;
            }
        };
        self.comp_infos.get(&k).map(|c| c.ir)
    }

    /// The named arguments of an instance of component `comp` (index in
    /// `Model::components`), checked against its parameters and inputs.
    fn instance_args(
        &mut self,
        ctx: &mut Ctx,
        i: &ast::Instance,
        comp: usize,
    ) -> Option<Vec<(usize, ir::ExprId)>> {
        let name: String = i
            .component
            .segments
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(".");
        let info = self.comp_infos.values().find(|c| c.ir == comp)?;
        let symbols = info.symbols.clone();
        let mut args = vec![];
        let mut given = vec![false; symbols.len()];
        let mut ok = true;
        for a in &i.args {
            let Some(n) = &a.name else {
                self.emit(
                    Diagnostic::error(
                        codes::BAD_ARG,
                        "component arguments are named: `A = 0.04 [m^2]`",
                    )
                    .with_primary(a.span, "positional argument"),
                );
                ok = false;
                continue;
            };
            let Some(j) = symbols.iter().position(|s| {
                s.0 == n.name && matches!(s.1, SymbolKind::Param | SymbolKind::Input)
            }) else {
                let cands: Vec<&str> = symbols
                    .iter()
                    .filter(|s| matches!(s.1, SymbolKind::Param | SymbolKind::Input))
                    .map(|s| s.0.as_str())
                    .collect();
                let mut d = Diagnostic::error(
                    codes::BAD_ARG,
                    format!("component `{name}` has no parameter or input `{}`", n.name),
                )
                .with_primary(n.span, "unknown");
                if let Some(s) = did_you_mean(&n.name, cands.iter().copied()) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                }
                self.emit(d);
                ok = false;
                continue;
            };
            given[j] = true;
            match self.lower_scalar(ctx, &a.value) {
                Some((id, d)) => {
                    if self
                        .expect_dim(
                            &format!("argument `{}`", n.name),
                            a.value.span,
                            d,
                            symbols[j].2,
                        )
                        .is_some()
                    {
                        args.push((j, id));
                    } else {
                        ok = false;
                    }
                }
                None => ok = false,
            }
        }
        let missing: Vec<&str> = symbols
            .iter()
            .zip(&given)
            .filter(|(s, g)| {
                !**g && ((s.1 == SymbolKind::Param && !s.3) || s.1 == SymbolKind::Input)
            })
            .map(|(s, _)| s.0.as_str())
            .collect();
        if !missing.is_empty() {
            self.emit(
                Diagnostic::error(
                    codes::INSTANCE_ARGS,
                    format!(
                        "instance `{}` of `{name}` is missing {}",
                        i.name.name,
                        missing
                            .iter()
                            .map(|m| format!("`{m}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
                .with_primary(i.span, "missing arguments")
                .with_hint(format!("add `{} = ...`", missing[0])),
            );
            ok = false;
        }
        ok.then_some(args)
    }

    /// `inst.port` (or an external's name): (owner, port, domain, (instance, port) indices).
    #[allow(clippy::type_complexity)]
    fn endpoint(
        &mut self,
        path: &ast::Path,
        instances: &[(String, usize)],
        externals: &[(String, String, ir::ExternalDef)],
        declared: &HashMap<String, Symbol>,
    ) -> Option<(String, String, String, Option<(usize, usize)>)> {
        let segs = &path.segments;
        if segs.len() == 1 {
            if let Some(x) = externals.iter().find(|x| x.0 == segs[0].name) {
                return Some((x.0.clone(), String::new(), x.1.clone(), None));
            }
        }
        if segs.len() != 2 {
            self.emit(
                Diagnostic::error(codes::UNKNOWN_PORT, "expected `instance.port`")
                    .with_primary(path.span, "not a port"),
            );
            return None;
        }
        let Some(ii) = instances.iter().position(|x| x.0 == segs[0].name) else {
            if !declared.contains_key(&segs[0].name) {
                let names: Vec<&str> = instances.iter().map(|x| x.0.as_str()).collect();
                let mut d = Diagnostic::error(
                    codes::UNKNOWN_NAME,
                    format!("unknown instance `{}`", segs[0].name),
                )
                .with_primary(segs[0].span, "not an instance of this graph");
                if let Some(s) = did_you_mean(&segs[0].name, names.iter().copied()) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                }
                self.emit(d);
            }
            return None;
        };
        let comp = instances[ii].1;
        let info = self.comp_infos.values().find(|c| c.ir == comp)?;
        let ports = info.ports.clone();
        match ports.iter().position(|p| p.0 == segs[1].name) {
            Some(pi) => Some((
                segs[0].name.clone(),
                segs[1].name.clone(),
                ports[pi].1.clone(),
                Some((ii, pi)),
            )),
            None => {
                let cname = self.model.components[comp].name.clone();
                let mut d = Diagnostic::error(
                    codes::UNKNOWN_PORT,
                    format!(
                        "`{}` (a `{cname}`) has no port `{}`",
                        segs[0].name, segs[1].name
                    ),
                )
                .with_primary(segs[1].span, "no such port");
                if let Some(s) = did_you_mean(&segs[1].name, ports.iter().map(|p| p.0.as_str())) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                } else {
                    d = d.with_note(format!(
                        "ports of `{cname}`: {}",
                        ports
                            .iter()
                            .map(|p| p.0.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
                self.emit(d);
                None
            }
        }
    }

    fn source_target(
        &mut self,
        path: &ast::Path,
        instances: &[(String, usize)],
    ) -> Option<(usize, usize)> {
        let segs = &path.segments;
        if segs.len() != 2 {
            self.emit(
                Diagnostic::error(codes::UNKNOWN_PORT, "a source targets `instance.vertex`")
                    .with_primary(path.span, "not a vertex"),
            );
            return None;
        }
        let Some(ii) = instances.iter().position(|x| x.0 == segs[0].name) else {
            self.emit(
                Diagnostic::error(
                    codes::UNKNOWN_NAME,
                    format!("unknown instance `{}`", segs[0].name),
                )
                .with_primary(segs[0].span, "not an instance"),
            );
            return None;
        };
        let comp = instances[ii].1;
        let verts: Vec<String> = self.model.components[comp]
            .vertices
            .iter()
            .map(|v| v.name.clone())
            .collect();
        match verts.iter().position(|v| *v == segs[1].name) {
            Some(vi) => Some((ii, vi)),
            None => {
                let mut d = Diagnostic::error(
                    codes::UNKNOWN_PORT,
                    format!("`{}` has no vertex `{}`", segs[0].name, segs[1].name),
                )
                .with_primary(segs[1].span, "no such vertex");
                if let Some(s) = did_you_mean(&segs[1].name, verts.iter().map(|s| s.as_str())) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                }
                self.emit(d);
                None
            }
        }
    }
}
