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
