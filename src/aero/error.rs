//! Errors of the aerodynamics module: bad input (a planform that cannot be meshed, a singular
//! system), never outcomes. Every message names the offending quantity and its value.

use thiserror::Error;

/// Why a planform, a mesh, a vortex-lattice analysis or a polar fit could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AeroError {
    /// A chord at a mesh station is zero or negative (or not a number).
    #[error(
        "the chord is {value} m at spanwise station {station} (y = {y} m); every chord must be positive \
         (check the chord control points: a B-spline can dip below zero between them)"
    )]
    NonPositiveChord { station: usize, y: f64, value: f64 },
    /// The half span is zero, negative or not finite.
    #[error("the half span is {value} m; it must be positive and finite")]
    NonPositiveSpan { value: f64 },
    /// A mesh with no panels in one direction.
    #[error("the mesh needs at least one {direction} panel, but {count} were requested")]
    NoPanels {
        direction: &'static str,
        count: usize,
    },
    /// A control-point vector whose length does not match its B-spline basis.
    #[error("{what} has {got} control points, but its B-spline basis has {expected} functions")]
    ControlPointCount {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A geometric input that is NaN or infinite.
    #[error("{what} is {value}, which is not a finite number")]
    NonFinite { what: String, value: f64 },
    /// Spanwise stations that do not start at the root or do not increase.
    #[error("spanwise station {station} is at y = {y} m, but stations must start at y >= 0 and increase strictly")]
    BadStations { station: usize, y: f64 },
    /// The B-spline basis could not be built (bad knots or order).
    #[error("the B-spline basis could not be built: {0}")]
    Basis(String),
    /// The influence matrix has a zero (or non-finite) pivot.
    #[error(
        "the vortex-lattice influence matrix is singular: pivot {pivot} is {value} \
         (check the mesh for collapsed or coincident panels)"
    )]
    SingularMatrix { pivot: usize, value: f64 },
    /// A sweep whose angles are not finite, whose step is not positive, whose end is
    /// below its start or which has too many angles.
    #[error("{0}")]
    BadSweep(String),
    /// Arrays whose sizes do not fit together (a programming error of the caller).
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// The two analyses of a polar fit cannot determine its coefficients.
    #[error("the polar fit is undetermined: {0}")]
    PolarFit(String),
}

/// `Ok` for a finite angle of attack (rad), else [`AeroError::NonFinite`] naming it.
pub fn check_angle(alpha: f64) -> Result<(), AeroError> {
    if alpha.is_finite() {
        Ok(())
    } else {
        Err(AeroError::NonFinite {
            what: "the angle of attack".into(),
            value: alpha,
        })
    }
}
