//! The evaluation loop of a [`Tape`], generic over the number type: `f64` for
//! values, `DualSVec64<K>` for K directional derivatives, `HyperDualSVec64`,
//! `Dual2` and friends for second derivatives. One body serves them all.
//!
//! Batched evaluation runs one instruction over many points before the next
//! (the work array holds one lane of points per slot), so the dispatch is
//! paid once per instruction and chunk, and the inner loop over points is a
//! plain loop over contiguous slices (vectorised for `f64` arithmetic).
//! Points are processed in chunks sized so the work array of a chunk stays
//! in cache (about 64 KiB).

use super::ops;
use super::ops::AdScalar;
use super::tape::{Guard, Instr, Tape};
use crate::interp::{Table1D, Table2D};
use crate::ir::{BinOp, UnOp};

/// Bytes of work array per chunk of points in [`Tape::eval_batch`].
const CHUNK_BYTES: usize = 64 * 1024;

impl Tape {
    /// Evaluates the tape at one point: `y = f(x)`. `work` is resized to
    /// [`n_slots`](Tape::n_slots) if shorter (keep it between calls to avoid
    /// allocating).
    ///
    /// # Panics
    /// If `x.len() != n_inputs` or `y.len() != n_outputs`.
    pub fn eval<D: AdScalar>(&self, x: &[D], y: &mut [D], work: &mut Vec<D>) {
        assert_eq!(x.len(), self.n_inputs, "Tape::eval: wrong number of inputs");
        assert_eq!(
            y.len(),
            self.n_outputs,
            "Tape::eval: wrong number of outputs"
        );
        if work.len() < self.n_slots {
            work.resize(self.n_slots, D::zero());
        }
        let w = &mut work[..];
        for (ins, g) in self.instrs.iter().zip(&self.guards) {
            if let Some(g) = g {
                if (w[g.slot as usize].re() != 0.0) != g.when {
                    continue;
                }
            }
            match *ins {
                Instr::Input { dst, i } => w[dst as usize] = x[i as usize],
                Instr::Const { dst, v } => w[dst as usize] = D::from(v),
                Instr::Un { op, dst, a } => w[dst as usize] = ops::unary(op, w[a as usize]),
                Instr::SinCos { s, c, a } => {
                    let (vs, vc) = w[a as usize].sin_cos();
                    w[s as usize] = vs;
                    w[c as usize] = vc;
                }
                Instr::Bin { op, dst, a, b } => {
                    let (va, vb) = (w[a as usize], w[b as usize]);
                    w[dst as usize] = match op {
                        BinOp::Add => va + vb,
                        BinOp::Sub => va - vb,
                        BinOp::Mul => va * vb,
                        BinOp::Div => va / vb,
                        _ => ops::binary(op, va, vb),
                    }
                }
                Instr::BinSC { op, dst, a, c } => {
                    w[dst as usize] = ops::bin_sc(op, w[a as usize], c)
                }
                Instr::BinCS { op, dst, c, b } => {
                    w[dst as usize] = ops::bin_cs(op, c, w[b as usize])
                }
                Instr::Powi { dst, a, n } => w[dst as usize] = ops::powi(w[a as usize], n),
                Instr::Powf { dst, a, p } => w[dst as usize] = ops::powf(w[a as usize], p),
                Instr::Select { dst, c, a, b } => {
                    w[dst as usize] = ops::select(w[c as usize], w[a as usize], w[b as usize])
                }
                Instr::Table1 { dst, t, a } => {
                    w[dst as usize] = self.tables1[t as usize].eval(w[a as usize])
                }
                Instr::Table2 { dst, t, a, b } => {
                    w[dst as usize] = self.tables2[t as usize].eval(w[a as usize], w[b as usize])
                }
                Instr::Output { j, src } => y[j as usize] = w[src as usize],
            }
        }
    }

    /// Evaluates the tape at `n_points` points at once. Layout: input `i` of
    /// point `k` is `x[i * n_points + k]`, output `j` of point `k` is
    /// `y[j * n_points + k]`. `work` is grown as needed and may be kept
    /// between calls.
    ///
    /// # Panics
    /// If `x.len() != n_inputs * n_points` or `y.len() != n_outputs * n_points`.
    pub fn eval_batch<D: AdScalar>(
        &self,
        n_points: usize,
        x: &[D],
        y: &mut [D],
        work: &mut Vec<D>,
    ) {
        assert_eq!(
            x.len(),
            self.n_inputs * n_points,
            "Tape::eval_batch: wrong input length"
        );
        assert_eq!(
            y.len(),
            self.n_outputs * n_points,
            "Tape::eval_batch: wrong output length"
        );
        if n_points == 0 {
            return;
        }
        let cap = self.chunk_points::<D>().min(n_points);
        if work.len() < self.n_slots * cap {
            work.resize(self.n_slots * cap, D::zero());
        }
        let mut k0 = 0;
        while k0 < n_points {
            let m = cap.min(n_points - k0);
            let chunk = Chunk {
                n_points,
                k0,
                m,
                stride: cap,
            };
            self.run_chunk(chunk, x, y, work);
            k0 += m;
        }
    }

    /// Points per chunk of [`eval_batch`](Self::eval_batch) for the number
    /// type `D` (the work array of a chunk is about 64 KiB).
    pub fn chunk_points<D>(&self) -> usize {
        let per_point = self.n_slots.max(1) * std::mem::size_of::<D>().max(1);
        (CHUNK_BYTES / per_point).clamp(8, 1024)
    }

    /// Runs the tape over the points `k0..k0 + m` of a batch.
    fn run_chunk<D: AdScalar>(&self, chunk: Chunk, x: &[D], y: &mut [D], work: &mut [D]) {
        let Chunk {
            n_points,
            k0,
            m,
            stride,
        } = chunk;
        let w = Lanes {
            ptr: work.as_mut_ptr(),
            len: work.len(),
            stride,
            m,
        };
        for (ins, g) in self.instrs.iter().zip(&self.guards) {
            if let Some(g) = g {
                if run_masked(self, ins, &w, *g) {
                    continue;
                }
            }
            match *ins {
                Instr::Input { dst, i } => {
                    w.dst(dst)
                        .copy_from_slice(&x[i as usize * n_points + k0..][..m]);
                }
                Instr::Const { dst, v } => w.dst(dst).fill(D::from(v)),
                Instr::Un { op, dst, a } => {
                    let (d, a) = w.dst_src(dst, a);
                    un_loop(op, d, a);
                }
                Instr::SinCos { s, c, a } => {
                    assert_ne!(s, c);
                    let (ds, va) = w.dst_src(s, a);
                    let (dc, _) = w.dst_src(c, a);
                    sincos_loop(ds, dc, va);
                }
                Instr::Bin { op, dst, a, b } => {
                    let (d, a, b) = w.dst_src2(dst, a, b);
                    bin_loop(op, d, a, b);
                }
                Instr::BinSC { op, dst, a, c } => {
                    let (d, a) = w.dst_src(dst, a);
                    bin_sc_loop(op, d, a, c);
                }
                Instr::BinCS { op, dst, c, b } => {
                    let (d, b) = w.dst_src(dst, b);
                    bin_cs_loop(op, d, c, b);
                }
                Instr::Powi { dst, a, n } => {
                    let (d, a) = w.dst_src(dst, a);
                    powi_loop(d, a, n);
                }
                Instr::Powf { dst, a, p } => {
                    let (d, a) = w.dst_src(dst, a);
                    d.iter_mut().zip(a).for_each(|(d, &a)| *d = ops::powf(a, p));
                }
                Instr::Select { dst, c, a, b } => {
                    let (d, a, b) = w.dst_src2(dst, a, b);
                    assert_ne!(dst, c);
                    select_loop(d, w.src(c), a, b);
                }
                Instr::Table1 { dst, t, a } => {
                    let (d, a) = w.dst_src(dst, a);
                    table1_loop(&self.tables1[t as usize], d, a);
                }
                Instr::Table2 { dst, t, a, b } => {
                    let (d, a, b) = w.dst_src2(dst, a, b);
                    table2_loop(&self.tables2[t as usize], d, a, b);
                }
                Instr::Output { j, src } => {
                    y[j as usize * n_points + k0..][..m].copy_from_slice(w.src(src));
                }
            }
        }
    }
}

/// A chunk of a batch of `n_points`: the points `k0..k0 + m`, whose work
/// array has `stride` points per slot.
#[derive(Clone, Copy)]
struct Chunk {
    n_points: usize,
    k0: usize,
    m: usize,
    stride: usize,
}

/// Runs a guarded instruction at the points where its guard holds; `false`
/// if the instruction kind is not one that is ever guarded (then it runs
/// unmasked).
#[inline(never)]
fn run_masked<D: AdScalar>(tape: &Tape, ins: &Instr, w: &Lanes<D>, g: Guard) -> bool {
    let cond = w.src(g.slot);
    let on = |k: usize| (cond[k].re() != 0.0) == g.when;
    macro_rules! masked1 {
        ($dst:expr, $a:expr, |$x:ident| $e:expr) => {{
            assert_ne!($dst, g.slot);
            let (d, a) = w.dst_src($dst, $a);
            for k in 0..d.len() {
                if on(k) {
                    let $x = a[k];
                    d[k] = $e;
                }
            }
        }};
    }
    macro_rules! masked2 {
        ($dst:expr, $a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
            assert_ne!($dst, g.slot);
            let (d, a, b) = w.dst_src2($dst, $a, $b);
            for k in 0..d.len() {
                if on(k) {
                    let ($x, $y) = (a[k], b[k]);
                    d[k] = $e;
                }
            }
        }};
    }
    match *ins {
        Instr::Un { op, dst, a } => masked1!(dst, a, |x| ops::unary(op, x)),
        Instr::SinCos { s, c, a } => {
            assert!(s != c && s != g.slot && c != g.slot);
            let (ds, va) = w.dst_src(s, a);
            let (dc, _) = w.dst_src(c, a);
            for k in 0..ds.len() {
                if on(k) {
                    (ds[k], dc[k]) = va[k].sin_cos();
                }
            }
        }
        Instr::Bin { op, dst, a, b } => masked2!(dst, a, b, |x, y| ops::binary(op, x, y)),
        Instr::BinSC { op, dst, a, c } => masked1!(dst, a, |x| ops::bin_sc(op, x, c)),
        Instr::BinCS { op, dst, c, b } => masked1!(dst, b, |x| ops::bin_cs(op, c, x)),
        Instr::Powi { dst, a, n } => masked1!(dst, a, |x| ops::powi(x, n)),
        Instr::Powf { dst, a, p } => masked1!(dst, a, |x| ops::powf(x, p)),
        Instr::Table1 { dst, t, a } => {
            let tab = &*tape.tables1[t as usize];
            masked1!(dst, a, |x| tab.eval(x))
        }
        Instr::Table2 { dst, t, a, b } => {
            let tab = &*tape.tables2[t as usize];
            masked2!(dst, a, b, |x, y| tab.eval(x, y))
        }
        _ => return false,
    }
    true
}

// One small function per instruction kind, each with its operation matched
// outside the loop over points: the loop bodies are monomorphic and small
// enough for the dual-number arithmetic to be inlined (and vectorised for
// `f64`), and the call costs once per instruction and chunk.

macro_rules! map1 {
    ($d:expr, $a:expr, |$x:ident| $e:expr) => {
        $d.iter_mut().zip($a).for_each(|(d, &$x)| *d = $e)
    };
}

macro_rules! map2 {
    ($d:expr, $a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {
        $d.iter_mut()
            .zip($a.iter().zip($b))
            .for_each(|(d, (&$x, &$y))| *d = $e)
    };
}

#[inline(never)]
fn un_loop<D: AdScalar>(op: UnOp, d: &mut [D], a: &[D]) {
    match op {
        UnOp::Neg => map1!(d, a, |x| -x),
        UnOp::Sqrt => map1!(d, a, |x| x.sqrt()),
        UnOp::Exp => map1!(d, a, |x| x.exp()),
        UnOp::Log => map1!(d, a, |x| x.ln()),
        UnOp::Sin => map1!(d, a, |x| x.sin()),
        UnOp::Cos => map1!(d, a, |x| x.cos()),
        UnOp::Tanh => map1!(d, a, |x| x.tanh()),
        UnOp::Cosh => map1!(d, a, |x| x.cosh()),
        _ => map1!(d, a, |x| ops::unary(op, x)),
    }
}

#[inline(never)]
fn sincos_loop<D: AdScalar>(s: &mut [D], c: &mut [D], a: &[D]) {
    for ((s, c), a) in s.iter_mut().zip(c.iter_mut()).zip(a) {
        (*s, *c) = a.sin_cos();
    }
}

#[inline(never)]
fn bin_loop<D: AdScalar>(op: BinOp, d: &mut [D], a: &[D], b: &[D]) {
    match op {
        BinOp::Add => map2!(d, a, b, |x, y| x + y),
        BinOp::Sub => map2!(d, a, b, |x, y| x - y),
        BinOp::Mul => map2!(d, a, b, |x, y| x * y),
        BinOp::Div => map2!(d, a, b, |x, y| x / y),
        _ => map2!(d, a, b, |x, y| ops::binary(op, x, y)),
    }
}

#[inline(never)]
fn bin_sc_loop<D: AdScalar>(op: BinOp, d: &mut [D], a: &[D], c: f64) {
    match op {
        BinOp::Add => map1!(d, a, |x| x + c),
        BinOp::Sub => map1!(d, a, |x| x - c),
        BinOp::Mul => map1!(d, a, |x| x * c),
        BinOp::Div => map1!(d, a, |x| x / c),
        _ => map1!(d, a, |x| ops::bin_sc(op, x, c)),
    }
}

#[inline(never)]
fn bin_cs_loop<D: AdScalar>(op: BinOp, d: &mut [D], c: f64, b: &[D]) {
    match op {
        BinOp::Add => map1!(d, b, |x| x + c),
        BinOp::Sub => map1!(d, b, |x| -x + c),
        BinOp::Mul => map1!(d, b, |x| x * c),
        _ => map1!(d, b, |x| ops::bin_cs(op, c, x)),
    }
}

#[inline(never)]
fn powi_loop<D: AdScalar>(d: &mut [D], a: &[D], n: i32) {
    match n {
        2 => map1!(d, a, |x| x * x),
        _ => map1!(d, a, |x| ops::powi(x, n)),
    }
}

#[inline(never)]
fn select_loop<D: AdScalar>(d: &mut [D], c: &[D], a: &[D], b: &[D]) {
    for (((d, c), a), b) in d.iter_mut().zip(c).zip(a).zip(b) {
        *d = ops::select(*c, *a, *b);
    }
}

#[inline(never)]
fn table1_loop<D: AdScalar>(t: &Table1D, d: &mut [D], a: &[D]) {
    map1!(d, a, |x| t.eval(x));
}

#[inline(never)]
fn table2_loop<D: AdScalar>(t: &Table2D, d: &mut [D], a: &[D], b: &[D]) {
    map2!(d, a, b, |x, y| t.eval(x, y));
}

/// The work array of a chunk seen as `stride`-spaced lanes of `m` points, one
/// per slot. Hands out a mutable destination lane next to shared operand
/// lanes; sound because the tape compiler never gives an instruction a
/// destination slot equal to one of its operand slots (checked in debug
/// builds), and every slot index is below `n_slots` (`len >= n_slots * stride`).
struct Lanes<D> {
    ptr: *mut D,
    len: usize,
    stride: usize,
    m: usize,
}

impl<D> Lanes<D> {
    #[inline(always)]
    fn check(&self, s: u32) {
        assert!((s as usize + 1) * self.stride <= self.len);
    }
    #[inline(always)]
    fn src(&self, s: u32) -> &[D] {
        self.check(s);
        // SAFETY: in bounds (checked); no mutable lane of `s` is alive (see the type's doc).
        unsafe { std::slice::from_raw_parts(self.ptr.add(s as usize * self.stride), self.m) }
    }
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    fn dst(&self, s: u32) -> &mut [D] {
        self.check(s);
        // SAFETY: in bounds (checked); the only lane of slot `s` alive in this instruction.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(s as usize * self.stride), self.m) }
    }
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    fn dst_src(&self, d: u32, a: u32) -> (&mut [D], &[D]) {
        assert_ne!(d, a);
        (self.dst(d), self.src(a))
    }
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    fn dst_src2(&self, d: u32, a: u32, b: u32) -> (&mut [D], &[D], &[D]) {
        assert!(d != a && d != b);
        (self.dst(d), self.src(a), self.src(b))
    }
}
