//! The evaluator of a static block: `g(d)`, the vortex-lattice primitives of its wings as
//! a function of the design variables feeding them (see [`crate::ir::statics`]).
//!
//! Where the glue lives: here, in `aero`, reading the IR's plain data of a static block
//! ([`crate::ir::StaticEval`]: wings, analyses, the primitives used) and nothing else of
//! the language; `ir` never imports `aero`. The evaluator is immutable and shared
//! ([`Statics`], one `Arc` per block, built once when a model is loaded): the NLP wraps it
//! with its caches (`ocp::external`), the wing sweep reads its meshes.
//!
//! - Values: the wing sections from the B-splines of chord, x-shear and twist in
//!   `eta = y / (b/2)` (leading edge `x_le = 0.25 (c(0) − c(eta)) + s(eta)`,
//!   `spec/explorer.md` §1), [`Mesh::from_sections`], one [`Vlm`] per wing (one
//!   factorisation) and one [`Vlm::analyse`] per analysis.
//! - Jacobian: exact, forward mode with num-dual `DualSVec64<N>` carrying all inputs at
//!   once (`N` padded to 4, 8, 12 or 16, blocks of 16 beyond) through [`FastVlm`]: the
//!   geometry and outputs are `O(N)` dual work, the `O(N²)` influence matrix and its
//!   derivatives are `f64` ([`super::fast_vlm`]). A block using the near-field drag goes
//!   through [`Vlm`] over the duals (every kernel in dual arithmetic), which is also the
//!   reference of the tests ([`StaticEvaluator::eval_jacobian_reference`]).
//! - Second derivatives of every output: exact, by seeding the inputs themselves as
//!   `Dual2SVec64<K>` (`K` = 8 or 16) — the chord, x-shear and twist B-splines, the span,
//!   everything upstream of the mesh is second-order dual arithmetic, which is exact
//!   because the sections are linear in the control points (`Bᵀ H B` is implicit) — and
//!   [`SecondOrderVlm`] (second-order adjoint, [`super::hessian`]) for CL and CDi; the span
//!   efficiency `e = CL²/(π AR CDi)` and the geometric primitives by second-order dual
//!   arithmetic on those. Not covered, so finite differences of the exact Jacobian
//!   (`H e_k ≈ (J(x + h e_k) − J(x)) / h`, `h = 1e-6 max(1, |x_k|)`, about 1e-6 relative,
//!   symmetrised, `n` extra Jacobians): more than [`MAX_EXACT_HESSIAN_INPUTS`] inputs, or
//!   a near-field drag primitive in the block. The exact path is the default: one
//!   second-order sweep gives every output's tensor exactly, where the differences need
//!   `n` more Jacobians and are accurate to about 1e-6.

use super::{
    AeroError, FastVlm, LinearSolveDual, Mesh, SecondOrderVlm, Sections, Spacing, Vlm, VlmSolution,
};
use crate::interp::bspline::BSplineBasis;
use crate::ir::{Model, Primitive, Source, SplineDef, StaticEval, WingDef, WingSpacing};
use num_dual::{Dual2SVec64, DualNum, DualSVec64};
use std::sync::Arc;

/// The largest number of inputs whose Hessian is exact (second-order path); beyond it, or
/// with a near-field drag primitive, finite differences of the Jacobian.
pub const MAX_EXACT_HESSIAN_INPUTS: usize = 16;

/// The lattice of one wing: [`FastVlm`] (all `O(N²)` work in `f64`) unless the block uses
/// the near-field drag, which only [`Vlm`] offers.
enum Lattice<D> {
    Fast(FastVlm<D>),
    Full(Vlm<D>),
}

impl<D: LinearSolveDual + Copy> Lattice<D> {
    fn analyse(&self, alpha: D) -> Result<VlmSolution<D>, AeroError> {
        match self {
            Lattice::Fast(v) => v.analyse(alpha),
            Lattice::Full(v) => v.analyse(alpha),
        }
    }
    fn near_field_cdi(&self, sol: &VlmSolution<D>) -> Option<D> {
        match self {
            Lattice::Fast(_) => None,
            Lattice::Full(v) => Some(v.near_field_cdi(sol)),
        }
    }
}

/// Relative step of the finite differences of the Jacobian (Hessian).
pub const FD_STEP: f64 = 1e-6;

/// A wing with its B-spline bases built (checked once).
struct Wing {
    def: WingDef,
    chord: BSplineBasis,
    xshear: BSplineBasis,
    twist: BSplineBasis,
    eta: Vec<f64>,
}

/// Why a static block could not be evaluated; the message names the model line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct StaticError(pub String);

fn basis(w: &WingDef, what: &str, s: &SplineDef) -> Result<BSplineBasis, StaticError> {
    let b = BSplineBasis::new(s.knots.clone(), s.order).map_err(|e| {
        StaticError(format!(
            "{}: wing `{}`: the {what} B-spline: {e}",
            w.location, w.name
        ))
    })?;
    if b.n_points() != s.points.len() {
        return Err(StaticError(format!(
            "{}: wing `{}`: the {what} has {} control points, but its knots (order {}) need {}",
            w.location,
            w.name,
            s.points.len(),
            s.order,
            b.n_points()
        )));
    }
    Ok(b)
}

/// The evaluator of one static block's primitives.
pub struct StaticEvaluator {
    wings: Vec<Wing>,
    eval: StaticEval,
    /// `Model::designs` indices of the inputs, in input order.
    inputs: Vec<usize>,
    /// Whether each wing needs a lattice (some aerodynamic primitive of it is used).
    needs_vlm: Vec<bool>,
    /// Whether each wing's near-field drag is used (then the lattice is [`Vlm`]).
    needs_near: Vec<bool>,
}

impl StaticEvaluator {
    /// Checks the wings (knots, control-point counts, panels, span) and builds the bases.
    pub fn new(eval: &StaticEval) -> Result<Self, StaticError> {
        let mut wings = vec![];
        for w in &eval.wings {
            if w.n_span == 0 || w.n_chord == 0 {
                return Err(StaticError(format!(
                    "{}: wing `{}`: the mesh needs at least one panel in each direction, got {} spanwise × {} chordwise",
                    w.location, w.name, w.n_span, w.n_chord
                )));
            }
            let spacing = match w.spacing {
                WingSpacing::Uniform => Spacing::Uniform,
                WingSpacing::Cosine => Spacing::SineTip,
            };
            wings.push(Wing {
                chord: basis(w, "chord", &w.chord)?,
                xshear: basis(w, "x-shear", &w.xshear)?,
                twist: basis(w, "twist", &w.twist)?,
                eta: spacing.stations(w.n_span),
                def: w.clone(),
            });
        }
        let mut needs_vlm = vec![false; wings.len()];
        let mut needs_near = vec![false; wings.len()];
        for u in &eval.uses {
            match u.what {
                Primitive::Cl(a) | Primitive::Cdi(a) | Primitive::Efficiency(a) => {
                    needs_vlm[eval.analyses[a].wing] = true
                }
                Primitive::CdiNear(a) => {
                    needs_vlm[eval.analyses[a].wing] = true;
                    needs_near[eval.analyses[a].wing] = true;
                }
                _ => {}
            }
        }
        Ok(StaticEvaluator {
            wings,
            inputs: eval.inputs(),
            eval: eval.clone(),
            needs_vlm,
            needs_near,
        })
    }

    /// `Model::designs` indices of the inputs, in input order.
    pub fn inputs(&self) -> &[usize] {
        &self.inputs
    }

    /// The number of inputs.
    pub fn n_in(&self) -> usize {
        self.inputs.len()
    }

    /// The number of outputs (one per primitive used).
    pub fn n_out(&self) -> usize {
        self.eval.uses.len()
    }

    /// The primitives at the full design vector `designs` (physical values).
    pub fn values_at_designs(&self, designs: &[f64]) -> Result<Vec<f64>, StaticError> {
        let x: Vec<f64> = self.inputs.iter().map(|&i| designs[i]).collect();
        self.eval_generic::<f64>(&x)
    }

    /// The mesh of every wing at the inputs `x` (generic over the dual type).
    fn meshes<D: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &[D],
    ) -> Result<Vec<Mesh<D>>, StaticError> {
        let src = |s: Source| -> D {
            match s {
                Source::Const(v) => D::from(v),
                Source::Design(i) => match self.inputs.binary_search(&i) {
                    Ok(k) => x[k],
                    Err(_) => D::from(f64::NAN),
                },
            }
        };
        let mut meshes = Vec::with_capacity(self.wings.len());
        for w in &self.wings {
            let at =
                |e: &str| StaticError(format!("{}: wing `{}`: {e}", w.def.location, w.def.name));
            let b = src(w.def.span);
            if !(b.re().is_finite() && b.re() > 0.0) {
                return Err(at(&format!(
                    "the span is {} m; it must be positive",
                    b.re()
                )));
            }
            let combine = |basis: &BSplineBasis, pts: &[Source], eta: f64| -> D {
                basis
                    .eval(eta)
                    .iter()
                    .zip(pts)
                    .fold(D::zero(), |acc, (n, p)| acc + src(*p) * *n)
            };
            let c0 = combine(&w.chord, &w.def.chord.points, 0.0);
            let n = w.eta.len();
            let mut s = Sections {
                y: Vec::with_capacity(n),
                x_le: Vec::with_capacity(n),
                chord: Vec::with_capacity(n),
                twist: Vec::with_capacity(n),
            };
            for (j, &eta) in w.eta.iter().enumerate() {
                let c = combine(&w.chord, &w.def.chord.points, eta);
                let y = b * (0.5 * eta);
                if c.re().is_nan() || c.re() <= 0.0 {
                    return Err(at(&format!(
                        "the chord is {:.6} m at spanwise station {j} (y = {:.4} m); every chord must be positive (a B-spline can dip below zero between its control points)",
                        c.re(),
                        y.re()
                    )));
                }
                s.x_le
                    .push((c0 - c) * 0.25 + combine(&w.xshear, &w.def.xshear.points, eta));
                s.twist.push(combine(&w.twist, &w.def.twist.points, eta));
                s.y.push(y);
                s.chord.push(c);
            }
            meshes.push(Mesh::from_sections(&s, w.def.n_chord).map_err(|e| at(&e.to_string()))?);
        }
        Ok(meshes)
    }

    /// `(wing name, mesh)` of every wing at the full design vector `designs`.
    pub fn wing_meshes_at_designs(
        &self,
        designs: &[f64],
    ) -> Result<Vec<(String, Mesh<f64>)>, StaticError> {
        let x: Vec<f64> = self.inputs.iter().map(|&i| designs[i]).collect();
        let meshes = self.meshes::<f64>(&x)?;
        Ok(self
            .wings
            .iter()
            .map(|w| w.def.name.clone())
            .zip(meshes)
            .collect())
    }

    /// Values of the primitives, generic over the dual type (the inputs carry the seeds).
    pub fn eval_generic<D: LinearSolveDual + Copy>(&self, x: &[D]) -> Result<Vec<D>, StaticError> {
        self.eval_with(x, false)
    }

    /// [`Self::eval_generic`], with `full`: every lattice a [`Vlm`] (all arithmetic in `D`,
    /// the reference path) instead of [`FastVlm`].
    fn eval_with<D: LinearSolveDual + Copy>(
        &self,
        x: &[D],
        full: bool,
    ) -> Result<Vec<D>, StaticError> {
        let meshes = self.meshes(x)?;
        let mut vlms: Vec<Option<Lattice<D>>> = Vec::with_capacity(self.wings.len());
        for (wi, w) in self.wings.iter().enumerate() {
            let at =
                |e: &str| StaticError(format!("{}: wing `{}`: {e}", w.def.location, w.def.name));
            if self.needs_vlm[wi] {
                let m = meshes[wi].clone();
                let lat = if full || self.needs_near[wi] {
                    Vlm::new(m).map(Lattice::Full)
                } else {
                    FastVlm::new(m).map(Lattice::Fast)
                };
                vlms.push(Some(lat.map_err(|e| at(&e.to_string()))?));
            } else {
                vlms.push(None);
            }
        }
        let meshes: Vec<Option<Mesh<D>>> = meshes.into_iter().map(Some).collect();
        let mut sols = vec![None; self.eval.analyses.len()];
        let mut out = Vec::with_capacity(self.eval.uses.len());
        for u in &self.eval.uses {
            let v = match u.what {
                Primitive::Area(w) => meshes[w].as_ref().map(|m| m.area()),
                Primitive::Mac(w) => meshes[w].as_ref().map(|m| m.mean_aerodynamic_chord()),
                Primitive::AspectRatio(w) => meshes[w].as_ref().map(|m| m.aspect_ratio()),
                Primitive::Span(w) => meshes[w].as_ref().map(|m| m.span()),
                Primitive::Cl(a)
                | Primitive::Cdi(a)
                | Primitive::CdiNear(a)
                | Primitive::Efficiency(a) => {
                    let an = &self.eval.analyses[a];
                    let Some(vlm) = vlms[an.wing].as_ref() else {
                        return Err(StaticError(format!(
                            "analysis `{}` has no lattice",
                            an.name
                        )));
                    };
                    if sols[a].is_none() {
                        let sol = vlm.analyse(D::from(an.alpha)).map_err(|e| {
                            StaticError(format!(
                                "{}: analysis `{}`: {e}",
                                self.wings[an.wing].def.location, an.name
                            ))
                        })?;
                        sols[a] = Some(sol);
                    }
                    let sol = sols[a].as_ref();
                    sol.and_then(|s| match u.what {
                        Primitive::Cl(_) => Some(s.cl),
                        Primitive::Cdi(_) => Some(s.cdi),
                        Primitive::CdiNear(_) => vlm.near_field_cdi(s),
                        _ => Some(s.span_efficiency),
                    })
                }
            };
            match v {
                Some(v) => out.push(v),
                None => return Err(StaticError(format!("`{}` could not be evaluated", u.label))),
            }
        }
        Ok(out)
    }

    /// Values and the dense row-major Jacobian at `x` (exact, forward mode through
    /// [`FastVlm`]).
    pub fn eval_jacobian(&self, x: &[f64]) -> Result<(Vec<f64>, Vec<f64>), StaticError> {
        self.jacobian_with(x, false)
    }

    /// The same Jacobian through [`Vlm`] over `DualSVec64` (every kernel in dual
    /// arithmetic): the reference of the fast path in the tests.
    pub fn eval_jacobian_reference(&self, x: &[f64]) -> Result<(Vec<f64>, Vec<f64>), StaticError> {
        self.jacobian_with(x, true)
    }

    fn jacobian_with(&self, x: &[f64], full: bool) -> Result<(Vec<f64>, Vec<f64>), StaticError> {
        let n = x.len();
        match n {
            0 => self.eval_with::<f64>(x, full).map(|v| (v, vec![])),
            1..=4 => self.jac_n::<4>(x, full),
            5..=8 => self.jac_n::<8>(x, full),
            9..=12 => self.jac_n::<12>(x, full),
            13..=16 => self.jac_n::<16>(x, full),
            _ => self.jac_chunked(x, full),
        }
    }

    fn jac_n<const N: usize>(
        &self,
        x: &[f64],
        full: bool,
    ) -> Result<(Vec<f64>, Vec<f64>), StaticError> {
        self.jac_block::<N>(x, 0, full)
            .map(|(v, jb)| (v, jb.into_iter().flatten().collect()))
    }

    /// Columns `start .. start + N` of the Jacobian (rows `o`, `jb[o][k]`).
    #[allow(clippy::type_complexity)]
    fn jac_block<const N: usize>(
        &self,
        x: &[f64],
        start: usize,
        full: bool,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), StaticError> {
        let n = x.len();
        let width = N.min(n - start);
        let xd: Vec<DualSVec64<N>> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let mut eps = [0.0; N];
                if i >= start && i < start + width {
                    eps[i - start] = 1.0;
                }
                DualSVec64::<N>::from_parts(v, &eps)
            })
            .collect();
        let y = self.eval_with(&xd, full)?;
        let mut parts = [0.0; N];
        let vals = y.iter().map(|v| v.re).collect();
        let jb = y
            .iter()
            .map(|v| {
                v.derivative_parts(&mut parts);
                parts[..width].to_vec()
            })
            .collect();
        Ok((vals, jb))
    }

    /// More than 16 inputs: blocks of 16 directions.
    fn jac_chunked(&self, x: &[f64], full: bool) -> Result<(Vec<f64>, Vec<f64>), StaticError> {
        let n = x.len();
        let mut vals = vec![];
        let mut rows: Vec<Vec<f64>> = vec![];
        for start in (0..n).step_by(16) {
            let (v, jb) = self.jac_block::<16>(x, start, full)?;
            if rows.is_empty() {
                rows = vec![Vec::with_capacity(n); v.len()];
            }
            vals = v;
            for (r, b) in rows.iter_mut().zip(jb) {
                r.extend(b);
            }
        }
        Ok((vals, rows.into_iter().flatten().collect()))
    }

    /// The lower-triangle second-derivative tensor of every output (see the module notes):
    /// exact when the block has at most [`MAX_EXACT_HESSIAN_INPUTS`] inputs and no
    /// near-field drag, else finite differences of the Jacobian, starting from `jac_at_x`
    /// (the Jacobian at `x`) when the caller has it.
    pub fn tensor(
        &self,
        x: &[f64],
        jac_at_x: Option<&[f64]>,
    ) -> Result<Vec<Vec<f64>>, StaticError> {
        if self.needs_near.iter().any(|&b| b) {
            return self.tensor_fd_with(x, false, jac_at_x);
        }
        match x.len() {
            1..=8 => self.tensor_exact::<8>(x),
            9..=MAX_EXACT_HESSIAN_INPUTS => self.tensor_exact::<16>(x),
            _ => self.tensor_fd_with(x, false, jac_at_x),
        }
    }

    /// The second-derivative tensor (lower triangle per output, `T[o][i (i+1)/2 + j]`) as the
    /// NLP sees it or, with `reference`, by forward differences of the reference Jacobian
    /// ([`Self::eval_jacobian_reference`]), the check of the exact path in the tests.
    pub fn second_derivatives(
        &self,
        x: &[f64],
        reference: bool,
    ) -> Result<Vec<Vec<f64>>, StaticError> {
        if reference {
            self.tensor_fd_with(x, true, None)
        } else {
            self.tensor(x, None)
        }
    }

    /// Exact second derivatives: the meshes in `Dual2SVec64<K>` (one direction per input),
    /// [`SecondOrderVlm`] per wing for CL and CDi, the geometry and the span efficiency
    /// `e = CL² / (π AR CDi)` in second-order dual arithmetic.
    fn tensor_exact<const K: usize>(&self, x: &[f64]) -> Result<Vec<Vec<f64>>, StaticError> {
        type D2<const K: usize> = Dual2SVec64<K>;
        let n = x.len();
        let xd: Vec<D2<K>> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| D2::<K>::from_re(v).derivative(i))
            .collect();
        let meshes = self.meshes(&xd)?;
        let mut vlms: Vec<Option<SecondOrderVlm<K>>> = Vec::with_capacity(self.wings.len());
        for (wi, w) in self.wings.iter().enumerate() {
            if self.needs_vlm[wi] {
                let v = SecondOrderVlm::new(meshes[wi].clone()).map_err(|e| {
                    StaticError(format!("{}: wing `{}`: {e}", w.def.location, w.def.name))
                })?;
                vlms.push(Some(v));
            } else {
                vlms.push(None);
            }
        }
        // Every analysis of a wing in one call: the kernels are evaluated once for all angles.
        let mut sols: Vec<Option<(D2<K>, D2<K>)>> = vec![None; self.eval.analyses.len()];
        for (wi, vlm) in vlms.iter().enumerate() {
            let Some(vlm) = vlm else { continue };
            let ids: Vec<usize> = (0..self.eval.analyses.len())
                .filter(|&a| self.eval.analyses[a].wing == wi)
                .collect();
            let alphas: Vec<f64> = ids.iter().map(|&a| self.eval.analyses[a].alpha).collect();
            let res = vlm.analyse_many(&alphas).map_err(|e| {
                StaticError(format!(
                    "{}: wing `{}`: {e}",
                    self.wings[wi].def.location, self.wings[wi].def.name
                ))
            })?;
            for (a, r) in ids.into_iter().zip(res) {
                sols[a] = Some(r);
            }
        }
        let mut out = Vec::with_capacity(self.eval.uses.len());
        for u in &self.eval.uses {
            let v = match u.what {
                Primitive::Area(w) => meshes[w].area(),
                Primitive::Mac(w) => meshes[w].mean_aerodynamic_chord(),
                Primitive::AspectRatio(w) => meshes[w].aspect_ratio(),
                Primitive::Span(w) => meshes[w].span(),
                Primitive::Cl(a) | Primitive::Cdi(a) | Primitive::Efficiency(a) => {
                    let an = &self.eval.analyses[a];
                    let Some((cl, cdi)) = sols[a] else {
                        return Err(StaticError(format!(
                            "analysis `{}` has no lattice",
                            an.name
                        )));
                    };
                    match u.what {
                        Primitive::Cl(_) => cl,
                        Primitive::Cdi(_) => cdi,
                        _ => {
                            cl * cl / (meshes[an.wing].aspect_ratio() * cdi * std::f64::consts::PI)
                        }
                    }
                }
                Primitive::CdiNear(_) => {
                    return Err(StaticError(format!(
                        "`{}`: the near-field drag has no exact Hessian",
                        u.label
                    )))
                }
            };
            let h = v.v2.0.unwrap_or_else(nalgebra::SMatrix::zeros);
            let mut t = vec![0.0; n * (n + 1) / 2];
            for i in 0..n {
                for j in 0..=i {
                    t[i * (i + 1) / 2 + j] = 0.5 * (h[(i, j)] + h[(j, i)]);
                }
            }
            out.push(t);
        }
        Ok(out)
    }

    /// Forward differences of the Jacobian (see the module notes), of the reference one
    /// with `full`; `jac_at_x` is the Jacobian at `x` when the caller has it (not with
    /// `full`).
    fn tensor_fd_with(
        &self,
        x: &[f64],
        full: bool,
        jac_at_x: Option<&[f64]>,
    ) -> Result<Vec<Vec<f64>>, StaticError> {
        let n = x.len();
        let no = self.eval.uses.len();
        let j0 = match jac_at_x {
            Some(j) if !full => j.to_vec(),
            _ => self.jacobian_with(x, full)?.1,
        };
        // dj[k][o * n + i] = (J(x + h e_k) − J(x))[o][i] / h
        let mut dj = Vec::with_capacity(n);
        let mut xp = x.to_vec();
        for k in 0..n {
            xp[k] = x[k] + FD_STEP * x[k].abs().max(1.0);
            let h = xp[k] - x[k];
            let (_, jp) = self.jacobian_with(&xp, full)?;
            xp[k] = x[k];
            dj.push(
                jp.iter()
                    .zip(&j0)
                    .map(|(a, b)| (a - b) / h)
                    .collect::<Vec<f64>>(),
            );
        }
        Ok((0..no)
            .map(|o| {
                let mut t = vec![0.0; n * (n + 1) / 2];
                for i in 0..n {
                    for j in 0..=i {
                        t[i * (i + 1) / 2 + j] = 0.5 * (dj[i][o * n + j] + dj[j][o * n + i]);
                    }
                }
                t
            })
            .collect())
    }
}

/// The evaluators of a model's static blocks (`Model::statics` order), each built once and
/// shared.
#[derive(Clone, Default)]
pub struct Statics {
    blocks: Vec<Arc<StaticEvaluator>>,
}

impl std::fmt::Debug for Statics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Statics")
            .field("blocks", &self.blocks.len())
            .finish()
    }
}

/// Why static block `block` (`Model::statics` index) could not be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticFailure {
    pub block: usize,
    pub error: StaticError,
}

impl Statics {
    /// Builds the evaluator of every static block of `model`.
    pub fn new(model: &Model) -> Result<Statics, StaticFailure> {
        let blocks = model
            .statics
            .iter()
            .enumerate()
            .map(|(block, s)| {
                StaticEvaluator::new(&s.eval)
                    .map(Arc::new)
                    .map_err(|error| StaticFailure { block, error })
            })
            .collect::<Result<_, _>>()?;
        Ok(Statics { blocks })
    }

    /// Builds the evaluators and evaluates every block at the initial design, block by
    /// block in `Model::statics` order (a block may read the primitives of one before it):
    /// each primitive's synthetic design variable starts at its value, and its magnitude
    /// (1 below 1e-8) is its scaling reference. Every block that cannot be evaluated is
    /// reported; the others are still initialised.
    pub fn prepare(model: &mut Model) -> Result<Statics, Vec<StaticFailure>> {
        let mut blocks = Vec::with_capacity(model.statics.len());
        let mut failures = vec![];
        for block in 0..model.statics.len() {
            let ev = match StaticEvaluator::new(&model.statics[block].eval) {
                Ok(ev) => ev,
                Err(error) => {
                    failures.push(StaticFailure { block, error });
                    continue;
                }
            };
            let init: Vec<f64> = model.designs.iter().map(|d| d.init).collect();
            match ev.values_at_designs(&init) {
                Ok(v) => {
                    for (u, val) in model.statics[block].eval.uses.iter().zip(v) {
                        let d = &mut model.designs[u.design];
                        d.init = val;
                        d.reference = if val.abs() > 1e-8 { val.abs() } else { 1.0 };
                    }
                }
                Err(error) => failures.push(StaticFailure { block, error }),
            }
            blocks.push(Arc::new(ev));
        }
        if failures.is_empty() {
            Ok(Statics { blocks })
        } else {
            Err(failures)
        }
    }

    /// The evaluator of static block `block` (`Model::statics` index).
    pub fn block(&self, block: usize) -> Option<&Arc<StaticEvaluator>> {
        self.blocks.get(block)
    }

    /// Every evaluator, in `Model::statics` order.
    pub fn blocks(&self) -> &[Arc<StaticEvaluator>] {
        &self.blocks
    }
}
