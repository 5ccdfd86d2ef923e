//! Interpolation (`mdl::interp`): 1-D and 2-D tables, B-spline bases, atmospheres, CSV
//! loading, and property tests of their derivatives.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

mod atmosphere;
mod bspline;
mod csv_data;
mod props;
mod table1;
mod table2;
