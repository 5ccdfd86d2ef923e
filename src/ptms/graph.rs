//! The PTMS graph as plain data: vertices holding energy states, edges carrying power
//! flows, sources and sinks of external power. This is the graph-based modelling framework
//! of Aksland, Alleyne et al. (power flow from the tail vertex of an edge to its head;
//! `C x' = −M̄ P + D Pᵉ`), as summarised in the paper's eqs. 24–29.
//!
//! Everything here is data plus validation; the expressions (capacitances, vertex values,
//! power flows) are [`ExprId`]s into the caller's [`ExprArena`], so the graph can be
//! assembled into the IR ([`crate::ptms::assemble`]) and differentiated by `ad`.

use crate::ir::{BinOp, ExprArena, ExprId, ExprNode};
use serde::Serialize;
use std::collections::HashMap;
use std::fmt;
use thiserror::Error;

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

/// Invalid graph input. The messages name the offending items; the checker attaches spans.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum GraphError {
    #[error("`{name}` is defined twice in this graph (names of vertices, edges, sources and sinks must be unique)")]
    Duplicate { name: String },
    #[error("{what} `{item}` refers to vertex `{vertex}`, which is not defined in this graph")]
    UnknownVertex {
        what: &'static str,
        item: String,
        vertex: String,
    },
    #[error("edge `{edge}` goes from vertex `{vertex}` to itself; a power flow needs two different vertices")]
    SelfLoop { edge: String, vertex: String },
    #[error("edge `{edge}` joins two external vertices (`{tail}`, `{head}`); it cannot change anything in the system")]
    ExternalToExternal {
        edge: String,
        tail: String,
        head: String,
    },
    #[error("{what} `{item}` acts on external vertex `{vertex}`, whose value is given; it would have no effect")]
    OnExternal {
        what: &'static str,
        item: String,
        vertex: String,
    },
    #[error("name must not be empty")]
    EmptyName,
}

/// A non-fatal remark about a graph.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GraphWarning {
    /// No edge, source or sink touches the vertex: its value never changes (dynamic) or is
    /// undetermined (algebraic).
    Isolated { vertex: String },
}

impl fmt::Display for GraphWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GraphWarning::Isolated { vertex } => {
                write!(
                    f,
                    "vertex `{vertex}` is not touched by any edge, source or sink"
                )
            }
        }
    }
}

/// A PTMS graph. Build it with the `add_*` methods, which validate as they go.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PtmsGraph {
    pub vertices: Vec<Vertex>,
    pub edges: Vec<Edge>,
    pub sources: Vec<Source>,
    pub sinks: Vec<Sink>,
    #[serde(skip)]
    names: HashMap<String, Item>,
}

/// What a name refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Item {
    Vertex(usize),
    Other,
}

impl PtmsGraph {
    pub fn new() -> Self {
        Self::default()
    }

    fn claim(&mut self, name: &str, item: Item) -> Result<(), GraphError> {
        if name.is_empty() {
            return Err(GraphError::EmptyName);
        }
        if self.names.contains_key(name) {
            return Err(GraphError::Duplicate {
                name: name.to_string(),
            });
        }
        self.names.insert(name.to_string(), item);
        Ok(())
    }

    fn push_vertex(&mut self, v: Vertex) -> Result<VertexId, GraphError> {
        let id = self.vertices.len();
        self.claim(&v.name, Item::Vertex(id))?;
        self.vertices.push(v);
        Ok(VertexId(id))
    }

    /// Adds a vertex with capacitance `capacitance` and value `value`. A capacitance that
    /// is the constant 0 in `arena` makes the vertex algebraic, anything else dynamic.
    pub fn add_vertex(
        &mut self,
        arena: &ExprArena,
        name: &str,
        domain: Domain,
        capacitance: ExprId,
        value: ExprId,
    ) -> Result<VertexId, GraphError> {
        let kind = match arena.nodes().get(capacitance.0 as usize) {
            Some(ExprNode::Const(c)) if *c == 0.0 => VertexKind::Algebraic,
            _ => VertexKind::Dynamic,
        };
        self.push_vertex(Vertex {
            name: name.to_string(),
            domain,
            capacitance,
            kind,
            value,
        })
    }

    /// Adds an algebraic vertex (capacitance the constant 0, pushed into `arena`).
    pub fn add_algebraic(
        &mut self,
        arena: &mut ExprArena,
        name: &str,
        domain: Domain,
        value: ExprId,
    ) -> Result<VertexId, GraphError> {
        let capacitance = arena.constant(0.0);
        self.push_vertex(Vertex {
            name: name.to_string(),
            domain,
            capacitance,
            kind: VertexKind::Algebraic,
            value,
        })
    }

    /// Adds an external vertex with the given value (capacitance recorded as 0).
    pub fn add_external(
        &mut self,
        arena: &mut ExprArena,
        name: &str,
        domain: Domain,
        value: ExprId,
    ) -> Result<VertexId, GraphError> {
        let capacitance = arena.constant(0.0);
        self.push_vertex(Vertex {
            name: name.to_string(),
            domain,
            capacitance,
            kind: VertexKind::External { value },
            value,
        })
    }

    /// The vertex called `name`.
    pub fn vertex_id(&self, name: &str) -> Option<VertexId> {
        match self.names.get(name) {
            Some(Item::Vertex(i)) => Some(VertexId(*i)),
            _ => None,
        }
    }

    pub fn vertex(&self, id: VertexId) -> &Vertex {
        &self.vertices[id.0]
    }

    fn lookup(&self, what: &'static str, item: &str, vertex: &str) -> Result<VertexId, GraphError> {
        self.vertex_id(vertex)
            .ok_or_else(|| GraphError::UnknownVertex {
                what,
                item: item.to_string(),
                vertex: vertex.to_string(),
            })
    }

    /// Adds edge `name` carrying power `flow` from vertex `tail` to vertex `head` (by name).
    pub fn add_edge(
        &mut self,
        name: &str,
        tail: &str,
        head: &str,
        flow: ExprId,
    ) -> Result<EdgeId, GraphError> {
        let t = self.lookup("edge", name, tail)?;
        let h = self.lookup("edge", name, head)?;
        if t == h {
            return Err(GraphError::SelfLoop {
                edge: name.to_string(),
                vertex: tail.to_string(),
            });
        }
        if self.vertex(t).is_external() && self.vertex(h).is_external() {
            return Err(GraphError::ExternalToExternal {
                edge: name.to_string(),
                tail: tail.to_string(),
                head: head.to_string(),
            });
        }
        self.claim(name, Item::Other)?;
        self.edges.push(Edge {
            name: name.to_string(),
            tail: t,
            head: h,
            flow,
        });
        Ok(EdgeId(self.edges.len() - 1))
    }

    /// A conduction / convection edge: `flow = conductance · (x_tail − x_head)`.
    pub fn add_conductance(
        &mut self,
        arena: &mut ExprArena,
        name: &str,
        tail: &str,
        head: &str,
        conductance: ExprId,
    ) -> Result<EdgeId, GraphError> {
        let t = self.lookup("edge", name, tail)?;
        let h = self.lookup("edge", name, head)?;
        let diff = arena.binary(BinOp::Sub, self.vertex(t).value, self.vertex(h).value);
        let flow = arena.binary(BinOp::Mul, conductance, diff);
        self.add_edge(name, tail, head, flow)
    }

    /// An advection edge: the fluid leaving `tail` carries `flow = (ṁ c_p) · x_tail` (the
    /// enthalpy flow at the upstream vertex's temperature, relative to 0 K).
    pub fn add_advection(
        &mut self,
        arena: &mut ExprArena,
        name: &str,
        tail: &str,
        head: &str,
        mdot_cp: ExprId,
    ) -> Result<EdgeId, GraphError> {
        let t = self.lookup("edge", name, tail)?;
        let flow = arena.binary(BinOp::Mul, mdot_cp, self.vertex(t).value);
        self.add_edge(name, tail, head, flow)
    }

    /// Adds source `name`: power `power` entering the system at `vertex`.
    pub fn add_source(
        &mut self,
        name: &str,
        vertex: &str,
        power: ExprId,
    ) -> Result<(), GraphError> {
        let v = self.lookup("source", name, vertex)?;
        if self.vertex(v).is_external() {
            return Err(GraphError::OnExternal {
                what: "source",
                item: name.to_string(),
                vertex: vertex.to_string(),
            });
        }
        self.claim(name, Item::Other)?;
        self.sources.push(Source {
            name: name.to_string(),
            vertex: v,
            power,
        });
        Ok(())
    }

    /// Adds sink `name`: power `power` leaving the system from `vertex`.
    pub fn add_sink(&mut self, name: &str, vertex: &str, power: ExprId) -> Result<(), GraphError> {
        let v = self.lookup("sink", name, vertex)?;
        if self.vertex(v).is_external() {
            return Err(GraphError::OnExternal {
                what: "sink",
                item: name.to_string(),
                vertex: vertex.to_string(),
            });
        }
        self.claim(name, Item::Other)?;
        self.sinks.push(Sink {
            name: name.to_string(),
            vertex: v,
            power,
        });
        Ok(())
    }

    /// Remarks that do not stop assembly: vertices nothing touches.
    pub fn warnings(&self) -> Vec<GraphWarning> {
        let mut touched = vec![false; self.vertices.len()];
        for e in &self.edges {
            touched[e.tail.0] = true;
            touched[e.head.0] = true;
        }
        for s in &self.sources {
            touched[s.vertex.0] = true;
        }
        for s in &self.sinks {
            touched[s.vertex.0] = true;
        }
        self.vertices
            .iter()
            .zip(touched)
            .filter(|(_, t)| !t)
            .map(|(v, _)| GraphWarning::Isolated {
                vertex: v.name.clone(),
            })
            .collect()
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
