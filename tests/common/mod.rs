//! Helpers shared by several test binaries: loading models with their diagnostics
//! rendered on failure, looking up parameters, and a small deterministic generator.
//! Each binary includes this file as `mod common` and uses only part of it.
#![allow(dead_code)]

use mdl::app::Loaded;
use mdl::ir::Model;
use std::path::Path;

/// Checks and lowers `src` as the file `test.mdl`, imports resolved in `dir`; panics with
/// the rendered diagnostics if it does not load.
pub fn load_text(src: &str, dir: &Path) -> Loaded {
    match mdl::app::load_str("test.mdl", src, dir) {
        Ok(l) => l,
        Err(f) => panic!(
            "{}",
            mdl::diagnostics::render::render(&f.sources, &f.diagnostics, false)
        ),
    }
}

/// The model of `src`, imports resolved in `models/`.
pub fn load(src: &str) -> Model {
    load_text(src, Path::new("models")).model
}

/// Checks and lowers the model file at `path`; panics with the path and the rendered
/// diagnostics if it does not load.
pub fn load_file(path: &str) -> Loaded {
    match mdl::app::load_file(Path::new(path)) {
        Ok(l) => l,
        Err(f) => panic!(
            "{path}: {}",
            mdl::diagnostics::render::render(&f.sources, &f.diagnostics, false)
        ),
    }
}

/// The value of the parameter `name` of `m`.
pub fn param(m: &Model, name: &str) -> f64 {
    m.params
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no param {name}"))
        .value
}

/// xorshift64*: a small deterministic generator, so that every run checks the same
/// random functions and points.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// Uniform in [0, 1), 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Numbers a mutation puts in place of a number of a model: zeros, signs
/// and tiny magnitudes (sizes past the documented limits are the business of
/// the checker's own tests; here a mutant must stay quick to solve).
const MUTANT_NUMBERS: &[&str] = &["0", "1", "-1", "0.5", "1e-9", "10", "-3", "2"];

/// Operators a mutation swaps for one another.
const MUTANT_OPERATORS: &[&str] = &["+", "-", "*", "/", "^"];

/// A mutant of a model text: one to three edits, each replacing a number,
/// swapping an operator, replacing a word by another word of the text, or
/// deleting or duplicating a line. Deterministic in `rng`.
pub fn mutant(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let words: Vec<String> = text
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| w.chars().next().is_some_and(|c| c.is_alphabetic()))
        .map(str::to_string)
        .collect();
    for _ in 0..1 + rng.below(3) {
        if lines.is_empty() {
            break;
        }
        let l = rng.below(lines.len());
        match rng.below(5) {
            0 => {
                lines.remove(l);
            }
            1 => {
                let copy = lines[l].clone();
                lines.insert(l, copy);
            }
            kind => {
                let tokens: Vec<&str> = lines[l].split(' ').collect();
                let t = rng.below(tokens.len());
                let old = tokens[t];
                let new = match kind {
                    2 if old.parse::<f64>().is_ok() => {
                        MUTANT_NUMBERS[rng.below(MUTANT_NUMBERS.len())].to_string()
                    }
                    3 if MUTANT_OPERATORS.contains(&old) => {
                        MUTANT_OPERATORS[rng.below(MUTANT_OPERATORS.len())].to_string()
                    }
                    _ if !words.is_empty()
                        && old.chars().all(|c| c.is_alphanumeric() || c == '_') =>
                    {
                        words[rng.below(words.len())].clone()
                    }
                    _ => MUTANT_NUMBERS[rng.below(MUTANT_NUMBERS.len())].to_string(),
                };
                let mut tokens: Vec<String> = tokens.iter().map(|s| s.to_string()).collect();
                tokens[t] = new;
                lines[l] = tokens.join(" ");
            }
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}
