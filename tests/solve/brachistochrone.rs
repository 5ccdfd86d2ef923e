//! An optimal-control-shaped NLP: the brachistochrone by trapezoidal
//! collocation with free final time (the structure of the target problems:
//! banded defects plus a dense column and row for t_f). Nodes k = 0..=N
//! carry (x, y, v, θ); the defects are
//! z_{k+1} − z_k − (t_f h/2)(f(k) + f(k+1)) = 0, h = 1/N, with
//! ẋ = v sin θ, ẏ = −v cos θ, v̇ = g cos θ. Boundary values are fixed by
//! bounds (x: 0 → 10, y: 10 → 5, v(0) = 0). Derivatives come from num-dual on
//! the local defect function; the v-defect lists v_k twice in its Jacobian
//! row (repeated triplets are summed by the solver).
//!
//! Reference: the cycloid through the end points, t* = φ √(r/g) with
//! (φ − sin φ)/(1 − cos φ) = Δx/Δy and r = Δy/(1 − cos φ) (analytic;
//! Dymos reports 1.8016 s for the same data).

use crate::support::sqp;
use mdl::solve::{Nlp, PrintLevel, Sqp, Status};
use num_dual::{Dual64, DualNum, HyperDual64};

const G: f64 = 9.80665;

struct Brachistochrone {
    nodes: usize,
}

/// Local variables of a defect: [z_k, z_k+1, v_k, θ_k, v_k+1, θ_k+1, t_f].
fn defect<D: DualNum<Primitive = f64> + Copy>(s: usize, l: &[D; 7], h: f64) -> D {
    let f = |v: D, th: D| match s {
        0 => v * th.sin(),
        1 => -(v * th.cos()),
        _ => th.cos() * G,
    };
    l[1] - l[0] - l[6] * (f(l[2], l[3]) + f(l[4], l[5])) * (0.5 * h)
}

impl Brachistochrone {
    fn tf(&self) -> usize {
        4 * self.nodes
    }
    fn h(&self) -> f64 {
        1.0 / (self.nodes - 1) as f64
    }
    /// Global indices of the local variables of defect (segment k, state s).
    fn locals(&self, k: usize, s: usize) -> [usize; 7] {
        [
            4 * k + s,
            4 * (k + 1) + s,
            4 * k + 2,
            4 * k + 3,
            4 * (k + 1) + 2,
            4 * (k + 1) + 3,
            self.tf(),
        ]
    }
    fn local_values(&self, x: &[f64], k: usize, s: usize) -> [f64; 7] {
        self.locals(k, s).map(|i| x[i])
    }
}

impl Nlp for Brachistochrone {
    fn n(&self) -> usize {
        4 * self.nodes + 1
    }
    fn m(&self) -> usize {
        3 * (self.nodes - 1)
    }
    fn variable_bounds(&self, xl: &mut [f64], xu: &mut [f64]) {
        for k in 0..self.nodes {
            xl[4 * k..4 * k + 4].copy_from_slice(&[
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
                0.01,
            ]);
            xu[4 * k..4 * k + 4].copy_from_slice(&[
                f64::INFINITY,
                f64::INFINITY,
                f64::INFINITY,
                3.13,
            ]);
        }
        let last = 4 * (self.nodes - 1);
        for (i, v) in [(0, 0.0), (1, 10.0), (2, 0.0), (last, 10.0), (last + 1, 5.0)] {
            xl[i] = v;
            xu[i] = v;
        }
        xl[self.tf()] = 0.5;
        xu[self.tf()] = 10.0;
    }
    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]) {
        gl.fill(0.0);
        gu.fill(0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        for k in 0..self.nodes {
            let t = k as f64 * self.h();
            x[4 * k] = 10.0 * t;
            x[4 * k + 1] = 10.0 - 5.0 * t;
            x[4 * k + 2] = 9.9 * t;
            x[4 * k + 3] = 0.01 + (1.6 - 0.01) * t;
        }
        x[self.tf()] = 2.0;
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        x[self.tf()]
    }
    fn gradient(&mut self, _x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        g[self.tf()] = 1.0;
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        for k in 0..self.nodes - 1 {
            for s in 0..3 {
                c[3 * k + s] = defect(s, &self.local_values(x, k, s), self.h());
            }
        }
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let (mut r, mut c) = (Vec::new(), Vec::new());
        for k in 0..self.nodes - 1 {
            for s in 0..3 {
                for i in self.locals(k, s) {
                    r.push(3 * k + s);
                    c.push(i);
                }
            }
        }
        (r, c)
    }
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) {
        let mut idx = 0;
        for k in 0..self.nodes - 1 {
            for s in 0..3 {
                let l = self.local_values(x, k, s);
                for a in 0..7 {
                    let ld: [Dual64; 7] =
                        std::array::from_fn(|b| Dual64::new(l[b], if a == b { 1.0 } else { 0.0 }));
                    vals[idx] = defect(s, &ld, self.h()).eps;
                    idx += 1;
                }
            }
        }
    }
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        // Nonlinear locals are 2..7 (v, θ at both nodes and t_f).
        let (mut r, mut c) = (Vec::new(), Vec::new());
        for k in 0..self.nodes - 1 {
            for s in 0..3 {
                let g = self.locals(k, s);
                for a in 2..7 {
                    for b in 2..=a {
                        r.push(g[a].max(g[b]));
                        c.push(g[a].min(g[b]));
                    }
                }
            }
        }
        (r, c)
    }
    fn hessian_values(&mut self, x: &[f64], _obj_factor: f64, lambda: &[f64], vals: &mut [f64]) {
        let mut idx = 0;
        for k in 0..self.nodes - 1 {
            for s in 0..3 {
                let l = self.local_values(x, k, s);
                let lam = lambda[3 * k + s];
                for a in 2..7 {
                    for b in 2..=a {
                        let ld: [HyperDual64; 7] = std::array::from_fn(|i| {
                            HyperDual64::new(
                                l[i],
                                if i == a { 1.0 } else { 0.0 },
                                if i == b { 1.0 } else { 0.0 },
                                0.0,
                            )
                        });
                        vals[idx] = lam * defect(s, &ld, self.h()).eps1eps2;
                        idx += 1;
                    }
                }
            }
        }
    }
}

/// Cycloid time from (0, 10) to (10, 5): bisection on φ.
fn cycloid_time(dx: f64, dy: f64) -> f64 {
    let ratio = |p: f64| (p - p.sin()) / (1.0 - p.cos());
    let (mut lo, mut hi): (f64, f64) = (1e-6, 2.0 * std::f64::consts::PI - 1e-6);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < dx / dy {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let phi = 0.5 * (lo + hi);
    let r = dy / (1.0 - phi.cos());
    phi * (r / G).sqrt()
}

#[test]
fn brachistochrone_trapezoidal_301_nodes() {
    let mut nlp = Brachistochrone { nodes: 301 };
    let mut settings = sqp();
    if std::env::var_os("SQP_LOG").is_some() {
        settings.print_level = PrintLevel::Iterations;
    }
    let mut sqp = Sqp::new(settings).expect("valid settings");
    let sol = sqp.solve(&mut nlp);
    eprintln!(
        "brachistochrone n={} m={}: {:?}, t_f = {:.8}, {}",
        nlp.n(),
        nlp.m(),
        sol.status,
        sol.objective,
        sol.info
    );
    assert_eq!(sol.status, Status::Solved);
    let t_star = cycloid_time(10.0, 5.0);
    eprintln!("cycloid t* = {t_star:.8}");
    // Trapezoidal collocation error is O(h²), h = 1/300: 1e-4 relative.
    assert!(
        ((sol.objective - t_star) / t_star).abs() <= 1e-4,
        "t_f = {}",
        sol.objective
    );
}
