//! SI units shared by the models, with their base-unit exponents `[kg, m, s, A]`,
//! and the display units an engineer reads them in: the `<UnitDefinitions>` of
//! both versions' modelDescriptions, FMI 2.0's and FMI 3.0's.

use crate::table::Unit;

/// A `<DisplayUnit>`: `display = factor * value + offset` (FMI 2.0, 2.2.2;
/// FMI 3.0's has the same two, and `inverse`, which the layer does not write).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnit {
    /// The display unit's symbol, e.g. `bar`.
    pub name: &'static str,
    /// The factor from the unit to the display unit.
    pub factor: f64,
    /// The offset added after the factor.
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

/// `A`: Ampere, the SI base unit of electric current.
pub const AMPERE: Unit = Unit {
    name: "A",
    base: Some([0, 0, 0, 1]),
};
/// `m/s`: Metres per second: a velocity; SI base m s-1.
pub const M_PER_S: Unit = Unit {
    name: "m/s",
    base: Some([0, 1, -1, 0]),
};
/// `N`: Newton: a force; SI base kg m s-2.
pub const NEWTON: Unit = Unit {
    name: "N",
    base: Some([1, 1, -2, 0]),
};
/// `Pa`: Pascal: a pressure; SI base kg m-1 s-2.
pub const PASCAL: Unit = Unit {
    name: "Pa",
    base: Some([1, -1, -2, 0]),
};
/// `kg`: Kilogram, the SI base unit of mass.
pub const KG: Unit = Unit {
    name: "kg",
    base: Some([1, 0, 0, 0]),
};
/// `m2`: Square metres: an area; SI base m2.
pub const M2: Unit = Unit {
    name: "m2",
    base: Some([0, 2, 0, 0]),
};
/// `m3`: Cubic metres: a volume; SI base m3.
pub const M3: Unit = Unit {
    name: "m3",
    base: Some([0, 3, 0, 0]),
};
/// `kg/s`: Kilograms per second: a mass flow; SI base kg s-1.
pub const KG_PER_S: Unit = Unit {
    name: "kg/s",
    base: Some([1, 0, -1, 0]),
};
/// `N/m`: Newtons per metre: a stiffness; SI base kg s-2.
pub const N_PER_M: Unit = Unit {
    name: "N/m",
    base: Some([1, 0, -2, 0]),
};
/// `m3/(s.A.Pa0.5)`: A servo valve's flow gain: cubic metres per second, per ampere, per square
/// root of a pascal; fractional exponents (kg-1/2 m7/2 A-1), so no `<BaseUnit>`.
pub const FLOW_GAIN: Unit = Unit {
    name: "m3/(s.A.Pa0.5)",
    base: None,
};
/// `m3/(s.Pa)`: Cubic metres per second per pascal: a flow per pressure (leakage) coefficient; SI
/// base kg-1 m4 s.
pub const M3_PER_S_PA: Unit = Unit {
    name: "m3/(s.Pa)",
    base: Some([-1, 4, 1, 0]),
};
/// `1/A`: Per ampere: the inverse of a current; SI base A-1.
pub const PER_AMPERE: Unit = Unit {
    name: "1/A",
    base: Some([0, 0, 0, -1]),
};
/// `m`: Metre, the SI base unit of length.
pub const METRE: Unit = Unit {
    name: "m",
    base: Some([0, 1, 0, 0]),
};
/// `m3/s`: Cubic metres per second: a volume flow; SI base m3 s-1.
pub const M3_PER_S: Unit = Unit {
    name: "m3/s",
    base: Some([0, 3, -1, 0]),
};
/// `s`: Second, the SI base unit of time.
pub const SECOND: Unit = Unit {
    name: "s",
    base: Some([0, 0, 1, 0]),
};
/// `1`: One: a dimensionless quantity (ratios, gains, counts); SI base 1.
pub const ONE: Unit = Unit {
    name: "1",
    base: Some([0, 0, 0, 0]),
};
/// `m/s2`: Metres per second squared: an acceleration; SI base m s-2.
pub const M_PER_S2: Unit = Unit {
    name: "m/s2",
    base: Some([0, 1, -2, 0]),
};
/// `m.s`: Metre seconds: the time integral of a position (an integrator's state); SI base m s.
pub const M_S: Unit = Unit {
    name: "m.s",
    base: Some([0, 1, 1, 0]),
};
/// `1/s`: Per second: a rate or an inverse time constant; SI base s-1.
pub const PER_SECOND: Unit = Unit {
    name: "1/s",
    base: Some([0, 0, -1, 0]),
};
/// `N/s`: Newtons per second: a force's rate; SI base kg m s-3.
pub const N_PER_S: Unit = Unit {
    name: "N/s",
    base: Some([1, 1, -3, 0]),
};
/// `N.s/m`: Newton seconds per metre: a viscous damping; SI base kg s-1.
pub const N_S_PER_M: Unit = Unit {
    name: "N.s/m",
    base: Some([1, 0, -1, 0]),
};
/// `1/Pa`: Per pascal: a compressibility; SI base kg-1 m s2.
pub const PER_PASCAL: Unit = Unit {
    name: "1/Pa",
    base: Some([-1, 1, 2, 0]),
};
/// `Pa.s/m`: Pascal seconds per metre: a pressure per velocity gain; SI base kg m-2 s-1.
pub const PA_S_PER_M: Unit = Unit {
    name: "Pa.s/m",
    base: Some([1, -2, -1, 0]),
};
/// `Pa/m`: Pascals per metre: a pressure per position gain; SI base kg m-2 s-2.
pub const PA_PER_M: Unit = Unit {
    name: "Pa/m",
    base: Some([1, -2, -2, 0]),
};
/// `Pa/(m.s)`: Pascals per metre second: a pressure per integrated position gain; SI base kg m-2
/// s-3.
pub const PA_PER_M_S: Unit = Unit {
    name: "Pa/(m.s)",
    base: Some([1, -2, -3, 0]),
};
/// `A/m`: Amperes per metre: a current per position gain; SI base m-1 A.
pub const A_PER_M: Unit = Unit {
    name: "A/m",
    base: Some([0, -1, 0, 1]),
};
/// `A/(m.s)`: Amperes per metre second: a current per integrated position gain; SI base m-1 s-1 A.
pub const A_PER_M_S: Unit = Unit {
    name: "A/(m.s)",
    base: Some([0, -1, -1, 1]),
};
/// `N.s/m2`: Newton seconds per square metre: the Hunt–Crossley contact damping, force per
/// penetration per speed; SI base kg m-1 s-1.
pub const N_S_PER_M2: Unit = Unit {
    name: "N.s/m2",
    base: Some([1, -1, -1, 0]),
};
/// `Pa/s`: Pascals per second: a pressure's rate; SI base kg m-1 s-3.
pub const PA_PER_S: Unit = Unit {
    name: "Pa/s",
    base: Some([1, -1, -3, 0]),
};
/// `Hz`: Hertz: a frequency (the servo valve's bandwidth); SI base s-1.
pub const HERTZ: Unit = Unit {
    name: "Hz",
    base: Some([0, 0, -1, 0]),
};
/// `A/s`: Amperes per second: a current's rate (the spool's velocity, in current units); SI base
/// s-1 A.
pub const A_PER_S: Unit = Unit {
    name: "A/s",
    base: Some([0, 0, -1, 1]),
};
/// `A/s2`: Amperes per second squared: a current's second derivative (the spool's acceleration); SI
/// base s-2 A.
pub const A_PER_S2: Unit = Unit {
    name: "A/s2",
    base: Some([0, 0, -2, 1]),
};
