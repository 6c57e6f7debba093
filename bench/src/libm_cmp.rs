//! The FMUs' elementary functions (`fmi_layer::math`, the `libm` crate)
//! against the `f64` methods of the standard library (the system's libm:
//! glibc on the build machines), on random arguments in the ranges the
//! models use: how many results differ and by how many units in the last
//! place (`fmu-bench libm`), and the calls whose instructions
//! `scripts/libm-counts.sh math` counts (`fmu-bench count math
//! std|libm|none CASE N`).

use fmi_layer::math;
use std::hint::black_box;

/// One function on one argument range.
pub struct Case {
    /// The function's name in `fmi_layer::math`.
    pub name: &'static str,
    /// Where the models call it, and the argument range drawn from.
    pub range: &'static str,
    /// The standard library's (system libm) and the libm crate's function
    /// of the drawn arguments.
    pub std: fn(f64, f64) -> f64,
    pub libm: fn(f64, f64) -> f64,
    /// The arguments `(x, y)` (y unused by the one-argument functions) from
    /// two uniforms in [0, 1).
    pub draw: fn(f64, f64) -> (f64, f64),
}

fn log_uniform(u: f64, lo: f64, hi: f64) -> f64 {
    (lo.ln() + u * (hi.ln() - lo.ln())).exp()
}

/// The cases: every function of `fmi_layer::math` in the ranges the FMUs use.
pub const CASES: &[Case] = &[
    Case {
        name: "pow",
        range: "plant, entrained air: (P_ATM/p)^(1/n), p in [1e3, 3e6] Pa, n in [1, 3]",
        std: f64::powf,
        libm: math::pow,
        draw: |u, v| (1e5 / log_uniform(u, 1e3, 3e6), 1.0 / (1.0 + 2.0 * v)),
    },
    Case {
        name: "pow",
        range: "plant, first step size of an integration: (0.01/d)^0.2, base in [1e-12, 1e12]",
        std: f64::powf,
        libm: math::pow,
        draw: |u, _| (log_uniform(u, 1e-12, 1e12), 0.2),
    },
    Case {
        name: "exp",
        range: "controller's spool transition, Dahlquist, plant's step-size control: x in [-50, 1]",
        std: |x, _| x.exp(),
        libm: |x, _| math::exp(x),
        draw: |u, _| (-50.0 + 51.0 * u, 0.0),
    },
    Case {
        name: "exp_m1",
        range: "controller's filters: -dt/tau, |x| in [1e-8, 1]",
        std: |x, _| x.exp_m1(),
        libm: |x, _| math::exp_m1(x),
        draw: |u, _| (-log_uniform(u, 1e-8, 1.0), 0.0),
    },
    Case {
        name: "ln",
        range: "plant's sensor noise (Box-Muller): x in (0, 1)",
        std: |x, _| x.ln(),
        libm: |x, _| math::ln(x),
        draw: |u, _| (u.max(f64::MIN_POSITIVE), 0.0),
    },
    Case {
        name: "ln",
        range: "plant, step-size control (err^0.17/facold^0.04 as exp of logs): x in [1e-12, 1e4]",
        std: |x, _| x.ln(),
        libm: |x, _| math::ln(x),
        draw: |u, _| (log_uniform(u, 1e-12, 1e4), 0.0),
    },
    Case {
        name: "cos",
        range: "sensor noise, spool transition: x in [0, 2pi]",
        std: |x, _| x.cos(),
        libm: |x, _| math::cos(x),
        draw: |u, _| (2.0 * std::f64::consts::PI * u, 0.0),
    },
    Case {
        name: "sin",
        range: "spool transition: x in [0, 2pi]",
        std: |x, _| x.sin(),
        libm: |x, _| math::sin(x),
        draw: |u, _| (2.0 * std::f64::consts::PI * u, 0.0),
    },
    Case {
        name: "tanh",
        range: "controller's tanh switching: |x| in [1e-6, 20], either sign",
        std: |x, _| x.tanh(),
        libm: |x, _| math::tanh(x),
        draw: |u, v| (log_uniform(u, 1e-6, 20.0).copysign(v - 0.5), 0.0),
    },
    Case {
        name: "log10",
        range: "log messages' number format: x in [1e-3, 1e4]",
        std: |x, _| x.log10(),
        libm: |x, _| math::log10(x),
        draw: |u, _| (log_uniform(u, 1e-3, 1e4), 0.0),
    },
];

/// SplitMix64: the uniforms of the draws (fixed seed: the same arguments on
/// every run).
pub struct Uniform(u64);

impl Uniform {
    pub fn new(seed: u64) -> Uniform {
        Uniform(seed)
    }

    /// A uniform in [0, 1) from 53 bits.
    pub fn draw(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

/// The distance of `a` and `b` in units in the last place: the number of
/// doubles between them (0 for equal bits; `u64::MAX` if either is NaN).
pub fn ulps(a: f64, b: f64) -> u64 {
    if a.is_nan() || b.is_nan() {
        return u64::MAX;
    }
    // Doubles in order as integers: the negative ones mirrored below 0.
    let key = |x: f64| {
        let i = x.to_bits() as i64;
        if i < 0 { i64::MIN - i } else { i }
    };
    key(a).abs_diff(key(b))
}

/// What `n` draws of one case gave.
#[derive(Debug, Clone, PartialEq)]
pub struct Agreement {
    pub n: usize,
    /// Draws whose results differ in any bit.
    pub differ: usize,
    /// The largest distance in ulps, and the arguments where it occurred.
    pub max_ulps: u64,
    pub worst: (f64, f64),
}

/// `n` draws of `case` (seed `seed`): the libm crate's results against the
/// system's.
pub fn agreement(case: &Case, n: usize, seed: u64) -> Agreement {
    let mut r = Uniform::new(seed);
    let mut a = Agreement {
        n,
        differ: 0,
        max_ulps: 0,
        worst: (f64::NAN, f64::NAN),
    };
    for _ in 0..n {
        let (x, y) = (case.draw)(r.draw(), r.draw());
        let d = ulps((case.std)(x, y), (case.libm)(x, y));
        if d > 0 {
            a.differ += 1;
        }
        if d > a.max_ulps {
            a.max_ulps = d;
            a.worst = (x, y);
        }
    }
    a
}

/// Which implementation `count math` calls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Impl {
    Std,
    Libm,
    /// Neither: the loop and the argument reads alone (subtract it).
    None,
}

/// The arguments of `calls`: a fixed table read in a cycle, so the draws
/// cost the same for any number of calls.
pub fn table(case: &Case) -> Vec<(f64, f64)> {
    let mut r = Uniform::new(1);
    (0..4096).map(|_| (case.draw)(r.draw(), r.draw())).collect()
}

/// `n` calls of one implementation of `case` on the cycled `args`; the sum
/// of the results (kept, so that no call is optimized away).
pub fn calls(case: &Case, which: Impl, args: &[(f64, f64)], n: usize) -> f64 {
    let f = match which {
        Impl::Std => case.std,
        Impl::Libm => case.libm,
        Impl::None => |x: f64, _: f64| x,
    };
    let f = black_box(f);
    let mut s = 0.0;
    for i in 0..n {
        let (x, y) = args[i % args.len()];
        s += f(black_box(x), black_box(y));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ulps_counts_the_doubles_between() {
        assert_eq!(ulps(1.0, 1.0), 0);
        assert_eq!(ulps(1.0, 1.0 + f64::EPSILON), 1);
        assert_eq!(ulps(-1.0, -1.0 - 2.0 * f64::EPSILON), 2);
        // Across 0, where +0 and -0 are one point: the smallest
        // subnormals of either sign are 2 apart.
        assert_eq!(ulps(-f64::from_bits(1), f64::from_bits(1)), 2);
        assert_eq!(ulps(-0.0, 0.0), 0);
        assert_eq!(ulps(f64::NAN, 1.0), u64::MAX);
    }

    #[test]
    fn every_draw_is_in_its_range_and_finite() {
        for c in CASES {
            let mut r = Uniform::new(7);
            for _ in 0..10_000 {
                let (x, y) = (c.draw)(r.draw(), r.draw());
                let (a, b) = ((c.std)(x, y), (c.libm)(x, y));
                assert!(a.is_finite() && b.is_finite(), "{} at {x}, {y}", c.name);
            }
        }
    }
}
