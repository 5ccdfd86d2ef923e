//! The derivative check of `mdl derivs`, like OpenMDAO's check_partials:
//! every derivative the optimiser uses, entry by entry, against central
//! finite differences, and every declared `partial` against AD.
//!
//! What is checked:
//! - every function of the model: user `fn`s and the phase right-hand sides
//!   (the rates and algebraic residuals, PTMS graphs included, in the
//!   phase's variables, parameters and the design variables they read);
//! - every static block: its primitives (`w.area`, `a1.CL`, …, the vortex
//!   lattice's values with their exact derivatives) and its outputs, as
//!   functions of the design variables the block's wings read, against
//!   central differences of the whole block.
//!
//! An entry agrees when its absolute error or its relative error is within
//! the tolerance (so an exact zero against finite-difference noise agrees).
//! The finite differences are central differences refined by Richardson
//! extrapolation (Ridders' method: the step shrinks by 1.4 from 1e-3 of the
//! input's magnitude, and the estimate whose extrapolation error is the
//! smallest is kept), which removes most of the truncation and rounding
//! error a single step leaves.

use super::functions::compile_function;
use super::summary::plural;
use super::AppError;
use crate::aero::Statics;
use crate::ir::{Bounds, Function, Model, VarRef};
use crate::semantic::{LoadOptions, Study};
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write;
use std::path::Path;

/// How to check.
#[derive(Clone, Copy, Debug)]
pub struct DerivOptions {
    /// An entry agrees when its absolute or its relative error is at most this.
    pub tol: f64,
    /// Random points inside the bounds, besides the initial point.
    pub points: usize,
    /// Seed of the random points.
    pub seed: u64,
}

impl Default for DerivOptions {
    fn default() -> Self {
        DerivOptions {
            tol: 1e-6,
            points: 3,
            seed: 1,
        }
    }
}

/// A declared partial's value at a point, compared with AD.
#[derive(Clone, Copy, Debug)]
pub struct Declared {
    pub value: f64,
    /// `|declared − AD|`.
    pub abs_err: f64,
    /// `|declared − AD| / |AD|`.
    pub rel_err: f64,
}

/// One compared entry `d(output)/d(input)` at one point.
#[derive(Clone, Debug)]
pub struct DerivEntry {
    /// The function (`climb`, `drag`) or the static block (`static aero`).
    pub function: String,
    pub output: String,
    pub input: String,
    /// Index into [`DerivReport::points`].
    pub point: usize,
    /// The exact derivative (forward-mode AD; for a static block's
    /// primitives, the lattice's exact derivatives).
    pub ad: f64,
    /// The finite difference (Ridders-extrapolated): the central one, or a
    /// one-sided one where AD agrees with that and not with the central
    /// one (the function is not smooth within the step).
    pub fd: f64,
    /// Which difference `fd` is.
    pub difference: Difference,
    /// `|AD − FD|`.
    pub abs_err: f64,
    /// `|AD − FD| / |FD|` (infinite when FD is 0 and AD is not).
    pub rel_err: f64,
    /// The declared partial, when the model declares one for this entry.
    pub declared: Option<Declared>,
}

/// Whether an absolute and a relative error pass: either within `tol`.
fn within(abs: f64, rel: f64, tol: f64) -> bool {
    abs <= tol || rel <= tol
}

impl DerivEntry {
    /// AD agrees with the finite difference.
    pub fn fd_agrees(&self, tol: f64) -> bool {
        within(self.abs_err, self.rel_err, tol)
    }
    /// The declared partial (if any) agrees with AD.
    pub fn declared_agrees(&self, tol: f64) -> bool {
        self.declared
            .is_none_or(|d| within(d.abs_err, d.rel_err, tol))
    }
    /// Both comparisons of the entry agree.
    pub fn agrees(&self, tol: f64) -> bool {
        self.fd_agrees(tol) && self.declared_agrees(tol)
    }
}

/// A point the functions were checked at.
#[derive(Clone, Debug)]
pub struct CheckPoint {
    pub function: String,
    /// 0 for the model's initial point, then the random points.
    pub index: usize,
    /// The inputs' values (SI).
    pub values: Vec<(String, f64)>,
}

/// Why part of the check could not be made at a point.
#[derive(Clone, Debug)]
pub struct Failure {
    pub function: String,
    /// Index into [`DerivReport::points`].
    pub point: usize,
    pub what: FailureKind,
}

#[derive(Clone, Debug)]
pub enum FailureKind {
    /// A value or a finite difference that is not finite: there is nothing
    /// to compare with.
    NotFinite {
        output: String,
        /// The input of a difference (`None` for the function's value).
        input: Option<String>,
        /// `value` or `central FD`.
        what: &'static str,
        value: f64,
    },
    /// The function could not be evaluated there (a static block whose wing
    /// cannot be meshed, say).
    Evaluation(String),
}

/// The outcome of a check, as `mdl derivs` exits with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every entry was compared and agrees (exit code 0).
    Agree,
    /// An AD derivative disagrees with its finite difference, or a declared
    /// partial with AD (exit code 1).
    Disagree,
    /// Part of the check could not be made: a value or a difference was not
    /// finite, or a function could not be evaluated (exit code 2).
    Incomplete,
}

impl Verdict {
    /// The exit code of `mdl derivs`.
    pub fn exit_code(self) -> i32 {
        match self {
            Verdict::Agree => 0,
            Verdict::Disagree => 1,
            Verdict::Incomplete => 2,
        }
    }
}

/// The result of [`check_derivatives`].
#[derive(Clone, Debug, Default)]
pub struct DerivReport {
    pub tol: f64,
    pub points: Vec<CheckPoint>,
    pub entries: Vec<DerivEntry>,
    pub failures: Vec<Failure>,
    /// How many functions and static blocks were checked.
    pub functions: usize,
    pub static_blocks: usize,
}

impl DerivReport {
    /// [`Verdict::Incomplete`] when anything could not be checked, else
    /// [`Verdict::Disagree`] when an entry disagrees, else
    /// [`Verdict::Agree`].
    pub fn verdict(&self) -> Verdict {
        if !self.failures.is_empty() {
            Verdict::Incomplete
        } else if self.entries.iter().any(|e| !e.agrees(self.tol)) {
            Verdict::Disagree
        } else {
            Verdict::Agree
        }
    }

    /// Whether the check passes ([`Verdict::Agree`]).
    pub fn passes(&self) -> bool {
        self.verdict() == Verdict::Agree
    }

    /// The entries that disagree (AD with FD, or declared with AD).
    pub fn disagreements(&self) -> Vec<&DerivEntry> {
        self.entries
            .iter()
            .filter(|e| !e.agrees(self.tol))
            .collect()
    }

    fn point_text(&self, p: usize) -> String {
        self.points[p]
            .values
            .iter()
            .map(|(k, v)| format!("{k} = {v:.6e}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The table: one row per entry (declared partials, disagreements and
    /// entries compared with a one-sided difference; every entry with
    /// `all`), the failures, then a summary.
    pub fn render(&self, all: bool) -> String {
        let mut s = String::new();
        self.render_table(&mut s, all);
        self.render_failures(&mut s);
        self.render_summary(&mut s);
        s
    }

    /// The table's header and rows.
    fn render_table(&self, s: &mut String, all: bool) {
        let w_f = self
            .entries
            .iter()
            .map(|e| e.function.len())
            .chain([8])
            .max()
            .unwrap_or(8);
        let w_o = self
            .entries
            .iter()
            .map(|e| e.output.len())
            .chain([6])
            .max()
            .unwrap_or(6);
        let w_i = self
            .entries
            .iter()
            .map(|e| e.input.len())
            .chain([5])
            .max()
            .unwrap_or(5);
        let _ = writeln!(
            *s,
            "{:<w_f$}  {:<w_o$}  {:<w_i$}  {:>3}  {:>13}  {:>13}  {:<8}  {:>8}  {:>8}  {:>13}  {:>8}  {:>8}",
            "function",
            "output",
            "input",
            "pt",
            "AD",
            "FD",
            "FD by",
            "abs err",
            "rel err",
            "declared",
            "abs err",
            "rel err",
        );
        for e in &self.entries {
            let bad_fd = !e.fd_agrees(self.tol);
            let bad_decl = !e.declared_agrees(self.tol);
            if !all && e.declared.is_none() && !bad_fd && e.difference == Difference::Central {
                continue;
            }
            let (dv, da, dr) = match e.declared {
                Some(d) => (format!("{:.6e}", d.value), e2(d.abs_err), e2(d.rel_err)),
                None => ("-".into(), "-".into(), "-".into()),
            };
            let flag = match (bad_fd, bad_decl) {
                (true, true) => "  <-- AD and declared disagree",
                (true, false) => "  <-- AD disagrees with FD",
                (false, true) => "  <-- declared disagrees with AD",
                (false, false) => "",
            };
            let _ = writeln!(
                *s,
                "{:<w_f$}  {:<w_o$}  {:<w_i$}  {:>3}  {:>13.6e}  {:>13.6e}  {:<8}  {:>8}  {:>8}  {:>13}  {:>8}  {:>8}{}",
                e.function,
                e.output,
                e.input,
                self.points[e.point].index,
                e.ad,
                e.fd,
                e.difference.label(),
                e2(e.abs_err),
                e2(e.rel_err),
                dv,
                da,
                dr,
                flag
            );
        }
    }

    /// The values that could not be checked.
    fn render_failures(&self, s: &mut String) {
        for f in &self.failures {
            let pt = &self.points[f.point];
            match &f.what {
                FailureKind::NotFinite {
                    output,
                    input,
                    what,
                    value,
                } => {
                    let of = match input {
                        Some(i) => format!("d({output})/d({i})"),
                        None => output.clone(),
                    };
                    let _ = writeln!(
                        *s,
                        "not finite: {what} of `{}`: {of} is {value} at point {} ({})",
                        f.function,
                        pt.index,
                        self.point_text(f.point)
                    );
                }
                FailureKind::Evaluation(m) => {
                    let _ = writeln!(
                        *s,
                        "cannot evaluate `{}` at point {} ({}): {m}",
                        f.function,
                        pt.index,
                        self.point_text(f.point)
                    );
                }
            }
        }
    }

    /// The counts, the largest error and the verdict.
    fn render_summary(&self, s: &mut String) {
        let n_decl = self.entries.iter().filter(|e| e.declared.is_some()).count();
        let _ = writeln!(
            *s,
            "{} entries of {} function{} and {} static block{} at {} points; {} declared partial value{}",
            self.entries.len(),
            self.functions,
            plural(self.functions),
            self.static_blocks,
            plural(self.static_blocks),
            self.points.len(),
            n_decl,
            plural(n_decl),
        );
        let one_sided = self
            .entries
            .iter()
            .filter(|e| e.difference != Difference::Central)
            .count();
        if one_sided > 0 {
            let _ = writeln!(
                *s,
                "{one_sided} entr{} compared with a one-sided difference: not smooth within the central step (a breakpoint), AD takes one side",
                if one_sided == 1 { "y" } else { "ies" },
            );
        }
        // The entry farthest from passing: the one whose smaller error (the
        // one the rule compares) is the largest.
        let score = |e: &DerivEntry| {
            let fd = e.abs_err.min(e.rel_err);
            let d = e.declared.map_or(0.0, |d| d.abs_err.min(d.rel_err));
            if fd.is_nan() || d.is_nan() {
                f64::INFINITY
            } else {
                fd.max(d)
            }
        };
        if let Some(w) = self
            .entries
            .iter()
            .max_by(|a, b| score(a).total_cmp(&score(b)))
        {
            let _ = writeln!(
                *s,
                "largest error: d({})/d({}) of `{}` at point {}: AD against FD abs {} rel {}{}",
                w.output,
                w.input,
                w.function,
                self.points[w.point].index,
                e2(w.abs_err),
                e2(w.rel_err),
                w.declared.map_or(String::new(), |d| format!(
                    ", declared against AD abs {} rel {}",
                    e2(d.abs_err),
                    e2(d.rel_err)
                ))
            );
        }
        let bad = self.disagreements().len();
        let _ = match self.verdict() {
            Verdict::Agree if self.functions + self.static_blocks == 0 => writeln!(
                *s,
                "nothing to check: no function, phase or static block"
            ),
            Verdict::Agree => writeln!(
                *s,
                "all agree: abs err <= {:.1e} or rel err <= {:.1e} for every entry",
                self.tol, self.tol
            ),
            Verdict::Disagree => writeln!(
                *s,
                "{bad} entr{} disagree: abs err and rel err both > {:.1e}",
                if bad == 1 { "y" } else { "ies" },
                self.tol
            ),
            Verdict::Incomplete => writeln!(
                *s,
                "{} value{} could not be checked (listed above); {bad} entr{} disagree beyond {:.1e}: the check is incomplete",
                self.failures.len(),
                plural(self.failures.len()),
                if bad == 1 { "y" } else { "ies" },
                self.tol
            ),
        };
    }
}

/// `x` to two digits, `inf` for infinity.
fn e2(x: f64) -> String {
    if x.is_infinite() {
        "inf".to_string()
    } else {
        format!("{x:.1e}")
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

/// Which finite difference an entry's FD is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Difference {
    /// `(f(x + h) − f(x − h)) / 2h`.
    Central,
    /// `(f(x + h) − f(x)) / h`.
    Forward,
    /// `(f(x) − f(x − h)) / h`.
    Backward,
}

impl Difference {
    /// The name in the table and the messages.
    pub fn label(self) -> &'static str {
        match self {
            Difference::Central => "central",
            Difference::Forward => "forward",
            Difference::Backward => "backward",
        }
    }
}

/// Values of a function at a point, or why it cannot be evaluated there.
type Values = Result<Vec<f64>, String>;
/// Values and the dense Jacobian `j[output][input]` at a point.
type ValuesJacobian = Result<(Vec<f64>, Vec<Vec<f64>>), String>;
/// A function's values (the finite differences evaluate it through this).
type ValueFn<'a> = dyn FnMut(&[f64]) -> Values + 'a;
/// A function's values and Jacobian (the AD side).
type JacobianFn<'a> = dyn FnMut(&[f64]) -> ValuesJacobian + 'a;
/// The declared partials' values at a point.
type DeclaredFn<'a> = dyn FnMut(&[f64]) -> Vec<f64> + 'a;

/// Ridders' method (Numerical Recipes, `dfridr`) on every output at once:
/// differences of kind `side` in input `i` at steps `h0 / 1.4^k`,
/// extrapolated to zero step (Neville's tableau, in `h²` for the central
/// difference, in `h` for a one-sided one); each output keeps the estimate
/// with the smallest extrapolation error and stops when the error grows.
fn ridders(f: &mut ValueFn, x: &[f64], i: usize, side: Difference) -> Values {
    const CON: f64 = 1.4;
    const NTAB: usize = 10;
    const SAFE: f64 = 2.0;
    // The factor by which each column of the tableau removes the next term
    // of the error's expansion.
    let step = match side {
        Difference::Central => CON * CON,
        Difference::Forward | Difference::Backward => CON,
    };
    let f0 = match side {
        Difference::Central => vec![],
        Difference::Forward | Difference::Backward => f(x)?,
    };
    let mut diff = |h: f64| -> Values {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[i] += h;
        xm[i] -= h;
        // The step as represented, so that rounding of x ± h does not bias it.
        Ok(match side {
            Difference::Central => {
                let d = xp[i] - xm[i];
                let (fp, fm) = (f(&xp)?, f(&xm)?);
                fp.iter().zip(&fm).map(|(p, m)| (p - m) / d).collect()
            }
            Difference::Forward => {
                let d = xp[i] - x[i];
                f(&xp)?.iter().zip(&f0).map(|(p, z)| (p - z) / d).collect()
            }
            Difference::Backward => {
                let d = x[i] - xm[i];
                f(&xm)?.iter().zip(&f0).map(|(m, z)| (z - m) / d).collect()
            }
        })
    };
    let mut h = 1e-3 * x[i].abs().max(1.0);
    // a[j][k]: extrapolation order j of the difference at step k.
    let mut a: Vec<Vec<Vec<f64>>> = vec![vec![vec![]; NTAB]; NTAB];
    a[0][0] = diff(h)?;
    let n = a[0][0].len();
    let mut ans = a[0][0].clone();
    let mut err = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    for k in 1..NTAB {
        if done.iter().all(|&d| d) {
            break;
        }
        h /= CON;
        a[0][k] = diff(h)?;
        let mut fac = step;
        for j in 1..=k {
            a[j][k] = (0..n)
                .map(|o| (a[j - 1][k][o] * fac - a[j - 1][k - 1][o]) / (fac - 1.0))
                .collect();
            fac *= step;
            for o in 0..n {
                if done[o] {
                    continue;
                }
                let e = (a[j][k][o] - a[j - 1][k][o])
                    .abs()
                    .max((a[j][k][o] - a[j - 1][k - 1][o]).abs());
                if e <= err[o] || (err[o].is_infinite() && ans[o].is_nan()) {
                    err[o] = e;
                    ans[o] = a[j][k][o];
                }
            }
        }
        for o in 0..n {
            if !done[o] && (a[k][k][o] - a[k - 1][k - 1][o]).abs() >= SAFE * err[o] {
                done[o] = true;
            }
        }
    }
    Ok(ans)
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

/// The initial point then `n_random` points drawn inside `bounds` (inputs
/// with no finite range within half their magnitude, at least 1, of `x0`).
fn check_points(x0: Vec<f64>, bounds: &[Bounds], n_random: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    let mut points = vec![x0.clone()];
    for _ in 0..n_random {
        points.push(
            bounds
                .iter()
                .enumerate()
                .map(|(i, b)| {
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
    points
}

/// `|a − b| / |b|`: 0 when both are 0, infinite when only `b` is.
fn rel(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    if d == 0.0 {
        0.0
    } else {
        d / b.abs()
    }
}

/// What one checked function looks like to the comparison: its names, its
/// points, and how to evaluate it.
struct Subject<'a> {
    function: String,
    /// The tolerance of [`within`] (which differences to try).
    tol: f64,
    inputs: Vec<String>,
    outputs: Vec<String>,
    points: Vec<Vec<f64>>,
    /// Values and the dense Jacobian `j[output][input]`.
    eval: Box<JacobianFn<'a>>,
    /// Values only (the finite differences).
    value: Box<ValueFn<'a>>,
    /// `(output, input, index of its value among `declared_values`)`.
    declared: Vec<(usize, usize, usize)>,
    /// The declared partials' values at a point.
    declared_values: Box<DeclaredFn<'a>>,
}

/// Compares one subject at each of its points and adds the entries and
/// failures to `report`.
fn compare(mut s: Subject, report: &mut DerivReport) {
    for (pi, x) in s.points.iter().enumerate() {
        let point = report.points.len();
        report.points.push(CheckPoint {
            function: s.function.clone(),
            index: pi,
            values: s.inputs.iter().cloned().zip(x.iter().copied()).collect(),
        });
        let fail = |report: &mut DerivReport, what| {
            report.failures.push(Failure {
                function: s.function.clone(),
                point,
                what,
            })
        };
        let (vals, jac) = match (s.eval)(x) {
            Ok(v) => v,
            Err(m) => {
                fail(report, FailureKind::Evaluation(m));
                continue;
            }
        };
        let finite_out: Vec<bool> = vals.iter().map(|v| v.is_finite()).collect();
        for (o, v) in vals.iter().enumerate() {
            if !v.is_finite() {
                fail(
                    report,
                    FailureKind::NotFinite {
                        output: s.outputs[o].clone(),
                        input: None,
                        what: "value",
                        value: *v,
                    },
                );
            }
        }
        let decl = if s.declared.is_empty() {
            vec![]
        } else {
            (s.declared_values)(x)
        };
        for i in 0..s.inputs.len() {
            let fd = match ridders(&mut s.value, x, i, Difference::Central) {
                Ok(v) => v,
                Err(m) => {
                    fail(report, FailureKind::Evaluation(m));
                    continue;
                }
            };
            // Where AD disagrees with the central difference, the function
            // may not be smooth within the step (a table's breakpoint, an
            // `if`): AD gives the derivative of one side, so the one-sided
            // differences are taken too, once per input, and an entry agrees
            // when AD agrees with one of them.
            let mut one_sided: Option<[Vec<f64>; 2]> = None;
            for o in 0..s.outputs.len() {
                if !finite_out[o] {
                    continue;
                }
                if !fd[o].is_finite() {
                    fail(
                        report,
                        FailureKind::NotFinite {
                            output: s.outputs[o].clone(),
                            input: Some(s.inputs[i].clone()),
                            what: "central FD",
                            value: fd[o],
                        },
                    );
                    continue;
                }
                let ad = jac[o][i];
                let mut difference = Difference::Central;
                let mut fd_o = fd[o];
                if !within((ad - fd_o).abs(), rel(ad, fd_o), s.tol) {
                    if one_sided.is_none() {
                        let fwd = ridders(&mut s.value, x, i, Difference::Forward);
                        let bwd = ridders(&mut s.value, x, i, Difference::Backward);
                        // A side that cannot be evaluated (outside a table's
                        // domain, say) has nothing to offer: NaN never agrees.
                        let nan = vec![f64::NAN; s.outputs.len()];
                        one_sided = Some([fwd.unwrap_or(nan.clone()), bwd.unwrap_or(nan)]);
                    }
                    let sides = one_sided.as_ref().expect("computed above");
                    for (side, v) in [Difference::Forward, Difference::Backward]
                        .into_iter()
                        .zip(sides)
                    {
                        if within((ad - v[o]).abs(), rel(ad, v[o]), s.tol) {
                            difference = side;
                            fd_o = v[o];
                            break;
                        }
                    }
                }
                let declared = s.declared.iter().find(|d| d.0 == o && d.1 == i).map(|d| {
                    let value = decl[d.2];
                    Declared {
                        value,
                        abs_err: (value - ad).abs(),
                        rel_err: rel(value, ad),
                    }
                });
                report.entries.push(DerivEntry {
                    function: s.function.clone(),
                    output: s.outputs[o].clone(),
                    input: s.inputs[i].clone(),
                    point,
                    ad,
                    fd: fd_o,
                    difference,
                    abs_err: (ad - fd_o).abs(),
                    rel_err: rel(ad, fd_o),
                    declared,
                });
            }
        }
    }
}

/// Checks, for every function of the model, every static block and every
/// declared partial, the exact derivatives against central finite
/// differences (and declared partials against AD), at the model's initial
/// point and `opts.points` random points inside the bounds. `Err` when the
/// check cannot start (a function that does not compile); what cannot be
/// evaluated at a point is a [`Failure`] of the report.
pub fn check_derivatives(
    model: &Model,
    statics: &Statics,
    opts: &DerivOptions,
) -> Result<DerivReport, AppError> {
    let mut rng = Rng(opts.seed.wrapping_mul(0x9E3779B97F4A7C15) | 1);
    let mut report = DerivReport {
        tol: opts.tol,
        ..Default::default()
    };
    for (fi, f) in model.functions.iter().enumerate() {
        let declared: Vec<_> = model.partials.iter().filter(|p| p.function == fi).collect();
        let exprs: Vec<_> = declared.iter().map(|p| p.value).collect();
        let (c, idx) = compile_function(model, f, &exprs)?;
        let n_out = f.outputs.len();
        let x0: Vec<f64> = (0..f.inputs.len())
            .map(|i| initial_value(model, f, f.inputs[i].1, f.input_bounds[i]))
            .collect();
        let points = check_points(x0, &f.input_bounds, opts.points, &mut rng);
        let c = &c;
        compare(
            Subject {
                function: f.name.clone(),
                tol: opts.tol,
                inputs: f.inputs.iter().map(|i| i.0.clone()).collect(),
                outputs: f.outputs.iter().map(|o| o.0.clone()).collect(),
                points,
                eval: Box::new(move |x| {
                    let mut v = c.compiled.value(x);
                    let mut j = c.compiled.jacobian_dense(x);
                    v.truncate(n_out);
                    j.truncate(n_out);
                    Ok((v, j))
                }),
                value: Box::new(move |x| {
                    let mut v = c.compiled.value(x);
                    v.truncate(n_out);
                    Ok(v)
                }),
                declared: declared
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (p.output, p.input, k))
                    .collect(),
                declared_values: Box::new(move |x| {
                    let v = c.compiled.value(x);
                    idx.iter().map(|&k| v[k]).collect()
                }),
            },
            &mut report,
        );
        report.functions += 1;
    }
    for b in 0..model.statics.len() {
        check_static_block(model, statics, b, opts, &mut rng, &mut report)?;
        report.static_blocks += 1;
    }
    Ok(report)
}

/// Where the check points of a design variable are drawn: its bounds, or
/// where they are not both finite, ±max(|init|/2, 1) around its initial value
/// within them.
fn sample_range(d: &crate::ir::DesignVar) -> Bounds {
    if d.bounds.lower.is_finite() && d.bounds.upper.is_finite() && d.bounds.lower < d.bounds.upper {
        return d.bounds;
    }
    let w = (0.5 * d.init.abs()).max(1.0);
    Bounds {
        lower: (d.init - w).max(d.bounds.lower),
        upper: (d.init + w).min(d.bounds.upper),
    }
}

/// Static block `b`: its primitives and outputs as functions of the design
/// variables its wings (and the outputs) read. The outputs are expressions
/// of primitives `z` (synthetic design variables) and designs `d`; their
/// derivative is `∂e/∂d + ∂e/∂z · dz/dd`, `dz/dd` the lattice's exact
/// Jacobian, and the finite differences re-evaluate the whole block.
fn check_static_block(
    model: &Model,
    statics: &Statics,
    b: usize,
    opts: &DerivOptions,
    rng: &mut Rng,
    report: &mut DerivReport,
) -> Result<(), AppError> {
    let block = &model.statics[b];
    // Synthetic design variable → (its block, its row among the block's outputs).
    let mut owner: HashMap<usize, (usize, usize)> = HashMap::new();
    for (k, s) in model.statics.iter().enumerate() {
        for (r, u) in s.eval.uses.iter().enumerate() {
            owner.insert(u.design, (k, r));
        }
    }
    let evaluator = |k: usize| {
        statics.block(k).ok_or_else(|| {
            AppError::StaticBlock(format!(
                "static block `{}` has no evaluator",
                model.statics[k].name
            ))
        })
    };
    // The output expressions and the designs they read.
    let exprs: Vec<_> = block.output_exprs.iter().map(|o| o.expr).collect();
    let read = crate::ir::ops::leaves(&model.exprs, &exprs).unwrap_or_default();
    let mut synthetic: BTreeSet<usize> = block.eval.uses.iter().map(|u| u.design).collect();
    let mut direct: BTreeSet<usize> = BTreeSet::new();
    for v in &read {
        if let VarRef::Design(i) = v {
            if owner.contains_key(i) {
                synthetic.insert(*i);
            } else {
                direct.insert(*i);
            }
        }
    }
    // The blocks whose primitives are needed, and the inputs of the check:
    // every design those blocks read, and the designs the outputs read.
    let blocks: BTreeSet<usize> = synthetic.iter().map(|z| owner[z].0).collect();
    let mut inputs: BTreeSet<usize> = direct;
    for &k in &blocks {
        inputs.extend(evaluator(k)?.inputs().iter().copied());
    }
    let inputs: Vec<usize> = inputs.into_iter().collect();
    let synthetic: Vec<usize> = synthetic.into_iter().collect();
    // The outputs' tape: inputs are the check's inputs, then the primitives.
    let tape_fn = Function {
        name: format!("static {}", block.name),
        inputs: inputs
            .iter()
            .chain(&synthetic)
            .map(|&i| (model.designs[i].name.clone(), VarRef::Design(i)))
            .collect(),
        input_bounds: vec![Bounds::FREE; inputs.len() + synthetic.len()],
        outputs: block
            .output_exprs
            .iter()
            .map(|o| (o.name.clone(), o.expr))
            .collect(),
        phase: None,
        span: block.span,
    };
    let (tape, _) = compile_function(model, &tape_fn, &[])?;
    let own: Vec<usize> = block.eval.uses.iter().map(|u| u.design).collect();
    let prefix = format!("{}.", block.name);
    let mut outputs: Vec<String> = block
        .eval
        .uses
        .iter()
        .map(|u| {
            u.label
                .strip_prefix(&prefix)
                .unwrap_or(&u.label)
                .to_string()
        })
        .collect();
    outputs.extend(block.output_exprs.iter().map(|o| o.name.clone()));
    let bounds: Vec<Bounds> = inputs
        .iter()
        .map(|&i| sample_range(&model.designs[i]))
        .collect();
    let x0: Vec<f64> = inputs.iter().map(|&i| model.designs[i].init).collect();
    let points = check_points(x0, &bounds, opts.points, rng);
    let base: Vec<f64> = model.designs.iter().map(|d| d.init).collect();
    let evs: Vec<(usize, std::sync::Arc<crate::aero::StaticEvaluator>)> = blocks
        .iter()
        .map(|&k| evaluator(k).map(|e| (k, e.clone())))
        .collect::<Result<_, _>>()?;
    let pos: HashMap<usize, usize> = inputs.iter().enumerate().map(|(k, &i)| (i, k)).collect();
    let n = inputs.len();
    // Values (and with `jac`, the Jacobian in the check's inputs) of the
    // block's own primitives, then its outputs.
    let evaluate = move |x: &[f64], jac: bool| -> Result<(Vec<f64>, Vec<Vec<f64>>), String> {
        let mut d = base.clone();
        for (k, &i) in inputs.iter().enumerate() {
            d[i] = x[k];
        }
        // Each primitive's value and its derivative row in the check's inputs.
        let mut z: HashMap<usize, (f64, Vec<f64>)> = HashMap::new();
        for (k, ev) in &evs {
            let bx: Vec<f64> = ev.inputs().iter().map(|&i| d[i]).collect();
            let (vals, j) = if jac {
                ev.eval_jacobian(&bx)
            } else {
                ev.eval_generic::<f64>(&bx).map(|v| (v, vec![]))
            }
            .map_err(|e| e.0)?;
            let n_in = ev.n_in();
            for (r, u) in model.statics[*k].eval.uses.iter().enumerate() {
                let mut row = vec![0.0; n];
                if jac {
                    for (c, di) in ev.inputs().iter().enumerate() {
                        row[pos[di]] = j[r * n_in + c];
                    }
                }
                z.insert(u.design, (vals[r], row));
            }
        }
        let mut tx = x.to_vec();
        tx.extend(synthetic.iter().map(|s| z[s].0));
        let mut vals: Vec<f64> = own.iter().map(|s| z[s].0).collect();
        vals.extend(tape.compiled.value(&tx));
        if !jac {
            return Ok((vals, vec![]));
        }
        let mut rows: Vec<Vec<f64>> = own.iter().map(|s| z[s].1.clone()).collect();
        for r in tape.compiled.jacobian_dense(&tx) {
            let mut row = r[..n].to_vec();
            for (k, s) in synthetic.iter().enumerate() {
                let g = r[n + k];
                if g != 0.0 {
                    for (c, dz) in row.iter_mut().zip(&z[s].1) {
                        *c += g * dz;
                    }
                }
            }
            rows.push(row);
        }
        Ok((vals, rows))
    };
    let evaluate = &evaluate;
    compare(
        Subject {
            function: format!("static {}", block.name),
            tol: opts.tol,
            inputs: tape_fn.inputs[..n].iter().map(|i| i.0.clone()).collect(),
            outputs,
            points,
            eval: Box::new(move |x| evaluate(x, true)),
            value: Box::new(move |x| evaluate(x, false).map(|v| v.0)),
            declared: vec![],
            declared_values: Box::new(|_| vec![]),
        },
        report,
    );
    Ok(())
}

/// The top-level items of the file at `path`, when it can be read (its
/// syntax errors aside: loading it reports them).
fn items(path: &Path) -> Option<Vec<crate::syntax::ast::Item>> {
    let text = std::fs::read_to_string(path).ok()?;
    let (file, _) = crate::syntax::parse_text(&text, crate::diagnostics::FileId(0));
    Some(file.items)
}

/// Whether the file at `path` is a sequence file: it holds a `study` line.
/// A file that cannot be read is not one (loading it as a model then
/// reports why).
pub fn is_sequence_file(path: &Path) -> bool {
    items(path).is_some_and(|items| {
        items
            .iter()
            .any(|i| matches!(i, crate::syntax::ast::Item::Study(_)))
    })
}

/// Whether the file at `path` is a library file: it declares no `model`
/// (nor studies), so it is written to be imported (`models/lib/ptms.mdl`,
/// components that are checked where a graph instances them).
pub fn is_library_file(path: &Path) -> bool {
    use crate::syntax::ast::Item;
    items(path).is_some_and(|items| {
        !items
            .iter()
            .any(|i| matches!(i, Item::Model(_) | Item::Study(_)))
    })
}

/// Where a study of a sequence reads the results of the earlier studies it
/// names: with `dir` (the folder `mdl run FILE --out DIR` wrote), each from
/// `dir/NAME`; without, from the paths its model declares.
pub fn study_results(study: &Study, dir: Option<&Path>) -> LoadOptions {
    let mut lo = LoadOptions::default();
    if let Some(dir) = dir {
        for (r, earlier) in &study.bindings {
            lo.results.insert(r.clone(), dir.join(earlier));
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A subject of one input and one output: `value(x)` and the derivative
    /// the "AD" claims, `ad(x)`, checked at `points`.
    fn subject<'a>(value: fn(f64) -> f64, ad: fn(f64) -> f64, points: Vec<f64>) -> Subject<'a> {
        Subject {
            function: "f".into(),
            tol: 1e-6,
            inputs: vec!["x".into()],
            outputs: vec!["f".into()],
            points: points.into_iter().map(|x| vec![x]).collect(),
            eval: Box::new(move |x| Ok((vec![value(x[0])], vec![vec![ad(x[0])]]))),
            value: Box::new(move |x| Ok(vec![value(x[0])])),
            declared: vec![],
            declared_values: Box::new(|_| vec![]),
        }
    }

    fn report(s: Subject) -> DerivReport {
        let mut r = DerivReport {
            tol: 1e-6,
            functions: 1,
            ..Default::default()
        };
        compare(s, &mut r);
        r
    }

    /// exp at x = 1: Ridders' central difference against e = 2.718281828459045
    /// (the exact derivative) to 1e-12 relative; each one-sided difference
    /// to 1e-9 (its extrapolation in h starts from a larger error).
    #[test]
    fn ridders_on_exp() {
        let mut f = |x: &[f64]| -> Values { Ok(vec![x[0].exp()]) };
        let e = std::f64::consts::E;
        let c = ridders(&mut f, &[1.0], 0, Difference::Central).expect("evaluates")[0];
        assert!((c - e).abs() <= 1e-12 * e, "{c}");
        for side in [Difference::Forward, Difference::Backward] {
            let d = ridders(&mut f, &[1.0], 0, side).expect("evaluates")[0];
            assert!((d - e).abs() <= 1e-9 * e, "{side:?}: {d}");
        }
    }

    /// A derivative wrong by 1e-4 relative on a smooth function disagrees at
    /// every point (the one-sided differences agree with the central one,
    /// so they do not rescue it).
    #[test]
    fn a_wrong_derivative_of_a_smooth_function_disagrees() {
        let r = report(subject(
            f64::sin,
            |x| x.cos() * (1.0 + 1e-4),
            vec![0.3, 1.1, 2.0],
        ));
        assert_eq!(r.verdict(), Verdict::Disagree);
        assert_eq!(r.disagreements().len(), 3);
        assert!(r
            .entries
            .iter()
            .all(|e| e.difference == Difference::Central));
    }

    /// |x − 1| at x = 1: the derivative of either side (−1 or 1) agrees with
    /// that side's difference; 0 (the central difference, and the mean of
    /// the sides) agrees with the central one; 0.5 agrees with none.
    #[test]
    fn at_a_kink_only_a_side_or_the_central_difference_agrees() {
        let kink = |x: f64| (x - 1.0).abs();
        let r = report(subject(kink, |_| 1.0, vec![1.0]));
        assert_eq!(r.verdict(), Verdict::Agree);
        assert_eq!(r.entries[0].difference, Difference::Forward);
        let r = report(subject(kink, |_| -1.0, vec![1.0]));
        assert_eq!(r.verdict(), Verdict::Agree);
        assert_eq!(r.entries[0].difference, Difference::Backward);
        let r = report(subject(kink, |_| 0.0, vec![1.0]));
        assert_eq!(r.entries[0].difference, Difference::Central);
        let r = report(subject(kink, |_| 0.5, vec![1.0]));
        assert_eq!(r.verdict(), Verdict::Disagree);
    }

    /// A value that is not finite makes the check incomplete (exit 2), even
    /// where another entry disagrees (exit 1).
    #[test]
    fn a_value_that_is_not_finite_makes_the_check_incomplete() {
        let r = report(subject(
            |x| if x > 1.5 { f64::NAN } else { x * x },
            |x| 3.0 * x,
            vec![1.0, 2.0],
        ));
        assert_eq!(r.disagreements().len(), 1);
        assert_eq!(r.failures.len(), 1);
        assert_eq!(r.verdict(), Verdict::Incomplete);
        assert_eq!(r.verdict().exit_code(), 2);
    }
}
