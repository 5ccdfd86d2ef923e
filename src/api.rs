//! The embedding API: load a model from a file or a string, list what it
//! holds, set parameters, evaluate its functions with exact Jacobians and
//! Hessians, check hand-derived partials, and solve it.
//!
//! ```no_run
//! use mdl::api::Interpreter;
//! let mut m = Interpreter::from_file("models/brachistochrone.mdl").expect("model checks");
//! for f in m.functions() {
//!     println!("{} has {} inputs", f.name, f.inputs.len());
//! }
//! let outcome = m.solve(&mdl::driver::SolveOptions::default()).expect("transcribes");
//! println!("tf = {}", outcome.file.phases[0].tf);
//! ```

use crate::ad::{Compiled, Graph, NodeId};
use crate::diagnostics::{Diagnostic, SourceMap};
use crate::driver::{self, DriverError, SolutionFile, SolveOptions, SolveOutcome};
use crate::ir::{Bounds, Function, Model, VarRef};
use crate::semantic;
use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;

/// A loaded, checked model.
pub struct Interpreter {
    pub sources: SourceMap,
    pub model: Model,
    pub warnings: Vec<Diagnostic>,
    /// The evaluators of the model's static blocks, built when it was loaded.
    pub statics: crate::aero::Statics,
}

/// A model that failed to check: its diagnostics as data, and the sources to
/// render them with (`mdl::diagnostics::render::render`).
#[derive(Debug)]
pub struct LoadError {
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&crate::diagnostics::render::render(
            &self.sources,
            &self.diagnostics,
            false,
        ))
    }
}

impl std::error::Error for LoadError {}

impl Interpreter {
    fn from_loaded(
        r: Result<semantic::Loaded, semantic::Failed>,
    ) -> Result<Interpreter, LoadError> {
        r.map(|l| Interpreter {
            sources: l.sources,
            model: l.model,
            warnings: l.warnings,
            statics: l.statics,
        })
        .map_err(|f| LoadError {
            sources: f.sources,
            diagnostics: f.diagnostics,
        })
    }

    /// Loads and checks a model file (and its imports).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Interpreter, LoadError> {
        Self::from_loaded(semantic::load_file(path.as_ref()))
    }

    /// Loads and checks a model from text; imports and tables are resolved
    /// relative to `base_dir`.
    pub fn from_str(
        name: &str,
        text: &str,
        base_dir: impl AsRef<Path>,
    ) -> Result<Interpreter, LoadError> {
        Self::from_loaded(semantic::load_str(name, text, base_dir.as_ref()))
    }

    /// The model's functions (user `fn`s and phase right-hand sides).
    pub fn functions(&self) -> &[Function] {
        &self.model.functions
    }

    /// Looks a function up by name.
    pub fn function(&self, name: &str) -> Option<&Function> {
        self.model.functions.iter().find(|f| f.name == name)
    }

    /// Sets a parameter's value (SI units).
    ///
    /// ```
    /// use mdl::api::Interpreter;
    /// let mut m = Interpreter::from_str("p.mdl", "param S = 2 [m^2]", ".").unwrap();
    /// m.set_param("S", 3.0).unwrap();
    /// assert!(m.set_param("T", 1.0).unwrap_err().contains("no parameter `T`"));
    /// ```
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), String> {
        set_param(&mut self.model, name, value)
    }

    /// Compiles a function for evaluation with derivatives.
    ///
    /// ```
    /// use mdl::api::Interpreter;
    /// let m = Interpreter::from_str("lift.mdl", "fn lift(q [Pa], cl) [N/m^2] = q * cl", ".").unwrap();
    /// let f = m.compile("lift").unwrap();
    /// assert_eq!(f.value(&[100.0, 0.5]).unwrap(), vec![50.0]);
    /// // Exact derivatives: d/dq = cl, d/dcl = q.
    /// assert_eq!(f.jacobian(&[100.0, 0.5]).unwrap(), vec![vec![0.5, 100.0]]);
    /// // Second derivatives of the weighted output: d2/dq dcl = 1.
    /// let h = f.hessian(&[100.0, 0.5], &[1.0]).unwrap();
    /// assert_eq!(h[1][0], 1.0);
    /// ```
    pub fn compile(&self, name: &str) -> Result<CompiledFunction, String> {
        let f = self.function(name).ok_or_else(|| {
            let known: Vec<&str> = self
                .model
                .functions
                .iter()
                .map(|f| f.name.as_str())
                .collect();
            format!("no function `{name}`; the model has: {}", known.join(", "))
        })?;
        compile_function(&self.model, f, &[]).map(|(c, _)| c)
    }

    /// A text summary of the model (what `mdl check` prints).
    pub fn summary(&self) -> String {
        summary(&self.model)
    }

    /// Transcribes and solves the model.
    pub fn solve(&self, opts: &SolveOptions) -> Result<SolveOutcome, DriverError> {
        if opts.statics.is_some() {
            return driver::solve_model(&self.model, opts);
        }
        let opts = SolveOptions {
            statics: Some(self.statics.clone()),
            ..opts.clone()
        };
        driver::solve_model(&self.model, &opts)
    }
}

/// A compiled function: values, dense Jacobian and Hessian at a point.
pub struct CompiledFunction {
    pub name: String,
    pub input_names: Vec<String>,
    pub output_names: Vec<String>,
    compiled: Compiled,
}

impl CompiledFunction {
    fn check_len(&self, x: &[f64]) -> Result<(), String> {
        if x.len() != self.input_names.len() {
            return Err(format!(
                "{} takes {} inputs ({}), got {}",
                self.name,
                self.input_names.len(),
                self.input_names.join(", "),
                x.len()
            ));
        }
        Ok(())
    }
    pub fn value(&self, x: &[f64]) -> Result<Vec<f64>, String> {
        self.check_len(x)?;
        Ok(self.compiled.value(x))
    }
    /// `j[output][input]`.
    pub fn jacobian(&self, x: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        self.check_len(x)?;
        Ok(self.compiled.jacobian_dense(x))
    }
    /// Hessian of `Σ weights[j] f_j`.
    pub fn hessian(&self, x: &[f64], weights: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        self.check_len(x)?;
        if weights.len() != self.output_names.len() {
            return Err(format!(
                "{} has {} outputs, got {} weights",
                self.name,
                self.output_names.len(),
                weights.len()
            ));
        }
        Ok(self.compiled.hessian_dense(x, weights))
    }
}

/// Sets parameter `name` of `model` to `value` (SI units).
pub fn set_param(model: &mut Model, name: &str, value: f64) -> Result<(), String> {
    match model.params.iter_mut().find(|p| p.name == name) {
        Some(p) => {
            p.value = value;
            Ok(())
        }
        None => {
            let known: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
            Err(format!(
                "no parameter `{name}`; the model's parameters are: {}",
                known.join(", ")
            ))
        }
    }
}

/// Compiles `f` (its outputs, then `extra` expressions in its inputs).
fn compile_function(
    model: &Model,
    f: &Function,
    extra: &[crate::ir::ExprId],
) -> Result<(CompiledFunction, Vec<usize>), String> {
    let mut graph = Graph::new();
    let mut leaves: HashMap<VarRef, NodeId> = HashMap::new();
    for (i, (_, v)) in f.inputs.iter().enumerate() {
        leaves.insert(*v, graph.input(i));
    }
    for (i, p) in model.params.iter().enumerate() {
        leaves
            .entry(VarRef::Param(i))
            .or_insert_with(|| graph.constant(p.value));
    }
    let nan = graph.constant(f64::NAN);
    let mut missing: Option<VarRef> = None;
    let mut memo = HashMap::new();
    let mut outs = vec![];
    let mut extra_idx = vec![];
    for e in f.outputs.iter().map(|o| o.1).chain(extra.iter().copied()) {
        let mut leaf = |v: VarRef| match leaves.get(&v) {
            Some(&n) => n,
            None => {
                missing.get_or_insert(v);
                nan
            }
        };
        let n = graph
            .try_import(&model.exprs, e, &model.tables, &mut leaf, &mut memo)
            .map_err(|e| e.to_string())?;
        outs.push(n);
    }
    for k in 0..extra.len() {
        extra_idx.push(f.outputs.len() + k);
    }
    if let Some(v) = missing {
        return Err(format!(
            "function `{}` uses {v:?}, which is not one of its inputs",
            f.name
        ));
    }
    let compiled = Compiled::new(&graph, f.inputs.len(), &outs).map_err(|e| e.to_string())?;
    Ok((
        CompiledFunction {
            name: f.name.clone(),
            input_names: f.inputs.iter().map(|i| i.0.clone()).collect(),
            output_names: f.outputs.iter().map(|o| o.0.clone()).collect(),
            compiled,
        },
        extra_idx,
    ))
}

/// Counts of what a model holds, as `mdl check` prints them.
pub fn summary(model: &Model) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "model {}",
        if model.name.is_empty() {
            "(unnamed)"
        } else {
            &model.name
        }
    );
    let _ = writeln!(
        s,
        "  {} parameter{}, {} design variable{} (scalars), {} table{}, {} function{}, {} declared partial{}",
        model.params.len(),
        plural(model.params.len()),
        model.designs.len(),
        plural(model.designs.len()),
        model.tables.len(),
        plural(model.tables.len()),
        model.functions.len(),
        plural(model.functions.len()),
        model.partials.len(),
        plural(model.partials.len()),
    );
    for p in &model.phases {
        let t = &p.transcription;
        let _ = writeln!(
            s,
            "  phase {}: {} state{}, {} control{}, {} algebraic{}, {} constraint{}, {} output{}; {:?} {}x{}",
            p.name,
            p.states.len(),
            plural(p.states.len()),
            p.controls.len(),
            plural(p.controls.len()),
            p.algebraics.len(),
            plural(p.algebraics.len()),
            p.constraints.len(),
            plural(p.constraints.len()),
            p.outputs.len(),
            plural(p.outputs.len()),
            t.kind,
            t.segments,
            t.order
        );
        // Sparsity of the phase right-hand side.
        if let Some(f) = model
            .functions
            .iter()
            .find(|f| f.phase.is_some() && model.phases[f.phase.unwrap_or(0)].name == p.name)
        {
            if let Ok((c, _)) = compile_function(model, f, &[]) {
                let nnz = c.compiled.jac.nnz();
                let dense = c.input_names.len() * c.output_names.len();
                let _ = writeln!(
                    s,
                    "    right-hand side `{}`: {} outputs x {} inputs, {} structural non-zeros of {} ({} colours)",
                    f.name,
                    c.output_names.len(),
                    c.input_names.len(),
                    nnz,
                    dense,
                    c.compiled.jac.coloring().n_colors
                );
            }
        }
    }
    let _ = writeln!(
        s,
        "  {} model-level constraint{}",
        model.constraints.len(),
        plural(model.constraints.len())
    );
    match &model.objective {
        Some(o) => {
            let sense = if o.maximize { "maximize" } else { "minimize" };
            let label = o
                .label
                .strip_prefix(sense)
                .map_or(o.label.as_str(), str::trim_start);
            let _ = writeln!(s, "  {sense} {label}");
        }
        None => {
            let _ = writeln!(s, "  no objective");
        }
    }
    s
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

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
}

impl DerivReport {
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
        let n_decl = self.entries.iter().filter(|e| e.declared.is_some()).count();
        let worst_fd = self
            .entries
            .iter()
            .map(|e| e.rel_err_fd)
            .fold(0.0, f64::max);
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

/// The initial value of a function input: the model's initial point.
fn initial_value(model: &Model, f: &Function, v: VarRef, b: Bounds) -> f64 {
    let phase = f.phase.and_then(|p| model.phases.get(p));
    let x = match (v, phase) {
        (VarRef::Design(i), _) => model.designs.get(i).map_or(0.0, |d| d.init),
        (VarRef::Param(i), _) => model.params.get(i).map_or(0.0, |p| p.value),
        (VarRef::State(i), Some(p)) => p.states.get(i).map_or(0.0, |s| s.guess.0),
        (VarRef::Control(i), Some(p)) => p.controls.get(i).map_or(0.0, |s| s.guess.0),
        (VarRef::Algebraic(i), Some(p)) => p.algebraics.get(i).map_or(0.0, |s| s.guess.0),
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
) -> Result<DerivReport, String> {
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
            for (o, (oname, _)) in f.outputs.iter().enumerate() {
                for (i, (iname, _)) in f.inputs.iter().enumerate() {
                    let h = 1e-6 * x[i].abs().max(1.0);
                    let (mut xp, mut xm) = (x.clone(), x.clone());
                    xp[i] += h;
                    xm[i] -= h;
                    let fd = (c.compiled.value(&xp)[o] - c.compiled.value(&xm)[o]) / (2.0 * h);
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

/// The summary `mdl solve` prints.
pub fn solve_summary(f: &SolutionFile) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "status: {}", f.status);
    if let Some(m) = &f.message {
        let _ = writeln!(s, "message: {m}");
    }
    let _ = writeln!(s, "objective: {:.10}", f.objective);
    let _ = writeln!(
        s,
        "iterations: {}   variables: {}   constraints: {}   max violation: {:.2e}",
        f.iterations, f.n_variables, f.n_constraints, f.constraint_violation
    );
    let t = &f.timings;
    let _ = writeln!(
        s,
        "time: {:.3} s (transcription {:.3}, derivatives {:.3} of which static blocks {:.3}, QP {:.3}, regularisation {:.3}, other {:.3})",
        f.solve_time_s, t.transcription_s, t.derivatives_s, t.static_blocks_s, t.qp_s, t.regularisation_s, t.other_s
    );
    for p in &f.phases {
        let _ = writeln!(
            s,
            "phase {}: t0 = {:.6} s, duration = {:.6} s, tf = {:.6} s ({} {}x{})",
            p.name, p.t0, p.duration, p.tf, p.transcription, p.segments, p.order
        );
    }
    for (k, v) in &f.design {
        let _ = writeln!(s, "  {k} = {v:.6}");
    }
    let active: Vec<_> = f.constraints.iter().filter(|c| c.active_rows > 0).collect();
    if !active.is_empty() {
        let _ = writeln!(s, "active constraints:");
        for c in active {
            let _ = writeln!(
                s,
                "  {}{}: {} row{} at a bound",
                c.phase.as_ref().map_or(String::new(), |p| format!("{p}: ")),
                c.label,
                c.active_rows,
                plural(c.active_rows)
            );
        }
    }
    if !f.violated.is_empty() {
        let _ = writeln!(s, "violated constraints (largest first):");
        for (n, v) in &f.violated {
            let _ = writeln!(s, "  {n}: {v:.3e}");
        }
    }
    s
}

/// Re-integrates the phases of a solution file of `model` (see
/// [`crate::driver::simulate`]). The model is transcribed on the solution's
/// grid so the exact control polynomials are used.
pub fn simulate(
    model: &Model,
    sol: &SolutionFile,
    rtol: f64,
    stiff: bool,
) -> Result<crate::driver::simulate::SimReport, String> {
    let tr = crate::ocp::transcribe::transcribe(model, &driver::grid_of(sol))
        .map_err(|e| e.to_string())?;
    let n = tr.nlp.reduction.free_index.len();
    if sol.variables.len() != n {
        return Err(format!(
            "the solution has {} variables but the model transcribes to {n}: was it written for this model and grid?",
            sol.variables.len()
        ));
    }
    crate::driver::simulate::simulate(&tr, model, &sol.variables, rtol, stiff)
        .map_err(|e| e.to_string())
}
