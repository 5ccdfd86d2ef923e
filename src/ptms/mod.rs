//! Graph data of power and thermal management systems (vertices, edges, incidence matrices),
//! their assembly into `C x' = −M̄ P + D Pᵉ` (paper eqs. 24–29, after the graph-based
//! framework of Aksland & Alleyne), energy bookkeeping, drawings, and the Explorer PTMS.
//!
//! - [`graph`]: [`PtmsGraph`] with validating builder methods.
//! - [`incidence`]: `M`, `M̄`, `M_ext`, `D` as named dense matrices.
//! - [`assemble`]: IR rate and residual expressions.
//! - [`energy`]: the power balance of the assembled equations at a point.
//! - [`compile`]: PTMS expressions through the `ad` tape, leaves mapped to inputs.
//! - [`dot`]: Graphviz DOT text and a stand-alone SVG drawing.
//! - [`explorer`]: the Explorer HALE aircraft's PTMS (spec section 4).
//! - [`listing`]: what `mdl graph` prints for a model's lowered graph, and its energy check.

pub mod assemble;
pub mod compile;
pub mod dot;
pub mod energy;
pub mod explorer;
pub mod graph;
pub mod incidence;
pub mod listing;

pub use assemble::{assemble, Assembled};
pub use compile::{compile_exprs, CompileError, LeafCompiled};
pub use energy::{EnergyBalance, EnergyBook};
pub use graph::{
    Domain, Edge, EdgeId, GraphError, GraphWarning, PtmsGraph, Sink, Source, Vertex, VertexId,
    VertexKind,
};
pub use incidence::{Incidence, NamedMatrix};
