//! `mdl run`: the studies of a sequence file solved in order, each into its
//! own folder and reading the results of the earlier studies it names; a
//! `summary.md` compares the studies run so far.

use super::solve::{solve_and_write, Written};
use super::AppError;
use super::Loaded;
use crate::driver::SolveOptions;
use crate::ir::SettingValue;
use crate::ocp::transcribe::GridOverride;
use crate::results::{write_atomic, SolutionFile};
use crate::semantic::{LoadOptions, Sequence, Study};
use crate::solve::PrintLevel;
use std::path::{Path, PathBuf};

/// How to run a sequence.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Study NAME writes OUT/NAME; the summary goes to OUT.
    pub out: PathBuf,
    /// Solver settings for every study, applied after each model's own.
    pub overrides: Vec<(String, SettingValue)>,
    /// The number of segments of every phase of every study.
    pub segments: Option<usize>,
    pub print_level: PrintLevel,
}

/// What a sequence reports while it runs (the command prints it; the
/// solver's iteration log comes between `study` and `solved`).
pub trait Progress {
    /// Study `index` (from 0) of `count` is about to load.
    fn study(&mut self, _index: usize, _count: usize, _study: &Study) {}
    /// Its model checked (possibly with warnings).
    fn loaded(&mut self, _loaded: &Loaded) {}
    /// It was solved and its folder written.
    fn solved(&mut self, _written: &Written) {}
    /// The summary was written to `path`.
    fn summary(&mut self, _path: &Path) {}
}

/// Runs silently.
impl Progress for () {}

/// The studies solved, in order, and the first that did not solve (the
/// sequence stops there; its results are written).
pub struct SequenceOutcome {
    pub studies: Vec<(String, SolutionFile)>,
    pub failed: Option<String>,
}

/// Solves each study of `seq` in order; stops at the first that does not
/// solve (the results written so far stay).
pub fn run_sequence(
    seq: &Sequence,
    opts: &RunOptions,
    progress: &mut dyn Progress,
) -> Result<SequenceOutcome, AppError> {
    let out = &opts.out;
    let mut done = vec![];
    for (k, st) in seq.studies.iter().enumerate() {
        progress.study(k, seq.studies.len(), st);
        let mut lo = LoadOptions::default();
        for (r, earlier) in &st.bindings {
            lo.results.insert(r.clone(), out.join(earlier));
        }
        let l = super::load_model(&st.model, &lo)?;
        progress.loaded(&l);
        let mut solve = SolveOptions {
            grid: GridOverride {
                segments: opts.segments,
                ..GridOverride::default()
            },
            overrides: opts.overrides.clone(),
            statics: Some(l.statics.clone()),
            sources: Some(std::sync::Arc::new(l.sources.clone())),
            ..SolveOptions::default()
        };
        solve.settings.print_level = opts.print_level;
        let written = solve_and_write(&l.model, &solve, &out.join(&st.name))?;
        progress.solved(&written);
        let success = written.success;
        done.push((st.name.clone(), written.file));
        let path = write_summary(&seq.name, &done, out)?;
        progress.summary(&path);
        if !success {
            return Ok(SequenceOutcome {
                studies: done,
                failed: Some(st.name.clone()),
            });
        }
    }
    Ok(SequenceOutcome {
        studies: done,
        failed: None,
    })
}

/// `OUT/summary.md` (+ `comparison.svg`) of the studies run so far.
fn write_summary(
    name: &str,
    done: &[(String, SolutionFile)],
    out: &Path,
) -> Result<PathBuf, AppError> {
    let title = if name.is_empty() { "sequence" } else { name };
    let err = |source| AppError::WriteSummary {
        dir: out.to_path_buf(),
        source,
    };
    let (md, _) = crate::report::markdown::sequence_summary(title, done, out).map_err(err)?;
    let p = out.join("summary.md");
    write_atomic(&p, md.as_bytes()).map_err(err)?;
    Ok(p)
}
