//! Interpolation (`mdl::interp`): 1-D and 2-D tables, B-spline bases, atmospheres, CSV
//! loading, and property tests of their derivatives.

mod atmosphere;
mod bspline;
mod csv_data;
mod props;
mod table1;
mod table2;
