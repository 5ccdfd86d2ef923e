//! What `mdl graph` prints for a lowered graph of a model: its vertices (domain, kind,
//! capacitance), edges (tail, head, flow as written), `M̄` and `D` (paper eqs. 27–29), and
//! the energy bookkeeping check ([`EnergyBook`]) at random points of the phase's variables.

use super::assemble::assemble;
use super::energy::{EnergyBalance, EnergyBook, EnergyError};
use super::graph::{PtmsGraph, VertexKind};
use super::incidence::Incidence;
use crate::ir::{BinOp, ExprArena, ExprId, ExprNode, GraphDef, Model, UnOp, VarRef};
use std::fmt::Write;

/// The name of a leaf of phase `phase` of `model`, for printing.
pub fn leaf_name(model: &Model, phase: usize, v: VarRef) -> String {
    let ph = model.phases.get(phase);
    let pick = |name: Option<&String>, fallback: String| name.cloned().unwrap_or(fallback);
    match v {
        VarRef::Param(i) => pick(model.params.get(i).map(|p| &p.name), format!("param{i}")),
        VarRef::Design(i) => pick(model.designs.get(i).map(|d| &d.name), format!("design{i}")),
        VarRef::State(i) => pick(
            ph.and_then(|p| p.states.get(i)).map(|s| &s.name),
            format!("state{i}"),
        ),
        VarRef::Control(i) => pick(
            ph.and_then(|p| p.controls.get(i)).map(|s| &s.name),
            format!("control{i}"),
        ),
        VarRef::Algebraic(i) => pick(
            ph.and_then(|p| p.algebraics.get(i)).map(|s| &s.name),
            format!("algebraic{i}"),
        ),
        VarRef::Time => pick(ph.map(|p| &p.time.name), "t".to_string()),
        other => format!("{other:?}"),
    }
}

/// An IR expression as text (fully parenthesised binary operations, tables as `table#k(x)`).
pub fn expr_text(arena: &ExprArena, e: ExprId, name: &dyn Fn(VarRef) -> String) -> String {
    match arena.get(e) {
        ExprNode::Const(v) => format!("{v}"),
        ExprNode::Var(v) => name(*v),
        ExprNode::Unary(UnOp::Neg, a) => format!("-{}", expr_text(arena, *a, name)),
        ExprNode::Unary(op, a) => {
            format!(
                "{}({})",
                format!("{op:?}").to_lowercase(),
                expr_text(arena, *a, name)
            )
        }
        ExprNode::Binary(op, a, b) => {
            let (x, y) = (expr_text(arena, *a, name), expr_text(arena, *b, name));
            let sym = match op {
                BinOp::Add => "+",
                BinOp::Sub => "-",
                BinOp::Mul => "*",
                BinOp::Div => "/",
                BinOp::Pow => "^",
                _ => return format!("{}({x}, {y})", format!("{op:?}").to_lowercase()),
            };
            format!("({x} {sym} {y})")
        }
        ExprNode::Powi(a, n) => format!("{}^{n}", expr_text(arena, *a, name)),
        ExprNode::Table1(t, a) => format!("table#{t}({})", expr_text(arena, *a, name)),
        ExprNode::Table2(t, a, b) => format!(
            "table#{t}({}, {})",
            expr_text(arena, *a, name),
            expr_text(arena, *b, name)
        ),
        ExprNode::Select(c, a, b) => format!(
            "if {} then {} else {}",
            expr_text(arena, *c, name),
            expr_text(arena, *a, name),
            expr_text(arena, *b, name)
        ),
    }
}

/// The listing of graph `g` of `model`: vertices, edges, `M̄` and `D`.
pub fn listing(model: &Model, g: &GraphDef, ptms: &PtmsGraph) -> String {
    let phase = g.phase;
    let pname = model
        .phases
        .get(phase)
        .map_or("?".to_string(), |p| p.name.clone());
    let name = |v: VarRef| leaf_name(model, phase, v);
    let mut s = String::new();
    let count = |k: fn(&VertexKind) -> bool| ptms.vertices.iter().filter(|v| k(&v.kind)).count();
    let _ = writeln!(
        s,
        "graph {} in phase {pname}: {} vertices ({} dynamic, {} algebraic, {} external), {} edges, {} sources",
        g.name,
        ptms.vertices.len(),
        count(|k| *k == VertexKind::Dynamic),
        count(|k| *k == VertexKind::Algebraic),
        count(|k| matches!(k, VertexKind::External { .. })),
        ptms.edges.len(),
        ptms.sources.len()
    );
    let w = ptms
        .vertices
        .iter()
        .map(|v| v.name.len())
        .max()
        .unwrap_or(4);
    let _ = writeln!(s, "\nvertices:");
    for v in &ptms.vertices {
        let (kind, what) = match v.kind {
            VertexKind::Dynamic => (
                "dynamic",
                format!("C = {}", expr_text(&model.exprs, v.capacitance, &name)),
            ),
            VertexKind::Algebraic => ("algebraic", "C = 0".to_string()),
            VertexKind::External { value } => (
                "external",
                format!("value = {}", expr_text(&model.exprs, value, &name)),
            ),
        };
        let _ = writeln!(
            s,
            "  {:w$}  {:16}  {:9}  {what}",
            v.name,
            v.domain.keyword(),
            kind
        );
    }
    let _ = writeln!(s, "\nedges (power from tail to head):");
    let ew = ptms.edges.iter().map(|e| e.name.len()).max().unwrap_or(4);
    for (k, e) in ptms.edges.iter().enumerate() {
        let text = g.flow_text.get(k).map_or("", |t| t.as_str());
        let _ = writeln!(
            s,
            "  {:ew$}  {:>w$} -> {:w$}  = {text}",
            e.name,
            ptms.vertex(e.tail).name,
            ptms.vertex(e.head).name
        );
    }
    for src in &ptms.sources {
        let _ = writeln!(
            s,
            "  source {} into {} = {}",
            src.name,
            ptms.vertex(src.vertex).name,
            expr_text(&model.exprs, src.power, &name)
        );
    }
    let _ = writeln!(s, "\n{}", Incidence::new(ptms));
    s
}

/// A small deterministic generator (SplitMix64, Steele, Lea & Flood 2014) for check points.
struct SplitMix(u64);

impl SplitMix {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random value of leaf `v`: uniform in its bounds when both are finite, else within
/// ±20 % of its guess (parameters at their values).
fn sample(model: &Model, phase: usize, v: VarRef, rng: &mut SplitMix) -> f64 {
    let ph = model.phases.get(phase);
    let (guess, bounds) = match v {
        VarRef::Param(i) => return model.params.get(i).map_or(0.0, |p| p.value),
        VarRef::Design(i) => match model.designs.get(i) {
            Some(d) => (d.init, d.bounds),
            None => (1.0, crate::ir::Bounds::FREE),
        },
        VarRef::State(i) => match ph.and_then(|p| p.states.get(i)) {
            Some(s) => (s.guess.start(), s.bounds),
            None => (1.0, crate::ir::Bounds::FREE),
        },
        VarRef::Control(i) => match ph.and_then(|p| p.controls.get(i)) {
            Some(c) => (c.guess.start(), c.bounds),
            None => (1.0, crate::ir::Bounds::FREE),
        },
        VarRef::Algebraic(i) => match ph.and_then(|p| p.algebraics.get(i)) {
            Some(a) => (a.guess.start(), a.bounds),
            None => (1.0, crate::ir::Bounds::FREE),
        },
        _ => (0.0, crate::ir::Bounds::FREE),
    };
    let u = rng.uniform();
    if bounds.lower.is_finite() && bounds.upper.is_finite() {
        bounds.lower + u * (bounds.upper - bounds.lower)
    } else if guess != 0.0 {
        guess * (0.8 + 0.4 * u)
    } else {
        u
    }
}

/// The energy balance of graph `ptms` (of phase `phase` of `model`) at `points` random
/// points of its leaves (see [`sample`]), from seed `seed`.
pub fn energy_check(
    model: &Model,
    phase: usize,
    ptms: &PtmsGraph,
    points: usize,
    seed: u64,
) -> Result<Vec<EnergyBalance>, EnergyError> {
    let mut arena = model.exprs.clone();
    let asm = assemble(ptms, &mut arena);
    let book = EnergyBook::new(ptms, &asm, &mut arena, &model.tables)?;
    let mut rng = SplitMix(seed);
    let mut out = Vec::with_capacity(points);
    for _ in 0..points {
        let x: Vec<f64> = book
            .inputs()
            .iter()
            .map(|v| sample(model, phase, *v, &mut rng))
            .collect();
        out.push(book.evaluate_slice(&x));
    }
    Ok(out)
}
