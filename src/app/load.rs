//! Loading a model file or a sequence file, with their diagnostics kept as
//! data in the error.

use super::{AppError, LoadError};
use crate::semantic::{self, LoadOptions, Loaded, Sequence};
use std::path::Path;

/// Reads and checks a model file; `opts` rebinds its `results` directories.
/// The warnings of a model that checks are in [`Loaded::warnings`].
pub fn load_model(path: &Path, opts: &LoadOptions) -> Result<Loaded, AppError> {
    semantic::load_file_with(path, opts).map_err(|f| {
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
