//! The PTMS graph as plain data: vertices holding energy states, edges carrying power
//! flows, sources and sinks of external power. This is the graph-based modelling framework
//! of Aksland, Alleyne et al. (power flow from the tail vertex of an edge to its head;
//! `C x' = −M̄ P + D Pᵉ`), as summarised in the paper's eqs. 24–29.
//!
//! The types live in `ir` because a lowered model holds its assembled graph
//! ([`super::GraphDef::ptms`]); the validating builder (`add_*`), the assembly and
//! everything computed from a graph are in [`crate::ptms`], which builds on these types.
//! The expressions (capacitances, vertex values, power flows) are [`ExprId`]s into the
//! model's [`ExprArena`](super::ExprArena).

use super::ExprId;
use serde::Serialize;
use std::collections::HashMap;
use std::fmt;

/// Physical domain of a vertex's value; decides its SI unit and its colour in drawings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Domain {
    Temperature,
    Voltage,
    Current,
    AngularVelocity,
    Torque,
    Soc,
    Energy,
    Power,
    Pressure,
    MassFlow,
}

impl Domain {
    /// The scaling reference of a vertex of this domain (SI): the magnitude
    /// the optimiser sees as 1. A state's collocation defects use the same
    /// reference; an algebraic vertex's power balance is scaled by
    /// [`Domain::BALANCE_REF`].
    pub fn reference(self) -> f64 {
        match self {
            Domain::Temperature => 100.0,
            Domain::Voltage => 100.0,
            Domain::Current => 100.0,
            Domain::AngularVelocity => 100.0,
            Domain::Torque => 10.0,
            Domain::Soc => 1.0,
            Domain::Energy => 1e6,
            Domain::Power => 1e4,
            Domain::Pressure => 1e5,
            Domain::MassFlow => 0.1,
        }
    }

    /// Scale of a vertex power balance (W): the powers of an aircraft PTMS are
    /// kilowatts to tens of kilowatts (coolant advection `mdot c_p theta`
    /// terms reach 1e5 W, but they largely cancel).
    pub const BALANCE_REF: f64 = 1e4;

    /// Every domain, in the order of the language reference.
    pub const ALL: [Domain; 10] = [
        Domain::Temperature,
        Domain::Voltage,
        Domain::Current,
        Domain::AngularVelocity,
        Domain::Torque,
        Domain::Soc,
        Domain::Energy,
        Domain::Power,
        Domain::Pressure,
        Domain::MassFlow,
    ];

    /// SI unit of the vertex value (`1` for the dimensionless state of charge).
    pub fn unit(self) -> &'static str {
        match self {
            Domain::Temperature => "K",
            Domain::Voltage => "V",
            Domain::Current => "A",
            Domain::AngularVelocity => "rad/s",
            Domain::Torque => "N*m",
            Domain::Soc => "1",
            Domain::Energy => "J",
            Domain::Power => "W",
            Domain::Pressure => "Pa",
            Domain::MassFlow => "kg/s",
        }
    }

    /// The language keyword (`temperature`, `angular_velocity`, ...).
    pub fn keyword(self) -> &'static str {
        match self {
            Domain::Temperature => "temperature",
            Domain::Voltage => "voltage",
            Domain::Current => "current",
            Domain::AngularVelocity => "angular_velocity",
            Domain::Torque => "torque",
            Domain::Soc => "soc",
            Domain::Energy => "energy",
            Domain::Power => "power",
            Domain::Pressure => "pressure",
            Domain::MassFlow => "mass_flow",
        }
    }

    /// The domain named by a language keyword, if any.
    pub fn from_keyword(word: &str) -> Option<Domain> {
        Self::ALL.into_iter().find(|d| d.keyword() == word)
    }
}

impl fmt::Display for Domain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.keyword())
    }
}

/// Index of a vertex in [`PtmsGraph::vertices`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct VertexId(pub usize);

/// Index of an edge in [`PtmsGraph::edges`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct EdgeId(pub usize);

/// How a vertex's value is determined.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum VertexKind {
    /// A state: `C x' = Σ power in − Σ power out`.
    Dynamic,
    /// Capacitance zero: the power balance `0 = Σ in − Σ out` is a residual that fixes the value.
    Algebraic,
    /// Value given from outside the system (ambient air, a shaft held at constant speed);
    /// power flowing into it leaves the system.
    External { value: ExprId },
}

/// A vertex: one energy-storage (or quasi-static) node.
///
/// `capacitance` is `dE/dx` of the vertex's stored energy `E(x)`, so that `C x'` is a power
/// (W): `m c_p` for a temperature, `3600 Q V_oc(SOC)` for a state of charge, `C_el V` for a
/// voltage on a capacitor. It may depend on any leaf (including the vertex's own value).
#[derive(Clone, Debug, Serialize)]
pub struct Vertex {
    pub name: String,
    pub domain: Domain,
    pub capacitance: ExprId,
    pub kind: VertexKind,
    /// The vertex value as an IR expression: a leaf the caller assigned (a state, an
    /// algebraic variable) or, for external vertices, the given value.
    pub value: ExprId,
}

impl Vertex {
    pub fn is_external(&self) -> bool {
        matches!(self.kind, VertexKind::External { .. })
    }
}

/// A power flow `flow` (W) from `tail` to `head`: the tail loses it, the head gains it.
#[derive(Clone, Debug, Serialize)]
pub struct Edge {
    pub name: String,
    pub tail: VertexId,
    pub head: VertexId,
    pub flow: ExprId,
}

/// External power (W) entering the system at `vertex` (a heat load, an engine's power).
#[derive(Clone, Debug, Serialize)]
pub struct Source {
    pub name: String,
    pub vertex: VertexId,
    pub power: ExprId,
}

/// Power (W) leaving the system from `vertex` (battery heat, wake power).
#[derive(Clone, Debug, Serialize)]
pub struct Sink {
    pub name: String,
    pub vertex: VertexId,
    pub power: ExprId,
}

/// A PTMS graph. Build it with the `add_*` methods of [`crate::ptms::graph`], which
/// validate as they go.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PtmsGraph {
    pub vertices: Vec<Vertex>,
    pub edges: Vec<Edge>,
    pub sources: Vec<Source>,
    pub sinks: Vec<Sink>,
    /// Every name in the graph and what it refers to (names are unique across vertices,
    /// edges, sources and sinks).
    #[serde(skip)]
    pub(crate) names: HashMap<String, NameOf>,
}

/// What a name of a graph refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NameOf {
    Vertex(usize),
    Other,
}

impl PtmsGraph {
    pub fn new() -> Self {
        Self::default()
    }

    /// The vertex called `name`.
    pub fn vertex_id(&self, name: &str) -> Option<VertexId> {
        match self.names.get(name) {
            Some(NameOf::Vertex(i)) => Some(VertexId(*i)),
            _ => None,
        }
    }

    pub fn vertex(&self, id: VertexId) -> &Vertex {
        &self.vertices[id.0]
    }

    /// Ids of the vertices of one kind class, in vertex order.
    pub fn dynamic_vertices(&self) -> Vec<VertexId> {
        self.ids_where(|v| v.kind == VertexKind::Dynamic)
    }
    pub fn algebraic_vertices(&self) -> Vec<VertexId> {
        self.ids_where(|v| v.kind == VertexKind::Algebraic)
    }
    pub fn external_vertices(&self) -> Vec<VertexId> {
        self.ids_where(|v| v.is_external())
    }
    /// Dynamic and algebraic vertices in vertex order: the rows of M̄ and D.
    pub fn internal_vertices(&self) -> Vec<VertexId> {
        self.ids_where(|v| !v.is_external())
    }

    fn ids_where(&self, f: impl Fn(&Vertex) -> bool) -> Vec<VertexId> {
        (0..self.vertices.len())
            .filter(|&i| f(&self.vertices[i]))
            .map(VertexId)
            .collect()
    }
}
