//! `report.md` of one study and `summary.md` of a sequence: the numbers a
//! reader of the paper looks for (objective, final times, design, active
//! constraints, iterations, wall time) and links to every figure written.

use super::plot::{overlay_plot, Curve, Panel};
use crate::results::{write_atomic, SolutionFile};
use std::fmt::Write;
use std::path::Path;

/// The figures (`*.svg`) in `dir`, sorted.
fn figures(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg") && !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

/// Markdown of one solve; figures are those already in `dir`.
pub fn study_report(f: &SolutionFile, dir: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {}\n",
        if f.model.is_empty() {
            "model"
        } else {
            &f.model
        }
    );
    let _ = writeln!(s, "| | |\n|---|---|");
    let _ = writeln!(s, "| status | {} |", f.status);
    if let Some(m) = &f.message {
        let _ = writeln!(s, "| message | {m} |");
    }
    let ou = &f.objective_unit.display;
    let _ = writeln!(
        s,
        "| objective | {:.8}{} |",
        ou.show(f.objective),
        ou.suffix()
    );
    for p in &f.phases {
        let td = &p.history.time_display;
        let _ = writeln!(
            s,
            "| phase `{}` | tf = {:.4}{u}, duration {:.4}{u} ({} {}) |",
            p.name,
            td.show(p.tf),
            td.show(p.duration),
            p.transcription,
            p.grid_text(),
            u = td.suffix()
        );
    }
    let t = &f.timings;
    let _ = writeln!(s, "| iterations | {} |", f.iterations);
    let _ = writeln!(
        s,
        "| wall time | {:.3} s (transcription {:.3}, derivatives {:.3} of which static blocks {:.3}, QP {:.3}, regularisation {:.3}, other {:.3}) |",
        f.solve_time_s, t.transcription_s, t.derivatives_s, t.static_blocks_s, t.qp_s, t.regularisation_s, t.other_s
    );
    let _ = writeln!(
        s,
        "| size | {} variables, {} constraints |",
        f.n_variables, f.n_constraints
    );
    let _ = writeln!(
        s,
        "| max violation | {:.2e} (scaled); dual infeasibility {:.2e} |\n",
        f.constraint_violation, f.dual_infeasibility
    );
    value_table(&mut s, f, "Design variables", "", &f.design);
    value_table(
        &mut s,
        f,
        "Static-block outputs",
        "At the final design.\n\n",
        &f.statics,
    );
    value_table(
        &mut s,
        f,
        "Static-block analysis fields",
        "The analysis results the NLP carries as variables (each equal to its analysis at the final design).\n\n",
        &f.static_fields,
    );
    let active: Vec<_> = f.constraints.iter().filter(|c| c.active_rows > 0).collect();
    let _ = writeln!(s, "## Active constraints\n");
    if active.is_empty() {
        let _ = writeln!(s, "None at a bound.\n");
    } else {
        let _ = writeln!(
            s,
            "| constraint | phase | rows at a bound | times | max multiplier |\n|---|---|---|---|---|"
        );
        for c in active {
            let si = crate::ir::DisplayUnit::si("s");
            let td = f
                .phases
                .iter()
                .find(|p| Some(&p.name) == c.phase.as_ref())
                .map_or(&si, |p| &p.history.time_display);
            let u = td.suffix();
            let times = match (c.active_times.first(), c.active_times.last()) {
                (Some(&a), Some(&b)) if c.active_times.len() > 1 => {
                    format!("{:.2} … {:.2}{u}", td.show(a), td.show(b))
                }
                (Some(&a), _) => format!("{:.2}{u}", td.show(a)),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} | {:.3e} |",
                c.label,
                c.phase.as_deref().unwrap_or("—"),
                c.active_rows,
                times,
                c.max_multiplier
            );
        }
        s.push('\n');
    }
    if !f.violated.is_empty() {
        let _ = writeln!(s, "## Violated constraints (largest first)\n");
        for (n, v) in &f.violated {
            let _ = writeln!(s, "- `{n}`: {v:.3e}");
        }
        s.push('\n');
    }
    mesh_section(&mut s, f);
    let figs = figures(dir);
    if !figs.is_empty() {
        let _ = writeln!(s, "## Figures\n");
        for fig in figs {
            let _ = writeln!(s, "![{fig}]({fig})\n");
        }
    }
    s
}

/// A `## title` table of named values in the units the model declared for
/// them; nothing when there are none.
fn value_table(
    s: &mut String,
    f: &SolutionFile,
    title: &str,
    intro: &str,
    values: &std::collections::BTreeMap<String, f64>,
) {
    if values.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "## {title}\n\n{intro}| name | value | unit |\n|---|---|---|"
    );
    for (k, v) in values {
        let d = f.unit_of(k).display;
        let _ = writeln!(s, "| `{k}` | {:.6} | {} |", d.show(*v), d.unit);
    }
    s.push('\n');
}

/// The grid's error estimate and the passes of a refinement.
fn mesh_section(s: &mut String, f: &SolutionFile) {
    if f.mesh_error.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "## Mesh

Error estimate of the collocated states between the nodes (relative, per segment):
"
    );
    for p in &f.mesh_error {
        let worst = p
            .segments
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.error.total_cmp(&b.1.error));
        if let Some((i, seg)) = worst {
            let _ = writeln!(
                s,
                "- phase `{}`: {:.2e}, in segment {} of {} (order {}, state `{}`)",
                p.phase,
                p.max_error,
                i + 1,
                p.segments.len(),
                seg.order,
                seg.state.as_deref().unwrap_or("-")
            );
        }
    }
    s.push('\n');
    let Some(r) = &f.refinement else {
        return;
    };
    let _ = writeln!(
        s,
        "Refinement to {:.1e}: **{:?}**, {}; {:.3} s in all.\n",
        r.tolerance,
        r.outcome,
        r.outcome.describe(),
        r.total_time_s
    );
    let _ = writeln!(
        s,
        "| pass | segments | variables | status | iterations | objective | max error | time (s) |\n|---|---|---|---|---|---|---|---|"
    );
    for (k, p) in r.passes.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.8} | {:.2e} | {:.3} |",
            k + 1,
            p.segments,
            p.n_variables,
            p.status,
            p.iterations,
            p.objective,
            p.max_error,
            p.solve_time_s
        );
    }
    s.push('\n');
}

/// Markdown comparing the studies of a sequence side by side, plus one
/// overlay figure per phase series that several studies share (written to
/// `dir`). Returns the markdown and the figures written.
pub fn sequence_summary(
    title: &str,
    studies: &[(String, SolutionFile)],
    dir: &Path,
) -> std::io::Result<(String, Vec<std::path::PathBuf>)> {
    let mut s = String::new();
    let _ = writeln!(s, "# {title}\n");
    let names: Vec<&str> = studies.iter().map(|(n, _)| n.as_str()).collect();
    let _ = writeln!(s, "| | {} |", names.join(" | "));
    let _ = writeln!(s, "|---|{}", "---|".repeat(names.len()));
    let row = |s: &mut String, label: &str, f: &dyn Fn(&SolutionFile) -> String| {
        let cells: Vec<String> = studies.iter().map(|(_, x)| f(x)).collect();
        let _ = writeln!(s, "| {label} | {} |", cells.join(" | "));
    };
    row(&mut s, "status", &|f| f.status.to_string());
    row(&mut s, "objective", &|f| {
        let d = &f.objective_unit.display;
        format!("{:.6}{}", d.show(f.objective), d.suffix())
    });
    row(&mut s, "tf", &|f| {
        f.phases
            .iter()
            .map(|p| {
                let d = &p.history.time_display;
                format!("{:.3}{}", d.show(p.tf), d.suffix())
            })
            .collect::<Vec<_>>()
            .join(", ")
    });
    row(&mut s, "iterations", &|f| f.iterations.to_string());
    row(&mut s, "wall time (s)", &|f| {
        format!("{:.3}", f.solve_time_s)
    });
    row(&mut s, "active constraints", &|f| {
        f.constraints
            .iter()
            .filter(|c| c.active_rows > 0)
            .map(|c| format!("`{}`", c.label))
            .collect::<Vec<_>>()
            .join(", ")
    });
    let mut keys: Vec<&String> = studies.iter().flat_map(|(_, f)| f.design.keys()).collect();
    keys.sort();
    keys.dedup();
    for k in keys {
        row(&mut s, &format!("`{k}`"), &|f| {
            let d = f.unit_of(k).display;
            f.design
                .get(k)
                .map_or("—".into(), |v| format!("{:.5}{}", d.show(*v), d.suffix()))
        });
    }
    s.push('\n');
    // Overlays: for each (phase, series) present in two or more studies.
    let mut written = vec![];
    let mut seen: Vec<(String, String)> = vec![];
    for (_, f) in studies {
        for p in &f.phases {
            let h = &p.history;
            for ser in h.states.iter().chain(&h.controls).chain(&h.algebraics) {
                seen.push((p.name.clone(), ser.name.clone()));
            }
        }
    }
    seen.sort();
    seen.dedup();
    let mut panels: Vec<Panel> = vec![];
    for (phase, name) in seen {
        let mut curves = vec![];
        for (study, f) in studies {
            if let Some(p) = f.phases.iter().find(|p| p.name == phase) {
                let h = &p.history;
                if let Some(ser) = h
                    .states
                    .iter()
                    .chain(&h.controls)
                    .chain(&h.algebraics)
                    .find(|x| x.name == name)
                {
                    curves.push(Curve {
                        study: study.clone(),
                        time: h.time.clone(),
                        time_display: h.time_display.clone(),
                        series: ser.clone(),
                    });
                }
            }
        }
        if curves.len() >= 2 {
            panels.push((format!("{phase}.{name}"), curves));
        }
    }
    if !panels.is_empty() {
        let svg = overlay_plot(title, &panels);
        let p = dir.join("comparison.svg");
        write_atomic(&p, svg.as_bytes())?;
        let _ = writeln!(
            s,
            "## Shared time histories\n\n![comparison.svg](comparison.svg)\n"
        );
        written.push(p);
    }
    for (n, _) in studies {
        let _ = writeln!(s, "- [{n}]({n}/report.md)");
    }
    Ok((s, written))
}
