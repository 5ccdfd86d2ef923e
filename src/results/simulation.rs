//! The comparison of a re-integrated solution with its collocated states
//! (what `mdl simulate` prints and writes), as data.

use super::io::cell;
use crate::ir::DisplayUnit;
use std::fmt::Write;

/// The simulation of one phase. Values are SI; the text and the CSV show them
/// in the units the model declared.
#[derive(Clone, Debug)]
pub struct PhaseSimulation {
    pub phase: String,
    pub time: Vec<f64>,
    /// The unit the model declared for the time.
    pub time_display: DisplayUnit,
    /// The states, then the algebraic variables (solved by Newton along the
    /// simulation).
    pub state_names: Vec<String>,
    /// The unit the model declared for each of them.
    pub displays: Vec<DisplayUnit>,
    /// `simulated[variable][node]` and the collocated values at the same times.
    pub simulated: Vec<Vec<f64>>,
    pub collocated: Vec<Vec<f64>>,
    /// Largest |simulated − collocated| per state.
    pub max_abs_diff: Vec<f64>,
    /// The same divided by max(1, max |collocated|) of that state.
    pub max_rel_diff: Vec<f64>,
    pub steps: usize,
    pub worst_residual: f64,
}

/// Re-integration of every phase.
#[derive(Clone, Debug)]
pub struct SimReport {
    pub phases: Vec<PhaseSimulation>,
}

impl SimReport {
    /// Largest relative state difference over all phases.
    pub fn max_rel_diff(&self) -> f64 {
        self.phases
            .iter()
            .flat_map(|p| p.max_rel_diff.iter().copied())
            .fold(0.0, f64::max)
    }
    pub fn render(&self) -> String {
        let mut s = String::new();
        for p in &self.phases {
            let _ = writeln!(
                s,
                "phase {}: {} integrator steps; largest DAE residual {:.2e}",
                p.phase, p.steps, p.worst_residual
            );
            for (i, n) in p.state_names.iter().enumerate() {
                let (d, unit) = match p.displays.get(i) {
                    Some(u) => (u.show_difference(p.max_abs_diff[i]), u.unit.as_str()),
                    None => (p.max_abs_diff[i], ""),
                };
                let unit = if unit == "1" { "" } else { unit };
                let _ = writeln!(
                    s,
                    "  {:<12} max |simulated - collocated| = {:.3e}{}{}  (relative {:.3e})",
                    n,
                    d,
                    if unit.is_empty() { "" } else { " " },
                    unit,
                    p.max_rel_diff[i]
                );
            }
        }
        s
    }
    /// `simulation.csv`: one row per node of every phase, a simulated and a
    /// collocated column per variable, in the units the model declared
    /// (written in the header).
    pub fn csv(&self) -> String {
        let mut csv = String::new();
        let unit = |d: Option<&DisplayUnit>| d.map_or(String::new(), |d| format!(" [{}]", d.unit));
        for (k, p) in self.phases.iter().enumerate() {
            if k == 0 || self.phases.len() > 1 {
                csv.push_str(&format!("phase,time{}", unit(Some(&p.time_display))));
                for (i, n) in p.state_names.iter().enumerate() {
                    let u = unit(p.displays.get(i));
                    csv.push_str(&format!(",{n} simulated{u},{n} collocated{u}"));
                }
                csv.push('\n');
            }
            let show = |i: usize, v: f64| p.displays.get(i).map_or(v, |d| d.show(v));
            for (k, t) in p.time.iter().enumerate() {
                csv.push_str(&format!("{},{}", p.phase, cell(p.time_display.show(*t))));
                for i in 0..p.state_names.len() {
                    csv.push_str(&format!(
                        ",{},{}",
                        cell(show(i, p.simulated[i][k])),
                        cell(show(i, p.collocated[i][k]))
                    ));
                }
                csv.push('\n');
            }
        }
        csv
    }
}
