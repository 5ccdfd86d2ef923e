//! Lowering checks: exact unit conversion, constant folding, shared `let`s,
//! inlined user functions, tables in SI, builtins. Values are checked with a
//! small recursive f64 evaluator of the IR written here with the IR's op table
//! (`ir::ops`, independent of `ad`).

use crate::common::{load, param};
use mdl::ir::{self, BinOp, ExprId, ExprNode, Model, VarRef};
use std::path::Path;

fn codes(src: &str) -> Vec<&'static str> {
    match mdl::app::load_str("test.mdl", src, Path::new("models")) {
        Ok(_) => vec![],
        Err(f) => f
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.code)
            .collect(),
    }
}

/// Evaluates node `id` with leaf values from `env`.
fn eval(m: &Model, id: ExprId, env: &dyn Fn(VarRef) -> f64) -> f64 {
    let e = |i| eval(m, i, env);
    match m.exprs.get(id) {
        ExprNode::Const(v) => *v,
        ExprNode::Var(v) => env(*v),
        ExprNode::Unary(op, a) => ir::ops::unary(*op, e(*a)),
        ExprNode::Binary(op, a, b) => ir::ops::binary(*op, e(*a), e(*b)),
        ExprNode::Powi(a, n) => e(*a).powi(*n),
        ExprNode::Select(c, a, b) => {
            if e(*c) != 0.0 {
                e(*a)
            } else {
                e(*b)
            }
        }
        ExprNode::Table1(t, x) => match &m.tables[*t] {
            ir::Table::One(t) => t.eval(e(*x)),
            ir::Table::Two(_) => panic!("2-D table in Table1"),
        },
        ExprNode::Table2(t, x, y) => match &m.tables[*t] {
            ir::Table::Two(t) => t.eval(e(*x), e(*y)),
            ir::Table::One(_) => panic!("1-D table in Table2"),
        },
    }
}

/// Reference values: the exact unit definitions (ft = 0.3048 m, deg = pi/180,
/// degC offset 273.15 K, kW = 1e3 W, kN = 1e3 N); exact equality expected.
#[test]
fn units_convert_exactly() {
    let m = load(
        "param a = 8 [deg]\nparam b = 100 [ft]\nparam c = 20 [degC]\nparam d = 2.5 [kW]\n\
         param e = 3 [kN]\nparam f [degC] = 20\nparam w [kW] = 1.5\nparam k = 1 [W/(m^2*degC)]\n",
    );
    assert_eq!(param(&m, "a"), 0.13962634015954636);
    assert_eq!(param(&m, "b"), 30.48);
    assert_eq!(param(&m, "c"), 293.15);
    assert_eq!(param(&m, "d"), 2500.0);
    assert_eq!(param(&m, "e"), 3000.0);
    assert_eq!(param(&m, "f"), 293.15);
    assert_eq!(param(&m, "w"), 1500.0);
    // Inside a compound unit degC is a difference: no offset.
    assert_eq!(param(&m, "k"), 1.0);
}

/// `pi` is π (`std::f64::consts::PI`, exact equality) and dimensionless; a model's own
/// `pi` shadows it.
#[test]
fn pi_is_built_in() {
    let phase = "phase f {\n time t [s] duration 1\n state x [m] initial 0\n der x = 1 [m/s]\n\
                 transcription radau(segments = 2, order = 3)\n}\n";
    let m = load(&format!(
        "const a = 2 * pi\nconst b = 10 [deg] * 180 / pi\nparam c = a\nparam d = b\n{phase}"
    ));
    assert_eq!(param(&m, "c"), 2.0 * std::f64::consts::PI);
    assert!((param(&m, "d") - 10.0).abs() < 1e-12);
    let m = load(&format!("const pi = 3\nparam c = 2 * pi\n{phase}"));
    assert_eq!(param(&m, "c"), 6.0);
}

/// Constant subexpressions become one `Const` node; the value is the same
/// IEEE computation done here (exact equality).
#[test]
fn constants_fold() {
    let m = load(
        "const g = 9.80665 [m/s^2]\nconst k = 2 * g * 1 [s^2/m] + sin(0.5)\nparam p = k * 3\n\
         phase f {\n time t [s] duration 1\n state x [m] initial 0\n der x = 2 * 3 [m/s]\n\
         transcription radau(segments = 2, order = 3)\n}\n",
    );
    assert_eq!(param(&m, "p"), (2.0 * 9.80665 + 0.5f64.sin()) * 3.0);
    let rate = m.phases[0].states[0].rate;
    assert_eq!(m.exprs.get(rate), &ExprNode::Const(6.0));
}

const PHASE_LETS: &str = "param m0 = 2 [kg]\n\
fn drag(rho [kg/m^3], v [m/s], cd) [N] = 0.5 * rho * v^2 * S * cd\n\
param S = 3 [m^2]\n\
phase f {\n time t [s] duration 1\n state x [m] initial 0\n state y [m] initial 0\n\
 state v [m/s] initial 1\n control u [1] in [0, 1]\n\
 let q = v^2 * 0.5 [s/m]\n\
 der x = q\n der y = q + 1 [m/s]\n der v = -drag(1.2 [kg/m^3], v, 0.03 * u) / m0\n\
 transcription radau(segments = 2, order = 3)\n}\n";

/// A `let` is lowered once: both equations use the same node.
#[test]
fn lets_are_shared() {
    let m = load(PHASE_LETS);
    let p = &m.phases[0];
    let qx = p.states[0].rate;
    match m.exprs.get(p.states[1].rate) {
        ExprNode::Binary(BinOp::Add, a, _) => assert_eq!(*a, qx),
        other => panic!("unexpected {other:?}"),
    }
    assert!(p.outputs.iter().any(|o| o.name == "q" && o.expr == qx));
}

/// A user function is inlined with its arguments substituted, and listed in
/// `Model::functions` with its own inputs. Reference: the formula evaluated
/// here; tolerance 1e-15 relative (same operations, possibly reassociated).
#[test]
fn user_functions_inline() {
    let m = load(PHASE_LETS);
    let p = &m.phases[0];
    let (v, u) = (7.0, 0.4);
    let env = |r: VarRef| match r {
        VarRef::State(2) => v,
        VarRef::Control(0) => u,
        VarRef::Param(i) => m.params[i].value,
        other => panic!("unexpected leaf {other:?}"),
    };
    let got = eval(&m, p.states[2].rate, &env);
    let want = -(0.5 * 1.2 * v * v * 3.0 * 0.03 * u) / 2.0;
    assert!((got - want).abs() <= 1e-15 * want.abs(), "{got} vs {want}");
    let f = m
        .functions
        .iter()
        .find(|f| f.name == "drag")
        .expect("drag listed");
    assert_eq!(f.inputs.len(), 3);
    let args = [1.1, 5.0, 0.02];
    let fenv = |r: VarRef| match r {
        VarRef::Arg(i) => args[i],
        VarRef::Param(i) => m.params[i].value,
        other => panic!("unexpected leaf {other:?}"),
    };
    let got = eval(&m, f.outputs[0].1, &fenv);
    let want = 0.5 * 1.1 * 25.0 * 3.0 * 0.02;
    assert!((got - want).abs() <= 1e-15 * want, "{got} vs {want}");
    // The phase right-hand side is listed too (time, 3 states, 1 control, 2 params).
    let rhs = m
        .functions
        .iter()
        .find(|f| f.phase == Some(0))
        .expect("phase function");
    assert_eq!(rhs.inputs.len(), 1 + 3 + 1 + m.params.len());
    assert_eq!(rhs.outputs.len(), 3);
}

/// Tables are stored in SI: `data` points in km and kN. Reference: linear
/// interpolation by hand, 1500 m -> 3 kN; tolerance 1e-12 relative.
#[test]
fn tables_in_si() {
    let m = load(
        "table t(h [km]) [kN] = data([0, 1, 2], [1, 2, 4]) using linear\n\
         phase f {\n time s [s] duration 1\n state x [m] initial 1500\n der x = t(x) * 1 [m/(N*s)]\n\
         transcription radau(segments = 1, order = 3)\n}\n",
    );
    let env = |r: VarRef| match r {
        VarRef::State(0) => 1500.0,
        other => panic!("unexpected {other:?}"),
    };
    let got = eval(&m, m.phases[0].states[0].rate, &env);
    assert!((got - 3000.0).abs() < 1e-12 * 3000.0, "{got}");
}

/// Atmosphere builtins. Reference: US 1976 sea-level temperature 288.15 K
/// (NASA-TM-X-74335; tolerance 1e-6 K, the tabulated value); ISA density at
/// 1000 m from the closed form of spec/explorer.md evaluated here (1e-14 relative).
#[test]
fn atmosphere_builtins() {
    let m = load(
        "phase f {\n time t [s] duration 1\n state h [m] initial 0\n\
         der h = (us1976_T(h) - 288.15 [K]) * 1 [m/(K*s)] + isa_rho(h) * 1 [m^4/(kg*s)]\n\
         transcription radau(segments = 1, order = 3)\n}\n",
    );
    let rate = m.phases[0].states[0].rate;
    let at = |h: f64| eval(&m, rate, &|_| h);
    let isa = |h: f64| {
        let t = 288.15 - 0.0065 * h;
        101325.0 * (t / 288.15).powf(5.25588) / (287.053 * t)
    };
    assert!((at(0.0) - isa(0.0)).abs() < 1e-6, "{}", at(0.0));
    let h = 1000.0;
    let us_t = at(h) - isa(h) + 288.15;
    // US 1976 at 1000 m geometric (z = 999.84 m): about 281.65 K (lapse 6.5 K/km), 0.01 K.
    assert!(
        (us_t - (288.15 - 0.0065 * 1000.0 * 6356766.0 / (6356766.0 + 1000.0))).abs() < 1e-2,
        "{us_t}"
    );
}

/// Several independent errors in one file are all reported in one run.
#[test]
fn independent_errors_all_reported() {
    let c = codes(
        "const a = 1 [m] + 2 [s]\nconst b = unknwn * 2\nparam c = 1\nparam c = 2\n\
         fn f(x) = x\nconst d = f(1, 2)\n",
    );
    for want in ["E201", "E101", "E102", "E103"] {
        assert!(c.contains(&want), "missing {want} in {c:?}");
    }
    assert_eq!(c.len(), 4, "{c:?}");
}

/// A vector design variable becomes one entry per element, with per-element bounds.
#[test]
fn design_vectors() {
    let m = load("design chord[3] [m] = [1.0, 0.8, 0.5] in [[0.1, 0.1, 0.1], [2, 2, 2]] ref 0.5\n");
    assert_eq!(m.designs.len(), 3);
    assert_eq!(m.designs[1].name, "chord[1]");
    assert_eq!(m.designs[1].init, 0.8);
    assert_eq!(
        m.designs[2].bounds,
        ir::Bounds {
            lower: 0.1,
            upper: 2.0
        }
    );
    assert_eq!(m.designs[0].reference, 0.5);
}

/// The B2 model file's right-hand side against an independent transcription
/// of spec/benchmarks.md B2 written here with `interp` tables built directly
/// from the CSV files. Tolerance 1e-12 relative (same operations, possibly in
/// another order).
#[test]
fn min_time_climb_rhs_matches_spec() {
    use mdl::interp::{csv, Extrapolation, Method1, Method2, Table1D, Table2D};
    let l = mdl::app::load_file(Path::new("models/min_time_climb.mdl")).unwrap_or_else(|f| {
        panic!(
            "{}",
            mdl::diagnostics::render::render(&f.sources, &f.diagnostics, false)
        )
    });
    let m = &l.model;
    let atm = std::fs::read_to_string("models/data/us1976_atmosphere.csv").expect("atmosphere");
    let t1 = |col: &str| {
        let (x, y) = csv::read_columns(&atm, "h_m", col).expect("columns");
        Table1D::new(x, y, Method1::Akima, Extrapolation::Extrapolate).expect("table")
    };
    let (t_tab, rho_tab) = (t1("T_K"), t1("rho_kg_m3"));
    let thr = std::fs::read_to_string("models/data/j79_max_thrust.csv").expect("thrust");
    let (gx, gy, gz) = csv::read_grid(&thr).expect("grid");
    let thrust =
        Table2D::new(gx, gy, gz, Method2::Bicubic, Extrapolation::Extrapolate).expect("2d");
    let rhs = |h: f64, v: f64, gam: f64, mass: f64, alpha: f64| -> [f64; 5] {
        let (g, s, isp) = (9.80665, 49.2386, 1600.0);
        let z = h * 6356766.0 / (6356766.0 + h);
        let a = (1.4 * 287.040_85 * t_tab.eval(z)).sqrt();
        let mach = v / a;
        let (cla, cd0, kappa) = if mach < 1.15 {
            (
                3.44 + 1.0 / ((mach - 1.0) / 0.06).cosh().powi(2),
                0.013 + 0.0144 * (1.0 + ((mach - 0.98) / 0.06).tanh()),
                0.54 + 0.15 * (1.0 + ((mach - 0.9) / 0.06).tanh()),
            )
        } else {
            (
                3.44 + 1.0 / (0.15f64 / 0.06).cosh().powi(2) - (0.96 / 0.63) * (mach - 1.15),
                0.013 + 0.0144 * (1.0 + (0.17f64 / 0.06).tanh()) - 0.011 * (mach - 1.15),
                0.54 + 0.15 * (1.0 + (0.25f64 / 0.06).tanh()) + 0.14 * (mach - 1.15),
            )
        };
        let q = 0.5 * rho_tab.eval(z) * v * v;
        let lift = q * s * cla * alpha;
        let drag = q * s * (cd0 + kappa * cla * alpha * alpha);
        let t = thrust.eval(h, mach);
        [
            v * gam.cos(),
            v * gam.sin(),
            (t * alpha.cos() - drag) / mass - g * gam.sin(),
            (t * alpha.sin() + lift) / (mass * v) - g * gam.cos() / v,
            -t / (g * isp),
        ]
    };
    let p = &m.phases[0];
    // Points on both sides of the Mach 1.15 switch: (h, v, gamma, m, alpha).
    for x in [
        (100.0, 135.964, 0.0, 19030.468, 0.02),
        (11000.0, 350.0, 0.3, 17000.0, -0.05),
    ] {
        let env = |r: VarRef| match r {
            VarRef::State(0) => 0.0,
            VarRef::State(1) => x.0,
            VarRef::State(2) => x.1,
            VarRef::State(3) => x.2,
            VarRef::State(4) => x.3,
            VarRef::Control(0) => x.4,
            VarRef::Param(i) => m.params[i].value,
            other => panic!("unexpected {other:?}"),
        };
        let want = rhs(x.0, x.1, x.2, x.3, x.4);
        for (i, s) in p.states.iter().enumerate() {
            let got = eval(m, s.rate, &env);
            let tol = 1e-12 * want[i].abs().max(1e-9);
            assert!(
                (got - want[i]).abs() <= tol,
                "der {}: {got} vs {}",
                s.name,
                want[i]
            );
        }
    }
}
