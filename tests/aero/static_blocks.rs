//! Static blocks (wing → VLM → polar fit) in the language and in the NLP:
//! - the block's primitives and polar outputs against direct `mdl::aero` calls (1e-12 rel.);
//! - the external block's Jacobian against central differences of its values (1e-6 rel.);
//! - its Hessian of `wᵀg` against central second differences of `wᵀg` (1e-4 rel.);
//! - the whole NLP's constraint Jacobian columns of the shape variables, with the synthetic
//!   primitive variables `z` eliminated (`z = g(d)`), against central differences of the
//!   NLP constraints with `z` re-solved at every perturbed design (1e-6 rel.);
//! - a design that cannot be meshed gives NaN and an error naming the model line;
//! - the fast Jacobian (`FastVlm`) against the num-dual reference (`Vlm` over `DualSVec64`),
//!   1e-9 relative; the exact Hessian (`SecondOrderVlm`) against central differences of the
//!   exact Jacobian, 1e-6 relative; timings of both paths printed (`--nocapture`);
//! - the blocks evaluated on 1 and on 2 threads: bitwise-equal values and derivatives.

use crate::common::load_file;
use mdl::aero::{Planform, PolarFit, Spacing, StaticEvaluator, Vlm, EXPLORER_CD_PAR};
use mdl::ir::Model;
use mdl::ocp::external::{static_output_values, StaticExternal};
use mdl::ocp::structured::External;
use mdl::ocp::transcribe::{transcribe, GridOverride};
use mdl::solve::Nlp;

fn design_values(m: &Model) -> Vec<f64> {
    m.designs.iter().map(|d| d.init).collect()
}

fn group(m: &Model, g: &str) -> Vec<f64> {
    m.designs
        .iter()
        .filter(|d| d.group == g)
        .map(|d| d.init)
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Reference: the Explorer wing built directly with the aero API (planform → mesh → VLM).
#[test]
fn values_match_direct_aero_calls() {
    let m = load_file("models/explorer/vehicle.mdl").model;
    let s = &m.statics[0];
    let ev = StaticEvaluator::new(&s.eval).expect("evaluator");
    let g = ev.values_at_designs(&design_values(&m)).expect("values");
    let pf = Planform::<f64>::explorer(group(&m, "chord"), group(&m, "shear")).expect("planform");
    let vlm = Vlm::new(pf.mesh(20, 2, Spacing::SineTip).expect("mesh")).expect("vlm");
    let s1 = vlm.analyse(2f64.to_radians()).expect("a1");
    let s2 = vlm.analyse(6f64.to_radians()).expect("a2");
    let direct = |label: &str| match label {
        "aero.w.area" => vlm.area(),
        "aero.a1.CL" => s1.cl,
        "aero.a1.CDi" => s1.cdi,
        "aero.a2.CL" => s2.cl,
        "aero.a2.CDi" => s2.cdi,
        other => panic!("unexpected primitive {other}"),
    };
    assert_eq!(s.eval.uses.len(), 5);
    for (u, v) in s.eval.uses.iter().zip(&g) {
        let r = direct(&u.label);
        assert!(rel(*v, r) < 1e-12, "{}: {v} vs direct {r}", u.label);
        // The synthetic variable starts at the value (consistent initial point).
        assert!(rel(m.designs[u.design].init, r) < 1e-12, "{} init", u.label);
    }
    // Outputs (the polar fit as expressions) at the initial design.
    let fit = PolarFit::from_vlm(&vlm, 2f64.to_radians(), 6f64.to_radians(), EXPLORER_CD_PAR)
        .expect("fit");
    let outs = static_output_values(&m, &design_values(&m)).expect("outputs");
    let get = |n: &str| outs.iter().find(|(k, _)| k == n).map(|x| x.1).expect(n);
    assert!(rel(get("aero.CLa"), fit.cl_alpha) < 1e-12);
    assert!(rel(get("aero.CL0"), fit.cl0) < 1e-12);
    assert!(rel(get("aero.k"), fit.k) < 1e-12);
    assert!(rel(get("aero.CD0"), fit.cd0_vlm + fit.cd_par) < 1e-12);
    assert!(rel(get("aero.S"), vlm.area()) < 1e-12);
    // Spec: baseline S about 15.74 m².
    assert!(
        (get("aero.S") - 15.74).abs() < 0.01,
        "S = {}",
        get("aero.S")
    );
}

fn evaluator_and_x(path: &str) -> (StaticExternal, Vec<f64>) {
    let m = load_file(path).model;
    let ev = StaticEvaluator::new(&m.statics[0].eval).expect("evaluator");
    let ev = StaticExternal::new(std::sync::Arc::new(ev));
    let x: Vec<f64> = ev.inputs().iter().map(|&i| m.designs[i].init).collect();
    (ev, x)
}

/// Central differences of the values, h = 1e-6: truncation ~1e-12, rounding ~1e-10.
#[test]
fn external_jacobian_matches_central_differences() {
    let (mut ev, x) = evaluator_and_x("models/explorer/wing_drag_min.mdl");
    let (n, no) = (ev.n_in(), ev.n_out());
    assert_eq!(
        n, 15,
        "chord 5 + shear 5 (the fixed root point included) + twist 5"
    );
    let (mut y, mut jac) = (vec![0.0; no], vec![0.0; no * n]);
    ev.jacobian(&x, &mut y, &mut jac);
    let h = 1e-6;
    for k in 0..n {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[k] += h;
        xm[k] -= h;
        let (mut yp, mut ym) = (vec![0.0; no], vec![0.0; no]);
        ev.values(&xp, &mut yp);
        ev.values(&xm, &mut ym);
        for o in 0..no {
            let fd = (yp[o] - ym[o]) / (2.0 * h);
            let scale = (0..n).map(|i| jac[o * n + i].abs()).fold(1e-12, f64::max);
            assert!(
                (jac[o * n + k] - fd).abs() <= 1e-6 * scale,
                "output {o} input {k}: {} vs fd {fd}",
                jac[o * n + k]
            );
        }
    }
}

/// Reference: central second differences of the values of `wᵀg`, h = 1e-4 (truncation
/// ~1e-8, rounding ~1e-8 relative); tolerance 1e-4 of the largest entry.
#[test]
fn external_hessian_matches_second_differences() {
    let (mut ev, x) = evaluator_and_x("models/explorer/vehicle.mdl");
    let (n, no) = (ev.n_in(), ev.n_out());
    let w: Vec<f64> = (0..no)
        .map(|o| 1.0 + 0.37 * o as f64 * if o % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let mut h = vec![0.0; n * (n + 1) / 2];
    let t = std::time::Instant::now();
    ev.hessian(&x, &w, &mut h);
    let t_h = t.elapsed().as_secs_f64();
    // Timings (reported, not asserted): a fresh point, so nothing is cached.
    let (mut y, mut jac) = (vec![0.0; no], vec![0.0; no * n]);
    let mut xj = x.clone();
    xj[0] += 1e-3;
    let t = std::time::Instant::now();
    ev.jacobian(&xj, &mut y, &mut jac);
    let t_j = t.elapsed().as_secs_f64();
    xj[0] += 1e-3;
    let t = std::time::Instant::now();
    ev.values(&xj, &mut y);
    let t_v = t.elapsed().as_secs_f64();
    eprintln!(
        "static block, {no} outputs over {n} inputs: values {:.2} ms, Jacobian {:.2} ms, Hessian {:.1} ms",
        t_v * 1e3,
        t_j * 1e3,
        t_h * 1e3
    );
    let f = |ev: &mut StaticExternal, x: &[f64]| {
        let mut y = vec![0.0; no];
        ev.values(x, &mut y);
        y.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>()
    };
    let hs = 1e-4;
    let hmax = h.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(hmax > 0.0);
    for i in 0..n {
        for j in 0..=i {
            let mut p = |di: f64, dj: f64| {
                let mut xx = x.clone();
                xx[i] += di;
                xx[j] += dj;
                f(&mut ev, &xx)
            };
            let fd = (p(hs, hs) - p(hs, -hs) - p(-hs, hs) + p(-hs, -hs)) / (4.0 * hs * hs);
            let a = h[i * (i + 1) / 2 + j];
            assert!(
                (a - fd).abs() <= 1e-4 * hmax,
                "H[{i}][{j}] = {a} vs fd {fd} (max {hmax})"
            );
        }
    }
}

/// The chain rule through `z`: total derivative of every non-`z` row with respect to each
/// shape variable, `∂c/∂d + ∂c/∂z · dz/dd` with `dz/dd` read off the `z` rows, against
/// central differences (h = 1e-5 scaled) of the constraints with `z = g(d)` re-solved.
#[test]
fn nlp_jacobian_shape_columns_match_fd_with_z_eliminated() {
    let m = load_file("models/explorer/vehicle.mdl").model;
    let grid = GridOverride {
        segments: Some(4),
        ..GridOverride::default()
    };
    let mut tr = transcribe(&m, &grid).expect("transcribe");
    let ev = StaticEvaluator::new(&m.statics[0].eval).expect("evaluator");
    let red = tr.nlp.reduction().clone();
    let nlp = &mut tr.nlp;
    let (n, mrows) = (nlp.n(), nlp.m());
    let x0 = nlp.initial_guess().to_vec();
    let free = |a: usize| red.free_index[a];
    // Rows of z: label ends with "vlm/wing value".
    let z_rows: Vec<usize> = (0..mrows)
        .filter(|&r| nlp.constraint_name(r).ends_with("= vlm/wing value"))
        .collect();
    assert_eq!(z_rows.len(), 5);
    let uses = &m.statics[0].eval.uses;
    let z_cols: Vec<usize> = uses
        .iter()
        .map(|u| free(tr.design_vars[u.design]).expect("z free"))
        .collect();
    // Dense Jacobian.
    let (ri, ci) = nlp.jacobian_structure();
    let mut vals = vec![0.0; ri.len()];
    nlp.jacobian_values(&x0, &mut vals);
    let mut jac = vec![vec![0.0; n]; mrows];
    for ((r, c), v) in ri.iter().zip(&ci).zip(&vals) {
        jac[*r][*c] += v;
    }
    // The NLP variables with the physical design values: `z = g(d)` re-solved.
    let with_z = |x: &[f64]| -> Vec<f64> {
        let full = red.expand(x);
        let d: Vec<f64> = m
            .designs
            .iter()
            .zip(&tr.design_vars)
            .map(|(dv, &j)| full[j] * dv.reference)
            .collect();
        let g = ev.values_at_designs(&d).expect("g");
        let mut x = x.to_vec();
        for ((u, &c), gv) in uses.iter().zip(&z_cols).zip(g) {
            x[c] = gv / m.designs[u.design].reference;
        }
        x
    };
    // x0 is consistent: re-solving z changes nothing.
    let x0z = with_z(&x0);
    for &c in &z_cols {
        assert!((x0z[c] - x0[c]).abs() < 1e-12);
    }
    let shape: Vec<usize> = m
        .designs
        .iter()
        .enumerate()
        .filter(|(_, d)| d.group == "chord" || d.group == "shear")
        .filter_map(|(i, _)| free(tr.design_vars[i]))
        .collect();
    assert_eq!(shape.len(), 9, "5 chord + 4 free shear points");
    let h = 1e-5;
    let mut checked = 0;
    for &j in &shape {
        // dz_c/dx_j from the z rows: x_z − g/ref = 0 → dx_z/dx_j = −∂row/∂x_j.
        let dz: Vec<f64> = z_rows.iter().map(|&r| -jac[r][j]).collect();
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[j] += h;
        xm[j] -= h;
        let (xp, xm) = (with_z(&xp), with_z(&xm));
        let (mut cp, mut cm) = (vec![0.0; mrows], vec![0.0; mrows]);
        nlp.constraints(&xp, &mut cp);
        nlp.constraints(&xm, &mut cm);
        let total: Vec<f64> = (0..mrows)
            .map(|r| {
                jac[r][j]
                    + z_cols
                        .iter()
                        .zip(&dz)
                        .map(|(&c, d)| jac[r][c] * d)
                        .sum::<f64>()
            })
            .collect();
        let scale = total.iter().fold(1e-12f64, |a, b| a.max(b.abs()));
        for r in (0..mrows).filter(|r| !z_rows.contains(r)) {
            let fd = (cp[r] - cm[r]) / (2.0 * h);
            assert!(
                (total[r] - fd).abs() <= 1e-6 * scale.max(total[r].abs()),
                "row {} ({}), column {j}: {} vs fd {fd}",
                r,
                nlp.constraint_name(r),
                total[r]
            );
            if total[r].abs() > 1e-8 * scale {
                checked += 1;
            }
        }
    }
    // The trajectory rows really depend on the shape (through CLa, CL0, k, CD0, S).
    assert!(checked > 100, "only {checked} non-zero shape derivatives");
}

/// A chord B-spline dipping below zero at an evaluation: NaN values, and the error names
/// the wing's line in the model file.
#[test]
fn negative_chord_at_evaluation_names_the_line() {
    let (mut ev, mut x) = evaluator_and_x("models/explorer/vehicle.mdl");
    let text = std::fs::read_to_string("models/lib/wing.mdl").expect("wing.mdl");
    let line = text
        .lines()
        .position(|l| l.contains("wing w {"))
        .expect("wing line")
        + 1;
    // inputs are sorted design indices: chord[0..5] first.
    x[2] = -0.8;
    let mut y = vec![0.0; ev.n_out()];
    ev.values(&x, &mut y);
    assert!(y.iter().all(|v| v.is_nan()));
    let e = ev.last_error().expect("an error");
    assert!(e.contains(&format!("wing.mdl:{line}")), "{e}");
    assert!(e.contains("chord"), "{e}");
}

/// Reference: the Jacobian through `Vlm<DualSVec64<N>>` (every kernel in dual arithmetic,
/// the path the fast one replaced; itself checked against central differences above).
/// Tolerance 1e-9 of the largest entry of the row (the two differ by rounding only).
#[test]
fn fast_jacobian_equals_dual_reference() {
    for path in [
        "models/explorer/wing_drag_min.mdl",
        "models/explorer/vehicle.mdl",
    ] {
        let (ev, x) = evaluator_and_x(path);
        let (n, no) = (ev.n_in(), ev.n_out());
        let (v, j) = ev.eval_jacobian(&x).expect("fast");
        let (vr, jr) = ev.eval_jacobian_reference(&x).expect("reference");
        for o in 0..no {
            assert!(rel(v[o], vr[o]) < 1e-12, "{path}: value {o}");
            let scale = (0..n).map(|i| jr[o * n + i].abs()).fold(1e-300, f64::max);
            for i in 0..n {
                let (a, b) = (j[o * n + i], jr[o * n + i]);
                assert!(
                    (a - b).abs() <= 1e-9 * scale,
                    "{path}: output {o} input {i}: fast {a} vs reference {b}"
                );
            }
        }
    }
}

/// Reference: central differences of the exact (fast) Jacobian, `(J(x + h e_k) −
/// J(x − h e_k)) / 2h` with h = 1e-5 (truncation h² |g'''| ≈ 1e-10, rounding ε |J| / h ≈
/// 1e-11 relative). Tolerance: 1e-6 of the largest entry of each output's Hessian (or of its
/// gradient when the Hessian is ~0: the area is linear in the chord). Covers chord, shear and
/// twist control points (wing_drag_min, 15 inputs, area, CL, CDi and e) and the Explorer
/// vehicle (two analyses). The finite-difference fallback (used beyond 16 inputs or with the
/// near-field drag) is checked against the exact tensor (1e-4 of the largest entry). Prints
/// values / Jacobian / Hessian times, fast and reference.
#[test]
fn exact_hessian_matches_central_differences_of_jacobian() {
    for path in [
        "models/explorer/wing_drag_min.mdl",
        "models/explorer/vehicle.mdl",
    ] {
        let (ev, x) = evaluator_and_x(path);
        let (n, no) = (ev.n_in(), ev.n_out());
        let time = |f: &mut dyn FnMut()| {
            let t = std::time::Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        };
        let mut t_exact = vec![];
        let t_h = time(&mut || t_exact = ev.second_derivatives(&x, false).expect("exact"));
        let mut t_fd = vec![];
        let t_href = time(&mut || t_fd = ev.second_derivatives(&x, true).expect("reference"));
        let t_j = time(&mut || {
            ev.eval_jacobian(&x).expect("jacobian");
        });
        let t_jref = time(&mut || {
            ev.eval_jacobian_reference(&x).expect("jacobian");
        });
        let d = x_to_designs(path, &ev, &x);
        let t_v = time(&mut || {
            ev.values_at_designs(&d).expect("values");
        });
        eprintln!(
            "{path}: {no} outputs over {n} inputs: values {t_v:.2} ms; Jacobian fast {t_j:.2} ms, \
             dual reference {t_jref:.2} ms; Hessian exact {t_h:.1} ms, FD of the reference \
             Jacobian {t_href:.1} ms"
        );
        let h = 1e-5;
        let (_, j0) = ev.eval_jacobian(&x).expect("j0");
        let fd: Vec<Vec<f64>> = (0..n)
            .map(|k| {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[k] += h;
                xm[k] -= h;
                let (_, jp) = ev.eval_jacobian(&xp).expect("jp");
                let (_, jm) = ev.eval_jacobian(&xm).expect("jm");
                jp.iter()
                    .zip(&jm)
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect()
            })
            .collect();
        for o in 0..no {
            let t = &t_exact[o];
            // The finite-difference fallback (forward differences of the reference Jacobian,
            // h = 1e-6: truncation ~1e-6 relative) agrees to 1e-4 of the largest entry.
            let tmax = t.iter().fold(1e-300f64, |a, b| a.max(b.abs()));
            for (a, b) in t.iter().zip(&t_fd[o]) {
                assert!(
                    (a - b).abs() <= 1e-4 * tmax,
                    "{path}: output {o}: exact {a} vs FD fallback {b} (max {tmax})"
                );
            }
            let hmax = t.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let gmax = (0..n).map(|i| j0[o * n + i].abs()).fold(0.0, f64::max);
            let scale = hmax.max(gmax).max(1e-300);
            for i in 0..n {
                for jj in 0..=i {
                    let a = t[i * (i + 1) / 2 + jj];
                    // Symmetrised reference.
                    let r = 0.5 * (fd[i][o * n + jj] + fd[jj][o * n + i]);
                    assert!(
                        (a - r).abs() <= 1e-6 * scale,
                        "{path}: output {o} H[{i}][{jj}] = {a} vs central differences {r} \
                         (scale {scale})"
                    );
                }
            }
        }
    }
}

fn x_to_designs(path: &str, ev: &StaticEvaluator, x: &[f64]) -> Vec<f64> {
    let mut d = design_values(&load_file(path).model);
    for (&i, v) in ev.inputs().iter().zip(x) {
        d[i] = *v;
    }
    d
}

/// The blocks (climb collocation and the static VLM block) evaluated on 1 and on 2 threads:
/// constraint values, Jacobian and Lagrangian Hessian (exact and block-projected) must be
/// bitwise equal, since each block is computed by the same code whatever thread runs it.
/// Two calls each: the first runs on the calling thread (no block times yet), the second
/// is spread over the threads by the first one's block times.
#[test]
fn block_threads_do_not_change_derivatives() {
    let m = load_file("models/explorer/coupled.mdl").model;
    let grid = GridOverride {
        segments: Some(4),
        ..GridOverride::default()
    };
    let eval = |threads: usize| {
        let mut tr = transcribe(&m, &grid).expect("transcribe");
        let nlp = &mut tr.nlp;
        nlp.set_threads(threads);
        let (n, mrows) = (nlp.n(), nlp.m());
        let x0 = nlp.initial_guess().to_vec();
        let lambda: Vec<f64> = (0..mrows).map(|r| 0.1 + 1e-3 * r as f64).collect();
        let mut out = Vec::new();
        for k in 0..2 {
            // A second point, so that no cached evaluation is reused.
            let x: Vec<f64> = x0.iter().map(|v| v * (1.0 + 1e-3 * k as f64)).collect();
            let mut c = vec![0.0; mrows];
            nlp.constraints(&x, &mut c);
            let mut jac = vec![0.0; nlp.jacobian_structure().0.len()];
            nlp.jacobian_values(&x, &mut jac);
            let mut hess = vec![0.0; nlp.hessian_structure().0.len()];
            nlp.hessian_values(&x, 1.0, &lambda, &mut hess);
            let mut proj = vec![0.0; nlp.hessian_structure_convexified().unwrap().0.len()];
            assert!(nlp.hessian_values_convexified(&x, 1.0, &lambda, &mut proj));
            out.push((c, jac, hess, proj));
        }
        assert!(n > 0);
        out
    };
    let (one, two) = (eval(1), eval(2));
    let same = |what: &str, k: usize, a: &[f64], b: &[f64]| {
        assert_eq!(a.len(), b.len(), "{what}, point {k}: lengths");
        let diff = a
            .iter()
            .zip(b)
            .position(|(x, y)| x.to_bits() != y.to_bits());
        if let Some(i) = diff {
            panic!(
                "{what}, point {k}, entry {i}: {} on 1 thread, {} on 2",
                a[i], b[i]
            );
        }
    };
    for (k, (a, b)) in one.iter().zip(&two).enumerate() {
        same("constraints", k, &a.0, &b.0);
        same("Jacobian", k, &a.1, &b.1);
        same("Hessian", k, &a.2, &b.2);
        same("projected Hessian", k, &a.3, &b.3);
        assert!(
            a.2.iter().any(|v| *v != 0.0),
            "a nonzero Hessian, point {k}"
        );
    }
}
