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

//!
//! The steps, in the order the NLP's variables and rows are laid out: the
//! design variables, each phase (`phase.rs`: its variables and node block;
//! `rows.rs`: its defects, residuals and constraints), the objective's
//! couplings, the links between phases, the model-level block and the
//! static blocks.

mod phase;
mod rows;

use super::external::StaticExternal;
use super::node_fn::{NodeFnError, NodeFunction};
use super::structured::{Assembly, Block, InputMap, StructuredNlp, OBJECTIVE};
use crate::ad::{Graph, Tape};
use crate::aero::Statics;
use crate::interp::bspline::BSplineBasis;
use crate::ir::{
    Bounds, ExprId, Model, Objective, ObjectiveTerm, Phase, Transcription, TranscriptionKind,
    VarRef, Where,
};
use phase::{transcribe_phase, PhaseSpec};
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
    /// The phase's grid (segments, their orders and nodes).
    pub grid: crate::ocp::grid::Grid,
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

/// Overrides of the grid: the command line's `--transcription`,
/// `--segments`, `--order` for every phase, and whole transcriptions of
/// single phases (a refined mesh) over those.
#[derive(Clone, Debug, Default)]
pub struct GridOverride {
    pub kind: Option<TranscriptionKind>,
    pub segments: Option<usize>,
    pub order: Option<usize>,
    /// `phases[i]`: the transcription of phase i, if given.
    pub phases: Vec<Option<Transcription>>,
}

impl GridOverride {
    /// The transcription of phase `index` declared as `t`.
    pub fn for_phase(&self, index: usize, t: &Transcription) -> Transcription {
        match self.phases.get(index) {
            Some(Some(given)) => given.clone(),
            _ => self.apply(t),
        }
    }

    pub fn apply(&self, t: &Transcription) -> Transcription {
        let mut t = t.clone();
        if let Some(k) = self.kind {
            t.kind = k;
        }
        if let Some(s) = self.segments {
            if Some(s) != t.segment_ends.as_ref().map(|e| e.len() - 1) {
                t.segment_ends = None;
            }
            if s != t.segments {
                t.segment_orders = None;
            }
            t.segments = s;
        }
        if let Some(o) = self.order {
            t.order = o;
            t.segment_orders = None;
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

/// The bounds of the scaled variable `(value − ref0) / reference`.
fn scaled_bounds(b: Bounds, reference: f64, ref0: f64) -> (f64, f64) {
    ((b.lower - ref0) / reference, (b.upper - ref0) / reference)
}

fn intersect(a: Bounds, b: Bounds) -> Bounds {
    Bounds {
        lower: a.lower.max(b.lower),
        upper: a.upper.min(b.upper),
    }
}

/// Adds a scaled variable (physical value = ref0 + reference · x̂, `scale`
/// is `(reference, ref0)`) and returns its index and map.
fn scaled_var(
    asm: &mut Assembly,
    name: String,
    bounds: Bounds,
    scale: (f64, f64),
    guess: f64,
) -> (usize, InputMap) {
    let (reference, ref0) = scale;
    let (lo, hi) = scaled_bounds(bounds, reference, ref0);
    let j = asm.add_var(name, lo, hi, (guess - ref0) / reference);
    (j, InputMap::affine(j, reference, ref0))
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
            let (lo, hi) = scaled_bounds(d.bounds, d.reference, d.ref0);
            asm.add_var(d.name.clone(), lo, hi, d.scaled(d.init))
        })
        .collect();
    let design_maps: Vec<InputMap> = model
        .designs
        .iter()
        .zip(&design_vars)
        .map(|(d, &j)| InputMap::affine(j, d.reference, d.ref0))
        .collect();

    let terms = Terms::gather(model, objective);
    let mut phases = vec![];
    let mut phase_inputs = vec![];
    for (pi, phase) in model.phases.iter().enumerate() {
        let spec = PhaseSpec {
            model,
            index: pi,
            phase,
            transcription: grid.for_phase(pi, &phase.transcription),
            design_maps: &design_maps,
            extra: &terms.extra[pi],
            integrands: &terms.integrands[pi],
        };
        let (map, inputs) = transcribe_phase(&spec, &mut asm, &mut row_groups)?;
        phases.push(map);
        phase_inputs.push(inputs);
    }
    terms.couple_objective(&phases, sign, &mut asm);
    terms.add_links(&phases, &mut asm, &mut row_groups);
    if !model.constraints.is_empty() || !terms.statics.is_empty() {
        let level = ModelLevel {
            model,
            statics: &terms.statics,
            sign,
            design_maps: &design_maps,
        };
        level.add_block(&mut asm, &mut row_groups)?;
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

/// The objective's terms and the links, as the node-function outputs of
/// the phases they read.
struct Terms {
    /// `[phase]`: the extra outputs and the integrands of its node function.
    extra: Vec<Vec<ExprId>>,
    integrands: Vec<Vec<ExprId>>,
    /// `(phase, extra index, at, weight)`.
    boundary: Vec<(usize, usize, Where, f64)>,
    /// `(phase, integrand index, weight)`.
    integral: Vec<(usize, usize, f64)>,
    /// Terms on the design variables only: `(expression, weight)`.
    statics: Vec<(ExprId, f64)>,
    /// `(from phase, extra index, to phase, extra index, label)`.
    links: Vec<(usize, usize, usize, usize, String)>,
}

impl Terms {
    fn gather(model: &Model, objective: &Objective) -> Self {
        let np = model.phases.len();
        let mut t = Terms {
            extra: vec![vec![]; np],
            integrands: vec![vec![]; np],
            boundary: vec![],
            integral: vec![],
            statics: vec![],
            links: vec![],
        };
        for term in &objective.terms {
            match term {
                ObjectiveTerm::Boundary {
                    phase,
                    at,
                    expr,
                    weight,
                } => {
                    t.extra[*phase].push(*expr);
                    t.boundary
                        .push((*phase, t.extra[*phase].len() - 1, *at, *weight));
                }
                ObjectiveTerm::Integral {
                    phase,
                    expr,
                    weight,
                } => {
                    t.integrands[*phase].push(*expr);
                    t.integral
                        .push((*phase, t.integrands[*phase].len() - 1, *weight));
                }
                ObjectiveTerm::Static { expr, weight } => t.statics.push((*expr, *weight)),
            }
        }
        for l in &model.linkages {
            t.extra[l.from_phase].push(l.from);
            let a = t.extra[l.from_phase].len() - 1;
            t.extra[l.to_phase].push(l.to);
            let b = t.extra[l.to_phase].len() - 1;
            t.links
                .push((l.from_phase, a, l.to_phase, b, l.label.clone()));
        }
        t
    }

    /// The objective's boundary and integral terms as couplings.
    fn couple_objective(&self, phases: &[PhaseMap], sign: f64, asm: &mut Assembly) {
        for &(p, e, at, w) in &self.boundary {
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
        for &(p, e, w) in &self.integral {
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
    }

    /// Links: final value of one phase = initial value of the next.
    fn add_links(&self, phases: &[PhaseMap], asm: &mut Assembly, groups: &mut Vec<RowGroup>) {
        for (pa, a, pb, b, label) in &self.links {
            let r = asm.add_row(format!("link {label}"), 0.0, 0.0);
            let (ma, mb) = (&phases[*pa], &phases[*pb]);
            asm.couple(
                r,
                ma.block,
                ma.nodes.len() - 1,
                ma.node_fn.outputs.extra[*a],
                1.0,
            );
            asm.couple(r, mb.block, 0, mb.node_fn.outputs.extra[*b], -1.0);
            groups.push(RowGroup {
                label: label.clone(),
                phase: None,
                kind: RowKind::Link,
                rows: vec![r],
                nodes: vec![],
            });
        }
    }
}

/// The model-level constraints and the static objective terms: one block
/// over the design variables, one point.
struct ModelLevel<'a> {
    model: &'a Model,
    statics: &'a [(ExprId, f64)],
    sign: f64,
    design_maps: &'a [InputMap],
}

impl ModelLevel<'_> {
    /// The block, a row per constraint and the objective's couplings.
    fn add_block(
        &self,
        asm: &mut Assembly,
        groups: &mut Vec<RowGroup>,
    ) -> Result<(), TranscribeError> {
        let model = self.model;
        let tape = self.tape()?;
        let block = asm.blocks.len();
        asm.blocks
            .push(Block::new("model", tape, 1, self.design_maps.to_vec()));
        for (o, c) in model.constraints.iter().enumerate() {
            let r = asm.add_row(
                c.label.clone(),
                c.bounds.lower / c.reference,
                c.bounds.upper / c.reference,
            );
            asm.couple(r, block, 0, o, 1.0 / c.reference);
            groups.push(RowGroup {
                label: c.label.clone(),
                phase: None,
                kind: RowKind::Model,
                rows: vec![r],
                nodes: vec![],
            });
        }
        for (t, &(_, w)) in self.statics.iter().enumerate() {
            asm.couple(
                OBJECTIVE,
                block,
                0,
                model.constraints.len() + t,
                self.sign * w,
            );
        }
        Ok(())
    }

    /// The tape of the constraints' expressions, then the static terms'.
    fn tape(&self) -> Result<Tape, TranscribeError> {
        let model = self.model;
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
            .chain(self.statics.iter().map(|t| t.0))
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
        Ok(Tape::compile(&graph, model.designs.len(), &outs))
    }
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
