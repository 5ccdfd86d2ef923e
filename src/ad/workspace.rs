//! Reusable scratch memory inside the derivative plans.
//!
//! A plan keeps one workspace of a type known only to the sweep that uses
//! it (the dual type depends on the plan's width), behind a `Mutex` so plans
//! are `Send + Sync` and can be shared between threads. A call takes the
//! workspace with `try_lock`; if another thread holds it (or a previous
//! holder panicked), the call uses a fresh local workspace instead of
//! waiting. After the first call a plan therefore allocates nothing.

use super::ops::AdScalar;
use super::tape::Tape;
use std::any::Any;
use std::sync::Mutex;

/// The workspace slot of a plan.
#[derive(Default)]
pub(crate) struct Scratch(Mutex<Option<Box<dyn Any + Send>>>);

impl Scratch {
    /// Runs `f` with a workspace of type `W` (created with `W::default()` on
    /// first use or if the slot holds another type).
    pub(crate) fn with<W: Any + Send + Default, R>(&self, f: impl FnOnce(&mut W) -> R) -> R {
        let mut guard = self.0.try_lock().ok();
        let mut local: Option<Box<dyn Any + Send>> = None;
        let cell: &mut Option<Box<dyn Any + Send>> = match guard.as_mut() {
            Some(g) => g,
            None => &mut local,
        };
        if !cell.as_ref().is_some_and(|b| b.is::<W>()) {
            *cell = Some(Box::<W>::default());
        }
        match cell.as_mut().and_then(|b| b.downcast_mut::<W>()) {
            Some(w) => f(w),
            None => f(&mut W::default()),
        }
    }
}

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}

impl Clone for Scratch {
    /// A clone starts with an empty workspace.
    fn clone(&self) -> Self {
        Scratch::default()
    }
}

/// The buffers of a batched derivative sweep in the number type `D`: the
/// seeded inputs, the outputs and the tape's work array of one chunk of
/// points.
pub(crate) struct DualWs<D> {
    pub xd: Vec<D>,
    pub yd: Vec<D>,
    pub work: Vec<D>,
}

impl<D> Default for DualWs<D> {
    fn default() -> Self {
        DualWs {
            xd: Vec::new(),
            yd: Vec::new(),
            work: Vec::new(),
        }
    }
}

impl Scratch {
    /// Runs `body(k0, m, xd, yd, work)` for each chunk of `m` of the `n`
    /// points starting at point `k0`, with the plan's [`DualWs`]: `xd` holds
    /// `n_inputs × m` seeds to fill, `yd` receives `n_outputs × m` values.
    /// Chunks are sized so seeds, tape and extraction stay in cache.
    pub(crate) fn chunks<D: AdScalar + Send + 'static>(
        &self,
        tape: &Tape,
        n: usize,
        mut body: impl FnMut(usize, usize, &mut [D], &mut [D], &mut Vec<D>),
    ) {
        let (n_in, n_out) = (tape.n_inputs(), tape.n_outputs());
        let chunk = tape.chunk_points::<D>().min(n.max(1));
        self.with(|ws: &mut DualWs<D>| {
            ws.xd.resize(n_in * chunk, D::zero());
            ws.yd.resize(n_out * chunk, D::zero());
            let mut k0 = 0;
            while k0 < n {
                let m = chunk.min(n - k0);
                let (xd, yd) = (&mut ws.xd[..n_in * m], &mut ws.yd[..n_out * m]);
                body(k0, m, xd, yd, &mut ws.work);
                k0 += m;
            }
        })
    }
}

/// `$f::<W>(args)` for the const width `W` equal to `$w` among `$widths`,
/// `$f::<$last>` otherwise: the plans choose their lane widths at run time
/// from a fixed set of monomorphised sweeps.
macro_rules! by_width {
    ($w:expr, [$($k:literal),*], $last:literal, $f:ident $args:tt) => {
        match $w {
            $($k => $f::<$k> $args,)*
            _ => $f::<$last> $args,
        }
    };
}
pub(crate) use by_width;
