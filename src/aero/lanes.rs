//! The derivative sweep of [`super::fast_vlm`] over one row of the influence matrix, [`W`]
//! leg points (or panels) at a time: the same hand-written reverse-mode kernel
//! gradients as [`super::kernel_grad`] (Griewank & Walther, "Evaluating Derivatives", 2nd
//! ed., §3.2, of the Biot–Savart formulas of Katz & Plotkin, "Low-Speed Aerodynamics", 2nd
//! ed., eqs. 10.115–10.117), written on short arrays of `f64` ([`Wide`]) in
//! structure-of-arrays buffers so that the compiler packs them into SIMD registers
//! (packed add, multiply, divide, square root). The row runs through pulp's run-time
//! dispatch (`pulp::Arch`, the mechanism faer's own kernels use): one copy of the code is
//! compiled for AVX2 + FMA and used when the CPU has them, the other for the SSE2 baseline
//! of x86-64, so the binary stays portable. No fused multiply-adds are formed (Rust does
//! not contract `a * b + c`), so both copies do the same IEEE operations.
//!
//! The on-line tests of [`super::kernel_grad`] (which return a zero gradient) become
//! masks: the reciprocal of a kernel's denominator is set to zero in a masked lane, and
//! every term of that kernel's gradient carries this reciprocal as a factor, so the lane's
//! gradient is exactly zero without a branch. The unmasked lanes do the operations of the
//! scalar kernels (a few sums in another order: equal to rounding).

use std::ops::{Add, Mul, Neg, Sub};

const FOUR_PI: f64 = 4.0 * std::f64::consts::PI;
/// Same threshold as [`super::vortex`] and [`super::kernel_grad`].
const ON_LINE_SIN2: f64 = 1e-24;

/// Lanes per vector: four `f64` (one AVX register, two SSE2 registers).
pub(crate) const W: usize = 4;

/// `W` lanes of `f64`.
#[derive(Clone, Copy, Debug)]
#[repr(align(32))]
pub(crate) struct Wide(pub [f64; W]);

impl Wide {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Wide([v; W])
    }
    #[inline(always)]
    fn load(v: &[f64], i: usize) -> Self {
        let s = &v[i..i + W];
        Wide(std::array::from_fn(|k| s[k]))
    }
    #[inline(always)]
    fn store(self, v: &mut [f64], i: usize) {
        v[i..i + W].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Wide(self.0.map(f64::sqrt))
    }
    /// `1/self` where `keep`, 0 elsewhere.
    #[inline(always)]
    fn recip_where(self, keep: [bool; W]) -> Self {
        Wide(std::array::from_fn(|k| {
            let r = 1.0 / self.0[k];
            if keep[k] {
                r
            } else {
                0.0
            }
        }))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; W] {
        std::array::from_fn(|k| self.0[k] > o.0[k])
    }
    #[inline(always)]
    fn ne0(self) -> [bool; W] {
        std::array::from_fn(|k| self.0[k] != 0.0)
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        self.0.iter().sum()
    }
}

#[inline(always)]
fn and(a: [bool; W], b: [bool; W]) -> [bool; W] {
    std::array::from_fn(|k| a[k] & b[k])
}

impl Add for Wide {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Wide(std::array::from_fn(|k| self.0[k] + o.0[k]))
    }
}

impl Sub for Wide {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Wide(std::array::from_fn(|k| self.0[k] - o.0[k]))
    }
}

impl Mul for Wide {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Wide(std::array::from_fn(|k| self.0[k] * o.0[k]))
    }
}

impl Mul<f64> for Wide {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Wide(std::array::from_fn(|k| self.0[k] * o))
    }
}

impl Neg for Wide {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Wide(self.0.map(|v| -v))
    }
}

type W3 = [Wide; 3];

#[inline(always)]
fn dot(a: W3, b: W3) -> Wide {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: W3, b: W3) -> W3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn scale(a: W3, s: Wide) -> W3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
fn add(a: W3, b: W3) -> W3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A field point seen from [`W`] vortex end points ([`super::kernel_grad::End`]).
#[derive(Clone, Copy)]
struct End2 {
    r: W3,
    rs: Wide,
    len: Wide,
    inv_len: Wide,
}

/// [`super::kernel_grad::segment_ends_grad`] on [`W`] lanes: `∂/∂r₁`, `∂/∂r₂`, `∂/∂n`.
#[inline(always)]
fn segment_grad(e1: &End2, e2: &End2, n: W3) -> (W3, W3, W3) {
    let (r1, r2) = (e1.r, e2.r);
    let c = cross(r1, r2);
    let c2 = dot(c, c);
    let keep = and(
        c2.gt(e1.rs * e2.rs * ON_LINE_SIN2),
        and(e1.rs.ne0(), e2.rs.ne0()),
    );
    let (l1, l2) = (e1.len, e2.len);
    let l12 = l1 * l2;
    let d = dot(r1, r2);
    let inv_den = (l12 * (l12 + d) * FOUR_PI).recip_where(keep);
    let k = (l1 + l2) * inv_den;
    let cn = dot(c, n);
    let gc = scale(n, k);
    let t = cn * inv_den;
    let gden = -(t * k);
    let gl12 = gden * (l12 * 2.0 + d) * FOUR_PI;
    let gd = gden * l12 * FOUR_PI;
    let gl1 = t + gl12 * l2;
    let gl2 = t + gl12 * l1;
    let gr1 = add(
        add(scale(r1, gl1 * e1.inv_len), scale(r2, gd)),
        cross(r2, gc),
    );
    let gr2 = add(
        add(scale(r2, gl2 * e2.inv_len), scale(r1, gd)),
        cross(gc, r1),
    );
    (gr1, gr2, scale(c, k))
}

/// [`super::kernel_grad::semi_end_grad`] on [`W`] lanes: `∂/∂r` and `∂/∂n` (whose x
/// component is zero).
#[inline(always)]
fn semi_grad(e: &End2, n: W3) -> (W3, [Wide; 2]) {
    let r = e.r;
    let h2 = r[1] * r[1] + r[2] * r[2];
    let keep = and(h2.gt(e.rs * ON_LINE_SIN2), e.rs.ne0());
    let len = e.len;
    let inv_den = (len * h2 * FOUR_PI).recip_where(keep);
    let k = (len + r[0]) * inv_den;
    let m = r[1] * n[2] - r[2] * n[1];
    let t = m * inv_den;
    let gden = -(t * k);
    let glen = t + gden * h2 * FOUR_PI;
    let gh2 = gden * len * FOUR_PI;
    let gl = glen * e.inv_len;
    let gr = [
        t + gl * r[0],
        k * n[2] + (gh2 * 2.0 + gl) * r[1],
        -(k * n[1]) + (gh2 * 2.0 + gl) * r[2],
    ];
    (gr, [-(r[2] * k), r[1] * k])
}

/// The ends of the leg points and of their mirror images seen from one collocation point
/// ([`super::kernel_grad::End`]); `r_x`, `r_z` are the same for both.
struct Ends {
    rx: Vec<f64>,
    ry: Vec<f64>,
    mry: Vec<f64>,
    rz: Vec<f64>,
    rs: Vec<f64>,
    mrs: Vec<f64>,
    len: Vec<f64>,
    mlen: Vec<f64>,
    inv: Vec<f64>,
    minv: Vec<f64>,
}

impl Ends {
    /// The ends of the first `m` (a multiple of [`W`]) leg points `leg` seen from `x`.
    #[inline(always)]
    fn fill(&mut self, leg: &[Vec<f64>; 3], x: [f64; 3], m: usize) {
        let xv = [Wide::splat(x[0]), Wide::splat(x[1]), Wide::splat(x[2])];
        let (l0, l1, l2) = (&leg[0][..m], &leg[1][..m], &leg[2][..m]);
        let Ends {
            rx,
            ry,
            mry,
            rz,
            rs,
            mrs,
            len,
            mlen,
            inv,
            minv,
        } = self;
        let (rx, ry, mry, rz) = (&mut rx[..m], &mut ry[..m], &mut mry[..m], &mut rz[..m]);
        let (rs, mrs, len, mlen) = (&mut rs[..m], &mut mrs[..m], &mut len[..m], &mut mlen[..m]);
        let (inv, minv) = (&mut inv[..m], &mut minv[..m]);
        for l in (0..m).step_by(W) {
            let vx = xv[0] - Wide::load(l0, l);
            let vy = xv[1] - Wide::load(l1, l);
            let vmy = xv[1] + Wide::load(l1, l);
            let vz = xv[2] - Wide::load(l2, l);
            let rxz = vx * vx + vz * vz;
            let s = rxz + vy * vy;
            let ms = rxz + vmy * vmy;
            let (ln, mln) = (s.sqrt(), ms.sqrt());
            vx.store(rx, l);
            vy.store(ry, l);
            vmy.store(mry, l);
            vz.store(rz, l);
            s.store(rs, l);
            ms.store(mrs, l);
            ln.store(len, l);
            mln.store(mlen, l);
            ln.recip_where(s.ne0()).store(inv, l);
            mln.recip_where(ms.ne0()).store(minv, l);
        }
    }

    /// The ends at `i .. i + W` (of the images with `mirror`).
    #[inline(always)]
    fn at(&self, i: usize, mirror: bool) -> End2 {
        let ld = |v: &[f64]| Wide::load(v, i);
        if mirror {
            End2 {
                r: [ld(&self.rx), ld(&self.mry), ld(&self.rz)],
                rs: ld(&self.mrs),
                len: ld(&self.mlen),
                inv_len: ld(&self.minv),
            }
        } else {
            End2 {
                r: [ld(&self.rx), ld(&self.ry), ld(&self.rz)],
                rs: ld(&self.rs),
                len: ld(&self.len),
                inv_len: ld(&self.inv),
            }
        }
    }
}

/// Buffers and inputs of the row sweep of one lattice: leg points, the weights of the two
/// seeds (`Γ_x`, `Γ_z` per panel, `σ = Γ_up − Γ_down` per leg point), all padded to a
/// multiple of [`W`] with zero weights.
///
/// A row runs in three passes over structure-of-arrays buffers (few live registers per
/// pass, the 16 of x86-64 do not spill): the ends of every leg point and of its image, the
/// kernel gradients of the trailing-leg pairs and of the bound pairs (stored, unweighted),
/// then the weighted sums of the two seeds.
pub(crate) struct RowSweep {
    /// The instruction set detected at run time (AVX2 + FMA when present, else the
    /// baseline SSE2; pulp's `Arch`, as faer uses it).
    arch: pulp::Arch,
    nc: usize,
    nl: usize,
    np: usize,
    /// Padded number of leg points (a multiple of [`W`], at least `nl + W − 1`, so that
    /// the outboard ends of the last group of panels are in range).
    nlp: usize,
    leg: [Vec<f64>; 3],
    sigma: [Vec<f64>; 2],
    gamma: [Vec<f64>; 2],
    ends: Ends,
    /// Trailing-leg pair of leg point `l`: `∂/∂a`, `∂/∂x`, `∂/∂n` (y, z; x is 0).
    lda: [Vec<f64>; 3],
    ldx: [Vec<f64>; 3],
    ldn: [Vec<f64>; 2],
    /// Bound pair of panel `p`: `∂/∂a`, `∂/∂b`, `∂/∂x`, `∂/∂n`.
    bda: [Vec<f64>; 3],
    bdb: [Vec<f64>; 3],
    bdx: [Vec<f64>; 3],
    bdn: [Vec<f64>; 3],
}

/// One row as a [`pulp::WithSimd`] operation: everything it calls is `#[inline(always)]`,
/// so the dispatched copy is compiled for the detected instruction set.
struct RowOp<'a, const Y: bool> {
    sweep: &'a mut RowSweep,
    x: [f64; 3],
    n: [f64; 3],
    h: [&'a mut [f64]; 2],
}

impl<const Y: bool> pulp::WithSimd for RowOp<'_, Y> {
    type Output = RowGrad;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> RowGrad {
        self.sweep.row_impl::<Y>(self.x, self.n, self.h)
    }
}

/// What one row adds beside the leg points: `∂(AΓ_s)_i/∂x_i` and `∂(AΓ_s)_i/∂n_i`.
pub(crate) struct RowGrad {
    pub dx: [[f64; 3]; 2],
    pub dn: [[f64; 3]; 2],
}

/// `Σ_j w_s[j] v_k[j]` over the first `m` (a multiple of [`W`]) entries for both weights
/// `w_s` and every `v_k`, in one pass with independent accumulators (no chain of dependent
/// adds).
#[inline(always)]
fn wsums<const K: usize>(w: [&[f64]; 2], v: [&[f64]; K], m: usize) -> [[f64; K]; 2] {
    let (w0, w1) = (&w[0][..m], &w[1][..m]);
    let v: [&[f64]; K] = v.map(|x| &x[..m]);
    let mut acc = [[Wide::splat(0.0); K]; 2];
    for j in (0..m).step_by(W) {
        let (a, b) = (Wide::load(w0, j), Wide::load(w1, j));
        for k in 0..K {
            let x = Wide::load(v[k], j);
            acc[0][k] = acc[0][k] + a * x;
            acc[1][k] = acc[1][k] + b * x;
        }
    }
    acc.map(|r| r.map(Wide::sum))
}

impl RowSweep {
    /// The sweep of the lattice with leg points `legs` (panel `p` from `legs[p]` to
    /// `legs[p + nc]`) and the circulations `gamma` of the two seeds.
    pub fn new(legs: &[[f64; 3]], gamma: [&[f64]; 2], nc: usize) -> Self {
        let nl = legs.len();
        let np = gamma[0].len();
        let nlp = (nl + W - 1).div_ceil(W) * W;
        // Padding: copies of the last leg point (finite distances) with zero weights.
        let last = legs.last().copied().unwrap_or([0.0, 1.0, 0.0]);
        let leg =
            std::array::from_fn(|c| (0..nlp).map(|l| legs.get(l).unwrap_or(&last)[c]).collect());
        let sigma = std::array::from_fn(|s| {
            (0..nlp)
                .map(|l| {
                    if l >= nl {
                        return 0.0;
                    }
                    let up = if l >= nc { gamma[s][l - nc] } else { 0.0 };
                    let dn = if l < np { gamma[s][l] } else { 0.0 };
                    up - dn
                })
                .collect()
        });
        let npp = np.div_ceil(W) * W;
        let gamma = std::array::from_fn(|s| {
            (0..npp)
                .map(|p| gamma[s].get(p).copied().unwrap_or(0.0))
                .collect()
        });
        let z = vec![0.0; nlp];
        let zp = vec![0.0; npp];
        let z3 = || std::array::from_fn(|_| z.clone());
        let zp3 = || std::array::from_fn(|_| zp.clone());
        Self {
            arch: pulp::Arch::new(),
            nc,
            nl,
            np,
            nlp,
            leg,
            sigma,
            gamma,
            ends: Ends {
                rx: z.clone(),
                ry: z.clone(),
                mry: z.clone(),
                rz: z.clone(),
                rs: z.clone(),
                mrs: z.clone(),
                len: z.clone(),
                mlen: z.clone(),
                inv: z.clone(),
                minv: z.clone(),
            },
            lda: z3(),
            ldx: z3(),
            ldn: [z.clone(), z.clone()],
            bda: zp3(),
            bdb: zp3(),
            bdx: zp3(),
            bdn: zp3(),
        }
    }

    /// The row of collocation point `x` with normal `n`: writes `∂(AΓ_s)_i/∂(leg point
    /// coordinates)` into `h[s]` (coordinate-major: coordinate `coords[j]` of leg point `l`
    /// at `j nl + l`; with `Y = false` the coordinates are x, z and the y derivatives are not
    /// accumulated, for geometry whose y does not vary) and returns the row's own
    /// collocation-point and normal gradients (the y component of `dx` is 0 when `Y` is
    /// false).
    pub fn row<const Y: bool>(&mut self, x: [f64; 3], n: [f64; 3], h: [&mut [f64]; 2]) -> RowGrad {
        let arch = self.arch;
        arch.dispatch(RowOp::<Y> {
            sweep: self,
            x,
            n,
            h,
        })
    }

    /// [`RowSweep::row`], inlined into the dispatched function.
    #[inline(always)]
    fn row_impl<const Y: bool>(&mut self, x: [f64; 3], n: [f64; 3], h: [&mut [f64]; 2]) -> RowGrad {
        let (nc, nl, np, nlp) = (self.nc, self.nl, self.np, self.nlp);
        let npp = np.div_ceil(W) * W;
        let nv = [Wide::splat(n[0]), Wide::splat(n[1]), Wide::splat(n[2])];
        // Every pass works on local slices (the compiler then keeps their bounds in
        // registers and packs the lanes).
        self.ends.fill(&self.leg, x, nlp);
        let e = &self.ends;
        {
            let [a0, a1, a2] = &mut self.lda;
            let [x0, x1, x2] = &mut self.ldx;
            let [n1s, n2s] = &mut self.ldn;
            let (a0, a1, a2) = (&mut a0[..nlp], &mut a1[..nlp], &mut a2[..nlp]);
            let (x0, x1, x2) = (&mut x0[..nlp], &mut x1[..nlp], &mut x2[..nlp]);
            let (n1s, n2s) = (&mut n1s[..nlp], &mut n2s[..nlp]);
            // Pass 2a: the trailing-leg pairs.
            for l in (0..nlp).step_by(W) {
                let (g1, n1) = semi_grad(&e.at(l, false), nv);
                let (g2, n2) = semi_grad(&e.at(l, true), nv);
                // r = x − a, r' = x − M a: ∂/∂a = −g1 + M g2; ∂/∂x = g1 − g2.
                (g2[0] - g1[0]).store(a0, l);
                (-g2[1] - g1[1]).store(a1, l);
                (g2[2] - g1[2]).store(a2, l);
                (g1[0] - g2[0]).store(x0, l);
                (g1[1] - g2[1]).store(x1, l);
                (g1[2] - g2[2]).store(x2, l);
                (n1[0] - n2[0]).store(n1s, l);
                (n1[1] - n2[1]).store(n2s, l);
            }
        }
        {
            let [a0, a1, a2] = &mut self.bda;
            let [b0, b1, b2] = &mut self.bdb;
            let [x0, x1, x2] = &mut self.bdx;
            let [m0, m1, m2] = &mut self.bdn;
            let o: [[&mut [f64]; 3]; 4] = [
                [&mut a0[..npp], &mut a1[..npp], &mut a2[..npp]],
                [&mut b0[..npp], &mut b1[..npp], &mut b2[..npp]],
                [&mut x0[..npp], &mut x1[..npp], &mut x2[..npp]],
                [&mut m0[..npp], &mut m1[..npp], &mut m2[..npp]],
            ];
            // Pass 2b: the bound segments a → b and their images b' → a' (∂/∂a = M ∂/∂a').
            for p in (0..np).step_by(W) {
                let (ga1, gb1, n1) = segment_grad(&e.at(p, false), &e.at(p + nc, false), nv);
                let (gb2, ga2, n2) = segment_grad(&e.at(p + nc, true), &e.at(p, true), nv);
                let da = [-(ga1[0] + ga2[0]), ga2[1] - ga1[1], -(ga1[2] + ga2[2])];
                let db = [-(gb1[0] + gb2[0]), gb2[1] - gb1[1], -(gb1[2] + gb2[2])];
                let dx = add(add(ga1, gb1), add(ga2, gb2));
                let dn = add(n1, n2);
                for c in 0..3 {
                    da[c].store(o[0][c], p);
                    db[c].store(o[1][c], p);
                    dx[c].store(o[2][c], p);
                    dn[c].store(o[3][c], p);
                }
            }
        }
        // Pass 3: the weighted sums of the two seeds.
        let coords: &[usize] = if Y { &[0, 1, 2] } else { &[0, 2] };
        for (s, hs) in h.into_iter().enumerate() {
            let (sg, gm) = (&self.sigma[s], &self.gamma[s]);
            for (j, &c) in coords.iter().enumerate() {
                let row = &mut hs[j * nl..(j + 1) * nl];
                for ((r, w), v) in row.iter_mut().zip(sg).zip(&self.lda[c]) {
                    *r = w * v;
                }
                for ((r, w), v) in row.iter_mut().zip(&gm[..np]).zip(&self.bda[c]) {
                    *r += w * v;
                }
                for ((r, w), v) in row[nc..].iter_mut().zip(&gm[..np]).zip(&self.bdb[c]) {
                    *r += w * v;
                }
            }
        }
        let [l0, l1, l2] = &self.ldx;
        let [m1, m2] = &self.ldn;
        let lw = wsums([&self.sigma[0], &self.sigma[1]], [l0, l1, l2, m1, m2], nlp);
        let [b0, b1, b2] = &self.bdx;
        let [c0, c1, c2] = &self.bdn;
        let bw = wsums(
            [&self.gamma[0], &self.gamma[1]],
            [b0, b1, b2, c0, c1, c2],
            npp,
        );
        let dx = std::array::from_fn(|s| {
            std::array::from_fn(|c| {
                if c == 1 && !Y {
                    0.0
                } else {
                    lw[s][c] + bw[s][c]
                }
            })
        });
        let dn = std::array::from_fn(|s| {
            let legs = [0.0, lw[s][3], lw[s][4]];
            std::array::from_fn(|c| legs[c] + bw[s][3 + c])
        });
        RowGrad { dx, dn }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::kernel_grad::{bound_pair_ends_grad, end, leg_pair_ends_grad};
    use crate::aero::vortex::{lerp, mirror};

    fn axpy(y: &mut [f64; 3], a: f64, x: &[f64; 3]) {
        for c in 0..3 {
            y[c] += a * x[c];
        }
    }

    /// The row of `super::super::fast_vlm` written with the scalar kernels: per leg point the
    /// weighted `∂/∂a` of every kernel, and the row's own `∂/∂x`, `∂/∂n`.
    #[allow(clippy::type_complexity)]
    fn scalar_row(
        legs: &[[f64; 3]],
        gamma: [&[f64]; 2],
        nc: usize,
        x: [f64; 3],
        n: [f64; 3],
    ) -> ([Vec<[f64; 3]>; 2], [[f64; 3]; 2], [[f64; 3]; 2]) {
        let (nl, np) = (legs.len(), gamma[0].len());
        let mut q = [vec![[0.0; 3]; nl], vec![[0.0; 3]; nl]];
        let (mut dx, mut dn) = ([[0.0; 3]; 2], [[0.0; 3]; 2]);
        let ends: Vec<_> = legs.iter().map(|l| end(x, *l)).collect();
        let mends: Vec<_> = legs.iter().map(|l| end(x, mirror(*l))).collect();
        for l in 0..nl {
            let kg = leg_pair_ends_grad(&ends[l], &mends[l], n);
            for s in 0..2 {
                let up = if l >= nc { gamma[s][l - nc] } else { 0.0 };
                let w = up - if l < np { gamma[s][l] } else { 0.0 };
                axpy(&mut q[s][l], w, &kg.da);
                axpy(&mut dx[s], w, &kg.dx);
                axpy(&mut dn[s], w, &kg.dn);
            }
        }
        for p in 0..np {
            let kg = bound_pair_ends_grad(&ends[p], &ends[p + nc], &mends[p], &mends[p + nc], n);
            for s in 0..2 {
                let w = gamma[s][p];
                axpy(&mut q[s][p], w, &kg.da);
                axpy(&mut q[s][p + nc], w, &kg.db);
                axpy(&mut dx[s], w, &kg.dx);
                axpy(&mut dn[s], w, &kg.dn);
            }
        }
        (q, dx, dn)
    }

    /// `RowSweep::row` against the scalar kernels of `super::super::kernel_grad` (the
    /// reference; the whole derivative path is checked against dual numbers in
    /// `tests/aero/fast.rs`) on a small swept, cambered lattice (3 strips × 2 panels, 6
    /// panels: the lane groups are partly padding), at field points in general position, on
    /// the downstream extension of a trailing leg, on the line of a bound segment and at a
    /// leg point itself (the masked lanes: zero gradient, as the scalar kernels). Both
    /// variants (`Y` true and false). Tolerance 1e-13 relative to the largest entry (the
    /// lane sums run in another order).
    #[test]
    fn lanes_match_the_scalar_kernels() {
        let nc = 2;
        let legs: Vec<[f64; 3]> = (0..4)
            .flat_map(|j| {
                (0..nc).map(move |k| {
                    let (j, k) = (j as f64, k as f64);
                    [0.3 * k + 0.05 * j, 0.5 + j, 0.01 * k - 0.002 * j]
                })
            })
            .collect();
        let g0: Vec<f64> = (0..6).map(|p| 1.0 + 0.3 * p as f64).collect();
        let g1: Vec<f64> = (0..6).map(|p| 0.5 - 0.1 * p as f64).collect();
        let gamma = [&g0[..], &g1[..]];
        let points = [
            [0.7, 1.2, 0.1],
            [legs[3][0] + 2.0, legs[3][1], legs[3][2]],
            lerp(legs[0], legs[nc], 1.5),
            legs[5],
        ];
        let n = [0.1, -0.05, 0.99];
        let nl = legs.len();
        let mut sweep = RowSweep::new(&legs, gamma, nc);
        for x in points {
            let (q, dx, dn) = scalar_row(&legs, gamma, nc, x, n);
            let scale = q
                .iter()
                .flatten()
                .flatten()
                .chain(dx.iter().flatten())
                .chain(dn.iter().flatten())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(scale.is_finite() && scale > 0.0);
            for y in [true, false] {
                let (mut h0, mut h1) = (vec![0.0; 3 * nl], vec![0.0; 3 * nl]);
                let g = if y {
                    sweep.row::<true>(x, n, [&mut h0, &mut h1])
                } else {
                    sweep.row::<false>(x, n, [&mut h0, &mut h1])
                };
                let coords: &[usize] = if y { &[0, 1, 2] } else { &[0, 2] };
                for (s, h) in [&h0, &h1].into_iter().enumerate() {
                    for (j, &c) in coords.iter().enumerate() {
                        for l in 0..nl {
                            let e = (h[j * nl + l] - q[s][l][c]).abs();
                            assert!(e <= 1e-13 * scale, "x {x:?} leg {l} coord {c}: {e:e}");
                        }
                    }
                    for c in 0..3 {
                        let want = if c == 1 && !y { 0.0 } else { dx[s][c] };
                        assert!((g.dx[s][c] - want).abs() <= 1e-13 * scale, "dx {x:?}");
                        assert!((g.dn[s][c] - dn[s][c]).abs() <= 1e-13 * scale, "dn {x:?}");
                    }
                }
            }
        }
    }
}
