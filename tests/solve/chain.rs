//! A larger sparse problem: a hanging chain of N rigid links of length
//! h = L/N between (0, 0) and (1, 0), minimising its potential energy
//! Σ h (y_i + y_{i+1})/2 subject to one length constraint per link
//! (n = 2(N−1) variables, m = N equality constraints, banded Jacobian and
//! Hessian). The reference is the continuous catenary
//! y = a cosh((x − ½)/a) − a cosh(1/(2a)) with 2a sinh(1/(2a)) = L, which the
//! discrete chain approaches to O(h²).

use crate::support::sqp;
use mdl::solve::{HessianMode, Nlp, PrintLevel, Sqp, SqpSettings, Status};

struct Chain {
    links: usize,
    h: f64,
}

impl Chain {
    /// Point `i` (0..=links) as (x, y), endpoints fixed.
    fn point(&self, x: &[f64], i: usize) -> (f64, f64) {
        if i == 0 {
            (0.0, 0.0)
        } else if i == self.links {
            (1.0, 0.0)
        } else {
            (x[2 * (i - 1)], x[2 * (i - 1) + 1])
        }
    }
    fn interior(&self, i: usize) -> bool {
        i > 0 && i < self.links
    }
}

impl Nlp for Chain {
    fn n(&self) -> usize {
        2 * (self.links - 1)
    }
    fn m(&self) -> usize {
        self.links
    }
    fn variable_bounds(&self, xl: &mut [f64], xu: &mut [f64]) {
        xl.fill(f64::NEG_INFINITY);
        xu.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, gl: &mut [f64], gu: &mut [f64]) {
        gl.fill(self.h * self.h);
        gu.fill(self.h * self.h);
    }
    fn initial_point(&self, x: &mut [f64]) {
        // A parabola of depth 0.6 (the links are then too short or long).
        for i in 1..self.links {
            let t = i as f64 / self.links as f64;
            x[2 * (i - 1)] = t;
            x[2 * (i - 1) + 1] = 2.4 * t * (t - 1.0);
        }
    }
    fn objective(&mut self, x: &[f64]) -> f64 {
        (1..self.links).map(|i| self.h * x[2 * (i - 1) + 1]).sum()
    }
    fn gradient(&mut self, _x: &[f64], g: &mut [f64]) {
        for i in 1..self.links {
            g[2 * (i - 1)] = 0.0;
            g[2 * (i - 1) + 1] = self.h;
        }
    }
    fn constraints(&mut self, x: &[f64], c: &mut [f64]) {
        for (j, cj) in c.iter_mut().enumerate() {
            let (xa, ya) = self.point(x, j);
            let (xb, yb) = self.point(x, j + 1);
            *cj = (xb - xa).powi(2) + (yb - ya).powi(2);
        }
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let (mut r, mut c) = (Vec::new(), Vec::new());
        for j in 0..self.links {
            for i in [j, j + 1] {
                if self.interior(i) {
                    r.extend([j, j]);
                    c.extend([2 * (i - 1), 2 * (i - 1) + 1]);
                }
            }
        }
        (r, c)
    }
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) {
        let mut k = 0;
        for j in 0..self.links {
            let (xa, ya) = self.point(x, j);
            let (xb, yb) = self.point(x, j + 1);
            for (i, s) in [(j, -2.0), (j + 1, 2.0)] {
                if self.interior(i) {
                    vals[k] = s * (xb - xa);
                    vals[k + 1] = s * (yb - ya);
                    k += 2;
                }
            }
        }
    }
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let (mut r, mut c) = (Vec::new(), Vec::new());
        for i in 1..self.links {
            let v = 2 * (i - 1);
            r.extend([v, v + 1]);
            c.extend([v, v + 1]);
            if i + 1 < self.links {
                r.extend([v + 2, v + 3]);
                c.extend([v, v + 1]);
            }
        }
        (r, c)
    }
    fn hessian_values(&mut self, _x: &[f64], _obj_factor: f64, lambda: &[f64], vals: &mut [f64]) {
        // Point i touches links i−1 and i; link i joins points i and i+1.
        let mut k = 0;
        for i in 1..self.links {
            let d = 2.0 * (lambda[i - 1] + lambda[i]);
            vals[k] = d;
            vals[k + 1] = d;
            k += 2;
            if i + 1 < self.links {
                vals[k] = -2.0 * lambda[i];
                vals[k + 1] = -2.0 * lambda[i];
                k += 2;
            }
        }
    }
}

/// The catenary parameter `a` with 2a sinh(1/(2a)) = L (bisection).
fn catenary_a(length: f64) -> f64 {
    let (mut lo, mut hi): (f64, f64) = (1e-3, 1e3);
    for _ in 0..200 {
        let a = 0.5 * (lo + hi);
        if 2.0 * a * (0.5 / a).sinh() > length {
            lo = a;
        } else {
            hi = a;
        }
    }
    0.5 * (lo + hi)
}

fn solve_chain(links: usize, hessian: HessianMode) -> (mdl::solve::Solution, Chain) {
    let length = 1.5;
    let mut chain = Chain {
        links,
        h: length / links as f64,
    };
    let mut settings = SqpSettings { hessian, ..sqp() };
    if std::env::var_os("SQP_LOG").is_some() {
        settings.print_level = PrintLevel::Iterations;
    }
    let mut sqp = Sqp::new(settings).expect("valid settings");
    let sol = sqp.solve(&mut chain);
    eprintln!(
        "chain N={links}: {:?}, f = {:.10}, {}",
        sol.status, sol.objective, sol.info
    );
    (sol, chain)
}

#[test]
fn hanging_chain_500_links_matches_catenary() {
    let links = 500;
    let (sol, chain) = solve_chain(links, HessianMode::Exact);
    assert_eq!(sol.status, Status::Solved);
    // Every link has length h to the constraint tolerance.
    assert!(sol.info.constraint_violation <= 1e-8);
    // Discrete vs continuous catenary: O(h²) with h = 3e-3; checked
    // at every point to 1e-5 (vertical distance to the curve at the same x).
    let a = catenary_a(1.5);
    let cat = |x: f64| a * ((x - 0.5) / a).cosh() - a * (0.5 / a).cosh();
    let mut worst: f64 = 0.0;
    for i in 1..links {
        let (x, y) = chain.point(&sol.x, i);
        worst = worst.max((y - cat(x)).abs());
    }
    eprintln!("max |y - catenary| = {worst:.2e}");
    assert!(worst <= 1e-5, "max deviation {worst}");
    // Potential energy vs ∫ y ds of the catenary, in closed form
    // a/2 + (a²/2) sinh(1/a) − a cosh(1/(2a)) L; relative 1e-5.
    let energy = a / 2.0 + a * a / 2.0 * (1.0 / a).sinh() - a * (0.5 / a).cosh() * 1.5;
    eprintln!("energy {} vs catenary {}", sol.objective, energy);
    assert!(((sol.objective - energy) / energy).abs() <= 1e-5);
}
