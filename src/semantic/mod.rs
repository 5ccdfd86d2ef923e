//! Name resolution, units and dimensions, lowering of the AST to the IR.
//!
//! [`load_file`] / [`load_str`] parse a model and its imports, check every
//! item (all independent errors are reported in one run) and produce an
//! [`ir::Model`](crate::ir::Model) in SI units: constants folded, `let`s
//! shared, user functions inlined, tables loaded. Diagnostic codes are listed
//! in [`codes`].
//!
//! The checker evaluates nothing: no tape, no vortex lattice. The static blocks'
//! primitives get their initial values and scaling references after the check,
//! where loading builds their evaluators ([`crate::app::load_file`]); a block that
//! cannot be evaluated there is reported with [`static_eval_failed`].

mod atmosphere;
mod builder;
mod builtins;
pub mod codes;
mod constraint;
mod graph;
mod graph_inst;
mod graph_lower;
mod imports;
mod items;
mod lower_expr;
mod needs;
mod objective;
mod phase;
mod phase_vars;
mod results;
mod scope;
mod sequence;
mod source_text;
mod static_block;
pub use static_block::static_eval_failed;
mod static_wing;
mod suggest;
mod tables;
mod unit_expr;
pub mod units;

use crate::diagnostics::{Diagnostic, FileId, SourceMap};
use crate::syntax::ast;
pub use results::LoadOptions;
use scope::{Checker, FnInfo, Scope, Sym, Symbol};
pub use sequence::{load_sequence, Sequence, Study};
use std::path::Path;

/// A model that checked without errors.
pub struct Checked {
    pub sources: SourceMap,
    pub model: crate::ir::Model,
    pub warnings: Vec<Diagnostic>,
}

/// A model with errors: every diagnostic (errors and warnings), sorted by position.
pub struct Failed {
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
}

/// Reads, parses and checks a model file and the files it imports.
pub fn check_file(path: &Path) -> Result<Checked, Failed> {
    check_file_with(path, &LoadOptions::default())
}

/// [`check_file`] with `results` directories rebound (sequential studies).
pub fn check_file_with(path: &Path, opts: &LoadOptions) -> Result<Checked, Failed> {
    let mut sources = SourceMap::new();
    let text = match source_text::read_text(path, "") {
        Ok(t) => t,
        Err(e) => {
            let mut d = Diagnostic::error(codes::IMPORT_MISSING, e.message);
            if let Some(h) = e.hint {
                d = d.with_hint(h);
            }
            return Err(Failed {
                sources,
                diagnostics: vec![d],
            });
        }
    };
    // Paths are kept as the user wrote them (messages stay relative).
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let root = sources.add(path, text);
    run(sources, root, &dir, opts)
}

/// Checks a model given as text; imports and data files are relative to `base_dir`.
pub fn check_str(name: &str, text: &str, base_dir: &Path) -> Result<Checked, Failed> {
    let mut sources = SourceMap::new();
    let root = sources.add(name, text.to_string());
    run(sources, root, base_dir, &LoadOptions::default())
}

/// Stack size of the thread the parser and checker run on. Their walks
/// recurse over expressions (after expanding functions and definitions), up
/// to the depth budget of [`crate::syntax::limits`]; at that budget they need
/// a few MiB, more than a spawned thread's default 2 MiB, so they run on a
/// thread of known size whichever thread calls them. Only the pages touched
/// are committed.
pub const CHECK_STACK_BYTES: usize = 64 << 20;

/// [`run_here`] on a thread with [`CHECK_STACK_BYTES`] of stack (on this
/// thread if no thread can be started).
fn run(
    sources: SourceMap,
    root: FileId,
    dir: &Path,
    opts: &LoadOptions,
) -> Result<Checked, Failed> {
    let job = std::sync::Mutex::new(Some(sources));
    std::thread::scope(|s| {
        let spawned = std::thread::Builder::new()
            .name("mdl-check".into())
            .stack_size(CHECK_STACK_BYTES)
            .spawn_scoped(s, || {
                let sources = job.lock().ok().and_then(|mut j| j.take());
                sources.map(|src| run_here(src, root, dir, opts))
            });
        match spawned.map(|h| h.join()) {
            Ok(Ok(Some(r))) => r,
            Ok(Err(panic)) => std::panic::resume_unwind(panic),
            // The thread could not start: check here.
            _ => {
                let sources = job
                    .lock()
                    .ok()
                    .and_then(|mut j| j.take())
                    .unwrap_or_default();
                run_here(sources, root, dir, opts)
            }
        }
    })
}

fn run_here(
    mut sources: SourceMap,
    root: FileId,
    dir: &Path,
    opts: &LoadOptions,
) -> Result<Checked, Failed> {
    let mut diags = vec![];
    let mut modules = imports::collect(&mut sources, &mut diags, root, dir);
    if let Some(m) = modules.iter_mut().find(|m| m.file == root) {
        needs::stand_in(&mut m.ast);
    }
    // Syntax errors stop here: checking a partial tree would report
    // consequences (unknown names of items that failed to parse), not causes.
    if !diags.iter().any(Diagnostic::is_error) {
        let mut ck = Checker::new(&sources);
        ck.load_options = opts.clone();
        ck.check(&modules);
        let missing = ck.check_needs(&modules, root);
        let (model, mut d) = ck.finish();
        needs::drop_repeats(&mut d, &missing);
        diags.append(&mut d);
        if !diags.iter().any(Diagnostic::is_error) {
            sort_dedup(&mut diags);
            return Ok(Checked {
                sources,
                model,
                warnings: diags,
            });
        }
    }
    // Results of an earlier study that cannot be read are the cause of every
    // error that follows from them (a phase without its duration, tables
    // without points): report them alone.
    if diags.iter().any(|d| d.code == codes::RESULTS) {
        diags.retain(|d| d.code == codes::RESULTS || !d.is_error());
    }
    sort_dedup(&mut diags);
    Err(Failed {
        sources,
        diagnostics: diags,
    })
}

/// Sorts diagnostics by position and drops repeats (same code, message and place).
pub fn sort_dedup(d: &mut Vec<Diagnostic>) {
    d.sort_by_key(|x| x.primary_span().map(|s| (s.file, s.start, s.end)));
    let mut seen = std::collections::HashSet::new();
    d.retain(|x| {
        seen.insert((
            x.code,
            x.message.clone(),
            x.primary_span().map(|s| (s.file, s.start, s.end)),
        ))
    });
}

impl<'a> Checker<'a> {
    /// Checks every module; items are declared first so order does not matter.
    fn check(&mut self, modules: &'a [imports::Module]) {
        // Pass 1: declare every name.
        let mut phase_decls: Vec<(&'a ast::Phase, Option<String>)> = vec![];
        let mut table_decls = vec![];
        for m in modules {
            let scope = Scope {
                phase: None,
                module: m.alias.clone(),
            };
            for item in &m.ast.items {
                self.declare_item(item, &scope, m, &mut phase_decls, &mut table_decls);
            }
        }
        // Pass 2: tables (data files), then every definition and function.
        for (k, t, scope, dir) in table_decls {
            self.load_table(k, t, &scope, dir);
        }
        self.check_all_slots();
        for k in 0..self.fns.len() {
            self.check_fn(k);
        }
        // Pass 3: components and graphs (a graph's vertices and outputs are
        // usable in its phase), phases, then the rest in file order.
        self.lower_components_and_graphs(modules);
        let mut phases = vec![];
        for (p, (ph, module)) in phase_decls.iter().enumerate() {
            phases.push(self.lower_phase(p, ph, module));
        }
        for m in modules {
            let scope = Scope {
                phase: None,
                module: m.alias.clone(),
            };
            for item in &m.ast.items {
                match item {
                    ast::Item::Partial(d) => self.lower_partial(d, &scope),
                    ast::Item::Solver(s) => self.lower_solver(s, &scope),
                    ast::Item::Objective(o) => self.lower_objective(o, &scope),
                    ast::Item::Link(l) => self.lower_link(l, &scope),
                    ast::Item::Constraint(c) => self.lower_model_constraint(c, &scope),
                    _ => {}
                }
            }
        }
        self.lower_all_statics();
        if phases.iter().all(Option::is_some) {
            self.model.phases = phases.into_iter().flatten().collect();
            for p in 0..self.model.phases.len() {
                let f = self.phase_function(p, &self.model.phases[p]);
                self.model.functions.push(f);
            }
            self.objective_display();
        }
    }

    fn declare_item(
        &mut self,
        item: &'a ast::Item,
        scope: &Scope,
        m: &'a imports::Module,
        phases: &mut Vec<(&'a ast::Phase, Option<String>)>,
        tables: &mut Vec<(usize, &'a ast::TableDecl, Scope, &'a Path)>,
    ) {
        use scope::SlotKind;
        let (name, sym) = match item {
            ast::Item::Model(d) => {
                if self.model.name.is_empty() && m.alias.is_none() && m.file == FileId(0) {
                    self.model.name = d.name.name.clone();
                }
                return;
            }
            ast::Item::Import(i) => match &i.alias {
                Some(a) => (a, Sym::Alias),
                None => return,
            },
            ast::Item::Const(d) => (&d.name, self.new_slot(&d.name, SlotKind::Const(d), scope)),
            ast::Item::Param(d) => (&d.name, self.new_slot(&d.name, SlotKind::Param(d), scope)),
            ast::Item::Design(d) => (&d.name, self.new_slot(&d.name, SlotKind::Design(d), scope)),
            ast::Item::Let(d) => (&d.name, self.new_slot(&d.name, SlotKind::Let(d), scope)),
            ast::Item::Fn(d) => {
                let mut params = vec![];
                let mut seen: std::collections::HashMap<String, Symbol> = Default::default();
                for p in &d.params {
                    let u = self
                        .unit_of(p.unit.as_ref())
                        .ok()
                        .flatten()
                        .unwrap_or(units::Unit::ONE);
                    Self::declare_in(
                        &mut self.diags,
                        &mut seen,
                        &p.name.name,
                        Symbol {
                            sym: Sym::Alias,
                            span: p.name.span,
                        },
                    );
                    params.push((p.name.name.clone(), u));
                }
                let result = self.unit_of(d.unit.as_ref()).ok().flatten();
                self.fns.push(FnInfo {
                    decl: d,
                    scope: scope.clone(),
                    params,
                    result,
                    result_dim: None,
                    ok: true,
                    in_progress: false,
                    function: None,
                });
                (&d.name, Sym::Fn(self.fns.len() - 1))
            }
            ast::Item::Table(t) => {
                let info = self.declare_table(t);
                self.tables.push(info);
                let k = self.tables.len() - 1;
                tables.push((k, t, scope.clone(), m.dir.as_path()));
                (&t.name, Sym::Table(k))
            }
            ast::Item::Phase(ph) => {
                let mut s = self.declare_phase(ph, &scope.module);
                s.dir = m.dir.clone();
                self.phases.push(s);
                phases.push((ph, scope.module.clone()));
                (&ph.name, Sym::Phase(self.phases.len() - 1))
            }
            ast::Item::Static(s) => {
                self.statics.push(s.name.name.clone());
                self.declare_static(s, scope);
                (&s.name, Sym::Static)
            }
            ast::Item::Component(c) => {
                self.components.push(c);
                (&c.name, Sym::Component(self.components.len() - 1))
            }
            ast::Item::Graph(g) => (&g.name, Sym::Graph),
            ast::Item::Results(r) => {
                self.declare_results(r, m.dir.as_path());
                return;
            }
            ast::Item::Study(s) => {
                self.emit(
                    Diagnostic::error(
                        codes::WRONG_KIND,
                        format!("`study {}` belongs in a sequence file", s.name.name),
                    )
                    .with_primary(s.span, "a model cannot run other models")
                    .with_hint(
                        "put the `study` lines in their own file and run it with `mdl run FILE`",
                    ),
                );
                return;
            }
            _ => return,
        };
        self.declare_global(
            scope,
            &name.name,
            Symbol {
                sym,
                span: name.span,
            },
        );
    }

    fn finish(mut self) -> (crate::ir::Model, Vec<Diagnostic>) {
        self.model.exprs = std::mem::take(&mut self.b.arena);
        (self.model, self.diags)
    }
}
