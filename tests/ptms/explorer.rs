//! The Explorer PTMS (spec `explorer.md` section 4) built from the graph builder.
//!
//! References:
//! - state rates: the equations of section 4 written out by hand below (closed-form fluid
//!   temperatures of the mixed cold-plate cells, the bus voltage from the spec's current
//!   balance by bisection), tolerance 1e-10 on the rates (K/s and 1/s) after solving the
//!   graph's algebraic vertices by Newton with the AD Jacobian;
//! - energy: the power balance of the graph (module `ptms::energy`), 1e-9 relative at random
//!   points;
//! - Jacobian: central finite differences, `|J_ad − J_fd| <= 1e-6 max(1, |J_ad|)`.

use crate::common::Rng;
use mdl::ad::{compile_exprs, LeafCompiled};
use mdl::ir::{ExprArena, Table, VarRef};
use mdl::ptms::dot::{to_dot, to_svg};
use mdl::ptms::explorer::{explorer_ptms, ocv_table, ExplorerLeaves, ExplorerParams};
use mdl::ptms::{assemble, Assembled, EnergyBook, PtmsGraph};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// The 24 leaves in the order of the standard assignment: 6 states, 6 algebraics,
/// 5 controls, the altitude, 6 sizes.
fn inputs() -> Vec<VarRef> {
    let mut v: Vec<VarRef> = (0..6).map(VarRef::State).collect();
    v.extend((0..6).map(VarRef::Algebraic));
    v.extend((0..5).map(VarRef::Control));
    v.push(VarRef::Param(0));
    v.extend((0..6).map(VarRef::Design));
    v
}

struct Setup {
    graph: PtmsGraph,
    asm: Assembled,
    arena: ExprArena,
    tables: Vec<Table>,
    /// Rates (6) then residuals (6) over [`inputs`].
    rhs: LeafCompiled,
}

fn setup() -> Setup {
    let mut arena = ExprArena::new();
    let leaves = ExplorerLeaves::standard(&mut arena);
    let ex = explorer_ptms(&mut arena, &leaves, &ExplorerParams::default(), 0).unwrap();
    let tables = vec![Table::One(Arc::new(ocv_table().unwrap()))];
    let asm = assemble(&ex.graph, &mut arena);
    let mut outs: Vec<_> = asm.rates.iter().map(|(_, e)| *e).collect();
    outs.extend(asm.residuals.iter().map(|(_, e)| *e));
    let rhs = compile_exprs(&arena, &tables, &outs, Some(&inputs())).unwrap();
    Setup {
        graph: ex.graph,
        asm,
        arena,
        tables,
        rhs,
    }
}

/// States, controls, altitude and baseline sizes of the test point; algebraics as guesses.
fn test_point() -> Vec<f64> {
    vec![
        315.0, 312.0, 318.0, 325.0, 305.0, 0.8, // walls gen, rect, inv, mot; tank; SOC
        305.0, 305.0, 305.0, 305.0, 305.0, 370.0, // fluids inv, mot, rect, gen, hx; V_bus
        40.0, 0.83, 0.2, 0.15, 0.3,    // tau_gen, eta, mdot_1, mdot_2, mdot_hx
        1000.0, // h
        0.04, 0.04, 0.04, 0.04, 0.25, 8.0, // A_gen, A_rect, A_inv, A_mot, A_hx, m_tank
    ]
}

/// Newton on the six algebraic residuals, Jacobian columns 6..12 from the AD tape.
fn solve_algebraics(rhs: &LeafCompiled, x: &mut [f64]) -> usize {
    for it in 0..50 {
        let y = rhs.compiled.value(x);
        let r = DVector::from_row_slice(&y[6..12]);
        let j = rhs.compiled.jacobian_dense(x);
        let ja = DMatrix::from_fn(6, 6, |i, k| j[6 + i][6 + k]);
        let dz = ja.lu().solve(&(-&r)).expect("regular Jacobian");
        for k in 0..6 {
            x[6 + k] += dz[k];
        }
        if dz.amax() < 1e-12 * 400.0 {
            return it + 1;
        }
    }
    panic!("Newton did not converge");
}

/// Section 4 by hand: returns (fluid temperatures and V_bus, state rates).
fn hand(x: &[f64]) -> ([f64; 6], [f64; 6]) {
    let (tg, tr, ti, tm, tt, soc) = (x[0], x[1], x[2], x[3], x[4], x[5]);
    let (tau, eta, m1, m2, mhx, h) = (x[12], x[13], x[14], x[15], x[16], x[17]);
    let (ag, arr, ai, am, ahx, mt) = (x[18], x[19], x[20], x[21], x[22], x[23]);
    let cp = 3500.0;
    let th_inf = 288.15 - 0.0065 * h + 20.0;
    // Cold plates: 0 = hA (θw − θf) + ṁ c_p (θ_in − θf).
    let cell = |ha: f64, tw: f64, mcp: f64, tin: f64| (ha * tw + mcp * tin) / (ha + mcp);
    let f_inv = cell(200.0 * ai, ti, m1 * cp, tt);
    let f_mot = cell(200.0 * am, tm, m1 * cp, f_inv);
    let f_rect = cell(200.0 * arr, tr, m2 * cp, tt);
    let f_gen = cell(200.0 * ag, tg, m2 * cp, f_rect);
    let ua = 30.0 * ahx;
    let f_hx = (mhx * cp * tt + ua * th_inf) / (mhx * cp + ua);
    // Electrical side.
    let p_g = tau * 600.0;
    let (q_gen, p_ge) = (0.06 * p_g, 0.94 * p_g);
    let v_oc = ocv_table().unwrap().eval(soc);
    let r_pack = 96.0 * 0.02 / 4.0;
    let (k, r_m, omega_m, c_w) = (1.2, 0.06, 250.0, 0.005);
    let parts = |v: f64| {
        let i_r = p_ge / v;
        let q_rect = 2.0 * 1.0 * i_r + 2.0 * 0.01 * i_r * i_r;
        let i_b = (96.0 * v_oc - v) / r_pack;
        let v_m = eta * v;
        let i_m = (v_m - k * omega_m) / r_m;
        let q_inv = 1.5 * i_m + 0.02 * i_m * i_m;
        let i_inv = (v_m * i_m + q_inv) / v;
        let balance = (p_ge - q_rect) / v + i_b - i_inv;
        (balance, q_rect, i_b, i_m, q_inv)
    };
    // The current balance changes sign once between the motor's back-EMF voltage and the
    // open-circuit voltage; bisect to the last bit.
    let (mut lo, mut hi) = (k * omega_m / eta + 1e-9, 96.0 * v_oc);
    assert!(parts(lo).0 > 0.0 && parts(hi).0 < 0.0, "bracket");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if parts(mid).0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let v_bus = 0.5 * (lo + hi);
    let (_, q_rect, i_b, i_m, q_inv) = parts(v_bus);
    let q_mot = r_m * i_m * i_m + c_w * omega_m * omega_m;
    let wall_c = |m: f64, a: f64| (m + 2700.0 * a * 0.006) * 900.0;
    let rates = [
        (q_gen - 200.0 * ag * (tg - f_gen)) / wall_c(10.0, ag),
        (q_rect - 200.0 * arr * (tr - f_rect)) / wall_c(2.0, arr),
        (q_inv - 200.0 * ai * (ti - f_inv)) / wall_c(4.0, ai),
        (q_mot - 200.0 * am * (tm - f_mot)) / wall_c(10.0, am),
        (m1 * cp * (f_mot - tt) + m2 * cp * (f_gen - tt) + mhx * cp * (f_hx - tt)) / (mt * cp),
        -i_b / (3600.0 * 4.0 * 4.8),
    ];
    ([f_inv, f_mot, f_rect, f_gen, f_hx, v_bus], rates)
}

#[test]
fn explorer_counts_and_drawings() {
    let s = setup();
    let g = &s.graph;
    assert_eq!(g.dynamic_vertices().len(), 6);
    assert_eq!(g.algebraic_vertices().len(), 6);
    assert_eq!(g.external_vertices().len(), 3);
    assert!(g.warnings().is_empty(), "{:?}", g.warnings());
    // Dynamic vertices in the order of the standard state leaves.
    let names: Vec<&str> = s
        .asm
        .rates
        .iter()
        .map(|(v, _)| g.vertex(*v).name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "gen_wall",
            "rect_wall",
            "inv_wall",
            "mot_wall",
            "tank",
            "soc"
        ]
    );
    let nnz = s.rhs.compiled.jac.nnz();
    println!(
        "Explorer PTMS: {} states, {} algebraic, 5 controls + altitude + 6 sizes = {} inputs; \
         {} vertices, {} edges, {} sinks; Jacobian of [rates; residuals] 12 x 24 with nnz = {}",
        s.asm.rates.len(),
        s.asm.residuals.len(),
        s.rhs.inputs.len(),
        g.vertices.len(),
        g.edges.len(),
        g.sinks.len(),
        nnz
    );
    println!("{}", s.asm.incidence);
    // Structure, by hand: e.g. the tank rate depends on the tank, mot/gen/hx fluid
    // temperatures, the three flows and m_tank; nothing on the electrical side.
    let pat = s.rhs.compiled.jac.pattern();
    assert_eq!(pat.row(4), &[4, 7, 9, 10, 14, 15, 16, 23]);
    // SOC' depends on SOC and V_bus only (the capacitance cancels only numerically).
    assert_eq!(pat.row(5), &[5, 11]);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    std::fs::write(dir.join("explorer_ptms.svg"), to_svg(g, "Explorer PTMS")).unwrap();
    let dot = to_dot(g, "Explorer PTMS");
    std::fs::write(dir.join("explorer_ptms.dot"), &dot).unwrap();
    assert_eq!(dot.matches(" -> ").count(), g.edges.len() + g.sinks.len());
}

#[test]
fn explorer_rates_match_hand_written_equations() {
    let s = setup();
    let mut x = test_point();
    let iters = solve_algebraics(&s.rhs, &mut x);
    let (alg, rates) = hand(&x);
    let y = s.rhs.compiled.value(&x);
    println!(
        "Newton iterations {iters}; algebraics {:?}; rates {:?}",
        &x[6..12],
        &y[..6]
    );
    for k in 0..6 {
        assert!(
            (x[6 + k] - alg[k]).abs() < 1e-9,
            "algebraic {k}: {} vs {}",
            x[6 + k],
            alg[k]
        );
    }
    for k in 0..6 {
        assert!(
            (y[k] - rates[k]).abs() < 1e-10,
            "rate {k}: {} vs {}",
            y[k],
            rates[k]
        );
    }
    let worst = (0..6).map(|k| (y[k] - rates[k]).abs()).fold(0.0, f64::max);
    println!("largest rate difference graph vs hand: {worst:.3e}");
    // The point is a sensible operating point: the battery discharges, the walls heat up.
    assert!(y[5] < 0.0 && y[0] > 0.0 && y[3] > 0.0);
    // At the solved point the stored power equals the net external power (1e-9 relative).
    let mut ar = s.arena.clone();
    let book = EnergyBook::new(&s.graph, &s.asm, &mut ar, &s.tables).unwrap();
    let all = inputs();
    let bal = book.evaluate(&|v| x[all.iter().position(|w| *w == v).unwrap()]);
    assert!(
        bal.relative() < 1e-9 && bal.algebraic.abs() < 1e-6,
        "{bal:?}"
    );
}

fn random_point(rng: &mut Rng) -> Vec<f64> {
    let ranges: [(f64, f64); 24] = [
        (280.0, 370.0),
        (280.0, 370.0),
        (280.0, 370.0),
        (280.0, 370.0),
        (280.0, 340.0),
        (0.3, 1.0),
        (280.0, 370.0),
        (280.0, 370.0),
        (280.0, 370.0),
        (280.0, 370.0),
        (280.0, 340.0),
        (320.0, 410.0),
        (0.0, 50.0),
        (0.7, 1.0),
        (0.02, 0.5),
        (0.02, 0.5),
        (0.02, 0.5),
        (100.0, 2500.0),
        (0.0025, 0.25),
        (0.0025, 0.25),
        (0.0025, 0.25),
        (0.0025, 0.25),
        (0.01, 1.0),
        (2.0, 20.0),
    ];
    ranges.iter().map(|(a, b)| rng.uniform(*a, *b)).collect()
}

#[test]
fn explorer_energy_bookkeeping_at_random_points() {
    let s = setup();
    let mut ar = s.arena.clone();
    let book = EnergyBook::new(&s.graph, &s.asm, &mut ar, &s.tables).unwrap();
    let all = inputs();
    let pos: Vec<usize> = book
        .inputs()
        .iter()
        .map(|v| all.iter().position(|w| w == v).unwrap())
        .collect();
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let x = random_point(&mut rng);
        let xs: Vec<f64> = pos.iter().map(|&i| x[i]).collect();
        let bal = book.evaluate_slice(&xs);
        worst = worst.max(bal.relative());
        assert!(bal.relative() < 1e-9, "{bal:?}");
    }
    println!("worst relative imbalance over 500 random points: {worst:.3e}");
}

#[test]
fn explorer_jacobian_matches_central_differences() {
    let s = setup();
    let mut rng = Rng(12345);
    let mut solved = test_point();
    solve_algebraics(&s.rhs, &mut solved);
    let mut worst: f64 = 0.0;
    for x in [solved, random_point(&mut rng), random_point(&mut rng)] {
        let j = s.rhs.compiled.jacobian_dense(&x);
        for c in 0..x.len() {
            // Relative step 1e-4: the residuals cancel enthalpy flows of ~1e5 W, so the
            // round-off eps |f| / h must stay below the 1e-6 tolerance (truncation ~ (h/x)^2).
            let hstep = 1e-4 * x[c].abs().max(1e-2);
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[c] += hstep;
            xm[c] -= hstep;
            let (fp, fm) = (s.rhs.compiled.value(&xp), s.rhs.compiled.value(&xm));
            for r in 0..12 {
                let fd = (fp[r] - fm[r]) / (2.0 * hstep);
                let tol = 1e-6 * j[r][c].abs().max(1.0);
                assert!(
                    (fd - j[r][c]).abs() <= tol,
                    "d f{r}/d x{c}: ad {} fd {fd}",
                    j[r][c]
                );
                worst = worst.max((fd - j[r][c]).abs() / j[r][c].abs().max(1.0));
            }
        }
    }
    println!("largest scaled AD-FD difference: {worst:.3e}");
}
