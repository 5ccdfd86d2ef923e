//! What a solve leaves behind, as data: the solution file (`solution.json`:
//! status, design, phase histories, constraint activity, the variables and
//! multipliers for a restart), the time-series table, the comparison of a
//! re-integration with the collocation, the atomic writing and reading of
//! these files, and the writing of a result folder as a whole.
//!
//! `report` (plots, markdown) and `driver` (which fills these types from a
//! solve) both build on this module; it imports only the data types of the
//! stages before it (`ocp::solution`, `solve::Status`).

pub mod dir;
pub mod file;
pub mod io;
pub mod simulation;
mod status;

/// The time histories a solution holds (read back from the transcription by `ocp`).
pub use crate::ocp::mesh::{PhaseError, SegmentError};
pub use crate::ocp::solution::{PhaseHistory, Series};
pub use dir::{write_synced, DirError, ResultDir};
pub use file::{
    ConstraintReport, Multipliers, PhaseSummary, RefineOutcome, RefinePass, Refinement,
    SolutionFile, Timings, ValueUnit, VALUES_IN_SI,
};
pub use io::{read_init, read_solution, timeseries_csv, write_atomic, write_solution, ReadError};
pub use simulation::{PhaseSimulation, SimReport};
