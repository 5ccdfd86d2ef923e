//! Wall time of the Explorer studies and its split: static blocks (the
//! vortex-lattice analyses, the polar's inputs, and their derivatives), the
//! other derivatives (ODE, PTMS graph and constraint tapes), the QP, the
//! Hessian regularisation, and the rest.
//!
//! `cargo bench --bench studies` solves study 1 (vehicle), study 2 (PTMS
//! sizing on study 1's results, written to a temporary folder) and study 3
//! (coupled) once each from the models' linear guesses and prints one table.
//! Each study takes seconds to a minute, so there is no criterion sampling:
//! the figures are single runs on a shared machine, to be read as ratios
//! within one run. Options (environment):
//! - `STUDIES_SEGMENTS=8` sets the grid (default: the models' 20 × 3);
//! - `STUDIES_CASES=vehicle,coupled` runs only those studies.

use mdl::driver::{solve_model, SolveOptions};
use mdl::ocp::transcribe::GridOverride;
use mdl::semantic::{load_file_with, LoadOptions};
use mdl::solve::PrintLevel;
use std::path::{Path, PathBuf};

fn solve(
    model: &str,
    results: &[(&str, &Path)],
    segments: Option<usize>,
) -> mdl::driver::SolutionFile {
    let mut lo = LoadOptions::default();
    for (name, dir) in results {
        lo.results.insert((*name).to_string(), dir.to_path_buf());
    }
    let loaded = match load_file_with(Path::new(model), &lo) {
        Ok(l) => l,
        Err(_) => panic!("{model} does not load"),
    };
    let mut opts = SolveOptions {
        grid: GridOverride {
            segments,
            ..GridOverride::default()
        },
        ..SolveOptions::default()
    };
    opts.settings.print_level = PrintLevel::Silent;
    match solve_model(&loaded.model, &opts) {
        Ok(o) => o.file,
        Err(e) => panic!("{model}: {e}"),
    }
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument other than that is
    // not supported (the table is all there is).
    let segments = std::env::var("STUDIES_SEGMENTS")
        .ok()
        .and_then(|v| v.parse().ok());
    let cases = std::env::var("STUDIES_CASES").unwrap_or_default();
    let wanted = |name: &str| cases.is_empty() || cases.split(',').any(|c| c.trim() == name);
    let tmp: PathBuf =
        std::env::temp_dir().join(format!("mdl-bench-studies-{}", std::process::id()));
    let vehicle_dir = tmp.join("vehicle");
    let mut rows = vec![];
    // Study 2 needs study 1's results, so study 1 runs whenever 2 does.
    if wanted("vehicle") || wanted("ptms_sizing") {
        let f = solve("models/explorer/vehicle.mdl", &[], segments);
        if let Err(e) = mdl::report::write_results(&vehicle_dir, &f) {
            panic!("cannot write {}: {e}", vehicle_dir.display());
        }
        rows.push(("1 vehicle", f));
    }
    if wanted("ptms_sizing") {
        let f = solve(
            "models/explorer/ptms_sizing.mdl",
            &[("vehicle", &vehicle_dir)],
            segments,
        );
        rows.push(("2 PTMS sizing", f));
    }
    if wanted("coupled") {
        rows.push((
            "3 coupled",
            solve("models/explorer/coupled.mdl", &[], segments),
        ));
    }
    println!(
        "\n| study | status | objective | iterations | wall [s] | static blocks | other derivatives | QP | regularisation | other |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, f) in &rows {
        let t = &f.timings;
        let share = |v: f64| format!("{v:.3} s ({:.0} %)", 100.0 * v / f.solve_time_s.max(1e-12));
        println!(
            "| {name} | {} | {:.6} | {} | {:.3} | {} | {} | {} | {} | {} |",
            f.status,
            f.objective,
            f.iterations,
            f.solve_time_s,
            share(t.static_blocks_s),
            share(t.derivatives_s - t.static_blocks_s),
            share(t.qp_s),
            share(t.regularisation_s),
            share(t.other_s + t.transcription_s),
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
