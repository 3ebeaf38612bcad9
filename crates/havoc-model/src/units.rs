//! Physical dimensions and the unit symbols the language accepts.
//!
//! Dimensions are tracked as exponents of mass, length and time. Angles are
//! dimensionless in SI, but the checker still wants to catch `axis = 1.57`
//! written without a unit, so an angle exponent is carried beside them: it is
//! compared strictly where an angle is expected (posture angles, trigonometric
//! arguments) and ignored elsewhere, so that `N*m` and `N*m/rad` both pass as a
//! torsional stiffness.

use std::fmt;

/// Exponents of the base dimensions of a quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim {
    /// Mass exponent.
    pub mass: i8,
    /// Length exponent.
    pub length: i8,
    /// Time exponent.
    pub time: i8,
    /// Angle exponent (see the module documentation).
    pub angle: i8,
}

impl Dim {
    /// A pure number.
    pub const NONE: Dim = Dim::new(0, 0, 0, 0);
    /// A plane angle.
    pub const ANGLE: Dim = Dim::new(0, 0, 0, 1);

    /// A dimension from its exponents (mass, length, time, angle).
    pub const fn new(mass: i8, length: i8, time: i8, angle: i8) -> Dim {
        Dim {
            mass,
            length,
            time,
            angle,
        }
    }

    /// The product of two quantities' dimensions.
    pub fn times(self, o: Dim) -> Dim {
        // Saturating: absurd unit products must not overflow; they fail the dimension check instead.
        Dim::new(
            self.mass.saturating_add(o.mass),
            self.length.saturating_add(o.length),
            self.time.saturating_add(o.time),
            self.angle.saturating_add(o.angle),
        )
    }

    /// The quotient of two quantities' dimensions.
    pub fn per(self, o: Dim) -> Dim {
        self.times(o.powi(-1))
    }

    /// The dimension raised to an integer power.
    pub fn powi(self, p: i8) -> Dim {
        Dim::new(
            self.mass.saturating_mul(p),
            self.length.saturating_mul(p),
            self.time.saturating_mul(p),
            self.angle.saturating_mul(p),
        )
    }

    /// Half of every exponent, if all are even (the dimension of a square root).
    pub fn sqrt(self) -> Option<Dim> {
        let all_even = [self.mass, self.length, self.time, self.angle]
            .iter()
            .all(|e| e % 2 == 0);
        all_even.then(|| {
            Dim::new(
                self.mass / 2,
                self.length / 2,
                self.time / 2,
                self.angle / 2,
            )
        })
    }

    /// Equal in mass, length and time (the angle exponent is not compared).
    pub fn same_mlt(self, o: Dim) -> bool {
        self.mass == o.mass && self.length == o.length && self.time == o.time
    }
}

impl fmt::Display for Dim {
    /// Writes the dimension in SI unit symbols, such as `kg*m^2/s`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts = [
            ("kg", self.mass),
            ("m", self.length),
            ("s", self.time),
            ("rad", self.angle),
        ];
        let num: Vec<String> = parts
            .iter()
            .filter(|(_, e)| *e > 0)
            .map(|(s, e)| power(s, *e))
            .collect();
        let den: Vec<String> = parts
            .iter()
            .filter(|(_, e)| *e < 0)
            .map(|(s, e)| power(s, -*e))
            .collect();
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("*")
        };
        if den.is_empty() {
            write!(f, "{num}")
        } else {
            write!(f, "{num}/{}", den.join("/"))
        }
    }
}

fn power(symbol: &str, exp: i8) -> String {
    if exp == 1 {
        symbol.to_string()
    } else {
        format!("{symbol}^{exp}")
    }
}

/// A unit symbol: its dimension and its factor to SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// The symbol as written.
    pub symbol: &'static str,
    /// What the unit measures.
    pub dim: Dim,
    /// Multiply a value in this unit by `factor` to get SI.
    pub factor: f64,
}

const fn unit(symbol: &'static str, dim: Dim, factor: f64) -> Unit {
    Unit {
        symbol,
        dim,
        factor,
    }
}

const MASS: Dim = Dim::new(1, 0, 0, 0);
const LENGTH: Dim = Dim::new(0, 1, 0, 0);
const TIME: Dim = Dim::new(0, 0, 1, 0);
const FORCE: Dim = Dim::new(1, 1, -2, 0);
const FREQ: Dim = Dim::new(0, 0, -1, 0);

/// Every unit symbol the language knows. Compound units are written with
/// `*`, `/` and `^` (`N*s/m`, `kg*m^2`, `N*m/rad`).
pub const UNITS: &[Unit] = &[
    unit("kg", MASS, 1.0),
    unit("g", MASS, 1e-3),
    unit("mg", MASS, 1e-6),
    unit("m", LENGTH, 1.0),
    unit("cm", LENGTH, 1e-2),
    unit("mm", LENGTH, 1e-3),
    unit("um", LENGTH, 1e-6),
    unit("s", TIME, 1.0),
    unit("ms", TIME, 1e-3),
    unit("min", TIME, 60.0),
    unit("h", TIME, 3600.0),
    unit("N", FORCE, 1.0),
    unit("kN", FORCE, 1e3),
    unit("mN", FORCE, 1e-3),
    unit("Hz", FREQ, 1.0),
    unit("kHz", FREQ, 1e3),
    unit("rad", Dim::ANGLE, 1.0),
    unit("mrad", Dim::ANGLE, 1e-3),
    unit("deg", Dim::ANGLE, std::f64::consts::PI / 180.0),
];

/// The unit with this symbol, if the language knows it.
pub fn lookup(symbol: &str) -> Option<Unit> {
    UNITS.iter().copied().find(|u| u.symbol == symbol)
}

/// A kind of quantity a parameter is declared with (`param Kw: stiffness = ...`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kind {
    /// The name used in the language.
    pub name: &'static str,
    /// The dimension its values must have.
    pub dim: Dim,
    /// The unit shown for it in summaries.
    pub display_unit: &'static str,
}

const fn kind(name: &'static str, dim: Dim, display_unit: &'static str) -> Kind {
    Kind {
        name,
        dim,
        display_unit,
    }
}

/// The quantity kinds, with the unit symbol used to print their values.
pub const KINDS: &[Kind] = &[
    kind("mass", MASS, "kg"),
    kind("inertia", Dim::new(1, 2, 0, 0), "kg*m^2"),
    kind("length", LENGTH, "m"),
    kind("angle", Dim::ANGLE, "deg"),
    kind("force", FORCE, "N"),
    kind("stiffness", Dim::new(1, 0, -2, 0), "N/m"),
    kind("damping", Dim::new(1, 0, -1, 0), "N*s/m"),
    kind("torsional_stiffness", Dim::new(1, 2, -2, -1), "N*m/rad"),
    kind("torsional_damping", Dim::new(1, 2, -1, -1), "N*m*s/rad"),
    kind("moment", Dim::new(1, 2, -2, 0), "N*m"),
    kind("frequency", FREQ, "Hz"),
    kind("time", TIME, "s"),
    kind("velocity", Dim::new(0, 1, -1, 0), "m/s"),
    kind("acceleration", Dim::new(0, 1, -2, 0), "m/s^2"),
    kind("ratio", Dim::NONE, ""),
];

impl Kind {
    /// Whether values of this kind are never negative (masses, stiffnesses, ...).
    pub fn non_negative(self) -> bool {
        matches!(
            self.name,
            "mass"
                | "inertia"
                | "stiffness"
                | "damping"
                | "torsional_stiffness"
                | "torsional_damping"
                | "frequency"
                | "time"
        )
    }
}

/// The quantity kind with this name.
pub fn kind_named(name: &str) -> Option<Kind> {
    KINDS.iter().copied().find(|k| k.name == name)
}

/// Whether a value of dimension `got` may be used where `want` is expected.
///
/// Mass, length and time must agree. The angle exponent must agree only where
/// an angle itself is wanted (`want.angle == 1` with no other dimension), so
/// that posture angles need `deg` or `rad` while torsional quantities may omit `/rad`.
pub fn compatible(want: Dim, got: Dim) -> bool {
    if !want.same_mlt(got) {
        return false;
    }
    if want == Dim::ANGLE || got == Dim::ANGLE {
        return want.angle == got.angle;
    }
    true
}

/// Formats an SI value in a kind's display unit (angles in degrees).
pub fn format_in_kind(value: f64, kind: Kind) -> String {
    let factor = lookup(kind.display_unit).map_or(1.0, |u| u.factor);
    let v = format_number(value / factor);
    if kind.display_unit.is_empty() {
        v
    } else {
        format!("{v} {}", kind.display_unit)
    }
}

/// A number in at most 12 significant digits, without trailing zeros
/// (so that 90° converted to radians and back prints as 90).
pub fn format_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = 12 - 1 - v.abs().log10().floor() as i32;
    if (0..=15).contains(&digits) {
        let s = format!("{v:.*}", digits as usize);
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        s
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compound_dimensions_print_in_si() {
        let stiffness = FORCE.per(LENGTH);
        assert_eq!(stiffness.to_string(), "kg/s^2");
        assert_eq!(Dim::new(1, 2, 0, 0).to_string(), "kg*m^2");
        assert_eq!(Dim::NONE.to_string(), "1");
    }

    #[test]
    fn angles_are_strict_only_where_an_angle_is_wanted() {
        assert!(compatible(Dim::ANGLE, Dim::ANGLE));
        assert!(!compatible(Dim::ANGLE, Dim::NONE));
        assert!(!compatible(Dim::NONE, Dim::ANGLE));
        let torsion = kind_named("torsional_stiffness").unwrap().dim;
        assert!(compatible(torsion, Dim::new(1, 2, -2, 0)));
        assert!(!compatible(torsion, FORCE));
    }

    #[test]
    fn degrees_convert_to_radians() {
        let deg = lookup("deg").unwrap();
        assert!((180.0 * deg.factor - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(
            format_in_kind(std::f64::consts::FRAC_PI_2, kind_named("angle").unwrap()),
            "90 deg"
        );
    }
}
