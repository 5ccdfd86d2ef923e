//! Loading a model file or a sequence file: the check (`semantic`), then the
//! evaluators of the model's static blocks (`aero`), built once and handed on with
//! the model; diagnostics are kept as data in the error.

use super::{AppError, LoadError};
use crate::aero::Statics;
use crate::diagnostics::{Diagnostic, SourceMap};
use crate::ir::Model;
use crate::semantic::{self, Checked, Failed, LoadOptions, Sequence};
use std::path::Path;

/// A model that checked without errors, with the evaluators of its static blocks.
pub struct Loaded {
    pub sources: SourceMap,
    pub model: Model,
    pub warnings: Vec<Diagnostic>,
    /// The evaluators of the model's static blocks, shared by every later stage.
    pub statics: Statics,
}

/// Reads, parses and checks a model file and the files it imports, and builds the
/// evaluators of its static blocks.
pub fn load_file(path: &Path) -> Result<Loaded, Failed> {
    load_file_with(path, &LoadOptions::default())
}

/// [`load_file`] with `results` directories rebound (sequential studies).
pub fn load_file_with(path: &Path, opts: &LoadOptions) -> Result<Loaded, Failed> {
    with_statics(semantic::check_file_with(path, opts)?)
}

/// [`load_file`] of a model given as text; imports and data files are relative to
/// `base_dir`.
pub fn load_str(name: &str, text: &str, base_dir: &Path) -> Result<Loaded, Failed> {
    with_statics(semantic::check_str(name, text, base_dir)?)
}

/// Evaluates the static blocks of a checked model at its initial design: that gives
/// the primitives' initial values and scaling references. A block that cannot be
/// evaluated there is an error located at the block, like any other.
fn with_statics(c: Checked) -> Result<Loaded, Failed> {
    let Checked {
        sources,
        mut model,
        warnings,
    } = c;
    match Statics::prepare(&mut model) {
        Ok(statics) => Ok(Loaded {
            sources,
            model,
            warnings,
            statics,
        }),
        Err(failures) => {
            let mut diagnostics = warnings;
            for f in failures {
                diagnostics.push(semantic::static_eval_failed(
                    &model.statics[f.block],
                    f.error.0,
                ));
            }
            semantic::sort_dedup(&mut diagnostics);
            Err(Failed {
                sources,
                diagnostics,
            })
        }
    }
}

/// Reads and checks a model file; `opts` rebinds its `results` directories.
/// The warnings of a model that checks are in [`Loaded::warnings`].
pub fn load_model(path: &Path, opts: &LoadOptions) -> Result<Loaded, AppError> {
    load_file_with(path, opts).map_err(|f| {
        let diagnostics = Box::new(LoadError::from(f));
        AppError::Check {
            path: path.to_path_buf(),
            errors: diagnostics.error_count(),
            diagnostics,
        }
    })
}

/// Reads and checks a sequence file.
pub fn load_sequence(path: &Path) -> Result<Sequence, AppError> {
    semantic::load_sequence(path).map_err(|f| AppError::Sequence {
        path: path.to_path_buf(),
        diagnostics: Box::new(LoadError::from(f)),
    })
}
