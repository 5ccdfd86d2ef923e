//! The comparison of a re-integrated solution with its collocated states
//! (what `mdl simulate` prints and writes), as data.

use std::fmt::Write;

/// The simulation of one phase.
#[derive(Clone, Debug)]
pub struct PhaseSimulation {
    pub phase: String,
    pub time: Vec<f64>,
    /// The states, then the algebraic variables (solved by Newton along the
    /// simulation).
    pub state_names: Vec<String>,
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
                let _ = writeln!(
                    s,
                    "  {:<12} max |simulated - collocated| = {:.3e}  (relative {:.3e})",
                    n, p.max_abs_diff[i], p.max_rel_diff[i]
                );
            }
        }
        s
    }
    /// `simulation.csv`: one row per node of every phase, a simulated and a
    /// collocated column per variable.
    pub fn csv(&self) -> String {
        let mut csv = String::from("phase,time");
        if let Some(p) = self.phases.first() {
            for n in &p.state_names {
                csv.push_str(&format!(",{n} simulated,{n} collocated"));
            }
        }
        csv.push('\n');
        for p in &self.phases {
            for (k, t) in p.time.iter().enumerate() {
                csv.push_str(&format!("{},{}", p.phase, t));
                for i in 0..p.state_names.len() {
                    csv.push_str(&format!(",{},{}", p.simulated[i][k], p.collocated[i][k]));
                }
                csv.push('\n');
            }
        }
        csv
    }
}
