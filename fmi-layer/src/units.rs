//! SI units shared by the models, with their base-unit exponents `[kg, m, s, A]`.

use crate::table::Unit;

/// A `<DisplayUnit>`: `display = factor * value + offset` (FMI 2.0, 2.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

/// Millimetres, for metres.
pub const MM: DisplayUnit = DisplayUnit {
    name: "mm",
    factor: 1e3,
    offset: 0.0,
};
/// Bar, for pascals.
pub const BAR: DisplayUnit = DisplayUnit {
    name: "bar",
    factor: 1e-5,
    offset: 0.0,
};
/// Megapascals, for pascals.
pub const MPA: DisplayUnit = DisplayUnit {
    name: "MPa",
    factor: 1e-6,
    offset: 0.0,
};
/// Milliamperes, for amperes.
pub const MA: DisplayUnit = DisplayUnit {
    name: "mA",
    factor: 1e3,
    offset: 0.0,
};
/// Millimetres per second, for metres per second.
pub const MM_PER_S: DisplayUnit = DisplayUnit {
    name: "mm/s",
    factor: 1e3,
    offset: 0.0,
};
/// Kilonewtons, for newtons.
pub const KN: DisplayUnit = DisplayUnit {
    name: "kN",
    factor: 1e-3,
    offset: 0.0,
};
/// Litres per minute, for cubic metres per second.
pub const L_PER_MIN: DisplayUnit = DisplayUnit {
    name: "l/min",
    factor: 6e4,
    offset: 0.0,
};
/// Milliseconds, for seconds.
pub const MS: DisplayUnit = DisplayUnit {
    name: "ms",
    factor: 1e3,
    offset: 0.0,
};

/// The display unit an engineer reads a value of `unit` in (bar, mm, mA,
/// mm/s), if it has one: the default of every Real of that unit, which a
/// variable may replace or drop (`Decl::display_unit`,
/// `Decl::no_display_unit`). The XML's `<DisplayUnit>` and `displayUnit`
/// attributes and the log messages' numbers ([`crate::fmt`]) use it.
pub fn display_unit(unit: &str) -> Option<DisplayUnit> {
    match unit {
        "Pa" => Some(BAR),
        "m" => Some(MM),
        "A" => Some(MA),
        "m/s" => Some(MM_PER_S),
        _ => None,
    }
}

pub const AMPERE: Unit = Unit {
    name: "A",
    base: Some([0, 0, 0, 1]),
};
pub const M_PER_S: Unit = Unit {
    name: "m/s",
    base: Some([0, 1, -1, 0]),
};
pub const NEWTON: Unit = Unit {
    name: "N",
    base: Some([1, 1, -2, 0]),
};
pub const PASCAL: Unit = Unit {
    name: "Pa",
    base: Some([1, -1, -2, 0]),
};
pub const KG: Unit = Unit {
    name: "kg",
    base: Some([1, 0, 0, 0]),
};
pub const M2: Unit = Unit {
    name: "m2",
    base: Some([0, 2, 0, 0]),
};
pub const M3: Unit = Unit {
    name: "m3",
    base: Some([0, 3, 0, 0]),
};
pub const KG_PER_S: Unit = Unit {
    name: "kg/s",
    base: Some([1, 0, -1, 0]),
};
pub const N_PER_M: Unit = Unit {
    name: "N/m",
    base: Some([1, 0, -2, 0]),
};
// m3 s-1 A-1 Pa-1/2 = kg^-1/2 m^7/2 A^-1: fractional, so no BaseUnit.
pub const FLOW_GAIN: Unit = Unit {
    name: "m3/(s.A.Pa0.5)",
    base: None,
};
// m3 s-1 Pa-1 = kg-1 m4 s.
pub const M3_PER_S_PA: Unit = Unit {
    name: "m3/(s.Pa)",
    base: Some([-1, 4, 1, 0]),
};
pub const PER_AMPERE: Unit = Unit {
    name: "1/A",
    base: Some([0, 0, 0, -1]),
};
pub const METRE: Unit = Unit {
    name: "m",
    base: Some([0, 1, 0, 0]),
};
pub const M3_PER_S: Unit = Unit {
    name: "m3/s",
    base: Some([0, 3, -1, 0]),
};
pub const SECOND: Unit = Unit {
    name: "s",
    base: Some([0, 0, 1, 0]),
};
pub const ONE: Unit = Unit {
    name: "1",
    base: Some([0, 0, 0, 0]),
};
pub const M_PER_S2: Unit = Unit {
    name: "m/s2",
    base: Some([0, 1, -2, 0]),
};
pub const M_S: Unit = Unit {
    name: "m.s",
    base: Some([0, 1, 1, 0]),
};
pub const PER_SECOND: Unit = Unit {
    name: "1/s",
    base: Some([0, 0, -1, 0]),
};
pub const N_PER_S: Unit = Unit {
    name: "N/s",
    base: Some([1, 1, -3, 0]),
};
pub const N_S_PER_M: Unit = Unit {
    name: "N.s/m",
    base: Some([1, 0, -1, 0]),
};
pub const PER_PASCAL: Unit = Unit {
    name: "1/Pa",
    base: Some([-1, 1, 2, 0]),
};
pub const PA_S_PER_M: Unit = Unit {
    name: "Pa.s/m",
    base: Some([1, -2, -1, 0]),
};
pub const PA_PER_M: Unit = Unit {
    name: "Pa/m",
    base: Some([1, -2, -2, 0]),
};
pub const PA_PER_M_S: Unit = Unit {
    name: "Pa/(m.s)",
    base: Some([1, -2, -3, 0]),
};
pub const A_PER_M: Unit = Unit {
    name: "A/m",
    base: Some([0, -1, 0, 1]),
};
pub const A_PER_M_S: Unit = Unit {
    name: "A/(m.s)",
    base: Some([0, -1, -1, 1]),
};
/// Hunt–Crossley contact damping: force per penetration per speed.
pub const N_S_PER_M2: Unit = Unit {
    name: "N.s/m2",
    base: Some([1, -1, -1, 0]),
};
pub const PA_PER_S: Unit = Unit {
    name: "Pa/s",
    base: Some([1, -1, -3, 0]),
};
/// A frequency (the servo valve's bandwidth).
pub const HERTZ: Unit = Unit {
    name: "Hz",
    base: Some([0, 0, -1, 0]),
};
/// A current's rate (the spool's velocity, in current units).
pub const A_PER_S: Unit = Unit {
    name: "A/s",
    base: Some([0, 0, -1, 1]),
};
/// A current's second derivative (the spool's acceleration).
pub const A_PER_S2: Unit = Unit {
    name: "A/s2",
    base: Some([0, 0, -2, 1]),
};
