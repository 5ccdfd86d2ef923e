//! The `mdl` command end to end: exit codes, located errors and result files of each
//! subcommand, `mdl derivs` on every model, sequential studies (`mdl run`), and the three
//! Explorer studies on a coarse grid.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

mod commands;
#[path = "../common/mod.rs"]
mod common;
mod derivs;
mod docs_examples;
mod explorer_studies;
mod failures;
mod input_limits;
mod results_dir;
mod sequence;
mod solve_fuzz;
mod trade;
mod units;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `mdl` executable built with these tests.
fn mdl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mdl"))
}

/// A path under the system temp dir for this process and `name`, with nothing at it.
/// `name` must be unique among the tests of this binary: they run in one process.
fn temp_path(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mdl-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// [`temp_path`], created as an empty directory.
fn temp_dir(name: &str) -> PathBuf {
    let d = temp_path(name);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The `solution.json` written into `dir`.
fn solution(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("solution.json")).expect("solution.json written");
    serde_json::from_str(&text).expect("valid JSON")
}
