//! One vortex-lattice analysis of the Explorer baseline wing (build mesh, influence matrix,
//! factorisation, solve at 6 deg, Trefftz drag), in f64 and with the derivatives with respect
//! to the 10 shape variables (chord and x-shear control points) as `DualSVec64<10>`:
//! through `Vlm` (every kernel in dual arithmetic) and through `FastVlm` (all O(N²) work in
//! f64, see `src/aero/fast_vlm.rs`). Target (issue 4): derivatives ≤ 3× the analysis alone.
//! Measured (one run, 2 cores shared with other agents, `/proc/loadavg` 4.1 → 3.6,
//! `--warm-up-time 1 --measurement-time 2`; point estimate, criterion's interval in
//! brackets):
//! 20×2: f64 0.0886 ms [0.0876, 0.0897], FastVlm 0.257 ms [0.250, 0.266] (2.9×),
//! Vlm dual 1.45 ms (16×);
//! 80×4: f64 5.51 ms [5.46, 5.56], FastVlm 11.2 ms [11.13, 11.28] (2.0×), Vlm dual 92.6 ms
//! (17×). Target met on both (at 20×2 with no margin).
//! Before (same command, load 3.8 → 3.5): FastVlm 3.6× at 20×2 (0.351 / 0.0987 ms) and
//! 3.2× at 80×4 (18.8 / 5.93 ms); see `src/aero/fast_vlm.rs` for what changed and the
//! split of the time.

use criterion::{criterion_group, criterion_main, Criterion};
use mdl::aero::*;
use num_dual::DualSVec64;
use std::hint::black_box;

fn mesh<D: LinearSolveDual + Copy>(x: &[D], n_span: usize, n_chord: usize) -> Mesh<D> {
    let pf = Planform::explorer(x[..5].to_vec(), x[5..].to_vec()).unwrap();
    pf.mesh(n_span, n_chord, Spacing::SineTip).unwrap()
}

fn analysis<D: LinearSolveDual + Copy>(x: &[D], n_span: usize, n_chord: usize) -> (D, D, D) {
    let vlm = Vlm::new(mesh(x, n_span, n_chord)).unwrap();
    let s = vlm.analyse(D::from(6f64.to_radians())).unwrap();
    (vlm.area(), s.cl, s.cdi)
}

fn fast_analysis<D: LinearSolveDual + Copy>(x: &[D], n_span: usize, n_chord: usize) -> (D, D, D) {
    let vlm = FastVlm::new(mesh(x, n_span, n_chord)).unwrap();
    let s = vlm.analyse(D::from(6f64.to_radians())).unwrap();
    (vlm.area(), s.cl, s.cdi)
}

fn bench(c: &mut Criterion) {
    let mut x = explorer_baseline_chord().unwrap();
    x.extend([0.0; 5]);
    let xd: Vec<DualSVec64<10>> = x
        .iter()
        .enumerate()
        .map(|(i, &v)| DualSVec64::from_re(v).derivative(i))
        .collect();
    for (ns, nc) in [(20, 2), (80, 4)] {
        c.bench_function(&format!("vlm_{ns}x{nc}_f64"), |b| {
            b.iter(|| analysis(black_box(&x), ns, nc))
        });
        c.bench_function(&format!("vlm_{ns}x{nc}_fast_dual10"), |b| {
            b.iter(|| fast_analysis(black_box(&xd), ns, nc))
        });
        c.bench_function(&format!("vlm_{ns}x{nc}_dual10"), |b| {
            b.iter(|| analysis(black_box(&xd), ns, nc))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
