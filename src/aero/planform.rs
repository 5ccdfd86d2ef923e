//! Wing planform from clamped B-splines of chord and x-shear in the normalised station
//! `eta = y / (b/2)` (Explorer benchmark, `spec/explorer.md` §1):
//!
//! - chord `c(eta) = Σ N_i(eta) P_i` and x-shear `s(eta) = Σ N_i(eta) S_i` (the basis is `f64`,
//!   [`crate::interp::bspline::BSplineBasis`], the control points are dual numbers);
//! - leading edge `x_le(eta) = 0.25 (c(0) − c(eta)) + s(eta)` (an unswept quarter-chord line
//!   when `s = 0`);
//! - twist linear from `twist_root` to `twist_tip` in `eta`, applied as a rotation of each
//!   section about its quarter chord; no dihedral, no camber.

use num_dual::DualNum;

use super::error::AeroError;
use super::mesh::{Mesh, Sections, Spacing};
use crate::interp::bspline::{least_squares_fit, BSplineBasis};

/// Stations of the Explorer chord table (m), `spec/explorer.md` §1.
pub const EXPLORER_Y: [f64; 7] = [0.0, 0.6, 3.5, 6.8, 8.8, 9.7, 10.0];
/// Chords of the Explorer chord table (m).
pub const EXPLORER_CHORD: [f64; 7] = [1.00, 1.00, 0.92, 0.72, 0.50, 0.36, 0.30];
/// The Explorer knot vector (clamped cubic, 5 control points).
pub const EXPLORER_KNOTS: [f64; 9] = [0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0];
/// Explorer half span (m).
pub const EXPLORER_HALF_SPAN: f64 = 10.0;
/// Explorer tip twist (rad): −2 deg, washout.
pub const EXPLORER_TWIST_TIP: f64 = -2.0 * std::f64::consts::PI / 180.0;

/// A B-spline wing planform (starboard half; the wing is symmetric).
#[derive(Clone, Debug)]
pub struct Planform<D> {
    /// Half span `b/2` (m).
    pub half_span: D,
    /// Chord control points (m), root first.
    pub chord_cp: Vec<D>,
    /// Leading-edge x-shear control points (m), root first.
    pub shear_cp: Vec<D>,
    /// The B-spline basis in `eta` shared by chord and shear.
    pub basis: BSplineBasis,
    /// Twist at the root (rad, nose up positive).
    pub twist_root: f64,
    /// Twist at the tip (rad).
    pub twist_tip: f64,
}

fn basis_error(e: impl std::fmt::Display) -> AeroError {
    AeroError::Basis(e.to_string())
}

/// The Explorer basis: clamped cubic on [0, 0, 0, 0, 0.5, 1, 1, 1, 1].
pub fn explorer_basis() -> Result<BSplineBasis, AeroError> {
    BSplineBasis::new(EXPLORER_KNOTS.to_vec(), 4).map_err(basis_error)
}

/// The Explorer baseline chord control points: the least-squares fit of the chord table at
/// its seven stations on the Explorer basis.
pub fn explorer_baseline_chord() -> Result<Vec<f64>, AeroError> {
    let eta: Vec<f64> = EXPLORER_Y.iter().map(|y| y / EXPLORER_HALF_SPAN).collect();
    least_squares_fit(&explorer_basis()?, &eta, &EXPLORER_CHORD).map_err(basis_error)
}

impl Planform<f64> {
    /// This planform in the number type `D`, each shape variable seeded by
    /// `seed(value, i)` with `i` counting the chord control points first, then
    /// the x-shear ones (the derivative directions of the gradient and Hessian
    /// paths); span and twist are constants.
    pub fn seeded<D: DualNum<Primitive = f64> + Copy>(
        &self,
        seed: impl Fn(f64, usize) -> D,
    ) -> Result<Planform<D>, AeroError> {
        let ncp = self.chord_cp.len();
        Planform::new(
            D::from(self.half_span),
            self.chord_cp
                .iter()
                .enumerate()
                .map(|(i, &v)| seed(v, i))
                .collect(),
            self.shear_cp
                .iter()
                .enumerate()
                .map(|(i, &v)| seed(v, ncp + i))
                .collect(),
            self.basis.clone(),
            self.twist_root,
            self.twist_tip,
        )
    }
}

impl<D: DualNum<Primitive = f64> + Copy> Planform<D> {
    /// A validated planform (see [`Planform::validate`]).
    pub fn new(
        half_span: D,
        chord_cp: Vec<D>,
        shear_cp: Vec<D>,
        basis: BSplineBasis,
        twist_root: f64,
        twist_tip: f64,
    ) -> Result<Self, AeroError> {
        let p = Self {
            half_span,
            chord_cp,
            shear_cp,
            basis,
            twist_root,
            twist_tip,
        };
        p.validate()?;
        Ok(p)
    }

    /// The Explorer planform with the given chord and x-shear control points: half span
    /// 10 m, the Explorer basis, twist 0 → −2 deg.
    pub fn explorer(chord_cp: Vec<D>, shear_cp: Vec<D>) -> Result<Self, AeroError> {
        Self::new(
            D::from(EXPLORER_HALF_SPAN),
            chord_cp,
            shear_cp,
            explorer_basis()?,
            0.0,
            EXPLORER_TWIST_TIP,
        )
    }

    /// Checks the span, the control-point counts and that every input is finite. (The chord
    /// sign is checked where it matters, at the mesh stations: [`Planform::sections`].)
    pub fn validate(&self) -> Result<(), AeroError> {
        let b = self.half_span.re();
        if !(b.is_finite() && b > 0.0) {
            return Err(AeroError::NonPositiveSpan { value: b });
        }
        let n = self.basis.n_points();
        for (what, cp) in [
            ("the chord", &self.chord_cp),
            ("the x-shear", &self.shear_cp),
        ] {
            if cp.len() != n {
                return Err(AeroError::ControlPointCount {
                    what,
                    expected: n,
                    got: cp.len(),
                });
            }
            if let Some((i, v)) = cp.iter().enumerate().find(|(_, v)| !v.re().is_finite()) {
                return Err(AeroError::NonFinite {
                    what: format!("{what} control point {i}"),
                    value: v.re(),
                });
            }
        }
        for (what, v) in [
            ("the root twist", self.twist_root),
            ("the tip twist", self.twist_tip),
        ] {
            if !v.is_finite() {
                return Err(AeroError::NonFinite {
                    what: what.into(),
                    value: v,
                });
            }
        }
        Ok(())
    }

    fn combine(&self, cp: &[D], eta: f64) -> D {
        self.basis
            .eval(eta)
            .iter()
            .zip(cp)
            .fold(D::zero(), |acc, (n, p)| acc + *p * *n)
    }

    /// Chord `c(eta)` (m).
    pub fn chord(&self, eta: f64) -> D {
        self.combine(&self.chord_cp, eta)
    }

    /// Leading-edge x-shear `s(eta)` (m).
    pub fn shear(&self, eta: f64) -> D {
        self.combine(&self.shear_cp, eta)
    }

    /// Leading edge `x_le(eta) = 0.25 (c(0) − c(eta)) + s(eta)` (m).
    pub fn x_le(&self, eta: f64) -> D {
        (self.chord(0.0) - self.chord(eta)) * 0.25 + self.shear(eta)
    }

    /// Twist `theta(eta)` (rad), linear from root to tip.
    pub fn twist(&self, eta: f64) -> f64 {
        self.twist_root + (self.twist_tip - self.twist_root) * eta
    }

    /// The sections at `n_span + 1` stations of the given spacing. Errors: no spanwise
    /// panels, a bad planform ([`Planform::validate`]), or a non-positive chord at a station
    /// (named with its index, y and value).
    pub fn sections(&self, n_span: usize, spacing: Spacing) -> Result<Sections<D>, AeroError> {
        self.validate()?;
        if n_span == 0 {
            return Err(AeroError::NoPanels {
                direction: "spanwise",
                count: 0,
            });
        }
        let eta = spacing.stations(n_span);
        let c0 = self.chord(0.0);
        let mut s = Sections {
            y: Vec::with_capacity(eta.len()),
            x_le: Vec::with_capacity(eta.len()),
            chord: Vec::with_capacity(eta.len()),
            twist: Vec::with_capacity(eta.len()),
        };
        for (j, &e) in eta.iter().enumerate() {
            let c = self.chord(e);
            let y = self.half_span * e;
            if c.re().is_nan() || c.re() <= 0.0 {
                return Err(AeroError::NonPositiveChord {
                    station: j,
                    y: y.re(),
                    value: c.re(),
                });
            }
            s.y.push(y);
            s.chord.push(c);
            s.x_le.push((c0 - c) * 0.25 + self.shear(e));
            s.twist.push(D::from(self.twist(e)));
        }
        Ok(s)
    }

    /// The vortex-lattice mesh: `n_span` spanwise panels with `spacing`, `n_chord` uniform
    /// chordwise panels.
    pub fn mesh(
        &self,
        n_span: usize,
        n_chord: usize,
        spacing: Spacing,
    ) -> Result<Mesh<D>, AeroError> {
        if n_chord == 0 {
            return Err(AeroError::NoPanels {
                direction: "chordwise",
                count: 0,
            });
        }
        Mesh::from_sections(&self.sections(n_span, spacing)?, n_chord)
    }
}
