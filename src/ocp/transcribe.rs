//! Direct collocation of the phases of a model into a [`StructuredNlp`].
//!
//! Layouts follow Dymos (see `collocation.rs`):
//! - **Radau** (Garg et al. 2010): a segment of order n has n LGR nodes plus
//!   its right end; all n + 1 nodes carry state values (segment ends shared
//!   between neighbours), the first n are collocation nodes, and the defect is
//!   `D x − (dt/dτ) f`.
//! - **Gauss–Lobatto** (Herman & Conway 1996): n LGL nodes, states at the even
//!   nodes; states at the odd (collocation) nodes are extra NLP variables tied
//!   to the Hermite interpolant by equality rows (an equivalent, sparser form of
//!   Dymos' explicit interpolation), and the defect is
//!   `Ad x_d + (dt/dτ)(Bd f_d − f_c)`.
//!
//! Node-wise controls have a value at every node of every segment, with value
//! and rate continuity rows between segments; B-spline controls are clamped
//! B-splines in normalised phase time. Every constraint row is scaled by its
//! reference (`defect_ref`, `ref`), and every variable by its reference.

use super::controls::{node_controls, SparseMatrix};
use super::external::StaticExternal;
use super::grid::{Grid, SegmentScheme};
use super::node_fn::{NodeFnError, NodeFunction};
use super::structured::{Assembly, Block, InputMap, StructuredNlp, OBJECTIVE};
use crate::ad::{Graph, Tape};
use crate::aero::Statics;
use crate::interp::bspline::BSplineBasis;
use crate::ir::{
    Bounds, ControlParam, ExprId, Model, ObjectiveTerm, Phase, Transcription, TranscriptionKind,
    VarRef, Where,
};
use std::collections::HashMap;

/// Why a model could not be transcribed.
#[derive(Debug, thiserror::Error)]
pub enum TranscribeError {
    #[error("phase `{phase}`: {message}")]
    Phase { phase: String, message: String },
    #[error(transparent)]
    NodeFn(#[from] NodeFnError),
    #[error("{0}")]
    Model(String),
}

/// One evaluation node of a phase.
#[derive(Clone, Copy, Debug)]
pub struct NodeInfo {
    pub segment: usize,
    /// Index of the node within its segment.
    pub local: usize,
    /// Normalised phase time in [0, 1].
    pub s: f64,
    /// Half the segment's length in phase tau (dτ_phase/dτ_seg).
    pub c: f64,
    /// Whether a collocation defect is enforced here.
    pub collocation: bool,
}

/// What kind of constraint a group of rows is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum RowKind {
    Defect,
    Interpolation,
    Residual,
    Path,
    Initial,
    Final,
    ControlContinuity,
    RateContinuity,
    Model,
    Link,
}

/// A named group of rows (one constraint of the model, at all its nodes).
#[derive(Clone, Debug)]
pub struct RowGroup {
    pub label: String,
    pub phase: Option<usize>,
    pub kind: RowKind,
    pub rows: Vec<usize>,
    /// The node of each row (phase rows), for reporting.
    pub nodes: Vec<usize>,
}

/// How a phase's quantities map to the NLP variables (assembly indexing,
/// physical units).
pub struct PhaseMap {
    pub name: String,
    pub block: usize,
    pub transcription: Transcription,
    pub nodes: Vec<NodeInfo>,
    /// Nodes in time order without the duplicated segment starts: the rows of
    /// the time series.
    pub unique_nodes: Vec<usize>,
    pub t0: InputMap,
    pub duration: InputMap,
    /// `[state][node]`, `[control][node]`, `[algebraic][node]`.
    pub states: Vec<Vec<InputMap>>,
    pub controls: Vec<Vec<InputMap>>,
    pub algebraics: Vec<Vec<InputMap>>,
    /// For B-spline controls: the basis and the maps of the control points.
    pub bsplines: Vec<Option<(BSplineBasis, Vec<InputMap>)>>,
    pub node_fn: NodeFunction,
    /// Node-function outputs of the objective boundary terms / integrands and
    /// the links, by the index in `extra` / `integrands` given at build time.
    pub quadrature: Vec<f64>,
}

impl PhaseMap {
    /// The block inputs (layout `[input * n_points + node]`) at the full
    /// variable vector `x` (assembly indexing).
    pub fn node_inputs(&self, asm_inputs: &[InputMap], x_full: &[f64]) -> Vec<f64> {
        asm_inputs.iter().map(|m| eval_map(m, x_full)).collect()
    }
}

/// Value of an input map at a full variable vector.
pub fn eval_map(m: &InputMap, x: &[f64]) -> f64 {
    m.constant + m.terms.iter().map(|&(j, c)| c * x[j]).sum::<f64>()
}

/// The transcribed model: the NLP and the maps needed to read a solution.
pub struct Transcribed {
    pub nlp: StructuredNlp,
    pub phases: Vec<PhaseMap>,
    /// Assembly index of each design variable (`Model::designs`).
    pub design_vars: Vec<usize>,
    pub row_groups: Vec<RowGroup>,
    /// The block inputs of each phase's node function (before fixed-variable
    /// elimination), for re-evaluation on the full vector.
    pub phase_inputs: Vec<Vec<InputMap>>,
}

/// Per-phase overrides of the grid (the command line's `--transcription`,
/// `--segments`, `--order`).
#[derive(Clone, Debug, Default)]
pub struct GridOverride {
    pub kind: Option<TranscriptionKind>,
    pub segments: Option<usize>,
    pub order: Option<usize>,
}

impl GridOverride {
    pub fn apply(&self, t: &Transcription) -> Transcription {
        let mut t = t.clone();
        if let Some(k) = self.kind {
            t.kind = k;
        }
        if let Some(s) = self.segments {
            if Some(s) != t.segment_ends.as_ref().map(|e| e.len() - 1) {
                t.segment_ends = None;
            }
            t.segments = s;
        }
        if let Some(o) = self.order {
            t.order = o;
        }
        t
    }
}

fn phase_err(phase: &Phase, message: impl Into<String>) -> TranscribeError {
    TranscribeError::Phase {
        phase: phase.name.clone(),
        message: message.into(),
    }
}

fn scaled_bounds(b: Bounds, reference: f64) -> (f64, f64) {
    (b.lower / reference, b.upper / reference)
}

fn intersect(a: Bounds, b: Bounds) -> Bounds {
    Bounds {
        lower: a.lower.max(b.lower),
        upper: a.upper.min(b.upper),
    }
}

/// Adds a scaled variable (physical value = reference · x̂) and returns its
/// map, or a constant map if the bounds fix it.
fn scaled_var(
    asm: &mut Assembly,
    name: String,
    bounds: Bounds,
    reference: f64,
    guess: f64,
) -> (usize, InputMap) {
    let (lo, hi) = scaled_bounds(bounds, reference);
    let j = asm.add_var(name, lo, hi, guess / reference);
    (j, InputMap::var(j, reference))
}

fn guess_at(g: (f64, f64), s: f64) -> f64 {
    g.0 + s * (g.1 - g.0)
}

/// Transcribes every phase of `model`, its model-level constraints and its
/// objective, with evaluators of its static blocks built for this transcription.
pub fn transcribe(model: &Model, grid: &GridOverride) -> Result<Transcribed, TranscribeError> {
    let statics = Statics::new(model).map_err(|f| TranscribeError::Model(f.error.0))?;
    transcribe_with(model, &statics, grid)
}

/// [`transcribe`] with the evaluators of the static blocks built already (shared, e.g.
/// those of the loaded model, [`crate::aero::Statics::prepare`]).
pub fn transcribe_with(
    model: &Model,
    statics: &Statics,
    grid: &GridOverride,
) -> Result<Transcribed, TranscribeError> {
    let objective = model.objective.as_ref().ok_or_else(|| {
        TranscribeError::Model("the model has no objective (`minimize` or `maximize`)".into())
    })?;
    let sign = if objective.maximize { -1.0 } else { 1.0 };
    let mut asm = Assembly::default();
    let mut row_groups: Vec<RowGroup> = vec![];

    // Design variables first.
    let design_vars: Vec<usize> = model
        .designs
        .iter()
        .map(|d| {
            let (lo, hi) = scaled_bounds(d.bounds, d.reference);
            asm.add_var(d.name.clone(), lo, hi, d.init / d.reference)
        })
        .collect();
    let design_maps: Vec<InputMap> = model
        .designs
        .iter()
        .zip(&design_vars)
        .map(|(d, &j)| InputMap::var(j, d.reference))
        .collect();

    // Objective terms and links, gathered per phase.
    let np = model.phases.len();
    let mut extra: Vec<Vec<ExprId>> = vec![vec![]; np];
    let mut integrands: Vec<Vec<ExprId>> = vec![vec![]; np];
    // (phase, extra index, at, weight)
    let mut obj_boundary: Vec<(usize, usize, Where, f64)> = vec![];
    let mut obj_integral: Vec<(usize, usize, f64)> = vec![];
    let mut static_terms: Vec<(ExprId, f64)> = vec![];
    for term in &objective.terms {
        match term {
            ObjectiveTerm::Boundary {
                phase,
                at,
                expr,
                weight,
            } => {
                extra[*phase].push(*expr);
                obj_boundary.push((*phase, extra[*phase].len() - 1, *at, *weight));
            }
            ObjectiveTerm::Integral {
                phase,
                expr,
                weight,
            } => {
                integrands[*phase].push(*expr);
                obj_integral.push((*phase, integrands[*phase].len() - 1, *weight));
            }
            ObjectiveTerm::Static { expr, weight } => static_terms.push((*expr, *weight)),
        }
    }
    let mut link_ends: Vec<(usize, usize, usize, usize, String)> = vec![];
    for l in &model.linkages {
        extra[l.from_phase].push(l.from);
        let a = extra[l.from_phase].len() - 1;
        extra[l.to_phase].push(l.to);
        let b = extra[l.to_phase].len() - 1;
        link_ends.push((l.from_phase, a, l.to_phase, b, l.label.clone()));
    }

    let mut phases = vec![];
    let mut phase_inputs = vec![];
    for (pi, phase) in model.phases.iter().enumerate() {
        let (map, inputs) = transcribe_phase(
            model,
            pi,
            phase,
            &grid.apply(&phase.transcription),
            &design_maps,
            &extra[pi],
            &integrands[pi],
            &mut asm,
            &mut row_groups,
        )?;
        phases.push(map);
        phase_inputs.push(inputs);
    }

    // Objective couplings.
    for &(p, e, at, w) in &obj_boundary {
        let pm = &phases[p];
        let k = if at == Where::Initial {
            0
        } else {
            pm.nodes.len() - 1
        };
        asm.couple(
            OBJECTIVE,
            pm.block,
            k,
            pm.node_fn.outputs.extra[e],
            sign * w,
        );
    }
    for &(p, e, w) in &obj_integral {
        let pm = &phases[p];
        for (k, &q) in pm.quadrature.iter().enumerate() {
            asm.couple(
                OBJECTIVE,
                pm.block,
                k,
                pm.node_fn.outputs.integrands[e],
                sign * w * q,
            );
        }
    }
    // Links: final value of one phase = initial value of the next.
    for (pa, a, pb, b, label) in link_ends {
        let r = asm.add_row(format!("link {label}"), 0.0, 0.0);
        let (ma, mb) = (&phases[pa], &phases[pb]);
        asm.couple(
            r,
            ma.block,
            ma.nodes.len() - 1,
            ma.node_fn.outputs.extra[a],
            1.0,
        );
        asm.couple(r, mb.block, 0, mb.node_fn.outputs.extra[b], -1.0);
        row_groups.push(RowGroup {
            label,
            phase: None,
            kind: RowKind::Link,
            rows: vec![r],
            nodes: vec![],
        });
    }

    // Model-level constraints and static objective terms: one block, one point.
    if !model.constraints.is_empty() || !static_terms.is_empty() {
        let mut graph = Graph::new();
        let mut leaves: HashMap<VarRef, crate::ad::NodeId> = HashMap::new();
        for i in 0..model.designs.len() {
            leaves.insert(VarRef::Design(i), graph.input(i));
        }
        for (i, p) in model.params.iter().enumerate() {
            leaves.insert(VarRef::Param(i), graph.constant(p.value));
        }
        let nan = graph.constant(f64::NAN);
        let mut bad: Option<VarRef> = None;
        let mut memo = HashMap::new();
        let mut outs = vec![];
        let exprs: Vec<ExprId> = model
            .constraints
            .iter()
            .map(|c| c.expr)
            .chain(static_terms.iter().map(|t| t.0))
            .collect();
        for e in exprs {
            let mut leaf = |v: VarRef| {
                *leaves.get(&v).unwrap_or_else(|| {
                    bad.get_or_insert(v);
                    &nan
                })
            };
            let n = graph
                .try_import(&model.exprs, e, &model.tables, &mut leaf, &mut memo)
                .map_err(|e| TranscribeError::Model(e.to_string()))?;
            outs.push(n);
        }
        if let Some(v) = bad {
            return Err(TranscribeError::Model(format!(
                "a model-level constraint or objective term uses {v:?}, which is only defined inside a phase"
            )));
        }
        let tape = Tape::compile(&graph, model.designs.len(), &outs);
        let block = asm.blocks.len();
        asm.blocks
            .push(Block::new("model", tape, 1, design_maps.clone()));
        for (o, c) in model.constraints.iter().enumerate() {
            let r = asm.add_row(
                c.label.clone(),
                c.bounds.lower / c.reference,
                c.bounds.upper / c.reference,
            );
            asm.couple(r, block, 0, o, 1.0 / c.reference);
            row_groups.push(RowGroup {
                label: c.label.clone(),
                phase: None,
                kind: RowKind::Model,
                rows: vec![r],
                nodes: vec![],
            });
        }
        for (t, &(_, w)) in static_terms.iter().enumerate() {
            asm.couple(OBJECTIVE, block, 0, model.constraints.len() + t, sign * w);
        }
    }

    add_static_blocks(
        model,
        statics,
        &design_vars,
        &design_maps,
        &mut asm,
        &mut row_groups,
    )?;

    Ok(Transcribed {
        nlp: StructuredNlp::new(asm),
        phases,
        design_vars,
        row_groups,
        phase_inputs,
    })
}

/// The static blocks: one external block per static block with primitives, its inputs the
/// design variables feeding its wings, and one equality row `z_j / ref_j − g_j(d) / ref_j = 0`
/// per primitive (`ir::statics`).
fn add_static_blocks(
    model: &Model,
    statics: &Statics,
    design_vars: &[usize],
    design_maps: &[InputMap],
    asm: &mut Assembly,
    groups: &mut Vec<RowGroup>,
) -> Result<(), TranscribeError> {
    for (k, s) in model.statics.iter().enumerate() {
        if s.eval.uses.is_empty() {
            continue;
        }
        let ev = statics.block(k).cloned().ok_or_else(|| {
            TranscribeError::Model(format!("static block `{}` has no evaluator", s.name))
        })?;
        let inputs: Vec<InputMap> = ev
            .inputs()
            .iter()
            .map(|&i| design_maps[i].clone())
            .collect();
        let block = asm.blocks.len();
        asm.blocks.push(Block::external(
            format!("static {}", s.name),
            Box::new(StaticExternal::new(ev)),
            1,
            inputs,
        ));
        for (o, u) in s.eval.uses.iter().enumerate() {
            let d = &model.designs[u.design];
            let label = format!("{} = vlm/wing value", u.label);
            let r = asm.add_row(label.clone(), 0.0, 0.0);
            asm.linear(r, design_vars[u.design], 1.0);
            asm.couple(r, block, 0, o, -1.0 / d.reference);
            groups.push(RowGroup {
                label,
                phase: None,
                kind: RowKind::Model,
                rows: vec![r],
                nodes: vec![],
            });
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn transcribe_phase(
    model: &Model,
    pi: usize,
    phase: &Phase,
    tr: &Transcription,
    design_maps: &[InputMap],
    extra: &[ExprId],
    integrands: &[ExprId],
    asm: &mut Assembly,
    groups: &mut Vec<RowGroup>,
) -> Result<(PhaseMap, Vec<InputMap>), TranscribeError> {
    let pname = &phase.name;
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
    let grid = Grid::new(tr.kind, nseg, tr.order, ends.as_deref())
        .map_err(|e| phase_err(phase, e.to_string()))?;
    let scheme = &grid.scheme;
    let nloc = grid.nodes_per_segment;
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
    let nn = nodes.len();
    let node_of = |j: usize, l: usize| j * nloc + l;
    let unique_nodes: Vec<usize> = (0..nn)
        .filter(|&k| !(nodes[k].local == 0 && nodes[k].segment > 0))
        .collect();

    // Time.
    let time = &phase.time;
    let tref = if time.reference > 0.0 {
        time.reference
    } else {
        1.0
    };
    let (_, t0) = scaled_var(asm, format!("{pname}.t0"), time.t0, tref, time.t0_guess);
    let (_, duration) = scaled_var(
        asm,
        format!("{pname}.duration"),
        time.duration,
        tref,
        time.duration_guess,
    );

    // States.
    let mut states: Vec<Vec<InputMap>> = vec![];
    for st in &phase.states {
        let r = st.reference;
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
                guess_at(st.guess, nodes[k].s)
            };
            scaled_var(asm, format!("{pname}.{}[{k}]", st.name), b, r, g).1
        };
        for j in 0..nseg {
            for l in 0..nloc {
                let k = node_of(j, l);
                if l == 0 && j > 0 {
                    // Shared with the previous segment's last node.
                    per_node[k] = per_node[node_of(j - 1, nloc - 1)].clone();
                    continue;
                }
                per_node[k] = Some(add_state_var(k, asm));
            }
        }
        states.push(
            per_node
                .into_iter()
                .map(|m| m.expect("every node has a state map"))
                .collect(),
        );
    }

    // Controls.
    let mut controls: Vec<Vec<InputMap>> = vec![];
    let mut raw1: Vec<Vec<InputMap>> = vec![];
    let mut raw2: Vec<Vec<InputMap>> = vec![];
    let node_mats = node_controls(&grid).map_err(|e| phase_err(phase, e.to_string()))?;
    let by_row = |m: &SparseMatrix| -> Vec<Vec<(usize, f64)>> {
        let mut rows = vec![vec![]; m.nrows];
        for &(r, c, v) in &m.entries {
            rows[r].push((c, v));
        }
        rows
    };
    let (cval, crate1, crate2) = (
        by_row(&node_mats.value),
        by_row(&node_mats.rate),
        by_row(&node_mats.rate2),
    );
    let (cont_v, cont_r) = (
        by_row(&node_mats.value_continuity),
        by_row(&node_mats.rate_continuity),
    );
    let mut needs_duplicates = false;
    let mut bsplines = vec![];
    for ctl in &phase.controls {
        let r = ctl.reference;
        match &ctl.param {
            ControlParam::NodeWise {
                continuity,
                rate_continuity,
            } => {
                // Dymos' layout: values at the control input nodes of each
                // segment (Radau: the n collocation nodes; Gauss–Lobatto: all
                // nodes, shared at segment ends), interpolated to every node.
                if !continuity {
                    needs_duplicates = true;
                }
                let vars: Vec<usize> = (0..node_mats.num_inputs)
                    .map(|q| {
                        let k = grid.control_input[q];
                        let g = guess_at(ctl.guess, nodes[k].s);
                        scaled_var(asm, format!("{pname}.{}[{q}]", ctl.name), ctl.bounds, r, g).0
                    })
                    .collect();
                // du/dτ_seg = (c/2) du/ds.
                let map = |rows: &Vec<Vec<(usize, f64)>>, k: usize, scale: f64| InputMap {
                    constant: 0.0,
                    terms: rows[k]
                        .iter()
                        .map(|&(q, v)| (vars[q], v * scale * r))
                        .collect(),
                };
                controls.push((0..nn).map(|k| map(&cval, k, 1.0)).collect());
                raw1.push((0..nn).map(|k| map(&crate1, k, nodes[k].c / 2.0)).collect());
                raw2.push(
                    (0..nn)
                        .map(|k| map(&crate2, k, (nodes[k].c / 2.0).powi(2)))
                        .collect(),
                );
                bsplines.push(None);
                let mut continuity_rows =
                    |rows: &Vec<Vec<(usize, f64)>>,
                     what: &str,
                     kind: RowKind,
                     asm: &mut Assembly| {
                        for (j, row) in rows.iter().enumerate() {
                            let rr = asm.add_row(
                                format!("{pname}: {} {what} at segment {}", ctl.name, j + 1),
                                0.0,
                                0.0,
                            );
                            for &(q, v) in row {
                                asm.linear(rr, vars[q], v);
                            }
                            groups.push(RowGroup {
                                label: format!("{} {what}", ctl.name),
                                phase: Some(pi),
                                kind,
                                rows: vec![rr],
                                nodes: vec![node_of(j, nloc - 1)],
                            });
                        }
                    };
                if *continuity {
                    continuity_rows(&cont_v, "value continuity", RowKind::ControlContinuity, asm);
                }
                if *rate_continuity {
                    continuity_rows(&cont_r, "rate continuity", RowKind::RateContinuity, asm);
                }
            }
            ControlParam::BSpline { points, order } => {
                let basis = BSplineBasis::clamped_uniform(*points, *order)
                    .map_err(|e| phase_err(phase, format!("control `{}`: {e}", ctl.name)))?;
                let vars: Vec<usize> = (0..*points)
                    .map(|p| {
                        let s = if *points > 1 {
                            p as f64 / (*points - 1) as f64
                        } else {
                            0.0
                        };
                        scaled_var(
                            asm,
                            format!("{pname}.{}.cp[{p}]", ctl.name),
                            ctl.bounds,
                            r,
                            guess_at(ctl.guess, s),
                        )
                        .0
                    })
                    .collect();
                let mk = |k: usize, d: usize| -> InputMap {
                    let scale = (nodes[k].c / 2.0).powi(d as i32);
                    let (first, vals) = basis.eval_sparse(nodes[k].s, d);
                    InputMap {
                        constant: 0.0,
                        terms: vals
                            .iter()
                            .enumerate()
                            .filter(|(_, v)| **v != 0.0)
                            .map(|(i, v)| (vars[first + i], v * scale * r))
                            .collect(),
                    }
                };
                controls.push((0..nn).map(|k| mk(k, 0)).collect());
                raw1.push((0..nn).map(|k| mk(k, 1)).collect());
                raw2.push((0..nn).map(|k| mk(k, 2)).collect());
                bsplines.push(Some((
                    basis.clone(),
                    vars.iter().map(|&j| InputMap::var(j, r)).collect(),
                )));
            }
        }
    }

    // Algebraic variables.
    let algebraics: Vec<Vec<InputMap>> = phase
        .algebraics
        .iter()
        .map(|a| {
            (0..nn)
                .map(|k| {
                    let g = guess_at(a.guess, nodes[k].s);
                    scaled_var(
                        asm,
                        format!("{pname}.{}[{k}]", a.name),
                        a.bounds,
                        a.reference,
                        g,
                    )
                    .1
                })
                .collect()
        })
        .collect();

    // The node function and its block.
    let nf = NodeFunction::build(model, phase, extra, integrands)?;
    let ni = &nf.inputs;
    let mut inputs = vec![InputMap::default(); ni.n * nn];
    for k in 0..nn {
        let at = |i: usize| i * nn + k;
        inputs[at(ni.s)] = InputMap::constant(nodes[k].s);
        inputs[at(ni.c)] = InputMap::constant(nodes[k].c);
        inputs[at(ni.t0)] = t0.clone();
        inputs[at(ni.duration)] = duration.clone();
        for (i, &p) in ni.states.iter().enumerate() {
            inputs[at(p)] = states[i][k].clone();
        }
        for (i, &p) in ni.controls.iter().enumerate() {
            inputs[at(p)] = controls[i][k].clone();
            inputs[at(ni.rates[i])] = raw1[i][k].clone();
            inputs[at(ni.rates2[i])] = raw2[i][k].clone();
        }
        for (i, &p) in ni.algebraics.iter().enumerate() {
            inputs[at(p)] = algebraics[i][k].clone();
        }
        for (i, &p) in ni.designs.iter().enumerate() {
            inputs[at(p)] = design_maps[i].clone();
        }
    }
    let block = asm.blocks.len();
    let tape = nf.tape.clone();
    asm.blocks
        .push(Block::new(pname.clone(), tape, nn, inputs.clone()));
    let out = nf.outputs.clone();

    // Collocation defects.
    for (i, st) in phase.states.iter().enumerate() {
        let dref = if st.defect_ref > 0.0 {
            st.defect_ref
        } else {
            st.reference
        };
        let g = out.scaled_rates[i];
        let mut rows = vec![];
        let mut rnodes = vec![];
        let mut irows = vec![];
        let mut inodes = vec![];
        for j in 0..nseg {
            match scheme {
                SegmentScheme::Radau(rs) => {
                    for l in 0..rs.order {
                        let k = node_of(j, l);
                        let row = asm.add_row(
                            format!("{pname}: defect of {} at node {k}", st.name),
                            0.0,
                            0.0,
                        );
                        for m in 0..nloc {
                            add_map(asm, row, &states[i][node_of(j, m)], rs.d[(l, m)] / dref);
                        }
                        asm.couple(row, block, k, g, -1.0 / dref);
                        rows.push(row);
                        rnodes.push(k);
                    }
                }
                SegmentScheme::Lobatto(lo) => {
                    let h = &lo.hermite;
                    for (e, &l) in lo.col.iter().enumerate() {
                        let k = node_of(j, l);
                        // Interpolation: x_c − Ai x_d − Bi g_d = 0 (scaled by the state ref).
                        let row = asm.add_row(
                            format!("{pname}: interpolation of {} at node {k}", st.name),
                            0.0,
                            0.0,
                        );
                        let r = st.reference;
                        add_map(asm, row, &states[i][k], 1.0 / r);
                        for (m, &ld) in lo.disc.iter().enumerate() {
                            let kd = node_of(j, ld);
                            add_map(asm, row, &states[i][kd], -h.ai[(e, m)] / r);
                            asm.couple(row, block, kd, g, -h.bi[(e, m)] / r);
                        }
                        irows.push(row);
                        inodes.push(k);
                        // Defect: Ad x_d + Bd g_d − g_c = 0.
                        let row = asm.add_row(
                            format!("{pname}: defect of {} at node {k}", st.name),
                            0.0,
                            0.0,
                        );
                        for (m, &ld) in lo.disc.iter().enumerate() {
                            let kd = node_of(j, ld);
                            add_map(asm, row, &states[i][kd], h.ad[(e, m)] / dref);
                            asm.couple(row, block, kd, g, h.bd[(e, m)] / dref);
                        }
                        asm.couple(row, block, k, g, -1.0 / dref);
                        rows.push(row);
                        rnodes.push(k);
                    }
                }
            }
        }
        groups.push(RowGroup {
            label: format!("der {}", st.name),
            phase: Some(pi),
            kind: RowKind::Defect,
            rows,
            nodes: rnodes,
        });
        if !irows.is_empty() {
            groups.push(RowGroup {
                label: format!("{} interpolation", st.name),
                phase: Some(pi),
                kind: RowKind::Interpolation,
                rows: irows,
                nodes: inodes,
            });
        }
    }

    // DAE residuals at every node.
    for (a, alg) in phase.algebraics.iter().enumerate() {
        let rr = if alg.residual_ref > 0.0 {
            alg.residual_ref
        } else {
            1.0
        };
        let mut rows = vec![];
        for k in 0..nn {
            let row = asm.add_row(
                format!("{pname}: residual of {} at node {k}", alg.name),
                0.0,
                0.0,
            );
            asm.couple(row, block, k, out.residuals[a], 1.0 / rr);
            rows.push(row);
        }
        groups.push(RowGroup {
            label: format!("solve {}", alg.name),
            phase: Some(pi),
            kind: RowKind::Residual,
            rows,
            nodes: (0..nn).collect(),
        });
    }

    // Path and boundary constraints.
    let path_nodes: Vec<usize> = if needs_duplicates {
        (0..nn).collect()
    } else {
        unique_nodes.clone()
    };
    for (ci, con) in phase.constraints.iter().enumerate() {
        let cref = if con.reference > 0.0 {
            con.reference
        } else {
            1.0
        };
        let (lo, hi) = (con.bounds.lower / cref, con.bounds.upper / cref);
        let (kind, at): (RowKind, Vec<usize>) = match con.at {
            Where::Path => (RowKind::Path, path_nodes.clone()),
            Where::Initial => (RowKind::Initial, vec![0]),
            Where::Final => (RowKind::Final, vec![nn - 1]),
        };
        let mut rows = vec![];
        for &k in &at {
            let row = asm.add_row(format!("{pname}: {} at node {k}", con.label), lo, hi);
            asm.couple(row, block, k, out.constraints[ci], 1.0 / cref);
            rows.push(row);
        }
        groups.push(RowGroup {
            label: con.label.clone(),
            phase: Some(pi),
            kind,
            rows,
            nodes: at,
        });
    }

    // Quadrature weights of the phase in segment tau (the integrand output
    // already carries dt/dτ_seg).
    let quadrature: Vec<f64> = nodes
        .iter()
        .enumerate()
        .map(|(k, n)| grid.quadrature_weights[k] / n.c)
        .collect();

    Ok((
        PhaseMap {
            name: pname.clone(),
            block,
            transcription: tr.clone(),
            nodes,
            unique_nodes,
            t0,
            duration,
            states,
            controls,
            algebraics,
            bsplines,
            node_fn: nf,
            quadrature,
        },
        inputs,
    ))
}

/// `row += factor · map` (the map's constant goes into the row's bounds).
fn add_map(asm: &mut Assembly, row: usize, map: &InputMap, factor: f64) {
    for &(j, c) in &map.terms {
        asm.linear(row, j, c * factor);
    }
    if map.constant != 0.0 {
        let shift = map.constant * factor;
        let r = &mut asm.rows[row];
        r.lower -= shift;
        r.upper -= shift;
    }
}
