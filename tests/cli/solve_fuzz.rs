//! Fuzzing of `mdl solve`: mutants of the project's models (numbers,
//! operators, names and lines changed by `common::mutant`) that pass the
//! check are solved with a small iteration and time limit. Any status or
//! error is fine; a panic is not. The reference is the absence of panics.
//!
//! `MDL_SOLVE_FUZZ_CASES` (default 500) and `MDL_SOLVE_FUZZ_SECONDS`
//! (default 20) bound the run; set them higher for a longer search.

use super::common::{mutant, Rng};
use mdl::driver::{solve_model, SolveOptions};
use mdl::ir::SettingValue;
use std::path::Path;
use std::time::{Duration, Instant};

/// The models mutated: small ones and the Explorer vehicle (static blocks).
const MODELS: &[&str] = &[
    "models/brachistochrone.mdl",
    "models/min_time_climb.mdl",
    "models/explorer/vehicle.mdl",
    "models/explorer/ptms.mdl",
];

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn solving_mutants_that_check_never_panics() {
    let cases = env_or("MDL_SOLVE_FUZZ_CASES", 500);
    let budget = Duration::from_secs(env_or("MDL_SOLVE_FUZZ_SECONDS", 20));
    let start = Instant::now();
    let texts: Vec<(String, String)> = MODELS
        .iter()
        .map(|p| (p.to_string(), std::fs::read_to_string(p).expect("model")))
        .collect();
    let mut rng = Rng(0x5eed_f022);
    let (mut tried, mut solved) = (0, 0);
    let mut panics = vec![];
    while tried < cases && start.elapsed() < budget {
        let (path, text) = &texts[rng.below(texts.len())];
        let src = mutant(text, &mut rng);
        tried += 1;
        let dir = Path::new(path).parent().expect("folder");
        let Ok(loaded) = mdl::app::load_str("mutant.mdl", &src, dir) else {
            continue;
        };
        let mut opts = SolveOptions::default();
        opts.settings.print_level = mdl::solve::PrintLevel::Silent;
        opts.overrides = vec![
            ("max_iter".into(), SettingValue::Number(15.0)),
            ("max_time".into(), SettingValue::Number(2.0)),
        ];
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let _ = solve_model(&loaded.model, &opts);
        }));
        solved += 1;
        if r.is_err() {
            panics.push(format!("mutant of {path}:\n{src}"));
        }
    }
    eprintln!(
        "{tried} mutants, {solved} passed the check and were solved, in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert!(solved > 0, "no mutant passed the check");
    assert!(
        panics.is_empty(),
        "{} panics:\n{}",
        panics.len(),
        panics.join("\n")
    );
}
