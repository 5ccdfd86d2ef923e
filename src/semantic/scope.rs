//! Symbols, scopes and the checker's state.
//!
//! Name resolution order (docs/language.md): local bindings (function
//! arguments, component symbols), then the current phase's variables, `let`s
//! and params, then model items (an imported module's own items first), then
//! builtins.

use super::builder::Builder;
use super::units::{Dim, Unit};
use crate::diagnostics::{Diagnostic, SourceMap, Span};
use crate::ir::{self, ExprId};
use crate::syntax::ast;
use std::collections::HashMap;

/// A checked value: one expression or a vector of them, with its dimension.
#[derive(Clone, Debug)]
pub struct Typed {
    pub val: Val,
    pub dim: Dim,
    /// Built only from bare numbers (no unit, no name): such a value in a
    /// declaration is in the declared unit.
    pub bare: bool,
}

#[derive(Clone, Debug)]
pub enum Val {
    S(ExprId),
    V(Vec<ExprId>),
}

impl Typed {
    pub fn scalar(id: ExprId, dim: Dim) -> Typed {
        Typed {
            val: Val::S(id),
            dim,
            bare: false,
        }
    }
    pub fn ids(&self) -> Vec<ExprId> {
        match &self.val {
            Val::S(x) => vec![*x],
            Val::V(v) => v.clone(),
        }
    }
}

/// What a name stands for.
#[derive(Clone, Copy, Debug)]
pub enum Sym {
    /// A lazily checked definition (`let`, `const`, `param`, `design`): index into `Checker::slots`.
    Slot(usize),
    Fn(usize),
    Table(usize),
    Phase(usize),
    Static,
    Component(usize),
    Graph,
    /// An `import ... as NAME` alias.
    Alias,
    // Phase variables (only in a phase's own scope).
    Time,
    State(usize),
    Control(usize),
    Algebraic(usize),
}

impl Sym {
    pub fn describe(&self) -> &'static str {
        match self {
            Sym::Slot(_) => "a value",
            Sym::Fn(_) => "a function",
            Sym::Table(_) => "a table",
            Sym::Phase(_) => "a phase",
            Sym::Static => "a static block",
            Sym::Component(_) => "a component",
            Sym::Graph => "a graph",
            Sym::Alias => "an import alias",
            Sym::Time => "the phase time",
            Sym::State(_) => "a state",
            Sym::Control(_) => "a control",
            Sym::Algebraic(_) => "an algebraic variable",
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Symbol {
    pub sym: Sym,
    pub span: Span,
}

/// Where a definition's expressions are checked.
#[derive(Clone, Debug, Default)]
pub struct Scope {
    pub phase: Option<usize>,
    /// The import alias of the module the definition is written in.
    pub module: Option<String>,
}

#[derive(Clone, Copy)]
pub enum SlotKind<'a> {
    Let(&'a ast::LetDecl),
    Const(&'a ast::ConstDecl),
    Param(&'a ast::ParamDecl),
    Design(&'a ast::DesignDecl),
}

pub enum SlotState {
    Todo,
    InProgress,
    Done(Option<Typed>),
}

pub struct Slot<'a> {
    pub name: String,
    pub span: Span,
    pub kind: SlotKind<'a>,
    pub scope: Scope,
    pub state: SlotState,
}

/// A user function, with its parameter units resolved at declaration.
pub struct FnInfo<'a> {
    pub decl: &'a ast::FnDecl,
    pub scope: Scope,
    pub params: Vec<(String, Unit)>,
    pub result: Option<Unit>,
    /// The body's dimension, once checked.
    pub result_dim: Option<Dim>,
    /// `false` once its declaration check failed (calls then give no value).
    pub ok: bool,
    pub in_progress: bool,
    /// Index in `Model::functions`.
    pub function: Option<usize>,
}

/// A table, its argument and value units resolved at declaration.
pub struct TableInfo {
    pub args: Vec<Unit>,
    pub out: Unit,
    /// Index in `Model::tables` once loaded.
    pub ir: Option<usize>,
}

/// The declared variables of a phase, known before any equation is checked.
#[derive(Default)]
pub struct PhaseScope {
    pub name: String,
    pub symbols: HashMap<String, Symbol>,
    pub time_unit: Option<Unit>,
    pub states: Vec<(String, Unit)>,
    pub controls: Vec<(String, Unit)>,
    pub algebraics: Vec<(String, Unit)>,
    /// The directory of the file that declares the phase (data paths of its
    /// guesses are relative to it).
    pub dir: std::path::PathBuf,
}

/// The context of one expression walk.
#[derive(Clone, Debug, Default)]
pub struct Ctx {
    pub scope: Scope,
    /// Local bindings (function arguments, component symbols), searched first.
    pub locals: Vec<(String, Typed)>,
    /// Objective/link mode: `P.x` names phase `P`'s variables; the phase used
    /// is recorded in `used_phase`, the end in `at`.
    pub outside: bool,
    pub used_phase: Option<usize>,
    pub at: Option<ir::Where>,
    /// Set when a phase-level reference was used in `outside` mode without
    /// `initial(...)`/`final(...)` (then only `P.duration`/`P.t0`/`P.tf` are fine).
    pub bare_phase_ref: Option<Span>,
}

impl Ctx {
    pub fn in_scope(scope: &Scope) -> Ctx {
        Ctx {
            scope: scope.clone(),
            ..Ctx::default()
        }
    }
}

/// The checker: all state of one run.
pub struct Checker<'a> {
    pub sources: &'a SourceMap,
    pub diags: Vec<Diagnostic>,
    pub b: Builder,
    pub model: ir::Model,
    pub globals: HashMap<String, Symbol>,
    pub slots: Vec<Slot<'a>>,
    pub slot_stack: Vec<usize>,
    pub fns: Vec<FnInfo<'a>>,
    pub tables: Vec<TableInfo>,
    pub phases: Vec<PhaseScope>,
    /// US 1976 tables by quantity (`T`, `p`, `rho`, `a`), built on first use.
    pub atmosphere: HashMap<&'static str, usize>,
    /// The static blocks' names.
    pub statics: Vec<String>,
    /// The static blocks, lowered on first use (`static_block.rs`).
    pub static_slots: Vec<super::static_block::StaticSlot<'a>>,
    /// The static blocks being lowered (innermost last).
    pub static_frames: Vec<super::static_block::StaticFrame>,
    pub components: Vec<&'a ast::ComponentDef>,
    /// Checked components by their index in `components`.
    pub comp_infos: HashMap<usize, super::graph::CompInfo>,
    /// `results` declarations by name (sequential studies).
    pub results: std::collections::BTreeMap<String, super::results::ResultsInfo>,
    pub load_options: super::results::LoadOptions,
    /// Graph members usable from a phase: `(phase, "inst.name")` → a vertex
    /// value or an instance output (filled by graph lowering).
    pub graph_members: HashMap<(usize, String), Typed>,
    /// Nesting of `lower` calls now (bounded by `limits::MAX_LOWER_DEPTH`).
    pub lower_depth: u32,
    /// Whether E113 (too deep) was reported already.
    pub depth_reported: bool,
}

impl<'a> Checker<'a> {
    pub fn new(sources: &'a SourceMap) -> Self {
        Checker {
            sources,
            diags: vec![],
            b: Builder::default(),
            model: ir::Model {
                name: String::new(),
                exprs: ir::ExprArena::new(),
                params: vec![],
                designs: vec![],
                tables: vec![],
                functions: vec![],
                partials: vec![],
                constraints: vec![],
                phases: vec![],
                linkages: vec![],
                objective: None,
                solver: ir::SolverSettings::default(),
                components: vec![],
                graphs: vec![],
                statics: vec![],
            },
            globals: HashMap::new(),
            slots: vec![],
            slot_stack: vec![],
            fns: vec![],
            tables: vec![],
            phases: vec![],
            atmosphere: HashMap::new(),
            statics: vec![],
            static_slots: vec![],
            static_frames: vec![],
            components: vec![],
            comp_infos: HashMap::new(),
            results: Default::default(),
            load_options: Default::default(),
            graph_members: HashMap::new(),
            lower_depth: 0,
            depth_reported: false,
        }
    }

    pub fn emit(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// The source text of a span.
    pub fn text(&self, span: Span) -> &'a str {
        let f = self.sources.file(span.file);
        f.text
            .get(span.start as usize..span.end as usize)
            .unwrap_or("")
    }

    /// Declares a name in a symbol map, reporting a duplicate with both spans.
    pub fn declare_in(
        diags: &mut Vec<Diagnostic>,
        map: &mut HashMap<String, Symbol>,
        name: &str,
        sym: Symbol,
    ) {
        if let Some(prev) = map.get(name) {
            diags.push(
                Diagnostic::error(
                    crate::semantic::codes::DUPLICATE,
                    format!("`{name}` is defined twice"),
                )
                .with_primary(sym.span, "defined again here")
                .with_label(prev.span, "first defined here")
                .with_hint("rename one of them"),
            );
            return;
        }
        map.insert(name.to_string(), sym);
    }

    pub fn declare_global(&mut self, scope: &Scope, name: &str, sym: Symbol) {
        let full = match &scope.module {
            Some(m) => format!("{m}.{name}"),
            None => name.to_string(),
        };
        Self::declare_in(&mut self.diags, &mut self.globals, &full, sym);
    }
}
