//! Building a PTMS graph ([`PtmsGraph`], plain data in [`crate::ir::ptms_graph`]): the
//! `add_*` methods validate as they go (unique names, known vertices, no self-loops, nothing
//! acting on an external vertex alone), and [`PtmsGraph::warnings`] lists what does not stop
//! assembly. The graph is then assembled into the IR ([`crate::ptms::assemble`]).

use crate::ir::ptms_graph::NameOf as Item;
pub use crate::ir::ptms_graph::{
    Domain, Edge, EdgeId, PtmsGraph, Sink, Source, Vertex, VertexId, VertexKind,
};
use crate::ir::{BinOp, ExprArena, ExprId, ExprNode};
use std::fmt;
use thiserror::Error;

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

impl PtmsGraph {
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
        let vertex = self.boundary_vertex("source", name, vertex)?;
        self.sources.push(Source {
            name: name.to_string(),
            vertex,
            power,
        });
        Ok(())
    }

    /// Adds sink `name`: power `power` leaving the system from `vertex`.
    pub fn add_sink(&mut self, name: &str, vertex: &str, power: ExprId) -> Result<(), GraphError> {
        let vertex = self.boundary_vertex("sink", name, vertex)?;
        self.sinks.push(Sink {
            name: name.to_string(),
            vertex,
            power,
        });
        Ok(())
    }

    /// The vertex `vertex` of a source or sink (`what`) named `name`: it must exist and
    /// not be external (an external vertex exchanges power through its edges), and the
    /// name must be free.
    fn boundary_vertex(
        &mut self,
        what: &'static str,
        name: &str,
        vertex: &str,
    ) -> Result<VertexId, GraphError> {
        let v = self.lookup(what, name, vertex)?;
        if self.vertex(v).is_external() {
            return Err(GraphError::OnExternal {
                what,
                item: name.to_string(),
                vertex: vertex.to_string(),
            });
        }
        self.claim(name, Item::Other)?;
        Ok(v)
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
}
