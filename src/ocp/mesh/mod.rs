//! How good a grid is and how to make it better: the error estimate of a
//! solved transcription per segment ([`estimate`]), the ph refinement of a
//! phase's grid from it ([`refine_phase`]) and the seeding of a refined grid
//! from the previous solution ([`seed`]). The refinement loop itself (solve,
//! estimate, refine, re-solve) is the driver's.

mod error;
mod refine;
mod sample;

pub use error::estimate;
pub use refine::{refine_phase, seed, OrderLimits};
use serde::{Deserialize, Serialize};

/// The error estimate of one segment.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SegmentError {
    /// The segment's ends in phase tau (−1 at the phase's start, 1 at its end).
    pub tau: [f64; 2],
    pub order: usize,
    /// The largest relative error of its states (see [`estimate`]); NaN when
    /// the dynamics could not be evaluated between the nodes.
    pub error: f64,
    /// The state where it is largest.
    pub state: Option<String>,
}

/// The error estimate of one phase.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PhaseError {
    pub phase: String,
    /// The largest segment error.
    pub max_error: f64,
    pub segments: Vec<SegmentError>,
}

/// The largest error over the phases (NaN if any is NaN; 0 with no phases).
pub fn max_error(phases: &[PhaseError]) -> f64 {
    phases.iter().map(|p| p.max_error).fold(0.0, |a, b| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.max(b)
        }
    })
}
