//! One phase's variables and node block: the grid and its nodes, then the
//! time, state, control and algebraic variables (in that order, which is
//! the order of the NLP's variables), then the node function's block and
//! the phase's rows (`rows.rs`).

use super::rows::PhaseRows;
use super::{
    intersect, phase_err, scaled_var, NodeInfo, PhaseMap, RowGroup, RowKind, TranscribeError,
};
use crate::interp::bspline::BSplineBasis;
use crate::ir::{Algebraic, Control, ControlParam, ExprId, Model, Phase, State, Transcription};
use crate::ocp::controls::{node_controls, SparseMatrix};
use crate::ocp::grid::Grid;
use crate::ocp::node_fn::NodeFunction;
use crate::ocp::structured::{Assembly, Block, InputMap};

/// One phase to transcribe, with what it takes from the rest of the model.
pub(super) struct PhaseSpec<'a> {
    pub(super) model: &'a Model,
    /// The phase's index in `Model::phases`.
    pub(super) index: usize,
    pub(super) phase: &'a Phase,
    /// The phase's transcription with the command line's overrides applied.
    pub(super) transcription: Transcription,
    /// The map of each design variable (`Model::designs`).
    pub(super) design_maps: &'a [InputMap],
    /// The extra outputs and integrands the objective and the links need
    /// from the node function (see [`NodeFunction::build`]).
    pub(super) extra: &'a [ExprId],
    pub(super) integrands: &'a [ExprId],
}

/// The nodes of a phase on its grid.
pub(super) struct Layout {
    pub(super) grid: Grid,
    pub(super) nodes: Vec<NodeInfo>,
    pub(super) nseg: usize,
}

impl Layout {
    /// The grid of `tr` for `phase`, with its segment ends rescaled to phase tau.
    fn new(phase: &Phase, tr: &Transcription) -> Result<Self, TranscribeError> {
        let nseg = tr.segments;
        if nseg == 0 {
            return Err(phase_err(
                phase,
                "a transcription needs at least one segment",
            ));
        }
        // Segment ends in phase tau (the model may give them on any scale).
        let ends: Option<Vec<f64>> = match &tr.segment_ends {
            Some(e) if e.len() >= 2 => {
                let (a, b) = (e[0], e[e.len() - 1]);
                Some(e.iter().map(|v| -1.0 + 2.0 * (v - a) / (b - a)).collect())
            }
            Some(_) => return Err(phase_err(phase, "segment ends need at least two values")),
            None => None,
        };
        let grid = Grid::with_orders(tr.kind, &tr.orders(), ends.as_deref())
            .map_err(|e| phase_err(phase, e.to_string()))?;
        let nodes: Vec<NodeInfo> = (0..grid.num_nodes())
            .map(|k| {
                let seg = grid.segment_of_node[k];
                NodeInfo {
                    segment: seg,
                    local: k - grid.segments[seg].nodes.start,
                    s: (grid.tau[k] + 1.0) / 2.0,
                    c: grid.segment_fractions[seg],
                    collocation: grid.segments[seg].col.contains(&k),
                }
            })
            .collect();
        Ok(Layout { grid, nodes, nseg })
    }

    /// The node of local node `l` of segment `j`.
    pub(super) fn node_of(&self, j: usize, l: usize) -> usize {
        self.grid.segments[j].nodes.start + l
    }

    /// The last node of segment `j`.
    pub(super) fn last_of(&self, j: usize) -> usize {
        self.grid.segments[j].nodes.end - 1
    }

    /// The nodes in time order without the duplicated segment starts.
    fn unique_nodes(&self) -> Vec<usize> {
        let nodes = &self.nodes;
        (0..nodes.len())
            .filter(|&k| !(nodes[k].local == 0 && nodes[k].segment > 0))
            .collect()
    }
}

/// The maps of a phase's controls at every node.
#[derive(Default)]
struct ControlMaps {
    /// `[control][node]`: the value, `du/dτ_seg` and `d²u/dτ_seg²`.
    values: Vec<Vec<InputMap>>,
    rates: Vec<Vec<InputMap>>,
    rates2: Vec<Vec<InputMap>>,
    /// For B-spline controls: the basis and the maps of the control points.
    bsplines: Vec<Option<(BSplineBasis, Vec<InputMap>)>>,
    /// Whether a node-wise control may jump between segments: the path
    /// constraints then hold at both copies of each segment boundary.
    needs_duplicates: bool,
}

/// A phase's variables as maps at every node.
struct PhaseVars {
    t0: InputMap,
    duration: InputMap,
    /// `[state][node]`, `[algebraic][node]`.
    states: Vec<Vec<InputMap>>,
    controls: ControlMaps,
    algebraics: Vec<Vec<InputMap>>,
}

/// Transcribes one phase: its variables, its node block and its rows.
/// Returns its map and the block's inputs.
pub(super) fn transcribe_phase(
    spec: &PhaseSpec,
    asm: &mut Assembly,
    groups: &mut Vec<RowGroup>,
) -> Result<(PhaseMap, Vec<InputMap>), TranscribeError> {
    let phase = spec.phase;
    let layout = Layout::new(phase, &spec.transcription)?;
    let unique_nodes = layout.unique_nodes();
    let (t0, duration) = time_vars(phase, asm);
    let states = phase
        .states
        .iter()
        .map(|st| state_vars(&phase.name, st, &layout, asm))
        .collect();
    let controls = control_vars(spec, &layout, asm, groups)?;
    let algebraics = algebraic_vars(phase, &layout.nodes, asm);
    let vars = PhaseVars {
        t0,
        duration,
        states,
        controls,
        algebraics,
    };

    // The node function and its block.
    let nf = NodeFunction::build(spec.model, phase, spec.extra, spec.integrands)?;
    let inputs = block_inputs(&nf, &layout.nodes, &vars, spec.design_maps);
    let block = asm.blocks.len();
    let tape = nf.tape.clone();
    asm.blocks.push(Block::new(
        phase.name.clone(),
        tape,
        layout.nodes.len(),
        inputs.clone(),
    ));

    let path_nodes: Vec<usize> = if vars.controls.needs_duplicates {
        (0..layout.nodes.len()).collect()
    } else {
        unique_nodes.clone()
    };
    let rows = PhaseRows {
        pi: spec.index,
        phase,
        layout: &layout,
        block,
        out: &nf.outputs,
    };
    rows.defects(&vars.states, asm, groups);
    rows.residuals(asm, groups);
    rows.constraints(&path_nodes, asm, groups);

    // Quadrature weights of the phase in segment tau (the integrand output
    // already carries dt/dτ_seg).
    let quadrature: Vec<f64> = layout
        .nodes
        .iter()
        .enumerate()
        .map(|(k, n)| layout.grid.quadrature_weights[k] / n.c)
        .collect();

    Ok((
        PhaseMap {
            name: phase.name.clone(),
            block,
            transcription: spec.transcription.clone(),
            nodes: layout.nodes,
            grid: layout.grid,
            unique_nodes,
            t0: vars.t0,
            duration: vars.duration,
            states: vars.states,
            controls: vars.controls.values,
            algebraics: vars.algebraics,
            bsplines: vars.controls.bsplines,
            node_fn: nf,
            quadrature,
        },
        inputs,
    ))
}

/// The phase's initial time and duration, on the time reference.
fn time_vars(phase: &Phase, asm: &mut Assembly) -> (InputMap, InputMap) {
    let pname = &phase.name;
    let time = &phase.time;
    let tref = if time.reference > 0.0 {
        time.reference
    } else {
        1.0
    };
    let (_, t0) = scaled_var(
        asm,
        format!("{pname}.t0"),
        time.t0,
        (tref, 0.0),
        time.t0_guess,
    );
    let (_, duration) = scaled_var(
        asm,
        format!("{pname}.duration"),
        time.duration,
        (tref, 0.0),
        time.duration_guess,
    );
    (t0, duration)
}

/// One state's maps at every node: a variable per node, segment ends
/// shared between neighbours; the phase's first and last nodes take the
/// initial and final bounds too.
fn state_vars(pname: &str, st: &State, layout: &Layout, asm: &mut Assembly) -> Vec<InputMap> {
    let (nodes, nseg) = (&layout.nodes, layout.nseg);
    let nn = nodes.len();
    let r = (st.reference, st.ref0);
    let mut per_node: Vec<Option<InputMap>> = vec![None; nn];
    let add_state_var = |k: usize, asm: &mut Assembly| -> InputMap {
        let mut b = st.bounds;
        if k == 0 {
            b = intersect(b, st.initial);
        }
        if k == nn - 1 {
            b = intersect(b, st.final_);
        }
        let g = if k == 0 && st.initial.is_fixed() {
            st.initial.lower
        } else if k == nn - 1 && st.final_.is_fixed() {
            st.final_.lower
        } else {
            st.guess.at(nodes[k].s)
        };
        scaled_var(asm, format!("{pname}.{}[{k}]", st.name), b, r, g).1
    };
    for j in 0..nseg {
        for l in 0..layout.grid.nodes_in(j) {
            let k = layout.node_of(j, l);
            if l == 0 && j > 0 {
                // Shared with the previous segment's last node.
                per_node[k] = per_node[layout.last_of(j - 1)].clone();
                continue;
            }
            per_node[k] = Some(add_state_var(k, asm));
        }
    }
    per_node
        .into_iter()
        .map(|m| m.expect("every node has a state map"))
        .collect()
}

/// The node-wise controls' matrices by row (see [`node_controls`]).
struct NodeWiseRows {
    num_inputs: usize,
    value: Vec<Vec<(usize, f64)>>,
    rate: Vec<Vec<(usize, f64)>>,
    rate2: Vec<Vec<(usize, f64)>>,
    value_continuity: Vec<Vec<(usize, f64)>>,
    rate_continuity: Vec<Vec<(usize, f64)>>,
}

impl NodeWiseRows {
    fn new(phase: &Phase, grid: &Grid) -> Result<Self, TranscribeError> {
        let node_mats = node_controls(grid).map_err(|e| phase_err(phase, e.to_string()))?;
        let by_row = |m: &SparseMatrix| -> Vec<Vec<(usize, f64)>> {
            let mut rows = vec![vec![]; m.nrows];
            for &(r, c, v) in &m.entries {
                rows[r].push((c, v));
            }
            rows
        };
        Ok(NodeWiseRows {
            num_inputs: node_mats.num_inputs,
            value: by_row(&node_mats.value),
            rate: by_row(&node_mats.rate),
            rate2: by_row(&node_mats.rate2),
            value_continuity: by_row(&node_mats.value_continuity),
            rate_continuity: by_row(&node_mats.rate_continuity),
        })
    }
}

/// Every control's variables and maps, with the node-wise controls'
/// continuity rows.
fn control_vars(
    spec: &PhaseSpec,
    layout: &Layout,
    asm: &mut Assembly,
    groups: &mut Vec<RowGroup>,
) -> Result<ControlMaps, TranscribeError> {
    let phase = spec.phase;
    let rows = NodeWiseRows::new(phase, &layout.grid)?;
    let mut maps = ControlMaps::default();
    for ctl in &phase.controls {
        match &ctl.param {
            ControlParam::NodeWise {
                continuity,
                rate_continuity,
            } => {
                if !continuity {
                    maps.needs_duplicates = true;
                }
                let vars = node_wise_control(&phase.name, ctl, &rows, layout, &mut maps, asm);
                let cont = Continuity {
                    pi: spec.index,
                    pname: &phase.name,
                    control: &ctl.name,
                    vars: &vars,
                    layout,
                };
                if *continuity {
                    cont.rows(
                        &rows.value_continuity,
                        "value continuity",
                        RowKind::ControlContinuity,
                        asm,
                        groups,
                    );
                }
                if *rate_continuity {
                    cont.rows(
                        &rows.rate_continuity,
                        "rate continuity",
                        RowKind::RateContinuity,
                        asm,
                        groups,
                    );
                }
            }
            ControlParam::BSpline { points, order } => {
                let basis = BSplineBasis::clamped_uniform(*points, *order)
                    .map_err(|e| phase_err(phase, format!("control `{}`: {e}", ctl.name)))?;
                bspline_control(&phase.name, ctl, basis, layout, &mut maps, asm);
            }
        }
    }
    Ok(maps)
}

/// A node-wise control in Dymos' layout: values at the control input nodes
/// of each segment (Radau: the n collocation nodes; Gauss–Lobatto: all
/// nodes, shared at segment ends), interpolated to every node. Pushes its
/// maps and returns its variables.
fn node_wise_control(
    pname: &str,
    ctl: &Control,
    rows: &NodeWiseRows,
    layout: &Layout,
    maps: &mut ControlMaps,
    asm: &mut Assembly,
) -> Vec<usize> {
    let (nodes, grid) = (&layout.nodes, &layout.grid);
    let nn = nodes.len();
    let (r, r0) = (ctl.reference, ctl.ref0);
    let vars: Vec<usize> = (0..rows.num_inputs)
        .map(|q| {
            let k = grid.control_input[q];
            let g = ctl.guess.at(nodes[k].s);
            scaled_var(
                asm,
                format!("{pname}.{}[{q}]", ctl.name),
                ctl.bounds,
                (r, r0),
                g,
            )
            .0
        })
        .collect();
    // du/dτ_seg = (c/2) du/ds.
    // u = Σ w_q (ref0 + r x̂_q): the offset times the weights' sum (1 for
    // values, 0 for rates).
    let map = |rows: &Vec<Vec<(usize, f64)>>, k: usize, scale: f64| InputMap {
        constant: r0 * scale * rows[k].iter().map(|&(_, v)| v).sum::<f64>(),
        terms: rows[k]
            .iter()
            .map(|&(q, v)| (vars[q], v * scale * r))
            .collect(),
    };
    maps.values
        .push((0..nn).map(|k| map(&rows.value, k, 1.0)).collect());
    maps.rates.push(
        (0..nn)
            .map(|k| map(&rows.rate, k, nodes[k].c / 2.0))
            .collect(),
    );
    maps.rates2.push(
        (0..nn)
            .map(|k| map(&rows.rate2, k, (nodes[k].c / 2.0).powi(2)))
            .collect(),
    );
    maps.bsplines.push(None);
    vars
}

/// The continuity rows of one node-wise control, one per segment boundary.
struct Continuity<'a> {
    pi: usize,
    pname: &'a str,
    control: &'a str,
    vars: &'a [usize],
    layout: &'a Layout,
}

impl Continuity<'_> {
    fn rows(
        &self,
        rows: &[Vec<(usize, f64)>],
        what: &str,
        kind: RowKind,
        asm: &mut Assembly,
        groups: &mut Vec<RowGroup>,
    ) {
        let (pname, control) = (self.pname, self.control);
        for (j, row) in rows.iter().enumerate() {
            let rr = asm.add_row(
                format!("{pname}: {control} {what} at segment {}", j + 1),
                0.0,
                0.0,
            );
            for &(q, v) in row {
                asm.linear(rr, self.vars[q], v);
            }
            groups.push(RowGroup {
                label: format!("{control} {what}"),
                phase: Some(self.pi),
                kind,
                rows: vec![rr],
                nodes: vec![self.layout.last_of(j)],
            });
        }
    }
}

/// A clamped B-spline control in normalised phase time: its control points
/// are the variables. Pushes its maps.
fn bspline_control(
    pname: &str,
    ctl: &Control,
    basis: BSplineBasis,
    layout: &Layout,
    maps: &mut ControlMaps,
    asm: &mut Assembly,
) {
    let nodes = &layout.nodes;
    let nn = nodes.len();
    let (r, r0) = (ctl.reference, ctl.ref0);
    let points = basis.n_points();
    let vars: Vec<usize> = (0..points)
        .map(|p| {
            let s = if points > 1 {
                p as f64 / (points - 1) as f64
            } else {
                0.0
            };
            scaled_var(
                asm,
                format!("{pname}.{}.cp[{p}]", ctl.name),
                ctl.bounds,
                (r, r0),
                ctl.guess.at(s),
            )
            .0
        })
        .collect();
    let mk = |k: usize, d: usize| -> InputMap {
        let scale = (nodes[k].c / 2.0).powi(d as i32);
        let (first, vals) = basis.eval_sparse(nodes[k].s, d);
        InputMap {
            constant: r0 * scale * vals.iter().sum::<f64>(),
            terms: vals
                .iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .map(|(i, v)| (vars[first + i], v * scale * r))
                .collect(),
        }
    };
    maps.values.push((0..nn).map(|k| mk(k, 0)).collect());
    maps.rates.push((0..nn).map(|k| mk(k, 1)).collect());
    maps.rates2.push((0..nn).map(|k| mk(k, 2)).collect());
    maps.bsplines.push(Some((
        basis,
        vars.iter().map(|&j| InputMap::affine(j, r, r0)).collect(),
    )));
}

/// Each algebraic variable's maps: a variable at every node.
fn algebraic_vars(phase: &Phase, nodes: &[NodeInfo], asm: &mut Assembly) -> Vec<Vec<InputMap>> {
    let pname = &phase.name;
    phase
        .algebraics
        .iter()
        .map(|a: &Algebraic| {
            (0..nodes.len())
                .map(|k| {
                    let g = a.guess.at(nodes[k].s);
                    scaled_var(
                        asm,
                        format!("{pname}.{}[{k}]", a.name),
                        a.bounds,
                        (a.reference, a.ref0),
                        g,
                    )
                    .1
                })
                .collect()
        })
        .collect()
}

/// The node block's inputs (layout `[input * n_points + node]`).
fn block_inputs(
    nf: &NodeFunction,
    nodes: &[NodeInfo],
    vars: &PhaseVars,
    design_maps: &[InputMap],
) -> Vec<InputMap> {
    let nn = nodes.len();
    let ni = &nf.inputs;
    let c = &vars.controls;
    let mut inputs = vec![InputMap::default(); ni.n * nn];
    for k in 0..nn {
        let at = |i: usize| i * nn + k;
        inputs[at(ni.s)] = InputMap::constant(nodes[k].s);
        inputs[at(ni.c)] = InputMap::constant(nodes[k].c);
        inputs[at(ni.t0)] = vars.t0.clone();
        inputs[at(ni.duration)] = vars.duration.clone();
        for (i, &p) in ni.states.iter().enumerate() {
            inputs[at(p)] = vars.states[i][k].clone();
        }
        for (i, &p) in ni.controls.iter().enumerate() {
            inputs[at(p)] = c.values[i][k].clone();
            inputs[at(ni.rates[i])] = c.rates[i][k].clone();
            inputs[at(ni.rates2[i])] = c.rates2[i][k].clone();
        }
        for (i, &p) in ni.algebraics.iter().enumerate() {
            inputs[at(p)] = vars.algebraics[i][k].clone();
        }
        for (i, &p) in ni.designs.iter().enumerate() {
            inputs[at(p)] = design_maps[i].clone();
        }
    }
    inputs
}
