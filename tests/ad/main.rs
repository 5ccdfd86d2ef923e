//! The expression engine (`mdl::ad`): graph building and folding, tapes, every elementary
//! operation, coloured sparse Jacobians and exact Hessians, property tests over random
//! expression trees, and benchmark B3 (the B2 right-hand side by hand and from the model
//! file). Random functions and the B2 model written in Rust are in [`support`].

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

#[path = "../common/mod.rs"]
mod common;
mod support;

mod b2;
mod graph;
mod hessian;
mod jacobian;
mod model_b2_rhs;
mod ops;
mod properties;
