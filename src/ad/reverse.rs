//! Hessians of a weighted output sum by forward-over-reverse sweeps: one
//! forward pass in `DualSVec64<K>` (the inputs seeded with `K` compressed
//! directions, the columns of a seed matrix `S`) that records each
//! instruction's partial derivatives with respect to its operands, then
//! one reverse pass that propagates the adjoints `w` of the outputs in the
//! same number type. The inputs' adjoints are then `∇(wᵀf)` (real parts)
//! and `∇²(wᵀf) S` (their `K` derivative parts), from which the Hessian
//! entries are read directly (see [`Recovery`]).
//!
//! The reverse pass runs over the tape's reused slots: an instruction's
//! destination never aliases its operands, so its adjoint is complete when
//! the reverse pass reaches it (every reader of that value comes later in
//! the tape), and it is cleared there for the value the slot held before.
//! Instructions skipped by a branch guard record zero partials at the
//! skipped points, so stale operands contribute nothing.
//!
//! The partials come from the operation itself, evaluated on
//! `Dual<DualSVec64<K>>` with a unit derivative on one operand: the same
//! op table as every other evaluation, no second set of derivative rules.

use super::ops::{self, AdScalar};
use super::sparsity::Pattern;
use super::tape::{Instr, Tape};
use crate::ir::{BinOp, UnOp};
use num_dual::{Dual, DualNum, DualSVec64};

/// Bytes of work slots and adjoints per chunk of points (the recorded
/// partials, written once forward and read once back, are not counted).
const CHUNK_BYTES: usize = 256 * 1024;

/// Points per chunk at most.
const CHUNK_MAX: usize = 16;

/// How each Hessian entry is read from `∇²(wᵀf) S`: the seed colour of each
/// input (`usize::MAX` for an input outside the Hessian pattern), and for
/// each entry of the pattern the row (an input) and colour at which it
/// stands alone.
///
/// The colouring: the `t` inputs with the most neighbours ("dense", such as
/// a phase's duration) get a colour each; the others are coloured greedily
/// so that no two of one colour share a row that is not dense. An entry
/// between two other inputs is read at either one's row and the other's
/// colour; an entry with a dense end `d` at the other end's row and `d`'s
/// colour. `t` is chosen to need the fewest colours.
#[derive(Clone, Debug)]
pub(crate) struct Recovery {
    pub n_colours: usize,
    pub colour: Vec<usize>,
    pub entries: Vec<(usize, usize)>,
}

impl Recovery {
    pub(crate) fn new(pattern: &Pattern, n: usize) -> Recovery {
        let mut rows: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (r, c) in pattern.iter() {
            rows[r].push(c);
            if r != c {
                rows[c].push(r);
            }
        }
        let mut by_degree: Vec<usize> = (0..n).filter(|&i| !rows[i].is_empty()).collect();
        by_degree.sort_by_key(|&i| std::cmp::Reverse(rows[i].len()));
        let max_dense = by_degree.len().min(8);
        let mut best: Option<(usize, usize, Vec<usize>)> = None;
        for t in 0..=max_dense {
            let (k, colour) = colour_with_dense(&rows, &by_degree, t);
            if best.as_ref().is_none_or(|(_, bk, _)| k < *bk) {
                best = Some((t, k, colour));
            }
        }
        let (n_dense, n_colours, colour) = best.unwrap_or((0, 0, vec![usize::MAX; n]));
        // Dense inputs have the colours below `n_dense`, each its own.
        let dense = |i: usize| colour[i] < n_dense;
        let entries = pattern
            .iter()
            .map(|(r, c)| {
                if dense(c) {
                    (r, colour[c])
                } else if dense(r) {
                    (c, colour[r])
                } else {
                    (r, colour[c])
                }
            })
            .collect();
        Recovery {
            n_colours,
            colour,
            entries,
        }
    }
}

/// Colours with the first `t` inputs of `by_degree` dense: `(colours, colour)`.
fn colour_with_dense(rows: &[Vec<usize>], by_degree: &[usize], t: usize) -> (usize, Vec<usize>) {
    let n = rows.len();
    let mut colour = vec![usize::MAX; n];
    let mut is_dense = vec![false; n];
    for (k, &i) in by_degree[..t].iter().enumerate() {
        colour[i] = k;
        is_dense[i] = true;
    }
    let mut n_colours = t;
    let mut taken: Vec<bool> = Vec::new();
    for &c in &by_degree[t..] {
        taken.clear();
        taken.resize(n_colours + 1, false);
        for &r in rows[c].iter().filter(|&&r| !is_dense[r]) {
            for &b in &rows[r] {
                if b != c && !is_dense[b] && colour[b] != usize::MAX {
                    taken[colour[b]] = true;
                }
            }
        }
        let k = (t..).find(|&k| !taken[k]).unwrap_or(n_colours);
        colour[c] = k;
        n_colours = n_colours.max(k + 1);
    }
    (n_colours, colour)
}

/// The value and derivative of `f` at `a`, both in `T`.
#[inline(always)]
fn d1<T: AdScalar>(a: T, f: impl Fn(Dual<T>) -> Dual<T>) -> (T, T) {
    let r = f(Dual::new(a, T::one()));
    (r.re, r.eps)
}

/// The value of `f(a, b)` and its partials with respect to `a` and `b`.
#[inline(always)]
fn d2<T: AdScalar>(a: T, b: T, f: impl Fn(Dual<T>, Dual<T>) -> Dual<T>) -> (T, T, T) {
    let ra = f(Dual::new(a, T::one()), Dual::from_re(b));
    let rb = f(Dual::from_re(a), Dual::new(b, T::one()));
    (ra.re, ra.eps, rb.eps)
}

/// Buffers of one chunk: work slots, partials and adjoints.
pub(crate) struct RevWs<const K: usize> {
    work: Vec<DualSVec64<K>>,
    partials: Vec<DualSVec64<K>>,
    adj: Vec<DualSVec64<K>>,
    xbar: Vec<DualSVec64<K>>,
}

impl<const K: usize> Default for RevWs<K> {
    fn default() -> Self {
        RevWs {
            work: vec![],
            partials: vec![],
            adj: vec![],
            xbar: vec![],
        }
    }
}

/// Points per chunk of [`sweep`].
fn chunk_points<T>(tape: &Tape) -> usize {
    let per_point = (2 * tape.n_slots + tape.n_inputs).max(1) * std::mem::size_of::<T>();
    (CHUNK_BYTES / per_point).clamp(1, CHUNK_MAX)
}

/// The Hessian entries (`vals[e * n + k]`, `rec.entries` order) of
/// `Σ_j w[j * n + k] f_j` at the `n` points `x[i * n + k]`; `vals` is added to.
pub(crate) fn sweep<const K: usize>(
    rec: &Recovery,
    ws: &mut RevWs<K>,
    tape: &Tape,
    n: usize,
    x: &[f64],
    w: &[f64],
    vals: &mut [f64],
) {
    type T<const K: usize> = DualSVec64<K>;
    let zero = T::<K>::from_re(0.0);
    let one = T::<K>::from_re(1.0);
    let (ni, ns, nins) = (tape.n_inputs, tape.n_slots, tape.instrs.len());
    let m_max = chunk_points::<T<K>>(tape).min(n.max(1));
    ws.work.resize(ns * m_max, zero);
    ws.partials.resize(2 * nins * m_max, zero);
    ws.adj.resize(ns * m_max, zero);
    ws.xbar.resize(ni * m_max, zero);
    let seeds: Vec<Option<T<K>>> = rec
        .colour
        .iter()
        .map(|&c| (c != usize::MAX).then(|| zero.derivative(c)))
        .collect();
    let mut k0 = 0;
    while k0 < n {
        let m = m_max.min(n - k0);
        let (work, part) = (&mut ws.work[..], &mut ws.partials[..]);
        // Forward: values in the work slots (`[slot * m + k]`), partials
        // of instruction `p` in `part[(2p + o) * m + k]`.
        for (p, (ins, g)) in tape.instrs.iter().zip(&tape.guards).enumerate() {
            let on = |work: &[T<K>], k: usize| match g {
                Some(g) => (work[g.slot as usize * m + k].re != 0.0) == g.when,
                None => true,
            };
            macro_rules! un {
                ($dst:expr, $a:expr, |$v:ident| $e:expr) => {{
                    let (dst, a) = ($dst as usize * m, $a as usize * m);
                    for k in 0..m {
                        if on(work, k) {
                            let (y, pa) = d1(work[a + k], |$v| $e);
                            work[dst + k] = y;
                            part[2 * p * m + k] = pa;
                        } else {
                            part[2 * p * m + k] = zero;
                        }
                    }
                }};
            }
            macro_rules! bin {
                ($dst:expr, $a:expr, $b:expr, |$u:ident, $v:ident| $e:expr) => {{
                    let (dst, a, b) = ($dst as usize * m, $a as usize * m, $b as usize * m);
                    for k in 0..m {
                        if on(work, k) {
                            let (y, pa, pb) = d2(work[a + k], work[b + k], |$u, $v| $e);
                            work[dst + k] = y;
                            part[2 * p * m + k] = pa;
                            part[(2 * p + 1) * m + k] = pb;
                        } else {
                            part[2 * p * m + k] = zero;
                            part[(2 * p + 1) * m + k] = zero;
                        }
                    }
                }};
            }
            // The common operations with their partials in closed form.
            macro_rules! unp {
                ($dst:expr, $a:expr, |$v:ident| $e:expr) => {{
                    let (dst, a) = ($dst as usize * m, $a as usize * m);
                    for k in 0..m {
                        if on(work, k) {
                            let $v = work[a + k];
                            let (y, pa) = $e;
                            work[dst + k] = y;
                            part[2 * p * m + k] = pa;
                        } else {
                            part[2 * p * m + k] = zero;
                        }
                    }
                }};
            }
            match *ins {
                Instr::Input { dst, i } => {
                    for k in 0..m {
                        let mut v = T::<K>::from_re(x[i as usize * n + k0 + k]);
                        if let Some(s) = &seeds[i as usize] {
                            v.eps = s.eps;
                        }
                        work[dst as usize * m + k] = v;
                    }
                }
                Instr::Const { dst, v } => {
                    work[dst as usize * m..][..m].fill(T::<K>::from_re(v));
                }
                Instr::Un { op, dst, a } => match op {
                    UnOp::Neg => unp!(dst, a, |v| (-v, -one)),
                    UnOp::Sqrt => unp!(dst, a, |v| {
                        let y = v.sqrt();
                        (y, y.recip() * 0.5)
                    }),
                    UnOp::Exp => unp!(dst, a, |v| {
                        let y = v.exp();
                        (y, y)
                    }),
                    UnOp::Log => unp!(dst, a, |v| (v.ln(), v.recip())),
                    UnOp::Sin => unp!(dst, a, |v| v.sin_cos()),
                    UnOp::Cos => unp!(dst, a, |v| {
                        let (s, c) = v.sin_cos();
                        (c, -s)
                    }),
                    UnOp::Tanh => unp!(dst, a, |v| {
                        let y = v.tanh();
                        (y, one - y * y)
                    }),
                    _ => un!(dst, a, |v| ops::unary(op, v)),
                },
                Instr::SinCos { s, c, a } => {
                    let (s, c, a) = (s as usize * m, c as usize * m, a as usize * m);
                    for k in 0..m {
                        if on(work, k) {
                            let (vs, vc) = work[a + k].sin_cos();
                            work[s + k] = vs;
                            work[c + k] = vc;
                            part[2 * p * m + k] = vc;
                            part[(2 * p + 1) * m + k] = -vs;
                        } else {
                            part[2 * p * m + k] = zero;
                            part[(2 * p + 1) * m + k] = zero;
                        }
                    }
                }
                Instr::Bin { op, dst, a, b } => match op {
                    BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div => {
                        let (dst, a, b) = (dst as usize * m, a as usize * m, b as usize * m);
                        for k in 0..m {
                            if !on(work, k) {
                                part[2 * p * m + k] = zero;
                                part[(2 * p + 1) * m + k] = zero;
                                continue;
                            }
                            let (va, vb) = (work[a + k], work[b + k]);
                            let (y, pa, pb) = match op {
                                BinOp::Add => (va + vb, one, one),
                                BinOp::Sub => (va - vb, one, -one),
                                BinOp::Mul => (va * vb, vb, va),
                                _ => {
                                    let r = vb.recip();
                                    let y = va * r;
                                    (y, r, -y * r)
                                }
                            };
                            work[dst + k] = y;
                            part[2 * p * m + k] = pa;
                            part[(2 * p + 1) * m + k] = pb;
                        }
                    }
                    _ => bin!(dst, a, b, |u, v| ops::binary(op, u, v)),
                },
                Instr::BinSC { op, dst, a, c } => match op {
                    BinOp::Add => unp!(dst, a, |v| (v + c, one)),
                    BinOp::Sub => unp!(dst, a, |v| (v - c, one)),
                    BinOp::Mul => unp!(dst, a, |v| (v * c, T::<K>::from_re(c))),
                    BinOp::Div => unp!(dst, a, |v| (v / c, T::<K>::from_re(1.0 / c))),
                    _ => un!(dst, a, |v| ops::bin_sc(op, v, c)),
                },
                Instr::BinCS { op, dst, c, b } => match op {
                    BinOp::Add => unp!(dst, b, |v| (v + c, one)),
                    BinOp::Sub => unp!(dst, b, |v| (-v + c, -one)),
                    BinOp::Mul => unp!(dst, b, |v| (v * c, T::<K>::from_re(c))),
                    BinOp::Div => unp!(dst, b, |v| {
                        let r = v.recip();
                        (r * c, -(r * r) * c)
                    }),
                    _ => un!(dst, b, |v| ops::bin_cs(op, c, v)),
                },
                Instr::Powi { dst, a, n } if n >= 1 => unp!(dst, a, |v| {
                    let q = v.powi(n - 1);
                    (q * v, q * f64::from(n))
                }),
                Instr::Powi { dst, a, n } => un!(dst, a, |v| ops::powi(v, n)),
                Instr::Powf { dst, a, p: e } => un!(dst, a, |v| ops::powf(v, e)),
                Instr::Select { dst, c, a, b } => {
                    let (dst, c, a, b) = (
                        dst as usize * m,
                        c as usize * m,
                        a as usize * m,
                        b as usize * m,
                    );
                    for k in 0..m {
                        if !on(work, k) {
                            part[2 * p * m + k] = zero;
                            part[(2 * p + 1) * m + k] = zero;
                            continue;
                        }
                        let first = work[c + k].re != 0.0;
                        work[dst + k] = ops::select(work[c + k], work[a + k], work[b + k]);
                        let (pa, pb) = if first { (one, zero) } else { (zero, one) };
                        part[2 * p * m + k] = pa;
                        part[(2 * p + 1) * m + k] = pb;
                    }
                }
                Instr::Table1 { dst, t, a } => {
                    let tab = &*tape.tables1[t as usize];
                    un!(dst, a, |v| tab.eval(v))
                }
                Instr::Table2 { dst, t, a, b } => {
                    let tab = &*tape.tables2[t as usize];
                    bin!(dst, a, b, |u, v| tab.eval(u, v))
                }
                Instr::Output { .. } => {}
            }
        }
        // Reverse: the adjoints of the slots, seeded by the outputs' weights.
        let (adj, xbar) = (&mut ws.adj[..ns * m], &mut ws.xbar[..ni * m]);
        adj.fill(zero);
        xbar.fill(zero);
        for (p, ins) in tape.instrs.iter().enumerate().rev() {
            let pa = &part[2 * p * m..][..m];
            let pb = &part[(2 * p + 1) * m..][..m];
            macro_rules! back1 {
                ($dst:expr, $a:expr) => {{
                    let (dst, a) = ($dst as usize * m, $a as usize * m);
                    for k in 0..m {
                        let y = std::mem::replace(&mut adj[dst + k], zero);
                        adj[a + k] += y * pa[k];
                    }
                }};
            }
            macro_rules! back2 {
                ($dst:expr, $a:expr, $b:expr) => {{
                    let (dst, a, b) = ($dst as usize * m, $a as usize * m, $b as usize * m);
                    for k in 0..m {
                        let y = std::mem::replace(&mut adj[dst + k], zero);
                        adj[a + k] += y * pa[k];
                        adj[b + k] += y * pb[k];
                    }
                }};
            }
            match *ins {
                Instr::Output { j, src } => {
                    let wj = &w[j as usize * n + k0..][..m];
                    for k in 0..m {
                        adj[src as usize * m + k] += T::<K>::from_re(wj[k]);
                    }
                }
                Instr::Input { dst, i } => {
                    let (dst, i) = (dst as usize * m, i as usize * m);
                    for k in 0..m {
                        let y = std::mem::replace(&mut adj[dst + k], zero);
                        xbar[i + k] += y;
                    }
                }
                Instr::Const { dst, .. } => adj[dst as usize * m..][..m].fill(zero),
                Instr::Un { dst, a, .. }
                | Instr::BinSC { dst, a, .. }
                | Instr::Powi { dst, a, .. }
                | Instr::Powf { dst, a, .. }
                | Instr::Table1 { dst, a, .. } => back1!(dst, a),
                Instr::BinCS { dst, b, .. } => back1!(dst, b),
                Instr::Bin { dst, a, b, .. }
                | Instr::Select { dst, a, b, .. }
                | Instr::Table2 { dst, a, b, .. } => back2!(dst, a, b),
                Instr::SinCos { s, c, a } => {
                    let (s, c, a) = (s as usize * m, c as usize * m, a as usize * m);
                    for k in 0..m {
                        let ys = std::mem::replace(&mut adj[s + k], zero);
                        let yc = std::mem::replace(&mut adj[c + k], zero);
                        adj[a + k] += ys * pa[k] + yc * pb[k];
                    }
                }
            }
        }
        for (e, &(row, col)) in rec.entries.iter().enumerate() {
            let out = &mut vals[e * n + k0..][..m];
            for (o, xb) in out.iter_mut().zip(&xbar[row * m..][..m]) {
                if let Some(d) = &xb.eps.0 {
                    *o += d[col];
                }
            }
        }
        k0 += m;
    }
}
