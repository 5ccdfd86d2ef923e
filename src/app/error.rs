//! The errors of the application layer: bad input that stops a command
//! (outcomes of a solve are statuses, not errors). Each variant keeps the
//! message the `mdl` command prints after `error: `; a model or sequence
//! file that fails its checks carries its diagnostics.

use crate::ad::{ImportError, TapeError};
use crate::aero::AeroError;
use crate::diagnostics::{Diagnostic, SourceMap};
use crate::driver::simulate::SimulateError;
use crate::driver::DriverError;
use crate::ir::VarRef;
use crate::ocp::transcribe::TranscribeError;
use crate::results::{DirError, ReadError};
use std::path::PathBuf;

/// A model that failed to check: its diagnostics as data, and the sources to
/// render them with. `Display` renders them without colour.
#[derive(Debug)]
pub struct LoadError {
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
}

impl LoadError {
    /// The diagnostics with their source lines and carets.
    pub fn render(&self, color: bool) -> String {
        crate::diagnostics::render::render(&self.sources, &self.diagnostics, color)
    }

    /// The number of errors (the rest are warnings).
    pub fn error_count(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }
}

impl From<crate::semantic::Failed> for LoadError {
    fn from(f: crate::semantic::Failed) -> Self {
        LoadError {
            sources: f.sources,
            diagnostics: f.diagnostics,
        }
    }
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.render(false))
    }
}

impl std::error::Error for LoadError {}

/// Why a command of the application layer could not be carried out.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// A model file failed its checks.
    #[error("{} has {errors} error{}", path.display(), if *errors == 1 { "" } else { "s" })]
    Check {
        path: PathBuf,
        errors: usize,
        diagnostics: Box<LoadError>,
    },
    /// A sequence file failed its checks.
    #[error("{} is not a valid sequence file", path.display())]
    Sequence {
        path: PathBuf,
        diagnostics: Box<LoadError>,
    },
    #[error(transparent)]
    Driver(#[from] DriverError),
    #[error(transparent)]
    Transcribe(#[from] TranscribeError),
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(transparent)]
    ResultDir(#[from] DirError),
    #[error(transparent)]
    Import(#[from] ImportError),
    #[error(transparent)]
    Tape(#[from] TapeError),
    #[error(transparent)]
    Aero(#[from] AeroError),
    #[error(transparent)]
    Energy(#[from] crate::ptms::energy::EnergyError),
    /// A static block could not be built or evaluated.
    #[error("{0}")]
    StaticBlock(String),
    /// A design study that cannot run as asked (`mdl trade`, `mdl gather`):
    /// a malformed `--set`, a results folder of another study.
    #[error("{0}")]
    Trade(String),
    #[error("no parameter `{name}`; the model's parameters are: {}", known.join(", "))]
    UnknownParameter { name: String, known: Vec<String> },
    #[error("no function `{name}`; the model has: {}", known.join(", "))]
    UnknownFunction { name: String, known: Vec<String> },
    #[error("{function} takes {} inputs ({}), got {got}", inputs.len(), inputs.join(", "))]
    InputCount {
        function: String,
        inputs: Vec<String>,
        got: usize,
    },
    #[error("{function} has {outputs} outputs, got {got} weights")]
    WeightCount {
        function: String,
        outputs: usize,
        got: usize,
    },
    #[error("function `{function}` uses {variable:?}, which is not one of its inputs")]
    NotAnInput { function: String, variable: VarRef },
    #[error("the solution has {variables} variables but the model transcribes to {transcribed}: was it written for this model and grid?")]
    GridMismatch {
        variables: usize,
        transcribed: usize,
    },
    #[error("{}: no wing `{wing}` in a static block", path.display())]
    NoSuchWing { path: PathBuf, wing: String },
    #[error("{}: no static block defines a wing", path.display())]
    NoWing { path: PathBuf },
    #[error("{} has no graph", path.display())]
    NoGraph { path: PathBuf },
    #[error("cannot write results to {}: {source}", dir.display())]
    WriteResults {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write the summary to {}: {source}", dir.display())]
    WriteSummary {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write to {}: {source}", dir.display())]
    WriteTo {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", path.display())]
    WriteFile {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot create {}: {source}", path.display())]
    CreateDir {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl AppError {
    /// The diagnostics of a file that failed its checks, if that is the error.
    pub fn diagnostics(&self) -> Option<&LoadError> {
        match self {
            AppError::Check { diagnostics, .. } | AppError::Sequence { diagnostics, .. } => {
                Some(diagnostics)
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::AppError;
    use std::path::Path;

    /// The texts the `mdl` command prints after `error: `, and the
    /// diagnostics a failed check carries.
    #[test]
    fn errors_keep_the_command_messages() {
        let Err(e) = crate::app::load_model(Path::new("no/such/model.mdl"), &Default::default())
        else {
            panic!("a missing file does not load");
        };
        assert_eq!(e.to_string(), "no/such/model.mdl has 1 error");
        let d = e.diagnostics().expect("diagnostics");
        assert!(d
            .render(false)
            .contains("cannot read file `no/such/model.mdl`"));
        let e = AppError::UnknownParameter {
            name: "T".into(),
            known: vec!["S".into(), "g".into()],
        };
        assert_eq!(
            e.to_string(),
            "no parameter `T`; the model's parameters are: S, g"
        );
        let e = AppError::InputCount {
            function: "lift".into(),
            inputs: vec!["q".into(), "cl".into()],
            got: 1,
        };
        assert_eq!(e.to_string(), "lift takes 2 inputs (q, cl), got 1");
        assert!(e.diagnostics().is_none());
    }
}
