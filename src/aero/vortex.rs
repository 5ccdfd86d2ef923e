//! Biot–Savart kernels of straight vortex segments (Katz & Plotkin, "Low-Speed
//! Aerodynamics", 2nd ed., §10.4.5, eqs. 10.115–10.117), generic over the dual type.
//!
//! All kernels return the velocity induced by a unit circulation. A field point on a vortex
//! line (or its extension) gets zero velocity: a straight vortex induces none along itself.
//! The test is on real parts only, so it never branches on derivative parts.

use num_dual::DualNum;

use super::tangent::KernelNum;

/// A point or vector in space (x downstream, y to starboard, z up).
pub type V3<D> = [D; 3];

const FOUR_PI: f64 = 4.0 * std::f64::consts::PI;
/// Squared sine of the angle below which a field point counts as lying on the vortex line.
const ON_LINE_SIN2: f64 = 1e-24;

#[inline]
pub fn sub<D: KernelNum>(a: V3<D>, b: V3<D>) -> V3<D> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn add<D: KernelNum>(a: V3<D>, b: V3<D>) -> V3<D> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn scale<D: KernelNum>(a: V3<D>, s: D) -> V3<D> {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
pub fn dot<D: KernelNum>(a: V3<D>, b: V3<D>) -> D {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn cross<D: KernelNum>(a: V3<D>, b: V3<D>) -> V3<D> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a + t (b − a)`.
#[inline]
pub fn lerp<D: KernelNum>(a: V3<D>, b: V3<D>, t: f64) -> V3<D> {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

/// The mirror image of a point across the symmetry plane y = 0.
#[inline]
pub fn mirror<D: KernelNum>(a: V3<D>) -> V3<D> {
    [a[0], -a[1], a[2]]
}

/// Velocity at `p` induced by the finite segment `a → b` of unit circulation. K&P eq.
/// 10.115, `v = (r₁×r₂)/|r₁×r₂|² · r₀·(r₁/|r₁| − r₂/|r₂|) / 4π`, in the equivalent form with
/// one division, `v = (r₁×r₂) (|r₁| + |r₂|) / (|r₁||r₂| (|r₁||r₂| + r₁·r₂)) / 4π`
/// (`r₀ = b − a`, `r₁ = p − a`, `r₂ = p − b`).
#[inline]
pub fn segment<D: DualNum<Primitive = f64> + Copy>(p: V3<D>, a: V3<D>, b: V3<D>) -> V3<D> {
    match segment_parts(p, a, b) {
        Some((c, k)) => scale(c, k),
        None => [D::zero(); 3],
    }
}

/// `n · v` for the segment `a → b` at `p` ([`segment`] projected on `n` before scaling,
/// which saves a third of the dual operations when only the normal velocity is needed).
#[inline]
pub fn segment_normal<D: DualNum<Primitive = f64> + Copy>(
    p: V3<D>,
    a: V3<D>,
    b: V3<D>,
    n: V3<D>,
) -> D {
    match segment_parts(p, a, b) {
        Some((c, k)) => dot(c, n) * k,
        None => D::zero(),
    }
}

/// The direction `r₁×r₂` and the factor of [`segment`]; `None` on the vortex line.
#[inline]
fn segment_parts<D: DualNum<Primitive = f64> + Copy>(
    p: V3<D>,
    a: V3<D>,
    b: V3<D>,
) -> Option<(V3<D>, D)> {
    let r1 = sub(p, a);
    let r2 = sub(p, b);
    let c = cross(r1, r2);
    let c2 = dot(c, c);
    let r1s = dot(r1, r1);
    let r2s = dot(r2, r2);
    if c2.re() <= ON_LINE_SIN2 * r1s.re() * r2s.re() || r1s.re() == 0.0 || r2s.re() == 0.0 {
        return None;
    }
    let (l1, l2) = (r1s.sqrt(), r2s.sqrt());
    let l12 = l1 * l2;
    Some((c, (l1 + l2) / (l12 * (l12 + dot(r1, r2)) * FOUR_PI)))
}

/// Velocity at `p` induced by the semi-infinite line starting at `a` and running to +∞
/// along +x, of unit circulation with vorticity along +x (K&P eq. 10.117 with θ₂ → π):
/// `v = (x̂ × r)/|x̂ × r|² (1 + x̂·r/|r|) / 4π`, `r = p − a`, evaluated as
/// `(x̂ × r) (|r| + r_x) / (|r| |x̂ × r|² 4π)` (one division, no cancellation downstream).
#[inline]
pub fn semi_infinite_x<D: DualNum<Primitive = f64> + Copy>(p: V3<D>, a: V3<D>) -> V3<D> {
    let r = sub(p, a);
    let h2 = r[1] * r[1] + r[2] * r[2];
    let rs = h2 + r[0] * r[0];
    if h2.re() <= ON_LINE_SIN2 * rs.re() || rs.re() == 0.0 {
        return [D::zero(); 3];
    }
    let len = rs.sqrt();
    let k = (len + r[0]) / (len * h2 * FOUR_PI);
    [D::zero(), -r[2] * k, r[1] * k]
}

/// Velocity at `p` induced by a horseshoe vortex of unit circulation: from +∞ along the
/// trailing leg to `a`, the bound segment `a → b`, and back to +∞ from `b`
/// (K&P §12.1). With `a` inboard of `b` on the starboard wing the circulation is positive
/// for positive lift.
#[inline]
pub fn horseshoe<D: DualNum<Primitive = f64> + Copy>(p: V3<D>, a: V3<D>, b: V3<D>) -> V3<D> {
    let v = add(segment(p, a, b), semi_infinite_x(p, b));
    sub(v, semi_infinite_x(p, a))
}
