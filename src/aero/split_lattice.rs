//! The lattice geometry of [`super::lattice::Lattice`] (Katz & Plotkin, "Low-Speed
//! Aerodynamics", 2nd ed., §12.1: quarter-chord leg points, three-quarter-chord
//! collocation points, unit normals from the cross product of the panel diagonals) built
//! directly as real parts and derivative matrices ([`Split`]) from the split mesh corners,
//! for [`super::fast_vlm::FastVlm`]: no dual arithmetic.
//!
//! The leg and collocation points are linear in the corners, so their derivatives are the
//! same combinations of the corners' derivatives; the normal `n = c/|c|`,
//! `c = (p₀₁ − p₁₀) × (p₁₁ − p₀₀)`, has `ṅ = ċ/|c| − c (c·ċ)/|c|³` with
//! `ċ = u̇ × v + u × v̇` (forward mode by hand, Griewank & Walther, "Evaluating
//! Derivatives", 2nd ed., §3.1).

use faer::Mat;

use super::error::AeroError;
use super::fast_vlm::{n_directions, split, Split};
use super::linsolve::LinearSolveDual;
use super::mesh::Mesh;
use super::vortex::{add, cross, dot, lerp, scale, sub, V3};

/// Leg points, collocation points and normals of `mesh` (the order of
/// [`super::lattice::Lattice`]) with their derivatives in the directions the corners carry.
/// Error: a panel with a zero or non-finite normal.
pub(crate) fn split_lattice<D: LinearSolveDual + Copy>(
    mesh: &Mesh<D>,
) -> Result<(Split, Split, Split), AeroError> {
    let (ns, nc) = (mesh.n_span(), mesh.n_chord());
    let corners: Vec<V3<D>> = (0..=ns)
        .flat_map(|j| (0..=nc).map(move |k| mesh.point(j, k)))
        .collect();
    let n = n_directions(&corners);
    let p = split(&corners, n);
    let at = |j: usize, k: usize| j * (nc + 1) + k;
    let nl = (ns + 1) * nc;
    let np = ns * nc;
    let split_of = |re: Vec<V3<f64>>| {
        let m = re.len();
        Split {
            re,
            d: Mat::zeros(3 * m, n),
        }
    };
    let mut legs = split_of(
        (0..=ns)
            .flat_map(|j| (0..nc).map(move |k| (j, k)))
            .map(|(j, k)| lerp(p.re[at(j, k)], p.re[at(j, k + 1)], 0.25))
            .collect(),
    );
    // Per panel: the corners, the diagonals u, v, c = u × v and 1/|c|.
    let mut panels = Vec::with_capacity(np);
    let (mut colloc_re, mut normal_re) = (Vec::with_capacity(np), Vec::with_capacity(np));
    for j in 0..ns {
        for k in 0..nc {
            let ix = [at(j, k), at(j, k + 1), at(j + 1, k), at(j + 1, k + 1)];
            let [p00, p01, p10, p11] = ix.map(|i| p.re[i]);
            colloc_re.push(scale(add(lerp(p00, p01, 0.75), lerp(p10, p11, 0.75)), 0.5));
            let (u, v) = (sub(p01, p10), sub(p11, p00));
            let cn = cross(u, v);
            let len = dot(cn, cn).sqrt();
            if len <= 0.0 || !len.is_finite() {
                return Err(AeroError::NonFinite {
                    what: format!("the normal of panel (strip {j}, chordwise {k})"),
                    value: len,
                });
            }
            let inv = 1.0 / len;
            normal_re.push(scale(cn, inv));
            panels.push((ix, u, v, cn, inv));
        }
    }
    let mut colloc = split_of(colloc_re);
    let mut normal = split_of(normal_re);
    // One derivative direction at a time: contiguous columns (row 3m + c: coordinate c of
    // point m).
    for q in 0..n {
        let dp = p.d.col_as_slice(q);
        let pt = |i: usize| [dp[3 * i], dp[3 * i + 1], dp[3 * i + 2]];
        let dl = legs.d.col_as_slice_mut(q);
        for j in 0..=ns {
            for k in 0..nc {
                let v = lerp(pt(at(j, k)), pt(at(j, k + 1)), 0.25);
                dl[3 * (j * nc + k)..3 * (j * nc + k) + 3].copy_from_slice(&v);
            }
        }
        let dc = colloc.d.col_as_slice_mut(q);
        for (m, (ix, ..)) in panels.iter().enumerate() {
            let (d00, d01, d10, d11) = (pt(ix[0]), pt(ix[1]), pt(ix[2]), pt(ix[3]));
            let v = scale(add(lerp(d00, d01, 0.75), lerp(d10, d11, 0.75)), 0.5);
            dc[3 * m..3 * m + 3].copy_from_slice(&v);
        }
        let dn = normal.d.col_as_slice_mut(q);
        for (m, (ix, u, v, cn, inv)) in panels.iter().enumerate() {
            let (d00, d01, d10, d11) = (pt(ix[0]), pt(ix[1]), pt(ix[2]), pt(ix[3]));
            let (du, dv) = (sub(d01, d10), sub(d11, d00));
            let dcn = add(cross(du, *v), cross(*u, dv));
            let dinv = -dot(*cn, dcn) * inv * inv * inv;
            let w = add(scale(dcn, *inv), scale(*cn, dinv));
            dn[3 * m..3 * m + 3].copy_from_slice(&w);
        }
    }
    debug_assert_eq!(legs.re.len(), nl);
    Ok((legs, colloc, normal))
}
