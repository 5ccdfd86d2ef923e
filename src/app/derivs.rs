//! The derivative check of `mdl derivs`: AD against central finite
//! differences and against the partials declared in the model, entry by
//! entry (like OpenMDAO's check_partials).

use super::functions::compile_function;
use super::summary::plural;
use super::AppError;
use crate::ir::{Bounds, Function, Model, VarRef};
use std::fmt::Write;

/// One compared entry of a derivative check.
#[derive(Clone, Debug)]
pub struct DerivEntry {
    pub function: String,
    pub output: String,
    pub input: String,
    pub point: usize,
    pub ad: f64,
    pub declared: Option<f64>,
    pub fd: f64,
    pub abs_err_fd: f64,
    pub rel_err_fd: f64,
    pub abs_err_declared: Option<f64>,
    pub rel_err_declared: Option<f64>,
}

/// The result of [`check_derivatives`].
#[derive(Clone, Debug, Default)]
pub struct DerivReport {
    pub tol: f64,
    pub points: Vec<Vec<(String, f64)>>,
    pub entries: Vec<DerivEntry>,
    /// The values, AD derivatives and finite differences that were not
    /// finite: a check there compares nothing.
    pub non_finite: Vec<NonFinite>,
}

/// A value of a derivative check that was not finite.
#[derive(Clone, Debug)]
pub struct NonFinite {
    pub function: String,
    pub output: String,
    /// The input of a derivative (`None` for the function's value).
    pub input: Option<String>,
    /// Which point of [`DerivReport::points`].
    pub point: usize,
    /// `value`, `AD`, `central FD` or `declared`.
    pub what: &'static str,
    pub value: f64,
}

impl DerivReport {
    /// Whether the check passes: every value is finite and every declared
    /// partial agrees with AD within the tolerance.
    pub fn passes(&self) -> bool {
        self.non_finite.is_empty() && self.all_agree()
    }
    /// The non-finite values as lines naming the function, output, input
    /// and the point.
    fn render_non_finite(&self, s: &mut String) {
        for n in &self.non_finite {
            let point: Vec<String> = self.points[n.point]
                .iter()
                .map(|(k, v)| format!("{k} = {v:.6e}"))
                .collect();
            let of = match &n.input {
                Some(i) => format!("d({})/d({i})", n.output),
                None => n.output.clone(),
            };
            let _ = writeln!(
                s,
                "not finite: {} of `{}`: {of} is {} at point {} ({})",
                n.what,
                n.function,
                n.value,
                n.point,
                point.join(", ")
            );
        }
    }
    /// Whether every declared partial agrees with AD within the tolerance.
    pub fn all_agree(&self) -> bool {
        self.entries
            .iter()
            .all(|e| e.rel_err_declared.is_none_or(|r| r <= self.tol))
    }
    /// Entries whose declared partial disagrees with AD.
    pub fn disagreements(&self) -> Vec<&DerivEntry> {
        self.entries
            .iter()
            .filter(|e| e.rel_err_declared.is_some_and(|r| r > self.tol))
            .collect()
    }
    /// A table like OpenMDAO's check_partials: declared partials always,
    /// other entries when `all`.
    pub fn render(&self, all: bool) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<18} {:<12} {:<12} {:>3} {:>14} {:>14} {:>14} {:>10} {:>10}",
            "function",
            "output",
            "input",
            "pt",
            "AD",
            "declared",
            "central FD",
            "rel(FD)",
            "rel(decl)"
        );
        for e in &self.entries {
            if !all && e.declared.is_none() {
                continue;
            }
            let flag = if e.rel_err_declared.is_some_and(|r| r > self.tol) {
                "  <-- disagrees"
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "{:<18} {:<12} {:<12} {:>3} {:>14.6e} {:>14} {:>14.6e} {:>10.2e} {:>10}{}",
                e.function,
                e.output,
                e.input,
                e.point,
                e.ad,
                e.declared.map_or("-".to_string(), |d| format!("{d:.6e}")),
                e.fd,
                e.rel_err_fd,
                e.rel_err_declared
                    .map_or("-".to_string(), |r| format!("{r:.2e}")),
                flag
            );
        }
        self.render_non_finite(&mut s);
        let n_decl = self.entries.iter().filter(|e| e.declared.is_some()).count();
        // A NaN difference is not a small one: entries that are not finite
        // are counted apart (above), not folded into the largest difference.
        let worst_fd = self
            .entries
            .iter()
            .map(|e| e.rel_err_fd)
            .filter(|r| r.is_finite())
            .fold(0.0, f64::max);
        if !self.non_finite.is_empty() {
            let _ = writeln!(
                s,
                "{} value{} not finite: the check fails",
                self.non_finite.len(),
                plural(self.non_finite.len())
            );
        }
        let _ = writeln!(
            s,
            "{} entries at {} points; {} declared partial value{} checked, {} disagree{} beyond {:.1e}; largest AD-vs-FD relative difference {:.2e}",
            self.entries.len(),
            self.points.len(),
            n_decl,
            plural(n_decl),
            self.disagreements().len(),
            if self.disagreements().len() == 1 { "s" } else { "" },
            self.tol,
            worst_fd
        );
        s
    }
}

/// A small deterministic generator for the check points (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The central difference of output `o` in input `i` at `x`.
fn fd_at(c: &crate::ad::Compiled, x: &[f64], o: usize, i: usize) -> f64 {
    let h = 1e-6 * x[i].abs().max(1.0);
    let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
    xp[i] += h;
    xm[i] -= h;
    (c.value(&xp)[o] - c.value(&xm)[o]) / (2.0 * h)
}

/// The initial value of a function input: the model's initial point.
fn initial_value(model: &Model, f: &Function, v: VarRef, b: Bounds) -> f64 {
    let phase = f.phase.and_then(|p| model.phases.get(p));
    let x = match (v, phase) {
        (VarRef::Design(i), _) => model.designs.get(i).map_or(0.0, |d| d.init),
        (VarRef::Param(i), _) => model.params.get(i).map_or(0.0, |p| p.value),
        (VarRef::State(i), Some(p)) => p.states.get(i).map_or(0.0, |s| s.guess.start()),
        (VarRef::Control(i), Some(p)) => p.controls.get(i).map_or(0.0, |s| s.guess.start()),
        (VarRef::Algebraic(i), Some(p)) => p.algebraics.get(i).map_or(0.0, |s| s.guess.start()),
        (VarRef::Time, Some(p)) | (VarRef::T0, Some(p)) => p.time.t0_guess,
        (VarRef::Duration, Some(p)) => p.time.duration_guess,
        _ => {
            if b.lower.is_finite() && b.upper.is_finite() {
                0.5 * (b.lower + b.upper)
            } else {
                1.0
            }
        }
    };
    x.clamp(b.lower, b.upper)
}

/// Compares, for every function of the model and every declared partial, the
/// AD derivative with a central finite difference and with the declared
/// value, at the model's initial point and `n_random` random points inside
/// the bounds.
pub fn check_derivatives(
    model: &Model,
    tol: f64,
    n_random: usize,
    seed: u64,
) -> Result<DerivReport, AppError> {
    let mut rng = Rng(seed.wrapping_mul(0x9E3779B97F4A7C15) | 1);
    let mut report = DerivReport {
        tol,
        ..Default::default()
    };
    for (fi, f) in model.functions.iter().enumerate() {
        let declared: Vec<_> = model.partials.iter().filter(|p| p.function == fi).collect();
        let exprs: Vec<_> = declared.iter().map(|p| p.value).collect();
        let (c, idx) = compile_function(model, f, &exprs)?;
        let n = f.inputs.len();
        let x0: Vec<f64> = (0..n)
            .map(|i| initial_value(model, f, f.inputs[i].1, f.input_bounds[i]))
            .collect();
        let mut points = vec![x0.clone()];
        for _ in 0..n_random {
            points.push(
                (0..n)
                    .map(|i| {
                        let b = f.input_bounds[i];
                        let (lo, hi) = if b.lower.is_finite() && b.upper.is_finite() {
                            (b.lower, b.upper)
                        } else {
                            let w = x0[i].abs().max(1.0);
                            (x0[i] - 0.5 * w, x0[i] + 0.5 * w)
                        };
                        let (lo, hi) = (lo.max(b.lower), hi.min(b.upper));
                        lo + rng.next_f64() * (hi - lo)
                    })
                    .collect(),
            );
        }
        for (pi, x) in points.iter().enumerate() {
            report.points.push(
                f.inputs
                    .iter()
                    .map(|i| i.0.clone())
                    .zip(x.iter().copied())
                    .collect(),
            );
            let jac = c.compiled.jacobian_dense(x);
            let vals = c.compiled.value(x);
            let mut flag = |output: &str, input: Option<&str>, what, value: f64| {
                if !value.is_finite() {
                    report.non_finite.push(NonFinite {
                        function: f.name.clone(),
                        output: output.to_string(),
                        input: input.map(str::to_string),
                        point: pi,
                        what,
                        value,
                    });
                }
            };
            for (o, (oname, _)) in f.outputs.iter().enumerate() {
                flag(oname, None, "value", vals[o]);
                for (i, (iname, _)) in f.inputs.iter().enumerate() {
                    let (ad, fd) = (jac[o][i], fd_at(&c.compiled, x, o, i));
                    flag(oname, Some(iname), "AD", ad);
                    flag(oname, Some(iname), "central FD", fd);
                }
            }
            for (o, (oname, _)) in f.outputs.iter().enumerate() {
                for (i, (iname, _)) in f.inputs.iter().enumerate() {
                    let fd = fd_at(&c.compiled, x, o, i);
                    let ad = jac[o][i];
                    let decl = declared
                        .iter()
                        .position(|p| p.output == o && p.input == i)
                        .map(|k| vals[idx[k]]);
                    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-8);
                    report.entries.push(DerivEntry {
                        function: f.name.clone(),
                        output: oname.clone(),
                        input: iname.clone(),
                        point: pi,
                        ad,
                        declared: decl,
                        fd,
                        abs_err_fd: (ad - fd).abs(),
                        rel_err_fd: rel(ad, fd),
                        abs_err_declared: decl.map(|d| (ad - d).abs()),
                        rel_err_declared: decl.map(|d| rel(ad, d)),
                    });
                }
            }
        }
    }
    Ok(report)
}
