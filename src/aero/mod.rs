//! Aerodynamics of the wing: planform → mesh → horseshoe vortex lattice → polar fit, generic
//! over the dual number type so that one body gives values (`f64`) and exact shape
//! derivatives (`DualSVec64<N>`, `Dual64`).
//!
//! Sources: the horseshoe vortex-lattice method of Katz & Plotkin, "Low-Speed Aerodynamics"
//! (2nd ed., Cambridge University Press, 2001, §§10.4, 12.1–12.3); the multi-fidelity polar
//! fit of the paper "Multi-Fidelity Shape and Mission Optimization Including Transient
//! Thermal Constraints" (eqs. 5–13), as specified in the project's `spec/explorer.md` §§1–2.
//! The linear solve differentiates through one real factorisation (see [`linsolve`]).
//!
//! This module knows nothing about the modelling language: [`static_eval`], the evaluator
//! of a model's static blocks, reads only their plain IR data (`ir::statics`).

pub mod error;
pub mod fast_vlm;
pub mod gradient;
pub mod hessian;
pub mod kernel_grad;
mod lanes;
pub mod lattice;
pub mod linsolve;
pub mod mesh;
pub mod planform;
pub mod polar;
mod split_lattice;
pub mod static_eval;
pub mod svg;
pub mod sweep;
pub mod tangent;
mod trefftz_grad;
pub mod vlm;
pub mod vortex;

pub use error::AeroError;
pub use fast_vlm::FastVlm;
pub use gradient::{vlm_gradients, ShapeGradient, VlmGradients, MAX_GRADIENT_VARIABLES};
pub use hessian::{vlm_hessians, SecondOrderVlm, ShapeHessian, VlmHessians, MAX_HESSIAN_VARIABLES};
pub use lattice::Lattice;
pub use linsolve::{solve_dual, DualLu, LinearSolveDual};
pub use mesh::{Mesh, Sections, Spacing};
pub use planform::{
    explorer_baseline_chord, explorer_basis, Planform, EXPLORER_CHORD, EXPLORER_HALF_SPAN,
    EXPLORER_KNOTS, EXPLORER_TWIST_TIP, EXPLORER_Y,
};
pub use polar::{PolarFit, EXPLORER_CD_PAR};
pub use static_eval::{StaticError, StaticEvaluator, StaticFailure, Statics};
pub use svg::{lift_distribution_svg, planform_svg};
pub use sweep::{sweep, sweep_angles, Sweep, SweepRow, SweepSettings};
pub use vlm::{StripLoad, Vlm, VlmSolution};
