//! The SI units our models use, with their base-unit exponents and display
//! units, so a model names a unit and the UnitDefinitions follow.

/// A unit: name, exponents of (kg, m, s, rad), and display units (name, factor).
pub struct UnitSpec {
    /// The unit's name as models write it (`"rad/s"`) and the XML's `Unit/@name`.
    pub name: &'static str,
    /// Exponent of kilogram in the unit.
    pub kg: i32,
    /// Exponent of metre.
    pub m: i32,
    /// Exponent of second.
    pub s: i32,
    /// Exponent of radian (kept apart from 1, as FMI's `BaseUnit/@rad` does).
    pub rad: i32,
    /// Display units: (name, factor) with display value = factor x value.
    pub display: &'static [(&'static str, f64)],
}

const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

/// Every unit a model may name. Angles are rad, shown in deg.
pub const CATALOGUE: &[UnitSpec] = &[
    UnitSpec { name: "1", kg: 0, m: 0, s: 0, rad: 0, display: &[] },
    UnitSpec { name: "s", kg: 0, m: 0, s: 1, rad: 0, display: &[] },
    UnitSpec { name: "m", kg: 0, m: 1, s: 0, rad: 0, display: &[] },
    UnitSpec { name: "m/s", kg: 0, m: 1, s: -1, rad: 0, display: &[("km/h", 3.6)] },
    UnitSpec { name: "m/s2", kg: 0, m: 1, s: -2, rad: 0, display: &[] },
    UnitSpec { name: "m.s", kg: 0, m: 1, s: 1, rad: 0, display: &[] },
    UnitSpec { name: "1/m", kg: 0, m: -1, s: 0, rad: 0, display: &[] },
    UnitSpec { name: "1/m2", kg: 0, m: -2, s: 0, rad: 0, display: &[] },
    UnitSpec { name: "1/s", kg: 0, m: 0, s: -1, rad: 0, display: &[] },
    UnitSpec { name: "1/s2", kg: 0, m: 0, s: -2, rad: 0, display: &[] },
    UnitSpec { name: "rad", kg: 0, m: 0, s: 0, rad: 1, display: &[("deg", DEG_PER_RAD)] },
    UnitSpec { name: "rad/s", kg: 0, m: 0, s: -1, rad: 1, display: &[("deg/s", DEG_PER_RAD)] },
    UnitSpec { name: "rad/s2", kg: 0, m: 0, s: -2, rad: 1, display: &[("deg/s2", DEG_PER_RAD)] },
];

/// The catalogue entry named `name`; `None` for a unit the catalogue lacks
/// (the table check reports it).
pub fn lookup(name: &str) -> Option<&'static UnitSpec> {
    CATALOGUE.iter().find(|u| u.name == name)
}

/// The display unit a tool should show by default (deg for angles).
pub fn default_display_unit(unit: &str) -> Option<&'static str> {
    match unit {
        "rad" => Some("deg"),
        "rad/s" => Some("deg/s"),
        "rad/s2" => Some("deg/s2"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_display_units_exist() {
        for (i, a) in CATALOGUE.iter().enumerate() {
            for b in &CATALOGUE[i + 1..] {
                assert_ne!(a.name, b.name);
            }
            if let Some(d) = default_display_unit(a.name) {
                assert!(a.display.iter().any(|&(n, _)| n == d), "{} lacks {}", a.name, d);
            }
        }
    }

    #[test]
    fn deg_factor_converts_a_right_angle() {
        let rad = lookup("rad").unwrap();
        assert!((rad.display[0].1 * std::f64::consts::FRAC_PI_2 - 90.0).abs() < 1e-12);
    }
}
