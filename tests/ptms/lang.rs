//! PTMS graphs written in the language, lowered into their phase (`semantic::graph_lower`):
//! small thermal networks against closed forms, `M̄`/`D` against hand-written matrices, and
//! the Explorer PTMS of `models/explorer/ptms.mdl` against the equations of
//! `shared/spec/explorer.md` section 4 written out by hand here.
//!
//! References and tolerances are stated per test.

use crate::closed_form;
use crate::common::param;
use mdl::ad::{compile_exprs, LeafCompiled};
use mdl::ir::{ExprId, Model, VarRef};
use std::path::Path;

/// The model of `text` (imports resolved in the crate root), which loads without warnings.
fn load_text(text: &str) -> Model {
    let l = crate::common::load_text(text, Path::new("."));
    assert!(l.warnings.is_empty(), "warnings: {:?}", l.warnings);
    l.model
}

/// Every leaf of phase 0 in a fixed order: states, algebraics, parameters, designs.
fn leaves(m: &Model) -> Vec<VarRef> {
    let p = &m.phases[0];
    let mut v: Vec<VarRef> = (0..p.states.len()).map(VarRef::State).collect();
    v.extend((0..p.algebraics.len()).map(VarRef::Algebraic));
    v.extend((0..m.params.len()).map(VarRef::Param));
    v.extend((0..m.designs.len()).map(VarRef::Design));
    v
}

/// The phase's state rates then algebraic residuals, compiled over [`leaves`].
fn rhs(m: &Model) -> LeafCompiled {
    let p = &m.phases[0];
    let outs: Vec<ExprId> = p
        .states
        .iter()
        .map(|s| s.rate)
        .chain(p.algebraics.iter().map(|a| a.residual))
        .collect();
    compile_exprs(&m.exprs, &m.tables, &outs, Some(&leaves(m))).expect("compiles")
}

/// The input vector: states `x`, algebraics `z`, then parameters and designs at their values.
fn point(m: &Model, x: &[f64], z: &[f64]) -> Vec<f64> {
    let mut v = x.to_vec();
    v.extend_from_slice(z);
    v.extend(m.params.iter().map(|p| p.value));
    v.extend(m.designs.iter().map(|d| d.init));
    v
}

fn state_index(m: &Model, name: &str) -> usize {
    m.phases[0]
        .states
        .iter()
        .position(|s| s.name == name)
        .unwrap_or_else(|| panic!("no state {name}"))
}

fn alg_index(m: &Model, name: &str) -> usize {
    m.phases[0]
        .algebraics
        .iter()
        .position(|s| s.name == name)
        .unwrap_or_else(|| panic!("no algebraic {name}"))
}

/// Newton's method on the algebraic residuals (rows `ns..`) for the algebraic inputs
/// (positions `ns..ns+na`), AD Jacobian; returns the final largest |residual|.
fn solve_algebraics(c: &LeafCompiled, x: &mut [f64], ns: usize, na: usize) -> f64 {
    for _ in 0..50 {
        let y = c.compiled.value(x);
        let jac = c.compiled.jacobian_dense(x);
        let j = nalgebra::DMatrix::from_fn(na, na, |r, k| jac[ns + r][ns + k]);
        let r = nalgebra::DVector::from_fn(na, |r, _| y[ns + r]);
        let step = j.lu().solve(&r).expect("regular Jacobian");
        for k in 0..na {
            x[ns + k] -= step[k];
        }
        if step.amax() < 1e-12 * x[ns..ns + na].iter().fold(1.0f64, |a, v| a.max(v.abs())) {
            break;
        }
    }
    let y = c.compiled.value(x);
    y[ns..ns + na].iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

const RC: &str = "
phase f {
    time t [s] initial 0 duration 300
    transcription radau(segments = 4, order = 3)
}
component mass(C [J/K], theta0 [K]) {
    vertex T : temperature capacitance = C initial theta0
    port p1 : temperature = T
    port p2 : temperature = T
}
component conductor(G [W/K]) {
    port a : temperature
    port b : temperature
    edge q : a -> b = G * (a - b)
}
graph rc in f {
    external amb : temperature = 290 [K]
    m1 = mass(C = 1000 [J/K], theta0 = 350 [K])
    m2 = mass(C = 2000 [J/K], theta0 = 300 [K])
    k12 = conductor(G = 5 [W/K])
    k2a = conductor(G = 3 [W/K])
    connect m1.p1 -> k12.a
    connect m2.p1 -> k12.b
    connect m2.p2 -> k2a.a
    connect amb -> k2a.b
    source heater : m1.T = 40 [W]
}
minimize f.duration
";

/// Two masses, a link between them, a link to a 290 K ambient, a 40 W heater. Reference:
/// `θ1' = (40 − 5(θ1 − θ2))/1000`, `θ2' = (5(θ1 − θ2) − 3(θ2 − 290))/2000` by hand, in
/// closed form. The lowered phase's rates agree with `Aθ + b` to 1e-12 (relative) at
/// random states; integrated by `sim::rk45` (rtol 1e-12) they match the closed form at
/// t = 300 s to 1e-8 K. The initial values come from the instances (350 K, 300 K).
#[test]
fn rc_network_in_the_language_matches_closed_form() {
    let m = load_text(RC);
    let p = &m.phases[0];
    assert_eq!((p.states.len(), p.algebraics.len()), (2, 0));
    let (i1, i2) = (state_index(&m, "m1.T"), state_index(&m, "m2.T"));
    assert_eq!(
        (p.states[i1].initial.lower, p.states[i2].initial.lower),
        (350.0, 300.0)
    );
    let c = rhs(&m);
    let a = [[-5.0 / 1000.0, 5.0 / 1000.0], [5.0 / 2000.0, -8.0 / 2000.0]];
    let b = [40.0 / 1000.0, 3.0 * 290.0 / 2000.0];
    let mut seed = 7u64;
    for _ in 0..20 {
        let mut u = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            250.0 + 150.0 * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        };
        let mut x = [0.0; 2];
        x[i1] = u();
        x[i2] = u();
        let y = c.compiled.value(&point(&m, &x, &[]));
        let (t1, t2) = (x[i1], x[i2]);
        let want = [
            a[0][0] * t1 + a[0][1] * t2 + b[0],
            a[1][0] * t1 + a[1][1] * t2 + b[1],
        ];
        for (k, i) in [i1, i2].into_iter().enumerate() {
            assert!(
                (y[i] - want[k]).abs() <= 1e-12 * want[k].abs().max(1e-3),
                "{} vs {}",
                y[i],
                want[k]
            );
        }
    }
    let x0 = [p.states[0].initial.lower, p.states[1].initial.lower];
    let opts = mdl::sim::SimOptions {
        rtol: 1e-12,
        atol: 1e-12,
        ..Default::default()
    };
    let f = |_t: f64, x: &[f64], dx: &mut [f64]| {
        let y = c.compiled.value(&point(&m, x, &[]));
        dx.copy_from_slice(&y[..2]);
    };
    let res = mdl::sim::rk45::integrate(f, 0.0, &x0, &[300.0], &opts).expect("integrates");
    let got = &res.x[0];
    let want = closed_form(a, b, [x0[i1], x0[i2]], 300.0);
    for (k, i) in [i1, i2].into_iter().enumerate() {
        assert!(
            (got[i] - want[k]).abs() < 1e-8,
            "θ{k}(300) = {} vs closed form {}",
            got[i],
            want[k]
        );
    }
}

/// `M̄`, `M_ext` and `D` of the RC graph against matrices written by hand from its
/// connections: vertices m1.T, m2.T (internal), amb (external); edges k12.q (m1 → m2),
/// k2a.q (m2 → amb); one source into m1. Exact equality (entries are ±1, 0).
#[test]
fn incidence_of_a_language_graph_matches_hand_matrices() {
    let m = load_text(RC);
    let g = m.graphs[0].ptms.as_ref().expect("lowered");
    let inc = mdl::ptms::Incidence::new(g);
    assert_eq!(inc.m_bar.rows, ["m1.T", "m2.T"]);
    assert_eq!(inc.m_bar.cols, ["k12.q", "k2a.q"]);
    assert_eq!(inc.m_ext.rows, ["amb"]);
    let dense = |nm: &mdl::ptms::NamedMatrix| -> Vec<Vec<f64>> {
        (0..nm.dense.nrows())
            .map(|i| (0..nm.dense.ncols()).map(|j| nm.dense[(i, j)]).collect())
            .collect()
    };
    assert_eq!(dense(&inc.m_bar), vec![vec![1.0, 0.0], vec![-1.0, 1.0]]);
    assert_eq!(dense(&inc.m_ext), vec![vec![0.0, -1.0]]);
    assert_eq!(inc.d.cols, ["heater"]);
    assert_eq!(dense(&inc.d), vec![vec![1.0], vec![0.0]]);
}

const DAE: &str = "
phase f {
    time t [s] initial 0 duration 600
    transcription radau(segments = 4, order = 3)
}
component wall(C [J/K], theta0 [K]) {
    vertex T : temperature capacitance = C initial theta0
    port p : temperature = T
}
component node() {
    vertex T : temperature capacitance = 0 initial 300 [K]
    port p1 : temperature = T
    port p2 : temperature = T
}
component conductor(G [W/K]) {
    port a : temperature
    port b : temperature
    edge q : a -> b = G * (a - b)
}
graph dae in f {
    external amb : temperature = 280 [K]
    w = wall(C = 1500 [J/K], theta0 = 360 [K])
    n = node()
    g1 = conductor(G = 4 [W/K])
    g2 = conductor(G = 6 [W/K])
    connect w.p -> g1.a
    connect n.p1 -> g1.b
    connect n.p2 -> g2.a
    connect amb -> g2.b
}
minimize f.duration
";

/// Wall —4 W/K— node (capacitance 0) —6 W/K— 280 K. Hand-solved DAE: the node balance gives
/// `θn = (4 θw + 6·280)/10`, so `θw' = −(4·6/10)(θw − 280)/1500` and
/// `θw(t) = 280 + 80 e^{−2.4 t/1500}`. Checked: the node is an algebraic variable whose
/// Newton solution equals the hand formula (1e-10 K), the rate there equals the hand rate
/// (1e-12 relative), and the integrated DAE (rk45, rtol 1e-12, the node solved at every
/// evaluation) matches the closed form at 600 s to 1e-8 K.
#[test]
fn zero_capacitance_vertex_is_an_algebraic_variable() {
    let m = load_text(DAE);
    let p = &m.phases[0];
    assert_eq!((p.states.len(), p.algebraics.len()), (1, 1));
    assert_eq!(
        (p.states[0].name.as_str(), p.algebraics[0].name.as_str()),
        ("w.T", "n.T")
    );
    assert_eq!(p.algebraics[0].guess.start(), 300.0);
    let c = rhs(&m);
    for tw in [360.0, 300.0, 281.5] {
        let mut x = point(&m, &[tw], &[300.0]);
        assert!(solve_algebraics(&c, &mut x, 1, 1) < 1e-9);
        let tn = (4.0 * tw + 6.0 * 280.0) / 10.0;
        assert!((x[1] - tn).abs() < 1e-10, "{} vs {tn}", x[1]);
        let rate = c.compiled.value(&x)[0];
        let want = -2.4 * (tw - 280.0) / 1500.0;
        assert!((rate - want).abs() <= 1e-12 * want.abs().max(1e-6));
    }
    let opts = mdl::sim::SimOptions {
        rtol: 1e-12,
        atol: 1e-12,
        ..Default::default()
    };
    let f = |_t: f64, xs: &[f64], dx: &mut [f64]| {
        let mut x = point(&m, xs, &[300.0]);
        solve_algebraics(&c, &mut x, 1, 1);
        dx[0] = c.compiled.value(&x)[0];
    };
    let res = mdl::sim::rk45::integrate(f, 0.0, &[360.0], &[600.0], &opts).expect("integrates");
    let want = 280.0 + 80.0 * (-2.4 * 600.0 / 1500.0f64).exp();
    assert!(
        (res.x[0][0] - want).abs() < 1e-8,
        "{} vs {want}",
        res.x[0][0]
    );
}

// ───────────────────────────── the Explorer PTMS ─────────────────────────────

fn explorer() -> Model {
    match mdl::app::load_file(Path::new("models/explorer/ptms.mdl")) {
        Ok(l) => {
            assert!(l.warnings.is_empty(), "warnings: {:?}", l.warnings);
            l.model
        }
        Err(f) => panic!(
            "does not load:\n{}",
            mdl::diagnostics::render::render(&f.sources, &f.diagnostics, false)
        ),
    }
}

const STATES: [&str; 6] = [
    "gen.wall",
    "rect.wall",
    "inv.wall",
    "mot.wall",
    "tank.coolant",
    "batt.soc",
];
const ALGEBRAICS: [&str; 7] = [
    "p_gen.fluid",
    "p_rect.fluid",
    "p_inv.fluid",
    "p_mot.fluid",
    "hx.fluid",
    "bus.v",
    "eta",
];

/// The equations of explorer.md section 4, written out by hand: state rates (in the order of
/// [`STATES`]) and residuals (W for the fluid and bus vertices, N for the thrust equation
/// that fixes `eta`; order of [`ALGEBRAICS`]). `s` = states, `z` = algebraics, `inp` =
/// (tau_gen, mdot_1, mdot_2, mdot_hx, h, v, T_req, A_gen, A_rect, A_inv, A_mot, A_hx, m_tank).
fn hand(s: &[f64; 6], z: &[f64; 7], inp: &[f64; 13]) -> ([f64; 6], [f64; 7]) {
    let [t_gen, t_rect, t_inv, t_mot, t_tank, soc] = *s;
    let [f_gen, f_rect, f_inv, f_mot, f_hx, v_bus, eta] = *z;
    let [tau, md1, md2, mdhx, h, v, t_req, a1, a2, a3, a4, ahx, m_tank] = *inp;
    let ocv = mdl::ptms::explorer::ocv_table().expect("table");
    let cp = 3500.0;
    // Generator and rectifier.
    let p_g = tau * 600.0;
    let q_gen = 0.06 * p_g;
    let p_ge = 0.94 * p_g;
    let i_r = p_ge / v_bus;
    let q_rect = 2.0 * 1.0 * i_r + 2.0 * 0.01 * i_r * i_r;
    // Battery: 96 s 4 p, 0.02 ohm cells, 4.8 Ah.
    let r_pack = 96.0 * 0.02 / 4.0;
    let i_b = (96.0 * ocv.eval(soc) - v_bus) / r_pack;
    // Inverter and motor at 250 rad/s.
    let v_m = eta * v_bus;
    let i_m = (v_m - 1.2 * 250.0) / 0.06;
    let q_inv = 1.5 * i_m + 0.02 * i_m * i_m;
    let p_s = 1.2 * i_m * 250.0 - 0.005 * 250.0 * 250.0;
    let q_mot = 0.06 * i_m * i_m + 0.005 * 250.0 * 250.0;
    let thrust = 0.8 * p_s / v;
    // Thermal side.
    let wall_c = |m: f64, a: f64| (m + 2700.0 * a * 0.006) * 900.0;
    let theta_inf = 288.15 - 0.0065 * h + 20.0;
    let rates = [
        (q_gen - 200.0 * a1 * (t_gen - f_gen)) / wall_c(10.0, a1),
        (q_rect - 200.0 * a2 * (t_rect - f_rect)) / wall_c(2.0, a2),
        (q_inv - 200.0 * a3 * (t_inv - f_inv)) / wall_c(4.0, a3),
        (q_mot - 200.0 * a4 * (t_mot - f_mot)) / wall_c(10.0, a4),
        cp * (md1 * (f_mot - t_tank) + md2 * (f_gen - t_tank) + mdhx * (f_hx - t_tank))
            / (m_tank * cp),
        -i_b / (3600.0 * 4.0 * 4.8),
    ];
    let residuals = [
        200.0 * a1 * (t_gen - f_gen) + cp * md2 * (f_rect - f_gen),
        200.0 * a2 * (t_rect - f_rect) + cp * md2 * (t_tank - f_rect),
        200.0 * a3 * (t_inv - f_inv) + cp * md1 * (t_tank - f_inv),
        200.0 * a4 * (t_mot - f_mot) + cp * md1 * (f_inv - f_mot),
        cp * mdhx * (t_tank - f_hx) - 30.0 * ahx * (f_hx - theta_inf),
        (p_ge - q_rect) + v_bus * i_b - (v_m * i_m + q_inv),
        thrust - t_req,
    ];
    (rates, residuals)
}

fn explorer_inputs(m: &Model) -> [f64; 13] {
    let names = [
        "climb.tau_gen",
        "climb.mdot_1",
        "climb.mdot_2",
        "climb.mdot_hx",
        "climb.h",
        "climb.v",
        "climb.T_req",
        "A_gen",
        "A_rect",
        "A_inv",
        "A_mot",
        "A_hx",
        "m_tank",
    ];
    names.map(|n| param(m, n))
}

/// Model vector from hand-ordered states and algebraics.
fn explorer_point(m: &Model, s: &[f64; 6], z: &[f64; 7]) -> Vec<f64> {
    let mut x = vec![0.0; 6];
    let mut a = vec![0.0; 7];
    for (k, n) in STATES.iter().enumerate() {
        x[state_index(m, n)] = s[k];
    }
    for (k, n) in ALGEBRAICS.iter().enumerate() {
        a[alg_index(m, n)] = z[k];
    }
    point(m, &x, &a)
}

/// Random states and algebraics in physical ranges (temperatures 290–380 K, SOC 0.3–1,
/// bus 330–400 V, eta 0.8–1).
fn explorer_random(seed: &mut u64) -> ([f64; 6], [f64; 7]) {
    let mut u = || {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut t = || 290.0 + 90.0 * u();
    let s = [t(), t(), t(), t(), t(), 0.0];
    let z = [t(), t(), t(), t(), t(), 0.0, 0.0];
    let (soc, vb, eta) = (0.3 + 0.7 * u(), 330.0 + 70.0 * u(), 0.8 + 0.2 * u());
    let mut s = s;
    let mut z = z;
    s[5] = soc;
    z[5] = vb;
    z[6] = eta;
    (s, z)
}

/// The Explorer PTMS of `models/explorer/ptms.mdl` has 6 states (4 walls, tank, SOC), 7
/// algebraic variables (5 fluid vertices, the bus voltage, the duty cycle solved for the
/// demanded thrust) and no controls (the inputs are parameters). Its lowered rates and
/// residuals equal the hand-written equations of spec section 4 ([`hand`]) to 1e-10
/// relative (residuals: relative to max(|hand|, 100 W)) at 20 random points and at the
/// point where the algebraics are solved by Newton.
#[test]
fn explorer_rates_match_spec_equations() {
    let m = explorer();
    let p = &m.phases[0];
    assert_eq!(
        (p.states.len(), p.algebraics.len(), p.controls.len()),
        (6, 7, 0)
    );
    let c = rhs(&m);
    let inp = explorer_inputs(&m);
    let mut seed = 11u64;
    let mut cases: Vec<Vec<f64>> = (0..20)
        .map(|_| {
            let (s, z) = explorer_random(&mut seed);
            explorer_point(&m, &s, &z)
        })
        .collect();
    let mut solved = explorer_point(
        &m,
        &[307.5, 307.5, 307.5, 307.5, 307.5, 0.95],
        &[307.5, 307.5, 307.5, 307.5, 307.5, 360.0, 0.85],
    );
    assert!(solve_algebraics(&c, &mut solved, 6, 7) < 1e-8);
    cases.push(solved);
    for x in &cases {
        let y = c.compiled.value(x);
        let s: [f64; 6] = STATES.map(|n| x[state_index(&m, n)]);
        let z: [f64; 7] = ALGEBRAICS.map(|n| x[6 + alg_index(&m, n)]);
        let (rates, res) = hand(&s, &z, &inp);
        for (k, n) in STATES.iter().enumerate() {
            let got = y[state_index(&m, n)];
            assert!(
                (got - rates[k]).abs() <= 1e-10 * rates[k].abs().max(1e-9),
                "{n}' = {got} vs hand {}",
                rates[k]
            );
        }
        for (k, n) in ALGEBRAICS.iter().enumerate() {
            let got = y[6 + alg_index(&m, n)];
            assert!(
                (got - res[k]).abs() <= 1e-10 * res[k].abs().max(100.0),
                "residual {n} = {got} vs hand {}",
                res[k]
            );
        }
    }
}

/// Energy bookkeeping of the lowered Explorer graph (and the RC graph): stored power plus
/// power to sinks and externals equals power from sources and externals, relative residual
/// below 1e-9 at 200 random points (`ptms::listing::energy_check`, leaves uniform in their
/// bounds or within ±20 % of their guesses).
#[test]
fn energy_bookkeeping_of_language_graphs() {
    for m in [explorer(), load_text(RC)] {
        let g = m.graphs[0].ptms.as_ref().expect("lowered");
        let checks = mdl::ptms::listing::energy_check(&m, 0, g, 200, 3).expect("compiles");
        let worst = checks.iter().map(|b| b.relative()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "relative imbalance {worst:e}");
        assert!(checks.iter().all(|b| b.scale > 0.0));
        println!("{}: worst relative imbalance {worst:.3e}", m.graphs[0].name);
    }
}

/// The AD Jacobian of the lowered Explorer right-hand side (rates and residuals) with
/// respect to states and algebraics against central differences (relative step 1e-4,
/// tolerance 1e-6 · max(|J|, 1)) at the solved point and 3 random points; prints its
/// structural sparsity (entries non-zero at any of the points).
#[test]
fn explorer_jacobian_matches_central_differences() {
    let m = explorer();
    let c = rhs(&m);
    let mut seed = 5u64;
    let mut pts: Vec<Vec<f64>> = (0..3)
        .map(|_| {
            let (s, z) = explorer_random(&mut seed);
            explorer_point(&m, &s, &z)
        })
        .collect();
    let mut solved = explorer_point(
        &m,
        &[307.5, 307.5, 307.5, 307.5, 307.5, 0.95],
        &[307.5, 307.5, 307.5, 307.5, 307.5, 360.0, 0.85],
    );
    solve_algebraics(&c, &mut solved, 6, 7);
    pts.push(solved);
    let n = 13;
    let mut pattern = vec![vec![false; n]; n];
    for x in &pts {
        let j = c.compiled.jacobian_dense(x);
        for col in 0..n {
            let hs = 1e-4 * x[col].abs().max(1e-2);
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[col] += hs;
            xm[col] -= hs;
            let (fp, fm) = (c.compiled.value(&xp), c.compiled.value(&xm));
            for row in 0..n {
                let fd = (fp[row] - fm[row]) / (2.0 * hs);
                let tol = 1e-6 * j[row][col].abs().max(1.0);
                assert!(
                    (fd - j[row][col]).abs() <= tol,
                    "d f{row}/d x{col}: ad {} fd {fd}",
                    j[row][col]
                );
                pattern[row][col] |= j[row][col] != 0.0;
            }
        }
    }
    let nnz: usize = pattern.iter().flatten().filter(|b| **b).count();
    println!("Explorer PTMS Jacobian (13 x 13 in states and algebraics): {nnz} non-zeros");
    assert!(nnz < n * n);
}

/// `mdl simulate` of `models/explorer/ptms.mdl` (solve, then re-integrate 600 s) against an
/// independent integration of the hand-written equations ([`hand`], classical RK4 with
/// dt = 0.5 s, the algebraics solved by Newton with a finite-difference Jacobian at every
/// stage): final states agree to 1e-5 relative (RK4 error at this step is ~1e-8).
#[test]
fn explorer_open_loop_simulation_matches_hand_integration() {
    let m = explorer();
    let mut opts = mdl::driver::SolveOptions::default();
    opts.settings.print_level = mdl::solve::PrintLevel::Silent;
    let out = mdl::driver::solve_model(&m, &opts).expect("solves");
    let sim = mdl::api::simulate(&m, &out.file, 1e-10, false).expect("simulates");
    let ph = &sim.phases[0];
    let inp = explorer_inputs(&m);
    let solve_z = |s: &[f64; 6], z: &mut [f64; 7]| {
        for _ in 0..30 {
            let r0 = hand(s, z, &inp).1;
            let mut j = nalgebra::DMatrix::zeros(7, 7);
            for k in 0..7 {
                let hs = 1e-6 * z[k].abs().max(1.0);
                let mut zp = *z;
                zp[k] += hs;
                let rp = hand(s, &zp, &inp).1;
                for r in 0..7 {
                    j[(r, k)] = (rp[r] - r0[r]) / hs;
                }
            }
            let step = j
                .lu()
                .solve(&nalgebra::DVector::from_column_slice(&r0))
                .expect("regular");
            for k in 0..7 {
                z[k] -= step[k];
            }
            if step.amax() < 1e-11 * 400.0 {
                break;
            }
        }
    };
    let mut s = [307.5, 307.5, 307.5, 307.5, 307.5, 0.95];
    let mut z = [307.5, 307.5, 307.5, 307.5, 307.5, 360.0, 0.85];
    let f = |s: &[f64; 6], z: &mut [f64; 7]| -> [f64; 6] {
        solve_z(s, z);
        hand(s, z, &inp).0
    };
    let dt = 0.5;
    for _ in 0..1200 {
        let add = |a: &[f64; 6], k: &[f64; 6], h: f64| -> [f64; 6] {
            std::array::from_fn(|i| a[i] + h * k[i])
        };
        let k1 = f(&s, &mut z);
        let k2 = f(&add(&s, &k1, dt / 2.0), &mut z);
        let k3 = f(&add(&s, &k2, dt / 2.0), &mut z);
        let k4 = f(&add(&s, &k3, dt), &mut z);
        s = std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    for (k, n) in STATES.iter().enumerate() {
        let i = ph.state_names.iter().position(|x| x == n).expect("state");
        let got = *ph.simulated[i].last().expect("values");
        assert!(
            (got - s[k]).abs() <= 1e-5 * s[k].abs(),
            "{n}(600) = {got}, hand {}",
            s[k]
        );
        println!("{n}(600 s) = {got:.6} (hand {:.6})", s[k]);
    }
    assert_eq!(*ph.time.last().expect("times"), 600.0);
}

/// `mdl graph FILE --energy --out DIR` on the Explorer model: exit code 0, the listing
/// names every vertex kind, prints `M̄` and `D` and an energy residual below 1e-9 (the
/// command's own exit criterion), and writes the DOT and SVG drawings.
#[test]
fn graph_command_lists_draws_and_checks_energy() {
    let dir = std::env::temp_dir().join(format!("mdl_graph_test_{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mdl"))
        .args(["graph", "models/explorer/ptms.mdl", "--energy", "--out"])
        .arg(&dir)
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for want in [
        "16 vertices (6 dynamic, 6 algebraic, 4 external), 21 edges",
        "bus.v ",
        "algebraic",
        "external",
        "M̄ (internal vertices",
        "D (internal vertices",
        "largest relative residual",
        "mot.drive",
    ] {
        assert!(text.contains(want), "missing `{want}` in:\n{text}");
    }
    let dot = std::fs::read_to_string(dir.join("explorer.dot")).expect("dot written");
    assert!(dot.starts_with("digraph") && dot.contains("tank.coolant"));
    let svg = std::fs::read_to_string(dir.join("explorer.svg")).expect("svg written");
    assert!(svg.contains("<svg") && svg.contains("batt.soc"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Graph members are usable outside their phase as `PHASE.inst.name`: an objective
/// `minimize final(f.m1.T)` becomes a final-time boundary term on the state `m1.T` (the
/// reference is the lowering's own index of that state), and a path constraint in the phase
/// uses `m2.T` directly.
#[test]
fn graph_members_in_objective_and_constraints() {
    let text = RC
        .replace("minimize f.duration", "minimize final(f.m1.T)")
        .replace(
            "transcription radau",
            "path m2.T <= 400 [K]\n    transcription radau",
        );
    let m = load_text(&text);
    let i1 = state_index(&m, "m1.T");
    let obj = m.objective.as_ref().expect("objective");
    let mdl::ir::ObjectiveTerm::Boundary {
        phase, at, expr, ..
    } = &obj.terms[0]
    else {
        panic!("not a boundary term: {:?}", obj.terms[0]);
    };
    assert_eq!((*phase, *at), (0, mdl::ir::Where::Final));
    assert_eq!(
        m.exprs.get(*expr),
        &mdl::ir::ExprNode::Var(VarRef::State(i1))
    );
    let c = &m.phases[0].constraints[0];
    let i2 = state_index(&m, "m2.T");
    assert_eq!(
        m.exprs.get(c.expr),
        &mdl::ir::ExprNode::Var(VarRef::State(i2))
    );
    assert_eq!(c.bounds.upper, 400.0);
}
