//! The embedding API: load a model from a file or a string, list what it
//! holds, set parameters, evaluate its functions with exact Jacobians and
//! Hessians, check hand-derived partials, solve and re-integrate it. The
//! work is done by the application layer (`crate::app`), which the `mdl`
//! command uses too; errors are [`AppError`].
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

use crate::diagnostics::{Diagnostic, SourceMap};
use crate::driver::{self, DriverError, SolveOptions, SolveOutcome};
use crate::ir::{Function, Model};
use crate::semantic;
use std::path::Path;

pub use crate::app::{
    check_derivatives, set_param, simulate, solve_summary, summary, AppError, CheckPoint,
    CompiledFunction, Declared, DerivEntry, DerivOptions, DerivReport, Difference, Failure,
    FailureKind, LoadError, Verdict,
};

/// A loaded, checked model.
pub struct Interpreter {
    pub sources: SourceMap,
    pub model: Model,
    pub warnings: Vec<Diagnostic>,
    /// The evaluators of the model's static blocks, built when it was loaded.
    pub statics: crate::aero::Statics,
}

impl Interpreter {
    fn from_loaded(
        r: Result<crate::app::Loaded, semantic::Failed>,
    ) -> Result<Interpreter, LoadError> {
        r.map(|l| Interpreter {
            sources: l.sources,
            model: l.model,
            warnings: l.warnings,
            statics: l.statics,
        })
        .map_err(LoadError::from)
    }

    /// Loads and checks a model file (and its imports).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Interpreter, LoadError> {
        Self::from_loaded(crate::app::load_file(path.as_ref()))
    }

    /// Loads and checks a model from text; imports and tables are resolved
    /// relative to `base_dir`.
    pub fn from_str(
        name: &str,
        text: &str,
        base_dir: impl AsRef<Path>,
    ) -> Result<Interpreter, LoadError> {
        Self::from_loaded(crate::app::load_str(name, text, base_dir.as_ref()))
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
    /// let e = m.set_param("T", 1.0).unwrap_err();
    /// assert!(e.to_string().contains("no parameter `T`"));
    /// ```
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), AppError> {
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
    pub fn compile(&self, name: &str) -> Result<CompiledFunction, AppError> {
        crate::app::compile(&self.model, name)
    }

    /// The derivative check of `mdl derivs`: every function's and static
    /// block's exact derivatives against central finite differences, and
    /// every declared partial against AD. `Err` when the check cannot start;
    /// [`DerivReport::verdict`] tells agreement, a disagreement and a check
    /// that could not be completed apart.
    ///
    /// ```
    /// use mdl::api::{DerivOptions, Interpreter, Verdict};
    /// let text = "fn f(x) = x^3\npartial d(f)/d(x) = 2 * x^2\n";
    /// let m = Interpreter::from_str("f.mdl", text, ".").unwrap();
    /// let r = m.check_derivatives(&DerivOptions::default()).unwrap();
    /// assert_eq!(r.verdict(), Verdict::Disagree);
    /// assert!(r.disagreements().iter().all(|e| e.function == "f" && e.input == "x"));
    /// ```
    pub fn check_derivatives(&self, opts: &DerivOptions) -> Result<DerivReport, AppError> {
        check_derivatives(&self.model, &self.statics, opts)
    }

    /// A text summary of the model (what `mdl check` prints).
    pub fn summary(&self) -> String {
        summary(&self.model)
    }

    /// Transcribes and solves the model. An evaluation error's message
    /// locates its expression in the model's sources unless `opts` brings
    /// its own.
    pub fn solve(&self, opts: &SolveOptions) -> Result<SolveOutcome, DriverError> {
        let mut opts = opts.clone();
        if opts.statics.is_none() {
            opts.statics = Some(self.statics.clone());
        }
        if opts.sources.is_none() {
            opts.sources = Some(std::sync::Arc::new(self.sources.clone()));
        }
        driver::solve_model(&self.model, &opts)
    }
}
