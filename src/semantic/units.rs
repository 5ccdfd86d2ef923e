//! Physical dimensions and units.
//!
//! A [`Dim`] is a vector of integer exponents of the seven SI base dimensions
//! (length, mass, time, current, temperature, amount, luminous intensity);
//! plane angles are dimensionless (`rad`, `deg` only scale). A [`Unit`] is a
//! dimension, a scale to SI and an offset (non-zero only for the absolute
//! temperatures `degC` and `degF`): `si = value * scale + offset`.
//!
//! Conversion factors are the exact definitions: the international foot and
//! pound (1959: ft = 0.3048 m, lb = 0.45359237 kg), lbf = lb · g_n with
//! g_n = 9.80665 m/s² (CGPM 1901), hp = 550 ft·lbf/s (mechanical horsepower),
//! nmi = 1852 m, degF = 5/9 K with the absolute offset 459.67 · 5/9 K.

use std::fmt;

/// Names of the base dimensions, in the order of [`Dim`]'s exponents, as SI
/// base-unit symbols for display.
const BASE_SYMBOLS: [&str; 7] = ["m", "kg", "s", "A", "K", "mol", "cd"];

/// Integer exponents of (length, mass, time, current, temperature, amount,
/// luminous intensity).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim(pub [i32; 7]);

// `mul`/`div`/`powi` spell the dimension algebra out at each use.
#[allow(clippy::should_implement_trait)]
impl Dim {
    pub const NONE: Dim = Dim([0; 7]);
    pub const LENGTH: Dim = Dim([1, 0, 0, 0, 0, 0, 0]);
    pub const MASS: Dim = Dim([0, 1, 0, 0, 0, 0, 0]);
    pub const TIME: Dim = Dim([0, 0, 1, 0, 0, 0, 0]);
    pub const CURRENT: Dim = Dim([0, 0, 0, 1, 0, 0, 0]);
    pub const TEMPERATURE: Dim = Dim([0, 0, 0, 0, 1, 0, 0]);
    pub const AMOUNT: Dim = Dim([0, 0, 0, 0, 0, 1, 0]);

    pub fn is_dimensionless(&self) -> bool {
        *self == Dim::NONE
    }
    pub fn mul(self, o: Dim) -> Dim {
        let mut e = self.0;
        for (a, b) in e.iter_mut().zip(o.0) {
            *a += b;
        }
        Dim(e)
    }
    pub fn div(self, o: Dim) -> Dim {
        self.mul(o.powi(-1))
    }
    pub fn powi(self, n: i32) -> Dim {
        Dim(self.0.map(|a| a * n))
    }
    /// The square root, if every exponent is even.
    pub fn sqrt(self) -> Option<Dim> {
        if self.0.iter().all(|a| a % 2 == 0) {
            Some(Dim(self.0.map(|a| a / 2)))
        } else {
            None
        }
    }
}

/// Readable form: positive exponents as a product, negative ones after one
/// `/` (parenthesised when there are several): `m/s^2`, `kg*m^2/s^3`,
/// `W`-like units are spelled in base units (`kg*m^2/s^3`), `1` when
/// dimensionless.
impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&compose(None, *self))
    }
}

impl Dim {
    /// The base-unit form, followed by the SI derived unit of that dimension
    /// when there is a common one: `kg*m^2/s^3 (W)`. For messages.
    pub fn show(&self) -> String {
        let named = [
            ("N", "N"),
            ("Pa", "Pa"),
            ("J", "J"),
            ("W", "W"),
            ("V", "V"),
            ("ohm", "ohm"),
        ];
        for (n, label) in named {
            if Unit::named(n).is_some_and(|u| u.dim == *self) {
                return format!("{self} ({label})");
            }
        }
        self.to_string()
    }
}

/// The SI derived units a dimension may be written with in results, in the
/// order they are tried.
const DERIVED: [(&str, Dim); 7] = [
    ("N", FORCE),
    ("Pa", PRESSURE),
    ("J", ENERGY),
    ("W", POWER),
    ("V", VOLT),
    ("ohm", OHM),
    ("C", CHARGE),
];

impl Dim {
    /// The SI unit of this dimension as results write it: an SI derived unit
    /// when the dimension is one (`N`, `Pa`, `J`, `W`, `V`, `ohm`, `C`); for a
    /// dimension with a mass, or a length squared, over a time squared or
    /// more, a derived unit with what remains when that is shorter
    /// (`W/m^2`, `J/(kg*K)`, `W/(m^2*K)`); otherwise base units (`m/s^2`,
    /// `kg/m^3`); `1` when dimensionless.
    pub fn si_text(&self) -> String {
        if self.is_dimensionless() {
            return "1".into();
        }
        if let Some((n, _)) = DERIVED.iter().find(|(_, d)| d == self) {
            return (*n).into();
        }
        // Length of a written form: the exponents, a time exponent counted
        // twice (`W/m^2` before `N/(m*s)`).
        let cost = |d: &Dim| d.0.iter().map(|e| e.abs()).sum::<i32>() + d.0[2].abs();
        let e = self.0;
        if e[2] <= -2 && (e[1] != 0 || e[0] >= 2) {
            let best = DERIVED[..6]
                .iter()
                .map(|(n, d)| (n, self.div(*d)))
                .min_by_key(|(_, r)| cost(r));
            if let Some((n, r)) = best {
                if cost(&r) < cost(self) {
                    return compose(Some(n), r);
                }
            }
        }
        self.to_string()
    }
}

/// `lead` (a named unit) times the base units of `rest`: `W/(m^2*K)`.
fn compose(lead: Option<&str>, rest: Dim) -> String {
    // Conventional order: kg before m reads like `kg*m^2/s^3`.
    const ORDER: [usize; 7] = [1, 0, 2, 3, 4, 5, 6];
    let part = |i: usize, e: i32| {
        if e == 1 {
            BASE_SYMBOLS[i].to_string()
        } else {
            format!("{}^{}", BASE_SYMBOLS[i], e)
        }
    };
    let num: Vec<String> = lead
        .map(str::to_string)
        .into_iter()
        .chain(
            ORDER
                .iter()
                .filter(|&&i| rest.0[i] > 0)
                .map(|&i| part(i, rest.0[i])),
        )
        .collect();
    let den: Vec<String> = ORDER
        .iter()
        .filter(|&&i| rest.0[i] < 0)
        .map(|&i| part(i, -rest.0[i]))
        .collect();
    let num_s = if num.is_empty() {
        "1".to_string()
    } else {
        num.join("*")
    };
    match den.len() {
        0 => num_s,
        1 => format!("{num_s}/{}", den[0]),
        _ => format!("{num_s}/({})", den.join("*")),
    }
}

/// A unit: `si = value * scale + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub dim: Dim,
    pub scale: f64,
    /// Non-zero only for a standalone absolute temperature (`degC`, `degF`).
    pub offset: f64,
}

/// Standard gravity (CGPM 1901), m/s², used by `lbf`.
const G_N: f64 = 9.80665;
const FT: f64 = 0.3048;
const LB: f64 = 0.453_592_37;
const INCH: f64 = 0.0254;
const NMI: f64 = 1852.0;
/// The International Table British thermal unit, J (NIST SP 811, B.8).
const BTU: f64 = 1_055.055_852_62;
const PI: f64 = std::f64::consts::PI;

const FORCE: Dim = Dim([1, 1, -2, 0, 0, 0, 0]);
const PRESSURE: Dim = Dim([-1, 1, -2, 0, 0, 0, 0]);
const ENERGY: Dim = Dim([2, 1, -2, 0, 0, 0, 0]);
const POWER: Dim = Dim([2, 1, -3, 0, 0, 0, 0]);
const VOLT: Dim = Dim([2, 1, -3, -1, 0, 0, 0]);
const OHM: Dim = Dim([2, 1, -3, -2, 0, 0, 0]);
const CHARGE: Dim = Dim([0, 0, 1, 1, 0, 0, 0]);
const FREQUENCY: Dim = Dim([0, 0, -1, 0, 0, 0, 0]);
const SPEED: Dim = Dim([1, 0, -1, 0, 0, 0, 0]);

/// Every named unit, in the order of the table in `docs/language.md`. Exact factors
/// from the definitions (NIST SP 811, appendix B): `ft` = 0.3048 m, `lb` = 0.453 592 37 kg,
/// `lbf` = `lb` × g_n, `slug` = `lbf`·s²/ft, `psi` = `lbf`/in², `knot` = `nmi`/h.
const UNITS: &[(&str, Unit)] = &[
    ("m", Unit::new(Dim::LENGTH, 1.0)),
    ("km", Unit::new(Dim::LENGTH, 1e3)),
    ("cm", Unit::new(Dim::LENGTH, 1e-2)),
    ("mm", Unit::new(Dim::LENGTH, 1e-3)),
    ("ft", Unit::new(Dim::LENGTH, FT)),
    ("in", Unit::new(Dim::LENGTH, INCH)),
    ("mi", Unit::new(Dim::LENGTH, 1609.344)),
    ("nmi", Unit::new(Dim::LENGTH, NMI)),
    ("s", Unit::new(Dim::TIME, 1.0)),
    ("min", Unit::new(Dim::TIME, 60.0)),
    ("h", Unit::new(Dim::TIME, 3600.0)),
    ("kg", Unit::new(Dim::MASS, 1.0)),
    ("g", Unit::new(Dim::MASS, 1e-3)),
    ("lb", Unit::new(Dim::MASS, LB)),
    ("lbm", Unit::new(Dim::MASS, LB)),
    ("slug", Unit::new(Dim::MASS, LB * G_N / FT)),
    ("N", Unit::new(FORCE, 1.0)),
    ("kN", Unit::new(FORCE, 1e3)),
    ("lbf", Unit::new(FORCE, LB * G_N)),
    ("Pa", Unit::new(PRESSURE, 1.0)),
    ("kPa", Unit::new(PRESSURE, 1e3)),
    ("bar", Unit::new(PRESSURE, 1e5)),
    ("psi", Unit::new(PRESSURE, LB * G_N / (INCH * INCH))),
    ("J", Unit::new(ENERGY, 1.0)),
    ("kJ", Unit::new(ENERGY, 1e3)),
    ("MJ", Unit::new(ENERGY, 1e6)),
    ("BTU", Unit::new(ENERGY, BTU)),
    ("W", Unit::new(POWER, 1.0)),
    ("kW", Unit::new(POWER, 1e3)),
    ("MW", Unit::new(POWER, 1e6)),
    ("hp", Unit::new(POWER, 550.0 * FT * LB * G_N)),
    ("A", Unit::new(Dim::CURRENT, 1.0)),
    ("mA", Unit::new(Dim::CURRENT, 1e-3)),
    ("V", Unit::new(VOLT, 1.0)),
    ("ohm", Unit::new(OHM, 1.0)),
    ("C", Unit::new(CHARGE, 1.0)),
    ("Ah", Unit::new(CHARGE, 3600.0)),
    ("K", Unit::new(Dim::TEMPERATURE, 1.0)),
    (
        "degC",
        Unit {
            dim: Dim::TEMPERATURE,
            scale: 1.0,
            offset: 273.15,
        },
    ),
    (
        "degF",
        Unit {
            dim: Dim::TEMPERATURE,
            scale: 5.0 / 9.0,
            offset: 459.67 * 5.0 / 9.0,
        },
    ),
    ("degR", Unit::new(Dim::TEMPERATURE, 5.0 / 9.0)),
    ("mol", Unit::new(Dim::AMOUNT, 1.0)),
    ("rad", Unit::ONE),
    ("deg", Unit::new(Dim::NONE, PI / 180.0)),
    ("rpm", Unit::new(FREQUENCY, 2.0 * PI / 60.0)),
    ("Hz", Unit::new(FREQUENCY, 1.0)),
    ("knot", Unit::new(SPEED, NMI / 3600.0)),
    ("kt", Unit::new(SPEED, NMI / 3600.0)),
    ("1", Unit::ONE),
];

#[allow(clippy::should_implement_trait)]
impl Unit {
    pub const ONE: Unit = Unit {
        dim: Dim::NONE,
        scale: 1.0,
        offset: 0.0,
    };

    const fn new(dim: Dim, scale: f64) -> Unit {
        Unit {
            dim,
            scale,
            offset: 0.0,
        }
    }

    /// A named unit of the table in `docs/language.md`, `None` if unknown.
    pub fn named(name: &str) -> Option<Unit> {
        UNITS.iter().find(|(n, _)| *n == name).map(|(_, u)| *u)
    }

    /// All unit names, for "did you mean" suggestions.
    pub fn names() -> &'static [&'static str] {
        static NAMES: std::sync::LazyLock<Vec<&'static str>> =
            std::sync::LazyLock::new(|| UNITS.iter().map(|(n, _)| *n).collect());
        &NAMES
    }

    /// The same unit as a difference (offset dropped): what `degC` means
    /// inside a compound unit.
    pub fn as_difference(self) -> Unit {
        Unit {
            offset: 0.0,
            ..self
        }
    }
    pub fn mul(self, o: Unit) -> Unit {
        Unit::new(self.dim.mul(o.dim), self.scale * o.scale)
    }
    pub fn div(self, o: Unit) -> Unit {
        Unit::new(self.dim.div(o.dim), self.scale / o.scale)
    }
    pub fn powi(self, n: i32) -> Unit {
        Unit::new(self.dim.powi(n), self.scale.powi(n))
    }
    /// A value in this unit, in SI.
    pub fn to_si(&self, v: f64) -> f64 {
        v * self.scale + self.offset
    }
    /// An SI value, in this unit.
    pub fn from_si(&self, v: f64) -> f64 {
        (v - self.offset) / self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn u(name: &str) -> Unit {
        Unit::named(name).expect("known unit")
    }

    /// The aerospace units against NIST SP 811 (2008), appendix B.9, whose factors have
    /// 7 significant digits: tolerance 5e-7 relative. `lbm` is `lb`, `kt` is `knot`, and
    /// the Rankine scale is absolute (0 degR = 0 K, 491.67 degR = 273.15 K).
    #[test]
    fn aerospace_units_match_nist() {
        let close = |name: &str, si: f64| {
            let s = u(name).scale;
            assert!((s - si).abs() <= 5e-7 * si, "{name}: {s} against {si}");
        };
        close("slug", 1.459_390e1);
        close("psi", 6.894_757e3);
        close("BTU", 1.055_056e3);
        close("knot", 5.144_444e-1);
        close("kt", 5.144_444e-1);
        close("lbm", 4.535_924e-1);
        assert_eq!(u("lbm"), u("lb"));
        assert_eq!(u("degR").to_si(0.0), 0.0);
        assert!((u("degR").to_si(491.67) - 273.15).abs() < 1e-12);
        // BTU/(ft^2*s), the heating rate of the shuttle reentry (Betts, ex. 6.1).
        let q = u("BTU").div(u("ft").powi(2)).div(u("s"));
        assert!(
            (q.scale - 1.135_653e4).abs() <= 5e-7 * 1.135_653e4,
            "{}",
            q.scale
        );
    }

    /// Every name of the table is found, and the suggestion list is the table's.
    #[test]
    fn every_name_resolves() {
        for n in Unit::names() {
            assert!(Unit::named(n).is_some(), "{n}");
        }
        assert_eq!(Unit::names().len(), UNITS.len());
    }

    // Reference values: the exact definitions cited in the module doc.
    #[test]
    fn exact_conversions() {
        assert_eq!(u("ft").to_si(100.0), 30.48);
        assert_eq!(u("deg").to_si(8.0), 0.13962634015954636);
        assert_eq!(u("degC").to_si(20.0), 293.15);
        assert_eq!(u("kW").to_si(2.5), 2500.0);
        assert_eq!(u("kN").to_si(3.0), 3000.0);
        // lbf = 0.45359237 kg * 9.80665 m/s^2 = 4.4482216152605 N (exact); 1 ulp tolerance.
        assert!((u("lbf").scale - 4.4482216152605).abs() <= 1e-15 * 4.45);
        // degF: 32 F = 273.15 K, 212 F = 373.15 K (tolerance 1e-12 K, rounding of 5/9).
        assert!((u("degF").to_si(32.0) - 273.15).abs() < 1e-12);
        assert!((u("degF").to_si(212.0) - 373.15).abs() < 1e-12);
        // hp = 550 ft lbf / s = 745.69987158227022 W (exact definition), relative 1e-15.
        assert!((u("hp").scale - 745.699_871_582_270_2).abs() < 1e-15 * 746.0);
        // rpm: 60 rpm = 2 pi rad/s.
        assert!((u("rpm").to_si(60.0) - 2.0 * std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(u("Ah").to_si(4.8), 17280.0);
        assert_eq!(u("nmi").to_si(1.0), 1852.0);
        // Round trip.
        let f = u("degF");
        assert!((f.from_si(f.to_si(-40.0)) + 40.0).abs() < 1e-12);
    }

    #[test]
    fn dimension_algebra() {
        let w = u("W");
        let j = u("J");
        let s = u("s");
        assert_eq!(j.div(s).dim, w.dim);
        assert_eq!(u("N").mul(u("m")).dim, j.dim);
        assert_eq!(u("V").mul(u("A")).dim, w.dim);
        assert_eq!(u("ohm").mul(u("A")).dim, u("V").dim);
        assert_eq!(u("A").mul(u("h")).dim, u("Ah").dim);
        assert_eq!(u("m").powi(2).dim.sqrt(), Some(Dim::LENGTH));
        assert_eq!(Dim::LENGTH.sqrt(), None);
        assert!(u("deg").dim.is_dimensionless());
        // W/(m^2*degC): degC inside a compound unit is a difference (scale 1, no offset).
        let h = w.div(u("m").powi(2).mul(u("degC").as_difference()));
        assert_eq!(h.offset, 0.0);
        assert_eq!(h.scale, 1.0);
        assert_eq!(h.dim, Dim([0, 1, -3, 0, -1, 0, 0]));
    }

    #[test]
    fn display() {
        assert_eq!(Dim([1, 0, -2, 0, 0, 0, 0]).to_string(), "m/s^2");
        assert_eq!(u("W").dim.to_string(), "kg*m^2/s^3");
        assert_eq!(Dim::NONE.to_string(), "1");
        assert_eq!(Dim([0, 0, -1, 0, 0, 0, 0]).to_string(), "1/s");
        assert_eq!(Dim([-3, 1, 0, 0, 0, 0, 0]).to_string(), "kg/m^3");
        assert_eq!(u("ohm").dim.to_string(), "kg*m^2/(s^3*A^2)");
        assert_eq!(u("W").dim.show(), "kg*m^2/s^3 (W)");
        assert_eq!(Dim::LENGTH.show(), "m");
    }

    /// How results write the SI unit of an expression with no declared unit.
    /// References: the SI derived units (SI Brochure, 9th ed., table 4) and the
    /// rule of `si_text` (a derived unit only for mass, or length squared, over
    /// time squared or more, and only when shorter).
    #[test]
    fn si_text() {
        let t = |name: &str| u(name).dim.si_text();
        assert_eq!(t("W"), "W");
        assert_eq!(t("kW"), "W");
        assert_eq!(t("V"), "V");
        assert_eq!(t("psi"), "Pa");
        assert_eq!(t("Ah"), "C");
        assert_eq!(t("ft"), "m");
        assert_eq!(t("knot"), "m/s");
        assert_eq!(t("deg"), "1");
        let d = |name: &str| u(name).dim;
        let per = |a: Dim, b: Dim| a.div(b).si_text();
        assert_eq!(per(d("m"), d("s").powi(2)), "m/s^2");
        assert_eq!(per(d("kg"), d("m").powi(3)), "kg/m^3");
        assert_eq!(per(d("kg"), d("s")), "kg/s");
        assert_eq!(per(d("W"), d("m").powi(2)), "W/m^2");
        assert_eq!(per(d("W"), d("m").powi(2).mul(d("K"))), "W/(m^2*K)");
        assert_eq!(per(d("J"), d("kg").mul(d("K"))), "J/(kg*K)");
        assert_eq!(per(d("J"), d("K")), "J/K");
        assert_eq!(per(d("J"), d("kg")), "J/kg");
        assert_eq!(per(d("N"), d("m")), "N/m");
        assert_eq!(per(d("V"), d("s")), "V/s");
        assert_eq!(d("kg").mul(d("m")).div(d("s")).si_text(), "kg*m/s");
        assert_eq!(d("kg").mul(d("m").powi(2)).si_text(), "kg*m^2");
    }
}
