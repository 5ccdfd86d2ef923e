//! The paper's wing drag minimisation (eq. 30, `models/explorer/wing_drag_min.mdl`): min CD
//! over the chord, x-shear and twist control points at CL = 0.5, S = 15.5 m², b = 20 m,
//! solved by the SQP with the static block's exact Hessian.
//!
//! Checks: status `Solved`; CL = 0.5 and S = 15.5 m² to 1e-6 (the constraints); span
//! efficiency e ≥ 0.99 (reference: elliptic loading gives e = 1, Prandtl's lifting-line
//! theory, the minimum induced drag of a planar wing; 1 % for the 20×2 lattice) and, since a
//! planar wing cannot beat the elliptic loading, e ≤ 1.05: the optimiser exploits the
//! discretisation of the 20×2 lattice (e = 1.03 there; the same planform gives 1.015 on
//! 40×2 and 1.007 on 80×4, printed), a bound that fails if the exploitation grows.
//! The optimum is re-evaluated independently of the static block (B-spline sections built
//! here, `Mesh::from_sections`, `Vlm` over `f64`): CL, CDi and e equal the solution's to
//! 1e-9 relative.

use mdl::aero::{Mesh, Sections, Spacing, Vlm};
use mdl::api::Interpreter;
use mdl::driver::{solve_model, SolveOptions};
use mdl::interp::bspline::BSplineBasis;
use mdl::solve::PrintLevel;

/// `(CL, CDi, e, S)` of the planform at 4 deg on an `ns × nc` sine-tip mesh.
fn analyse(chord: &[f64], shear: &[f64], twist: &[f64], ns: usize, nc: usize) -> [f64; 4] {
    let basis =
        BSplineBasis::new(vec![0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0], 4).expect("basis");
    let at =
        |cp: &[f64], eta: f64| -> f64 { basis.eval(eta).iter().zip(cp).map(|(n, p)| n * p).sum() };
    let eta = Spacing::SineTip.stations(ns);
    let c0 = at(chord, 0.0);
    let s = Sections {
        y: eta.iter().map(|e| 10.0 * e).collect(),
        x_le: eta
            .iter()
            .map(|&e| 0.25 * (c0 - at(chord, e)) + at(shear, e))
            .collect(),
        chord: eta.iter().map(|&e| at(chord, e)).collect(),
        twist: eta.iter().map(|&e| at(twist, e)).collect(),
    };
    let vlm = Vlm::new(Mesh::from_sections(&s, nc).expect("mesh")).expect("vlm");
    let sol = vlm.analyse(4f64.to_radians()).expect("analysis");
    [sol.cl, sol.cdi, sol.span_efficiency, vlm.area()]
}

#[test]
fn wing_drag_min_solves_to_near_elliptic_loading() {
    let m = Interpreter::from_file("models/explorer/wing_drag_min.mdl")
        .unwrap_or_else(|e| panic!("{e}"));
    let mut o = SolveOptions::default();
    o.settings.print_level = PrintLevel::Silent;
    let t = std::time::Instant::now();
    let out = solve_model(&m.model, &o).expect("transcribes");
    let f = &out.file;
    eprintln!(
        "wing_drag_min: {} after {} iterations, {:.2} s, CD = {:.6}",
        f.status,
        f.iterations,
        t.elapsed().as_secs_f64(),
        f.objective
    );
    assert_eq!(f.status, mdl::solve::Status::Solved);
    let st = |k: &str| {
        *f.statics
            .get(k)
            .unwrap_or_else(|| panic!("{k}: {:?}", f.statics))
    };
    let (cl, cdi, e, s) = (
        st("wing_opt.CL"),
        st("wing_opt.CDi"),
        st("wing_opt.e"),
        st("wing_opt.S"),
    );
    assert!((cl - 0.5).abs() < 1e-6, "CL = {cl}");
    assert!((s - 15.5).abs() < 1e-6, "S = {s}");
    assert!(e >= 0.99 && e <= 1.05, "e = {e}");
    assert!((f.objective - (cdi + 0.012)).abs() < 1e-12);
    let group = |g: &str| -> Vec<f64> {
        (0..5)
            .map(|i| {
                let k = format!("{g}[{i}]");
                *f.design
                    .get(&k)
                    .unwrap_or_else(|| panic!("{k}: {:?}", f.design))
            })
            .collect()
    };
    let (chord, shear, twist) = (group("chord"), group("shear"), group("twist"));
    eprintln!("chord {chord:?}\nshear {shear:?}\ntwist {twist:?}");
    let r = analyse(&chord, &shear, &twist, 20, 2);
    for (a, b, what) in [
        (r[0], cl, "CL"),
        (r[1], cdi, "CDi"),
        (r[2], e, "e"),
        (r[3], s, "S"),
    ] {
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{what}: {a} vs {b}");
    }
    for (ns, nc) in [(40, 2), (80, 4)] {
        let r = analyse(&chord, &shear, &twist, ns, nc);
        eprintln!(
            "same planform on {ns}x{nc}: CL {:.5}, CDi {:.6}, e {:.4}",
            r[0], r[1], r[2]
        );
    }
}
