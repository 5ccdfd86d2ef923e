//! Horseshoe vortex-lattice method (Katz & Plotkin, "Low-Speed Aerodynamics", 2nd ed.,
//! §12.1 and §12.3), on the starboard half wing with the mirror image for symmetry.
//!
//! - Bound vortex on each panel's quarter-chord line, collocation point at the panel's
//!   three-quarter chord (spanwise midpoint), trailing legs to +∞ along +x.
//! - Exact boundary condition: `(V∞ + v) · n = 0` at every collocation point, with
//!   `V∞ = (cos α, 0, sin α)` and `n` the panel normal from the cross product of its diagonals.
//! - Lift by Kutta–Joukowski on the bound segments (`ρ Γ V∞ × l`, perpendicular to `V∞`).
//! - Induced drag in the Trefftz plane from the trailing-vortex sheet (2-D line vortices,
//!   mirror included); the near-field value from the bound-vortex forces with the induced
//!   velocities is available beside it ([`Vlm::near_field_cdi`]).
//!
//! Everything is nondimensional with `ρ = |V∞| = 1`. The influence matrix does not depend on
//! α (the wake is fixed along +x), so it is built and factored once per mesh and every
//! analysis at another angle of attack costs one solve.
//!
//! Cost: assembling the `N × N` influence matrix (`N` panels on the half wing) dominates.
//! With `D = DualSVec64<10>` every Biot–Savart operation carries ten directions, so the
//! derivatives cost many times the `f64` analysis. For derivatives use
//! [`super::fast_vlm::FastVlm`] (same results, all `O(N²)` work in `f64`; figures in
//! docs/benchmarks.md).

use num_dual::DualNum;

use super::error::{check_angle, AeroError};
use super::lattice::Lattice;
use super::linsolve::{DualLu, LinearSolveDual};
use super::mesh::Mesh;
use super::vortex::{
    add, cross, dot, lerp, mirror, scale, segment, segment_normal, semi_infinite_x, sub, V3,
};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// The load on one spanwise strip (all chordwise panels between two stations).
#[derive(Clone, Debug)]
pub struct StripLoad<D> {
    /// Spanwise midpoint of the strip (m).
    pub y: D,
    /// Strip width (m).
    pub width: D,
    /// Mean section chord of the strip (m).
    pub chord: D,
    /// Strip circulation `Σ_k Γ_k` (per unit freestream speed, m).
    pub circulation: D,
    /// Sectional lift times chord, `cl c = 2 L' / (ρ V²)` (m).
    pub cl_c: D,
    /// Sectional lift coefficient `cl c / c`.
    pub cl: D,
}

/// The result of one analysis at one angle of attack.
#[derive(Clone, Debug)]
pub struct VlmSolution<D> {
    /// Angle of attack (rad).
    pub alpha: D,
    /// Panel circulations per unit freestream speed, panel `(j, k)` at `j n_chord + k`.
    pub circulation: Vec<D>,
    /// Lift coefficient (Kutta–Joukowski on the bound segments, both halves).
    pub cl: D,
    /// Induced-drag coefficient in the Trefftz plane.
    pub cdi: D,
    /// Span efficiency `e = CL² / (π AR CDi)`.
    pub span_efficiency: D,
    /// Spanwise lift distribution, root to tip.
    pub strips: Vec<StripLoad<D>>,
}

/// A vortex lattice with its influence matrix built and factored.
pub struct Vlm<D> {
    mesh: Mesh<D>,
    /// Bound-segment ends (inboard `a`, outboard `b`), per panel.
    a: Vec<V3<D>>,
    b: Vec<V3<D>>,
    /// Quarter-chord points of the panels' side edges, `(j, k)` at `j n_chord + k`: the
    /// trailing legs start there.
    legs: Vec<V3<D>>,
    colloc: Vec<V3<D>>,
    normal: Vec<V3<D>>,
    lu: DualLu<D>,
    area: D,
}

impl<D: LinearSolveDual + Copy> Vlm<D> {
    /// Builds the panels, the influence matrix `A_ip = v_p(x_i) · n_i` (unit horseshoe `p`
    /// and its mirror image at collocation point `i`) and its factorisation.
    pub fn new(mesh: Mesh<D>) -> Result<Self, AeroError> {
        let nc = mesh.n_chord();
        let Lattice {
            legs,
            colloc,
            normal,
            ..
        } = Lattice::new(&mesh)?;
        let np = colloc.len();
        let a: Vec<V3<D>> = legs[..np].to_vec();
        let b: Vec<V3<D>> = legs[nc..nc + np].to_vec();
        let mat = influence_matrix(&legs, &colloc, &normal, nc);
        let lu = DualLu::new(mat, np)?;
        let area = mesh.area();
        Ok(Self {
            mesh,
            a,
            b,
            legs,
            colloc,
            normal,
            lu,
            area,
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

    /// Collocation points, per panel.
    pub fn collocation_points(&self) -> &[V3<D>] {
        &self.colloc
    }

    /// Analysis at angle of attack `alpha` (rad): circulations from `A Γ = −V∞ · n`, then
    /// the lift, the Trefftz-plane induced drag and the spanwise loading.
    pub fn analyse(&self, alpha: D) -> Result<VlmSolution<D>, AeroError> {
        check_angle(alpha.re())?;
        let (sa, ca) = alpha.sin_cos();
        let vinf = [ca, D::zero(), sa];
        let rhs: Vec<D> = self.normal.iter().map(|n| -dot(vinf, *n)).collect();
        let gamma = self.lu.solve(&rhs)?;
        Ok(solution(
            &self.mesh, &self.a, &self.b, self.area, alpha, gamma,
        ))
    }

    /// Near-field induced drag of a solution: the Kutta–Joukowski forces on the bound segments
    /// `ρ Γ (v × l)` with `v` the velocity induced at each bound segment's midpoint by all
    /// other vortices (mirror included; a straight segment induces nothing on itself),
    /// projected on the freestream direction. Costs one more `O(N²)` sweep, so it is separate
    /// from [`Vlm::analyse`].
    pub fn near_field_cdi(&self, sol: &VlmSolution<D>) -> D {
        let gamma = &sol.circulation;
        let nc = self.mesh.n_chord();
        let (sa, ca) = sol.alpha.sin_cos();
        let vhat = [ca, D::zero(), sa];
        let mut q = vec![[D::zero(); 3]; self.legs.len()];
        let mut sum = D::zero();
        for p in 0..gamma.len() {
            let mid = lerp(self.a[p], self.b[p], 0.5);
            leg_pairs(mid, &self.legs, &mut q);
            let mut v = [D::zero(); 3];
            for r in 0..gamma.len() {
                let mut u = lattice_velocity(mid, self.a[r], self.b[r], q[r + nc], q[r]);
                if r == p {
                    u = sub(u, segment(mid, self.a[r], self.b[r]));
                }
                v = add(v, scale(u, gamma[r]));
            }
            let l = sub(self.b[p], self.a[p]);
            sum += gamma[p] * dot(cross(v, l), vhat);
        }
        sum * 4.0 / self.area
    }
}

/// `q_l = v_leg(l) − v_leg(l')` at `x` for every leg point `l` and its mirror image `l'`: the
/// trailing legs of a horseshoe and its image enter the velocity only through these pairs.
fn leg_pairs<D: DualNum<Primitive = f64> + Copy>(x: V3<D>, legs: &[V3<D>], q: &mut [V3<D>]) {
    for (qi, l) in q.iter_mut().zip(legs) {
        *qi = sub(semi_infinite_x(x, *l), semi_infinite_x(x, mirror(*l)));
    }
}

/// Velocity at `x` of a unit horseshoe `a → b` plus its mirror image (bound `b' → a'`), given
/// the leg pairs at its outboard (`qb`) and inboard (`qa`) ends.
#[inline]
fn lattice_velocity<D: DualNum<Primitive = f64> + Copy>(
    x: V3<D>,
    a: V3<D>,
    b: V3<D>,
    qb: V3<D>,
    qa: V3<D>,
) -> V3<D> {
    let bound = add(segment(x, a, b), segment(x, mirror(b), mirror(a)));
    add(bound, sub(qb, qa))
}

/// The outputs of an analysis from its circulations (shared by [`Vlm`] and
/// [`super::fast_vlm::FastVlm`]): lift by Kutta–Joukowski on the bound segments, the
/// Trefftz-plane induced drag, the span efficiency and the strip loads.
pub(crate) fn solution<D: DualNum<Primitive = f64> + Copy>(
    mesh: &Mesh<D>,
    a: &[V3<D>],
    b: &[V3<D>],
    area: D,
    alpha: D,
    gamma: Vec<D>,
) -> VlmSolution<D> {
    let cdi = trefftz_cdi(mesh, area, &gamma);
    let dy: Vec<D> = a.iter().zip(b).map(|(a, b)| b[1] - a[1]).collect();
    solution_with_cdi(mesh, &dy, area, alpha, gamma, cdi)
}

/// [`solution`] from the spanwise extents `dy_p = (b_p − a_p)_y` of the bound segments
/// (all the lift and the strip loads need of them), with the induced drag `cdi` computed
/// by the caller.
pub(crate) fn solution_with_cdi<D: DualNum<Primitive = f64> + Copy>(
    mesh: &Mesh<D>,
    dy: &[D],
    area: D,
    alpha: D,
    gamma: Vec<D>,
    cdi: D,
) -> VlmSolution<D> {
    let cl = lift_coefficient(dy, area, &gamma);
    let ar = mesh.aspect_ratio();
    let span_efficiency = cl * cl / (ar * cdi * std::f64::consts::PI);
    let strips = strips(mesh, dy, &gamma);
    VlmSolution {
        alpha,
        circulation: gamma,
        cl,
        cdi,
        span_efficiency,
        strips,
    }
}

/// `CL = 4 Σ_p Γ_p (b_p − a_p)_y / S` (both halves, ρ = V = 1).
pub(crate) fn lift_coefficient<D: DualNum<Primitive = f64> + Copy>(
    dy: &[D],
    area: D,
    gamma: &[D],
) -> D {
    let lift_half = (0..gamma.len()).fold(D::zero(), |acc, p| acc + gamma[p] * dy[p]);
    lift_half * 4.0 / area
}

fn strips<D: DualNum<Primitive = f64> + Copy>(
    mesh: &Mesh<D>,
    dy: &[D],
    gamma: &[D],
) -> Vec<StripLoad<D>> {
    let nc = mesh.n_chord();
    (0..mesh.n_span())
        .map(|j| {
            let (y0, y1) = (mesh.y(j), mesh.y(j + 1));
            let width = y1 - y0;
            let (mut g, mut l) = (D::zero(), D::zero());
            let range = j * nc..(j + 1) * nc;
            for (gp, d) in gamma[range.clone()].iter().zip(&dy[range]) {
                g += *gp;
                l += *gp * *d;
            }
            let cl_c = l * 2.0 / width;
            let chord = (mesh.chord(j) + mesh.chord(j + 1)) * 0.5;
            StripLoad {
                y: (y0 + y1) * 0.5,
                width,
                chord,
                circulation: g,
                cl_c,
                cl: cl_c / chord,
            }
        })
        .collect()
}

/// Trefftz-plane induced drag from the trailing-vortex sheet, projected on the plane
/// z = 0 (no dihedral; the twist moves the legs by a fraction of a chord at most). Far
/// downstream the legs at station `j` are one 2-D line vortex of strength
/// `σ_j = G_{j−1} − G_j` (`G` the strip circulations, `G_{−1} = G_n = 0`), mirrored as
/// `−σ_j` at `−y_j`. With the normal-wash `w_i` at each strip's midpoint,
/// `D = −(ρ/2) Σ G_i w_i Δy_i` over both halves (Katz & Plotkin §8.3 and §12.3).
fn trefftz_cdi<D: DualNum<Primitive = f64> + Copy>(mesh: &Mesh<D>, area: D, gamma: &[D]) -> D {
    let (g, y) = trefftz_inputs(mesh, gamma);
    trefftz_strips(&g, &y, area)
}

/// The strip circulations `G_j = Σ_k Γ_(j,k)` and the stations `y_j` of [`trefftz_cdi`].
pub(crate) fn trefftz_inputs<D: DualNum<Primitive = f64> + Copy>(
    mesh: &Mesh<D>,
    gamma: &[D],
) -> (Vec<D>, Vec<D>) {
    let nc = mesh.n_chord();
    let ns = mesh.n_span();
    let g: Vec<D> = (0..ns)
        .map(|j| {
            gamma[j * nc..(j + 1) * nc]
                .iter()
                .fold(D::zero(), |a, b| a + *b)
        })
        .collect();
    let y: Vec<D> = (0..=ns).map(|j| mesh.y(j)).collect();
    (g, y)
}

/// [`trefftz_cdi`] from the strip circulations `g` (`n` values) and the stations `y`
/// (`n + 1` values).
pub(crate) fn trefftz_strips<D: DualNum<Primitive = f64> + Copy>(g: &[D], y: &[D], area: D) -> D {
    let ns = g.len();
    let sigma: Vec<D> = (0..=ns)
        .map(|j| {
            let inboard = if j > 0 { g[j - 1] } else { D::zero() };
            let outboard = if j < ns { g[j] } else { D::zero() };
            inboard - outboard
        })
        .collect();
    let mut sum = D::zero();
    for i in 0..ns {
        let ym = (y[i] + y[i + 1]) * 0.5;
        // w = σ / (2π (y_m − y_j)) from the vortex at y_j, −σ / (2π (y_m + y_j)) from its image.
        let w = (0..=ns).fold(D::zero(), |acc, j| {
            acc + sigma[j] * ((ym - y[j]).recip() - (ym + y[j]).recip())
        }) / TWO_PI;
        sum += g[i] * w * (y[i + 1] - y[i]);
    }
    -sum * 2.0 / area
}

/// The row-major influence matrix `A_ip = v_p(x_i) · n_i` (unit horseshoe `p` and its mirror
/// image at collocation point `i`), panel `p`'s bound segment from `legs[p]` to
/// `legs[p + nc]`.
pub(crate) fn influence_matrix<D: DualNum<Primitive = f64> + Copy>(
    legs: &[V3<D>],
    colloc: &[V3<D>],
    normal: &[V3<D>],
    nc: usize,
) -> Vec<D> {
    let np = colloc.len();
    let mut mat = Vec::with_capacity(np * np);
    let mut q = vec![[D::zero(); 3]; legs.len()];
    let mut qn = vec![D::zero(); legs.len()];
    for i in 0..np {
        let (x, n) = (colloc[i], normal[i]);
        leg_pairs(x, legs, &mut q);
        for (qni, qi) in qn.iter_mut().zip(&q) {
            *qni = dot(*qi, n);
        }
        for p in 0..np {
            let (a, b) = (legs[p], legs[p + nc]);
            let bound = segment_normal(x, a, b, n) + segment_normal(x, mirror(b), mirror(a), n);
            mat.push(bound + qn[p + nc] - qn[p]);
        }
    }
    mat
}
