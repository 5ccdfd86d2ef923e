//! The right-hand side of benchmark B2 (Bryson's minimum time to climb,
//! the B2 of the benchmark specification), twice: built with the [`Graph`]
//! builder, and written by hand as one generic Rust function. Inputs
//! `(h, v, gamma, m, alpha)`, outputs `(r', h', v', gamma', m')`.
//! Atmosphere: US 1976 temperature and density, Akima in geopotential
//! altitude, `a = sqrt(1.4 · 287.053 · T)`; thrust: the J79 table as a
//! tensor-product natural cubic spline (`Method2::Bicubic`, extrapolated).
#![allow(dead_code)]

use mdl::ad::{AdScalar, Graph, NodeId, Tape};
use mdl::interp::{read_grid, us1976, Extrapolation, Method2, Table1D, Table2D, R0};
use mdl::ir::{BinOp, UnOp};
use std::sync::Arc;

pub const S: f64 = 49.2386;
pub const ISP: f64 = 1600.0;
pub const THROTTLE: f64 = 1.0;
pub const G: f64 = 9.80665;

const J79: &str = include_str!("../../../models/data/j79_max_thrust.csv");

/// The tables of B2: temperature and density (US 1976) and J79 maximum thrust.
#[derive(Clone)]
pub struct Tables {
    pub temperature: Arc<Table1D>,
    pub density: Arc<Table1D>,
    pub thrust: Arc<Table2D>,
}

impl Tables {
    pub fn load() -> Tables {
        let atm = us1976();
        let (h, mach, z) = read_grid(J79).expect("J79 table parses");
        let thrust = Table2D::new(h, mach, z, Method2::Bicubic, Extrapolation::Extrapolate)
            .expect("J79 table is valid");
        Tables {
            temperature: Arc::new(atm.temperature.clone()),
            density: Arc::new(atm.density.clone()),
            thrust: Arc::new(thrust),
        }
    }
}

/// The hand-written right-hand side, generic over the number type.
#[inline]
pub fn rhs<D: AdScalar>(t: &Tables, h: D, v: D, gamma: D, m: D, alpha: D) -> [D; 5] {
    let z = h * R0 / (h + R0);
    let temp = t.temperature.eval(z);
    let rho = t.density.eval(z);
    let a = (temp * (1.4 * 287.053)).sqrt();
    let mach = v / a;
    let (cla, cd0, kappa) = if mach.re() < 1.15 {
        let c = ((mach - 1.0) / 0.06).cosh();
        (
            (c * c).recip() + 3.44,
            (((mach - 0.98) / 0.06).tanh() + 1.0) * 0.0144 + 0.013,
            (((mach - 0.9) / 0.06).tanh() + 1.0) * 0.15 + 0.54,
        )
    } else {
        let d = mach - 1.15;
        let c = (0.15f64 / 0.06).cosh();
        (
            -d * (0.96 / 0.63) + (3.44 + 1.0 / (c * c)),
            -d * 0.011 + (0.013 + 0.0144 * (1.0 + (0.17f64 / 0.06).tanh())),
            d * 0.14 + (0.54 + 0.15 * (1.0 + (0.25f64 / 0.06).tanh())),
        )
    };
    let cl = cla * alpha;
    let cd = cd0 + kappa * cla * alpha * alpha;
    let qs = rho * v * v * (0.5 * S);
    let lift = qs * cl;
    let drag = qs * cd;
    let thrust = t.thrust.eval(h, mach) * THROTTLE;
    let (sa, ca) = alpha.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    [
        v * cg,
        v * sg,
        (thrust * ca - drag) / m - sg * G,
        (thrust * sa + lift) / (m * v) - cg * G / v,
        thrust * (-1.0 / (G * ISP)),
    ]
}

/// The same right-hand side built with the graph builder; returns the tape.
pub fn build_tape(t: &Tables) -> Tape {
    let mut g = Graph::new();
    let [h, v, gamma, m, alpha] = [0, 1, 2, 3, 4].map(|i| g.input(i));
    let k = |g: &mut Graph, c: f64| g.constant(c);
    let r0 = k(&mut g, R0);
    let hr = g.mul(h, r0);
    let hp = g.add(h, r0);
    let z = g.div(hr, hp);
    let temp = g.table1(t.temperature.clone(), z);
    let rho = g.table1(t.density.clone(), z);
    let gas = k(&mut g, 1.4 * 287.053);
    let tg = g.mul(temp, gas);
    let a = g.unary(UnOp::Sqrt, tg);
    let mach = g.div(v, a);
    // Subsonic branch.
    let c006 = k(&mut g, 0.06);
    let one = k(&mut g, 1.0);
    let scaled = |g: &mut Graph, shift: f64| {
        let s = g.constant(shift);
        let d = g.sub(mach, s);
        g.div(d, c006)
    };
    let u = scaled(&mut g, 1.0);
    let c = g.unary(UnOp::Cosh, u);
    let c2 = g.powi(c, 2);
    let inv = g.div(one, c2);
    let c344 = k(&mut g, 3.44);
    let cla_sub = g.add(inv, c344);
    let u = scaled(&mut g, 0.98);
    let th = g.unary(UnOp::Tanh, u);
    let th1 = g.add(th, one);
    let c0144 = k(&mut g, 0.0144);
    let c013 = k(&mut g, 0.013);
    let p = g.mul(th1, c0144);
    let cd0_sub = g.add(p, c013);
    let u = scaled(&mut g, 0.9);
    let th = g.unary(UnOp::Tanh, u);
    let th1 = g.add(th, one);
    let c015 = k(&mut g, 0.15);
    let c054 = k(&mut g, 0.54);
    let p = g.mul(th1, c015);
    let kappa_sub = g.add(p, c054);
    // Supersonic branch.
    let c115 = k(&mut g, 1.15);
    let d = g.sub(mach, c115);
    let cc = (0.15f64 / 0.06).cosh();
    let e1 = k(&mut g, -(0.96 / 0.63));
    let e2 = k(&mut g, 3.44 + 1.0 / (cc * cc));
    let p = g.mul(d, e1);
    let cla_sup = g.add(p, e2);
    let e1 = k(&mut g, -0.011);
    let e2 = k(&mut g, 0.013 + 0.0144 * (1.0 + (0.17f64 / 0.06).tanh()));
    let p = g.mul(d, e1);
    let cd0_sup = g.add(p, e2);
    let e1 = k(&mut g, 0.14);
    let e2 = k(&mut g, 0.54 + 0.15 * (1.0 + (0.25f64 / 0.06).tanh()));
    let p = g.mul(d, e1);
    let kappa_sup = g.add(p, e2);
    let sub = g.binary(BinOp::Lt, mach, c115);
    let cla = g.select(sub, cla_sub, cla_sup);
    let cd0 = g.select(sub, cd0_sub, cd0_sup);
    let kappa = g.select(sub, kappa_sub, kappa_sup);
    // Forces.
    let cl = g.mul(cla, alpha);
    let kc = g.mul(kappa, cla);
    let kca = g.mul(kc, alpha);
    let kcaa = g.mul(kca, alpha);
    let cd = g.add(cd0, kcaa);
    let rv = g.mul(rho, v);
    let rvv = g.mul(rv, v);
    let hs = k(&mut g, 0.5 * S);
    let qs = g.mul(rvv, hs);
    let lift = g.mul(qs, cl);
    let drag = g.mul(qs, cd);
    let tmax = g.table2(t.thrust.clone(), h, mach);
    let thr = k(&mut g, THROTTLE);
    let thrust = g.mul(tmax, thr);
    let sa = g.unary(UnOp::Sin, alpha);
    let ca = g.unary(UnOp::Cos, alpha);
    let sg = g.unary(UnOp::Sin, gamma);
    let cg = g.unary(UnOp::Cos, gamma);
    let gc = k(&mut g, G);
    // Equations of motion.
    let r_dot = g.mul(v, cg);
    let h_dot = g.mul(v, sg);
    let tca = g.mul(thrust, ca);
    let num = g.sub(tca, drag);
    let acc = g.div(num, m);
    let gsg = g.mul(sg, gc);
    let v_dot = g.sub(acc, gsg);
    let tsa = g.mul(thrust, sa);
    let num = g.add(tsa, lift);
    let mv = g.mul(m, v);
    let t1 = g.div(num, mv);
    let gcg = g.mul(cg, gc);
    let t2 = g.div(gcg, v);
    let gamma_dot = g.sub(t1, t2);
    let mf = k(&mut g, -1.0 / (G * ISP));
    let m_dot = g.mul(thrust, mf);
    let outs: [NodeId; 5] = [r_dot, h_dot, v_dot, gamma_dot, m_dot];
    Tape::compile(&g, 5, &outs)
}

/// `n` collocation-like nodes along a climb, in the batched layout
/// `x[i * n + k]`: h from 100 m to 20 km, v from 135 to 600 m/s (Mach 0.4
/// to about 2, both aerodynamic branches), and varied gamma, m, alpha.
pub fn nodes(n: usize) -> Vec<f64> {
    let mut x = vec![0.0; 5 * n];
    for k in 0..n {
        let s = (k as f64 + 0.5) / n as f64;
        x[k] = 100.0 + 19900.0 * s;
        x[n + k] = 135.0 + 465.0 * (s * 2.3).sin().abs().max(s);
        x[2 * n + k] = 0.6 * (7.0 * s).sin();
        x[3 * n + k] = 19030.0 - 3000.0 * s;
        x[4 * n + k] = 0.12 * (11.0 * s).cos();
    }
    x
}
