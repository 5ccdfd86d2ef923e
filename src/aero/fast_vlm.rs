//! The vortex lattice with exact shape derivatives at a cost independent of the derivative
//! machinery inside the `O(N²)` loops: everything `O(N²)` runs in `f64`, the dual numbers
//! appear only in the `O(N)` geometry and outputs.
//!
//! Method (direct forward sensitivities with hand-written local adjoints; Griewank &
//! Walther, "Evaluating Derivatives", 2nd ed., §15.1 for the linear system, §3.2 for the
//! kernels): with `A(g) Γ = b(g)`, `g` the lattice geometry (leg points, collocation points,
//! normals) and `ġ_k` its derivative in shape direction `k`,
//!
//! 0. the geometry comes straight from the split mesh corners as real parts and
//!    derivative matrices ([`super::split_lattice`]: no dual arithmetic);
//! 1. `A₀ = A(g₀)` is assembled (the values only, [`influence_matrix`], as the `f64`
//!    analysis does) and factored once in `f64` (faer LU, [`DualLu`]);
//! 2. `Γ_x = A₀⁻¹(−n_x)` and `Γ_z = A₀⁻¹(−n_z)`: since `V∞ = (cos α, 0, sin α)`, every
//!    angle of attack is `Γ(α) = cos α Γ_x + sin α Γ_z`, and likewise its derivatives;
//! 3. one more `f64` sweep over the matrix evaluates each kernel's gradient with respect to
//!    its own inputs ([`super::lanes`]: the kernels of [`super::kernel_grad`] on several
//!    leg points at once, SIMD with run-time dispatch; the distances from a collocation
//!    point to every leg point shared by the kernels of its row) and accumulates, per row
//!    `i` and seed `s ∈ {x, z}`, `∂(A Γ_s)_i/∂g` — the collocation point and normal of row
//!    `i` as 3-vectors, the leg points as a dense row of `H_s` (without the y coordinates
//!    when no leg or collocation point moves in y, as with a fixed span); nothing per entry
//!    is stored;
//! 4. `(Ȧ_k Γ_s)_i = ∂(AΓ_s)_i/∂g · ġ_k`: per block of 32 rows one matrix product
//!    `H_s Ġ_legs` plus `O(N n)` dot products, then all `2n` right-hand sides
//!    `ḃ_s,k − Ȧ_k Γ_s` in one multi-column solve with the same factorisation;
//! 5. the outputs as in [`super::vlm`], the Trefftz drag in `f64` with its gradient by hand
//!    ([`super::trefftz_grad`]).
//!
//! Compared with [`super::vlm::Vlm`] over `DualSVec64<n>` the result is the same to rounding
//! (tested in `tests/aero/fast.rs`), and the derivative work per matrix entry is one local
//! gradient whatever `n` is.
//!
//! Cost: the `f64` value sweep (scalar) and the LU are those of the `f64` analysis; on top
//! of them come the gradient sweep of step 3, the matrix products and the multi-column
//! solve of step 4, and the `O(N)` geometry and outputs. The figures (`cargo bench --bench
//! vlm`) are in docs/benchmarks.md.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

use super::error::{check_angle, AeroError};
use super::lanes::RowSweep;
use super::linsolve::{DualLu, LinearSolveDual};
use super::mesh::Mesh;
use super::split_lattice::split_lattice;
use super::trefftz_grad::trefftz_strips_fast;
use super::vlm::{influence_matrix, solution_with_cdi, trefftz_inputs, VlmSolution};
use super::vortex::V3;

/// Real parts and derivative parts of a list of points: `re[m]`, and `d` with row `3m + c`
/// holding the `n` derivatives of coordinate `c` of point `m`.
pub(crate) struct Split {
    pub re: Vec<V3<f64>>,
    pub d: Mat<f64>,
}

pub(crate) fn split<D: LinearSolveDual + Copy>(pts: &[V3<D>], n: usize) -> Split {
    let mut d = Mat::<f64>::zeros(3 * pts.len(), n);
    let mut buf = vec![0.0; n];
    let re = pts
        .iter()
        .enumerate()
        .map(|(m, p)| {
            for c in 0..3 {
                p[c].derivative_parts(&mut buf);
                for (k, v) in buf.iter().enumerate() {
                    d[(3 * m + c, k)] = *v;
                }
            }
            [p[0].re(), p[1].re(), p[2].re()]
        })
        .collect();
    Split { re, d }
}

/// The number of derivative directions carried by a list of points.
pub(crate) fn n_directions<D: LinearSolveDual + Copy>(pts: &[V3<D>]) -> usize {
    pts.iter()
        .map(|p| D::n_directions(&p[..]))
        .max()
        .unwrap_or(0)
}

/// The `f64` core: the factored matrix, `Γ_x`, `Γ_z` and their derivatives (`N × n`).
pub(crate) struct RealSolve {
    pub lu: DualLu<f64>,
    pub gamma: [Vec<f64>; 2],
    pub dgamma: [Mat<f64>; 2],
}

/// Rows of the adjoint-weighted gradient matrix `H_s` held at once (then one matrix
/// product with the leg points' derivatives): bounded memory, blocked product.
const ROW_BLOCK: usize = 32;

/// Steps 1–4 of the module documentation for the split geometry.
pub(crate) fn real_solve(
    legs: &Split,
    colloc: &Split,
    normal: &Split,
    nc: usize,
) -> Result<RealSolve, AeroError> {
    let np = colloc.re.len();
    let nl = legs.re.len();
    let n = legs.d.ncols();
    let mat = influence_matrix(&legs.re, &colloc.re, &normal.re, nc);
    let lu = DualLu::new(mat, np)?;
    let mut g = Mat::<f64>::from_fn(np, 2, |i, s| -normal.re[i][2 * s]);
    lu.solve_real_in_place(g.as_mut());
    let gamma: [Vec<f64>; 2] = std::array::from_fn(|s| (0..np).map(|i| g[(i, s)]).collect());
    for (i, v) in gamma.iter().flatten().enumerate() {
        if !v.is_finite() {
            return Err(AeroError::NonFinite {
                what: format!("circulation {}", i % np),
                value: *v,
            });
        }
    }
    if n == 0 {
        return Ok(RealSolve {
            lu,
            gamma,
            dgamma: [Mat::zeros(np, 0), Mat::zeros(np, 0)],
        });
    }
    // rhs[:, s n + k] = ḃ_s,k − Ȧ_k Γ_s, with b_s = −n_s (s = x, z). Row i of hb[s]
    // (row-major, coordinate-major within the row: coordinate coords[j] of leg point l at
    // j nl + l) is ∂(A Γ_s)_i/∂(leg coordinates); the row's own collocation point and normal
    // come back as 3-vectors. A coordinate whose derivatives are zero for every leg point
    // and collocation point (y, when the span is fixed) is left out of the sweep.
    let y_varies = (0..nl).any(|l| legs.d.row(3 * l + 1).iter().any(|v| *v != 0.0))
        || (0..np).any(|i| colloc.d.row(3 * i + 1).iter().any(|v| *v != 0.0));
    let coords: &[usize] = if y_varies { &[0, 1, 2] } else { &[0, 2] };
    let w = coords.len() * nl;
    let dlegs = Mat::<f64>::from_fn(w, n, |r, k| legs.d[(3 * (r % nl) + coords[r / nl], k)]);
    let mut rhs = Mat::<f64>::zeros(np, 2 * n);
    let mut hb = [vec![0.0; ROW_BLOCK * w], vec![0.0; ROW_BLOCK * w]];
    let mut sweep = RowSweep::new(&legs.re, [&gamma[0], &gamma[1]], nc);
    for i0 in (0..np).step_by(ROW_BLOCK) {
        let rows = ROW_BLOCK.min(np - i0);
        let [h0, h1] = &mut hb;
        for (r, (r0, r1)) in h0
            .chunks_exact_mut(w)
            .zip(h1.chunks_exact_mut(w))
            .take(rows)
            .enumerate()
        {
            let i = i0 + r;
            let (x, nrm) = (colloc.re[i], normal.re[i]);
            let g = if y_varies {
                sweep.row::<true>(x, nrm, [r0, r1])
            } else {
                sweep.row::<false>(x, nrm, [r0, r1])
            };
            for k in 0..n {
                let cd = &colloc.d.col_as_slice(k)[3 * i..3 * i + 3];
                let nd = &normal.d.col_as_slice(k)[3 * i..3 * i + 3];
                for s in 0..2 {
                    let mut v = -nd[2 * s];
                    for c in 0..3 {
                        v -= g.dx[s][c] * cd[c];
                        v -= g.dn[s][c] * nd[c];
                    }
                    rhs[(i, s * n + k)] = v;
                }
            }
        }
        for (s, h) in hb.iter().enumerate() {
            matmul(
                rhs.as_mut().submatrix_mut(i0, s * n, rows, n),
                Accum::Add,
                MatRef::from_row_major_slice(&h[..rows * w], rows, w),
                dlegs.as_ref(),
                -1.0,
                Par::Seq,
            );
        }
    }
    lu.solve_real_in_place(rhs.as_mut());
    let dgamma = [
        rhs.as_ref().subcols(0, n).to_owned(),
        rhs.as_ref().subcols(n, n).to_owned(),
    ];
    Ok(RealSolve { lu, gamma, dgamma })
}

/// A vortex lattice whose matrix work is all `f64`: the same analyses as
/// [`super::vlm::Vlm`] (same outputs, same derivatives to rounding), for any
/// [`LinearSolveDual`] type, at any angle of attack, from one factorisation and one
/// derivative sweep (module documentation).
pub struct FastVlm<D> {
    mesh: Mesh<D>,
    /// Spanwise extents of the bound segments, per panel.
    dy: Vec<D>,
    area: D,
    /// `Γ_x`, `Γ_z` with their derivatives.
    gamma: [Vec<D>; 2],
}

impl<D: LinearSolveDual + Copy> FastVlm<D> {
    /// Builds the lattice, factors its matrix and solves for the circulations of the two
    /// unit freestreams with their derivatives. Errors as [`super::vlm::Vlm::new`].
    pub fn new(mesh: Mesh<D>) -> Result<Self, AeroError> {
        let nc = mesh.n_chord();
        let (legs, colloc, normal) = split_lattice(&mesh)?;
        let n = legs.d.ncols();
        let rs = real_solve(&legs, &colloc, &normal, nc)?;
        let np = colloc.re.len();
        let mut buf = vec![0.0; n];
        let mut number = |re: f64, d: &Mat<f64>, row: usize| {
            for (k, v) in buf.iter_mut().enumerate() {
                *v = d[(row, k)];
            }
            D::from_parts(re, &buf)
        };
        let gamma = std::array::from_fn(|s| {
            (0..np)
                .map(|i| number(rs.gamma[s][i], &rs.dgamma[s], i))
                .collect()
        });
        // Spanwise extent of each bound segment, legs[p + nc]_y − legs[p]_y.
        let dy = (0..np)
            .map(|p| {
                let (i, o) = (3 * p + 1, 3 * (p + nc) + 1);
                for (k, v) in buf.iter_mut().enumerate() {
                    *v = legs.d[(o, k)] - legs.d[(i, k)];
                }
                D::from_parts(legs.re[p + nc][1] - legs.re[p][1], &buf)
            })
            .collect();
        let area = mesh.area();
        Ok(Self {
            mesh,
            dy,
            area,
            gamma,
        })
    }

    /// The mesh analysed.
    pub fn mesh(&self) -> &Mesh<D> {
        &self.mesh
    }

    /// Reference area: the projected area of both halves (m²).
    pub fn area(&self) -> D {
        self.area
    }

    /// Analysis at angle of attack `alpha` (rad): `Γ = cos α Γ_x + sin α Γ_z`, then the
    /// outputs of [`super::vlm::Vlm::analyse`], the induced drag in `f64` with its exact
    /// gradient ([`super::trefftz_grad`]). Costs `O(N + n_span²)`.
    pub fn analyse(&self, alpha: D) -> Result<VlmSolution<D>, AeroError> {
        check_angle(alpha.re())?;
        let (sa, ca) = alpha.sin_cos();
        let gamma: Vec<D> = self.gamma[0]
            .iter()
            .zip(&self.gamma[1])
            .map(|(gx, gz)| *gx * ca + *gz * sa)
            .collect();
        let (g, y) = trefftz_inputs(&self.mesh, &gamma);
        let cdi = trefftz_strips_fast(&g, &y, self.area);
        Ok(solution_with_cdi(
            &self.mesh, &self.dy, self.area, alpha, gamma, cdi,
        ))
    }
}
