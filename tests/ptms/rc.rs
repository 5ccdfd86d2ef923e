//! Thermal RC networks assembled from PTMS graphs against closed-form solutions.
//!
//! References: the linear ODE `θ' = A θ + b` written out by hand from the network (and, for
//! the algebraic vertex, reduced by hand by eliminating its temperature, the
//! conductance-weighted mean of its neighbours), solved in closed form by the
//! eigen-decomposition of the 2×2 matrix `A`. The assembled equations are integrated with a
//! classical RK4 loop (step 0.05 s over 300 s, global error far below the tolerance) and,
//! for the DAE, also with `mdl::sim::rk45` at rtol = atol = 1e-12.
//! Tolerance: 1e-8 K on the temperatures.

use crate::closed_form;
use mdl::ad::compile_exprs;
use mdl::ir::{ExprArena, Table, VarRef};
use mdl::ptms::{assemble, Domain, EnergyBook, PtmsGraph};

fn rk4(f: &dyn Fn(&[f64; 2]) -> [f64; 2], x0: [f64; 2], dt: f64, steps: usize) -> [f64; 2] {
    let mut x = x0;
    let add = |x: &[f64; 2], k: &[f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
    for _ in 0..steps {
        let k1 = f(&x);
        let k2 = f(&add(&x, &k1, 0.5 * dt));
        let k3 = f(&add(&x, &k2, 0.5 * dt));
        let k4 = f(&add(&x, &k3, dt));
        for i in 0..2 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    x
}

const TOL: f64 = 1e-8;

#[test]
fn two_node_rc_network_matches_closed_form() {
    // C1 θ1' = Q − G12 (θ1 − θ2) − G1a (θ1 − θa),  C2 θ2' = G12 (θ1 − θ2).
    let (c1, c2, g12, g1a, ta, q) = (1000.0, 2000.0, 10.0, 5.0, 290.0, 150.0);
    let mut ar = ExprArena::new();
    let mut g = PtmsGraph::new();
    let (x1, x2) = (ar.var(VarRef::State(0)), ar.var(VarRef::State(1)));
    let (cc1, cc2) = (ar.constant(c1), ar.constant(c2));
    g.add_vertex(&ar, "n1", Domain::Temperature, cc1, x1)
        .unwrap();
    g.add_vertex(&ar, "n2", Domain::Temperature, cc2, x2)
        .unwrap();
    let amb = ar.constant(ta);
    g.add_external(&mut ar, "ambient", Domain::Temperature, amb)
        .unwrap();
    let (k12, k1a, qq) = (ar.constant(g12), ar.constant(g1a), ar.constant(q));
    g.add_conductance(&mut ar, "g12", "n1", "n2", k12).unwrap();
    g.add_conductance(&mut ar, "g1a", "n1", "ambient", k1a)
        .unwrap();
    g.add_source("heater", "n1", qq).unwrap();
    assert!(g.warnings().is_empty());
    let asm = assemble(&g, &mut ar);
    assert_eq!(asm.rates.len(), 2);
    assert!(asm.residuals.is_empty());
    let outs: Vec<_> = asm.rates.iter().map(|(_, e)| *e).collect();
    let inputs = [VarRef::State(0), VarRef::State(1)];
    let tape = compile_exprs(&ar, &[], &outs, Some(&inputs)).unwrap();
    let f = |x: &[f64; 2]| {
        let y = tape.compiled.value(x);
        [y[0], y[1]]
    };
    let a = [[-(g12 + g1a) / c1, g12 / c1], [g12 / c2, -g12 / c2]];
    let b = [(g1a * ta + q) / c1, 0.0];
    let x0 = [350.0, 300.0];
    let (dt, steps) = (0.05, 6000);
    let got = rk4(&f, x0, dt, steps);
    let want = closed_form(a, b, x0, dt * steps as f64);
    for i in 0..2 {
        assert!(
            (got[i] - want[i]).abs() < TOL,
            "θ{}: {} vs {}",
            i + 1,
            got[i],
            want[i]
        );
    }
    // Energy bookkeeping on the way (reference: the power balance; 1e-12 relative).
    let book = EnergyBook::new(&g, &asm, &mut ar, &[]).unwrap();
    let bal = book.evaluate(&|v| match v {
        VarRef::State(0) => got[0],
        _ => got[1],
    });
    assert!(bal.relative() < 1e-12, "{bal:?}");
    assert!((bal.sources - q).abs() < 1e-12);
}

#[test]
fn algebraic_vertex_is_conductance_weighted_mean() {
    // n1 —G1— m —G2— n2, m —Ga— ambient; m has capacitance 0.
    let (c1, c2, g1, g2, ga, ta) = (800.0, 1500.0, 6.0, 9.0, 3.0, 280.0);
    let s = g1 + g2 + ga;
    let mut ar = ExprArena::new();
    let mut g = PtmsGraph::new();
    let (x1, x2, xm) = (
        ar.var(VarRef::State(0)),
        ar.var(VarRef::State(1)),
        ar.var(VarRef::Algebraic(0)),
    );
    let (cc1, cc2, zero) = (ar.constant(c1), ar.constant(c2), ar.constant(0.0));
    g.add_vertex(&ar, "n1", Domain::Temperature, cc1, x1)
        .unwrap();
    g.add_vertex(&ar, "mid", Domain::Temperature, zero, xm)
        .unwrap();
    g.add_vertex(&ar, "n2", Domain::Temperature, cc2, x2)
        .unwrap();
    let amb = ar.constant(ta);
    g.add_external(&mut ar, "ambient", Domain::Temperature, amb)
        .unwrap();
    let (k1, k2, ka) = (ar.constant(g1), ar.constant(g2), ar.constant(ga));
    g.add_conductance(&mut ar, "g1", "n1", "mid", k1).unwrap();
    g.add_conductance(&mut ar, "g2", "mid", "n2", k2).unwrap();
    g.add_conductance(&mut ar, "ga", "mid", "ambient", ka)
        .unwrap();
    let asm = assemble(&g, &mut ar);
    assert_eq!(asm.rates.len(), 2);
    assert_eq!(
        asm.residuals.len(),
        1,
        "capacitance 0 makes `mid` algebraic"
    );
    let inputs = [VarRef::State(0), VarRef::State(1), VarRef::Algebraic(0)];
    let rates = compile_exprs(&ar, &[], &[asm.rates[0].1, asm.rates[1].1], Some(&inputs)).unwrap();
    let res = compile_exprs(&ar, &[], &[asm.residuals[0].1], Some(&inputs)).unwrap();
    // Newton on the residual with the AD Jacobian (linear: converges in one step).
    let solve_mid = |x: &[f64; 2]| {
        let mut z = [x[0], x[1], 0.5 * (x[0] + x[1])];
        for _ in 0..5 {
            let r = res.compiled.value(&z)[0];
            let j = res.compiled.jacobian_dense(&z)[0][2];
            z[2] -= r / j;
            if r.abs() < 1e-12 {
                break;
            }
        }
        z
    };
    let f = |x: &[f64; 2]| {
        let y = rates.compiled.value(&solve_mid(x));
        [y[0], y[1]]
    };
    // Reduced by hand: θm = (G1 θ1 + G2 θ2 + Ga θa)/S.
    let a = [
        [-g1 / c1 * (1.0 - g1 / s), g1 * g2 / (s * c1)],
        [g1 * g2 / (s * c2), -g2 / c2 * (1.0 - g2 / s)],
    ];
    let b = [g1 * ga * ta / (s * c1), g2 * ga * ta / (s * c2)];
    let x0 = [360.0, 310.0];
    let (dt, steps) = (0.05, 6000);
    let got = rk4(&f, x0, dt, steps);
    let want = closed_form(a, b, x0, dt * steps as f64);
    for i in 0..2 {
        assert!(
            (got[i] - want[i]).abs() < TOL,
            "θ{}: {} vs {}",
            i + 1,
            got[i],
            want[i]
        );
    }
    // The same DAE through `mdl::sim` (Dormand–Prince 5(4), the closure solving the
    // algebraic vertex as the sim module documents for DAEs), at tight tolerances.
    let opts = mdl::sim::SimOptions {
        rtol: 1e-12,
        atol: 1e-12,
        ..Default::default()
    };
    let t_end = dt * steps as f64;
    let res = mdl::sim::rk45::integrate(
        |_t, x, dx| {
            let y = f(&[x[0], x[1]]);
            dx.copy_from_slice(&y);
        },
        0.0,
        &x0,
        &[t_end],
        &opts,
    )
    .unwrap();
    for i in 0..2 {
        let xi = res.x[0][i];
        assert!(
            (xi - want[i]).abs() < TOL,
            "sim θ{}: {} vs {}",
            i + 1,
            xi,
            want[i]
        );
    }
    let z = solve_mid(&got);
    let mean = (g1 * got[0] + g2 * got[1] + ga * ta) / s;
    assert!(
        (z[2] - mean).abs() < 1e-10,
        "θm = {} vs weighted mean {}",
        z[2],
        mean
    );
}

#[test]
fn rc_energy_balance_flags_a_wrong_assembly() {
    // Negative control: the check must fail if an assembled rate is wrong (sign flipped).
    let mut ar = ExprArena::new();
    let mut g = PtmsGraph::new();
    let (x1, x2) = (ar.var(VarRef::State(0)), ar.var(VarRef::State(1)));
    let (c, k) = (ar.constant(500.0), ar.constant(4.0));
    g.add_vertex(&ar, "a", Domain::Temperature, c, x1).unwrap();
    g.add_vertex(&ar, "b", Domain::Temperature, c, x2).unwrap();
    g.add_conductance(&mut ar, "ab", "a", "b", k).unwrap();
    let mut asm = assemble(&g, &mut ar);
    let tables: [Table; 0] = [];
    let good = EnergyBook::new(&g, &asm, &mut ar, &tables).unwrap();
    let val = |v: VarRef| if v == VarRef::State(0) { 330.0 } else { 300.0 };
    assert!(good.evaluate(&val).relative() < 1e-14);
    let flipped = ar.unary(mdl::ir::UnOp::Neg, asm.rates[0].1);
    asm.rates[0].1 = flipped;
    let bad = EnergyBook::new(&g, &asm, &mut ar, &tables).unwrap();
    let bal = bad.evaluate(&val);
    // `a` loses 4 W/K · 30 K = 120 W; with its rate negated the stored sum is +120 + 120 W
    // while nothing enters the system: imbalance 240 W.
    assert!((bal.imbalance - 240.0).abs() < 1e-9, "{bal:?}");
}
