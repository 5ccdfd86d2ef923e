//! # mdl
//!
//! A modelling language and optimiser for the coupled design of an aircraft's
//! shape, its mission trajectory and its power and thermal management system,
//! with every derivative exact (forward-mode dual numbers from `num-dual`).
//!
//! The pipeline, one module per stage (imports flow one way):
//! `syntax` (pest → AST) → `semantic` (names, units, lowering) → `ir` (the
//! checked model) → `ad` (expression DAG, tape, sparse Jacobians and Hessians)
//! → `ocp` (collocation) → `solve` (SQP with clarabel QPs) → `sim`,
//! `results` (the solution file as data) → `report` (plots, markdown).
//! `driver` ties the stages together; `app` holds the commands that `api`
//! (the embedding interface) and `cli` (the `mdl` command) share.

// Lints whose advice the crate declines, each for a reason:
// - index loops over parallel arrays read like the formulas they implement;
// - `!(a >= b)` is how a NaN is rejected along with the out-of-range values;
// - dual-number arithmetic has `+` in its `Mul` (the product rule) and `*`
//   in its `Div`;
// - the AST's and the NLP blocks' enums keep their largest variant inline:
//   they are built once per model, not moved in hot loops.
#![allow(
    clippy::needless_range_loop,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::suspicious_arithmetic_impl,
    clippy::large_enum_variant
)]

pub mod ad;
pub mod aero;
pub mod api;
pub mod app;
pub mod cli;
pub mod diagnostics;
pub mod driver;
pub mod interp;
pub mod ir;
pub mod ocp;
pub mod ptms;
pub mod report;
pub mod results;
pub mod semantic;
pub mod sim;
pub mod solve;
pub mod syntax;

/// The README's Rust examples, compiled and run with the doctests (its other
/// examples are run by `tests/cli/docs_examples.rs`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
