//! Integrators (`mdl::sim`): Dormand–Prince 5(4) and Radau IIA(5) against closed forms,
//! their order of accuracy, stiff problems and errors.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

mod rk45;
mod stiff;
