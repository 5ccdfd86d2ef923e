//! Compressed sparse Jacobians by forward mode: the columns of one colour
//! (see [`color`](super::color)) are seeded together in one direction, `K`
//! directions are carried at once in `DualSVec64<K>`, and the Jacobian costs
//! `⌈colours / K⌉` tape sweeps (Curtis–Powell–Reid compression with the
//! Gebremedhin–Manne–Pothen colouring). Each sweep also yields the function
//! values (the real parts of the duals: equal to the `f64` tape up to a few
//! ulps where num-dual uses another formula, e.g. `tanh`). The width `K` is chosen from the number of colours
//! (1, 2, 3, 4, 5, 6, 8, 12 or 16; above 16 colours, 8 or 16, whichever
//! wastes fewer lanes).
//!
//! Workspaces live inside the plan ([`Scratch`]): no allocation per call
//! after the first.

use super::color::{color_columns, Coloring};
use super::sparsity::Pattern;
use super::tape::Tape;
use super::workspace::{by_width, Scratch};
use num_dual::DualSVec64;

/// Pattern, colouring and seeds of a compressed Jacobian, built once per tape.
#[derive(Clone, Debug)]
pub struct JacobianPlan {
    pattern: Pattern,
    coloring: Coloring,
    width: usize,
    n_sweeps: usize,
    n_inputs: usize,
    n_outputs: usize,
    /// Per sweep: (entry, row, lane) of every entry recovered in it.
    sweep_entries: Vec<Vec<(usize, usize, usize)>>,
    scratch: Scratch,
}

/// Lane width for `c` colours.
fn width_for(c: usize) -> usize {
    const W: [usize; 9] = [1, 2, 3, 4, 5, 6, 8, 12, 16];
    if let Some(&w) = W.iter().find(|&&w| w >= c) {
        return w;
    }
    if c.div_ceil(16) * 16 <= c.div_ceil(8) * 8 {
        16
    } else {
        8
    }
}

impl JacobianPlan {
    /// Finds the pattern of `tape`, colours its columns and prepares the sweeps.
    pub fn new(tape: &Tape) -> JacobianPlan {
        let pattern = tape.jacobian_pattern();
        let coloring = color_columns(&pattern);
        let used_colors = if pattern.nnz() == 0 {
            0
        } else {
            coloring.n_colors
        };
        let width = width_for(used_colors.max(1));
        let n_sweeps = used_colors.div_ceil(width).max(1);
        let mut sweep_entries = vec![Vec::new(); n_sweeps];
        for (e, (r, c)) in pattern.iter().enumerate() {
            let color = coloring.colors[c];
            sweep_entries[color / width].push((e, r, color % width));
        }
        JacobianPlan {
            pattern,
            coloring,
            width,
            n_sweeps,
            n_inputs: tape.n_inputs(),
            n_outputs: tape.n_outputs(),
            sweep_entries,
            scratch: Scratch::default(),
        }
    }

    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }
    pub fn coloring(&self) -> &Coloring {
        &self.coloring
    }
    /// Directions carried per sweep (`K`).
    pub fn width(&self) -> usize {
        self.width
    }
    /// Tape sweeps per Jacobian.
    pub fn n_sweeps(&self) -> usize {
        self.n_sweeps
    }
    pub fn nnz(&self) -> usize {
        self.pattern.nnz()
    }

    /// Jacobian at one point; `vals` in pattern (CSR) order.
    ///
    /// # Panics
    /// If the lengths do not match the tape and the pattern.
    pub fn eval(&self, tape: &Tape, x: &[f64], vals: &mut [f64]) {
        self.run(tape, 1, x, vals, None);
    }

    /// Jacobian and function values at one point.
    pub fn eval_with_values(&self, tape: &Tape, x: &[f64], vals: &mut [f64], values: &mut [f64]) {
        self.run(tape, 1, x, vals, Some(values));
    }

    /// Jacobians at `n_points` points: `x[i * n_points + k]`, entry `e` of
    /// point `k` in `vals[e * n_points + k]`, output `j` of point `k` in
    /// `values[j * n_points + k]`.
    ///
    /// # Panics
    /// If the lengths do not match the tape, the pattern and `n_points`.
    pub fn eval_batch(
        &self,
        tape: &Tape,
        n_points: usize,
        x: &[f64],
        vals: &mut [f64],
        values: &mut [f64],
    ) {
        self.run(tape, n_points, x, vals, Some(values));
    }

    fn run(&self, tape: &Tape, n: usize, x: &[f64], vals: &mut [f64], values: Option<&mut [f64]>) {
        assert!(
            tape.n_inputs() == self.n_inputs && tape.n_outputs() == self.n_outputs,
            "JacobianPlan used with a different tape"
        );
        assert_eq!(
            x.len(),
            self.n_inputs * n,
            "JacobianPlan: wrong input length"
        );
        assert_eq!(
            vals.len(),
            self.pattern.nnz() * n,
            "JacobianPlan: wrong values length"
        );
        if let Some(v) = &values {
            assert_eq!(
                v.len(),
                self.n_outputs * n,
                "JacobianPlan: wrong function values length"
            );
        }
        by_width!(
            self.width,
            [1, 2, 3, 4, 5, 6, 8, 12],
            16,
            sweep(self, tape, n, x, vals, values)
        )
    }
}

fn sweep<const K: usize>(
    plan: &JacobianPlan,
    tape: &Tape,
    n: usize,
    x: &[f64],
    vals: &mut [f64],
    mut values: Option<&mut [f64]>,
) {
    plan.scratch.chunks(tape, n, |k0, m, xd, yd, work| {
        for s in 0..plan.n_sweeps {
            for i in 0..plan.n_inputs {
                let c = plan.coloring.colors[i];
                let seed = if c / K == s {
                    DualSVec64::<K>::from_re(0.0).derivative(c % K)
                } else {
                    DualSVec64::<K>::from_re(0.0)
                };
                let xs = &x[i * n + k0..][..m];
                for (d, &xv) in xd[i * m..][..m].iter_mut().zip(xs) {
                    *d = seed;
                    d.re = xv;
                }
            }
            tape.eval_batch(m, xd, yd, work);
            for &(e, r, lane) in &plan.sweep_entries[s] {
                let ys = &yd[r * m..][..m];
                for (v, y) in vals[e * n + k0..][..m].iter_mut().zip(ys) {
                    *v = match &y.eps.0 {
                        Some(d) => d[lane],
                        None => 0.0,
                    };
                }
            }
            if s == 0 {
                if let Some(out) = values.as_deref_mut() {
                    for j in 0..plan.n_outputs {
                        let ys = &yd[j * m..][..m];
                        for (o, y) in out[j * n + k0..][..m].iter_mut().zip(ys) {
                            *o = y.re;
                        }
                    }
                }
            }
        }
    })
}
