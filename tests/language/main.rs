//! The language front end: parsing (`mdl::syntax`) with its syntax errors and a fuzzer,
//! checking and lowering (`mdl::semantic`) of items, expressions and the benchmark models,
//! and the broken-model corpus. Rendered diagnostics are insta snapshots in `snapshots/`.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

#[path = "../common/mod.rs"]
mod common;

mod broken_corpus;
mod deep_nesting;
mod input_text;
mod semantic_items;
mod semantic_lowering;
mod semantic_models;
mod size_limits;
mod syntax_errors;
mod syntax_fuzz;
mod syntax_parse;
