//! The message of an evaluation error: which expression of the model gave a
//! value or derivative that is not finite, where (file:line:col, phase,
//! node, time), at which variable values and SQP iteration.
//!
//! The NLP's rows are evaluated at the failing iterate; the first row that
//! is not finite is mapped back to its equation or constraint through the
//! row groups of the transcription, and that expression of the IR is
//! re-evaluated in f64 at the row's node to find the first operation that
//! turns finite operands into a non-finite value (`log(x)` of −0.3, a
//! division by 0). When every value is finite, the first non-finite entry
//! of the gradient or the Jacobian is named instead.

use crate::diagnostics::{SourceMap, Span};
use crate::ir::{BinOp, ExprId, ExprNode, Model, Phase, Table, UnOp, VarRef};
use crate::ocp::transcribe::{eval_map, RowGroup, RowKind, Transcribed};
use crate::solve::Nlp;
use std::collections::HashMap;
use std::fmt::Write;

/// Where and at which iterate the evaluation failed.
pub struct Failure<'a> {
    pub model: &'a Model,
    pub tr: &'a mut Transcribed,
    /// The optimiser's (reduced) variables and the full vector.
    pub x: &'a [f64],
    pub x_full: &'a [f64],
    pub sources: Option<&'a SourceMap>,
    pub iteration: usize,
}

/// The message naming what was not finite; `None` if every value and
/// derivative is finite at the iterate.
pub fn describe(f: Failure<'_>) -> Option<String> {
    let m = f.tr.nlp.m();
    let mut c = vec![0.0; m];
    f.tr.nlp.constraints(f.x, &mut c);
    let at = format!("at SQP iteration {}", f.iteration);
    if let Some(r) = c.iter().position(|v| !v.is_finite()) {
        let bad = c.iter().filter(|v| !v.is_finite()).count();
        let what = row_message(&f, r, c[r]);
        return Some(format!(
            "evaluation error {at}: {what} ({bad} of {m} constraint rows not finite)"
        ));
    }
    let obj = f.tr.nlp.objective(f.x);
    if !obj.is_finite() {
        return Some(format!(
            "evaluation error {at}: the objective is {obj}{}",
            objective_culprit(&f)
        ));
    }
    let mut g = vec![0.0; f.x.len()];
    f.tr.nlp.gradient(f.x, &mut g);
    if let Some(i) = g.iter().position(|v| !v.is_finite()) {
        return Some(format!(
            "evaluation error {at}: the derivative of the objective with respect to `{}` is {}",
            f.tr.nlp.variable_name(i),
            g[i]
        ));
    }
    let (rows, cols) = f.tr.nlp.jacobian_structure();
    let mut vals = vec![0.0; rows.len()];
    f.tr.nlp.jacobian_values(f.x, &mut vals);
    let e = vals.iter().position(|v| !v.is_finite())?;
    let (r, j) = (rows[e], cols[e]);
    let place = row_place(&f, r);
    Some(format!(
        "evaluation error {at}: the derivative of `{}` with respect to `{}` is {}{place}",
        f.tr.nlp.constraint_name(r),
        f.tr.nlp.variable_name(j),
        vals[e]
    ))
}

/// The row group of row `r` and the row's position in it.
fn group_of(tr: &Transcribed, r: usize) -> Option<(&RowGroup, usize)> {
    tr.row_groups
        .iter()
        .find_map(|g| g.rows.iter().position(|&x| x == r).map(|i| (g, i)))
}

/// " in phase `p` at node k (t = …); there x = …" for a phase row.
fn row_place(f: &Failure<'_>, r: usize) -> String {
    match group_of(f.tr, r) {
        Some((g, i)) => match (g.phase, g.nodes.get(i)) {
            (Some(p), Some(&k)) => node_place(f, p, k),
            _ => String::new(),
        },
        None => String::new(),
    }
}

/// What row `r` (value `v`) computes, and the first operation of its
/// expression that was not finite.
fn row_message(f: &Failure<'_>, r: usize, v: f64) -> String {
    let name = f.tr.nlp.constraint_name(r);
    let Some((g, i)) = group_of(f.tr, r) else {
        return format!("`{name}` is {v}");
    };
    let model = f.model;
    let (expr, span) = match (g.kind, g.phase) {
        (RowKind::Model, _) => match model.constraints.iter().find(|c| c.label == g.label) {
            Some(c) => (Some(c.expr), Some(c.span)),
            None => (None, None),
        },
        (_, Some(p)) => phase_expr(&model.phases[p], g),
        _ => (None, None),
    };
    let loc = span
        .and_then(|s| location(f.sources, s))
        .map(|l| format!(" ({l})"))
        .unwrap_or_default();
    let mut s = format!("`{}`{loc} is {v}", g.label);
    let node = g.nodes.get(i).copied();
    if let Some(e) = expr {
        let leaves = Leaves::new(f, g.phase, node);
        if let Some(c) = culprit(model, g.phase, e, &leaves) {
            let _ = write!(s, ": {c}");
        }
    }
    if let (Some(p), Some(k)) = (g.phase, node) {
        s.push_str(&node_place(f, p, k));
    }
    s
}

/// The expression and span behind a phase row group.
fn phase_expr(phase: &Phase, g: &RowGroup) -> (Option<ExprId>, Option<Span>) {
    match g.kind {
        RowKind::Defect => phase
            .states
            .iter()
            .find(|s| format!("der {}", s.name) == g.label)
            .map_or((None, None), |s| (Some(s.rate), Some(s.rate_span))),
        RowKind::Residual => phase
            .algebraics
            .iter()
            .find(|a| format!("solve {}", a.name) == g.label)
            .map_or((None, None), |a| (Some(a.residual), Some(a.span))),
        RowKind::Path | RowKind::Initial | RowKind::Final => phase
            .constraints
            .iter()
            .find(|c| c.label == g.label)
            .map_or((None, None), |c| (Some(c.expr), Some(c.span))),
        _ => (None, None),
    }
}

/// The first objective term that is not finite, with its culprit.
fn objective_culprit(f: &Failure<'_>) -> String {
    use crate::ir::{ObjectiveTerm, Where};
    let Some(obj) = &f.model.objective else {
        return String::new();
    };
    let loc = location(f.sources, obj.span)
        .map(|l| format!(" ({l})"))
        .unwrap_or_default();
    for t in &obj.terms {
        let (phase, expr, nodes): (Option<usize>, ExprId, Vec<usize>) = match t {
            ObjectiveTerm::Boundary {
                phase, at, expr, ..
            } => {
                let nn = f.tr.phases[*phase].nodes.len();
                let k = if *at == Where::Initial { 0 } else { nn - 1 };
                (Some(*phase), *expr, vec![k])
            }
            ObjectiveTerm::Integral { phase, expr, .. } => (
                Some(*phase),
                *expr,
                (0..f.tr.phases[*phase].nodes.len()).collect(),
            ),
            ObjectiveTerm::Static { expr, .. } => (None, *expr, vec![usize::MAX]),
        };
        for k in nodes {
            let node = (k != usize::MAX).then_some(k);
            let leaves = Leaves::new(f, phase, node);
            if let Some(c) = culprit(f.model, phase, expr, &leaves) {
                let place = match (phase, node) {
                    (Some(p), Some(k)) => node_place(f, p, k),
                    _ => String::new(),
                };
                return format!(" (`{}`{loc}): {c}{place}", obj.label);
            }
        }
    }
    String::new()
}

fn location(sources: Option<&SourceMap>, span: Span) -> Option<String> {
    let sm = sources?;
    if (span.file.0 as usize) >= sm.files().count() {
        return None;
    }
    Some(sm.location(span))
}

/// " in phase `p` at node k (t = …); there x = 1 m, …".
fn node_place(f: &Failure<'_>, p: usize, k: usize) -> String {
    let phase = &f.model.phases[p];
    let pm = &f.tr.phases[p];
    let t0 = eval_map(&pm.t0, f.x_full);
    let d = eval_map(&pm.duration, f.x_full);
    let t = t0 + pm.nodes.get(k).map_or(f64::NAN, |n| n.s) * d;
    let mut s = format!(
        " in phase `{}` at node {k} (t = {t:.6} s); there",
        phase.name
    );
    let named = phase
        .states
        .iter()
        .map(|v| (&v.name, &v.unit))
        .zip(&pm.states)
        .chain(
            phase
                .controls
                .iter()
                .map(|v| (&v.name, &v.unit))
                .zip(&pm.controls),
        )
        .chain(
            phase
                .algebraics
                .iter()
                .map(|v| (&v.name, &v.unit))
                .zip(&pm.algebraics),
        );
    let mut first = true;
    for ((name, unit), maps) in named {
        let Some(m) = maps.get(k) else { continue };
        let sep = if first { " " } else { ", " };
        first = false;
        let _ = write!(s, "{sep}{name} = {:.6e} {unit}", eval_map(m, f.x_full));
    }
    s
}

/// The values of the leaves of a phase's expressions at one node (or of the
/// model-level expressions).
struct Leaves<'a> {
    model: &'a Model,
    phase: Option<&'a Phase>,
    /// The node function's inputs at the node.
    node: Vec<f64>,
    inputs: Option<&'a crate::ocp::node_fn::NodeInputs>,
    designs: Vec<f64>,
}

impl<'a> Leaves<'a> {
    fn new(f: &'a Failure<'_>, phase: Option<usize>, node: Option<usize>) -> Leaves<'a> {
        let designs = f
            .model
            .designs
            .iter()
            .zip(&f.tr.design_vars)
            .map(|(d, &j)| d.value(f.x_full[j]))
            .collect();
        let (node_values, inputs) = match (phase, node) {
            (Some(p), Some(k)) => {
                let pm = &f.tr.phases[p];
                let nn = pm.nodes.len();
                let ins = &pm.node_fn.inputs;
                let maps = &f.tr.phase_inputs[p];
                let v = (0..ins.n)
                    .map(|i| {
                        maps.get(i * nn + k)
                            .map_or(f64::NAN, |m| eval_map(m, f.x_full))
                    })
                    .collect();
                (v, Some(ins))
            }
            _ => (vec![], None),
        };
        Leaves {
            model: f.model,
            phase: phase.map(|p| &f.model.phases[p]),
            node: node_values,
            inputs,
            designs,
        }
    }

    fn value(&self, v: VarRef) -> f64 {
        let at = |i: Option<&usize>| i.and_then(|&i| self.node.get(i)).copied();
        let ins = self.inputs;
        let dt_dtau = || {
            let ins = ins?;
            Some(at(Some(&ins.c))? * at(Some(&ins.duration))? / 2.0)
        };
        let r = match v {
            VarRef::Param(i) => self.model.params.get(i).map(|p| p.value),
            VarRef::Design(i) => self.designs.get(i).copied(),
            VarRef::Time => {
                ins.and_then(|n| Some(at(Some(&n.t0))? + at(Some(&n.s))? * at(Some(&n.duration))?))
            }
            VarRef::T0 => ins.and_then(|n| at(Some(&n.t0))),
            VarRef::Duration => ins.and_then(|n| at(Some(&n.duration))),
            VarRef::State(i) => ins.and_then(|n| at(n.states.get(i))),
            VarRef::Control(i) => ins.and_then(|n| at(n.controls.get(i))),
            VarRef::ControlRate(i) => ins.and_then(|n| Some(at(n.rates.get(i))? / dt_dtau()?)),
            VarRef::ControlRate2(i) => {
                ins.and_then(|n| Some(at(n.rates2.get(i))? / dt_dtau()?.powi(2)))
            }
            VarRef::Algebraic(i) => ins.and_then(|n| at(n.algebraics.get(i))),
            VarRef::StateRate(i) => self
                .phase
                .and_then(|p| p.states.get(i))
                .map(|s| evaluate(self.model, s.rate, self, &mut None)),
            VarRef::Arg(_) => None,
        };
        r.unwrap_or(f64::NAN)
    }
}

/// The first operation of `root` that gives a non-finite value from finite
/// operands, described with its operands.
fn culprit(model: &Model, phase: Option<usize>, root: ExprId, leaves: &Leaves) -> Option<String> {
    let mut found = Some(None);
    let v = evaluate(model, root, leaves, &mut found);
    let names = Names { model, phase };
    match found.flatten() {
        Some((id, operands)) => {
            let shown: Vec<String> = operands.iter().map(|x| format!("{x:.6e}")).collect();
            Some(format!(
                "`{}` is {} (operand{} {})",
                names.show(id, 4),
                first_bad(model, id, leaves),
                if operands.len() == 1 { "" } else { "s" },
                shown.join(", ")
            ))
        }
        None if !v.is_finite() => Some(format!("its value is {v}")),
        None => None,
    }
}

/// The value of node `id` (for the message).
fn first_bad(model: &Model, id: ExprId, leaves: &Leaves) -> f64 {
    evaluate(model, id, leaves, &mut None)
}

/// Evaluates `root` in f64 (iteratively, children first; a `Select`
/// evaluates only the branch it takes). With `trace`, records the first
/// node whose operands are finite but whose value is not.
fn evaluate(
    model: &Model,
    root: ExprId,
    leaves: &Leaves,
    trace: &mut Option<Option<(ExprId, Vec<f64>)>>,
) -> f64 {
    let arena = &model.exprs;
    let mut memo: HashMap<ExprId, f64> = HashMap::new();
    let mut stack = vec![(root, false)];
    while let Some((id, expanded)) = stack.pop() {
        if memo.contains_key(&id) {
            continue;
        }
        let node = arena.get(id);
        if let ExprNode::Select(c, a, b) = node {
            match memo.get(c) {
                None => {
                    stack.push((id, false));
                    stack.push((*c, false));
                }
                Some(&cv) => {
                    let pick = if cv != 0.0 { *a } else { *b };
                    match memo.get(&pick) {
                        Some(&v) => {
                            memo.insert(id, v);
                        }
                        None => {
                            stack.push((id, false));
                            stack.push((pick, false));
                        }
                    }
                }
            }
            continue;
        }
        let kids = crate::ir::ops::operands(node);
        if !expanded {
            stack.push((id, true));
            stack.extend(
                kids.iter()
                    .filter(|k| !memo.contains_key(k))
                    .map(|&k| (k, false)),
            );
            continue;
        }
        let ops: Vec<f64> = kids.iter().map(|k| memo[k]).collect();
        let v = apply(model, node, &ops, leaves);
        if let Some(t @ None) = trace.as_mut() {
            if !v.is_finite() && ops.iter().all(|o| o.is_finite()) && !ops.is_empty() {
                *t = Some((id, ops));
            }
        }
        memo.insert(id, v);
    }
    memo.get(&root).copied().unwrap_or(f64::NAN)
}

fn apply(model: &Model, node: &ExprNode, o: &[f64], leaves: &Leaves) -> f64 {
    match node {
        ExprNode::Const(v) => *v,
        ExprNode::Var(v) => leaves.value(*v),
        // The op table the tape evaluates with, so the culprit is the tape's.
        ExprNode::Unary(op, _) => crate::ir::ops::unary(*op, o[0]),
        ExprNode::Binary(op, _, _) => crate::ir::ops::binary(*op, o[0], o[1]),
        ExprNode::Powi(_, n) => o[0].powi(*n),
        ExprNode::Select(..) => f64::NAN,
        ExprNode::Table1(t, _) => match model.tables.get(*t) {
            Some(Table::One(tab)) => tab.eval(o[0]),
            _ => f64::NAN,
        },
        ExprNode::Table2(t, _, _) => match model.tables.get(*t) {
            Some(Table::Two(tab)) => tab.eval(o[0], o[1]),
            _ => f64::NAN,
        },
    }
}

/// Shows IR expressions in the language's notation with the leaves' names.
struct Names<'a> {
    model: &'a Model,
    phase: Option<usize>,
}

impl Names<'_> {
    fn leaf(&self, v: VarRef) -> String {
        let ph = self.phase.map(|p| &self.model.phases[p]);
        let named = |n: Option<&String>, i: usize, what: &str| {
            n.cloned().unwrap_or_else(|| format!("{what}{i}"))
        };
        match v {
            VarRef::Param(i) => named(self.model.params.get(i).map(|p| &p.name), i, "param"),
            VarRef::Design(i) => named(self.model.designs.get(i).map(|d| &d.name), i, "design"),
            VarRef::Time => ph.map_or("t".into(), |p| p.time.name.clone()),
            VarRef::T0 => "t0".into(),
            VarRef::Duration => "duration".into(),
            VarRef::State(i) => named(ph.and_then(|p| p.states.get(i)).map(|s| &s.name), i, "x"),
            VarRef::StateRate(i) => format!(
                "der({})",
                named(ph.and_then(|p| p.states.get(i)).map(|s| &s.name), i, "x")
            ),
            VarRef::Control(i) => {
                named(ph.and_then(|p| p.controls.get(i)).map(|s| &s.name), i, "u")
            }
            VarRef::ControlRate(i) | VarRef::ControlRate2(i) => format!(
                "rate({})",
                named(ph.and_then(|p| p.controls.get(i)).map(|s| &s.name), i, "u")
            ),
            VarRef::Algebraic(i) => named(
                ph.and_then(|p| p.algebraics.get(i)).map(|s| &s.name),
                i,
                "z",
            ),
            VarRef::Arg(i) => format!("arg{i}"),
        }
    }

    /// `id` as text, with subexpressions deeper than `depth` shown as `…`.
    fn show(&self, id: ExprId, depth: usize) -> String {
        if depth == 0 {
            return "…".into();
        }
        let s = |e: &ExprId| self.show(*e, depth - 1);
        match self.model.exprs.get(id) {
            ExprNode::Const(v) => format!("{v}"),
            ExprNode::Var(v) => self.leaf(*v),
            ExprNode::Unary(UnOp::Neg, a) => format!("-{}", s(a)),
            ExprNode::Unary(UnOp::Not, a) => format!("not {}", s(a)),
            ExprNode::Unary(op, a) => format!("{}({})", format!("{op:?}").to_lowercase(), s(a)),
            ExprNode::Binary(op, a, b) => {
                let sym = match op {
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Mul => "*",
                    BinOp::Div => "/",
                    BinOp::Pow => "^",
                    BinOp::Lt => "<",
                    BinOp::Le => "<=",
                    BinOp::Gt => ">",
                    BinOp::Ge => ">=",
                    BinOp::Eq => "==",
                    BinOp::Ne => "!=",
                    BinOp::And => "and",
                    BinOp::Or => "or",
                    BinOp::Atan2 | BinOp::Min | BinOp::Max => {
                        let f = format!("{op:?}").to_lowercase();
                        return format!("{f}({}, {})", s(a), s(b));
                    }
                };
                format!("({} {sym} {})", s(a), s(b))
            }
            ExprNode::Powi(a, n) => format!("{}^{n}", s(a)),
            ExprNode::Select(c, a, b) => format!("if {} then {} else {}", s(c), s(a), s(b)),
            ExprNode::Table1(t, a) => format!("table{t}({})", s(a)),
            ExprNode::Table2(t, a, b) => format!("table{t}({}, {})", s(a), s(b)),
        }
    }
}
