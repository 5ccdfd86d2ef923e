//! The problem as the SQP iteration sees it: variables `x̃ = x / d_x`
//! (from [`Nlp::variable_scaling`] hints), objective `s_f f` and constraints
//! `s_c ⊙ c`. With automatic scaling, `s_f` and `s_c` follow IPOPT's
//! gradient-based rule (Wächter & Biegler 2006, §3.8): at the starting point
//! a function whose largest gradient entry exceeds `g_max` (100) is scaled
//! down to `g_max`; none is scaled up. Evaluations are counted and timed.

use super::nlp::Nlp;
use super::solution::Info;
use std::time::Instant;

/// Scaled view of an [`Nlp`].
pub(crate) struct Scaled<'a> {
    nlp: &'a mut dyn Nlp,
    pub n: usize,
    pub m: usize,
    /// Variable scales `d_x` (`x = d_x ⊙ x̃`).
    pub dx: Vec<f64>,
    /// Objective scale.
    pub sf: f64,
    /// Constraint scales.
    pub sc: Vec<f64>,
    pub jac_rows: Vec<usize>,
    pub jac_cols: Vec<usize>,
    pub hess_rows: Vec<usize>,
    pub hess_cols: Vec<usize>,
    /// The pattern of [`Nlp::hessian_values_convexified`] when it differs
    /// ([`Nlp::hessian_structure_convexified`]).
    pub hess_convexified: Option<(Vec<usize>, Vec<usize>)>,
    xbuf: Vec<f64>,
    lbuf: Vec<f64>,
    pub info: Info,
}

impl<'a> Scaled<'a> {
    /// Wraps `nlp`; checks the patterns. Scales are 1 until
    /// [`Scaled::set_function_scaling`].
    pub fn new(nlp: &'a mut dyn Nlp) -> Result<Scaled<'a>, String> {
        let (n, m) = (nlp.n(), nlp.m());
        let (jac_rows, jac_cols) = nlp.jacobian_structure();
        let (hess_rows, hess_cols) = nlp.hessian_structure();
        if jac_rows.len() != jac_cols.len() {
            return Err("jacobian_structure: rows and cols differ in length".into());
        }
        if let Some(k) = (0..jac_rows.len()).find(|&k| jac_rows[k] >= m || jac_cols[k] >= n) {
            return Err(format!(
                "jacobian_structure entry {k} = ({}, {}) outside {m} x {n}",
                jac_rows[k], jac_cols[k]
            ));
        }
        let hess_convexified = nlp.hessian_structure_convexified();
        let patterns = std::iter::once(("hessian_structure", &hess_rows, &hess_cols)).chain(
            hess_convexified
                .iter()
                .map(|(r, c)| ("hessian_structure_convexified", r, c)),
        );
        for (what, rows, cols) in patterns {
            if rows.len() != cols.len() {
                return Err(format!("{what}: rows and cols differ in length"));
            }
            if let Some(k) = (0..rows.len()).find(|&k| rows[k] >= n || cols[k] >= n) {
                return Err(format!(
                    "{what} entry {k} = ({}, {}) outside {n} x {n}",
                    rows[k], cols[k]
                ));
            }
        }
        let mut dx = vec![1.0; n];
        if let Some(hint) = nlp.variable_scaling() {
            if hint.len() != n {
                return Err(format!(
                    "variable_scaling has {} entries, expected {n}",
                    hint.len()
                ));
            }
            for (d, h) in dx.iter_mut().zip(&hint) {
                if h.is_finite() && *h > 0.0 {
                    *d = *h;
                } else {
                    return Err(format!(
                        "variable_scaling entry {h} is not positive and finite"
                    ));
                }
            }
        }
        Ok(Scaled {
            nlp,
            n,
            m,
            dx,
            sf: 1.0,
            sc: vec![1.0; m],
            jac_rows,
            jac_cols,
            hess_rows,
            hess_cols,
            hess_convexified,
            xbuf: vec![0.0; n],
            lbuf: vec![0.0; m],
            info: Info::default(),
        })
    }

    fn unscale(&mut self, xs: &[f64]) {
        for i in 0..self.n {
            self.xbuf[i] = xs[i] * self.dx[i];
        }
    }

    /// Unscaled point `x = d_x ⊙ x̃`.
    pub fn to_unscaled(&self, xs: &[f64], x: &mut [f64]) {
        for i in 0..self.n {
            x[i] = xs[i] * self.dx[i];
        }
    }

    /// Scaled objective.
    pub fn objective(&mut self, xs: &[f64]) -> f64 {
        self.unscale(xs);
        let t = Instant::now();
        let f = self.nlp.objective(&self.xbuf);
        self.info.time_derivatives += t.elapsed().as_secs_f64();
        self.info.n_obj += 1;
        self.sf * f
    }

    /// Scaled gradient with respect to `x̃`.
    pub fn gradient(&mut self, xs: &[f64], g: &mut [f64]) {
        self.unscale(xs);
        let t = Instant::now();
        self.nlp.gradient(&self.xbuf, g);
        self.info.time_derivatives += t.elapsed().as_secs_f64();
        self.info.n_grad += 1;
        for i in 0..self.n {
            g[i] *= self.sf * self.dx[i];
        }
    }

    /// Scaled constraints.
    pub fn constraints(&mut self, xs: &[f64], c: &mut [f64]) {
        self.unscale(xs);
        let t = Instant::now();
        self.nlp.constraints(&self.xbuf, c);
        self.info.time_derivatives += t.elapsed().as_secs_f64();
        self.info.n_con += 1;
        for j in 0..self.m {
            c[j] *= self.sc[j];
        }
    }

    /// Scaled Jacobian values.
    pub fn jacobian(&mut self, xs: &[f64], vals: &mut [f64]) {
        self.unscale(xs);
        let t = Instant::now();
        self.nlp.jacobian_values(&self.xbuf, vals);
        self.info.time_derivatives += t.elapsed().as_secs_f64();
        self.info.n_jac += 1;
        for (k, v) in vals.iter_mut().enumerate() {
            *v *= self.sc[self.jac_rows[k]] * self.dx[self.jac_cols[k]];
        }
    }

    /// Hessian of `obj_factor f̃ + Σ λ̃ c̃` with respect to `x̃`.
    pub fn hessian(&mut self, xs: &[f64], obj_factor: f64, lambda: &[f64], vals: &mut [f64]) {
        self.unscale(xs);
        for j in 0..self.m {
            self.lbuf[j] = lambda[j] * self.sc[j];
        }
        let t = Instant::now();
        self.nlp
            .hessian_values(&self.xbuf, obj_factor * self.sf, &self.lbuf, vals);
        self.info.time_derivatives += t.elapsed().as_secs_f64();
        self.info.n_hess += 1;
        for (k, v) in vals.iter_mut().enumerate() {
            *v *= self.dx[self.hess_rows[k]] * self.dx[self.hess_cols[k]];
        }
    }

    /// [`Nlp::hessian_values_convexified`] on the scaled problem; `false`
    /// if the problem has none.
    pub fn hessian_convexified(
        &mut self,
        xs: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        vals: &mut [f64],
    ) -> bool {
        self.unscale(xs);
        for j in 0..self.m {
            self.lbuf[j] = lambda[j] * self.sc[j];
        }
        let t = Instant::now();
        let ok =
            self.nlp
                .hessian_values_convexified(&self.xbuf, obj_factor * self.sf, &self.lbuf, vals);
        self.info.time_derivatives += t.elapsed().as_secs_f64();
        if ok {
            self.info.n_hess += 1;
            let (rows, cols) = match &self.hess_convexified {
                Some((r, c)) => (r, c),
                None => (&self.hess_rows, &self.hess_cols),
            };
            for (k, v) in vals.iter_mut().enumerate() {
                *v *= self.dx[rows[k]] * self.dx[cols[k]];
            }
        }
        ok
    }

    /// IPOPT's gradient-based scaling from an unscaled-function gradient `g`
    /// and Jacobian `jac` taken (with `s_f = 1`, `s_c = 1`) at the start;
    /// rescales `f`, `g`, `c`, `jac` in place to the new scaling.
    pub fn set_function_scaling(
        &mut self,
        g_max: f64,
        min_value: f64,
        f: &mut f64,
        g: &mut [f64],
        c: &mut [f64],
        jac: &mut [f64],
    ) {
        let gnorm = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        self.sf = if gnorm > g_max {
            (g_max / gnorm).max(min_value)
        } else {
            1.0
        };
        let mut rmax = vec![0.0f64; self.m];
        for (k, v) in jac.iter().enumerate() {
            let r = self.jac_rows[k];
            rmax[r] = rmax[r].max(v.abs());
        }
        for j in 0..self.m {
            self.sc[j] = if rmax[j] > g_max {
                (g_max / rmax[j]).max(min_value)
            } else {
                1.0
            };
        }
        *f *= self.sf;
        g.iter_mut().for_each(|v| *v *= self.sf);
        for j in 0..self.m {
            c[j] *= self.sc[j];
        }
        for (k, v) in jac.iter_mut().enumerate() {
            *v *= self.sc[self.jac_rows[k]];
        }
    }
}
