//! How a value is shown to a person: the unit the model declared for it and
//! the conversion of an SI value into that unit. Values in the IR, in the
//! optimiser and in `solution.json` stay SI; reports, `timeseries.csv`, plots
//! and the console summary show them in their [`DisplayUnit`].

use serde::{Deserialize, Serialize};

/// A declared unit for display: `shown = (si - offset) / scale`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DisplayUnit {
    /// The unit as the model writes it (`kW`, `deg`, `degC`, `ft/s`), or the
    /// SI unit when the model declared none. Empty in files written before
    /// display units were recorded: then it is the SI unit beside it.
    pub unit: String,
    /// One of this unit in SI (`ft`: 0.3048).
    pub scale: f64,
    /// The SI value of zero in this unit: non-zero only for an absolute
    /// temperature (`degC`: 273.15).
    pub offset: f64,
}

impl Default for DisplayUnit {
    fn default() -> Self {
        DisplayUnit {
            unit: String::new(),
            scale: 1.0,
            offset: 0.0,
        }
    }
}

impl DisplayUnit {
    /// An SI unit shown as it is.
    pub fn si(unit: impl Into<String>) -> Self {
        DisplayUnit {
            unit: unit.into(),
            ..DisplayUnit::default()
        }
    }

    /// An SI value in this unit.
    pub fn show(&self, si: f64) -> f64 {
        (si - self.offset) / self.scale
    }

    /// A difference of two SI values (a rate, an error) in this unit: no offset.
    pub fn show_difference(&self, si: f64) -> f64 {
        si / self.scale
    }

    /// A value in this unit, in SI.
    pub fn to_si(&self, shown: f64) -> f64 {
        shown * self.scale + self.offset
    }

    /// Whether shown values are the SI values.
    pub fn is_identity(&self) -> bool {
        self.scale == 1.0 && self.offset == 0.0
    }

    /// The unit as written after a value (` kW`); nothing for a
    /// dimensionless `1` or an unknown unit.
    pub fn suffix(&self) -> String {
        match self.unit.as_str() {
            "" | "1" => String::new(),
            u => format!(" {u}"),
        }
    }

    /// The unit of a rate of a quantity in this unit per unit of `time`
    /// (a difference, so without offset): `ft` per `s` is `ft/s`, `degC` per
    /// `min` is `degC/min` with scale 1/60 K/s.
    pub fn per(&self, time: &DisplayUnit) -> DisplayUnit {
        DisplayUnit {
            unit: per_text(&self.unit, &time.unit),
            scale: self.scale / time.scale,
            offset: 0.0,
        }
    }
}

/// Unit text `a` per unit text `b`, with the factors of both combined:
/// `ft` per `s` is `ft/s`, `m/s` per `s` is `m/s^2`, `1` per `s` is `1/s`,
/// `W/(m^2*K)` per `s` is `W/(m^2*K*s)`; per `1` (a dimensionless time) it is
/// `a`. A text that is not a unit expression is kept whole: `(a)/b`.
pub fn per_text(a: &str, b: &str) -> String {
    match (factors(a), factors(b)) {
        (Some(mut fa), Some(fb)) => {
            for (name, e) in fb {
                push_factor(&mut fa, &name, -e);
            }
            render(&fa)
        }
        _ => format!("({a})/{b}"),
    }
}

/// The unit written from `(name, exponent)` factors: the positive ones as a
/// product, then the negative ones after one `/` (parenthesised when there
/// are several), `1` when there are none.
fn render(f: &[(String, i32)]) -> String {
    let part = |n: &str, e: i32| {
        if e == 1 {
            n.to_string()
        } else {
            format!("{n}^{e}")
        }
    };
    let num: Vec<String> = f
        .iter()
        .filter(|(_, e)| *e > 0)
        .map(|(n, e)| part(n, *e))
        .collect();
    let den: Vec<String> = f
        .iter()
        .filter(|(_, e)| *e < 0)
        .map(|(n, e)| part(n, -e))
        .collect();
    let num = if num.is_empty() {
        "1".to_string()
    } else {
        num.join("*")
    };
    match den.len() {
        0 => num,
        1 => format!("{num}/{}", den[0]),
        _ => format!("{num}/({})", den.join("*")),
    }
}

/// Adds `name^e` to the factors, combining it with an earlier one of the same name.
fn push_factor(f: &mut Vec<(String, i32)>, name: &str, e: i32) {
    match f.iter().position(|(n, _)| n == name) {
        Some(i) => {
            f[i].1 += e;
            if f[i].1 == 0 {
                f.remove(i);
            }
        }
        None if e != 0 => f.push((name.to_string(), e)),
        None => {}
    }
}

/// The factors of a unit text in the language's unit grammar (names, `1`,
/// `*` or a space, `/`, integer powers `^n` or `^(n)`, parentheses; `*`, `/`
/// and juxtaposition left to right at one level, `^` tighter), in order of
/// first appearance; `None` when the text is not such an expression.
pub fn factors(text: &str) -> Option<Vec<(String, i32)>> {
    let mut p = Factors {
        s: text.as_bytes(),
        i: 0,
    };
    let f = p.product()?;
    p.blanks();
    (p.i == p.s.len()).then_some(f)
}

struct Factors<'s> {
    s: &'s [u8],
    i: usize,
}

impl Factors<'_> {
    fn blanks(&mut self) {
        while self.s.get(self.i).is_some_and(|c| c.is_ascii_whitespace()) {
            self.i += 1;
        }
    }
    fn peek(&mut self) -> Option<u8> {
        self.blanks();
        self.s.get(self.i).copied()
    }
    fn product(&mut self) -> Option<Vec<(String, i32)>> {
        let mut out = vec![];
        for (n, e) in self.power()? {
            push_factor(&mut out, &n, e);
        }
        loop {
            let sign = match self.peek() {
                Some(b'*') => {
                    self.i += 1;
                    1
                }
                Some(b'/') => {
                    self.i += 1;
                    -1
                }
                Some(c) if c.is_ascii_alphabetic() || c == b'_' || c == b'(' || c == b'1' => 1,
                _ => return Some(out),
            };
            for (n, e) in self.power()? {
                push_factor(&mut out, &n, sign * e);
            }
        }
    }
    fn power(&mut self) -> Option<Vec<(String, i32)>> {
        let base = self.atom()?;
        if self.peek() != Some(b'^') {
            return Some(base);
        }
        self.i += 1;
        let n = self.exponent()?;
        Some(base.into_iter().map(|(name, e)| (name, e * n)).collect())
    }
    fn exponent(&mut self) -> Option<i32> {
        let paren = self.peek() == Some(b'(');
        if paren {
            self.i += 1;
        }
        self.blanks();
        let start = self.i;
        if self.s.get(self.i) == Some(&b'-') {
            self.i += 1;
        }
        while self.s.get(self.i).is_some_and(u8::is_ascii_digit) {
            self.i += 1;
        }
        let n = std::str::from_utf8(&self.s[start..self.i])
            .ok()?
            .parse()
            .ok()?;
        if paren {
            if self.peek() != Some(b')') {
                return None;
            }
            self.i += 1;
        }
        Some(n)
    }
    fn atom(&mut self) -> Option<Vec<(String, i32)>> {
        match self.peek()? {
            b'(' => {
                self.i += 1;
                let f = self.product()?;
                if self.peek() != Some(b')') {
                    return None;
                }
                self.i += 1;
                Some(f)
            }
            b'1' => {
                self.i += 1;
                Some(vec![])
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let start = self.i;
                while self
                    .s
                    .get(self.i)
                    .is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_')
                {
                    self.i += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.i]).ok()?;
                Some(vec![(name.to_string(), 1)])
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // References: the rules of `per_text` (factors combined, positive ones first).
    #[test]
    fn rates_combine_factors() {
        assert_eq!(per_text("ft", "s"), "ft/s");
        assert_eq!(per_text("m/s", "s"), "m/s^2");
        assert_eq!(per_text("1", "s"), "1/s");
        assert_eq!(per_text("kg*m^2", "s"), "kg*m^2/s");
        assert_eq!(per_text("W/(m^2*K)", "s"), "W/(m^2*K*s)");
        assert_eq!(per_text("kg m^2", "min"), "kg*m^2/min");
        assert_eq!(per_text("s^-1", "s"), "1/s^2");
        assert_eq!(per_text("m^(2)", "s"), "m^2/s");
        assert_eq!(per_text("J/kg K", "s"), "J*K/(kg*s)");
        assert_eq!(per_text("m*s", "s"), "m");
        assert_eq!(per_text("deg", "1"), "deg");
        assert_eq!(per_text("1/s", "1/s"), "1");
        // Not a unit expression: kept whole.
        assert_eq!(per_text("m/", "s"), "(m/)/s");
    }

    // References: ft = 0.3048 m exactly; degC = K + 273.15; 1 min = 60 s.
    #[test]
    fn conversions() {
        let ft = DisplayUnit {
            unit: "ft".into(),
            scale: 0.3048,
            offset: 0.0,
        };
        assert_eq!(ft.show(0.3048), 1.0);
        assert_eq!(ft.to_si(1.0), 0.3048);
        let c = DisplayUnit {
            unit: "degC".into(),
            scale: 1.0,
            offset: 273.15,
        };
        assert_eq!(c.show(293.15), 20.0);
        assert_eq!(c.show_difference(5.0), 5.0);
        let min = DisplayUnit {
            unit: "min".into(),
            scale: 60.0,
            offset: 0.0,
        };
        let r = c.per(&min);
        assert_eq!(
            (r.unit.as_str(), r.scale, r.offset),
            ("degC/min", 1.0 / 60.0, 0.0)
        );
        // 1 K/s is 60 degC/min.
        assert_eq!(r.show(1.0), 60.0);
        assert!(DisplayUnit::si("m").is_identity());
        assert!(!ft.is_identity());
    }
}
