//! The text summaries the `mdl` command prints: what a checked model holds
//! (`mdl check`) and how a solve ended (`mdl solve`).

use super::functions::compile_function;
use crate::ir::Model;
use crate::results::SolutionFile;
use std::fmt::Write;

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

/// The largest segment error of a solution: its phase and segment.
pub struct WorstSegment {
    pub index: usize,
    pub order: usize,
    pub error: f64,
    pub state: String,
}

/// The segment with the largest error estimate (a NaN estimate first).
pub fn worst_segment(f: &SolutionFile) -> Option<(String, WorstSegment)> {
    let mut worst: Option<(String, WorstSegment)> = None;
    for p in &f.mesh_error {
        for (index, seg) in p.segments.iter().enumerate() {
            let better = match &worst {
                None => true,
                Some((_, w)) => !w.error.is_nan() && (seg.error.is_nan() || seg.error > w.error),
            };
            if better {
                let w = WorstSegment {
                    index,
                    order: seg.order,
                    error: seg.error,
                    state: seg.state.clone().unwrap_or_else(|| "-".into()),
                };
                worst = Some((p.phase.clone(), w));
            }
        }
    }
    worst
}

pub(super) fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// The summary `mdl solve` prints.
pub fn solve_summary(f: &SolutionFile) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "status: {}", f.status);
    if let Some(m) = &f.message {
        let _ = writeln!(s, "message: {m}");
    }
    let ou = &f.objective_unit;
    let _ = write!(
        s,
        "objective: {:.10}{}",
        ou.display.show(f.objective),
        ou.display.suffix()
    );
    if !ou.display.is_identity() {
        // The iteration log's objective is the SI value.
        let _ = write!(s, " ({:.10} {})", f.objective, ou.unit);
    }
    s.push('\n');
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
        let td = &p.history.time_display;
        let _ = writeln!(
            s,
            "phase {}: t0 = {:.6}{u}, duration = {:.6}{u}, tf = {:.6}{u} ({} {})",
            p.name,
            td.show(p.t0),
            td.show(p.duration),
            td.show(p.tf),
            p.transcription,
            p.grid_text(),
            u = td.suffix()
        );
    }
    if let Some(r) = &f.refinement {
        let first = r.passes.first().map_or(0, |p| p.segments);
        let last = r.passes.last().map_or(0, |p| p.segments);
        let _ = writeln!(
            s,
            "refinement to {:.1e}: {:?} ({}) after {} pass{}, {first} -> {last} segments, {:.3} s in all",
            r.tolerance,
            r.outcome,
            r.outcome.describe(),
            r.passes.len(),
            if r.passes.len() == 1 { "" } else { "es" },
            r.total_time_s
        );
    }
    if let Some((phase, seg)) = worst_segment(f) {
        let _ = writeln!(
            s,
            "mesh error estimate: {:.2e} (phase {phase}, segment {} of order {}, state {})",
            seg.error,
            seg.index + 1,
            seg.order,
            seg.state
        );
    }
    let values = |s: &mut String, values: &std::collections::BTreeMap<String, f64>| {
        for (k, v) in values {
            let d = f.unit_of(k).display;
            let _ = writeln!(s, "  {k} = {:.6}{}", d.show(*v), d.suffix());
        }
    };
    values(&mut s, &f.design);
    if !f.statics.is_empty() {
        let _ = writeln!(s, "static-block outputs:");
        values(&mut s, &f.statics);
    }
    if !f.static_fields.is_empty() {
        let _ = writeln!(s, "static-block analysis fields:");
        values(&mut s, &f.static_fields);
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
