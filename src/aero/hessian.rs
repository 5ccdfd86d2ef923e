//! Value, gradient and exact Hessian of CL, CDi and S of one analysis with respect to the
//! shape variables (the chord then the x-shear control points), for the static block of the
//! NLP.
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
//!   the kernel gradients ([`super::kernel_grad`]) evaluated in `DualSVec64` (the geometry
//!   seeded with its first derivatives) with the weights `λ_i (Γ_p + 2 Γ'_p ε)`,
//!   symmetrised, plus the gradient times the geometry's own second derivatives;
//! - one transposed solve gives `λ` for CL and CDi together.
//!
//! Exact up to rounding; checked against central differences of the exact gradient in
//! `tests/aero_hessian.rs` (agreement 1e-10 relative). Time (that test, 2 shared cores,
//! load ≈ 7, tests running in parallel): 20×2 with 10 variables 20–34 ms, 6×3 2–15 ms — an
//! order of magnitude above the ~2 ms target: the forward-over-reverse sweep runs the kernel
//! gradients in `DualSVec64<10>` arithmetic for all `N²` entries.

use nalgebra::SMatrix;
use num_dual::{Dual2SVec64, Dual64, DualSVec64};

use super::error::AeroError;
use super::fast_vlm::{real_solve, RealSolve, Split};
use super::kernel_grad::{bound_pair_normal_grad, leg_pair_normal_grad, KernelGrad};
use super::lattice::Lattice;
use super::mesh::{Mesh, Spacing};
use super::planform::Planform;
use super::vlm::{solution, trefftz_strips};
use super::vortex::V3;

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
    if !alpha.is_finite() {
        return Err(AeroError::NonFinite {
            what: "the angle of attack".into(),
            value: alpha,
        });
    }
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
type DT<const K: usize> = DualSVec64<K>;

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
            std::array::from_fn(|c| {
                let e = nalgebra::SVector::<f64, K>::from_fn(|k, _| s.d[(3 * m + c, k)]);
                DT::<K>::new(p[c], num_dual::Derivative::some(e))
            })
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
        if !alpha.is_finite() {
            return Err(AeroError::NonFinite {
                what: "the angle of attack".into(),
                value: alpha,
            });
        }
        let (mesh, nc, rs) = (&self.mesh, self.nc, &self.rs);
        let (legs, colloc, normal) = (&self.legs, &self.colloc, &self.normal);
        let (a, b) = (&self.a, &self.b);
        let np = colloc.re.len();
        let (sa, ca) = alpha.sin_cos();
        let gamma: Vec<f64> = (0..np)
            .map(|i| ca * rs.gamma[0][i] + sa * rs.gamma[1][i])
            .collect();
        let dgamma = |i: usize, k: usize| ca * rs.dgamma[0][(i, k)] + sa * rs.dgamma[1][(i, k)];
        // First term: the outputs with Γ carrying Γ' only.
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
        // F_Γ of CL and CDi, then λ from one transposed solve.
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
        let w: Vec<DT<K>> = (0..np)
            .map(|p| {
                let e = nalgebra::SVector::<f64, K>::from_fn(|k, _| 2.0 * dgamma(p, k));
                DT::<K>::new(gamma[p], num_dual::Derivative::some(e))
            })
            .collect();
        let (gl, gc, gn) = adjoint_sweep(legs, colloc, normal, nc, &lam, &w);
        let mut out = Vec::with_capacity(2);
        for (f, fsol) in [sol.cl, sol.cdi].into_iter().enumerate() {
            let mut t = SMatrix::<f64, K, K>::zeros();
            let mut curv = SMatrix::<f64, K, K>::zeros();
            let mut acc = |g: &[V3<DT<K>>], s: &Split, h: &[SMatrix<f64, K, K>]| {
                for (m, v) in g.iter().enumerate() {
                    for c in 0..3 {
                        let r = 3 * m + c;
                        if let Some(e) = &v[c].eps.0 {
                            for k in 0..K {
                                let jk = s.d[(r, k)];
                                if jk != 0.0 {
                                    for j in 0..K {
                                        t[(k, j)] += jk * e[j];
                                    }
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
                lb -= (self.normal_h[3 * i] * ca + self.normal_h[3 * i + 2] * sa) * lam[(i, f)];
            }
            let total = hess_of(&fsol) + lb - (t + t.transpose()) * 0.5 - curv;
            out.push(D2::<K>::new(
                fsol.re,
                fsol.v1,
                num_dual::Derivative::some(total),
            ));
        }
        let cdi = out
            .pop()
            .ok_or_else(|| AeroError::Dimension("no CDi".into()))?;
        let cl = out
            .pop()
            .ok_or_else(|| AeroError::Dimension("no CL".into()))?;
        Ok((cl, cdi))
    }
}

/// The adjoint-weighted kernel gradients of both outputs (`f = 0, 1`), forward over
/// reverse: `G_f[g] = Σ_e λ_f,i w_e ∇_g f_e` with `w_e = Γ_p + 2 Γ'_p ε`, per leg point,
/// collocation point and normal.
#[allow(clippy::type_complexity)]
fn adjoint_sweep<const K: usize>(
    legs: &Split,
    colloc: &Split,
    normal: &Split,
    nc: usize,
    lam: &faer::Mat<f64>,
    w: &[DT<K>],
) -> (
    [Vec<V3<DT<K>>>; 2],
    [Vec<V3<DT<K>>>; 2],
    [Vec<V3<DT<K>>>; 2],
) {
    let np = colloc.re.len();
    let (tl, tc, tn) = (
        tangent::<K>(legs),
        tangent::<K>(colloc),
        tangent::<K>(normal),
    );
    let zero = [DT::<K>::from(0.0); 3];
    let mut gl = [vec![zero; tl.len()], vec![zero; tl.len()]];
    let mut gc = [vec![zero; np], vec![zero; np]];
    let mut gn = [vec![zero; np], vec![zero; np]];
    let nl = tl.len();
    for i in 0..np {
        let (x, nrm) = (tc[i], tn[i]);
        let (l0, l1) = (lam[(i, 0)], lam[(i, 1)]);
        let (mut ax, mut an) = (zero, zero);
        let mut add = |target: usize, wt: DT<K>, kg: &KernelGrad<DT<K>>, db: bool| {
            for c in 0..3 {
                let u = wt * if db { kg.db[c] } else { kg.da[c] };
                gl[0][target][c] += u * l0;
                gl[1][target][c] += u * l1;
            }
        };
        for l in 0..nl {
            let kg = leg_pair_normal_grad(x, tl[l], nrm);
            let up = if l >= nc {
                w[l - nc]
            } else {
                DT::<K>::from(0.0)
            };
            let dn = if l < np { w[l] } else { DT::<K>::from(0.0) };
            let s = up - dn;
            add(l, s, &kg, false);
            for c in 0..3 {
                ax[c] += s * kg.dx[c];
                an[c] += s * kg.dn[c];
            }
        }
        for p in 0..np {
            let kg = bound_pair_normal_grad(x, tl[p], tl[p + nc], nrm);
            add(p, w[p], &kg, false);
            add(p + nc, w[p], &kg, true);
            for c in 0..3 {
                ax[c] += w[p] * kg.dx[c];
                an[c] += w[p] * kg.dn[c];
            }
        }
        for c in 0..3 {
            gc[0][i][c] = ax[c] * l0;
            gc[1][i][c] = ax[c] * l1;
            gn[0][i][c] = an[c] * l0;
            gn[1][i][c] = an[c] * l1;
        }
    }
    (gl, gc, gn)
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
