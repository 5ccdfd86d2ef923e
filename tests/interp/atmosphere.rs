//! Atmospheres: sea-level values, the US 1976 tables against their data and against the
//! standard's closed-form layer equations, and derivatives against central differences.

use mdl::interp::{
    geopotential, isa_a, isa_p, isa_rho, isa_t, read_columns, us1976, us1976_a, us1976_mu,
    us1976_p, us1976_rho, us1976_t, R0, US1976_CSV,
};
use num_dual::{first_derivative, second_derivative, Dual64};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Geometric altitude of geopotential altitude `z` (inverse of z = h R0 / (R0 + h)).
fn geometric(z: f64) -> f64 {
    z * R0 / (R0 - z)
}

/// US 1976 closed-form (NASA-TM-X-74335 eqs. 23, 33a, 33b) for the first two layers,
/// geopotential altitude z in m: an independent reference for the tabulated values.
fn us1976_closed_form(z: f64) -> (f64, f64) {
    let g0m0_r = 9.80665 * 0.0289644 / 8.31432; // g0 M0 / R*, K/m
    if z <= 11000.0 {
        let t = 288.15 - 0.0065 * z;
        (t, 101325.0 * (t / 288.15).powf(g0m0_r / 0.0065))
    } else {
        let p11 = 101325.0 * (216.65_f64 / 288.15).powf(g0m0_r / 0.0065);
        (216.65, p11 * (-g0m0_r * (z - 11000.0) / 216.65).exp())
    }
}

/// Sea level: T 288.15 K, p 101325 Pa, rho 1.225 kg/m^3, a 340.294 m/s (US 1976 Table I),
/// for both the tables and the ISA formulas; tolerance 1e-3 relative (the table's sea-level
/// pressure is 101324.66 Pa).
#[test]
fn sea_level_values() {
    for (t, p, rho, a) in [
        (
            us1976_t(0.0_f64),
            us1976_p(0.0_f64),
            us1976_rho(0.0_f64),
            us1976_a(0.0_f64),
        ),
        (
            isa_t(0.0_f64),
            isa_p(0.0_f64),
            isa_rho(0.0_f64),
            isa_a(0.0_f64),
        ),
    ] {
        assert!(rel(t, 288.15) < 1e-3 && rel(p, 101325.0) < 1e-3, "{t} {p}");
        assert!(
            rel(rho, 1.225) < 1e-3 && rel(a, 340.294) < 1e-3,
            "{rho} {a}"
        );
    }
}

/// At the tabulated (geopotential) altitudes the tables return the file's values, directly
/// and through `us1976_*` at the corresponding geometric altitude; tolerance 1e-12 relative
/// (the last point is evaluated through its segment's polynomial; the geometric round trip
/// adds rounding).
#[test]
fn us1976_reproduces_the_table() {
    let atm = us1976();
    for (col, table, f) in [
        ("T_K", &atm.temperature, us1976_t::<f64> as fn(f64) -> f64),
        ("p_Pa", &atm.pressure, us1976_p::<f64>),
        ("rho_kg_m3", &atm.density, us1976_rho::<f64>),
        ("a_m_s", &atm.speed_of_sound, us1976_a::<f64>),
        ("mu_Pa_s", &atm.viscosity, us1976_mu::<f64>),
    ] {
        let (h, v) = read_columns(US1976_CSV, "h_m", col).unwrap();
        for (z, want) in h.iter().zip(&v) {
            assert!(rel(table.eval(*z), *want) < 1e-12, "{col} at {z}");
            assert!(
                rel(f(geometric(*z)), *want) < 1e-9,
                "{col} at geometric({z})"
            );
        }
    }
}

/// The tropopause, 11 km geopotential: 216.65 K (US 1976). Tolerance 1e-3 relative.
/// Between table points, the Akima tables agree with the standard's closed-form layer
/// equations (troposphere and lower stratosphere, midpoints of the 304.8 m spacing, up to
/// 19.7 km); measured worst errors are printed. Tolerances: p 1e-4 relative (cubic
/// interpolation of an exponential on 304.8 m steps; measured 1.0e-5); T 2e-6 relative away
/// from the tropopause (Akima reproduces the linear layers, but the file's temperatures
/// themselves differ from the formula by up to 1.15e-6 relative, about 0.00025 K, from
/// rounding in the imperial source tabulation; measured 9.5e-7 at the midpoints), and
/// 1e-3 within 1 km of it, where the tabulated corner at 11 km falls between nodes and the
/// cubic undershoots it (measured 7.3e-4, i.e. 0.16 K).
#[test]
fn us1976_matches_the_layer_equations() {
    let t11 = us1976_t(geometric(11000.0));
    println!("US 1976 T at 11 km geopotential: {t11} K");
    assert!(rel(t11, 216.65) < 1e-3);
    let (mut et, mut et_corner, mut ep) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..65 {
        let z = 152.4 + 304.8 * k as f64;
        let (t, p) = us1976_closed_form(z);
        let e = rel(us1976().temperature.eval(z), t);
        if (z - 11000.0).abs() < 1000.0 {
            et_corner = et_corner.max(e);
        } else {
            et = et.max(e);
        }
        ep = ep.max(rel(us1976().pressure.eval(z), p));
    }
    println!(
        "worst relative error vs closed form: T {et:.2e} (near 11 km {et_corner:.2e}), p {ep:.2e}"
    );
    assert!(et < 2e-6 && et_corner < 1e-3 && ep < 1e-4);
}

/// 5 km geometric altitude against US 1976 Table I (published to 5-6 digits: T 255.676 K,
/// p 5.4048e4 Pa, rho 7.3643e-1 kg/m^3): the ISA formulas at the geopotential altitude and the
/// US 1976 tables through `us1976_*`. Tolerance 1e-4 relative (the published rounding),
/// except 2e-4 for the tabulated density: the file's densities are uniformly about 1.2e-4
/// above p / (R T) with R = 287.05287 J/(kg K) (1.225143 at sea level against the published
/// 1.2250), a property of the data file, measured here as 1.2e-4.
#[test]
fn five_km_against_us1976_table_one() {
    let z = geopotential(5000.0_f64);
    for (t, p, rho, rho_tol) in [
        (isa_t(z), isa_p(z), isa_rho(z), 1e-4),
        (
            us1976_t(5000.0_f64),
            us1976_p(5000.0_f64),
            us1976_rho(5000.0_f64),
            2e-4,
        ),
    ] {
        assert!(rel(t, 255.676) < 1e-4, "{t}");
        assert!(rel(p, 54048.0) < 1e-4, "{p}");
        assert!(rel(rho, 0.73643) < rho_tol, "{rho}");
    }
}

/// d/dh and d2/dh2 of every helper against central differences (h = 1e-2 m for the first,
/// of Dual64 slopes for the second); tolerance 1e-6 relative. Also checks geopotential's
/// derivative dz/dh = (R0 / (R0 + h))^2 (analytic), 1e-12 relative.
#[test]
fn derivatives_match_central_differences() {
    let step = 1e-2;
    type Pair = (&'static str, fn(Dual64) -> Dual64, fn(f64) -> f64);
    let funcs: [Pair; 8] = [
        ("us T", us1976_t, us1976_t),
        ("us p", us1976_p, us1976_p),
        ("us rho", us1976_rho, us1976_rho),
        ("us a", us1976_a, us1976_a),
        ("isa T", isa_t, isa_t),
        ("isa p", isa_p, isa_p),
        ("isa rho", isa_rho, isa_rho),
        ("isa a", isa_a, isa_a),
    ];
    for h in [-1000.0, 123.4, 4321.0, 8000.7, 10500.0] {
        for (name, fd, f) in funcs {
            let d = fd(Dual64::new(h, 1.0)).eps;
            let c = (f(h + step) - f(h - step)) / (2.0 * step);
            assert!(
                (d - c).abs() <= 1e-6 * d.abs().max(1e-12),
                "{name} at {h}: {d} vs {c}"
            );
        }
        let (_, _, d2) = second_derivative(isa_rho, h);
        let c2 = (first_derivative(isa_rho, h + step).1 - first_derivative(isa_rho, h - step).1)
            / (2.0 * step);
        assert!(rel(d2, c2) < 1e-6, "isa rho'' at {h}");
        let (_, _, d2) = second_derivative(us1976_rho, h);
        let c2 = (first_derivative(us1976_rho, h + step).1
            - first_derivative(us1976_rho, h - step).1)
            / (2.0 * step);
        assert!(rel(d2, c2) < 1e-6, "us rho'' at {h}: {d2} vs {c2}");
        let dz = first_derivative(geopotential, h).1;
        assert!(rel(dz, (R0 / (R0 + h)).powi(2)) < 1e-12);
    }
}
