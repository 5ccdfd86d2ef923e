//! PTMS components and graphs, and static blocks, as checked plain data.
//!
//! `semantic` resolves the names and checks the units of these blocks, and
//! lowers every graph into its phase: the instances' vertices become phase
//! states (capacitance non-zero) or algebraic variables (capacitance 0), their
//! rates and residuals assembled as `C x' = -M̄ P + D Pᵉ` (paper eqs. 24–29,
//! [`crate::ptms::assemble`]). The evaluation of static blocks (wing, VLM) is a
//! later stage. A component's expressions are in
//! [`VarRef::Arg`](super::VarRef::Arg) leaves that index
//! [`Component::symbols`]; a graph's expressions are in the leaves of its phase.

use super::ExprId;
use crate::diagnostics::Span;
use serde::Serialize;

/// What a component symbol is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SymbolKind {
    Param,
    Input,
    /// A vertex's value (its energy-state variable: a temperature, a voltage, ...).
    Vertex,
    /// The value at an unbound port (the upstream vertex it is connected to).
    Port,
}

/// One leaf of a component's expressions.
#[derive(Clone, Debug, Serialize)]
pub struct ComponentSymbol {
    pub name: String,
    pub kind: SymbolKind,
    /// SI unit (display form of the dimension).
    pub unit: String,
    /// Default value of a parameter (in the component's own leaves).
    pub default: Option<ExprId>,
}

#[derive(Clone, Debug, Serialize)]
pub struct VertexDef {
    pub name: String,
    /// Domain name (`temperature`, `voltage`, ...).
    pub domain: String,
    /// Index into `Component::symbols`.
    pub symbol: usize,
    /// `None` when not given; a constant 0 makes the vertex algebraic.
    pub capacitance: Option<ExprId>,
    pub initial: Option<ExprId>,
    pub bounds: Option<(f64, f64)>,
    #[serde(skip)]
    pub span: Span,
}

#[derive(Clone, Debug, Serialize)]
pub struct PortDef {
    pub name: String,
    pub domain: String,
    /// The vertex (index into `Component::vertices`) the port is bound to.
    pub vertex: Option<usize>,
    /// Index into `Component::symbols` for an unbound port.
    pub symbol: Option<usize>,
    #[serde(skip)]
    pub span: Span,
}

/// An edge carries the power `flow` from `from` to `to` (vertex or port names).
#[derive(Clone, Debug, Serialize)]
pub struct EdgeDef {
    pub name: String,
    pub from: String,
    pub to: String,
    pub flow: ExprId,
    /// The flow expression as written.
    pub flow_text: String,
    #[serde(skip)]
    pub span: Span,
}

#[derive(Clone, Debug, Serialize)]
pub struct Component {
    pub name: String,
    pub symbols: Vec<ComponentSymbol>,
    pub vertices: Vec<VertexDef>,
    pub ports: Vec<PortDef>,
    pub edges: Vec<EdgeDef>,
    pub outputs: Vec<(String, ExprId)>,
    #[serde(skip)]
    pub span: Span,
}

#[derive(Clone, Debug, Serialize)]
pub struct InstanceDef {
    pub name: String,
    /// Index into `Model::components`.
    pub component: usize,
    /// Parameter and input values by symbol index, in the graph phase's leaves.
    pub args: Vec<(usize, ExprId)>,
    #[serde(skip)]
    pub span: Span,
}

/// `connect from.port -> to.port` (instance and port indices; connections with
/// an external vertex are in [`GraphDef::external_connections`]).
#[derive(Clone, Debug, Serialize)]
pub struct Connection {
    pub from: (usize, usize),
    pub to: (usize, usize),
    #[serde(skip)]
    pub span: Span,
}

#[derive(Clone, Debug, Serialize)]
pub struct ExternalDef {
    pub name: String,
    pub domain: String,
    pub value: ExprId,
}

/// A power source into `vertex` of `instance`.
#[derive(Clone, Debug, Serialize)]
pub struct SourceDef {
    pub name: String,
    pub instance: usize,
    pub vertex: usize,
    pub value: ExprId,
}

#[derive(Clone, Debug, Serialize)]
pub struct GraphDef {
    pub name: String,
    /// Index into `Model::phases`.
    pub phase: usize,
    pub instances: Vec<InstanceDef>,
    pub connections: Vec<Connection>,
    pub externals: Vec<ExternalDef>,
    pub sources: Vec<SourceDef>,
    /// `connect EXTERNAL -> inst.port` (or the reverse): external index, (instance, port).
    pub external_connections: Vec<(usize, (usize, usize))>,
    /// The assembled graph, its expressions in the phase's leaves: vertices
    /// named `inst.vertex` (externals by their own name), edges `inst.edge`.
    pub ptms: Option<super::ptms_graph::PtmsGraph>,
    /// The source text of each edge's power flow, in the order of `ptms.edges`.
    pub flow_text: Vec<String>,
    /// The phase states and algebraic variables the graph adds, in the order of
    /// its dynamic and algebraic vertices; appended after the phase's own.
    pub states: Vec<super::State>,
    pub algebraics: Vec<super::Algebraic>,
    /// Every instance output (`inst.name`), appended to the phase outputs.
    pub outputs: Vec<super::Output>,
    #[serde(skip)]
    pub span: Span,
}

/// A static block: its object names, its outputs (expressions of design variables and of
/// the synthetic primitive variables, see [`super::statics`]) and what must be evaluated
/// outside the expressions.
#[derive(Clone, Debug, Serialize)]
pub struct StaticBlock {
    pub name: String,
    /// `(kind, name)` of each object definition (`("wing", "w")`).
    pub objects: Vec<(String, String)>,
    pub outputs: Vec<String>,
    /// The outputs as expressions (same order as `outputs`).
    pub output_exprs: Vec<super::Output>,
    pub eval: super::statics::StaticEval,
    /// The block's name where it is declared.
    #[serde(skip)]
    pub name_span: Span,
    #[serde(skip)]
    pub span: Span,
}
