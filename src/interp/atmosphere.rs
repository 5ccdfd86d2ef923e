//! Standard atmospheres, generic over the dual type: the US Standard Atmosphere 1976
//! (NASA-TM-X-74335) from its tabulation, and the ISA troposphere in closed form.

use std::sync::OnceLock;

use num_dual::DualNum;

use super::csv::read_columns;
use super::error::TableError;
use super::table1::{Extrapolation, Method1, Table1D};

/// Effective Earth radius for geopotential altitude, m (US 1976, `r0`).
pub const R0: f64 = 6356766.0;

/// Geopotential altitude `z = h R0 / (R0 + h)` of the geometric altitude `h` (US 1976, eq. 18).
pub fn geopotential<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    h * R0 / (h + R0)
}

/// The US 1976 tabulation, converted to SI: `h_m` (geopotential altitude, m), `T_K`, `p_Pa`,
/// `rho_kg_m3`, `a_m_s`, `mu_Pa_s`; from -4572 m to 76200 m.
pub const US1976_CSV: &str = include_str!("../../models/data/us1976_atmosphere.csv");

/// US 1976 properties as Akima (1970) tables of geopotential altitude (m), extrapolating
/// beyond the tabulated range. Temperature K, pressure Pa, density kg/m^3, speed of sound
/// m/s, dynamic viscosity Pa s.
#[derive(Clone, Debug)]
pub struct Us1976 {
    pub temperature: Table1D,
    pub pressure: Table1D,
    pub density: Table1D,
    pub speed_of_sound: Table1D,
    pub viscosity: Table1D,
}

impl Us1976 {
    /// Builds the tables from CSV text with the columns of [`US1976_CSV`].
    pub fn from_csv(text: &str) -> Result<Self, TableError> {
        let table = |col: &str| {
            let (h, v) = read_columns(text, "h_m", col)?;
            Table1D::new(h, v, Method1::Akima, Extrapolation::Extrapolate)
        };
        Ok(Self {
            temperature: table("T_K")?,
            pressure: table("p_Pa")?,
            density: table("rho_kg_m3")?,
            speed_of_sound: table("a_m_s")?,
            viscosity: table("mu_Pa_s")?,
        })
    }
}

/// The US 1976 tables, built once from the embedded [`US1976_CSV`].
pub fn us1976() -> &'static Us1976 {
    static TABLES: OnceLock<Us1976> = OnceLock::new();
    TABLES.get_or_init(|| {
        // The embedded file is part of the crate and checked by tests/interp/atmosphere.rs;
        // failing here is a build defect, not bad user input.
        Us1976::from_csv(US1976_CSV).expect("embedded US 1976 table is valid")
    })
}

/// US 1976 temperature (K) at geometric altitude `h` (m).
pub fn us1976_t<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    us1976().temperature.eval(geopotential(h))
}

/// US 1976 pressure (Pa) at geometric altitude `h` (m).
pub fn us1976_p<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    us1976().pressure.eval(geopotential(h))
}

/// US 1976 density (kg/m^3) at geometric altitude `h` (m).
pub fn us1976_rho<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    us1976().density.eval(geopotential(h))
}

/// US 1976 speed of sound (m/s) at geometric altitude `h` (m).
pub fn us1976_a<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    us1976().speed_of_sound.eval(geopotential(h))
}

/// US 1976 dynamic viscosity (Pa s) at geometric altitude `h` (m).
pub fn us1976_mu<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    us1976().viscosity.eval(geopotential(h))
}

/// ISA sea-level temperature, K.
pub const ISA_T0: f64 = 288.15;
/// ISA sea-level pressure, Pa.
pub const ISA_P0: f64 = 101325.0;
/// ISA troposphere lapse rate, K/m.
pub const ISA_LAPSE: f64 = 0.0065;
/// Specific gas constant of air used by the ISA formulas, J/(kg K).
pub const ISA_R: f64 = 287.053;
/// Pressure exponent `g0 / (L R)` of the ISA troposphere.
pub const ISA_EXPONENT: f64 = 5.25588;
/// Ratio of specific heats of air.
pub const ISA_GAMMA: f64 = 1.4;

/// ISA troposphere temperature `T = 288.15 - 0.0065 h` (K); `h` in m, used as given (no
/// geopotential conversion), valid below 11 km.
pub fn isa_t<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    D::from(ISA_T0) - h * ISA_LAPSE
}

/// ISA troposphere pressure `p = 101325 (T / 288.15)^5.25588` (Pa).
pub fn isa_p<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    (isa_t(h) / ISA_T0).powf(ISA_EXPONENT) * ISA_P0
}

/// ISA troposphere density `rho = p / (287.053 T)` (kg/m^3).
pub fn isa_rho<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    isa_p(h) / (isa_t(h) * ISA_R)
}

/// ISA troposphere speed of sound `a = sqrt(1.4 * 287.053 * T)` (m/s).
pub fn isa_a<D: DualNum<Primitive = f64> + Copy>(h: D) -> D {
    (isa_t(h) * (ISA_GAMMA * ISA_R)).sqrt()
}
