//! The evaluable part of a static block as plain data: wing definitions, vortex-lattice
//! analyses and the primitive values the rest of the model uses.
//!
//! Architecture (issue 4, language side): the non-expression primitives of a static block
//! (`vlm(w, alpha)` fields and the wing's geometric properties) are an external vector
//! function `g(d)` of the design variables feeding the wings. Each primitive used becomes a
//! synthetic design variable `z_j` (a free entry of `Model::designs`) tied to it by an
//! equality row `z_j − g_j(d) = 0` in the NLP (`ocp::external`); everything else in the
//! block (the polar fit, lets, outputs, constraints) is an ordinary IR expression of `z`
//! and `d`. Nothing here evaluates anything.

use crate::diagnostics::Span;
use serde::Serialize;

/// A scalar input of a wing: a value fixed at check time, or a design variable.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Source {
    Const(f64),
    /// Scalar element `i` of `Model::designs`.
    Design(usize),
}

/// A clamped B-spline in the normalised span station `eta = y / (b/2)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplineDef {
    pub points: Vec<Source>,
    pub knots: Vec<f64>,
    pub order: usize,
}

impl SplineDef {
    /// The straight line from `root` to `tip` (order 2 on `[0, 0, 1, 1]`).
    pub fn linear(root: Source, tip: Source) -> Self {
        SplineDef {
            points: vec![root, tip],
            knots: vec![0.0, 0.0, 1.0, 1.0],
            order: 2,
        }
    }
}

/// Spanwise station distribution of a wing mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum WingSpacing {
    Uniform,
    /// `eta_j = sin(π j / (2n))`, clustered at the tip (`spacing = cosine`).
    Cosine,
}

/// `wing NAME { span = …; chord = bspline(…); xshear = …; twist = …; mesh = panels(…) }`.
#[derive(Clone, Debug, Serialize)]
pub struct WingDef {
    /// `block.name`, for messages.
    pub name: String,
    /// Full span `b` (m).
    pub span: Source,
    /// Chord `c(eta)` (m).
    pub chord: SplineDef,
    /// Leading-edge x-shear `s(eta)` (m).
    pub xshear: SplineDef,
    /// Twist `theta(eta)` (rad) about the quarter chord.
    pub twist: SplineDef,
    pub n_span: usize,
    pub n_chord: usize,
    pub spacing: WingSpacing,
    /// `file:line` of the definition, for evaluation errors.
    pub location: String,
    #[serde(skip)]
    pub span_src: Span,
}

/// `let a = vlm(w, alpha = …)`: one analysis of wing `wing` at a fixed angle (rad).
#[derive(Clone, Debug, Serialize)]
pub struct AnalysisDef {
    pub name: String,
    pub wing: usize,
    pub alpha: f64,
}

/// A primitive value of a static block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Primitive {
    /// Projected area of the whole wing (m²), `w.area`.
    Area(usize),
    /// Mean aerodynamic chord (m), `w.mac`.
    Mac(usize),
    /// Aspect ratio `b²/S`, `w.AR`.
    AspectRatio(usize),
    /// Full span (m), `w.span`.
    Span(usize),
    /// Lift coefficient of analysis `i`, `a.CL`.
    Cl(usize),
    /// Trefftz-plane induced drag coefficient, `a.CDi`.
    Cdi(usize),
    /// Near-field induced drag coefficient, `a.CDi_near`.
    CdiNear(usize),
    /// Span efficiency `CL² / (π AR CDi)`, `a.e`.
    Efficiency(usize),
}

/// One primitive used by the model and the synthetic design variable standing for it.
#[derive(Clone, Debug, Serialize)]
pub struct PrimitiveUse {
    pub what: Primitive,
    /// `Model::designs` index of `z`.
    pub design: usize,
    /// `block.a1.CL`, for the equality row's label.
    pub label: String,
}

/// Everything a static block needs evaluated outside the expressions.
#[derive(Clone, Debug, Default, Serialize)]
pub struct StaticEval {
    pub wings: Vec<WingDef>,
    pub analyses: Vec<AnalysisDef>,
    pub uses: Vec<PrimitiveUse>,
}

impl StaticEval {
    /// The design variables the wings read, sorted (the external function's inputs).
    pub fn inputs(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .wings
            .iter()
            .flat_map(|w| {
                std::iter::once(w.span)
                    .chain(w.chord.points.iter().copied())
                    .chain(w.xshear.points.iter().copied())
                    .chain(w.twist.points.iter().copied())
            })
            .filter_map(|s| match s {
                Source::Design(i) => Some(i),
                Source::Const(_) => None,
            })
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}
