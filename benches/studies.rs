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
//! - `STUDIES_CASES=vehicle,coupled` runs only those studies;
//!   `coupled_wing_fixed` is study 3 with the wing fixed at the baseline
//!   (the independent CasADi + IPOPT implementation's second case), and
//!   `coupled_wing_fixed_seeded` the same seeded with study 1's solution
//!   (as `--init`: phases by name, so no multipliers);
//! - `STUDIES_METHODS=sqp,ipm` solves each study by each of these methods
//!   (default `auto`, the default setting).

use mdl::app::load_file_with;
use mdl::driver::{solve_model, SolveOptions};
use mdl::ocp::transcribe::GridOverride;
use mdl::semantic::LoadOptions;
use mdl::solve::{Method, PrintLevel, SettingType, SettingValue};
use std::path::{Path, PathBuf};

fn solve(
    model: &str,
    results: &[(&str, &Path)],
    segments: Option<usize>,
    (method, init): (Method, &[mdl::driver::SolutionFile]),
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
    opts.settings.method = method;
    opts.init = init.to_vec();
    match solve_model(&loaded.model, &opts) {
        Ok(o) => o.file,
        Err(e) => panic!("{model}: {e}"),
    }
}

/// Study 3 with the wing fixed: `coupled.mdl` without the shared wing, its
/// static block's outputs replaced by the baseline wing's polar (README,
/// "Polar fit": CL_α 5.7753 /rad, CL0 −0.08616, k 0.012171, CD0 = 0.012 +
/// 7.89e-5, S 15.7399 m²). Written to `dir`; the PTMS library is imported by
/// absolute path.
fn wing_fixed_variant(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string("models/explorer/coupled.mdl").expect("coupled.mdl");
    let lib = std::fs::canonicalize("models/lib/explorer_ptms.mdl").expect("the PTMS library");
    let mut out = String::new();
    for line in text.lines() {
        let line = if line.trim() == "import \"../lib/wing.mdl\"" {
            String::new()
        } else if line.trim() == "import \"../lib/explorer_ptms.mdl\"" {
            format!("import \"{}\"", lib.display())
        } else {
            line.replace("aero.CLa", "5.7753")
                .replace("aero.CL0", "(-0.08616)")
                .replace("aero.CD0", "0.0120789")
                .replace("aero.k", "0.012171")
                .replace("aero.S", "15.7399 [m^2]")
        };
        out.push_str(&line);
        out.push('\n');
    }
    assert!(
        !out.contains("aero."),
        "coupled.mdl uses more of `aero` than the polar"
    );
    std::fs::create_dir_all(dir).expect("temporary folder");
    let path = dir.join("coupled_wing_fixed.mdl");
    std::fs::write(&path, out).expect("variant written");
    path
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
    let methods: Vec<Method> = std::env::var("STUDIES_METHODS")
        .unwrap_or_else(|_| "auto".into())
        .split(',')
        .map(|m| {
            Method::parse(&SettingValue::Text(m.trim().to_string()))
                .unwrap_or_else(|e| panic!("STUDIES_METHODS: {e}"))
        })
        .collect();
    let mut rows = vec![];
    for &method in &methods {
        // Study 2 needs study 1's results, so study 1 runs whenever 2 does.
        let mut vehicle = None;
        if wanted("vehicle") || wanted("ptms_sizing") || wanted("coupled_wing_fixed_seeded") {
            let f = solve("models/explorer/vehicle.mdl", &[], segments, (method, &[]));
            if let Err(e) = mdl::report::write_results(&vehicle_dir, &f) {
                panic!("cannot write {}: {e}", vehicle_dir.display());
            }
            vehicle = Some(f.clone());
            rows.push(("1 vehicle", method, f));
        }
        if wanted("ptms_sizing") {
            let f = solve(
                "models/explorer/ptms_sizing.mdl",
                &[("vehicle", &vehicle_dir)],
                segments,
                (method, &[]),
            );
            rows.push(("2 PTMS sizing", method, f));
        }
        if wanted("coupled") {
            let f = solve("models/explorer/coupled.mdl", &[], segments, (method, &[]));
            rows.push(("3 coupled", method, f));
        }
        if wanted("coupled_wing_fixed") || wanted("coupled_wing_fixed_seeded") {
            let model = wing_fixed_variant(&tmp);
            let model = model.to_string_lossy();
            if wanted("coupled_wing_fixed") {
                let f = solve(&model, &[], segments, (method, &[]));
                rows.push(("3 coupled, wing fixed", method, f));
            }
            if let Some(v) = vehicle.filter(|_| wanted("coupled_wing_fixed_seeded")) {
                let f = solve(&model, &[], segments, (method, &[v]));
                rows.push(("3 coupled, wing fixed, seeded by 1", method, f));
            }
        }
    }
    println!(
        "\n| study | method | status | objective | iterations | wall [s] | static blocks | other derivatives | QP or KKT solves | regularisation or factorisation | other |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, method, f) in &rows {
        let t = &f.timings;
        let share = |v: f64| format!("{v:.3} s ({:.0} %)", 100.0 * v / f.solve_time_s.max(1e-12));
        println!(
            "| {name} | {} | {} | {:.6} | {} | {:.3} | {} | {} | {} | {} | {} |",
            method.show(),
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
