//! Filter line-search acceptance (Wächter & Biegler 2006, "On the
//! implementation of an interior-point filter line-search algorithm",
//! Math. Program. 106, §2.3, Algorithm A), applied to SQP steps as in
//! Fletcher & Leyffer 2002 but with W&B's switching rule and Armijo
//! f-type steps.
//!
//! A trial point `(θ, f)` (θ = ℓ1 constraint violation, f = objective, both
//! of the scaled problem) is accepted when it is not dominated by the filter
//! and it improves on the current point either
//! - by the *f-type* rule: when the switching condition
//!   `gᵀd < 0` and `α (−gᵀd)^{s_φ} > δ θ^{s_θ}` holds and `θ ≤ θ_min`, the
//!   Armijo condition `f_t ≤ f + η α gᵀd` is required (W&B eq. 19–20), and
//!   the filter is not augmented;
//! - otherwise by the *h-type* rule `θ_t ≤ (1−γ_θ) θ` or `f_t ≤ f − γ_φ θ`
//!   (W&B eq. 18), after which the filter is augmented with
//!   `((1−γ_θ) θ, f − γ_φ θ)`.
//!
//! Constants are W&B's / IPOPT's defaults.

/// Margin γ_θ on the violation (IPOPT `gamma_theta`).
const GAMMA_THETA: f64 = 1e-5;
/// Margin γ_φ on the objective (IPOPT `gamma_phi`).
const GAMMA_PHI: f64 = 1e-8;
/// Switching-rule exponent s_θ (IPOPT `s_theta`).
const S_THETA: f64 = 1.1;
/// Switching-rule exponent s_φ (IPOPT `s_phi`).
const S_PHI: f64 = 2.3;
/// Switching-rule factor δ (IPOPT `delta`).
const DELTA: f64 = 1.0;
/// Safety factor γ_α of the minimal step length (IPOPT `alpha_min_frac`).
const GAMMA_ALPHA: f64 = 0.05;

/// Outcome of the acceptance test of one trial point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Rejected (dominated by the filter, or not enough progress).
    Reject,
    /// Accepted by the Armijo condition on `f`: the filter stays as it is.
    FType,
    /// Accepted by sufficient decrease of θ or f: augment the filter.
    HType,
}

/// The filter: pairs `(θ_j, f_j)` (margins already applied) that trial
/// points must not be dominated by, plus the bounds θ_max and θ_min.
#[derive(Debug, Clone)]
pub(crate) struct Filter {
    entries: Vec<(f64, f64)>,
    theta_max: f64,
    theta_min: f64,
}

impl Filter {
    /// A filter for a solve starting with violation `theta0`:
    /// θ_max = `theta_max_factor`·max(1, θ₀) (W&B §3.1: factor 1e4),
    /// θ_min = 1e-4·max(1, θ₀).
    pub fn new(theta0: f64, theta_max_factor: f64) -> Filter {
        let t = theta0.max(1.0);
        Filter {
            entries: Vec::new(),
            theta_max: theta_max_factor * t,
            theta_min: 1e-4 * t,
        }
    }

    /// `true` when `(theta, f)` is acceptable to the filter (not dominated
    /// by any entry and below θ_max).
    pub fn acceptable(&self, theta: f64, f: f64) -> bool {
        theta.is_finite()
            && f.is_finite()
            && theta < self.theta_max
            && self.entries.iter().all(|&(tj, fj)| theta < tj || f < fj)
    }

    /// Adds the current point with margins; drops entries it dominates.
    pub fn augment(&mut self, theta: f64, f: f64) {
        let (te, fe) = ((1.0 - GAMMA_THETA) * theta, f - GAMMA_PHI * theta);
        self.entries.retain(|&(tj, fj)| tj < te || fj < fe);
        self.entries.push((te, fe));
    }

    /// Empties the filter (θ_max and θ_min stay).
    pub fn clear(&mut self) {
        self.entries.clear();
    }

    /// Number of entries (for tests).
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// The switching condition (W&B eq. 19) for a step of length `alpha`
    /// with directional derivative `gd = gᵀd` at violation `theta`.
    fn switching(alpha: f64, gd: f64, theta: f64) -> bool {
        gd < 0.0 && alpha * (-gd).powf(S_PHI) > DELTA * theta.powf(S_THETA)
    }

    /// Smallest step length before the line search gives up (W&B eq. 23).
    pub fn alpha_min(&self, gd: f64, theta: f64) -> f64 {
        let m = if gd < 0.0 {
            let mut a = GAMMA_THETA.min(GAMMA_PHI * theta / -gd);
            if theta <= self.theta_min {
                a = a.min(DELTA * theta.powf(S_THETA) / (-gd).powf(S_PHI));
            }
            a
        } else {
            GAMMA_THETA
        };
        GAMMA_ALPHA * m
    }

    /// Acceptance of the trial `(theta_t, f_t)` reached with step length
    /// `alpha` from `(theta, f)`, where `gd = gᵀd` and `eta` is the Armijo
    /// constant.
    pub fn test(
        &self,
        (theta, f): (f64, f64),
        (theta_t, f_t): (f64, f64),
        alpha: f64,
        gd: f64,
        eta: f64,
    ) -> Verdict {
        if !self.acceptable(theta_t, f_t) {
            return Verdict::Reject;
        }
        if theta <= self.theta_min && Self::switching(alpha, gd, theta) {
            return if f_t <= f + eta * alpha * gd {
                Verdict::FType
            } else {
                Verdict::Reject
            };
        }
        if theta_t <= (1.0 - GAMMA_THETA) * theta || f_t <= f - GAMMA_PHI * theta {
            Verdict::HType
        } else {
            Verdict::Reject
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Exact comparisons: the rules are inequalities on given numbers.

    #[test]
    fn dominated_points_are_rejected() {
        let mut fl = Filter::new(1.0, 1e4);
        fl.augment(1.0, 10.0);
        // Worse in both θ and f than the entry (1−1e-5, 10−1e-8).
        assert!(!fl.acceptable(1.0, 10.0));
        assert!(fl.acceptable(0.5, 11.0));
        assert!(fl.acceptable(2.0, 9.0));
        assert!(!fl.acceptable(2e4, 0.0), "above θ_max = 1e4");
    }

    #[test]
    fn augment_drops_dominated_entries() {
        let mut fl = Filter::new(1.0, 1e4);
        fl.augment(1.0, 10.0);
        fl.augment(2.0, 12.0);
        assert_eq!(fl.len(), 2);
        // (0.5, 5) dominates both.
        fl.augment(0.5, 5.0);
        assert_eq!(fl.len(), 1);
    }

    #[test]
    fn f_type_needs_armijo_h_type_needs_progress() {
        let fl = Filter::new(1.0, 1e4);
        // θ = 0 ≤ θ_min and gd < 0: switching holds, Armijo decides.
        // f + ηαgd = 1 − 1e-4 · 1 · 1.
        assert_eq!(
            fl.test((0.0, 1.0), (0.0, 0.9), 1.0, -1.0, 1e-4),
            Verdict::FType
        );
        assert_eq!(
            fl.test((0.0, 1.0), (0.0, 0.99995), 1.0, -1.0, 1e-4),
            Verdict::Reject
        );
        // θ = 0.5 > θ_min = 1e-4: h-type; θ decreases enough.
        assert_eq!(
            fl.test((0.5, 1.0), (0.4, 1.5), 1.0, -1.0, 1e-4),
            Verdict::HType
        );
        // Neither θ nor f improves.
        assert_eq!(
            fl.test((0.5, 1.0), (0.5, 1.0), 1.0, -1.0, 1e-4),
            Verdict::Reject
        );
    }
}
