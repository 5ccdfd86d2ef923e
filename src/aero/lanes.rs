//! The derivative sweep of [`super::fast_vlm`] over one row of the influence matrix, two
//! leg points (or two panels) at a time: the same hand-written reverse-mode kernel
//! gradients as [`super::kernel_grad`] (Griewank & Walther, "Evaluating Derivatives", 2nd
//! ed., §3.2, of the Biot–Savart formulas of Katz & Plotkin, "Low-Speed Aerodynamics", 2nd
//! ed., eqs. 10.115–10.117), written on pairs of `f64` ([`F2`]) in structure-of-arrays
//! buffers so that the compiler emits the 2-wide SIMD of the portable x86-64 target
//! (SSE2: packed add, multiply, divide, square root).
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

/// Two `f64` lanes.
#[derive(Clone, Copy, Debug)]
#[repr(align(16))]
pub(crate) struct F2(pub [f64; 2]);

impl F2 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F2([v, v])
    }
    #[inline(always)]
    fn load(v: &[f64], i: usize) -> Self {
        F2([v[i], v[i + 1]])
    }
    #[inline(always)]
    fn store(self, v: &mut [f64], i: usize) {
        v[i] = self.0[0];
        v[i + 1] = self.0[1];
    }
    #[inline(always)]
    fn add_to(self, v: &mut [f64], i: usize) {
        v[i] += self.0[0];
        v[i + 1] += self.0[1];
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F2([self.0[0].sqrt(), self.0[1].sqrt()])
    }
    /// `1/self` where `keep`, 0 elsewhere.
    #[inline(always)]
    fn recip_where(self, keep: [bool; 2]) -> Self {
        let r = F2([1.0 / self.0[0], 1.0 / self.0[1]]);
        F2([
            if keep[0] { r.0[0] } else { 0.0 },
            if keep[1] { r.0[1] } else { 0.0 },
        ])
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; 2] {
        [self.0[0] > o.0[0], self.0[1] > o.0[1]]
    }
    #[inline(always)]
    fn ne0(self) -> [bool; 2] {
        [self.0[0] != 0.0, self.0[1] != 0.0]
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        self.0[0] + self.0[1]
    }
}

#[inline(always)]
fn and(a: [bool; 2], b: [bool; 2]) -> [bool; 2] {
    [a[0] & b[0], a[1] & b[1]]
}

impl Add for F2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        F2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
}

impl Sub for F2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        F2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
}

impl Mul for F2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        F2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

impl Mul<f64> for F2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        F2([self.0[0] * o, self.0[1] * o])
    }
}

impl Neg for F2 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F2([-self.0[0], -self.0[1]])
    }
}

type W3 = [F2; 3];

#[inline(always)]
fn dot(a: W3, b: W3) -> F2 {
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
fn scale(a: W3, s: F2) -> W3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
fn add(a: W3, b: W3) -> W3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A field point seen from two vortex end points ([`super::kernel_grad::End`]).
#[derive(Clone, Copy)]
struct End2 {
    r: W3,
    rs: F2,
    len: F2,
    inv_len: F2,
}

/// [`super::kernel_grad::segment_ends_grad`] on two lanes: `∂/∂r₁`, `∂/∂r₂`, `∂/∂n`.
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

/// [`super::kernel_grad::semi_end_grad`] on two lanes: `∂/∂r` and `∂/∂n` (whose x
/// component is zero).
#[inline(always)]
fn semi_grad(e: &End2, n: W3) -> (W3, [F2; 2]) {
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

/// Buffers and inputs of the row sweep of one lattice: leg points, the weights of the two
/// seeds (`Γ_x`, `Γ_z` per panel, `σ = Γ_up − Γ_down` per leg point), all padded to an
/// even length with zero weights.
pub(crate) struct RowSweep {
    nc: usize,
    nl: usize,
    np: usize,
    /// Padded number of leg points (even, at least `np + nc + 1` rounded up, so that a
    /// panel pair's outboard ends are in range).
    nlp: usize,
    leg: [Vec<f64>; 3],
    sigma: [Vec<f64>; 2],
    gamma: [Vec<f64>; 2],
    // The ends of the leg points and of their mirror images seen from the row's
    // collocation point: r_x, r_z are the same for both.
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
    /// Per seed and coordinate: the leg-point gradient from the trailing legs and the bound
    /// segments' first ends (`q`), from the bound segments' second ends by panel (`qb`).
    q: [[Vec<f64>; 3]; 2],
    qb: [[Vec<f64>; 3]; 2],
}

/// What one row adds beside the leg points: `∂(AΓ_s)_i/∂x_i` and `∂(AΓ_s)_i/∂n_i`.
pub(crate) struct RowGrad {
    pub dx: [[f64; 3]; 2],
    pub dn: [[f64; 3]; 2],
}

impl RowSweep {
    /// The sweep of the lattice with leg points `legs` (panel `p` from `legs[p]` to
    /// `legs[p + nc]`) and the circulations `gamma` of the two seeds.
    pub fn new(legs: &[[f64; 3]], gamma: [&[f64]; 2], nc: usize) -> Self {
        let nl = legs.len();
        let np = gamma[0].len();
        let nlp = (nl + 2) & !1;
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
        let npp = (np + 1) & !1;
        let gamma = std::array::from_fn(|s| {
            (0..npp)
                .map(|p| gamma[s].get(p).copied().unwrap_or(0.0))
                .collect()
        });
        let z = vec![0.0; nlp];
        let zp = vec![0.0; npp];
        Self {
            nc,
            nl,
            np,
            nlp,
            leg,
            sigma,
            gamma,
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
            q: std::array::from_fn(|_| std::array::from_fn(|_| z.clone())),
            qb: std::array::from_fn(|_| std::array::from_fn(|_| zp.clone())),
        }
    }

    /// The row of collocation point `x` with normal `n`: writes `∂(AΓ_s)_i/∂(leg point
    /// coordinates)` into `h[s]` (coordinate-major: coordinate `coords[j]` of leg point `l`
    /// at `j nl + l`; with `Y = false` the coordinates are x, z and the y derivatives are not
    /// accumulated, for geometry whose y does not vary) and returns the row's own
    /// collocation-point and normal gradients (the y component of `dx` is 0 when `Y` is
    /// false).
    pub fn row<const Y: bool>(&mut self, x: [f64; 3], n: [f64; 3], h: [&mut [f64]; 2]) -> RowGrad {
        let (nc, nl, np, nlp) = (self.nc, self.nl, self.np, self.nlp);
        let nv = [F2::splat(n[0]), F2::splat(n[1]), F2::splat(n[2])];
        let xv = [F2::splat(x[0]), F2::splat(x[1]), F2::splat(x[2])];
        let zero = F2::splat(0.0);
        let mut ax = [[zero; 3]; 2];
        let mut an = [[zero; 3]; 2];
        // Trailing-leg pairs, two leg points at a time; the ends are kept for the bound
        // segments.
        for l in (0..nlp).step_by(2) {
            let a = [
                F2::load(&self.leg[0], l),
                F2::load(&self.leg[1], l),
                F2::load(&self.leg[2], l),
            ];
            let rx = xv[0] - a[0];
            let ry = xv[1] - a[1];
            let mry = xv[1] + a[1];
            let rz = xv[2] - a[2];
            let rxz = rx * rx + rz * rz;
            let rs = rxz + ry * ry;
            let mrs = rxz + mry * mry;
            let len = rs.sqrt();
            let mlen = mrs.sqrt();
            let e = End2 {
                r: [rx, ry, rz],
                rs,
                len,
                inv_len: len.recip_where(rs.ne0()),
            };
            let em = End2 {
                r: [rx, mry, rz],
                rs: mrs,
                len: mlen,
                inv_len: mlen.recip_where(mrs.ne0()),
            };
            rx.store(&mut self.rx, l);
            ry.store(&mut self.ry, l);
            mry.store(&mut self.mry, l);
            rz.store(&mut self.rz, l);
            rs.store(&mut self.rs, l);
            mrs.store(&mut self.mrs, l);
            len.store(&mut self.len, l);
            mlen.store(&mut self.mlen, l);
            e.inv_len.store(&mut self.inv, l);
            em.inv_len.store(&mut self.minv, l);
            let (g1, n1) = semi_grad(&e, nv);
            let (g2, n2) = semi_grad(&em, nv);
            // r = x − a, r' = x − M a: ∂/∂a = −g1 + M g2; ∂/∂x = g1 − g2.
            let da = [g2[0] - g1[0], -g2[1] - g1[1], g2[2] - g1[2]];
            let dx = [g1[0] - g2[0], g1[1] - g2[1], g1[2] - g2[2]];
            let dn = [n1[0] - n2[0], n1[1] - n2[1]];
            for s in 0..2 {
                let w = F2::load(&self.sigma[s], l);
                let q = &mut self.q[s];
                (w * da[0]).store(&mut q[0], l);
                if Y {
                    (w * da[1]).store(&mut q[1], l);
                }
                (w * da[2]).store(&mut q[2], l);
                ax[s][0] = ax[s][0] + w * dx[0];
                if Y {
                    ax[s][1] = ax[s][1] + w * dx[1];
                }
                ax[s][2] = ax[s][2] + w * dx[2];
                an[s][1] = an[s][1] + w * dn[0];
                an[s][2] = an[s][2] + w * dn[1];
            }
        }
        // Bound segments and their images, two panels at a time.
        for p in (0..np).step_by(2) {
            let b = p + nc;
            let ld = |v: &[f64], i| F2::load(v, i);
            let ea = End2 {
                r: [ld(&self.rx, p), ld(&self.ry, p), ld(&self.rz, p)],
                rs: ld(&self.rs, p),
                len: ld(&self.len, p),
                inv_len: ld(&self.inv, p),
            };
            let eb = End2 {
                r: [ld(&self.rx, b), ld(&self.ry, b), ld(&self.rz, b)],
                rs: ld(&self.rs, b),
                len: ld(&self.len, b),
                inv_len: ld(&self.inv, b),
            };
            let ema = End2 {
                r: [ea.r[0], ld(&self.mry, p), ea.r[2]],
                rs: ld(&self.mrs, p),
                len: ld(&self.mlen, p),
                inv_len: ld(&self.minv, p),
            };
            let emb = End2 {
                r: [eb.r[0], ld(&self.mry, b), eb.r[2]],
                rs: ld(&self.mrs, b),
                len: ld(&self.mlen, b),
                inv_len: ld(&self.minv, b),
            };
            let (a1, b1, n1) = segment_grad(&ea, &eb, nv);
            // The image runs b' → a'.
            let (b2, a2, n2) = segment_grad(&emb, &ema, nv);
            let dx = add(add(a1, b1), add(a2, b2));
            let dn = add(n1, n2);
            let da = [-(a1[0] + a2[0]), a2[1] - a1[1], -(a1[2] + a2[2])];
            let db = [-(b1[0] + b2[0]), b2[1] - b1[1], -(b1[2] + b2[2])];
            for s in 0..2 {
                let w = F2::load(&self.gamma[s], p);
                for c in 0..3 {
                    if c == 1 && !Y {
                        continue;
                    }
                    (w * da[c]).add_to(&mut self.q[s][c], p);
                    (w * db[c]).store(&mut self.qb[s][c], p);
                    ax[s][c] = ax[s][c] + w * dx[c];
                }
                for c in 0..3 {
                    an[s][c] = an[s][c] + w * dn[c];
                }
            }
        }
        let coords: &[usize] = if Y { &[0, 1, 2] } else { &[0, 2] };
        for (s, hs) in h.into_iter().enumerate() {
            for (j, &c) in coords.iter().enumerate() {
                let (q, qb) = (&self.q[s][c], &self.qb[s][c]);
                let row = &mut hs[j * nl..(j + 1) * nl];
                row.copy_from_slice(&q[..nl]);
                for (r, v) in row[nc..].iter_mut().zip(&qb[..np]) {
                    *r += v;
                }
            }
        }
        RowGrad {
            dx: std::array::from_fn(|s| std::array::from_fn(|c| ax[s][c].sum())),
            dn: std::array::from_fn(|s| std::array::from_fn(|c| an[s][c].sum())),
        }
    }
}
