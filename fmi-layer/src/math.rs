//! The elementary functions of the code that runs inside an FMU, from the
//! `libm` crate (pure Rust: FreeBSD's msun, musl's `tanh`) instead of the
//! system's C library.
//!
//! Why: `f64::powf`, `exp`, `exp_m1`, `ln`, `log10`, `tanh`, `sin`, `cos`
//! call the libm of the system the binary runs on (glibc's, whose `pow`,
//! `exp` and `log` changed in 2.28; mingw-w64's or the UCRT's on Windows),
//! and those differ in the last bits of some results, which a closed loop
//! with a switching law grows. Through this module every platform runs the
//! same Rust code, so an FMU gives the same bits everywhere. The operations
//! that are exact by definition (`+ − × ÷`, `sqrt`, `abs`, `floor`,
//! `round`, and `powi(2)`, which LLVM turns into one multiplication) are
//! the same everywhere already and stay as they are; nothing relies on a
//! fused multiply-add (Rust never contracts `a·b + c`, and no FMU code
//! calls `mul_add`).
//!
//! The figures (`docs/libm.md`; callgrind, on a 2-vCPU AMD EPYC VM, Debian
//! 12, glibc 2.36): within 1 ulp of the exact value (glibc: 0.52 ulp;
//! `tanh` 2 ulp in both); one call 44 to 81 instructions, `pow` 264
//! (glibc: 39 to 89, `pow` 125). Every doStep of the plant and the
//! controller costs the same or up to 5 % fewer instructions than with the
//! system's libm, once the plant's step-size control took `exp` of logs
//! instead of two `pow` (`fmu-plant/src/solver.rs`, `pi_quotient`).
//!
//! Every model crate and the layer itself call these, never the `f64`
//! methods; `tests/test_libm.py` checks that no shipped binary links the
//! system's libm.

/// `x^y` (`f64::powf`).
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// `e^x` (`f64::exp`).
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// `e^x − 1`, accurate near 0 (`f64::exp_m1`).
#[inline]
pub fn exp_m1(x: f64) -> f64 {
    libm::expm1(x)
}

/// The natural logarithm (`f64::ln`).
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// The base-10 logarithm (`f64::log10`).
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// The hyperbolic tangent (`f64::tanh`).
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// The cosine of `x` in radians (`f64::cos`).
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// The sine of `x` in radians (`f64::sin`).
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// `(sin x, cos x)` in one argument reduction (`f64::sin_cos`): the bits
/// of [`sin`] and [`cos`].
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each function's bits at an argument where the libm crate's result is
    /// not glibc 2.36's (which is in the comment): the module computes the
    /// libm crate's results on every platform, and a call that went to the
    /// system's libm, or a libm crate whose results changed, fails here.
    /// The arguments are from `fmu-bench libm`'s draws.
    #[test]
    fn results_are_the_libm_crates_on_every_platform() {
        let cases: [(&str, f64, u64); 8] = [
            // glibc 2.36: 0x4016a527235c072b
            (
                "pow",
                pow(53.77285533421809, 0.43506925461711576),
                0x4016a527235c072c,
            ),
            // 0x3b87faf4f8092c41
            ("exp", exp(-48.80880586417564), 0x3b87faf4f8092c42),
            // 0xbfc0f57856a7bc55
            ("exp_m1", exp_m1(-0.142129567913252), 0xbfc0f57856a7bc56),
            // 0xbfd4fd2f5c3b635f
            ("ln", ln(0.7203967434954514), 0xbfd4fd2f5c3b6360),
            // 0xbfe8340cc4f061db
            ("cos", cos(2.428517409323181), 0xbfe8340cc4f061dc),
            // 0xbfe7d3f1fd77d9b9
            ("sin", sin(3.981561350285189), 0xbfe7d3f1fd77d9b8),
            // 0xbfdfad38bcc2a61c
            ("tanh", tanh(-0.5425921366629772), 0xbfdfad38bcc2a61e),
            // 0x3fcc524a043834b8
            ("log10", log10(1.6644136348101262), 0x3fcc524a043834ba),
        ];
        for (name, got, want) in cases {
            assert_eq!(got.to_bits(), want, "{name}: {got:e}");
        }
    }

    /// `sin_cos` gives the bits of `sin` and `cos` (the controller's spool
    /// transition uses it), over the arguments the models use and beyond.
    #[test]
    fn sin_cos_is_sin_and_cos() {
        let mut z: u64 = 1;
        for _ in 0..100_000 {
            z = z.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let x = ((z >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 200.0;
            let (s, c) = sin_cos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(x).to_bits(), cos(x).to_bits()),
                "{x:e}"
            );
        }
    }
}
