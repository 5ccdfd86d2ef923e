//! Low-fidelity aerodynamics: the two-point polar fit of the paper (eqs. 5–13,
//! `spec/explorer.md` §2). Two vortex-lattice analyses at `α₁`, `α₂` give
//!
//! `CL_α = (CL₂ − CL₁)/(α₂ − α₁)`, `CL₀ = CL₁ − α₁ CL_α`,
//! `k = (CD₂ − CD₁)/(CL₂² − CL₁²)`, `CD0_vlm = CD₁ − k CL₁²`,
//!
//! and the transient model `CL = CL_α α + CL₀`, `CD = CD0_vlm + CD_par + k CL²`,
//! `L = ½ ρ v² S CL`, `D = ½ ρ v² S CD`. Generic over the dual type, so the coefficients
//! carry their shape derivatives.

use num_dual::DualNum;

use super::error::AeroError;
use super::fast_vlm::FastVlm;
use super::linsolve::LinearSolveDual;
use super::vlm::Vlm;

/// Explorer's fixed parasite drag (fuselage, tail, profile drag; the VLM is inviscid).
pub const EXPLORER_CD_PAR: f64 = 0.012;

/// The fitted polar.
#[derive(Clone, Debug)]
pub struct PolarFit<D> {
    /// Lift slope (1/rad).
    pub cl_alpha: D,
    /// Lift coefficient at zero angle of attack.
    pub cl0: D,
    /// Induced-drag factor `k`.
    pub k: D,
    /// Drag offset of the VLM fit.
    pub cd0_vlm: D,
    /// Fixed parasite drag.
    pub cd_par: f64,
}

impl<D: DualNum<Primitive = f64> + Copy> PolarFit<D> {
    /// The fit through two points `(α, CL, CD)` (eqs. 5–13). Errors when the angles or the
    /// squared lift coefficients coincide (the fit is undetermined) or an input is not finite.
    pub fn from_points(p1: (D, D, D), p2: (D, D, D), cd_par: f64) -> Result<Self, AeroError> {
        let ((a1, cl1, cd1), (a2, cl2, cd2)) = (p1, p2);
        for v in [a1, cl1, cd1, a2, cl2, cd2] {
            if !v.re().is_finite() {
                return Err(AeroError::NonFinite {
                    what: "a polar-fit input".into(),
                    value: v.re(),
                });
            }
        }
        if !cd_par.is_finite() {
            return Err(AeroError::NonFinite {
                what: "the parasite drag".into(),
                value: cd_par,
            });
        }
        let da = a2 - a1;
        if da.re().abs() <= f64::EPSILON * (a1.re().abs() + a2.re().abs()) {
            return Err(AeroError::PolarFit(format!(
                "the two angles of attack are equal ({} rad)",
                a1.re()
            )));
        }
        let dcl2 = cl2 * cl2 - cl1 * cl1;
        if dcl2.re().abs() <= 1e-12 * (cl1.re().powi(2) + cl2.re().powi(2)) {
            return Err(AeroError::PolarFit(format!(
                "CL1² = CL2² (CL1 = {}, CL2 = {}), so k cannot be determined",
                cl1.re(),
                cl2.re()
            )));
        }
        let cl_alpha = (cl2 - cl1) / da;
        let cl0 = cl1 - a1 * cl_alpha;
        let k = (cd2 - cd1) / dcl2;
        let cd0_vlm = cd1 - k * cl1 * cl1;
        Ok(Self {
            cl_alpha,
            cl0,
            k,
            cd0_vlm,
            cd_par,
        })
    }

    /// Lift coefficient of the fit, `CL_α α + CL₀`.
    pub fn cl(&self, alpha: D) -> D {
        self.cl_alpha * alpha + self.cl0
    }

    /// Total drag coefficient at a lift coefficient, `CD0_vlm + CD_par + k CL²`.
    pub fn cd(&self, cl: D) -> D {
        self.cd0_vlm + self.k * cl * cl + self.cd_par
    }

    /// The VLM part of the fitted drag (no parasite drag), `CD0_vlm + k CL²`.
    pub fn cd_vlm(&self, cl: D) -> D {
        self.cd0_vlm + self.k * cl * cl
    }

    /// Lift and drag `(½ ρ v² S CL, ½ ρ v² S CD)` at angle of attack `alpha`.
    pub fn forces(&self, rho: D, v: D, s: D, alpha: D) -> (D, D) {
        let q = rho * v * v * 0.5;
        let cl = self.cl(alpha);
        (q * s * cl, q * s * self.cd(cl))
    }
}

impl<D: LinearSolveDual + Copy> PolarFit<D> {
    /// The fit from two analyses of one lattice (one factorisation) at `alpha1`, `alpha2`
    /// (rad), with the Trefftz-plane induced drag as the VLM drag.
    pub fn from_vlm(
        vlm: &Vlm<D>,
        alpha1: f64,
        alpha2: f64,
        cd_par: f64,
    ) -> Result<Self, AeroError> {
        let s1 = vlm.analyse(D::from(alpha1))?;
        let s2 = vlm.analyse(D::from(alpha2))?;
        Self::from_points((s1.alpha, s1.cl, s1.cdi), (s2.alpha, s2.cl, s2.cdi), cd_par)
    }
}

impl<D: LinearSolveDual + Copy> PolarFit<D> {
    /// [`PolarFit::from_vlm`] on the all-`f64` derivative path ([`FastVlm`]).
    pub fn from_vlm_fast(
        vlm: &FastVlm<D>,
        alpha1: f64,
        alpha2: f64,
        cd_par: f64,
    ) -> Result<Self, AeroError> {
        let s1 = vlm.analyse(D::from(alpha1))?;
        let s2 = vlm.analyse(D::from(alpha2))?;
        Self::from_points((s1.alpha, s1.cl, s1.cdi), (s2.alpha, s2.cl, s2.cdi), cd_par)
    }
}
