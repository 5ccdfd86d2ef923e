//! Resolving a written unit (`[W/(m^2*K)]`) to a [`Unit`].

use super::codes;
use super::suggest::did_you_mean;
use super::units::{Dim, Unit};
use crate::diagnostics::Diagnostic;
use crate::syntax::ast;

/// The unit of a unit expression. A standalone `degC`/`degF` keeps its offset
/// (an absolute temperature); inside a compound it is a difference.
pub fn resolve_unit(u: &ast::Unit) -> Result<Unit, Diagnostic> {
    match &u.kind {
        ast::UnitKind::Name(_) | ast::UnitKind::One => resolve_inner(u),
        _ => resolve_inner(u).map(Unit::as_difference),
    }
}

fn resolve_inner(u: &ast::Unit) -> Result<Unit, Diagnostic> {
    Ok(match &u.kind {
        ast::UnitKind::One => Unit::ONE,
        ast::UnitKind::Name(n) => match Unit::named(n) {
            Some(x) => x,
            None => {
                let mut d = Diagnostic::error(codes::UNKNOWN_UNIT, format!("unknown unit `{n}`"))
                    .with_primary(u.span, "not a known unit");
                if let Some(s) = did_you_mean(n, Unit::names().iter().copied()) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                } else {
                    d = d.with_note(format!("known units: {}", Unit::names().join(" ")));
                }
                return Err(d);
            }
        },
        ast::UnitKind::Mul(a, b) => resolve_inner(a)?
            .as_difference()
            .mul(resolve_inner(b)?.as_difference()),
        ast::UnitKind::Div(a, b) => resolve_inner(a)?
            .as_difference()
            .div(resolve_inner(b)?.as_difference()),
        ast::UnitKind::Pow(a, n) => resolve_inner(a)?.as_difference().powi(*n),
    })
}

/// The unit of a unit text (`ft`, `kg*m^2/s`, `degC`) as [`resolve_unit`]
/// gives it for the same text in brackets (a standalone absolute temperature
/// keeps its offset); `None` when it is not a unit expression or names an
/// unknown unit.
pub fn unit_of_text(text: &str) -> Option<Unit> {
    let f = crate::ir::display::factors(text)?;
    match f.as_slice() {
        [(n, 1)] => Unit::named(n),
        _ => f.iter().try_fold(Unit::ONE, |acc, (n, e)| {
            Some(acc.mul(Unit::named(n)?.as_difference().powi(*e)))
        }),
    }
}

/// The unit text a CSV column's header ends with in brackets (`h [ft]` →
/// `ft`, as timeseries.csv writes its headers).
pub fn header_unit(column: &str) -> Option<&str> {
    let c = column.trim_end();
    let inner = c.strip_suffix(']')?;
    let open = inner.rfind('[')?;
    Some(inner[open + 1..].trim())
}

/// The SI unit's name stored in the IR beside a value (values in the IR are
/// always SI): the written text when it is already SI (scale 1, no offset:
/// `N*m`, `m/s`), `rad` (or `rad/s`, `rad/s^2`) for a unit of angle (`deg`,
/// `rpm`), else the SI unit of its dimension as results write it
/// ([`Dim::si_text`]: `kW` is `W`, `ft` is `m`).
pub fn si_unit(written: Option<(&str, Unit)>, dim: Dim) -> String {
    match written {
        Some((text, u)) if u.scale == 1.0 && u.offset == 0.0 => text.to_string(),
        Some((text, _)) if is_angle(text) => {
            let mut time = Dim::NONE;
            match dim.0 {
                [0, 0, 0, 0, 0, 0, 0] => "rad".into(),
                [0, 0, n, 0, 0, 0, 0] if n < 0 => {
                    time.0[2] = -n;
                    format!("rad/{time}")
                }
                _ => dim.si_text(),
            }
        }
        _ => dim.si_text(),
    }
}

/// Whether a unit text names a unit of angle (`deg`, `rad`, `rpm`).
fn is_angle(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
        .any(|w| matches!(w, "deg" | "rad" | "rpm"))
}

#[cfg(test)]
mod tests {
    use super::*;

    // References: deg and rpm are angles (SI Brochure: rad is the coherent
    // unit of angle), kW is W, and a written SI unit stays as written.
    #[test]
    fn si_units() {
        let w = |t: &str| {
            let u = Unit::named(t).expect("unit");
            si_unit(Some((t, u)), u.dim)
        };
        assert_eq!(w("deg"), "rad");
        assert_eq!(w("rpm"), "rad/s");
        assert_eq!(w("kW"), "W");
        assert_eq!(w("m"), "m");
        assert_eq!(w("degC"), "K");
        assert_eq!(w("ft"), "m");
        assert_eq!(si_unit(None, Dim::LENGTH), "m");
        let n_m = Unit::named("N")
            .expect("N")
            .mul(Unit::named("m").expect("m"));
        assert_eq!(si_unit(Some(("N*m", n_m)), n_m.dim), "N*m");
    }

    // References: the exact factors of units.rs (ft = 0.3048 m, degC offset
    // 273.15 K standalone, a difference inside a compound).
    #[test]
    fn units_from_text() {
        assert_eq!(header_unit("h [ft]"), Some("ft"));
        assert_eq!(header_unit("der(h) [ft/s] "), Some("ft/s"));
        assert_eq!(header_unit("time"), None);
        assert_eq!(header_unit("a [b] c"), None);
        let ft = unit_of_text("ft").expect("ft");
        assert_eq!((ft.dim, ft.scale, ft.offset), (Dim::LENGTH, 0.3048, 0.0));
        assert_eq!(unit_of_text("degC").expect("degC").offset, 273.15);
        let rate = unit_of_text("degC/min").expect("degC/min");
        assert_eq!((rate.scale, rate.offset), (1.0 / 60.0, 0.0));
        assert_eq!(
            unit_of_text("W/(m^2*K)").expect("W/(m^2*K)").dim,
            Dim([0, 1, -3, 0, -1, 0, 0])
        );
        assert_eq!(unit_of_text("1"), Some(Unit::ONE));
        assert_eq!(unit_of_text("furlong"), None);
        assert_eq!(unit_of_text("m/"), None);
    }
}
