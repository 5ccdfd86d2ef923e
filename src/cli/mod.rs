//! The `mdl` command line (clap). Each subcommand parses its arguments,
//! calls one function of the application layer (`crate::app`) and prints
//! its result; diagnostics are rendered with the source line and a caret.

use crate::app::Loaded;
use crate::app::{self, AppError};
use crate::diagnostics::render::render;
use crate::driver::SolveOptions;
use crate::ir::{SettingValue, TranscriptionKind};
use crate::ocp::transcribe::GridOverride;
use crate::semantic;
use clap::{Parser, Subcommand, ValueEnum};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(name = "mdl", version, about = "Model, differentiate and optimise coupled aircraft design problems", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Colour diagnostics (default: when stderr is a terminal).
    #[arg(long, global = true)]
    pub color: Option<bool>,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum TranscriptionArg {
    Radau,
    GaussLobatto,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Parse and check a model, a library file or every study of a sequence
    /// file; print a summary of what each holds. Results of earlier studies
    /// that are not there yet are a warning: what comes from them stands in
    /// as placeholders and everything else is checked.
    Check {
        /// A model, library or sequence file.
        file: PathBuf,
        /// Read the model's `results NAME` from DIR: --results NAME=DIR.
        #[arg(long = "results", value_name = "NAME=DIR")]
        results: Vec<String>,
    },
    /// Compare AD derivatives with central finite differences and declared
    /// partials (functions, phases, static blocks; every study of a sequence
    /// file). Exit code 0: all agree; 1: an entry disagrees; 2: the check
    /// could not run.
    Derivs {
        /// A model file or a sequence file.
        file: PathBuf,
        /// An entry agrees when its absolute or its relative error is at most this.
        #[arg(long, default_value_t = 1e-6)]
        tol: f64,
        /// Random points inside the bounds, besides the initial point.
        #[arg(long, default_value_t = 3)]
        points: usize,
        /// Seed of the random points.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print every entry, not only declared partials and disagreements.
        #[arg(long)]
        all: bool,
        /// Read the model's `results NAME` from DIR: --results NAME=DIR.
        #[arg(long = "results", value_name = "NAME=DIR")]
        results: Vec<String>,
        /// For a sequence file: the folder `mdl run FILE --out DIR` wrote;
        /// each study reads the earlier studies' results from DIR/NAME.
        #[arg(long = "sequence-dir", value_name = "DIR")]
        sequence_dir: Option<PathBuf>,
    },
    /// Transcribe and solve the optimal-control problem; write results.
    Solve {
        /// The model file.
        file: PathBuf,
        /// Output folder (solution.json, timeseries.csv, plots).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Override the transcription of every phase.
        #[arg(long, value_enum)]
        transcription: Option<TranscriptionArg>,
        /// Override the number of segments of every phase (1 to 2000).
        #[arg(long, value_parser = parse_segments)]
        segments: Option<usize>,
        /// Override the collocation order of every phase (1 to 20).
        #[arg(long, value_parser = parse_order)]
        order: Option<usize>,
        /// Start from an earlier solution.json (interpolated onto this grid).
        /// Repeat it to combine several (e.g. the two sequential studies for
        /// the coupled one): each seeds the phases, series and design
        /// variables it has, by name, later files over earlier ones.
        #[arg(long)]
        init: Vec<PathBuf>,
        /// Set a parameter: --set NAME=VALUE (SI units).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Solver setting: --solver NAME=VALUE (e.g. tol=1e-9, hessian=bfgs).
        #[arg(long = "solver", value_name = "NAME=VALUE")]
        solver: Vec<String>,
        /// Print only the summary (no iteration log).
        #[arg(long, short)]
        quiet: bool,
        /// Read the model's `results NAME` from DIR: --results NAME=DIR.
        #[arg(long = "results", value_name = "NAME=DIR")]
        results: Vec<String>,
        /// Refine the grid until every segment's error estimate is at most
        /// TOL (ph: more points where the solution is smooth, split segments
        /// where it is not); the same as --solver refine=TOL.
        #[arg(long, value_name = "TOL")]
        refine: Option<f64>,
        /// With --refine: stop rather than solve a grid of more than N
        /// segments over all phases (default 500); --solver max_segments=N.
        #[arg(long, value_name = "N")]
        max_segments: Option<usize>,
    },
    /// Run a sequence file: solve each `study` in order into OUT/NAME, each
    /// reading the results of the studies it names.
    Run {
        /// The sequence file (`model` and `study` lines).
        file: PathBuf,
        /// Output folder; study NAME writes OUT/NAME.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Solver setting for every study: --solver NAME=VALUE.
        #[arg(long = "solver", value_name = "NAME=VALUE")]
        solver: Vec<String>,
        /// Override the number of segments of every phase of every study (1 to 2000).
        #[arg(long, value_parser = parse_segments)]
        segments: Option<usize>,
        /// Print only the summaries (no iteration logs).
        #[arg(long, short)]
        quiet: bool,
    },
    /// The accuracy study of the multi-fidelity polar (paper §4.3): an angle
    /// sweep of a wing of a static block with the VLM and with the two-point
    /// fit, relative errors to CSV and SVG.
    Sweep {
        /// The model file with the static block.
        file: PathBuf,
        /// Take the design variables from this solution.json (default: the
        /// model's initial values, i.e. the baseline wing).
        #[arg(long)]
        solution: Option<PathBuf>,
        /// The wing (default: the first wing of the first static block).
        #[arg(long)]
        wing: Option<String>,
        /// First angle of attack of the sweep (deg).
        #[arg(long = "from", default_value_t = -2.0, allow_negative_numbers = true)]
        from: f64,
        /// Last angle of attack of the sweep (deg).
        #[arg(long = "to", default_value_t = 14.0, allow_negative_numbers = true)]
        to: f64,
        /// Step between the angles (deg, positive).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        step: f64,
        /// The two fit angles (deg).
        #[arg(long, num_args = 2, default_values_t = [2.0, 6.0], allow_negative_numbers = true)]
        fit: Vec<f64>,
        /// Parasite drag added to both drags (default: the model's `CD_par`, else 0).
        #[arg(long)]
        cd_par: Option<f64>,
        /// Output folder (sweep.csv and sweep.svg).
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
    },
    /// A design study: solve the model at every case of a grid (or a Latin
    /// hypercube) of parameters and design bounds, each case warm-started
    /// from its neighbour, cases in parallel; one folder per case, then a
    /// table (cases.csv, cases.md) and trade plots. See docs/language.md.
    Trade(TradeArgs),
    /// Merge the cases of a design study's shards (the --out of `mdl trade`)
    /// into its table (cases.csv, cases.md) and plots.
    Gather {
        /// The folder the shards of one `mdl trade` wrote (their --out).
        dir: PathBuf,
        /// Plot the Pareto front of two columns (see `mdl trade --pareto`).
        #[arg(long, value_name = "X,Y")]
        pareto: Option<String>,
    },
    /// Re-integrate a solution's ODE with its optimal controls and report the
    /// largest difference from the collocated states.
    Simulate {
        /// The model file.
        file: PathBuf,
        /// The solution.json to re-integrate (default: solve first).
        #[arg(long)]
        solution: Option<PathBuf>,
        /// Where to write the simulated time series.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Relative tolerance of the integrator.
        #[arg(long, default_value_t = 1e-8)]
        rtol: f64,
        /// Use the implicit (stiff) integrator.
        #[arg(long)]
        stiff: bool,
        /// Read the model's `results NAME` from DIR: --results NAME=DIR.
        #[arg(long = "results", value_name = "NAME=DIR")]
        results: Vec<String>,
    },
    /// List a model's PTMS graphs (vertices, edges, M̄ and D) and draw them (DOT, SVG).
    Graph {
        /// The model file.
        file: PathBuf,
        /// Check the energy bookkeeping at random points and print the relative residual.
        #[arg(long)]
        energy: bool,
        /// Where to write `GRAPH.dot` and `GRAPH.svg`.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
}

/// Writes to standard output, ignoring a closed pipe (`mdl ... | head`):
/// output that nobody reads is not an error worth a panic.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}

/// Why a command failed: a malformed argument, or an error of the command
/// itself.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    App(#[from] AppError),
    #[error("--results `{0}`: expected NAME=DIR")]
    ResultsArgument(String),
    #[error("`{0}`: expected NAME=VALUE")]
    Assignment(String),
    #[error("--set {0}: expected a number")]
    SetNotANumber(String),
    /// Arguments that parse but do not fit together (exit code 2, as clap's errors).
    #[error("{0}")]
    Usage(String),
}

impl From<crate::results::ReadError> for CliError {
    fn from(e: crate::results::ReadError) -> Self {
        CliError::App(e.into())
    }
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    let color = cli.color.unwrap_or_else(|| std::io::stderr().is_terminal());
    match run(cli.command, color) {
        Ok(code) => code,
        Err(CliError::Usage(m)) => {
            eprintln!("error: {m}");
            2
        }
        Err(e) => {
            if let CliError::App(a) = &e {
                if let Some(d) = a.diagnostics() {
                    eprint!("{}", d.render(color));
                }
            }
            eprintln!("error: {e}");
            1
        }
    }
}

/// Prints a loaded model's warnings.
fn print_warnings(l: &Loaded, color: bool) {
    if !l.warnings.is_empty() {
        eprint!("{}", render(&l.sources, &l.warnings, color));
    }
}

fn load_with(file: &Path, opts: &semantic::LoadOptions, color: bool) -> Result<Loaded, AppError> {
    let l = app::load_model(file, opts)?;
    print_warnings(&l, color);
    Ok(l)
}

fn load(file: &Path, color: bool) -> Result<Loaded, AppError> {
    load_with(file, &semantic::LoadOptions::default(), color)
}

/// Prints the summary of a solve and the files it wrote.
fn print_written(w: &app::Written) {
    out!("{}", app::solve_summary(&w.file));
    for p in &w.paths {
        out!("wrote {}\n", p.display());
    }
}

/// `--results NAME=DIR` arguments as load options.
fn results_options(results: &[String]) -> Result<semantic::LoadOptions, CliError> {
    let mut lo = semantic::LoadOptions::default();
    for r in results {
        let (name, dir) = r
            .split_once('=')
            .ok_or_else(|| CliError::ResultsArgument(r.clone()))?;
        lo.results
            .insert(name.trim().to_string(), PathBuf::from(dir.trim()));
    }
    Ok(lo)
}

fn print_level(quiet: bool) -> crate::solve::PrintLevel {
    if quiet {
        crate::solve::PrintLevel::Silent
    } else {
        crate::solve::PrintLevel::Iterations
    }
}

/// Prints the progress of `mdl run`.
struct RunProgress {
    color: bool,
}

impl app::Progress for RunProgress {
    fn study(&mut self, index: usize, count: usize, study: &semantic::Study) {
        out!(
            "== study {}/{}: {} ({})\n",
            index + 1,
            count,
            study.name,
            study.model.display()
        );
    }
    fn loaded(&mut self, loaded: &Loaded) {
        print_warnings(loaded, self.color);
    }
    fn solved(&mut self, written: &app::Written) {
        print_written(written);
    }
    fn summary(&mut self, path: &Path) {
        out!("wrote {}\n", path.display());
    }
}

/// `mdl run`: each study of the sequence in order; stops at the first that
/// does not solve (the results written so far stay).
fn run_sequence(
    file: &Path,
    out: &Path,
    solver: &[String],
    segments: Option<usize>,
    quiet: bool,
    color: bool,
) -> Result<i32, CliError> {
    let seq = app::load_sequence(file)?;
    let mut overrides = vec![];
    for s in solver {
        overrides.push(parse_assignment(s)?);
    }
    let opts = app::RunOptions {
        out: out.to_path_buf(),
        overrides,
        segments,
        print_level: print_level(quiet),
    };
    let outcome = app::run_sequence(&seq, &opts, &mut RunProgress { color })?;
    if let Some(name) = outcome.failed {
        eprintln!(
            "error: study `{}` did not solve; the sequence stops here (results so far are in {})",
            name,
            out.display()
        );
        return Ok(3);
    }
    Ok(0)
}

fn parse_assignment(s: &str) -> Result<(String, SettingValue), CliError> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| CliError::Assignment(s.to_string()))?;
    let value = value.trim();
    let v = if let Ok(x) = value.parse::<f64>() {
        SettingValue::Number(x)
    } else if value == "true" || value == "false" {
        SettingValue::Bool(value == "true")
    } else {
        SettingValue::Text(value.to_string())
    };
    Ok((name.trim().to_string(), v))
}

/// The arguments of `mdl solve`.
struct SolveArgs {
    file: PathBuf,
    out: PathBuf,
    grid: GridOverride,
    init: Vec<PathBuf>,
    set: Vec<String>,
    solver: Vec<String>,
    quiet: bool,
    results: Vec<String>,
}

/// `mdl solve`: exit code 0 when solved, 3 when the solver did not succeed.
fn solve_command(a: SolveArgs, color: bool) -> Result<i32, CliError> {
    let mut l = load_with(&a.file, &results_options(&a.results)?, color)?;
    for s in &a.set {
        let (name, v) = parse_assignment(s)?;
        let SettingValue::Number(x) = v else {
            return Err(CliError::SetNotANumber(name));
        };
        app::set_param(&mut l.model, &name, x)?;
    }
    let mut opts = SolveOptions {
        grid: a.grid,
        statics: Some(l.statics.clone()),
        sources: Some(std::sync::Arc::new(l.sources.clone())),
        ..SolveOptions::default()
    };
    opts.settings.print_level = print_level(a.quiet);
    for s in &a.solver {
        opts.overrides.push(parse_assignment(s)?);
    }
    for p in &a.init {
        opts.init.push(crate::results::read_init(p)?);
    }
    let w = app::solve_and_write(&l.model, &opts, &a.out)?;
    print_written(&w);
    Ok(if w.success { 0 } else { 3 })
}

/// The settings of one `mdl derivs`.
struct DerivsArgs {
    opts: app::DerivOptions,
    all: bool,
    color: bool,
}

/// Prints an error of the application layer (its diagnostics first) the way
/// [`main`] does.
fn print_error(e: &AppError, color: bool) {
    if let Some(d) = e.diagnostics() {
        eprint!("{}", d.render(color));
    }
    eprintln!("error: {e}");
}

/// How `mdl derivs` on one model file ended.
enum DerivsOutcome {
    /// The check ran; the exit code of its verdict.
    Checked(i32),
    /// The model could not be loaded or the check could not start (exit 2).
    NotRun,
}

impl DerivsOutcome {
    fn exit_code(&self) -> i32 {
        match self {
            DerivsOutcome::Checked(c) => *c,
            DerivsOutcome::NotRun => 2,
        }
    }
}

/// `mdl derivs` on a model file: the report, or why it could not run (with a
/// note for a library file, which is checked through the models importing it).
fn derivs_model(file: &Path, lo: &semantic::LoadOptions, a: &DerivsArgs) -> DerivsOutcome {
    let result = load_with(file, lo, a.color)
        .and_then(|l| app::check_derivatives(&l.model, &l.statics, &a.opts));
    match result {
        Ok(report) => {
            out!("{}", report.render(a.all));
            if report.functions + report.static_blocks == 0 && app::is_library_file(file) {
                out!(
                    "{} declares no `model`: a library file; its components are checked in the phases of the models whose graphs instance them\n",
                    file.display()
                );
            }
            DerivsOutcome::Checked(report.verdict().exit_code())
        }
        Err(e) => {
            print_error(&e, a.color);
            if app::is_library_file(file) {
                eprintln!(
                    "note: {} declares no `model`: a library file, written to be imported; declare what it reads from its importer with `needs`, or check a model that imports it",
                    file.display()
                );
            }
            eprintln!("error: the derivative check could not run");
            DerivsOutcome::NotRun
        }
    }
}

/// `mdl check` on a sequence file: every study, results that are not there
/// yet standing in as placeholders (a warning each); exit code 1 when a study
/// does not check.
fn check_sequence(file: &Path, color: bool) -> i32 {
    let seq = match app::load_sequence(file) {
        Ok(s) => s,
        Err(e) => {
            print_error(&e, color);
            return 1;
        }
    };
    let n = seq.studies.len();
    let mut failed = vec![];
    for (k, st) in seq.studies.iter().enumerate() {
        out!(
            "== study {}/{}: {} ({})\n",
            k + 1,
            n,
            st.name,
            st.model.display()
        );
        let mut lo = app::study_results(st, None);
        lo.placeholder_results = true;
        match load_with(&st.model, &lo, color) {
            Ok(l) => out!("{}", app::summary(&l.model)),
            Err(e) => {
                print_error(&e, color);
                failed.push(st.name.clone());
            }
        }
    }
    if failed.is_empty() {
        out!("sequence {}: {n} studies check\n", file.display());
        0
    } else {
        eprintln!(
            "error: {} of {n} studies of {} do not check: {}",
            failed.len(),
            file.display(),
            failed.join(", ")
        );
        1
    }
}

/// `mdl derivs` on a sequence file: every study, each reading the results
/// of the earlier studies it names; the exit code is the worst of the
/// studies'.
fn derivs_sequence(file: &Path, dir: Option<&Path>, a: &DerivsArgs) -> i32 {
    let seq = match app::load_sequence(file) {
        Ok(s) => s,
        Err(e) => {
            print_error(&e, a.color);
            eprintln!("error: the derivative check could not run");
            return 2;
        }
    };
    let mut worst = 0;
    let mut ends = Vec::new();
    let n = seq.studies.len();
    for (k, st) in seq.studies.iter().enumerate() {
        out!(
            "== study {}/{}: {} ({})\n",
            k + 1,
            n,
            st.name,
            st.model.display()
        );
        for (r, earlier) in &st.bindings {
            match dir {
                Some(d) => out!(
                    "reads the results `{r}` of study `{earlier}` from {}\n",
                    d.join(earlier).display()
                ),
                None => out!(
                    "reads the results `{r}` of study `{earlier}` from the folder its model declares\n"
                ),
            }
        }
        let outcome = derivs_model(&st.model, &app::study_results(st, dir), a);
        if matches!(outcome, DerivsOutcome::NotRun) && !st.bindings.is_empty() {
            let earlier: Vec<String> = st.bindings.iter().map(|b| format!("`{}`", b.1)).collect();
            eprintln!(
                "note: study `{}` needs the results of study {}: write them with `mdl run {} --out DIR`, then check with `mdl derivs {} --sequence-dir DIR`",
                st.name,
                earlier.join(", "),
                file.display(),
                file.display()
            );
        }
        worst = worst.max(outcome.exit_code());
        ends.push(format!(
            "{} {}",
            st.name,
            match outcome {
                DerivsOutcome::Checked(0) => "agrees",
                DerivsOutcome::Checked(1) => "disagrees",
                DerivsOutcome::Checked(_) => "incomplete",
                DerivsOutcome::NotRun => "not run",
            }
        ));
    }
    out!(
        "sequence {}: {}; exit code {worst}\n",
        file.display(),
        ends.join(", ")
    );
    worst
}

fn run(cmd: Command, color: bool) -> Result<i32, CliError> {
    match cmd {
        Command::Check { file, results } => {
            let mut lo = results_options(&results)?;
            lo.placeholder_results = true;
            if app::is_sequence_file(&file) {
                if !results.is_empty() {
                    return Err(CliError::Usage(
                        "--results applies to a model file; the studies of a sequence file read the folders their models declare".into(),
                    ));
                }
                return Ok(check_sequence(&file, color));
            }
            let l = load_with(&file, &lo, color)?;
            out!("{}", app::summary(&l.model));
            Ok(0)
        }
        Command::Derivs {
            file,
            tol,
            points,
            seed,
            all,
            results,
            sequence_dir,
        } => {
            if !(tol >= 0.0 && tol.is_finite()) {
                return Err(CliError::Usage(format!(
                    "--tol {tol}: expected a finite number >= 0"
                )));
            }
            let a = DerivsArgs {
                opts: app::DerivOptions { tol, points, seed },
                all,
                color,
            };
            if app::is_sequence_file(&file) {
                if !results.is_empty() {
                    return Err(CliError::Usage(
                        "--results applies to a model file; for a sequence file, --sequence-dir DIR reads each study's results from DIR/NAME".into(),
                    ));
                }
                return Ok(derivs_sequence(&file, sequence_dir.as_deref(), &a));
            }
            if sequence_dir.is_some() {
                return Err(CliError::Usage(format!(
                    "--sequence-dir applies to a sequence file, and {} is a model file (use --results NAME=DIR)",
                    file.display()
                )));
            }
            // A malformed --results is a check that cannot run (2), not a
            // disagreement (1).
            let lo = results_options(&results).map_err(|e| CliError::Usage(e.to_string()))?;
            Ok(derivs_model(&file, &lo, &a).exit_code())
        }
        Command::Solve {
            file,
            out,
            transcription,
            segments,
            order,
            init,
            set,
            mut solver,
            quiet,
            results,
            refine,
            max_segments,
        } => {
            if let Some(tol) = refine {
                solver.push(format!("refine={tol}"));
            }
            if let Some(n) = max_segments {
                solver.push(format!("max_segments={n}"));
            }
            let grid = GridOverride {
                kind: transcription.map(|t| match t {
                    TranscriptionArg::Radau => TranscriptionKind::Radau,
                    TranscriptionArg::GaussLobatto => TranscriptionKind::GaussLobatto,
                }),
                segments,
                order,
                phases: vec![],
            };
            let args = SolveArgs {
                file,
                out,
                grid,
                init,
                set,
                solver,
                quiet,
                results,
            };
            solve_command(args, color)
        }
        Command::Sweep {
            file,
            solution,
            wing,
            from,
            to,
            step,
            fit,
            cd_par,
            out,
        } => {
            crate::aero::sweep_angles(from, to, step).map_err(|e| {
                CliError::Usage(format!("--from {from} --to {to} --step {step}: {e}"))
            })?;
            let req = app::SweepRequest {
                solution,
                wing,
                alpha_start: from,
                alpha_end: to,
                alpha_step: step,
                alpha_fit: (fit[0], fit[1]),
                cd_par,
            };
            sweep_command(&file, &req, &out, color)
        }
        Command::Run {
            file,
            out,
            solver,
            segments,
            quiet,
        } => run_sequence(&file, &out, &solver, segments, quiet, color),
        Command::Simulate {
            file,
            solution,
            out,
            rtol,
            stiff,
            results,
        } => {
            let args = SimulateArgs {
                file,
                solution,
                out,
                rtol,
                stiff,
                results,
            };
            simulate_command(args, color)
        }
        Command::Graph { file, energy, out } => graph_command(&file, energy, &out, color),
        Command::Trade(a) => trade_command(a, color),
        Command::Gather { dir, pareto } => {
            let pareto = parse_pareto(pareto.as_deref())?;
            let (table, written) =
                app::trade::gather(&dir, pareto.as_ref().map(|(x, y)| (x.as_str(), y.as_str())))?;
            print_table_summary(&table, &written);
            let missing = table.missing();
            if !missing.is_empty() {
                eprintln!(
                    "error: {} of {} cases are not written yet (first: {:04}); run the missing shards (with --resume) and gather again",
                    missing.len(),
                    table.cases.len(),
                    missing[0]
                );
                return Ok(3);
            }
            Ok(0)
        }
    }
}

/// The arguments of `mdl trade`.
#[derive(clap::Args, Debug)]
pub struct TradeArgs {
    /// The model file.
    file: PathBuf,
    /// An input: --set NAME=a:b:n (n values from a to b), NAME=v1,v2,…,
    /// NAME=v, or NAME=a:b with --lhs; NAME is a parameter or
    /// DESIGN.lower / DESIGN.upper (SI units). Repeat it: a full factorial.
    #[arg(long = "set", value_name = "NAME=SPEC", required = true)]
    set: Vec<String>,
    /// A Latin hypercube of N cases over the ranges instead of the grid.
    #[arg(long, value_name = "N")]
    lhs: Option<usize>,
    /// Seed of the hypercube and of the perturbed starts.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Solve every case from N starts (the warm or cold one, then N-1
    /// perturbed initial designs) and keep the best that succeeds.
    #[arg(long, default_value_t = 1, value_name = "N")]
    starts: usize,
    /// Start every case cold (no warm starts along the chains).
    #[arg(long)]
    cold: bool,
    /// Cases solved at once, each on one thread (default: every core).
    #[arg(long, value_name = "J")]
    jobs: Option<usize>,
    /// Run only the i-th (from 0) of N slices of the cases (a job array's
    /// task); `mdl gather OUT` merges them.
    #[arg(long, value_name = "i/N")]
    shard: Option<String>,
    /// Keep the cases already written in OUT; solve the others.
    #[arg(long)]
    resume: bool,
    /// Write OUT/study.sbatch, a Slurm job array of N shards of this
    /// study, and stop.
    #[arg(long, value_name = "N")]
    emit_sbatch: Option<usize>,
    /// Plot the Pareto front of two columns, each minimised (max:NAME
    /// maximises): --pareto objective,theta_mot_max.
    #[arg(long, value_name = "X,Y")]
    pareto: Option<String>,
    /// Override the number of segments of every phase (1 to 2000).
    #[arg(long, value_parser = parse_segments)]
    segments: Option<usize>,
    /// Solver setting for every case: --solver NAME=VALUE.
    #[arg(long = "solver", value_name = "NAME=VALUE")]
    solver: Vec<String>,
    /// Read the model's `results NAME` from DIR: --results NAME=DIR.
    #[arg(long = "results", value_name = "NAME=DIR")]
    results: Vec<String>,
    /// Output folder: study.json, cases/NNNN/ (one result folder per
    /// case), cases.csv, cases.md and the trade plots.
    #[arg(long, default_value = "out/trade")]
    out: PathBuf,
    /// Print only the summary (no line per case).
    #[arg(long, short)]
    quiet: bool,
}

/// `--pareto X,Y`.
fn parse_pareto(p: Option<&str>) -> Result<Option<(String, String)>, CliError> {
    match p {
        None => Ok(None),
        Some(p) => match p.split_once(',') {
            Some((x, y)) if !x.trim().is_empty() && !y.trim().is_empty() => {
                Ok(Some((x.trim().to_string(), y.trim().to_string())))
            }
            _ => Err(CliError::Usage(format!(
                "--pareto {p}: expected two column names X,Y"
            ))),
        },
    }
}

/// Quotes a word for a shell script when it needs it.
fn shell_word(w: &str) -> String {
    if !w.is_empty()
        && w.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+[]".contains(c))
    {
        w.to_string()
    } else {
        format!("'{}'", w.replace('\'', "'\\''"))
    }
}

/// The `mdl trade` command of one shard (without the shard's number).
fn shard_command(a: &TradeArgs) -> String {
    let mut w: Vec<String> = vec!["mdl".into(), "trade".into(), a.file.display().to_string()];
    for s in &a.set {
        w.push("--set".into());
        w.push(s.clone());
    }
    if let Some(n) = a.lhs {
        w.push(format!("--lhs={n}"));
    }
    w.push(format!("--seed={}", a.seed));
    w.push(format!("--starts={}", a.starts));
    if a.cold {
        w.push("--cold".into());
    }
    if let Some(n) = a.segments {
        w.push(format!("--segments={n}"));
    }
    for s in &a.solver {
        w.push("--solver".into());
        w.push(s.clone());
    }
    for r in &a.results {
        w.push("--results".into());
        w.push(r.clone());
    }
    w.push(format!("--out={}", a.out.display()));
    w.push("--quiet".into());
    w.push("--shard".into());
    w.iter()
        .map(|x| shell_word(x))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Prints the counts and the warm starts of a table and the files written.
fn print_table_summary(table: &app::trade::Table, written: &[PathBuf]) {
    let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
    for r in &table.cases {
        *counts
            .entry(r.as_ref().map_or("missing", |r| r.status.as_str()))
            .or_default() += 1;
    }
    let c: Vec<String> = counts.iter().map(|(k, v)| format!("{v} {k}")).collect();
    out!(
        "{} cases: {}
",
        table.cases.len(),
        c.join(", ")
    );
    out!(
        "{}
",
        table.warm_summary().sentence()
    );
    for p in written {
        out!(
            "wrote {}
",
            p.display()
        );
    }
}

/// `mdl trade`: exit code 0 when every case of the run succeeded, 3 when
/// one did not (it is recorded in the table; the others still ran).
fn trade_command(a: TradeArgs, color: bool) -> Result<i32, CliError> {
    let l = load_with(&a.file, &results_options(&a.results)?, color)?;
    let axes = a
        .set
        .iter()
        .map(|s| app::trade::parse_axis(&l.model, s))
        .collect::<Result<Vec<_>, _>>()?;
    let shard = a
        .shard
        .as_deref()
        .map(app::trade::parse_shard)
        .transpose()?;
    let pareto = parse_pareto(a.pareto.as_deref())?;
    let mut overrides = vec![];
    for s in &a.solver {
        overrides.push(parse_assignment(s)?);
    }
    let plan = app::trade::plan(&app::trade::PlanRequest {
        model_path: &a.file,
        axes: &axes,
        sampling: match a.lhs {
            Some(n) => app::trade::Sampling::Lhs { n, seed: a.seed },
            None => app::trade::Sampling::Factorial,
        },
        starts: a.starts,
        seed: a.seed,
        warm: !a.cold,
        segments: a.segments,
        solver: &a.solver,
    })?;
    if let Some(n) = a.emit_sbatch {
        if n == 0 {
            return Err(CliError::Usage(
                "--emit-sbatch needs at least 1 shard".into(),
            ));
        }
        app::trade::write_plan(&a.out, &plan)?;
        let script = app::trade::sbatch_script(&shard_command(&a), &a.out, n);
        let p = a.out.join("study.sbatch");
        crate::results::write_atomic(&p, script.as_bytes()).map_err(|source| {
            AppError::WriteFile {
                path: p.clone(),
                source,
            }
        })?;
        out!(
            "{} cases in {} chains over {n} shards
wrote {}
submit with: sbatch {}
",
            plan.cases.len(),
            plan.chains.len(),
            p.display(),
            p.display()
        );
        return Ok(0);
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(CliError::Usage("--jobs must be at least 1".into()));
    }
    let opts = app::trade::TradeOptions {
        out: &a.out,
        shard,
        resume: a.resume,
        jobs,
        overrides,
    };
    let names = plan.inputs.clone();
    let quiet = a.quiet;
    let report = move |r: &app::trade::CaseRecord, kept: bool| {
        if quiet {
            return;
        }
        let inputs: Vec<String> = names
            .iter()
            .zip(&r.inputs)
            .map(|(n, v)| format!("{n}={v}"))
            .collect();
        let obj = r
            .objective
            .map(|o| format!("objective {o:.10}, "))
            .unwrap_or_default();
        if kept {
            out!(
                "case {:04} ({}): {}, kept
",
                r.index,
                inputs.join(" "),
                r.status
            );
        } else {
            out!(
                "case {:04} ({}): {}, {}{} iterations ({}), {:.2} s
",
                r.index,
                inputs.join(" "),
                r.status,
                obj,
                r.iterations,
                r.start,
                r.time_s
            );
        }
    };
    let t = std::time::Instant::now();
    let outcome = app::trade::run_trade(&l.model, &l.statics, &axes, &plan, &opts, &report)?;
    let wall = t.elapsed().as_secs_f64();
    let solved = outcome.cases.len() - outcome.kept;
    out!(
        "{} cases of {} in this run ({} solved, {} kept), {:.2} s wall time with {jobs} job{}
",
        outcome.cases.len(),
        plan.cases.len(),
        solved,
        outcome.kept,
        wall,
        if jobs == 1 { "" } else { "s" }
    );
    let failed = outcome.cases.iter().filter(|c| !c.success).count();
    if let Some((i, n)) = shard {
        out!(
            "shard {i}/{n} done; when every shard has run: mdl gather {}
",
            a.out.display()
        );
    } else {
        let (table, written) = app::trade::gather(
            &a.out,
            pareto.as_ref().map(|(x, y)| (x.as_str(), y.as_str())),
        )?;
        print_table_summary(&table, &written);
    }
    Ok(if failed > 0 { 3 } else { 0 })
}

/// `mdl sweep`: the sweep's summary, `sweep.csv` and `sweep.svg`.
fn sweep_command(
    file: &Path,
    req: &app::SweepRequest,
    out: &Path,
    color: bool,
) -> Result<i32, CliError> {
    let l = load(file, color)?;
    let (name, sw) = app::sweep(file, &l.model, &l.statics, req)?;
    let (csv, svg) = app::write_sweep(&sw, out)?;
    out!("{}", sw.summary(&name));
    out!("wrote {}\nwrote {}\n", csv.display(), svg.display());
    Ok(0)
}

/// The arguments of `mdl simulate`.
struct SimulateArgs {
    file: PathBuf,
    solution: Option<PathBuf>,
    out: Option<PathBuf>,
    rtol: f64,
    stiff: bool,
    results: Vec<String>,
}

/// `mdl simulate`: re-integrates a solution (solving first when none is
/// given) and prints the comparison with the collocation.
fn simulate_command(a: SimulateArgs, color: bool) -> Result<i32, CliError> {
    let l = load_with(&a.file, &results_options(&a.results)?, color)?;
    let sol = match a.solution {
        Some(p) => crate::results::read_solution(&p)?,
        None => app::solve_silently(&l.model)?,
    };
    let report = app::simulate(&l.model, &sol, a.rtol, a.stiff)?;
    out!("{}", report.render());
    if let Some(dir) = a.out {
        for w in app::write_simulation(&report, &dir)? {
            out!("wrote {}\n", w.display());
        }
    }
    Ok(0)
}

/// `mdl graph`: the listing of every lowered graph, its drawings and (with
/// `--energy`) the energy bookkeeping at 20 random points.
fn graph_command(file: &Path, energy: bool, out_dir: &Path, color: bool) -> Result<i32, CliError> {
    let l = load(file, color)?;
    let worst = app::graph::graphs(file, &l.model, energy, out_dir, &mut |g| {
        out!("{}", g.listing);
        for p in &g.written {
            out!("wrote {}\n", p.display());
        }
        if let Some((points, rel)) = g.energy {
            out!(
                "energy bookkeeping of `{}` at {points} random points: largest relative residual {rel:.3e}\n",
                g.name
            );
        }
    })?;
    Ok(if energy && worst > 1e-9 { 1 } else { 0 })
}

/// `--segments`: an integer from 1 to [`MAX_SEGMENTS`](crate::syntax::limits::MAX_SEGMENTS),
/// checked before anything is allocated.
fn parse_segments(s: &str) -> Result<usize, String> {
    parse_count(s, crate::syntax::limits::MAX_SEGMENTS, "segments")
}

/// `--order`: an integer from 1 to [`MAX_ORDER`](crate::syntax::limits::MAX_ORDER).
fn parse_order(s: &str) -> Result<usize, String> {
    parse_count(s, crate::syntax::limits::MAX_ORDER, "order")
}

fn parse_count(s: &str, max: usize, what: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        Ok(n) => Err(format!(
            "{n} is outside 1 to {max} (the limit of the {what}, docs/language.md)"
        )),
        Err(_) => Err(format!("`{s}` is not a whole number from 1 to {max}")),
    }
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    /// Every argument of every command has a help text (`mdl CMD --help`
    /// lists none empty).
    #[test]
    fn every_option_has_help() {
        let cli = Cli::command();
        let mut missing = vec![];
        for cmd in cli.get_subcommands() {
            assert!(
                cmd.get_about().is_some(),
                "`mdl {}` has no description",
                cmd.get_name()
            );
            for arg in cmd.get_arguments() {
                let id = arg.get_id().as_str();
                if id != "help" && id != "version" && arg.get_help().is_none() {
                    missing.push(format!("{} {id}", cmd.get_name()));
                }
            }
        }
        assert!(missing.is_empty(), "arguments without help: {missing:?}");
    }
}
