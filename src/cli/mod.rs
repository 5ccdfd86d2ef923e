//! The `mdl` command line (clap). Each subcommand loads a model through the
//! library, calls one library function and prints its result; diagnostics are
//! rendered with the source line and a caret.

use crate::diagnostics::render::render;
use crate::driver::{self, SolveOptions};
use crate::ir::{SettingValue, TranscriptionKind};
use crate::ocp::transcribe::GridOverride;
use crate::semantic::{self, Loaded};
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
    /// Parse and check a model; print a summary of what it holds.
    Check {
        /// The model file.
        file: PathBuf,
    },
    /// Compare AD derivatives with finite differences and declared partials.
    Derivs {
        file: PathBuf,
        /// Relative tolerance for a declared partial to agree with AD.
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
    },
    /// Transcribe and solve the optimal-control problem; write results.
    Solve {
        file: PathBuf,
        /// Output folder (solution.json, timeseries.csv, plots).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Override the transcription of every phase.
        #[arg(long, value_enum)]
        transcription: Option<TranscriptionArg>,
        #[arg(long)]
        segments: Option<usize>,
        #[arg(long)]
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
    },
    /// Run a sequence file: solve each `study` in order into OUT/NAME, each
    /// reading the results of the studies it names.
    Run {
        file: PathBuf,
        /// Output folder; study NAME writes OUT/NAME.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Solver setting for every study: --solver NAME=VALUE.
        #[arg(long = "solver", value_name = "NAME=VALUE")]
        solver: Vec<String>,
        /// Override the number of segments of every phase of every study.
        #[arg(long)]
        segments: Option<usize>,
        /// Print only the summaries (no iteration logs).
        #[arg(long, short)]
        quiet: bool,
    },
    /// The accuracy study of the multi-fidelity polar (paper §4.3): an angle
    /// sweep of a wing of a static block with the VLM and with the two-point
    /// fit, relative errors to CSV and SVG.
    Sweep {
        file: PathBuf,
        /// Take the design variables from this solution.json (default: the
        /// model's initial values, i.e. the baseline wing).
        #[arg(long)]
        solution: Option<PathBuf>,
        /// The wing (default: the first wing of the first static block).
        #[arg(long)]
        wing: Option<String>,
        /// First and last angle and step (deg).
        #[arg(long = "from", default_value_t = -2.0, allow_negative_numbers = true)]
        from: f64,
        #[arg(long = "to", default_value_t = 14.0, allow_negative_numbers = true)]
        to: f64,
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// The two fit angles (deg).
        #[arg(long, num_args = 2, default_values_t = [2.0, 6.0], allow_negative_numbers = true)]
        fit: Vec<f64>,
        /// Parasite drag added to both drags (default: the model's `CD_par`, else 0).
        #[arg(long)]
        cd_par: Option<f64>,
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
    },
    /// Re-integrate a solution's ODE with its optimal controls and report the
    /// largest difference from the collocated states.
    Simulate {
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
        Err(msg) => {
            eprintln!("error: {msg}");
            1
        }
    }
}

fn load(file: &Path, color: bool) -> Result<Loaded, String> {
    load_with(file, &semantic::LoadOptions::default(), color)
}

fn load_with(file: &Path, opts: &semantic::LoadOptions, color: bool) -> Result<Loaded, String> {
    match semantic::load_file_with(file, opts) {
        Ok(l) => {
            if !l.warnings.is_empty() {
                eprint!("{}", render(&l.sources, &l.warnings, color));
            }
            Ok(l)
        }
        Err(f) => {
            eprint!("{}", render(&f.sources, &f.diagnostics, color));
            let n = f.diagnostics.iter().filter(|d| d.is_error()).count();
            Err(format!(
                "{} has {n} error{}",
                file.display(),
                if n == 1 { "" } else { "s" }
            ))
        }
    }
}

/// Solves, writes `out/` and prints the summary; the solution and whether it succeeded.
fn solve_and_write(
    model: &crate::ir::Model,
    opts: &SolveOptions,
    out: &Path,
) -> Result<(driver::SolutionFile, bool), String> {
    let outcome = driver::solve_model(model, opts).map_err(|e| e.to_string())?;
    let written = crate::report::write_results(out, &outcome.file)
        .map_err(|e| format!("cannot write results to {}: {e}", out.display()))?;
    out!("{}", crate::api::solve_summary(&outcome.file));
    for w in written {
        out!("wrote {}\n", w.display());
    }
    Ok((outcome.file, outcome.solution.status.is_success()))
}

/// `--results NAME=DIR` arguments as load options.
fn results_options(results: &[String]) -> Result<semantic::LoadOptions, String> {
    let mut lo = semantic::LoadOptions::default();
    for r in results {
        let (name, dir) = r
            .split_once('=')
            .ok_or_else(|| format!("--results `{r}`: expected NAME=DIR"))?;
        lo.results
            .insert(name.trim().to_string(), PathBuf::from(dir.trim()));
    }
    Ok(lo)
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
) -> Result<i32, String> {
    let seq = semantic::load_sequence(file).map_err(|f| {
        eprint!("{}", render(&f.sources, &f.diagnostics, color));
        format!("{} is not a valid sequence file", file.display())
    })?;
    let mut overrides = vec![];
    for s in solver {
        overrides.push(parse_assignment(s)?);
    }
    let mut done = vec![];
    for (k, st) in seq.studies.iter().enumerate() {
        out!(
            "== study {}/{}: {} ({})\n",
            k + 1,
            seq.studies.len(),
            st.name,
            st.model.display()
        );
        let mut lo = semantic::LoadOptions::default();
        for (r, earlier) in &st.bindings {
            lo.results.insert(r.clone(), out.join(earlier));
        }
        let l = load_with(&st.model, &lo, color)?;
        let mut opts = SolveOptions {
            grid: GridOverride {
                segments,
                ..GridOverride::default()
            },
            overrides: overrides.clone(),
            statics: Some(l.statics.clone()),
            ..SolveOptions::default()
        };
        opts.settings.print_level = if quiet {
            crate::solve::PrintLevel::Silent
        } else {
            crate::solve::PrintLevel::Iterations
        };
        let (file, ok) = solve_and_write(&l.model, &opts, &out.join(&st.name))?;
        done.push((st.name.clone(), file));
        write_summary(&seq.name, &done, out)?;
        if !ok {
            eprintln!(
                "error: study `{}` did not solve; the sequence stops here (results so far are in {})",
                st.name,
                out.display()
            );
            return Ok(3);
        }
    }
    Ok(0)
}

/// `OUT/summary.md` (+ `comparison.svg`) of the studies run so far.
fn write_summary(
    name: &str,
    done: &[(String, driver::SolutionFile)],
    out: &Path,
) -> Result<(), String> {
    let title = if name.is_empty() { "sequence" } else { name };
    let err = |e: std::io::Error| format!("cannot write the summary to {}: {e}", out.display());
    let (md, _) = crate::report::markdown::sequence_summary(title, done, out).map_err(err)?;
    let p = out.join("summary.md");
    crate::report::write_atomic(&p, md.as_bytes()).map_err(err)?;
    out!("wrote {}\n", p.display());
    Ok(())
}

fn parse_assignment(s: &str) -> Result<(String, SettingValue), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}`: expected NAME=VALUE"))?;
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

fn run(cmd: Command, color: bool) -> Result<i32, String> {
    match cmd {
        Command::Check { file } => {
            let l = load(&file, color)?;
            out!("{}", crate::api::summary(&l.model));
            Ok(0)
        }
        Command::Derivs {
            file,
            tol,
            points,
            seed,
            all,
        } => {
            let l = load(&file, color)?;
            let report = crate::api::check_derivatives(&l.model, tol, points, seed)
                .map_err(|e| e.to_string())?;
            out!("{}", report.render(all));
            Ok(if report.all_agree() { 0 } else { 1 })
        }
        Command::Solve {
            file,
            out,
            transcription,
            segments,
            order,
            init,
            set,
            solver,
            quiet,
            results,
        } => {
            let mut l = load_with(&file, &results_options(&results)?, color)?;
            for s in &set {
                let (name, v) = parse_assignment(s)?;
                let SettingValue::Number(x) = v else {
                    return Err(format!("--set {name}: expected a number"));
                };
                crate::api::set_param(&mut l.model, &name, x)?;
            }
            let mut opts = SolveOptions {
                grid: GridOverride {
                    kind: transcription.map(|t| match t {
                        TranscriptionArg::Radau => TranscriptionKind::Radau,
                        TranscriptionArg::GaussLobatto => TranscriptionKind::GaussLobatto,
                    }),
                    segments,
                    order,
                },
                statics: Some(l.statics.clone()),
                ..SolveOptions::default()
            };
            opts.settings.print_level = if quiet {
                crate::solve::PrintLevel::Silent
            } else {
                crate::solve::PrintLevel::Iterations
            };
            for s in &solver {
                opts.overrides.push(parse_assignment(s)?);
            }
            for p in &init {
                opts.init.push(crate::report::read_solution(p)?);
            }
            let (_, ok) = solve_and_write(&l.model, &opts, &out)?;
            Ok(if ok { 0 } else { 3 })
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
            let l = load(&file, color)?;
            let m = &l.model;
            let mut designs: Vec<f64> = m.designs.iter().map(|d| d.init).collect();
            if let Some(p) = solution {
                let sol = crate::report::read_solution(&p)?;
                for (d, v) in m.designs.iter().zip(designs.iter_mut()) {
                    if let Some(x) = sol.design.get(&d.name) {
                        *v = *x;
                    }
                }
            }
            let mut found = None;
            for ev in l.statics.blocks() {
                for (name, mesh) in ev
                    .wing_meshes_at_designs(&designs)
                    .map_err(|e| e.to_string())?
                {
                    if found.is_none() && wing.as_ref().is_none_or(|w| *w == name) {
                        found = Some((name, mesh));
                    }
                }
            }
            let Some((name, mesh)) = found else {
                return Err(match wing {
                    Some(w) => format!("{}: no wing `{w}` in a static block", file.display()),
                    None => format!("{}: no static block defines a wing", file.display()),
                });
            };
            let cd_par = cd_par
                .or_else(|| {
                    m.params
                        .iter()
                        .find(|p| p.name == "CD_par")
                        .map(|p| p.value)
                })
                .unwrap_or(0.0);
            let settings = crate::aero::SweepSettings {
                alpha_start: from,
                alpha_end: to,
                alpha_step: step,
                alpha_fit: (fit[0], fit[1]),
                cd_par,
            };
            let sw = crate::aero::sweep(mesh, &settings).map_err(|e| e.to_string())?;
            let io = |e: std::io::Error| format!("cannot write to {}: {e}", out.display());
            std::fs::create_dir_all(&out).map_err(io)?;
            let (csv, svg) = (out.join("sweep.csv"), out.join("sweep.svg"));
            sw.write_csv(&csv).map_err(io)?;
            sw.write_svg(&svg).map_err(io)?;
            out!("{}", sw.summary(&name));
            out!("wrote {}\nwrote {}\n", csv.display(), svg.display());
            Ok(0)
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
            let l = load_with(&file, &results_options(&results)?, color)?;
            let sol = match solution {
                Some(p) => crate::report::read_solution(&p)?,
                None => {
                    let mut opts = SolveOptions::default();
                    opts.settings.print_level = crate::solve::PrintLevel::Silent;
                    driver::solve_model(&l.model, &opts)
                        .map_err(|e| e.to_string())?
                        .file
                }
            };
            let report =
                crate::api::simulate(&l.model, &sol, rtol, stiff).map_err(|e| e.to_string())?;
            out!("{}", report.render());
            if let Some(dir) = out {
                let written = report
                    .write(&dir)
                    .map_err(|e| format!("cannot write to {}: {e}", dir.display()))?;
                for w in written {
                    out!(
                        "wrote {}
",
                        w.display()
                    );
                }
            }
            Ok(0)
        }
        Command::Graph { file, energy, out } => graph_command(&file, energy, &out, color),
    }
}

/// `mdl graph`: the listing of every lowered graph, its drawings and (with
/// `--energy`) the energy bookkeeping at 20 random points.
fn graph_command(file: &Path, energy: bool, out_dir: &Path, color: bool) -> Result<i32, String> {
    let l = load(file, color)?;
    if l.model.graphs.is_empty() {
        return Err(format!("{} has no graph", file.display()));
    }
    std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let mut worst = 0.0f64;
    for g in &l.model.graphs {
        let Some(ptms) = &g.ptms else { continue };
        out!("{}", crate::ptms::listing::listing(&l.model, g, ptms));
        for (ext, text) in [
            ("dot", crate::ptms::dot::to_dot(ptms, &g.name)),
            ("svg", crate::ptms::dot::to_svg(ptms, &g.name)),
        ] {
            let path = out_dir.join(format!("{}.{ext}", g.name));
            crate::report::write_atomic(&path, text.as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            out!("wrote {}\n", path.display());
        }
        if energy {
            let checks = crate::ptms::listing::energy_check(&l.model, g.phase, ptms, 20, 1)
                .map_err(|e| e.to_string())?;
            let rel = checks.iter().map(|b| b.relative()).fold(0.0, f64::max);
            worst = worst.max(rel);
            out!(
                "energy bookkeeping of `{}` at {} random points: largest relative residual {rel:.3e}\n",
                g.name,
                checks.len()
            );
        }
    }
    Ok(if energy && worst > 1e-9 { 1 } else { 0 })
}
