//! Value, gradient and exact Hessian of CL, CDi and S of one analysis with respect to the
//! shape variables (the chord then the x-shear control points, [`vlm_hessians`]), and the
//! same for any seeding of the geometry ([`SecondOrderVlm`]: a mesh in `Dual2SVec64<K>`,
//! used by the NLP's static block with the chord, x-shear and twist control points and the
//! span as directions).
//!
//! Method (second-order adjoint, "forward over reverse"; Griewank & Walther, "Evaluating
//! Derivatives", 2nd ed., §§5.3 and 15.1). With `A(θ) Γ = b(θ)` and an output `F(Γ, θ)`:
//!
//! `∇²F = ∇²_θ F(Γ₀ + Γ'θ, θ) + Σ_i F_Γi Γ''_i`, and, differentiating `AΓ = b` twice,
//! `F_Γ · Γ''_jk = λᵀ (b''_jk − A''_jk Γ − A'_j Γ'_k − A'_k Γ'_j)` with `A₀ᵀ λ = F_Γ`.
//!
//! - `Γ'` comes from the all-`f64` first-order path ([`super::fast_vlm::real_solve`], one LU);
//! - the first term evaluates the outputs with second-order duals (`Dual2SVec64`) in which
//!   `Γ` carries `Γ'` and no second derivative — the geometry is `O(N)`, so this is cheap;
//! - `λᵀ(A''Γ + A'_jΓ'_k + A'_kΓ'_j)` is the θ-derivative of one adjoint-weighted sweep of
//!   the kernel gradients ([`super::kernel_grad`]) evaluated in tangent numbers
//!   ([`super::tangent::Tan`], plain arrays of `K` parts; the geometry
//!   seeded with its first derivatives) with the weights `λ_i (Γ_p + 2 Γ'_p ε)`,
//!   symmetrised, plus the gradient times the geometry's own second derivatives;
//! - one transposed solve gives `λ` for CL and CDi together.
//!
//! - several angles of attack of one lattice share one sweep
//!   ([`SecondOrderVlm::analyse_many`]): each kernel gradient is evaluated once, each angle
//!   adds its weights; the distances from a collocation point to the leg points are shared
//!   by the kernels of its row ([`super::kernel_grad::End`]).
//!
//! Exact up to rounding; checked against central differences of the exact gradient in
//! `tests/aero/hessian.rs` (agreement 1e-10 relative) and, for the static block, in
//! `tests/aero/static_blocks.rs` (1e-6). The sweep runs the kernel gradients in `K`-direction
//! tangent arithmetic ([`super::tangent::Tan`]) for all `N²` entries, which dominates the
//! cost.

use nalgebra::SMatrix;
use num_dual::{Dual2SVec64, Dual64};

use super::error::{check_angle, AeroError};
use super::fast_vlm::{real_solve, RealSolve, Split};
use super::kernel_grad::{bound_pair_ends_grad, end, leg_pair_ends_grad};
use super::lattice::Lattice;
use super::mesh::{Mesh, Spacing};
use super::planform::Planform;
use super::tangent::Tan;
use super::vlm::{solution, trefftz_strips};
use super::vortex::{mirror, V3};

/// Value, gradient and Hessian (row-major `n × n`) of one output.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeHessian {
    pub value: f64,
    pub gradient: Vec<f64>,
    pub hessian: Vec<f64>,
}

impl ShapeHessian {
    /// Entry `(j, k)` of the Hessian.
    pub fn h(&self, j: usize, k: usize) -> f64 {
        self.hessian[j * self.gradient.len() + k]
    }
}

/// The second-order derivatives of one analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct VlmHessians {
    pub cl: ShapeHessian,
    pub cdi: ShapeHessian,
    pub area: ShapeHessian,
}

/// The largest number of shape variables (chord plus shear control points) supported.
pub const MAX_HESSIAN_VARIABLES: usize = 20;

/// CL, CDi (Trefftz plane) and S at angle of attack `alpha` (rad) of the planform's mesh
/// (`n_span × n_chord`, `spacing`), with their gradients and Hessians with respect to
/// `θ = [chord control points, x-shear control points]` (`n = 2 × basis size`). Errors: the
/// planform, mesh and lattice errors, a non-finite angle, more than
/// [`MAX_HESSIAN_VARIABLES`] variables.
pub fn vlm_hessians(
    planform: &Planform<f64>,
    n_span: usize,
    n_chord: usize,
    spacing: Spacing,
    alpha: f64,
) -> Result<VlmHessians, AeroError> {
    planform.validate()?;
    check_angle(alpha)?;
    let n = planform.chord_cp.len() + planform.shear_cp.len();
    match n {
        0..=10 => run::<10>(planform, n_span, n_chord, spacing, alpha, n),
        11..=MAX_HESSIAN_VARIABLES => run::<20>(planform, n_span, n_chord, spacing, alpha, n),
        _ => Err(AeroError::Dimension(format!(
            "{n} shape variables; the Hessian supports at most {MAX_HESSIAN_VARIABLES}"
        ))),
    }
}

type D2<const K: usize> = Dual2SVec64<K>;
type DT<const K: usize> = Tan<K>;

/// Real part, first derivatives (`Split`) and second derivatives of a list of points.
fn split2<const K: usize>(pts: &[V3<D2<K>>]) -> (Split, Vec<SMatrix<f64, K, K>>) {
    let mut d = faer::Mat::<f64>::zeros(3 * pts.len(), K);
    let mut h = Vec::with_capacity(3 * pts.len());
    let re = pts
        .iter()
        .enumerate()
        .map(|(m, p)| {
            for c in 0..3 {
                if let Some(v1) = &p[c].v1.0 {
                    for k in 0..K {
                        d[(3 * m + c, k)] = v1[k];
                    }
                }
                h.push(p[c].v2.0.unwrap_or_else(SMatrix::zeros));
            }
            [p[0].re, p[1].re, p[2].re]
        })
        .collect();
    (Split { re, d }, h)
}

/// The points as first-order duals seeded with their first derivatives.
fn tangent<const K: usize>(s: &Split) -> Vec<V3<DT<K>>> {
    s.re.iter()
        .enumerate()
        .map(|(m, p)| {
            std::array::from_fn(|c| Tan::new(p[c], std::array::from_fn(|k| s.d[(3 * m + c, k)])))
        })
        .collect()
}

fn run<const K: usize>(
    pf: &Planform<f64>,
    n_span: usize,
    n_chord: usize,
    spacing: Spacing,
    alpha: f64,
    n: usize,
) -> Result<VlmHessians, AeroError> {
    let pf2 = pf.seeded(|v, i| D2::<K>::from_re(v).derivative(i))?;
    let vlm = SecondOrderVlm::new(pf2.mesh(n_span, n_chord, spacing)?)?;
    let (cl, cdi) = vlm.analyse(alpha)?;
    Ok(VlmHessians {
        cl: pack(&cl, n),
        cdi: pack(&cdi, n),
        area: pack(&vlm.area(), n),
    })
}

/// The lattice of a mesh whose geometry carries first and second derivatives in `K`
/// directions (any seeding: control points, span, twist, …), factored once, for exact
/// second-order CL and CDi at any angle of attack (module documentation).
pub struct SecondOrderVlm<const K: usize> {
    mesh: Mesh<D2<K>>,
    nc: usize,
    legs: Split,
    legs_h: Vec<SMatrix<f64, K, K>>,
    colloc: Split,
    colloc_h: Vec<SMatrix<f64, K, K>>,
    normal: Split,
    normal_h: Vec<SMatrix<f64, K, K>>,
    rs: RealSolve,
    a: Vec<V3<D2<K>>>,
    b: Vec<V3<D2<K>>>,
    area: D2<K>,
}

impl<const K: usize> SecondOrderVlm<K> {
    /// Lattice, one `f64` factorisation and the first-order circulations `Γ'` of the two
    /// unit freestreams. Errors: the lattice errors, a singular matrix.
    pub fn new(mesh: Mesh<D2<K>>) -> Result<Self, AeroError> {
        let lat = Lattice::new(&mesh)?;
        let nc = lat.n_chord;
        let np = lat.n_panels();
        let (legs, legs_h) = split2(&lat.legs);
        let (colloc, colloc_h) = split2(&lat.colloc);
        let (normal, normal_h) = split2(&lat.normal);
        let rs = real_solve(&legs, &colloc, &normal, nc)?;
        let a = (0..np).map(|p| lat.a(p)).collect();
        let b = (0..np).map(|p| lat.b(p)).collect();
        let area = mesh.area();
        Ok(Self {
            mesh,
            nc,
            legs,
            legs_h,
            colloc,
            colloc_h,
            normal,
            normal_h,
            rs,
            a,
            b,
            area,
        })
    }

    /// The mesh analysed.
    pub fn mesh(&self) -> &Mesh<D2<K>> {
        &self.mesh
    }

    /// Projected area of both halves, with its exact second derivatives.
    pub fn area(&self) -> D2<K> {
        self.area
    }

    /// `(CL, CDi)` (Trefftz plane) at angle of attack `alpha` (rad), each with its exact
    /// gradient (`v1`) and Hessian (`v2`) in the `K` directions of the geometry. Error: a
    /// non-finite angle.
    pub fn analyse(&self, alpha: f64) -> Result<(D2<K>, D2<K>), AeroError> {
        self.analyse_many(&[alpha])?
            .pop()
            .ok_or_else(|| AeroError::Dimension("no analysis".into()))
    }

    /// [`Self::analyse`] at several angles of attack: one adjoint sweep of the kernel
    /// gradients serves them all (the kernels are evaluated once, each angle adds its
    /// weights).
    pub fn analyse_many(&self, alphas: &[f64]) -> Result<Vec<(D2<K>, D2<K>)>, AeroError> {
        for &alpha in alphas {
            check_angle(alpha)?;
        }
        let preps: Vec<Prep<K>> = alphas.iter().map(|&al| self.prepare(al)).collect();
        let sweeps = adjoint_sweep(&self.legs, &self.colloc, &self.normal, self.nc, &preps);
        Ok(preps
            .iter()
            .zip(&sweeps)
            .map(|(p, sw)| self.finish(p, sw))
            .collect())
    }

    /// Per angle: the first term (outputs with Γ carrying Γ' only), λ of CL and CDi from
    /// one transposed solve, and the sweep weights `w = Γ + 2 Γ' ε`.
    fn prepare(&self, alpha: f64) -> Prep<K> {
        let (mesh, nc, rs) = (&self.mesh, self.nc, &self.rs);
        let (a, b) = (&self.a, &self.b);
        let np = self.colloc.re.len();
        let (sa, ca) = alpha.sin_cos();
        let gamma: Vec<f64> = (0..np)
            .map(|i| ca * rs.gamma[0][i] + sa * rs.gamma[1][i])
            .collect();
        let dgamma = |i: usize, k: usize| ca * rs.dgamma[0][(i, k)] + sa * rs.dgamma[1][(i, k)];
        let g2: Vec<D2<K>> = (0..np)
            .map(|i| {
                let v1 = SMatrix::<f64, 1, K>::from_fn(|_, k| dgamma(i, k));
                D2::<K>::new(
                    gamma[i],
                    num_dual::Derivative::some(v1),
                    num_dual::Derivative::none(),
                )
            })
            .collect();
        let area = self.area;
        let sol = solution(mesh, a, b, area, D2::<K>::from(alpha), g2);
        let s0 = area.re;
        let mut lam = faer::Mat::<f64>::zeros(np, 2);
        for p in 0..np {
            lam[(p, 0)] = 4.0 * (b[p][1].re - a[p][1].re) / s0;
        }
        let ns = mesh.n_span();
        let gs: Vec<f64> = (0..ns)
            .map(|j| gamma[j * nc..(j + 1) * nc].iter().sum())
            .collect();
        let ys: Vec<Dual64> = (0..=ns).map(|j| Dual64::from(mesh.y(j).re)).collect();
        for j in 0..ns {
            let g: Vec<Dual64> = (0..ns)
                .map(|m| Dual64::new(gs[m], if m == j { 1.0 } else { 0.0 }))
                .collect();
            let dcdi = trefftz_strips(&g, &ys, Dual64::from(s0)).eps;
            for k in 0..nc {
                lam[(j * nc + k, 1)] = dcdi;
            }
        }
        rs.lu.solve_real_transpose_in_place(lam.as_mut());
        let w = (0..np)
            .map(|p| Tan::new(gamma[p], std::array::from_fn(|k| 2.0 * dgamma(p, k))))
            .collect();
        Prep {
            sa,
            ca,
            outputs: [sol.cl, sol.cdi],
            lam,
            w,
        }
    }

    /// The Hessians of CL and CDi from the sweep of one angle.
    fn finish(&self, p: &Prep<K>, sw: &Sweep<K>) -> (D2<K>, D2<K>) {
        let (legs, colloc, normal) = (&self.legs, &self.colloc, &self.normal);
        let np = colloc.re.len();
        let (gl, gc, gn) = sw;
        let out: [D2<K>; 2] = std::array::from_fn(|f| {
            let fsol = p.outputs[f];
            let mut t = SMatrix::<f64, K, K>::zeros();
            let mut curv = SMatrix::<f64, K, K>::zeros();
            let mut acc = |g: &[V3<DT<K>>], s: &Split, h: &[SMatrix<f64, K, K>]| {
                for (m, v) in g.iter().enumerate() {
                    for c in 0..3 {
                        let r = 3 * m + c;
                        let e = &v[c].d;
                        for k in 0..K {
                            let jk = s.d[(r, k)];
                            if jk != 0.0 {
                                for j in 0..K {
                                    t[(k, j)] += jk * e[j];
                                }
                            }
                        }
                        curv += h[r] * v[c].re;
                    }
                }
            };
            acc(&gl[f], legs, &self.legs_h);
            acc(&gc[f], colloc, &self.colloc_h);
            acc(&gn[f], normal, &self.normal_h);
            // λᵀ b'' with b_i = −(cos α n_x + sin α n_z).
            let mut lb = SMatrix::<f64, K, K>::zeros();
            for i in 0..np {
                lb -=
                    (self.normal_h[3 * i] * p.ca + self.normal_h[3 * i + 2] * p.sa) * p.lam[(i, f)];
            }
            let total = hess_of(&fsol) + lb - (t + t.transpose()) * 0.5 - curv;
            D2::<K>::new(fsol.re, fsol.v1, num_dual::Derivative::some(total))
        });
        (out[0], out[1])
    }
}

/// What one angle of attack brings to the shared sweep.
struct Prep<const K: usize> {
    sa: f64,
    ca: f64,
    /// CL and CDi with Γ carrying Γ' only (the first term).
    outputs: [D2<K>; 2],
    /// λ of CL (column 0) and CDi (column 1).
    lam: faer::Mat<f64>,
    /// `w_p = Γ_p + 2 Γ'_p ε`.
    w: Vec<DT<K>>,
}

/// The adjoint-weighted gradients of both outputs per leg point, collocation point and
/// normal.
type Sweep<const K: usize> = (
    [Vec<V3<DT<K>>>; 2],
    [Vec<V3<DT<K>>>; 2],
    [Vec<V3<DT<K>>>; 2],
);

/// The adjoint-weighted kernel gradients of both outputs (`f = 0, 1`) of every angle,
/// forward over reverse: `G_f[g] = Σ_e λ_f,i w_e ∇_g f_e` with `w_e = Γ_p + 2 Γ'_p ε`, per
/// leg point, collocation point and normal. Each kernel gradient is evaluated once (in
/// `DualSVec64<K>`, the geometry seeded with its first derivatives) and the distances from a
/// collocation point to every leg point are shared by the kernels of its row
/// ([`super::kernel_grad::End`]).
fn adjoint_sweep<const K: usize>(
    legs: &Split,
    colloc: &Split,
    normal: &Split,
    nc: usize,
    preps: &[Prep<K>],
) -> Vec<Sweep<K>> {
    let np = colloc.re.len();
    let (tl, tc, tn) = (
        tangent::<K>(legs),
        tangent::<K>(colloc),
        tangent::<K>(normal),
    );
    let nl = tl.len();
    let zero = [DT::<K>::from(0.0); 3];
    let mut out: Vec<Sweep<K>> = preps
        .iter()
        .map(|_| {
            (
                [vec![zero; nl], vec![zero; nl]],
                [vec![zero; np], vec![zero; np]],
                [vec![zero; np], vec![zero; np]],
            )
        })
        .collect();
    let (mut ends, mut mends) = (Vec::with_capacity(nl), Vec::with_capacity(nl));
    let mut ax = vec![zero; preps.len()];
    let mut an = vec![zero; preps.len()];
    for i in 0..np {
        let (x, nrm) = (tc[i], tn[i]);
        ends.clear();
        mends.clear();
        ends.extend(tl.iter().map(|l| end(x, *l)));
        mends.extend(tl.iter().map(|l| end(x, mirror(*l))));
        ax.fill(zero);
        an.fill(zero);
        for l in 0..nl {
            let kg = leg_pair_ends_grad(&ends[l], &mends[l], nrm);
            for (q, pr) in preps.iter().enumerate() {
                let up = if l >= nc {
                    pr.w[l - nc]
                } else {
                    DT::<K>::from(0.0)
                };
                let dn = if l < np { pr.w[l] } else { DT::<K>::from(0.0) };
                let s = up - dn;
                let (l0, l1) = (pr.lam[(i, 0)], pr.lam[(i, 1)]);
                let gl = &mut out[q].0;
                for c in 0..3 {
                    let u = s * kg.da[c];
                    gl[0][l][c] += u * l0;
                    gl[1][l][c] += u * l1;
                    ax[q][c] += s * kg.dx[c];
                    an[q][c] += s * kg.dn[c];
                }
            }
        }
        for p in 0..np {
            let kg = bound_pair_ends_grad(&ends[p], &ends[p + nc], &mends[p], &mends[p + nc], nrm);
            for (q, pr) in preps.iter().enumerate() {
                let wp = pr.w[p];
                let (l0, l1) = (pr.lam[(i, 0)], pr.lam[(i, 1)]);
                let gl = &mut out[q].0;
                for c in 0..3 {
                    let ua = wp * kg.da[c];
                    let ub = wp * kg.db[c];
                    gl[0][p][c] += ua * l0;
                    gl[1][p][c] += ua * l1;
                    gl[0][p + nc][c] += ub * l0;
                    gl[1][p + nc][c] += ub * l1;
                    ax[q][c] += wp * kg.dx[c];
                    an[q][c] += wp * kg.dn[c];
                }
            }
        }
        for (q, pr) in preps.iter().enumerate() {
            let (l0, l1) = (pr.lam[(i, 0)], pr.lam[(i, 1)]);
            let (_, gc, gn) = &mut out[q];
            for c in 0..3 {
                gc[0][i][c] = ax[q][c] * l0;
                gc[1][i][c] = ax[q][c] * l1;
                gn[0][i][c] = an[q][c] * l0;
                gn[1][i][c] = an[q][c] * l1;
            }
        }
    }
    out
}

fn hess_of<const K: usize>(v: &D2<K>) -> SMatrix<f64, K, K> {
    v.v2.0.unwrap_or_else(SMatrix::zeros)
}

fn pack<const K: usize>(v: &D2<K>, n: usize) -> ShapeHessian {
    let g = v.v1.0.unwrap_or_else(SMatrix::zeros);
    let h = hess_of(v);
    ShapeHessian {
        value: v.re,
        gradient: (0..n).map(|k| g[k]).collect(),
        hessian: (0..n * n).map(|jk| h[(jk / n, jk % n)]).collect(),
    }
}
