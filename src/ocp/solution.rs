//! Reading a transcribed solution back as time histories, and seeding a
//! transcription from earlier time histories (interpolated in normalised
//! phase time when the grids differ).

use super::structured::InputMap;
use super::transcribe::{eval_map, Transcribed};
use crate::ir::display::per_text;
use crate::ir::{DisplayUnit, Model};
use serde::{Deserialize, Serialize};

/// One named time history.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Series {
    pub name: String,
    /// The SI unit of `values`.
    pub unit: String,
    /// The unit the model declared, in which reports show the values.
    #[serde(default)]
    pub display: DisplayUnit,
    pub values: Vec<f64>,
}

impl Series {
    /// The values in the display unit.
    pub fn shown(&self) -> Vec<f64> {
        self.values.iter().map(|&v| self.display.show(v)).collect()
    }
}

/// The time histories of one phase at its (unique) nodes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PhaseHistory {
    pub name: String,
    pub t0: f64,
    pub duration: f64,
    pub time: Vec<f64>,
    /// The SI unit of `time`, `t0` and `duration` (`s`, or `1` for a
    /// dimensionless problem), and the unit the model declared for them.
    #[serde(default = "seconds")]
    pub time_unit: String,
    #[serde(default)]
    pub time_display: DisplayUnit,
    pub states: Vec<Series>,
    pub controls: Vec<Series>,
    pub algebraics: Vec<Series>,
    /// `der(x)` of every state, then the phase's outputs.
    pub outputs: Vec<Series>,
}

fn seconds() -> String {
    "s".into()
}

impl PhaseHistory {
    /// Linear interpolation of a series in normalised time s ∈ [0, 1].
    pub fn at_s(&self, values: &[f64], s: f64) -> f64 {
        let n = self.time.len();
        if n == 0 {
            return f64::NAN;
        }
        if n == 1 || self.duration == 0.0 {
            return values[0];
        }
        let t = self.t0 + s.clamp(0.0, 1.0) * self.duration;
        let k = self.time.partition_point(|&x| x <= t).clamp(1, n - 1);
        let (ta, tb) = (self.time[k - 1], self.time[k]);
        let w = if tb > ta { (t - ta) / (tb - ta) } else { 0.0 };
        values[k - 1] + w * (values[k] - values[k - 1])
    }
    pub fn series(&self, name: &str) -> Option<&Series> {
        self.states
            .iter()
            .chain(&self.controls)
            .chain(&self.algebraics)
            .chain(&self.outputs)
            .find(|s| s.name == name)
    }
}

/// The time histories of every phase at the full variable vector `x_full`
/// (assembly indexing, see `Reduction::expand`).
pub fn histories(tr: &Transcribed, model: &Model, x_full: &[f64]) -> Vec<PhaseHistory> {
    tr.phases
        .iter()
        .zip(&model.phases)
        .enumerate()
        .map(|(p, (pm, phase))| {
            let nn = pm.nodes.len();
            let t0 = eval_map(&pm.t0, x_full);
            let duration = eval_map(&pm.duration, x_full);
            let inputs = &tr.phase_inputs[p];
            let ni = pm.node_fn.inputs.n;
            let tape = &pm.node_fn.report_tape;
            let mut x = vec![0.0; ni * nn];
            for (slot, m) in x.iter_mut().zip(inputs) {
                *slot = eval_map(m, x_full);
            }
            let mut y = vec![0.0; tape.n_outputs() * nn];
            let mut work = vec![];
            tape.eval_batch(nn, &x, &mut y, &mut work);
            let pick = |maps: &Vec<InputMap>| -> Vec<f64> {
                pm.unique_nodes
                    .iter()
                    .map(|&k| eval_map(&maps[k], x_full))
                    .collect()
            };
            let time = pm
                .unique_nodes
                .iter()
                .map(|&k| t0 + pm.nodes[k].s * duration)
                .collect();
            let states = phase
                .states
                .iter()
                .zip(&pm.states)
                .map(|(s, m)| Series {
                    name: s.name.clone(),
                    unit: s.unit.clone(),
                    display: s.display.clone(),
                    values: pick(m),
                })
                .collect();
            let controls = phase
                .controls
                .iter()
                .zip(&pm.controls)
                .map(|(s, m)| Series {
                    name: s.name.clone(),
                    unit: s.unit.clone(),
                    display: s.display.clone(),
                    values: pick(m),
                })
                .collect();
            let algebraics = phase
                .algebraics
                .iter()
                .zip(&pm.algebraics)
                .map(|(s, m)| Series {
                    name: s.name.clone(),
                    unit: s.unit.clone(),
                    display: s.display.clone(),
                    values: pick(m),
                })
                .collect();
            let out_names = phase
                .states
                .iter()
                .map(|s| {
                    (
                        format!("der({})", s.name),
                        per_text(&s.unit, &phase.time.unit),
                        s.display.per(&phase.time.display),
                    )
                })
                .chain(
                    phase
                        .outputs
                        .iter()
                        .map(|o| (o.name.clone(), o.unit.clone(), o.display.clone())),
                );
            let outputs = out_names
                .enumerate()
                .map(|(o, (name, unit, display))| Series {
                    name,
                    unit,
                    display,
                    values: pm.unique_nodes.iter().map(|&k| y[o * nn + k]).collect(),
                })
                .collect();
            PhaseHistory {
                name: pm.name.clone(),
                t0,
                duration,
                time,
                time_unit: phase.time.unit.clone(),
                time_display: phase.time.display.clone(),
                states,
                controls,
                algebraics,
                outputs,
            }
        })
        .collect()
}

/// Sets the variable behind `m` so that the map's value is `value`, when `m`
/// is a scaled copy of one variable (other maps and non-finite values are
/// left alone).
pub fn set_map(x: &mut [f64], m: &InputMap, value: f64) {
    if let [(j, c)] = m.terms.as_slice() {
        if *c != 0.0 && value.is_finite() {
            x[*j] = (value - m.constant) / c;
        }
    }
}

/// Sets `x_full` (assembly indexing) from earlier histories: every variable
/// that is a plain scaled copy of a phase quantity (states, node-wise
/// controls, algebraic variables, time) takes the earlier value interpolated
/// at its normalised time; B-spline control points take the value at their
/// Greville-like position. Phases and quantities are matched by name; what
/// has no match keeps its value.
pub fn seed_from(tr: &Transcribed, model: &Model, prev: &[PhaseHistory], x_full: &mut [f64]) {
    let set = set_map;
    for (pm, phase) in tr.phases.iter().zip(&model.phases) {
        let Some(h) = prev.iter().find(|h| h.name == pm.name) else {
            continue;
        };
        set(x_full, &pm.t0, h.t0);
        set(x_full, &pm.duration, h.duration);
        let groups = [
            (
                phase
                    .states
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>(),
                &pm.states,
            ),
            (
                phase.controls.iter().map(|s| s.name.as_str()).collect(),
                &pm.controls,
            ),
            (
                phase.algebraics.iter().map(|s| s.name.as_str()).collect(),
                &pm.algebraics,
            ),
        ];
        for (names, maps) in groups {
            for (name, per_node) in names.iter().zip(maps.iter()) {
                let Some(series) = h.series(name) else {
                    continue;
                };
                for (k, m) in per_node.iter().enumerate() {
                    set(x_full, m, h.at_s(&series.values, pm.nodes[k].s));
                }
            }
        }
        // B-spline control points: their maps are not single-variable at the
        // nodes; seed each point from the value at its share of the phase.
        for (ci, ctl) in phase.controls.iter().enumerate() {
            if let crate::ir::ControlParam::BSpline { points, .. } = ctl.param {
                let Some(series) = h.series(&ctl.name) else {
                    continue;
                };
                let mut vars: Vec<usize> = pm.controls[ci]
                    .iter()
                    .flat_map(|m| m.terms.iter().map(|t| t.0))
                    .collect();
                vars.sort_unstable();
                vars.dedup();
                for (p, &j) in vars.iter().enumerate() {
                    let s = if points > 1 {
                        p as f64 / (points - 1) as f64
                    } else {
                        0.0
                    };
                    x_full[j] = (h.at_s(&series.values, s) - ctl.ref0) / ctl.reference;
                }
            }
        }
    }
}
