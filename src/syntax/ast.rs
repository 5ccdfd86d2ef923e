//! The abstract syntax tree of an `.mdl` file.
//!
//! Every node carries the [`Span`] of the source text it was built from (never
//! optional). Each type's doc comment names the rule of `grammar/mdl.pest`
//! that produces it. The tree is purely syntactic: names are not resolved,
//! units are not checked, numbers are not converted (that is `semantic`).
//!
//! Conventions
//! - A declaration's optional pieces are `Option`s; a piece the grammar
//!   requires is never optional here.
//! - Declaration attributes (`initial`, `in`, `guess`, …) are collected into
//!   [`VarAttrs`]; the parser rejects an attribute given twice (E008) or one
//!   that does not belong to the declaration kind (E007), so each field holds
//!   at most one.
//! - Constraints are normalised into [`ConstraintKind`] (`e1 <= e2`,
//!   `e in [lo, hi]`, `e = v`, `lo <= e <= hi`).

use crate::diagnostics::Span;
use serde::Serialize;

// ───────────────────────────── names, literals ─────────────────────────────

/// A name. `ident = @{ !keyword ~ (ASCII_ALPHA | "_") ~ (ASCII_ALPHANUMERIC | "_")* }`
/// (also used for the few keyword-named calls `der`, `initial`, `final`,
/// whose `name` is the keyword).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A dotted name `a.b.c` (at least one segment).
/// `path = ${ ident ~ ("." ~ ident)* }` — used for callees, component names
/// and graph connection endpoints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Path {
    pub segments: Vec<Ident>,
    pub span: Span,
}

/// A string literal with its escapes (`\"`, `\\`) resolved.
/// `string = ${ "\"" ~ string_inner ~ "\"" }`; `span` includes the quotes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StrLit {
    pub value: String,
    pub span: Span,
}

// ───────────────────────────────── units ──────────────────────────────────

/// A unit expression. `unit = { "[" ~ unit_expr ~ "]" }`; the root node's
/// span includes the brackets, inner nodes span their own text.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unit {
    pub kind: UnitKind,
    pub span: Span,
}

/// The tree of a unit expression (rules `unit_expr`, `unit_pow`, `unit_atom`).
/// A product by juxtaposition (`[kg m]`) is a `Mul`; `*`, `/` and
/// juxtaposition are left-associative at one precedence level; `^` binds
/// tighter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum UnitKind {
    /// `unit_name = @{ (ASCII_ALPHA | "_") ~ (ASCII_ALPHANUMERIC | "_")* }`: `m`, `kN`, `degC`.
    Name(String),
    /// `unit_one = { "1" }`: the dimensionless unit.
    One,
    /// `a * b` or `a b`.
    Mul(Box<Unit>, Box<Unit>),
    /// `a / b`.
    Div(Box<Unit>, Box<Unit>),
    /// `a ^ n` (`n` an integer, possibly negative).
    Pow(Box<Unit>, i32),
}

// ────────────────────────────── expressions ───────────────────────────────

/// An expression. `expr` (full) and `arith` (no top-level comparison or
/// logic, used for the sides of constraints and equations), both walked with
/// the Pratt parser.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

/// Expression forms.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ExprKind {
    /// `number` (also `inf`, which is `f64::INFINITY`).
    Number(f64),
    /// `quantity = { number ~ unit }`: `8 [deg]`. Not converted to SI here.
    Quantity { value: f64, unit: Unit },
    /// `string`: only meaningful in settings; the checker decides.
    Str(String),
    /// `ident` used as a value.
    Ident(Ident),
    /// Postfix `field = { "." ~ ident }`: `climb.h`, `w.area`.
    Field { base: Box<Expr>, field: Ident },
    /// Postfix `index = { "[" ~ expr ~ "]" }`: `v[2]`.
    Index { base: Box<Expr>, index: Box<Expr> },
    /// `call = { callee ~ "(" ~ args? ~ ")" }`: `sin(x)`, `vlm(w, alpha = 2 [deg])`,
    /// `der(v)`, `rate(u)`, `rate2(u)`, `initial(climb.h)`, `final(climb.m)`,
    /// `integral(climb, e)`, `ptms.battery(…)`.
    Call { callee: Path, args: Vec<Arg> },
    /// Prefix `neg = { "-" }` or `not = { "not" }`.
    Unary { op: UnaryOp, operand: Box<Expr> },
    /// Infix arithmetic and logic: `+ - * / ^ and or`.
    Binary {
        op: BinOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// Infix comparison `< <= > >= == !=` (non-associative: `a < b < c` is E009).
    Compare {
        op: CmpOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `if_expr = { "if" ~ expr ~ "then" ~ expr ~ "else" ~ expr }`.
    If {
        cond: Box<Expr>,
        then: Box<Expr>,
        else_: Box<Expr>,
    },
    /// `vector = { "[" ~ (expr ~ ("," ~ expr)*)? ~ "]" }`: `[1, 2, 3]`.
    Vector(Vec<Expr>),
}

/// Prefix operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum UnaryOp {
    /// `-x` (binds looser than `^`: `-x^2 = -(x^2)`).
    Neg,
    /// `not x` (binds looser than comparisons).
    Not,
}

/// Binary (non-comparison) operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    /// `^`, right-associative.
    Pow,
    And,
    Or,
}

/// Comparison operators (`=` in a constraint is `Eq`, like `==`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

/// A call argument, positional or named. `arg = { (ident ~ "=")? ~ expr }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Arg {
    pub name: Option<Ident>,
    pub value: Expr,
    pub span: Span,
}

/// `bounds = { "[" ~ expr ~ "," ~ expr ~ "]" }` after `in`. `span` covers the brackets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bounds {
    pub lo: Expr,
    pub hi: Expr,
    pub span: Span,
}

/// A `key = expr` pair in `solver { … }` and in a static object block.
/// `setting = { ident ~ "=" ~ expr }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Setting {
    pub key: Ident,
    pub value: Expr,
    pub span: Span,
}

// ───────────────────────────── constraints ────────────────────────────────

/// A constraint. `constraint_body = { arith ~ (cmp_op ~ arith ~ (cmp_op ~ arith)? | "in" ~ bounds | "=" ~ arith) }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Constraint {
    pub kind: ConstraintKind,
    pub span: Span,
}

/// Constraint forms.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ConstraintKind {
    /// `lhs OP rhs`; `=` and `==` are both `CmpOp::Eq`. Never `Ne` (E010).
    Compare { lhs: Expr, op: CmpOp, rhs: Expr },
    /// `expr in [lo, hi]`.
    In { expr: Expr, bounds: Bounds },
    /// `lo <= expr <= hi`, normalised so that `lo_op`, `hi_op` are `Le` or
    /// `Lt` (`hi >= e >= lo` is stored the same way); mixed directions are E010.
    Chain {
        lo: Expr,
        lo_op: CmpOp,
        expr: Expr,
        hi_op: CmpOp,
        hi: Expr,
    },
}

// ──────────────────────────────── items ───────────────────────────────────

/// A whole file: `file = { SOI ~ sep* ~ (item ~ (sep+ ~ item)*)? ~ sep* ~ EOI }`.
/// Items that failed to parse are left out (their errors are in the
/// diagnostics).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct File {
    pub items: Vec<Item>,
    pub span: Span,
}

/// A top-level item (`item` rule).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Item {
    Model(ModelDecl),
    Import(Import),
    Const(ConstDecl),
    Param(ParamDecl),
    Design(DesignDecl),
    Let(LetDecl),
    Fn(FnDecl),
    Partial(PartialDecl),
    Table(TableDecl),
    Solver(SolverBlock),
    Phase(Phase),
    Static(StaticBlock),
    Component(ComponentDef),
    Graph(GraphBlock),
    Link(LinkDecl),
    Objective(Objective),
    Constraint(ConstraintItem),
    Results(ResultsDecl),
    Study(StudyDecl),
    Needs(NeedsDecl),
}

/// `needs_item = { "needs" ~ need ~ ("," ~ need)* }`: the names a library
/// reads from the model that imports it. Checked alone, the library takes
/// them as placeholders; imported, the model must define each one with its
/// dimension.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NeedsDecl {
    pub needs: Vec<Need>,
    pub span: Span,
}

/// `need = { path ~ unit? }`: `A_gen [m^2]` (a model-level name) or
/// `climb.v [m/s]` (a name of the importer's phase `climb`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Need {
    pub phase: Option<Ident>,
    pub name: Ident,
    pub unit: Option<Unit>,
    pub span: Span,
}

/// `results_item = { "results" ~ ident ~ "=" ~ string }`: names the output
/// directory of an earlier solve, read by `history(...)` tables and
/// `result(...)` values. `mdl run` rebinds it to the study it names.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResultsDecl {
    pub name: Ident,
    pub path: StrLit,
    pub span: Span,
}

/// `study_item = { "study" ~ ident ~ "=" ~ string ~ ("with" ~ "(" ~ binding,* ~ ")")? }`:
/// one step of a sequence file; each binding `r = s` gives the model's
/// `results r` the output of the earlier study `s`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StudyDecl {
    pub name: Ident,
    pub path: StrLit,
    pub bindings: Vec<(Ident, Ident)>,
    pub span: Span,
}

/// `model_item = { "model" ~ ident }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelDecl {
    pub name: Ident,
    pub span: Span,
}

/// `import_item = { "import" ~ string ~ ("as" ~ ident)? }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Import {
    pub path: StrLit,
    pub alias: Option<Ident>,
    pub span: Span,
}

/// `const_item = { "const" ~ ident ~ unit? ~ "=" ~ expr }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstDecl {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub value: Expr,
    pub span: Span,
}

/// `param_decl = { "param" ~ ident ~ unit? ~ "=" ~ expr }` (top level, in a
/// phase, a static block or a component body).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamDecl {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub value: Expr,
    pub span: Span,
}

/// `design_item = { "design" ~ sized_name ~ unit? ~ "=" ~ expr ~ design_attr* }`
/// with `design_attr = { "in" ~ bounds | "ref" ~ expr }` (any order, each once).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignDecl {
    pub name: Ident,
    /// `chord[5]`: an integer literal or a constant's name, written directly
    /// after the name (no space), so `x [m]` is a unit and `x[5]` a size.
    pub size: Option<Expr>,
    pub unit: Option<Unit>,
    /// The initial value (scalar, or vector literal / scalar broadcast).
    pub value: Expr,
    pub bounds: Option<Bounds>,
    /// `ref` scaling value.
    pub reference: Option<Expr>,
    /// `ref0` scaling offset.
    pub ref0: Option<Expr>,
    pub span: Span,
}

/// `let_decl = { "let" ~ ident ~ unit? ~ "=" ~ expr }` (any scope).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LetDecl {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub value: Expr,
    pub span: Span,
}

/// `fn_item = { "fn" ~ ident ~ "(" ~ fn_params? ~ ")" ~ unit? ~ "=" ~ expr }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FnDecl {
    pub name: Ident,
    pub params: Vec<FnParam>,
    /// The result unit (`None`: dimensionless / inferred, the checker decides).
    pub unit: Option<Unit>,
    pub body: Expr,
    pub span: Span,
}

/// `fn_param = { ident ~ unit? }` (a missing unit means `[1]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FnParam {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub span: Span,
}

/// `partial_item = { "partial" ~ "d" ~ "(" ~ ident ~ ")" ~ "/" ~ "d" ~ "(" ~ ident ~ ")" ~ "=" ~ expr }`:
/// `partial d(drag)/d(v) = …`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PartialDecl {
    /// The function (or named expression) differentiated.
    pub of: Ident,
    /// The argument it is differentiated with respect to.
    pub wrt: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `table_item = { "table" ~ ident ~ "(" ~ table_args ~ ")" ~ unit? ~ "=" ~ table_source ~ "using" ~ ident ~ "extrapolate"? }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableDecl {
    pub name: Ident,
    pub args: Vec<TableArg>,
    pub unit: Option<Unit>,
    pub source: TableSource,
    /// Interpolation method name (`linear`, `akima`, `pchip`, `cubic`,
    /// `bilinear`, `bicubic`); the checker validates it.
    pub method: Ident,
    pub extrapolate: bool,
    pub span: Span,
}

/// `table_arg = { ident ~ unit? }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableArg {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub span: Span,
}

/// `table_source = { csv_source | csv2d_source | data_source }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableSource {
    pub kind: TableSourceKind,
    pub span: Span,
}

/// Where a table's points come from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum TableSourceKind {
    /// `csv_source = { "csv" ~ "(" ~ string ~ "," ~ column ~ "," ~ column ~ ")" }`;
    /// a column is an identifier or a string (`name` is its text).
    Csv {
        path: StrLit,
        xcol: Ident,
        ycol: Ident,
    },
    /// `csv2d_source = { "csv2d" ~ "(" ~ string ~ ")" }`.
    Csv2d { path: StrLit },
    /// `data_source = { "data" ~ "(" ~ expr ~ "," ~ expr ~ ")" }`.
    Data { xs: Expr, ys: Expr },
    /// `history_source = { "history" ~ "(" ~ ident ~ "," ~ path ~ ")" }`: the
    /// series `phase.var` of the results named by `results`.
    History { results: Ident, series: Ident },
}

/// `solver_item = { "solver" ~ "{" ~ settings ~ "}" }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolverBlock {
    pub settings: Vec<Setting>,
    pub span: Span,
}

/// `link_item = { "link" ~ arith ~ "=" ~ arith }`: `link a.x = b.x`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkDecl {
    pub lhs: Expr,
    pub rhs: Expr,
    pub span: Span,
}

/// `objective_item = { ("minimize" | "maximize") ~ expr }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Objective {
    pub sense: Sense,
    pub expr: Expr,
    pub span: Span,
}

/// Direction of an objective.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Sense {
    Minimize,
    Maximize,
}

/// `constraint_item = { "constraint" ~ constraint_body }` (model level or in a static block).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstraintItem {
    pub constraint: Constraint,
    pub span: Span,
}

/// `output_decl = { "output" ~ ident ~ unit? ~ "=" ~ expr }` (phase, static, component).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutputDecl {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub value: Expr,
    pub span: Span,
}

// ──────────────────────────────── phases ──────────────────────────────────

/// `phase_block = { "phase" ~ ident ~ "{" ~ phase_entry* ~ "}" }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Phase {
    pub name: Ident,
    pub entries: Vec<PhaseEntry>,
    pub span: Span,
}

/// One entry of a phase (`phase_entry` rule). Each starts with a keyword and
/// ends at the end of its line (or `;`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum PhaseEntry {
    /// `time_decl = { "time" ~ ident ~ unit? ~ var_attr* }`
    /// (attributes: `initial`, `final`, `duration`, `guess`, `ref`; on `time`,
    /// `guess` and `ref` are about the duration).
    Time(VarDecl),
    /// `state_decl = { "state" ~ ident ~ unit? ~ var_attr* }`
    /// (`initial`, `final`, `in`, `guess`, `ref`, `defect_ref`).
    State(VarDecl),
    /// `control_decl = { "control" ~ ident ~ unit? ~ var_attr* }`
    /// (`initial`, `final`, `in`, `guess`, `ref`, `bspline(…)` / `nodes(…)`).
    Control(VarDecl),
    /// `algebraic_decl = { "algebraic" ~ ident ~ unit? ~ var_attr* }` (`in`, `guess`, `ref`).
    Algebraic(VarDecl),
    /// `param_decl` inside a phase.
    Param(ParamDecl),
    /// `let_decl` inside a phase.
    Let(LetDecl),
    /// `der_eq = { "der" ~ ident ~ "=" ~ expr }`.
    Der(DerEq),
    /// `solve_eq = { "solve" ~ ident ~ "from" ~ arith ~ "=" ~ arith }`.
    Solve(SolveEq),
    /// `path_con = { "path" ~ constraint_body }`.
    Path(Constraint),
    /// `boundary_con = { ("initial" | "final") ~ constraint_body }`.
    Boundary(BoundaryCon),
    /// `output_decl` inside a phase.
    Output(OutputDecl),
    /// `transcription = { "transcription" ~ ident ~ "(" ~ args? ~ ")" }`.
    Transcription(Transcription),
}

/// A phase variable declaration (time, state, control, algebraic).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VarDecl {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub attrs: VarAttrs,
    pub span: Span,
}

/// The attributes of a phase variable, each at most once (`var_attr` rule).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct VarAttrs {
    /// `initial_attr = { "initial" ~ boundary_spec }`.
    pub initial: Option<BoundarySpec>,
    /// `final_attr = { "final" ~ boundary_spec }`.
    pub final_: Option<BoundarySpec>,
    /// `duration_attr = { "duration" ~ ("free"? ~ "in" ~ bounds | "free" | arith) }` (time only).
    pub duration: Option<BoundarySpec>,
    /// `bounds_attr = { "in" ~ bounds }`: bounds at every node.
    pub bounds: Option<Bounds>,
    /// `guess_attr = { "guess" ~ (csv_source | history_source | arith ~ ("to" ~ arith)?) }`.
    pub guess: Option<Guess>,
    /// `ref_attr = { "ref" ~ arith }`.
    pub reference: Option<Expr>,
    /// `ref0_attr = { "ref0" ~ arith }`.
    pub ref0: Option<Expr>,
    /// `defect_ref_attr = { "defect_ref" ~ arith }`.
    pub defect_ref: Option<Expr>,
    /// `bspline(…)` or `nodes(…)` (controls only).
    pub param: Option<ControlParam>,
}

/// `boundary_spec = { "in" ~ bounds | "free" | arith }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundarySpec {
    pub kind: BoundaryKind,
    pub span: Span,
}

/// A value at a phase end.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum BoundaryKind {
    /// A value: fixed there.
    Fixed(Expr),
    /// `in [lo, hi]`: free within the bounds.
    Range(Bounds),
    /// `free`.
    Free,
}

/// A variable's initial guess over its phase.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Guess {
    pub kind: GuessKind,
    pub span: Span,
}

/// Where an initial guess comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum GuessKind {
    /// `guess A` (constant), `guess A to B` (a straight line from t0 to tf) or
    /// `guess [A, B, C, …]` (values at equally spaced times, linear between).
    Values { from: Expr, to: Option<Expr> },
    /// `guess csv("file.csv", tcol, col)`: the column `col` against the time
    /// column `tcol`, both in their declared units, the first row at t0 and
    /// the last at tf.
    Csv {
        path: StrLit,
        tcol: Ident,
        col: Ident,
    },
    /// `guess history(study, phase.var)`: an earlier study's time history.
    History { results: Ident, series: Ident },
}

/// How a control is parameterised: `control_param = { ("bspline" | "nodes") ~ "(" ~ args? ~ ")" }`.
/// (`bspline` and `nodes` are ordinary identifiers, recognised in this position.)
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControlParam {
    pub kind: ControlParamKind,
    /// `points = 10, order = 4` / `continuity = true, rate_continuity = false`.
    pub args: Vec<Arg>,
    pub span: Span,
}

/// The control parameterisations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ControlParamKind {
    Bspline,
    Nodes,
}

/// `der x = e`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DerEq {
    pub state: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `solve alpha from lhs = rhs` (residual `lhs - rhs`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveEq {
    pub var: Ident,
    pub lhs: Expr,
    pub rhs: Expr,
    pub span: Span,
}

/// Which end of a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum BoundaryAt {
    Initial,
    Final,
}

/// `initial CONSTRAINT` / `final CONSTRAINT` inside a phase.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundaryCon {
    pub at: BoundaryAt,
    pub constraint: Constraint,
    pub span: Span,
}

/// `transcription radau(segments = 15, order = 3)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Transcription {
    /// `radau` or `gauss_lobatto` (checked later).
    pub method: Ident,
    pub args: Vec<Arg>,
    pub span: Span,
}

// ──────────────────────────────── static ──────────────────────────────────

/// `static_block = { "static" ~ ident ~ "{" ~ static_entry* ~ "}" }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticBlock {
    pub name: Ident,
    pub entries: Vec<StaticEntry>,
    pub span: Span,
}

/// An entry of a static block (`static_entry` rule).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum StaticEntry {
    /// `object_def = { ident ~ ident ~ "{" ~ settings ~ "}" }`: `wing w { … }`.
    Object(ObjectDef),
    Let(LetDecl),
    Param(ParamDecl),
    Constraint(ConstraintItem),
    Output(OutputDecl),
}

/// A `KIND NAME { key = expr … }` object definition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectDef {
    /// The object kind, e.g. `wing`.
    pub kind: Ident,
    pub name: Ident,
    pub fields: Vec<Setting>,
    pub span: Span,
}

// ───────────────────────────── components, graphs ─────────────────────────

/// `component_block = { "component" ~ ident ~ "(" ~ comp_params? ~ ")" ~ "{" ~ component_entry* ~ "}" }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComponentDef {
    pub name: Ident,
    pub params: Vec<CompParam>,
    pub entries: Vec<ComponentEntry>,
    pub span: Span,
}

/// `comp_param = { ident ~ unit? ~ ("=" ~ expr)? }`: `A [m^2]`, `t = 6 [mm]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompParam {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub default: Option<Expr>,
    pub span: Span,
}

/// An entry of a component body (`component_entry` rule).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ComponentEntry {
    /// `input_decl = { "input" ~ ident ~ unit? }`.
    Input(InputDecl),
    /// `vertex_decl = { "vertex" ~ ident ~ ":" ~ ident ~ vertex_attr* }`.
    Vertex(VertexDecl),
    /// `port_decl = { "port" ~ ident ~ ":" ~ ident ~ ("=" ~ ident)? }`.
    Port(PortDecl),
    /// `edge_decl = { "edge" ~ ident ~ ":" ~ ident ~ "->" ~ ident ~ "=" ~ expr }`.
    Edge(EdgeDecl),
    Output(OutputDecl),
    Let(LetDecl),
    Param(ParamDecl),
}

/// `input mdot [kg/s]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InputDecl {
    pub name: Ident,
    pub unit: Option<Unit>,
    pub span: Span,
}

/// `vertex wall : temperature capacitance = C initial T0 in [lo, hi]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VertexDecl {
    pub name: Ident,
    /// The domain (`temperature`, `voltage`, …), checked later.
    pub domain: Ident,
    /// `"capacitance" ~ "=" ~ arith`.
    pub capacitance: Option<Expr>,
    /// `"initial" ~ arith`.
    pub initial: Option<Expr>,
    /// `"in" ~ bounds`: bounds on the vertex value at every node.
    pub bounds: Option<Bounds>,
    pub span: Span,
}

/// `port outlet : temperature = fluid`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PortDecl {
    pub name: Ident,
    pub domain: Ident,
    /// The vertex the port is bound to, if any.
    pub vertex: Option<Ident>,
    pub span: Span,
}

/// `edge conv : wall -> fluid = h * A * (wall - fluid)` (power flowing from `from` to `to`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeDecl {
    pub name: Ident,
    pub from: Ident,
    pub to: Ident,
    pub flow: Expr,
    pub span: Span,
}

/// `graph_block = { "graph" ~ ident ~ "in" ~ ident ~ "{" ~ graph_entry* ~ "}" }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraphBlock {
    pub name: Ident,
    /// The phase the graph's dynamics join.
    pub phase: Ident,
    pub entries: Vec<GraphEntry>,
    pub span: Span,
}

/// An entry of a graph (`graph_entry` rule).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum GraphEntry {
    /// `instance = { ident ~ "=" ~ path ~ "(" ~ args? ~ ")" }`: `plate1 = cold_plate(A = A1)`.
    Instance(Instance),
    /// `connect_decl = { "connect" ~ path ~ "->" ~ path }`.
    Connect(ConnectDecl),
    /// `external_decl = { "external" ~ ident ~ ":" ~ ident ~ "=" ~ expr }`.
    External(ExternalDecl),
    /// `source_decl = { "source" ~ ident ~ ":" ~ path ~ "=" ~ expr }`.
    Source(SourceDecl),
    Let(LetDecl),
}

/// A component instance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Instance {
    pub name: Ident,
    pub component: Path,
    pub args: Vec<Arg>,
    pub span: Span,
}

/// `connect a.out -> b.in`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConnectDecl {
    pub from: Path,
    pub to: Path,
    pub span: Span,
}

/// `external ambient : temperature = e`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExternalDecl {
    pub name: Ident,
    pub domain: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `source Q_gen : gen.wall = e` (a power source into a vertex).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SourceDecl {
    pub name: Ident,
    pub target: Path,
    pub value: Expr,
    pub span: Span,
}

// ─────────────────────────────── span access ──────────────────────────────

impl Item {
    /// The span of the whole item.
    pub fn span(&self) -> Span {
        match self {
            Item::Model(x) => x.span,
            Item::Import(x) => x.span,
            Item::Const(x) => x.span,
            Item::Param(x) => x.span,
            Item::Design(x) => x.span,
            Item::Let(x) => x.span,
            Item::Fn(x) => x.span,
            Item::Partial(x) => x.span,
            Item::Table(x) => x.span,
            Item::Solver(x) => x.span,
            Item::Phase(x) => x.span,
            Item::Static(x) => x.span,
            Item::Component(x) => x.span,
            Item::Graph(x) => x.span,
            Item::Link(x) => x.span,
            Item::Objective(x) => x.span,
            Item::Constraint(x) => x.span,
            Item::Results(x) => x.span,
            Item::Study(x) => x.span,
            Item::Needs(x) => x.span,
        }
    }
}

impl PhaseEntry {
    /// The span of the whole entry.
    pub fn span(&self) -> Span {
        match self {
            PhaseEntry::Time(x)
            | PhaseEntry::State(x)
            | PhaseEntry::Control(x)
            | PhaseEntry::Algebraic(x) => x.span,
            PhaseEntry::Param(x) => x.span,
            PhaseEntry::Let(x) => x.span,
            PhaseEntry::Der(x) => x.span,
            PhaseEntry::Solve(x) => x.span,
            PhaseEntry::Path(x) => x.span,
            PhaseEntry::Boundary(x) => x.span,
            PhaseEntry::Output(x) => x.span,
            PhaseEntry::Transcription(x) => x.span,
        }
    }
}

impl StaticEntry {
    /// The span of the whole entry.
    pub fn span(&self) -> Span {
        match self {
            StaticEntry::Object(x) => x.span,
            StaticEntry::Let(x) => x.span,
            StaticEntry::Param(x) => x.span,
            StaticEntry::Constraint(x) => x.span,
            StaticEntry::Output(x) => x.span,
        }
    }
}

impl ComponentEntry {
    /// The span of the whole entry.
    pub fn span(&self) -> Span {
        match self {
            ComponentEntry::Input(x) => x.span,
            ComponentEntry::Vertex(x) => x.span,
            ComponentEntry::Port(x) => x.span,
            ComponentEntry::Edge(x) => x.span,
            ComponentEntry::Output(x) => x.span,
            ComponentEntry::Let(x) => x.span,
            ComponentEntry::Param(x) => x.span,
        }
    }
}

impl GraphEntry {
    /// The span of the whole entry.
    pub fn span(&self) -> Span {
        match self {
            GraphEntry::Instance(x) => x.span,
            GraphEntry::Connect(x) => x.span,
            GraphEntry::External(x) => x.span,
            GraphEntry::Source(x) => x.span,
            GraphEntry::Let(x) => x.span,
        }
    }
}
