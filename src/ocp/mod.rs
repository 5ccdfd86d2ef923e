//! Phases, collocation nodes and matrices, control parameterisation, transcription to an NLP.

pub mod collocation;
pub mod consistent;
pub mod controls;
pub mod external;
pub mod grid;
pub mod mesh;
pub mod node_fn;
pub mod solution;
pub mod structured;
pub mod transcribe;
