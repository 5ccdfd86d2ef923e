//! Aerodynamics (`mdl::aero`): the vortex lattice against published and analytic
//! references, its exact shape derivatives and Hessians, the dual linear solve, the polar
//! fit and its accuracy sweep, bad input; static blocks in the language and the NLP, and
//! the paper's wing drag minimisation.

// Index loops over parallel arrays read like the formulas; ranges are
// written as the tolerances are stated.
#![allow(
    clippy::needless_range_loop,
    clippy::manual_range_contains,
    clippy::inconsistent_digit_grouping
)]

#[path = "../common/mod.rs"]
mod common;

mod derivs;
mod errors;
mod fast;
mod hessian;
mod linsolve;
mod polar;
mod static_blocks;
mod sweep;
mod vlm;
mod wing_drag_min;

use mdl::aero::{explorer_baseline_chord, Mesh, Planform, Spacing, Vlm};

/// The baseline design vector: 5 chord then 5 x-shear control points. The shear is not
/// zero, so that the derivatives are taken at a generic (swept, non-symmetric-in-x) point.
fn design() -> Vec<f64> {
    let mut x = explorer_baseline_chord().unwrap();
    x.extend([0.0, 0.05, 0.12, 0.2, 0.3]);
    x
}

/// The Explorer baseline wing (fitted chord, no shear) on `n_span` × 2 tip-clustered panels.
fn baseline_mesh(n_span: usize) -> Mesh<f64> {
    let pf = Planform::<f64>::explorer(explorer_baseline_chord().unwrap(), vec![0.0; 5]).unwrap();
    pf.mesh(n_span, 2, Spacing::SineTip).unwrap()
}

/// The vortex lattice of [`baseline_mesh`].
fn baseline(n_span: usize) -> Vlm<f64> {
    Vlm::new(baseline_mesh(n_span)).unwrap()
}
