//! Graphs of power and thermal management systems (built on the plain data of
//! [`crate::ir::ptms_graph`]: vertices, edges, sources, sinks), their incidence matrices,
//! their assembly into `C x' = −M̄ P + D Pᵉ` (paper eqs. 24–29, after the graph-based
//! framework of Aksland & Alleyne), energy bookkeeping, drawings, and the Explorer PTMS.
//!
//! - [`graph`]: the validating builder methods of [`PtmsGraph`].
//! - [`incidence`]: `M`, `M̄`, `M_ext`, `D` as named dense matrices.
//! - [`assemble`]: IR rate and residual expressions.
//! - [`energy`]: the power balance of the assembled equations at a point.
//! - [`dot`]: Graphviz DOT text and a stand-alone SVG drawing.
//! - [`explorer`]: the Explorer HALE aircraft's PTMS (spec section 4).
//! - [`listing`]: what `mdl graph` prints for a model's lowered graph, and its energy check.

pub mod assemble;
pub mod dot;
pub mod energy;
pub mod explorer;
pub mod graph;
pub mod incidence;
pub mod listing;

pub use assemble::{assemble, Assembled};
pub use energy::{EnergyBalance, EnergyBook, EnergyError};
pub use graph::{
    Domain, Edge, EdgeId, GraphError, GraphWarning, PtmsGraph, Sink, Source, Vertex, VertexId,
    VertexKind,
};
pub use incidence::{Incidence, NamedMatrix};
