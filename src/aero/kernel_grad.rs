//! Normal-wash kernels of the lattice with their gradients with respect to every geometric
//! input, by hand-written reverse-mode differentiation (Griewank & Walther, "Evaluating
//! Derivatives", 2nd ed., §3.2: each intermediate's adjoint is the sum over its uses) of the
//! Biot–Savart formulas of [`super::vortex`] (Katz & Plotkin, "Low-Speed Aerodynamics",
//! 2nd ed., eqs. 10.115–10.117).
//!
//! Generic over the number type: with `f64` they are the scalar reference of
//! [`super::lanes`], which runs the same formulas on several lanes for the derivative path
//! of [`super::fast_vlm`]; with a forward dual number they give
//! gradient-times-direction products of the second-order path of [`super::hessian`]
//! (forward over reverse). The on-line tests look at real parts only, as in
//! [`super::vortex`], and a field point on a vortex line gets zero value and zero gradient.

use super::tangent::KernelNum;

use super::vortex::{add, cross, dot, mirror, scale, sub, V3};

const FOUR_PI: f64 = 4.0 * std::f64::consts::PI;
/// Same threshold as [`super::vortex`].
const ON_LINE_SIN2: f64 = 1e-24;

/// Value and gradient of a normal-wash kernel `f(x, n, ·)`.
#[derive(Clone, Copy, Debug)]
pub struct KernelGrad<D> {
    /// The normal wash `v · n`.
    pub value: D,
    /// `∂f/∂x` (field point).
    pub dx: V3<D>,
    /// `∂f/∂n` (normal): the induced velocity itself.
    pub dn: V3<D>,
    /// `∂f/∂a`: the segment's first end, or the leg point.
    pub da: V3<D>,
    /// `∂f/∂b`: the segment's second end (zero for a leg pair).
    pub db: V3<D>,
}

impl<D: KernelNum> KernelGrad<D> {
    fn zero() -> Self {
        let z = [D::k_zero(); 3];
        Self {
            value: D::k_zero(),
            dx: z,
            dn: z,
            da: z,
            db: z,
        }
    }
}

/// `n · v(x)` of the unit segment `a → b` (the one-division form of K&P eq. 10.115 used by
/// [`super::vortex::segment`]) and its gradient.
#[inline]
pub fn segment_normal_grad<D: KernelNum>(x: V3<D>, a: V3<D>, b: V3<D>, n: V3<D>) -> KernelGrad<D> {
    let r1 = sub(x, a);
    let r2 = sub(x, b);
    let c = cross(r1, r2);
    let c2 = dot(c, c);
    let r1s = dot(r1, r1);
    let r2s = dot(r2, r2);
    if c2.k_re() <= ON_LINE_SIN2 * r1s.k_re() * r2s.k_re() || r1s.k_re() == 0.0 || r2s.k_re() == 0.0
    {
        return KernelGrad::zero();
    }
    let (l1, l2) = (r1s.k_sqrt(), r2s.k_sqrt());
    let l12 = l1 * l2;
    let d = dot(r1, r2);
    let inv_den = (l12 * (l12 + d) * FOUR_PI).k_recip();
    let k = (l1 + l2) * inv_den;
    let cn = dot(c, n);
    // Reverse sweep, seeded with ∂f/∂f = 1.
    let gc = scale(n, k);
    let t = cn * inv_den; // ∂f/∂(l1 + l2)
    let gden = -(t * k); // ∂f/∂den, den = 4π (l12² + l12 d)
    let gl12 = gden * (l12 * 2.0 + d) * FOUR_PI;
    let gd = gden * l12 * FOUR_PI;
    let gl1 = t + gl12 * l2;
    let gl2 = t + gl12 * l1;
    let gr1 = add(
        add(scale(r1, gl1 / l1), scale(r2, gd)),
        cross(r2, gc), // ∂(gc · (r1 × r2))/∂r1 = r2 × gc
    );
    let gr2 = add(
        add(scale(r2, gl2 / l2), scale(r1, gd)),
        cross(gc, r1), // ∂(gc · (r1 × r2))/∂r2 = gc × r1
    );
    KernelGrad {
        value: cn * k,
        dx: add(gr1, gr2),
        dn: scale(c, k),
        da: [-gr1[0], -gr1[1], -gr1[2]],
        db: [-gr2[0], -gr2[1], -gr2[2]],
    }
}

/// `n · v(x)` of the unit semi-infinite line from `a` to +∞ along +x (K&P eq. 10.117 with
/// θ₂ → π, as [`super::vortex::semi_infinite_x`]) and its gradient (`db` is zero).
#[inline]
pub fn semi_infinite_normal_grad<D: KernelNum>(x: V3<D>, a: V3<D>, n: V3<D>) -> KernelGrad<D> {
    let r = sub(x, a);
    let h2 = r[1] * r[1] + r[2] * r[2];
    let rs = h2 + r[0] * r[0];
    if h2.k_re() <= ON_LINE_SIN2 * rs.k_re() || rs.k_re() == 0.0 {
        return KernelGrad::zero();
    }
    let len = rs.k_sqrt();
    let inv_den = (len * h2 * FOUR_PI).k_recip();
    let k = (len + r[0]) * inv_den;
    let m = r[1] * n[2] - r[2] * n[1];
    // Reverse sweep.
    let t = m * inv_den; // ∂f/∂(len + r_x)
    let gden = -(t * k); // den = 4π len h2
    let glen = t + gden * h2 * FOUR_PI;
    let grs = glen / (len * 2.0);
    let gh2 = gden * len * FOUR_PI + grs;
    let grx = t + grs * r[0] * 2.0;
    let gry = k * n[2] + gh2 * r[1] * 2.0;
    let grz = -(k * n[1]) + gh2 * r[2] * 2.0;
    KernelGrad {
        value: m * k,
        dx: [grx, gry, grz],
        dn: [D::k_zero(), -(r[2] * k), r[1] * k],
        da: [-grx, -gry, -grz],
        db: [D::k_zero(); 3],
    }
}

/// The leg pair `n · (v_leg(a) − v_leg(a'))` at `x` (`a'` the mirror image of the leg point
/// `a`, see [`super::vlm`]) and its gradient; `da` is with respect to `a` itself.
#[inline]
pub fn leg_pair_normal_grad<D: KernelNum>(x: V3<D>, a: V3<D>, n: V3<D>) -> KernelGrad<D> {
    let g1 = semi_infinite_normal_grad(x, a, n);
    let g2 = semi_infinite_normal_grad(x, mirror(a), n);
    KernelGrad {
        value: g1.value - g2.value,
        dx: sub(g1.dx, g2.dx),
        dn: sub(g1.dn, g2.dn),
        da: sub(g1.da, mirror(g2.da)),
        db: [D::k_zero(); 3],
    }
}

/// The bound segment `a → b` of a horseshoe plus its mirror image `b' → a'`, projected on
/// `n` at `x`, and its gradient (`da`, `db` with respect to `a` and `b` themselves).
#[inline]
pub fn bound_pair_normal_grad<D: KernelNum>(
    x: V3<D>,
    a: V3<D>,
    b: V3<D>,
    n: V3<D>,
) -> KernelGrad<D> {
    let g1 = segment_normal_grad(x, a, b, n);
    let g2 = segment_normal_grad(x, mirror(b), mirror(a), n);
    KernelGrad {
        value: g1.value + g2.value,
        dx: add(g1.dx, g2.dx),
        dn: add(g1.dn, g2.dn),
        da: add(g1.da, mirror(g2.db)),
        db: add(g1.db, mirror(g2.da)),
    }
}

/// A field point seen from one vortex end point: `r = x − a`, `|r|²`, `|r|`, `1/|r|`.
/// Every leg point is the end of up to two bound segments and the start of one trailing
/// leg, so one row of the matrix computes these once per leg point (and its mirror image)
/// instead of once per kernel: a third of the square roots and divisions.
#[derive(Clone, Copy, Debug)]
pub struct End<D> {
    pub r: V3<D>,
    pub rs: D,
    pub len: D,
    pub inv_len: D,
}

/// The [`End`] of `a` seen from `x`.
#[inline]
pub fn end<D: KernelNum>(x: V3<D>, a: V3<D>) -> End<D> {
    let r = sub(x, a);
    let rs = dot(r, r);
    let len = rs.k_sqrt();
    let inv_len = if rs.k_re() == 0.0 {
        D::k_zero()
    } else {
        len.k_recip()
    };
    End {
        r,
        rs,
        len,
        inv_len,
    }
}

/// Value, `∂/∂r₁`, `∂/∂r₂` and `∂/∂n` of [`segment_normal_grad`] from its two ends.
#[inline]
pub fn segment_ends_grad<D: KernelNum>(
    e1: &End<D>,
    e2: &End<D>,
    n: V3<D>,
) -> (D, V3<D>, V3<D>, V3<D>) {
    let (r1, r2) = (e1.r, e2.r);
    let c = cross(r1, r2);
    let c2 = dot(c, c);
    let z = [D::k_zero(); 3];
    if c2.k_re() <= ON_LINE_SIN2 * e1.rs.k_re() * e2.rs.k_re()
        || e1.rs.k_re() == 0.0
        || e2.rs.k_re() == 0.0
    {
        return (D::k_zero(), z, z, z);
    }
    let (l1, l2) = (e1.len, e2.len);
    let l12 = l1 * l2;
    let d = dot(r1, r2);
    let inv_den = (l12 * (l12 + d) * FOUR_PI).k_recip();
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
    (cn * k, gr1, gr2, scale(c, k))
}

/// Value, `∂/∂r` and `∂/∂n` of [`semi_infinite_normal_grad`] from its start point.
#[inline]
pub fn semi_end_grad<D: KernelNum>(e: &End<D>, n: V3<D>) -> (D, V3<D>, V3<D>) {
    let r = e.r;
    let h2 = r[1] * r[1] + r[2] * r[2];
    let z = [D::k_zero(); 3];
    if h2.k_re() <= ON_LINE_SIN2 * e.rs.k_re() || e.rs.k_re() == 0.0 {
        return (D::k_zero(), z, z);
    }
    let len = e.len;
    let inv_den = (len * h2 * FOUR_PI).k_recip();
    let k = (len + r[0]) * inv_den;
    let m = r[1] * n[2] - r[2] * n[1];
    let t = m * inv_den;
    let gden = -(t * k);
    let glen = t + gden * h2 * FOUR_PI;
    let gh2 = gden * len * FOUR_PI;
    let gl = glen * e.inv_len; // ∂|r|/∂r = r/|r|
    let gr = [
        t + gl * r[0],
        k * n[2] + (gh2 * 2.0 + gl) * r[1],
        -(k * n[1]) + (gh2 * 2.0 + gl) * r[2],
    ];
    (m * k, gr, [D::k_zero(), -(r[2] * k), r[1] * k])
}

/// The leg pair of leg point `l` ([`leg_pair_normal_grad`]) from the ends of `l` and of its
/// mirror image.
#[inline]
pub fn leg_pair_ends_grad<D: KernelNum>(e: &End<D>, em: &End<D>, n: V3<D>) -> KernelGrad<D> {
    let (v1, g1, n1) = semi_end_grad(e, n);
    let (v2, g2, n2) = semi_end_grad(em, n);
    KernelGrad {
        value: v1 - v2,
        dx: sub(g1, g2),
        dn: sub(n1, n2),
        // r = x − a, r' = x − M a: ∂/∂a = −g1 + M g2.
        da: sub(mirror(g2), g1),
        db: [D::k_zero(); 3],
    }
}

/// The bound pair of a panel ([`bound_pair_normal_grad`]) from the ends of `a`, `b` and of
/// their mirror images.
#[inline]
pub fn bound_pair_ends_grad<D: KernelNum>(
    ea: &End<D>,
    eb: &End<D>,
    ema: &End<D>,
    emb: &End<D>,
    n: V3<D>,
) -> KernelGrad<D> {
    let (v1, a1, b1, n1) = segment_ends_grad(ea, eb, n);
    // The image runs b' → a'.
    let (v2, b2, a2, n2) = segment_ends_grad(emb, ema, n);
    KernelGrad {
        value: v1 + v2,
        dx: add(add(a1, b1), add(a2, b2)),
        dn: add(n1, n2),
        da: [-(a1[0] + a2[0]), -a1[1] + a2[1], -(a1[2] + a2[2])],
        db: [-(b1[0] + b2[0]), -b1[1] + b2[1], -(b1[2] + b2[2])],
    }
}
