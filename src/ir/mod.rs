//! The checked model as plain data: what `semantic` produces and `ocp`, `solve`
//! and the CLI consume. Everything here is in SI units; the unit a user wrote is
//! kept only for display: every variable, parameter and output carries its SI
//! unit's name and a [`DisplayUnit`] (the declared text and its conversion from
//! SI). The one piece of evaluation here is [`ops`], the scalar meaning of each
//! operation on `f64`, which folds constants and which `ad`'s evaluation builds on.
//!
//! Expressions live in one arena ([`ExprArena`]) shared by the whole model, so
//! a phase's equations, a constraint and the objective can refer to the same
//! sub-expression. Leaves are [`VarRef`]s: a reference to a parameter, a design
//! variable or a phase variable.

pub mod display;
pub mod expr;
pub mod ops;
pub mod ptms;
pub mod ptms_graph;
pub mod statics;

pub use display::DisplayUnit;
pub use expr::{BinOp, ExprArena, ExprId, ExprNode, UnOp};
pub use ptms::{
    Component, ComponentSymbol, Connection, EdgeDef, ExternalDef, GraphDef, InstanceDef, PortDef,
    SourceDef, StaticBlock, SymbolKind, VertexDef,
};
pub use statics::{
    AnalysisDef, Primitive, PrimitiveUse, Source, SplineDef, StaticEval, WingDef, WingSpacing,
};

use crate::diagnostics::Span;
use crate::interp::{Table1D, Table2D};
use serde::Serialize;
use std::sync::Arc;

/// What a leaf of an expression refers to. Indices are into the vectors of
/// [`Model`] (for `Param`, `Design`) or of the phase the expression belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum VarRef {
    /// `Model::params[i]` (constants are folded to `ExprNode::Const`).
    Param(usize),
    /// Scalar element `i` of the flattened design vector (`Model::designs`).
    Design(usize),
    /// The phase's time variable.
    Time,
    /// Phase start time `t0` and duration, usable in expressions.
    T0,
    Duration,
    State(usize),
    Control(usize),
    /// First and second time derivative of control `i`.
    ControlRate(usize),
    ControlRate2(usize),
    Algebraic(usize),
    /// Time derivative of state `i` (the right-hand side of its `der` equation),
    /// usable in path constraints (`path der(v) <= 3 [m/s^2]`).
    StateRate(usize),
    /// Input `i` of a [`Function`] (user `fn` parameters in `Model::functions`)
    /// or symbol `i` of a [`Component`] (its parameters, inputs and vertices, in
    /// the order of `Component::symbols`). Never appears in phase equations.
    Arg(usize),
}

/// The initial guess of a phase variable: values at points of the phase's
/// normalised time `s` in [0, 1] (0 at t0, 1 at tf), linear in between and
/// constant beyond the first and last point. One point is a constant, two at
/// 0 and 1 a straight line; `guess [a, b, c]` spaces its points equally, a
/// guess from a table or an earlier solution puts them at its own times.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Guess {
    /// Increasing points of normalised time.
    pub s: Vec<f64>,
    /// The value (SI) at each point.
    pub values: Vec<f64>,
}

impl Guess {
    /// The same value over the whole phase.
    pub fn constant(v: f64) -> Self {
        Guess {
            s: vec![0.0],
            values: vec![v],
        }
    }

    /// A straight line from `a` at t0 to `b` at tf.
    pub fn line(a: f64, b: f64) -> Self {
        Guess {
            s: vec![0.0, 1.0],
            values: vec![a, b],
        }
    }

    /// Values at equally spaced times from t0 to tf (one value: a constant).
    pub fn equally_spaced(values: Vec<f64>) -> Self {
        let n = values.len();
        let s = match n {
            0 | 1 => vec![0.0; n],
            _ => (0..n).map(|i| i as f64 / (n - 1) as f64).collect(),
        };
        Guess { s, values }
    }

    /// Values at the times `t` (increasing), mapped onto the phase: `t[0]`
    /// to t0 and the last time to tf.
    pub fn at_times(t: &[f64], values: Vec<f64>) -> Self {
        let (t0, t1) = (t[0], t[t.len() - 1]);
        let span = t1 - t0;
        let s = t
            .iter()
            .map(|&ti| if span > 0.0 { (ti - t0) / span } else { 0.0 })
            .collect();
        Guess { s, values }
    }

    /// The guess at normalised time `s`.
    pub fn at(&self, s: f64) -> f64 {
        let (p, v) = (&self.s, &self.values);
        let n = v.len();
        if n == 0 {
            return 0.0;
        }
        if n == 1 || s <= p[0] {
            return v[0];
        }
        if s >= p[n - 1] {
            return v[n - 1];
        }
        let k = p.partition_point(|&x| x <= s).clamp(1, n - 1);
        let w = (s - p[k - 1]) / (p[k] - p[k - 1]);
        v[k - 1] + w * (v[k] - v[k - 1])
    }

    /// The guess at t0.
    pub fn start(&self) -> f64 {
        self.at(0.0)
    }

    /// The guess at tf.
    pub fn end(&self) -> f64 {
        self.at(1.0)
    }

    /// The smallest and largest value.
    pub fn range(&self) -> (f64, f64) {
        self.values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

/// A closed interval; `f64::INFINITY` stands for "no bound".
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bounds {
    pub lower: f64,
    pub upper: f64,
}

impl Bounds {
    pub const FREE: Bounds = Bounds {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
    };
    pub fn fixed(v: f64) -> Self {
        Bounds { lower: v, upper: v }
    }
    pub fn is_fixed(&self) -> bool {
        self.lower == self.upper
    }
}

/// A named fixed value that may be overridden (`--set name=value`, `Model::set_param`).
#[derive(Clone, Debug, Serialize)]
pub struct Param {
    pub name: String,
    pub value: f64,
    /// The SI unit of `value` (`W`, `m/s`, `rad` for an angle).
    pub unit: String,
    /// The unit it was declared in, for display.
    pub display: DisplayUnit,
    #[serde(skip)]
    pub span: Span,
}

/// One scalar design variable. A vector `design chord[5]` becomes five entries
/// named `chord[0]` .. `chord[4]` with `group` = "chord" and `index` 0..4.
#[derive(Clone, Debug, Serialize)]
pub struct DesignVar {
    pub name: String,
    pub group: String,
    pub index: Option<usize>,
    pub init: f64,
    pub bounds: Bounds,
    /// Scaling reference (`ref`) and offset (`ref0`): the optimiser sees
    /// `(value − ref0) / reference`.
    pub reference: f64,
    pub ref0: f64,
    /// The SI unit of the values.
    pub unit: String,
    /// The unit it was declared in, for display.
    pub display: DisplayUnit,
    #[serde(skip)]
    pub span: Span,
}

impl DesignVar {
    /// The value of the optimiser's scaled variable `x`.
    pub fn value(&self, x: f64) -> f64 {
        self.ref0 + self.reference * x
    }

    /// The optimiser's scaled variable for the value `v`.
    pub fn scaled(&self, v: f64) -> f64 {
        (v - self.ref0) / self.reference
    }
}

/// Interpolated tables, loaded and validated by `semantic`.
#[derive(Clone, Debug)]
pub enum Table {
    One(Arc<Table1D>),
    Two(Arc<Table2D>),
}

/// A named function of the model, for `mdl derivs` and the embedding API:
/// user `fn`s and the phase right-hand sides.
#[derive(Clone, Debug)]
pub struct Function {
    pub name: String,
    /// Names and leaf references of the inputs, in order.
    pub inputs: Vec<(String, VarRef)>,
    /// Bounds to draw random check points from, one per input (for a user
    /// `fn`, whose arguments have no declared range, [0.5, 2] in SI).
    pub input_bounds: Vec<Bounds>,
    pub outputs: Vec<(String, ExprId)>,
    /// `None` for model-level functions; `Some(i)` when the leaves are phase `i`'s.
    pub phase: Option<usize>,
    pub span: Span,
}

/// `partial d(f)/d(x) = expr`: a hand-derived partial to cross-check with AD.
#[derive(Clone, Debug)]
pub struct DeclaredPartial {
    /// Index into `Model::functions`, and the output and input it differentiates.
    pub function: usize,
    pub output: usize,
    pub input: usize,
    /// The declared derivative, in the leaves of the function's inputs.
    pub value: ExprId,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum TranscriptionKind {
    Radau,
    GaussLobatto,
}

#[derive(Clone, Debug, Serialize)]
pub struct Transcription {
    pub kind: TranscriptionKind,
    pub segments: usize,
    pub order: usize,
    /// Segment ends in [-1, 1] (segments + 1 values), `None` for equal segments.
    pub segment_ends: Option<Vec<f64>>,
    /// The order of every segment (mesh refinement), `None` for `order` in all.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segment_orders: Option<Vec<usize>>,
}

impl Transcription {
    /// The order of every segment.
    pub fn orders(&self) -> Vec<usize> {
        match &self.segment_orders {
            Some(o) if o.len() == self.segments => o.clone(),
            _ => vec![self.order; self.segments],
        }
    }
}

/// Time of a phase: start and duration, each fixed or free within bounds.
#[derive(Clone, Debug, Serialize)]
pub struct TimeSpec {
    pub name: String,
    pub t0: Bounds,
    pub t0_guess: f64,
    pub duration: Bounds,
    pub duration_guess: f64,
    /// Scaling reference of the duration.
    pub reference: f64,
    /// The SI unit of the time: `s`, or `1` for a dimensionless problem.
    pub unit: String,
    /// The unit it was declared in, for display.
    pub display: DisplayUnit,
}

#[derive(Clone, Debug, Serialize)]
pub struct State {
    pub name: String,
    /// The SI unit of the values.
    pub unit: String,
    /// The unit it was declared in, for display.
    pub display: DisplayUnit,
    pub bounds: Bounds,
    /// Value at the initial / final time: fixed, bounded, or free (`Bounds::FREE`).
    pub initial: Bounds,
    pub final_: Bounds,
    /// Initial guess over the phase.
    pub guess: Guess,
    /// Scaling (`ref`, `ref0`): the optimiser sees `(value − ref0) / reference`.
    pub reference: f64,
    pub ref0: f64,
    pub defect_ref: f64,
    /// Right-hand side of `der name = ...`.
    pub rate: ExprId,
    #[serde(skip)]
    pub span: Span,
    /// Where its rate is defined: the `der` equation (a PTMS vertex: its instance).
    pub rate_span: Span,
}

#[derive(Clone, Debug, Serialize)]
pub enum ControlParam {
    /// A value at every node, with value and (optionally) rate continuity
    /// between segments.
    NodeWise {
        continuity: bool,
        rate_continuity: bool,
    },
    /// A clamped B-spline in time with `points` control points of `order`
    /// (4 = cubic); the bounds apply to the control points.
    BSpline { points: usize, order: usize },
}

#[derive(Clone, Debug, Serialize)]
pub struct Control {
    pub name: String,
    /// The SI unit of the values.
    pub unit: String,
    /// The unit it was declared in, for display.
    pub display: DisplayUnit,
    pub bounds: Bounds,
    pub param: ControlParam,
    pub guess: Guess,
    /// Scaling (`ref`, `ref0`): the optimiser sees `(value − ref0) / reference`.
    pub reference: f64,
    pub ref0: f64,
    #[serde(skip)]
    pub span: Span,
}

/// An algebraic variable fixed at every node by `solve name from 0 = residual`.
#[derive(Clone, Debug, Serialize)]
pub struct Algebraic {
    pub name: String,
    /// The SI unit of the values.
    pub unit: String,
    /// The unit it was declared in, for display.
    pub display: DisplayUnit,
    pub bounds: Bounds,
    pub guess: Guess,
    /// Scaling (`ref`, `ref0`): the optimiser sees `(value − ref0) / reference`.
    pub reference: f64,
    pub ref0: f64,
    pub residual: ExprId,
    /// Scaling of the residual equation.
    pub residual_ref: f64,
    #[serde(skip)]
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Where {
    Initial,
    Final,
    /// At every node (a path constraint).
    Path,
}

/// `lower <= expr <= upper` (equal bounds: an equality).
#[derive(Clone, Debug, Serialize)]
pub struct Constraint {
    /// The constraint as written, for messages and `solution.json`.
    pub label: String,
    pub expr: ExprId,
    pub bounds: Bounds,
    pub at: Where,
    /// Scaling reference of the constraint (defaults to 1).
    pub reference: f64,
    #[serde(skip)]
    pub span: Span,
}

#[derive(Clone, Debug, Serialize)]
pub struct Output {
    pub name: String,
    /// The SI unit of the values.
    pub unit: String,
    /// The unit it was declared in (the SI unit when none was), for display.
    pub display: DisplayUnit,
    pub expr: ExprId,
}

#[derive(Clone, Debug, Serialize)]
pub struct Phase {
    pub name: String,
    pub time: TimeSpec,
    pub states: Vec<State>,
    pub controls: Vec<Control>,
    pub algebraics: Vec<Algebraic>,
    pub constraints: Vec<Constraint>,
    /// Named expressions written to the time series (every phase `let` and `output`).
    pub outputs: Vec<Output>,
    pub transcription: Transcription,
    #[serde(skip)]
    pub span: Span,
}

/// One term of the objective, each with the expression arena's leaves of its phase.
#[derive(Clone, Debug, Serialize)]
pub enum ObjectiveTerm {
    /// `weight * expr` evaluated at the initial or final time of `phase`
    /// (`final(climb.m)`, `climb.duration`, `climb.tf`).
    Boundary {
        phase: usize,
        at: Where,
        expr: ExprId,
        weight: f64,
    },
    /// `weight * ∫ expr dt` over `phase` (collocation quadrature).
    Integral {
        phase: usize,
        expr: ExprId,
        weight: f64,
    },
    /// `weight * expr` of design variables and parameters only.
    Static { expr: ExprId, weight: f64 },
}

#[derive(Clone, Debug, Serialize)]
pub struct Objective {
    /// `true` for `maximize` (the terms are then negated by the transcription).
    pub maximize: bool,
    pub terms: Vec<ObjectiveTerm>,
    pub label: String,
    /// The SI unit of the objective's value.
    pub unit: String,
    /// The unit it is shown in: that of the variable when the objective is
    /// one (`final(reentry.theta)` in `deg`), of the phase's time when it is
    /// a time, else the SI unit.
    pub display: DisplayUnit,
    #[serde(skip)]
    pub span: Span,
}

/// Continuity between two phases: `link a.x = b.x`.
#[derive(Clone, Debug, Serialize)]
pub struct Linkage {
    pub from_phase: usize,
    pub from: ExprId,
    pub to_phase: usize,
    pub to: ExprId,
    pub label: String,
}

/// Solver settings written in the model file (`solver { ... }`); every field
/// is optional so the command line and the defaults fill the rest.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SolverSettings {
    pub entries: Vec<(String, SettingValue)>,
}

#[derive(Clone, Debug, Serialize)]
pub enum SettingValue {
    Number(f64),
    Text(String),
    Bool(bool),
}

/// The whole checked model.
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub exprs: ExprArena,
    pub params: Vec<Param>,
    pub designs: Vec<DesignVar>,
    pub tables: Vec<Table>,
    pub functions: Vec<Function>,
    pub partials: Vec<DeclaredPartial>,
    /// Constraints on design variables and parameters (no phase leaves);
    /// their `at` is `Where::Path` and carries no meaning.
    pub constraints: Vec<Constraint>,
    pub phases: Vec<Phase>,
    pub linkages: Vec<Linkage>,
    pub objective: Option<Objective>,
    pub solver: SolverSettings,
    /// PTMS component templates (checked, not assembled).
    pub components: Vec<Component>,
    /// PTMS instance graphs (checked, not assembled).
    pub graphs: Vec<GraphDef>,
    /// Static (design-level) blocks, with their external evaluations.
    pub statics: Vec<StaticBlock>,
}
