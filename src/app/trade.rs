//! `mdl trade` and `mdl gather`: a design study of many solves of one model,
//! over a grid (full factorial) or a Latin hypercube of parameter values and
//! design bounds, on every core of a machine or as the shards of a cluster's
//! job array.
//!
//! The rules that make a case's result independent of where it ran:
//!
//! - The cases are numbered by the plan alone (factorial: the first `--set`
//!   varies slowest, the last fastest; LHS: the sample order of the seed).
//! - Cases form *chains*: factorial, the cases that differ only in the last
//!   `--set`, in its order; LHS, a nearest-neighbour path through the samples
//!   (scaled to the unit cube, from sample 0) cut into chains of ⌈√N⌉. The
//!   first case of a chain starts cold (the model's guess); every other case
//!   warm-starts from the solution of the case before it in its chain when
//!   that one succeeded (an exact restart on the same grid, with its
//!   multipliers: the SQP's strength), else cold. A warm start that does not
//!   succeed is solved again cold.
//! - A chain is solved in order by one thread; chains are the unit of
//!   parallel work and of sharding (`--shard i/N` runs the chains `c` with
//!   `c mod N = i`). Every solve runs on one thread.
//! - A warm start always reads its predecessor's `solution.json` back from
//!   disk, in a fresh run as after `--resume`, so both start from the same
//!   numbers.
//!
//! Each case is written as a whole to `OUT/cases/NNNN/` (`case.json`, the
//! case's record, with the solve's result folder); `OUT/study.json` is the
//! plan. The table (`cases.csv`, `cases.md`) and plots are made from these
//! files only, by [`gather`], so a single run and gathered shards give the
//! same table.

use super::AppError;
use crate::driver::{self, SolveOptions};
use crate::ir::{Model, SettingValue};
use crate::ocp::transcribe::GridOverride;
use crate::results::{read_init, read_solution, write_atomic, write_synced, ResultDir};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What one `--set` addresses.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A parameter, by name.
    Param(String),
    /// The lower bound of these design variables (a scalar, or every
    /// element of a vector design).
    Lower(Vec<usize>),
    /// The upper bound of these design variables.
    Upper(Vec<usize>),
}

/// The values one `--set` takes.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Listed values (`a:b:n`, `v1,v2,…` or one value).
    List(Vec<f64>),
    /// A range for a Latin hypercube (`a:b`).
    Range(f64, f64),
}

/// One swept input: `--set NAME=SPEC`.
#[derive(Clone, Debug)]
pub struct Axis {
    /// As written (`theta_mot_max`, `A_hx.upper`).
    pub name: String,
    pub target: Target,
    pub values: Values,
}

/// Parses `NAME=SPEC`: SPEC is `a:b:n` (n evenly spaced values from a to b),
/// `a:b` (a range, for `--lhs`), `v1,v2,…` or one value; SI units.
pub fn parse_axis(model: &Model, arg: &str) -> Result<Axis, AppError> {
    let bad = |why: &str| AppError::Trade(format!("--set {arg}: {why}"));
    let (name, spec) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=a:b:n, NAME=a:b, NAME=v1,v2,… or NAME=v"))?;
    let (name, spec) = (name.trim(), spec.trim());
    let target = resolve(model, name).map_err(|why| bad(&why))?;
    let num = |s: &str| -> Result<f64, AppError> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(&format!("`{}` is not a finite number", s.trim())))
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let values = match parts.as_slice() {
        [a, b, n] => {
            let (a, b) = (num(a)?, num(b)?);
            let n: usize = n
                .trim()
                .parse()
                .ok()
                .filter(|n| (1..=100_000).contains(n))
                .ok_or_else(|| {
                    bad("the number of points must be a whole number from 1 to 100000")
                })?;
            Values::List(linspace(a, b, n))
        }
        [a, b] => Values::Range(num(a)?, num(b)?),
        [v] => Values::List(v.split(',').map(num).collect::<Result<_, _>>()?),
        _ => return Err(bad("expected a:b:n, a:b, v1,v2,… or v")),
    };
    Ok(Axis {
        name: name.to_string(),
        target,
        values,
    })
}

/// `n` evenly spaced values from `a` to `b`, both included (`a` for n = 1).
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![a];
    }
    (0..n)
        .map(|k| {
            if k == n - 1 {
                b
            } else {
                a + (b - a) * k as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// A parameter by name, or `DESIGN.lower` / `DESIGN.upper` for a scalar
/// design variable or every element of a vector one.
fn resolve(model: &Model, name: &str) -> Result<Target, String> {
    if model.params.iter().any(|p| p.name == name) {
        return Ok(Target::Param(name.to_string()));
    }
    if let Some((design, bound)) = name.rsplit_once('.') {
        let idx: Vec<usize> = model
            .designs
            .iter()
            .enumerate()
            .filter(|(_, d)| d.name == design || (d.index.is_some() && d.group == design))
            .map(|(i, _)| i)
            .collect();
        if !idx.is_empty() {
            return match bound {
                "lower" => Ok(Target::Lower(idx)),
                "upper" => Ok(Target::Upper(idx)),
                _ => Err(format!(
                    "`{design}` is a design variable: address its bounds as `{design}.lower` or `{design}.upper`"
                )),
            };
        }
    }
    if model
        .designs
        .iter()
        .any(|d| d.name == name || (d.index.is_some() && d.group == name))
    {
        return Err(format!(
            "`{name}` is a design variable, which the optimiser sets; sweep its bounds as `{name}.lower` or `{name}.upper`"
        ));
    }
    let params: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
    let mut groups: Vec<&str> = model.designs.iter().map(|d| d.group.as_str()).collect();
    groups.dedup();
    Err(format!(
        "no parameter or design bound `{name}`; parameters: {}; design bounds: DESIGN.lower or DESIGN.upper of {} (a `const` cannot be set: declare it a `param`)",
        if params.is_empty() { "none".into() } else { params.join(", ") },
        if groups.is_empty() { "none".into() } else { groups.join(", ") }
    ))
}

/// How the cases are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampling {
    /// Every combination of the listed values.
    Factorial,
    /// A Latin hypercube of `n` samples over the ranges, from `seed`.
    Lhs { n: usize, seed: u64 },
}

/// The plan of a study, written to `OUT/study.json`: what a shard, a
/// resumed run and `mdl gather` must agree on.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    /// The model file, as given.
    pub model: String,
    /// The swept inputs, as written.
    pub inputs: Vec<String>,
    /// `factorial` or `lhs N seed S`.
    pub sampling: String,
    /// Starts per case (1: no multi-start).
    pub starts: usize,
    /// The seed of the perturbed starts.
    pub seed: u64,
    /// Whether cases warm-start along their chains.
    pub warm: bool,
    /// The grid and solver settings every case is solved with.
    pub segments: Option<usize>,
    pub solver: Vec<String>,
    /// The input values of every case.
    pub cases: Vec<Vec<f64>>,
    /// The chains (case numbers in solve order).
    pub chains: Vec<Vec<usize>>,
}

/// What to build a plan from.
pub struct PlanRequest<'a> {
    pub model_path: &'a Path,
    pub axes: &'a [Axis],
    pub sampling: Sampling,
    pub starts: usize,
    pub seed: u64,
    pub warm: bool,
    pub segments: Option<usize>,
    pub solver: &'a [String],
}

/// Draws the cases and chains of a study.
pub fn plan(req: &PlanRequest) -> Result<Plan, AppError> {
    let axes = req.axes;
    if axes.is_empty() {
        return Err(AppError::Trade(
            "a study needs at least one --set NAME=SPEC".into(),
        ));
    }
    if req.starts == 0 {
        return Err(AppError::Trade("--starts must be at least 1".into()));
    }
    let (cases, chains, sampling) = match req.sampling {
        Sampling::Factorial => {
            let mut lists = vec![];
            for a in axes {
                match &a.values {
                    Values::List(v) => lists.push(v.clone()),
                    Values::Range(..) => {
                        return Err(AppError::Trade(format!(
                            "--set {}: a range a:b needs --lhs N; give a:b:n for a grid",
                            a.name
                        )))
                    }
                }
            }
            let cases = factorial(&lists);
            let last = lists.last().map_or(1, Vec::len).max(1);
            let chains: Vec<Vec<usize>> = (0..cases.len())
                .collect::<Vec<_>>()
                .chunks(last)
                .map(<[usize]>::to_vec)
                .collect();
            (cases, chains, "factorial".to_string())
        }
        Sampling::Lhs { n, seed } => {
            if n == 0 {
                return Err(AppError::Trade("--lhs must be at least 1".into()));
            }
            let mut ranges = vec![];
            for a in axes {
                ranges.push(match &a.values {
                    Values::Range(lo, hi) => (*lo, *hi),
                    Values::List(v) if v.len() == 1 => (v[0], v[0]),
                    Values::List(_) => {
                        return Err(AppError::Trade(format!(
                            "--set {}: with --lhs give a range a:b (or one fixed value)",
                            a.name
                        )))
                    }
                });
            }
            let unit = latin_hypercube(n, ranges.len(), seed);
            let cases: Vec<Vec<f64>> = unit
                .iter()
                .map(|u| {
                    u.iter()
                        .zip(&ranges)
                        .map(|(&t, &(lo, hi))| lo + (hi - lo) * t)
                        .collect()
                })
                .collect();
            let path = nearest_neighbour_path(&unit);
            let len = (n as f64).sqrt().ceil() as usize;
            let chains = path.chunks(len.max(1)).map(<[usize]>::to_vec).collect();
            (cases, chains, format!("lhs {n} seed {seed}"))
        }
    };
    Ok(Plan {
        model: req.model_path.display().to_string(),
        inputs: axes.iter().map(|a| a.name.clone()).collect(),
        sampling,
        starts: req.starts,
        seed: req.seed,
        warm: req.warm,
        segments: req.segments,
        solver: req.solver.to_vec(),
        cases,
        chains,
    })
}

/// Every combination, the first list varying slowest.
fn factorial(lists: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut cases = vec![vec![]];
    for list in lists {
        let mut next = Vec::with_capacity(cases.len() * list.len());
        for c in &cases {
            for &v in list {
                let mut c = c.clone();
                c.push(v);
                next.push(c);
            }
        }
        cases = next;
    }
    cases
}

/// SplitMix64 (Steele, Lea & Flood 2014): small, deterministic, seedable.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// `n` points of the unit cube in `d` dimensions, one in each of the `n`
/// strata of every dimension (McKay, Beckman & Conover 1979), each at a
/// uniform position inside its stratum.
fn latin_hypercube(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix(seed);
    let mut pts = vec![vec![0.0; d]; n];
    for j in 0..d {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            perm.swap(i, rng.below(i + 1));
        }
        for (i, p) in pts.iter_mut().enumerate() {
            p[j] = (perm[i] as f64 + rng.next_f64()) / n as f64;
        }
    }
    pts
}

/// A path through every point from point 0, each step to the nearest point
/// not yet visited (the lower index on a tie).
fn nearest_neighbour_path(pts: &[Vec<f64>]) -> Vec<usize> {
    let n = pts.len();
    let mut seen = vec![false; n];
    let mut path = Vec::with_capacity(n);
    let mut at = 0;
    for _ in 0..n {
        seen[at] = true;
        path.push(at);
        let d2 = |j: usize| -> f64 {
            pts[at]
                .iter()
                .zip(&pts[j])
                .map(|(a, b)| (a - b) * (a - b))
                .sum()
        };
        let next = (0..n)
            .filter(|&j| !seen[j])
            .min_by(|&a, &b| d2(a).total_cmp(&d2(b)).then(a.cmp(&b)));
        match next {
            Some(j) => at = j,
            None => break,
        }
    }
    path
}

/// `i/N`: the i-th (from 0) of N shards.
pub fn parse_shard(s: &str) -> Result<(usize, usize), AppError> {
    let bad = || {
        AppError::Trade(format!(
            "--shard {s}: expected i/N with 0 <= i < N (e.g. 0/4 .. 3/4, as $SLURM_ARRAY_TASK_ID/N)"
        ))
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// One start of a case.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StartRecord {
    /// `cold`, `warm from NNNN`, `cold after a failed warm start` or
    /// `perturbed K`.
    pub start: String,
    pub status: String,
    pub success: bool,
    pub objective: Option<f64>,
    pub iterations: usize,
}

/// A solved case: `OUT/cases/NNNN/case.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct CaseRecord {
    pub index: usize,
    pub inputs: Vec<f64>,
    /// The status of the start kept, or `Error` when the case could not be
    /// solved at all (`message` says why).
    pub status: String,
    pub success: bool,
    pub message: Option<String>,
    pub objective: Option<f64>,
    /// Iterations of the start kept.
    pub iterations: usize,
    /// Iterations of every solve of the case (failed warm starts and other
    /// starts included).
    pub total_iterations: usize,
    /// How the start kept began (see [`StartRecord::start`]).
    pub start: String,
    /// The case it warm-started from, if it did.
    pub warm_from: Option<usize>,
    pub starts: Vec<StartRecord>,
    /// Wall time of the case's solves, seconds (a measurement: the one
    /// column that differs between runs).
    pub time_s: f64,
}

/// How to run a study.
pub struct TradeOptions<'a> {
    pub out: &'a Path,
    /// `(i, N)`: run only shard i of N.
    pub shard: Option<(usize, usize)>,
    /// Keep cases already written.
    pub resume: bool,
    /// Cases solved at once (each on one thread).
    pub jobs: usize,
    /// Settings parsed from `plan.solver`.
    pub overrides: Vec<(String, SettingValue)>,
}

/// What a study run did.
pub struct TradeOutcome {
    /// The records of the cases of this run (solved or kept), by case number.
    pub cases: Vec<CaseRecord>,
    /// How many were kept from an earlier run (`--resume`).
    pub kept: usize,
}

/// The folder of case `k`.
pub fn case_dir(out: &Path, k: usize) -> PathBuf {
    out.join("cases").join(format!("{k:04}"))
}

/// Writes `OUT/study.json`, or checks that the one there is this plan.
pub fn write_plan(out: &Path, plan: &Plan) -> Result<(), AppError> {
    let json = serde_json::to_string_pretty(plan).map_err(|e| AppError::Trade(e.to_string()))?;
    let path = out.join("study.json");
    if let Ok(old) = std::fs::read_to_string(&path) {
        if old != json {
            return Err(AppError::Trade(format!(
                "{} holds another study (its study.json differs: model, --set, sampling, starts or settings); give another --out",
                out.display()
            )));
        }
        return Ok(());
    }
    write_atomic(&path, json.as_bytes()).map_err(|source| AppError::WriteFile { path, source })
}

/// Reads `OUT/study.json`.
pub fn read_plan(out: &Path) -> Result<Plan, AppError> {
    let path = out.join("study.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        AppError::Trade(format!(
            "cannot read {}: {e} (is {} the --out of `mdl trade`?)",
            path.display(),
            out.display()
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| AppError::Trade(format!("{} is not a study plan: {e}", path.display())))
}

/// The record of a finished case in `dir`, if it is one of these inputs.
fn finished(dir: &Path, k: usize, inputs: &[f64]) -> Option<CaseRecord> {
    let text = std::fs::read_to_string(dir.join("case.json")).ok()?;
    let rec: CaseRecord = serde_json::from_str(&text).ok()?;
    let same = rec.index == k
        && rec.inputs.len() == inputs.len()
        && rec
            .inputs
            .iter()
            .zip(inputs)
            .all(|(a, b)| (a - b).abs() <= 1e-12 * (1.0 + b.abs()));
    (same && (!rec.success || dir.join("solution.json").is_file())).then_some(rec)
}

/// Everything a case needs that every case shares.
struct Shared<'a> {
    model: &'a Model,
    statics: &'a crate::aero::Statics,
    axes: &'a [Axis],
    plan: &'a Plan,
    opts: &'a TradeOptions<'a>,
}

/// Runs the study's cases (all, or one shard's) and returns their records.
/// Each case is written to [`case_dir`] as a whole before the next of its
/// chain starts; `report(record)` is called as each finishes. A case that
/// fails is recorded with its status and does not stop the study.
pub fn run_trade(
    model: &Model,
    statics: &crate::aero::Statics,
    axes: &[Axis],
    plan: &Plan,
    opts: &TradeOptions,
    report: &(dyn Fn(&CaseRecord, bool) + Sync),
) -> Result<TradeOutcome, AppError> {
    write_plan(opts.out, plan)?;
    let chains: Vec<&Vec<usize>> = plan
        .chains
        .iter()
        .enumerate()
        .filter(|(c, _)| opts.shard.is_none_or(|(i, n)| c % n == i))
        .map(|(_, ch)| ch)
        .collect();
    let shared = Shared {
        model,
        statics,
        axes,
        plan,
        opts,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| AppError::Trade(format!("cannot start {} threads: {e}", opts.jobs)))?;
    let results: Vec<Result<Vec<(CaseRecord, bool)>, AppError>> = pool.install(|| {
        use rayon::prelude::*;
        chains
            .par_iter()
            .map(|chain| {
                crate::solve::set_single_threaded(true);
                run_chain(&shared, chain, report)
            })
            .collect()
    });
    let mut cases = vec![];
    let mut kept = 0;
    for r in results {
        for (rec, was_kept) in r? {
            kept += usize::from(was_kept);
            cases.push(rec);
        }
    }
    cases.sort_by_key(|c| c.index);
    Ok(TradeOutcome { cases, kept })
}

/// Solves one chain in order; a case kept by `--resume` is not solved again.
fn run_chain(
    s: &Shared,
    chain: &[usize],
    report: &(dyn Fn(&CaseRecord, bool) + Sync),
) -> Result<Vec<(CaseRecord, bool)>, AppError> {
    let mut done: Vec<(CaseRecord, bool)> = vec![];
    for &k in chain {
        let dir = case_dir(s.opts.out, k);
        let inputs = &s.plan.cases[k];
        if s.opts.resume {
            if let Some(rec) = finished(&dir, k, inputs) {
                report(&rec, true);
                done.push((rec, true));
                continue;
            }
        }
        let warm_from = match done.last() {
            Some((prev, _)) if s.plan.warm && prev.success => Some(prev.index),
            _ => None,
        };
        let rec = solve_case(s, k, warm_from)?;
        report(&rec, false);
        done.push((rec, false));
    }
    Ok(done)
}

/// A case's model: the plan's values set.
fn case_model(s: &Shared, inputs: &[f64]) -> Result<Model, AppError> {
    let mut m = s.model.clone();
    for (a, &v) in s.axes.iter().zip(inputs) {
        match &a.target {
            Target::Param(name) => super::set_param(&mut m, name, v)?,
            Target::Lower(idx) => idx.iter().for_each(|&i| m.designs[i].bounds.lower = v),
            Target::Upper(idx) => idx.iter().for_each(|&i| m.designs[i].bounds.upper = v),
        }
    }
    if let Some(d) = m.designs.iter().find(|d| d.bounds.lower > d.bounds.upper) {
        return Err(AppError::Trade(format!(
            "design `{}`: lower bound {} above upper bound {}",
            d.name, d.bounds.lower, d.bounds.upper
        )));
    }
    Ok(m)
}

/// The model with its design variables' initial values moved at random by
/// up to a quarter of their range (a tenth of the value where a bound is
/// infinite), inside the bounds: start `start` of case `k`.
fn perturbed(model: &Model, seed: u64, k: usize, start: usize) -> Model {
    let mut m = model.clone();
    let mut rng = SplitMix(seed ^ ((k as u64) << 20) ^ start as u64);
    for d in &mut m.designs {
        let u = 2.0 * rng.next_f64() - 1.0;
        let (lo, hi) = (d.bounds.lower, d.bounds.upper);
        let v = if lo.is_finite() && hi.is_finite() {
            d.init + 0.25 * (hi - lo) * u
        } else {
            d.init * (1.0 + 0.1 * u)
        };
        d.init = v.clamp(lo.min(hi), hi.max(lo));
    }
    m
}

/// One solve of a case's model; `Err` text when it could not start.
fn solve_once(
    s: &Shared,
    model: &Model,
    init: Vec<crate::results::SolutionFile>,
) -> Result<driver::SolveOutcome, String> {
    let mut opts = SolveOptions {
        grid: GridOverride {
            segments: s.plan.segments,
            ..GridOverride::default()
        },
        overrides: s.opts.overrides.clone(),
        init,
        statics: Some(s.statics.clone()),
        threads: Some(1),
        ..SolveOptions::default()
    };
    opts.settings.print_level = crate::solve::PrintLevel::Silent;
    driver::solve_model(model, &opts).map_err(|e| e.to_string())
}

fn start_record(start: String, o: &Result<driver::SolveOutcome, String>) -> StartRecord {
    match o {
        Ok(o) => StartRecord {
            start,
            status: format!("{:?}", o.solution.status),
            success: o.solution.status.is_success(),
            objective: Some(o.file.objective).filter(|x| x.is_finite()),
            iterations: o.file.iterations,
        },
        Err(_) => StartRecord {
            start,
            status: "Error".into(),
            success: false,
            objective: None,
            iterations: 0,
        },
    }
}

/// Solves case `k` (from `warm_from`'s solution when given) and writes its
/// folder as a whole.
fn solve_case(s: &Shared, k: usize, warm_from: Option<usize>) -> Result<CaseRecord, AppError> {
    let t = Instant::now();
    let inputs = s.plan.cases[k].clone();
    let dir = case_dir(s.opts.out, k);
    let model = match case_model(s, &inputs) {
        Ok(m) => m,
        Err(e) => return write_error_case(&dir, k, inputs, e.to_string(), t),
    };
    let mut starts: Vec<StartRecord> = vec![];
    let mut outcomes: Vec<Result<driver::SolveOutcome, String>> = vec![];
    let mut first = None;
    if let Some(w) = warm_from {
        let path = case_dir(s.opts.out, w).join("solution.json");
        match read_init(&path) {
            Ok(file) => {
                let o = solve_once(s, &model, vec![file]);
                starts.push(start_record(format!("warm from {w:04}"), &o));
                let ok = starts[0].success;
                outcomes.push(o);
                if ok {
                    first = Some(0);
                }
            }
            Err(e) => {
                starts.push(StartRecord {
                    start: format!("warm from {w:04}"),
                    status: format!("Error: {e}"),
                    success: false,
                    objective: None,
                    iterations: 0,
                });
                outcomes.push(Err(e.to_string()));
            }
        }
    }
    if first.is_none() {
        let o = solve_once(s, &model, vec![]);
        let label = if warm_from.is_some() {
            "cold after a failed warm start"
        } else {
            "cold"
        };
        starts.push(start_record(label.into(), &o));
        outcomes.push(o);
        first = Some(outcomes.len() - 1);
    }
    for st in 1..s.plan.starts {
        let m = perturbed(&model, s.plan.seed, k, st);
        let o = solve_once(s, &m, vec![]);
        starts.push(start_record(format!("perturbed {st}"), &o));
        outcomes.push(o);
    }
    // The best successful start (lowest objective in the NLP's sense), else
    // the first start solved; ties keep the earlier start.
    let maximize = model.objective.as_ref().is_some_and(|o| o.maximize);
    let mut best = first.unwrap_or(0);
    for (i, st) in starts.iter().enumerate() {
        let better = |a: f64, b: f64| if maximize { a > b } else { a < b };
        let cur = &starts[best];
        let wins = st.success
            && (!cur.success
                || matches!((st.objective, cur.objective), (Some(a), Some(b)) if better(a, b)));
        if wins {
            best = i;
        }
    }
    let total_iterations = starts.iter().map(|s| s.iterations).sum();
    let kept = starts[best].clone();
    let outcome = outcomes.swap_remove(best);
    let warm_used = kept.start.starts_with("warm");
    let mut rec = CaseRecord {
        index: k,
        inputs,
        status: kept.status.clone(),
        success: kept.success,
        message: None,
        objective: kept.objective,
        iterations: kept.iterations,
        total_iterations,
        start: kept.start.clone(),
        warm_from: warm_from.filter(|_| warm_used),
        starts,
        time_s: 0.0,
    };
    match outcome {
        Ok(o) => {
            rec.message = o.file.message.clone();
            rec.time_s = t.elapsed().as_secs_f64();
            let rd = ResultDir::prepare(&dir)?;
            write_record(&rd, &rec)?;
            crate::report::write_results_into(rd, &o.file).map_err(|source| {
                AppError::WriteResults {
                    dir: dir.clone(),
                    source,
                }
            })?;
            Ok(rec)
        }
        Err(why) => {
            rec.message = Some(why);
            rec.time_s = t.elapsed().as_secs_f64();
            let rd = ResultDir::prepare(&dir)?;
            let p = write_record(&rd, &rec)?;
            rd.commit(&[p])
                .map_err(|source| AppError::WriteResults { dir, source })?;
            Ok(rec)
        }
    }
}

/// A case whose model could not be made (recorded, not fatal).
fn write_error_case(
    dir: &Path,
    k: usize,
    inputs: Vec<f64>,
    why: String,
    t: Instant,
) -> Result<CaseRecord, AppError> {
    let rec = CaseRecord {
        index: k,
        inputs,
        status: "Error".into(),
        success: false,
        message: Some(why),
        objective: None,
        iterations: 0,
        total_iterations: 0,
        start: "none".into(),
        warm_from: None,
        starts: vec![],
        time_s: t.elapsed().as_secs_f64(),
    };
    let rd = ResultDir::prepare(dir)?;
    let p = write_record(&rd, &rec)?;
    rd.commit(&[p]).map_err(|source| AppError::WriteResults {
        dir: dir.to_path_buf(),
        source,
    })?;
    Ok(rec)
}

/// Writes `case.json` into the staging folder of `rd`.
fn write_record(rd: &ResultDir, rec: &CaseRecord) -> Result<PathBuf, AppError> {
    let json = serde_json::to_string_pretty(rec).map_err(|e| AppError::Trade(e.to_string()))?;
    let p = rd.path().join("case.json");
    write_synced(&p, json.as_bytes()).map_err(|source| AppError::WriteResults {
        dir: rd.target().to_path_buf(),
        source,
    })?;
    Ok(p)
}

/// The table of a study, made from its folder.
pub struct Table {
    pub plan: Plan,
    /// One per case of the plan; `None` where the case is not written yet.
    pub cases: Vec<Option<CaseRecord>>,
    /// Each case's design values (model order), from its solution.json.
    pub designs: Vec<Vec<f64>>,
    /// The design variables' names (from the first solution read).
    pub design_names: Vec<String>,
}

impl Table {
    /// The cases not written yet.
    pub fn missing(&self) -> Vec<usize> {
        (0..self.cases.len())
            .filter(|&k| self.cases[k].is_none())
            .collect()
    }

    /// The column names of the CSV.
    pub fn columns(&self) -> Vec<String> {
        let mut c = vec!["case".to_string()];
        c.extend(self.plan.inputs.iter().cloned());
        for x in [
            "status",
            "objective",
            "iterations",
            "total_iterations",
            "start",
            "warm_from",
        ] {
            c.push(x.into());
        }
        c.extend(self.design_names.iter().cloned());
        c.push("time_s".into());
        c
    }

    /// The value of column `name` of case `k` as a number, if it is one.
    pub fn number(&self, k: usize, name: &str) -> Option<f64> {
        let rec = self.cases[k].as_ref()?;
        if name == "objective" {
            return rec.objective;
        }
        if let Some(i) = self.plan.inputs.iter().position(|n| n == name) {
            return Some(self.plan.cases[k][i]);
        }
        let i = self.design_names.iter().position(|n| n == name)?;
        self.designs[k].get(i).copied()
    }

    /// `cases.csv`: one row per case (values in SI, shortest round-trip
    /// form, so equal files mean equal bits).
    pub fn csv(&self) -> String {
        let mut out = self.columns().join(",");
        out.push('\n');
        for (k, rec) in self.cases.iter().enumerate() {
            let mut row = vec![format!("{k}")];
            row.extend(self.plan.cases[k].iter().map(|v| format!("{v}")));
            match rec {
                Some(r) => {
                    row.push(r.status.clone());
                    row.push(r.objective.map(|v| format!("{v}")).unwrap_or_default());
                    row.push(format!("{}", r.iterations));
                    row.push(format!("{}", r.total_iterations));
                    row.push(r.start.clone());
                    row.push(r.warm_from.map(|w| format!("{w}")).unwrap_or_default());
                    for i in 0..self.design_names.len() {
                        row.push(
                            self.designs[k]
                                .get(i)
                                .map(|v| format!("{v}"))
                                .unwrap_or_default(),
                        );
                    }
                    row.push(format!("{}", r.time_s));
                }
                None => {
                    row.push("missing".into());
                    row.extend(std::iter::repeat_n(
                        String::new(),
                        5 + self.design_names.len() + 1,
                    ));
                }
            }
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }

    /// The statistics of the warm starts.
    pub fn warm_summary(&self) -> WarmSummary {
        let mut w = WarmSummary::default();
        for r in self.cases.iter().flatten() {
            let Some(first) = r.starts.first() else {
                continue;
            };
            if first.start.starts_with("warm") {
                if first.success {
                    w.warm += 1;
                    w.warm_iterations += first.iterations;
                } else {
                    w.warm_failed += 1;
                }
            } else if first.success {
                w.cold += 1;
                w.cold_iterations += first.iterations;
            }
        }
        w
    }

    /// `cases.md`: the counts by status, the warm starts, and one row per
    /// case (inputs, status, objective, iterations, start, time).
    pub fn markdown(&self, plots: &[String]) -> String {
        let mut s = format!(
            "# Design study of {}\n\n{} cases ({}), {} start{} each; inputs in SI units.\n\n",
            self.plan.model,
            self.plan.cases.len(),
            self.plan.sampling,
            self.plan.starts,
            if self.plan.starts == 1 { "" } else { "s" }
        );
        let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
        for r in &self.cases {
            *counts
                .entry(r.as_ref().map_or("missing", |r| r.status.as_str()))
                .or_default() += 1;
        }
        let c: Vec<String> = counts.iter().map(|(k, v)| format!("{v} {k}")).collect();
        s.push_str(&format!("Statuses: {}.\n\n", c.join(", ")));
        s.push_str(&self.warm_summary().sentence());
        s.push_str("\n\n");
        for p in plots {
            s.push_str(&format!("![{p}]({p})\n\n"));
        }
        let mut head = vec!["case".to_string()];
        head.extend(self.plan.inputs.iter().cloned());
        head.extend(
            ["status", "objective", "iterations", "start", "time [s]"]
                .iter()
                .map(|x| x.to_string()),
        );
        s.push_str(&format!("| {} |\n", head.join(" | ")));
        s.push_str(&format!("|{}\n", "---|".repeat(head.len())));
        for (k, rec) in self.cases.iter().enumerate() {
            let mut row = vec![format!("{k}")];
            row.extend(self.plan.cases[k].iter().map(|v| format!("{v:.6}")));
            match rec {
                Some(r) => {
                    row.push(r.status.clone());
                    row.push(r.objective.map(|v| format!("{v:.6}")).unwrap_or_default());
                    row.push(format!("{}", r.iterations));
                    row.push(r.start.clone());
                    row.push(format!("{:.2}", r.time_s));
                }
                None => row.extend(["missing", "", "", "", ""].map(String::from)),
            }
            s.push_str(&format!("| {} |\n", row.join(" | ")));
        }
        s
    }
}

/// Iterations of the first starts: warm-started cases against cold ones.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WarmSummary {
    pub warm: usize,
    pub warm_iterations: usize,
    /// Warm starts that did not succeed (solved again cold).
    pub warm_failed: usize,
    pub cold: usize,
    pub cold_iterations: usize,
}

impl WarmSummary {
    /// The iterations the warm starts saved, estimated as what they would
    /// have taken at the cold starts' mean, less what they took.
    pub fn saved(&self) -> Option<f64> {
        (self.warm > 0 && self.cold > 0).then(|| {
            self.warm as f64 * self.cold_iterations as f64 / self.cold as f64
                - self.warm_iterations as f64
        })
    }

    pub fn sentence(&self) -> String {
        let mean = |it: usize, n: usize| it as f64 / n.max(1) as f64;
        let mut s = format!(
            "Warm starts: {} cases, {:.1} iterations on average; cold starts: {} cases, {:.1} on average",
            self.warm,
            mean(self.warm_iterations, self.warm),
            self.cold,
            mean(self.cold_iterations, self.cold)
        );
        if let Some(saved) = self.saved() {
            s.push_str(&format!(
                "; the warm starts saved about {saved:.0} iterations ({:.0} %)",
                100.0 * saved / (saved + self.warm_iterations as f64).max(1.0)
            ));
        }
        if self.warm_failed > 0 {
            s.push_str(&format!(
                "; {} warm start{} failed and {} solved again cold",
                self.warm_failed,
                if self.warm_failed == 1 { "" } else { "s" },
                if self.warm_failed == 1 { "was" } else { "were" }
            ));
        }
        s.push('.');
        s
    }
}

/// Reads the plan and every case written in `out`.
pub fn read_table(out: &Path) -> Result<Table, AppError> {
    let plan = read_plan(out)?;
    let mut cases = vec![];
    let mut designs = vec![];
    let mut design_names: Vec<String> = vec![];
    for (k, inputs) in plan.cases.iter().enumerate() {
        let dir = case_dir(out, k);
        let rec = finished(&dir, k, inputs);
        let mut d = vec![];
        if rec.is_some() {
            if let Ok(sol) = read_solution(&dir.join("solution.json")) {
                if design_names.is_empty() {
                    design_names = sol.design.keys().cloned().collect();
                }
                d = design_names
                    .iter()
                    .map(|n| sol.design.get(n).copied().unwrap_or(f64::NAN))
                    .collect();
            }
        }
        cases.push(rec);
        designs.push(d);
    }
    Ok(Table {
        plan,
        cases,
        designs,
        design_names,
    })
}

/// The non-dominated cases of two columns, each minimised (a `max:` prefix
/// maximises it): the Pareto front, sorted by the first.
pub fn pareto(table: &Table, x: &str, y: &str) -> Vec<(usize, f64, f64)> {
    let (sx, nx) = sense(x);
    let (sy, ny) = sense(y);
    let pts: Vec<(usize, f64, f64)> = (0..table.cases.len())
        .filter(|&k| table.cases[k].as_ref().is_some_and(|r| r.success))
        .filter_map(|k| Some((k, table.number(k, nx)?, table.number(k, ny)?)))
        .filter(|p| p.1.is_finite() && p.2.is_finite())
        .collect();
    let mut front: Vec<(usize, f64, f64)> = pts
        .iter()
        .filter(|p| {
            !pts.iter().any(|q| {
                let (a, b) = (sx * q.1, sy * q.2);
                let (c, d) = (sx * p.1, sy * p.2);
                a <= c && b <= d && (a < c || b < d)
            })
        })
        .copied()
        .collect();
    front.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    front
}

/// `max:NAME` → (-1, NAME); `NAME` → (1, NAME).
fn sense(s: &str) -> (f64, &str) {
    match s.strip_prefix("max:") {
        Some(n) => (-1.0, n),
        None => (1.0, s),
    }
}

/// Writes `cases.csv`, `cases.md` and the plots (`objective_vs_INPUT.svg`
/// for each input; `pareto.svg` for the two columns of `pareto`) into `out`
/// from what is on disk; returns the table and the files written.
pub fn gather(
    out: &Path,
    pareto_of: Option<(&str, &str)>,
) -> Result<(Table, Vec<PathBuf>), AppError> {
    let table = read_table(out)?;
    if let Some((x, y)) = pareto_of {
        let cols = table.columns();
        for c in [x, y] {
            let name = sense(c).1;
            if name != "objective" && !cols.iter().any(|k| k == name) {
                return Err(AppError::Trade(format!(
                    "--pareto: no column `{name}`; numeric columns: objective, {}, {}",
                    table.plan.inputs.join(", "),
                    table.design_names.join(", ")
                )));
            }
        }
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| AppError::WriteFile { path, source }
    };
    let mut written = vec![];
    let mut plots = vec![];
    for (i, name) in table.plan.inputs.iter().enumerate() {
        let svg = objective_plot(&table, i);
        let file = format!("objective_vs_{}.svg", file_name(name));
        let p = out.join(&file);
        write_atomic(&p, svg.as_bytes()).map_err(io(&p))?;
        written.push(p);
        plots.push(file);
    }
    if let Some((x, y)) = pareto_of {
        let front = pareto(&table, x, y);
        let all: Vec<(f64, f64)> = (0..table.cases.len())
            .filter(|&k| table.cases[k].as_ref().is_some_and(|r| r.success))
            .filter_map(|k| Some((table.number(k, sense(x).1)?, table.number(k, sense(y).1)?)))
            .collect();
        let f: Vec<(f64, f64)> = front.iter().map(|p| (p.1, p.2)).collect();
        let svg = crate::report::trade::pareto_plot(sense(x).1, sense(y).1, &all, &f);
        let p = out.join("pareto.svg");
        write_atomic(&p, svg.as_bytes()).map_err(io(&p))?;
        written.push(p);
        plots.push("pareto.svg".into());
    }
    let p = out.join("cases.csv");
    write_atomic(&p, table.csv().as_bytes()).map_err(io(&p))?;
    written.push(p);
    let p = out.join("cases.md");
    write_atomic(&p, table.markdown(&plots).as_bytes()).map_err(io(&p))?;
    written.push(p);
    Ok((table, written))
}

/// A column name as part of a file name (`A_hx.upper` → `A_hx.upper`,
/// `chord[2].upper` → `chord_2_.upper`).
fn file_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The objective of the successful cases against input `i`, one line per
/// combination of the other inputs.
fn objective_plot(table: &Table, i: usize) -> String {
    let plan = &table.plan;
    let mut groups: Vec<(String, Vec<(f64, f64)>)> = vec![];
    for (k, rec) in table.cases.iter().enumerate() {
        let Some(r) = rec.as_ref().filter(|r| r.success) else {
            continue;
        };
        let Some(obj) = r.objective else { continue };
        let label: Vec<String> = plan
            .inputs
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(j, n)| format!("{n} = {}", plan.cases[k][j]))
            .collect();
        let label = label.join(", ");
        let x = plan.cases[k][i];
        match groups.iter_mut().find(|g| g.0 == label) {
            Some(g) => g.1.push((x, obj)),
            None => groups.push((label, vec![(x, obj)])),
        }
    }
    for g in &mut groups {
        g.1.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    crate::report::trade::objective_plot(&plan.inputs[i], &groups)
}

/// The `sbatch` script of a study: a job array of `n` shards, each running
/// `command` (which ends in `--shard`) with its task id; gather after.
pub fn sbatch_script(command: &str, out: &Path, n: usize) -> String {
    format!(
        "#!/bin/bash\n\
         # A Slurm job array of {n} shards of an mdl design study; every case is\n\
         # written whole to {out}/cases/NNNN, so a shard that is killed is rerun\n\
         # (--resume) without redoing its finished cases. When all have run:\n\
         #   mdl gather {out}\n\
         #SBATCH --job-name=mdl-trade\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={out}/slurm-%A_%a.log\n\
         set -euo pipefail\n\
         {command} ${{SLURM_ARRAY_TASK_ID}}/{n} --resume --jobs ${{SLURM_CPUS_PER_TASK:-1}}\n",
        out = out.display(),
        last = n - 1
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every stratum of every dimension holds one point (the definition of
    /// a Latin hypercube; exact, integer strata), and the same seed gives
    /// the same points bit for bit.
    #[test]
    fn latin_hypercube_has_one_point_per_stratum() {
        let (n, d) = (17, 3);
        let pts = latin_hypercube(n, d, 42);
        for j in 0..d {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[j] * n as f64) as usize).collect();
            strata.sort();
            assert_eq!(strata, (0..n).collect::<Vec<_>>());
        }
        assert_eq!(pts, latin_hypercube(n, d, 42));
        assert_ne!(pts, latin_hypercube(n, d, 43));
    }

    /// `a:b:n` includes both ends exactly (reference: the values written).
    #[test]
    fn linspace_includes_both_ends() {
        assert_eq!(linspace(0.25, 1.0, 4), vec![0.25, 0.5, 0.75, 1.0]);
        assert_eq!(linspace(2.0, 3.0, 1), vec![2.0]);
    }

    /// The front of a known point set (reference: worked by hand).
    #[test]
    fn pareto_front_of_a_known_set() {
        let plan = Plan {
            model: "m".into(),
            inputs: vec!["a".into()],
            sampling: "factorial".into(),
            starts: 1,
            seed: 1,
            warm: true,
            segments: None,
            solver: vec![],
            cases: vec![vec![1.0], vec![2.0], vec![3.0], vec![4.0]],
            chains: vec![vec![0, 1, 2, 3]],
        };
        let rec = |k: usize, obj: f64| CaseRecord {
            index: k,
            inputs: vec![k as f64 + 1.0],
            status: "Solved".into(),
            success: true,
            message: None,
            objective: Some(obj),
            iterations: 1,
            total_iterations: 1,
            start: "cold".into(),
            warm_from: None,
            starts: vec![],
            time_s: 0.0,
        };
        // (a, objective): (1, 4), (2, 2), (3, 3), (4, 1); (3, 3) is dominated by (2, 2).
        let table = Table {
            plan,
            cases: vec![
                Some(rec(0, 4.0)),
                Some(rec(1, 2.0)),
                Some(rec(2, 3.0)),
                Some(rec(3, 1.0)),
            ],
            designs: vec![vec![]; 4],
            design_names: vec![],
        };
        let f: Vec<usize> = pareto(&table, "a", "objective")
            .iter()
            .map(|p| p.0)
            .collect();
        assert_eq!(f, vec![0, 1, 3]);
        let f: Vec<usize> = pareto(&table, "max:a", "objective")
            .iter()
            .map(|p| p.0)
            .collect();
        assert_eq!(f, vec![3]);
    }

    /// Shards: `i/N` with i < N; anything else is refused with the form.
    #[test]
    fn shard_arguments() {
        assert_eq!(parse_shard("3/4").ok(), Some((3, 4)));
        for bad in ["4/4", "1", "a/2", "0/0"] {
            let e = parse_shard(bad).expect_err("refused");
            assert!(e.to_string().contains("expected i/N"), "{e}");
        }
    }
}
