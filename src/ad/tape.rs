//! Tape compiler: the outputs' part of a [`Graph`], topologically sorted into a
//! flat list of instructions over a work array, as CasADi's `SXFunction` does
//! (sorted DAG → "scalar atomic" instructions over reused work slots).
//!
//! - The instructions follow a depth-first post-order of the outputs'
//!   nodes (operands in order), so a `select`'s condition comes before the
//!   work only its branches need; such work gets a branch guard ([`Guard`])
//!   and is skipped at the points where its branch is not taken.
//! - A constant operand of a binary operation is kept in the instruction
//!   (`BinSC`/`BinCS`) instead of occupying a slot.
//! - Slots are reused: a slot is freed after the last instruction that reads
//!   it (liveness). The destination of an instruction is allocated before its
//!   operands are freed, so it never aliases an operand (the batched loops
//!   rely on this).
//! - `sin(a)` and `cos(a)` of the same operand are computed by one `SinCos`
//!   instruction (bit-identical to computing them apart).
//! - Outputs are copied out right after the node is computed.

use super::graph::{Graph, Node, NodeId};
use crate::interp::{Table1D, Table2D};
use crate::ir::{BinOp, UnOp};
use std::collections::HashMap;
use std::fmt;
use std::sync::Arc;

/// One tape instruction. Slots are indices into the work array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instr {
    Input {
        dst: u32,
        i: u32,
    },
    Const {
        dst: u32,
        v: f64,
    },
    Un {
        op: UnOp,
        dst: u32,
        a: u32,
    },
    /// `sin(a)` into `s` and `cos(a)` into `c`, computed together.
    SinCos {
        s: u32,
        c: u32,
        a: u32,
    },
    Bin {
        op: BinOp,
        dst: u32,
        a: u32,
        b: u32,
    },
    /// `a op c` with a constant right operand.
    BinSC {
        op: BinOp,
        dst: u32,
        a: u32,
        c: f64,
    },
    /// `c op b` with a constant left operand.
    BinCS {
        op: BinOp,
        dst: u32,
        c: f64,
        b: u32,
    },
    Powi {
        dst: u32,
        a: u32,
        n: i32,
    },
    Powf {
        dst: u32,
        a: u32,
        p: f64,
    },
    Select {
        dst: u32,
        c: u32,
        a: u32,
        b: u32,
    },
    Table1 {
        dst: u32,
        t: u32,
        a: u32,
    },
    Table2 {
        dst: u32,
        t: u32,
        a: u32,
        b: u32,
    },
    /// `y[j] = work[src]`.
    Output {
        j: u32,
        src: u32,
    },
}

/// Branch guard of an instruction: it is needed only where the condition in
/// `slot` is true (`when`) or false (`!when`), being used only by that branch
/// of `select`s on that condition. Evaluation skips it elsewhere, so
/// `if M < 1.15 then f(M) else g(M)` costs about one branch per point, not two.
/// Skipped points leave stale values in the slot; only the guarded
/// instruction's same-guard users and the selects (which ignore them) read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Guard {
    pub slot: u32,
    pub when: bool,
}

/// Worth skipping: transcendental functions, powers and tables. Arithmetic
/// is cheaper unmasked (and vectorises); it may then run on stale operands
/// at skipped points, whose results are never used.
fn expensive(ins: &Instr) -> bool {
    match *ins {
        Instr::Un { op, .. } => !matches!(op, UnOp::Neg | UnOp::Abs | UnOp::Not),
        Instr::Bin { op, .. } | Instr::BinSC { op, .. } | Instr::BinCS { op, .. } => {
            matches!(op, BinOp::Pow | BinOp::Atan2)
        }
        Instr::SinCos { .. } | Instr::Powf { .. } | Instr::Table1 { .. } | Instr::Table2 { .. } => {
            true
        }
        Instr::Powi { n, .. } => !(-1..=2).contains(&n),
        _ => false,
    }
}

/// Branch guards of the nodes (see [`Guard`]), by a reverse pass over the
/// emission order: a node used only as the `a` (`b`) operand of selects on
/// condition `c`, or only by nodes with guard `(c, true)` (`(c, false)`),
/// gets that guard; any other mix of uses (or being an output) gives none.
/// Nested selects keep the innermost condition, which is conservative.
fn branch_guards(
    nodes: &[Node],
    order: &[usize],
    needed: &[bool],
    is_output: &[bool],
    folds: &dyn Fn(usize, usize) -> bool,
) -> Vec<Option<(NodeId, bool)>> {
    #[derive(Clone, Copy, PartialEq)]
    enum G {
        Unset,
        Always,
        When(NodeId, bool),
    }
    let mut g = vec![G::Unset; nodes.len()];
    for &v in order {
        if is_output[v] {
            g[v] = G::Always;
        }
    }
    for &v in order.iter().rev() {
        if !needed[v] {
            continue;
        }
        if g[v] == G::Unset {
            g[v] = G::Always;
        }
        for (p, a) in nodes[v].operands().enumerate() {
            if folds(v, p) {
                continue;
            }
            let contrib = match (nodes[v], p) {
                (Node::Select(c, _, _), 1) => G::When(c, true),
                (Node::Select(c, _, _), 2) => G::When(c, false),
                _ => g[v],
            };
            let ga = &mut g[a.index()];
            *ga = match *ga {
                G::Unset => contrib,
                x if x == contrib => x,
                _ => G::Always,
            };
        }
    }
    g.into_iter()
        .map(|x| match x {
            G::When(c, w) => Some((c, w)),
            _ => None,
        })
        .collect()
}

/// Emission order: depth-first post-order from the outputs, operands in
/// order (so a select's condition, its first operand, is computed before
/// anything only its branches need; the branch guards rely on it).
fn emission_order(nodes: &[Node], outputs: &[NodeId]) -> Vec<usize> {
    let mut reach = vec![false; nodes.len()];
    let mut order: Vec<usize> = Vec::new();
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for o in outputs {
        if reach[o.index()] {
            continue;
        }
        reach[o.index()] = true;
        stack.push((o.index(), 0));
        while let Some(top) = stack.last_mut() {
            let (v, next) = *top;
            match nodes[v].operands().nth(next) {
                Some(a) => {
                    top.1 += 1;
                    if !reach[a.index()] {
                        reach[a.index()] = true;
                        stack.push((a.index(), 0));
                    }
                }
                None => {
                    order.push(v);
                    stack.pop();
                }
            }
        }
    }
    order
}

/// Is operand `operand_pos` of node `v` folded into its instruction (a
/// constant operand of a binary operation)?
fn folds(nodes: &[Node], v: usize, operand_pos: usize) -> bool {
    if let Node::Binary(_, a, b) = nodes[v] {
        let ca = matches!(nodes[a.index()], Node::Const(_));
        let cb = matches!(nodes[b.index()], Node::Const(_));
        // Both constant never happens (the graph folds it); keep one in a slot then.
        return (operand_pos == 0 && ca && !cb) || (operand_pos == 1 && cb && !ca);
    }
    false
}

/// What the emission needs to know of the graph reachable from the
/// outputs, computed before any slot is given out.
struct Plan<'g> {
    nodes: &'g [Node],
    /// Nodes in emission order, and each node's position in it.
    order: Vec<usize>,
    pos: Vec<usize>,
    /// Materialised in a slot (not a folded constant).
    needed: Vec<bool>,
    /// Position of the last node that reads each node.
    last_use: Vec<usize>,
    /// Branch guard of each node, `(condition, when)`.
    guards: Vec<Option<(NodeId, bool)>>,
    /// The outputs each node is copied to.
    outs_of: Vec<Vec<u32>>,
    /// `(operand, is sin)` of each needed sin/cos: the later node of a
    /// sin/cos pair of one operand is computed with the earlier.
    trig: HashMap<(NodeId, bool), usize>,
}

impl<'g> Plan<'g> {
    fn new(nodes: &'g [Node], outputs: &[NodeId]) -> Plan<'g> {
        let nn = nodes.len();
        let order = emission_order(nodes, outputs);
        let mut pos = vec![usize::MAX; nn];
        for (i, &v) in order.iter().enumerate() {
            pos[v] = i;
        }
        let mut is_output = vec![false; nn];
        for o in outputs {
            is_output[o.index()] = true;
        }
        // Materialised nodes and last uses (as node positions).
        let mut needed = vec![false; nn];
        let mut last_use = vec![0usize; nn];
        for &v in &order {
            if !matches!(nodes[v], Node::Const(_)) || is_output[v] {
                needed[v] = true;
            }
            last_use[v] = pos[v];
            for (p, a) in nodes[v].operands().enumerate() {
                if !folds(nodes, v, p) {
                    needed[a.index()] = true;
                    last_use[a.index()] = last_use[a.index()].max(pos[v]);
                }
            }
        }
        let guards = branch_guards(nodes, &order, &needed, &is_output, &|v, p| {
            folds(nodes, v, p)
        });
        let mut outs_of: Vec<Vec<u32>> = vec![Vec::new(); nn];
        for (j, o) in outputs.iter().enumerate() {
            outs_of[o.index()].push(j as u32);
        }
        let mut trig = HashMap::new();
        for &v in &order {
            if let (true, Node::Unary(op @ (UnOp::Sin | UnOp::Cos), a)) = (needed[v], nodes[v]) {
                trig.insert((a, op == UnOp::Sin), v);
            }
        }
        Plan {
            nodes,
            order,
            pos,
            needed,
            last_use,
            guards,
            outs_of,
            trig,
        }
    }

    fn folds(&self, v: usize, operand_pos: usize) -> bool {
        folds(self.nodes, v, operand_pos)
    }
}

/// The tape being written: slots given out and freed, and the
/// instructions with their guards.
struct Emitter {
    /// Slot of each node (`u32::MAX` before it has one).
    slot: Vec<u32>,
    free: Vec<u32>,
    n_slots: u32,
    instrs: Vec<Instr>,
    guards: Vec<Option<Guard>>,
}

impl Emitter {
    fn alloc(&mut self) -> u32 {
        self.free.pop().unwrap_or_else(|| {
            self.n_slots += 1;
            self.n_slots - 1
        })
    }

    /// Emits needed node `v`: its instruction (unless a `SinCos` already
    /// computed it), its output copies, and frees the slots read for the
    /// last time.
    fn node(&mut self, plan: &Plan<'_>, v: usize, n_inputs: usize) -> Result<(), TapeError> {
        let nodes = plan.nodes;
        // Already computed by a SinCos instruction.
        let precomputed = self.slot[v] != u32::MAX;
        let dst = if precomputed {
            self.slot[v]
        } else {
            self.alloc()
        };
        self.slot[v] = dst;
        // The partner of a sin/cos pair computed here: its slot and node.
        let mut partner = None;
        if let (false, Node::Unary(op @ (UnOp::Sin | UnOp::Cos), a)) = (precomputed, nodes[v]) {
            if let Some(&u) = plan.trig.get(&(a, op != UnOp::Sin)) {
                if plan.pos[u] > plan.pos[v] {
                    let du = self.alloc();
                    self.slot[u] = du;
                    partner = Some((du, u));
                }
            }
        }
        if !precomputed {
            let ins = self.instr(plan, v, dst, partner.map(|p| p.0), n_inputs)?;
            // A runtime guard for expensive instructions needed by one
            // branch of a select only (both halves of a SinCos must agree).
            let g = match partner {
                Some((_, u)) if plan.guards[u] != plan.guards[v] => None,
                _ => plan.guards[v],
            };
            let g = g.and_then(|(c, when)| {
                let sc = self.slot[c.index()];
                let ok = expensive(&ins) && sc != u32::MAX && plan.pos[c.index()] < plan.pos[v];
                ok.then_some(Guard { slot: sc, when })
            });
            self.instrs.push(ins);
            self.guards.push(g);
        }
        for &j in &plan.outs_of[v] {
            self.instrs.push(Instr::Output { j, src: dst });
            self.guards.push(None);
        }
        // Free operands whose last use is this node (each once).
        let mut freed: [u32; 3] = [u32::MAX; 3];
        for (p, a) in nodes[v].operands().enumerate() {
            if plan.folds(v, p) || plan.last_use[a.index()] != plan.pos[v] {
                continue;
            }
            let sa = self.slot[a.index()];
            if !freed.contains(&sa) {
                freed[p] = sa;
                self.free.push(sa);
            }
        }
        if plan.last_use[v] == plan.pos[v] {
            self.free.push(dst);
        }
        Ok(())
    }

    /// The instruction of node `v` into slot `dst`; a sin or cos with
    /// `partner` (the other's slot) becomes one `SinCos`.
    fn instr(
        &self,
        plan: &Plan<'_>,
        v: usize,
        dst: u32,
        partner: Option<u32>,
        n_inputs: usize,
    ) -> Result<Instr, TapeError> {
        let nodes = plan.nodes;
        let s = |n: NodeId| self.slot[n.index()];
        let cv = |n: NodeId| match nodes[n.index()] {
            Node::Const(bits) => f64::from_bits(bits),
            _ => f64::NAN,
        };
        Ok(match (nodes[v], partner) {
            (Node::Unary(UnOp::Sin, a), Some(du)) => Instr::SinCos {
                s: dst,
                c: du,
                a: s(a),
            },
            (Node::Unary(UnOp::Cos, a), Some(du)) => Instr::SinCos {
                s: du,
                c: dst,
                a: s(a),
            },
            (Node::Input(i), _) => {
                if i as usize >= n_inputs {
                    return Err(TapeError::InputOutOfRange {
                        input: i as usize,
                        n_inputs,
                    });
                }
                Instr::Input { dst, i }
            }
            (Node::Const(bits), _) => Instr::Const {
                dst,
                v: f64::from_bits(bits),
            },
            (Node::Unary(op, a), _) => Instr::Un { op, dst, a: s(a) },
            (Node::Binary(op, a, b), _) => {
                if plan.folds(v, 0) {
                    Instr::BinCS {
                        op,
                        dst,
                        c: cv(a),
                        b: s(b),
                    }
                } else if plan.folds(v, 1) {
                    Instr::BinSC {
                        op,
                        dst,
                        a: s(a),
                        c: cv(b),
                    }
                } else {
                    Instr::Bin {
                        op,
                        dst,
                        a: s(a),
                        b: s(b),
                    }
                }
            }
            (Node::Powi(a, n), _) => Instr::Powi { dst, a: s(a), n },
            (Node::Powf(a, p), _) => Instr::Powf {
                dst,
                a: s(a),
                p: f64::from_bits(p),
            },
            (Node::Select(c, a, b), _) => Instr::Select {
                dst,
                c: s(c),
                a: s(a),
                b: s(b),
            },
            (Node::Table1(t, a), _) => Instr::Table1 { dst, t, a: s(a) },
            (Node::Table2(t, a, b), _) => Instr::Table2 {
                dst,
                t,
                a: s(a),
                b: s(b),
            },
        })
    }
}

/// Why a tape could not be compiled.
#[derive(Clone, Debug, PartialEq)]
pub enum TapeError {
    /// The graph reachable from the outputs uses input `i >= n_inputs`.
    InputOutOfRange { input: usize, n_inputs: usize },
    /// An output node id is not in the graph.
    NoSuchNode(u32),
}

impl fmt::Display for TapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TapeError::InputOutOfRange { input, n_inputs } => {
                write!(
                    f,
                    "the outputs use input {input} but the function has {n_inputs} inputs"
                )
            }
            TapeError::NoSuchNode(n) => write!(f, "node {n} is not in the graph"),
        }
    }
}

impl std::error::Error for TapeError {}

/// A compiled function `R^n_inputs -> R^n_outputs`.
#[derive(Clone, Debug)]
pub struct Tape {
    pub(crate) instrs: Vec<Instr>,
    /// Per instruction: evaluate only where the slot's value is (non-)zero.
    pub(crate) guards: Vec<Option<Guard>>,
    pub(crate) n_inputs: usize,
    pub(crate) n_outputs: usize,
    pub(crate) n_slots: usize,
    pub(crate) tables1: Vec<Arc<Table1D>>,
    pub(crate) tables2: Vec<Arc<Table2D>>,
}

impl Tape {
    /// Compiles `outputs` of `graph` (inputs numbered `0..n_inputs`).
    ///
    /// # Panics
    /// If the outputs depend on an input `>= n_inputs` or an output is not a
    /// node of `graph` (see [`try_compile`](Self::try_compile)).
    pub fn compile(graph: &Graph, n_inputs: usize, outputs: &[NodeId]) -> Tape {
        match Self::try_compile(graph, n_inputs, outputs) {
            Ok(t) => t,
            Err(e) => panic!("Tape::compile: {e}"),
        }
    }

    /// [`compile`](Self::compile) returning an error instead of panicking.
    pub fn try_compile(
        graph: &Graph,
        n_inputs: usize,
        outputs: &[NodeId],
    ) -> Result<Tape, TapeError> {
        let nodes = graph.nodes();
        for o in outputs {
            if o.index() >= nodes.len() {
                return Err(TapeError::NoSuchNode(o.0));
            }
        }
        let plan = Plan::new(nodes, outputs);
        let mut em = Emitter {
            slot: vec![u32::MAX; nodes.len()],
            free: Vec::new(),
            n_slots: 0,
            instrs: Vec::new(),
            guards: Vec::new(),
        };
        for &v in &plan.order {
            if plan.needed[v] {
                em.node(&plan, v, n_inputs)?;
            }
        }
        Ok(Tape {
            instrs: em.instrs,
            guards: em.guards,
            n_inputs,
            n_outputs: outputs.len(),
            n_slots: em.n_slots as usize,
            tables1: graph.tables1().to_vec(),
            tables2: graph.tables2().to_vec(),
        })
    }

    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }
    /// Number of instructions, the output copies included.
    pub fn n_instructions(&self) -> usize {
        self.instrs.len()
    }
    /// Size of the work array of one evaluation point.
    pub fn n_slots(&self) -> usize {
        self.n_slots
    }
    pub fn instructions(&self) -> &[Instr] {
        &self.instrs
    }
    /// Number of instructions with a branch guard (see [`Guard`]).
    pub fn n_guarded(&self) -> usize {
        self.guards.iter().filter(|g| g.is_some()).count()
    }
    /// Number of instructions that are a given binary operation (for tests and statistics).
    pub fn count_binary(&self, which: BinOp) -> usize {
        self.instrs
            .iter()
            .filter(|i| match i {
                Instr::Bin { op, .. } | Instr::BinSC { op, .. } | Instr::BinCS { op, .. } => {
                    *op == which
                }
                _ => false,
            })
            .count()
    }
}
