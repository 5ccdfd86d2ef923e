//! Thread scheduling of the block evaluations: the blocks are independent,
//! so they may run on several threads; which block runs on which thread is
//! decided from each block's time at the last sweep of the same kind.

use super::block::Block;

/// The kinds of block sweep, each with its own timing record.
#[derive(Clone, Copy, Debug)]
pub(super) enum Sweep {
    Values = 0,
    Jacobians = 1,
    Hessians = 2,
}

/// Below this total block time (seconds, at the last evaluation of the same
/// kind) the blocks run on the calling thread: a thread costs tens of
/// microseconds to start.
const PARALLEL_MIN_SECS: f64 = 2e-4;

/// The threads the blocks are evaluated on and each block's last time.
pub(super) struct Schedule {
    /// At least 1; the default is the machine's available parallelism.
    threads: usize,
    /// Each block's time at the last sweep of each kind (indexed by
    /// [`Sweep`]): the schedule's weights.
    block_secs: [Vec<f64>; 3],
}

impl Schedule {
    pub(super) fn new(n_blocks: usize) -> Self {
        Schedule {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            block_secs: std::array::from_fn(|_| vec![0.0; n_blocks]),
        }
    }

    pub(super) fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
    }

    /// Runs `f` on every block with its work item (see [`for_each_block`])
    /// and returns the external blocks' summed time.
    pub(super) fn run<W: Send>(
        &mut self,
        sweep: Sweep,
        blocks: &mut [Block],
        work: &mut [W],
        f: impl Fn(&mut Block, &mut W) + Sync,
    ) -> f64 {
        let secs = &mut self.block_secs[sweep as usize];
        for_each_block(blocks, work, secs, self.threads, f)
    }
}

/// Runs `f` on every block with its work item, spread over `threads`
/// threads when the blocks took long enough last time (see [`lpt_bins`]).
/// The blocks are independent, so the results do not depend on the
/// schedule. Updates `secs` and returns the external blocks' summed time.
fn for_each_block<W: Send>(
    blocks: &mut [Block],
    work: &mut [W],
    secs: &mut [f64],
    threads: usize,
    f: impl Fn(&mut Block, &mut W) + Sync,
) -> f64 {
    let run = |b: &mut Block, w: &mut W, s: &mut f64| {
        let t = std::time::Instant::now();
        f(b, w);
        *s = t.elapsed().as_secs_f64();
    };
    let nb = blocks.len();
    let k = threads.min(nb);
    if k <= 1 || secs.iter().sum::<f64>() < PARALLEL_MIN_SECS {
        for ((b, w), s) in blocks.iter_mut().zip(work.iter_mut()).zip(secs.iter_mut()) {
            run(b, w, s);
        }
    } else {
        let bin = lpt_bins(secs, k);
        let mut groups: Vec<Vec<_>> = (0..k).map(|_| Vec::new()).collect();
        for (i, ((b, w), s)) in blocks
            .iter_mut()
            .zip(work.iter_mut())
            .zip(secs.iter_mut())
            .enumerate()
        {
            groups[bin[i]].push((b, w, s));
        }
        let run = &run;
        std::thread::scope(|scope| {
            let mut groups = groups.into_iter();
            let own = groups.next().unwrap_or_default();
            for g in groups {
                scope.spawn(move || g.into_iter().for_each(|(b, w, s)| run(b, w, s)));
            }
            own.into_iter().for_each(|(b, w, s)| run(b, w, s));
        });
    }
    blocks
        .iter()
        .zip(secs.iter())
        .filter(|(b, _)| b.is_external())
        .map(|(_, s)| s)
        .sum()
}

/// The thread (`0..k`) of each block: largest block first (by `secs`, its
/// last time) to the least-loaded thread (Graham's LPT rule, 1969). Thread
/// 0 is the calling one.
fn lpt_bins(secs: &[f64], k: usize) -> Vec<usize> {
    let nb = secs.len();
    let mut order: Vec<usize> = (0..nb).collect();
    order.sort_by(|&i, &j| secs[j].total_cmp(&secs[i]));
    let mut load = vec![0.0f64; k];
    let mut bin = vec![0usize; nb];
    for &i in &order {
        let t = (0..k)
            .min_by(|&a, &c| load[a].total_cmp(&load[c]))
            .unwrap_or(0);
        bin[i] = t;
        load[t] += secs[i];
    }
    bin
}
