//! Numbers in log messages, as an engineer writes them: an SI value with 4
//! significant digits in its display unit (`-0.337 bar`, `12.5 mm`,
//! `20 mA`), times in ms or s (`t = 3.83 ms`, `h = 1 ms`). A refusal that
//! must show the exact value uses [`exact`]: the full SI value, then the
//! readable form.

use crate::table::{Kind, ModelInfo};
use crate::units::display_unit;

/// `x` with 4 significant digits, trailing zeros dropped: plain for
/// 1e-3 <= |x| < 1e4 (`0.337`, `1500`), else scientific (`2.2e9`, `-1.5e-6`).
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e4).contains(&a) {
        let s = format!("{x:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{e}", trim(m));
    }
    // Digits after the point for 4 significant digits (0..=6 here).
    let decimals = (3 - crate::math::log10(a).floor() as i32).max(0) as usize;
    let s = format!("{x:.decimals$}");
    // Rounding can carry into a fifth digit (9999.5 -> "10000"): still exact
    // to 4 digits, and the next decade keeps the plain form.
    trim(&s).to_string()
}

fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// `x` (in the SI `unit`) in its display unit with 4 significant digits:
/// Pa in bar; m, A and m/s in mm, mA and mm/s below 1 of the SI unit
/// (`0.25 m` is `250 mm`, `1.2 m` stays `1.2 m`); s as [`time`]; any
/// other unit as it is.
pub fn quantity(x: f64, unit: &str) -> String {
    if unit == "s" {
        return time(x);
    }
    match display_unit(unit) {
        Some(d) if unit == "Pa" || x.abs() < 1.0 => {
            format!("{} {}", sig(d.factor * x + d.offset), d.name)
        }
        _ if unit == "1" => sig(x),
        _ => format!("{} {unit}", sig(x)),
    }
}

/// A time or a step in seconds: `3.83 ms` below 1 s, `1.5 s` from 1 s on.
pub fn time(t: f64) -> String {
    if t != 0.0 && t.abs() < 1.0 {
        format!("{} ms", sig(t * 1e3))
    } else {
        format!("{} s", sig(t))
    }
}

/// The exact value in SI (the shortest text that reads back to the same
/// f64), then the readable form if it says something else:
/// `-1 Pa (-1e-5 bar)`, `0.31 m (310 mm)`, `1e-7 m3`, `0 Pa`.
pub fn exact(x: f64, unit: &str) -> String {
    let full = if unit == "1" {
        crate::table::fmt_real(x)
    } else {
        format!("{} {unit}", crate::table::fmt_real(x))
    };
    let readable = quantity(x, unit);
    if readable == full || x == 0.0 || !x.is_finite() {
        full
    } else {
        format!("{full} ({readable})")
    }
}

/// [`exact`] for the Real variable `name` of a table, in its declared unit
/// (a name that is not a Real of the table is shown without a unit).
pub fn exact_of<M>(info: &ModelInfo<M>, name: &str, x: f64) -> String {
    match info.by_name(name).map(|v| &v.kind) {
        Some(Kind::Real { unit, .. }) => exact(x, unit),
        _ => exact(x, "1"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig(0.3366156), "0.3366");
        assert_eq!(sig(-3.36615609593794e4), "-3.366e4");
        assert_eq!(sig(1.0), "1");
        assert_eq!(sig(1500.0), "1500");
        assert_eq!(sig(12.5), "12.5");
        assert_eq!(sig(9999.0), "9999");
        assert_eq!(sig(99999.0), "1e5");
        assert_eq!(sig(2.2e9), "2.2e9");
        assert_eq!(sig(1.46e-5), "1.46e-5");
        assert_eq!(sig(-1.5e-6), "-1.5e-6");
        assert_eq!(sig(0.0010000000000000009), "0.001");
        assert_eq!(sig(0.0), "0");
        assert_eq!(sig(f64::NAN), "NaN");
        assert_eq!(sig(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn display_units() {
        assert_eq!(quantity(-3.36615609593794e4, "Pa"), "-0.3366 bar");
        assert_eq!(quantity(1.505e7, "Pa"), "150.5 bar");
        assert_eq!(quantity(0.25, "m"), "250 mm");
        assert_eq!(quantity(-0.1471, "m"), "-147.1 mm");
        assert_eq!(quantity(1.2, "m"), "1.2 m");
        assert_eq!(quantity(0.02, "A"), "20 mA");
        assert_eq!(quantity(0.5, "m/s"), "500 mm/s");
        assert_eq!(quantity(2.408e4, "N"), "2.408e4 N");
        assert_eq!(quantity(590.0, "kg/s"), "590 kg/s");
        assert_eq!(quantity(1e-8, "1"), "1e-8");
    }

    #[test]
    fn times() {
        assert_eq!(time(3.8300000000000005e-3), "3.83 ms");
        assert_eq!(time(0.0010000000000000009), "1 ms");
        assert_eq!(time(1e-5), "0.01 ms");
        assert_eq!(time(1.5), "1.5 s");
        assert_eq!(time(0.0), "0 s");
    }

    #[test]
    fn exact_keeps_every_digit() {
        assert_eq!(exact(0.0, "Pa"), "0 Pa");
        assert_eq!(exact(-1.0, "Pa"), "-1 Pa (-1e-5 bar)");
        assert_eq!(exact(0.31, "m"), "0.31 m (310 mm)");
        assert_eq!(exact(0.1 + 0.2, "m"), "0.30000000000000004 m (300 mm)");
        assert_eq!(exact(1e-7, "m3"), "1e-7 m3");
        assert_eq!(exact(0.5, "1"), "0.5");
        assert_eq!(exact(5e-4, "s"), "0.0005 s (0.5 ms)");
        assert_eq!(exact(2.0, "s"), "2 s");
    }
}
