//! The application layer: what the `mdl` command and the embedding API
//! share. Each command is one function here over the library's stages
//! (load, check derivatives, solve and write, run a sequence, simulate,
//! sweep, draw graphs, summarise); `cli` only parses arguments and prints,
//! `api` wraps these for embedding. Errors are [`AppError`], which keeps
//! the diagnostics of a file that fails its checks.

pub mod derivs;
mod error;
pub mod functions;
pub mod graph;
mod load;
pub mod sequence;
pub mod simulate;
pub mod solve;
pub mod summary;
pub mod sweep;
pub mod trade;

pub use derivs::{
    check_derivatives, is_library_file, is_sequence_file, study_results, CheckPoint, Declared,
    DerivEntry, DerivOptions, DerivReport, Difference, Failure, FailureKind, Verdict,
};
pub use error::{AppError, LoadError};
pub use functions::{compile, set_param, CompiledFunction};
pub use load::{load_file, load_file_with, load_model, load_sequence, load_str, Loaded};
pub use sequence::{run_sequence, Progress, RunOptions, SequenceOutcome};
pub use simulate::{simulate, solve_silently, write_simulation};
pub use solve::{solve_and_write, Written};
pub use summary::{solve_summary, summary};
pub use sweep::{sweep, write_sweep, SweepRequest};
