//! Panel geometry of the horseshoe lattice (Katz & Plotkin, "Low-Speed Aerodynamics",
//! 2nd ed., §12.1), shared by [`super::vlm::Vlm`] and [`super::fast_vlm::FastVlm`]: the
//! quarter-chord leg points, the collocation points at three-quarter chord and the unit
//! normals from the cross product of the panel diagonals.

use num_dual::DualNum;

use super::error::AeroError;
use super::mesh::Mesh;
use super::vortex::{add, cross, dot, lerp, scale, sub, V3};

/// The geometric inputs of the influence matrix.
#[derive(Clone, Debug)]
pub struct Lattice<D> {
    /// Chordwise panels per strip.
    pub n_chord: usize,
    /// Quarter-chord points of the panels' side edges, `(j, k)` at `j n_chord + k`
    /// (`j = 0..=n_span`): panel `p` has its bound segment from `legs[p]` (inboard) to
    /// `legs[p + n_chord]` (outboard), and its trailing legs start there.
    pub legs: Vec<V3<D>>,
    /// Collocation points, per panel (spanwise midpoint of the three-quarter-chord line).
    pub colloc: Vec<V3<D>>,
    /// Unit panel normals, per panel.
    pub normal: Vec<V3<D>>,
}

impl<D: DualNum<Primitive = f64> + Copy> Lattice<D> {
    /// The lattice of a mesh. Error: a panel with a zero or non-finite normal.
    pub fn new(mesh: &Mesh<D>) -> Result<Self, AeroError> {
        let (ns, nc) = (mesh.n_span(), mesh.n_chord());
        let mut legs = Vec::with_capacity((ns + 1) * nc);
        for j in 0..=ns {
            for k in 0..nc {
                legs.push(lerp(mesh.point(j, k), mesh.point(j, k + 1), 0.25));
            }
        }
        let np = ns * nc;
        let (mut colloc, mut normal) = (Vec::with_capacity(np), Vec::with_capacity(np));
        for j in 0..ns {
            for k in 0..nc {
                let (p00, p01) = (mesh.point(j, k), mesh.point(j, k + 1));
                let (p10, p11) = (mesh.point(j + 1, k), mesh.point(j + 1, k + 1));
                colloc.push(scale(
                    add(lerp(p00, p01, 0.75), lerp(p10, p11, 0.75)),
                    D::from(0.5),
                ));
                // n = (inboard TE − outboard LE) × (outboard TE − inboard LE), normalised.
                let n = cross(sub(p01, p10), sub(p11, p00));
                let len = dot(n, n).sqrt();
                if len.re() <= 0.0 || !len.re().is_finite() {
                    return Err(AeroError::NonFinite {
                        what: format!("the normal of panel (strip {j}, chordwise {k})"),
                        value: len.re(),
                    });
                }
                normal.push(scale(n, len.recip()));
            }
        }
        Ok(Self {
            n_chord: nc,
            legs,
            colloc,
            normal,
        })
    }

    /// Number of panels.
    pub fn n_panels(&self) -> usize {
        self.colloc.len()
    }

    /// Inboard end of panel `p`'s bound segment.
    pub fn a(&self, p: usize) -> V3<D> {
        self.legs[p]
    }

    /// Outboard end of panel `p`'s bound segment.
    pub fn b(&self, p: usize) -> V3<D> {
        self.legs[p + self.n_chord]
    }
}
