//! Optimal control (`mdl::ocp`): Gauss nodes and collocation matrices, phase grids,
//! control parameterisations, convergence of the collocation, the transcription on
//! hand-built IR, and benchmarks B1 (brachistochrone) and B2 (minimum time to climb)
//! solved from their model files.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

mod bench;
mod brachistochrone;
mod controls;
mod convergence;
mod dimensionless;
mod grid;
mod guess;
mod mesh;
mod min_time_climb;
mod nodes;
mod scaling;
mod transcription;
