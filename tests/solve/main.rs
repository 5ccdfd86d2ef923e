//! The SQP (`mdl::solve`, `support::sqp()` settings) and, in `hs.rs` and `ipm.rs`, the
//! interior-point method on problems with known solutions: Hock–Schittkowski
//! problems, both line searches, infeasible problems, warm starts, a hanging chain and a
//! brachistochrone NLP. Test problems are written once in [`support`], generic over the
//! number type.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

mod support;

mod brachistochrone;
mod chain;
mod hs;
mod infeasible;
mod ipm;
mod line_search;
mod warm;
