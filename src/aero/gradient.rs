//! Values and gradients of one analysis with respect to the shape variables
//! `θ = [chord control points, x-shear control points]` of an `f64` planform, through
//! [`FastVlm`] (all `O(N²)` work in `f64`, one factorisation; see [`super::fast_vlm`]).

use nalgebra::{Const, U1};
use num_dual::DualSVec64;

use super::error::AeroError;
use super::fast_vlm::FastVlm;
use super::mesh::Spacing;
use super::planform::Planform;

/// A value and its gradient (length `n`).
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeGradient {
    pub value: f64,
    pub gradient: Vec<f64>,
}

/// The outputs of one analysis with their gradients.
#[derive(Clone, Debug, PartialEq)]
pub struct VlmGradients {
    pub cl: ShapeGradient,
    pub cdi: ShapeGradient,
    pub area: ShapeGradient,
    pub span_efficiency: ShapeGradient,
    /// Sectional `cl·c` of each strip, root to tip.
    pub cl_c: Vec<ShapeGradient>,
}

/// The largest number of shape variables supported by [`vlm_gradients`].
pub const MAX_GRADIENT_VARIABLES: usize = 20;

/// CL, CDi, S, e and the strip loads `cl·c` at angle of attack `alpha` (rad) with their
/// gradients with respect to `θ` (`n = 2 × basis size ≤` [`MAX_GRADIENT_VARIABLES`]).
/// Errors: the planform, mesh and lattice errors, a non-finite angle, too many variables.
pub fn vlm_gradients(
    planform: &Planform<f64>,
    n_span: usize,
    n_chord: usize,
    spacing: Spacing,
    alpha: f64,
) -> Result<VlmGradients, AeroError> {
    planform.validate()?;
    let n = planform.chord_cp.len() + planform.shear_cp.len();
    match n {
        0..=10 => run::<10>(planform, n_span, n_chord, spacing, alpha, n),
        11..=MAX_GRADIENT_VARIABLES => run::<20>(planform, n_span, n_chord, spacing, alpha, n),
        _ => Err(AeroError::Dimension(format!(
            "{n} shape variables; the gradient supports at most {MAX_GRADIENT_VARIABLES}"
        ))),
    }
}

fn run<const K: usize>(
    pf: &Planform<f64>,
    n_span: usize,
    n_chord: usize,
    spacing: Spacing,
    alpha: f64,
    n: usize,
) -> Result<VlmGradients, AeroError> {
    let pfd = pf.seeded(|v, i| DualSVec64::<K>::from_re(v).derivative(i))?;
    let vlm = FastVlm::new(pfd.mesh(n_span, n_chord, spacing)?)?;
    let sol = vlm.analyse(DualSVec64::<K>::from(alpha))?;
    let pack = |v: DualSVec64<K>| {
        let g = v.eps.unwrap_generic(Const::<K>, U1);
        ShapeGradient {
            value: v.re,
            gradient: (0..n).map(|k| g[k]).collect(),
        }
    };
    Ok(VlmGradients {
        cl: pack(sol.cl),
        cdi: pack(sol.cdi),
        area: pack(vlm.area()),
        span_efficiency: pack(sol.span_efficiency),
        cl_c: sol.strips.iter().map(|s| pack(s.cl_c)).collect(),
    })
}
