//! Reading a model file as text, with the place of the first byte that is
//! not UTF-8 when it is not.

use std::path::Path;

/// Why a file could not be read as text: the message and what to do.
pub struct ReadError {
    pub message: String,
    pub hint: Option<String>,
}

/// The text of the file at `path`; `what` names it in messages ("" or "imported ").
pub fn read_text(path: &Path, what: &str) -> Result<String, ReadError> {
    let bytes = std::fs::read(path).map_err(|e| ReadError {
        message: format!("cannot read {what}file `{}`: {e}", path.display()),
        hint: None,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let off = e.utf8_error().valid_up_to();
        // The prefix is valid UTF-8: count lines and characters in it.
        let before = std::str::from_utf8(&bytes[..off]).unwrap_or_default();
        let line = before.matches('\n').count() + 1;
        let col = before[before.rfind('\n').map_or(0, |p| p + 1)..].chars().count() + 1;
        ReadError {
            message: format!(
                "{what}file `{}` is not UTF-8 text: byte 0x{:02X} at line {line}, column {col} (byte offset {off}) is not valid UTF-8",
                path.display(),
                bytes[off]
            ),
            hint: Some(
                "model files are UTF-8: re-save the file as UTF-8 (e.g. `iconv -f latin1 -t utf-8`), or replace the character at that place".to_string(),
            ),
        }
    })
}
