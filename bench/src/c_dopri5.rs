//! The anchor of the doStep benchmark: `bench/c/dopri5_plant.c`, eqs. (1)–(3)
//! and the plant FMU's Dormand–Prince 5(4) written again in plain C (compiled
//! by `build.rs` with the system's gcc), the open-loop case of
//! [`crate::open_loop_fmi`] at the FMU's default tolerances.
//!
//! The C code calls the FMU's elementary functions for its step-size control
//! (`fmi_layer::math`, the Rust `libm` crate), defined here: with the
//! system's `exp` and `log`, a step size would differ in its last bit now
//! and then, and so would every later bit of the state.

use crate::OpenLoop;
use fmu_plant::P_START_DEFAULT;
use std::time::Instant;

unsafe extern "C" {
    fn dopri5_plant_open_loop(
        h: f64,
        n: libc::c_long,
        x: *mut f64,
        counts: *mut libc::c_long,
    ) -> libc::c_int;
    fn dopri5_plant_rhs(u: f64, x: *const f64, f: *mut f64);
}

/// `exp` of the FMU, for the C code.
#[unsafe(no_mangle)]
pub extern "C" fn fmu_bench_exp(x: f64) -> f64 {
    fmi_layer::math::exp(x)
}

/// `ln` of the FMU, for the C code.
#[unsafe(no_mangle)]
pub extern "C" fn fmu_bench_ln(x: f64) -> f64 {
    fmi_layer::math::ln(x)
}

/// `pow` of the FMU, for the C code.
#[unsafe(no_mangle)]
pub extern "C" fn fmu_bench_pow(x: f64, y: f64) -> f64 {
    fmi_layer::math::pow(x, y)
}

/// `n` communication steps of `h` from the default start; the final
/// `[P1, P2, v, y]`, the wall time and the integrator's counts.
pub fn open_loop_c(h: f64, n: usize) -> Result<OpenLoop, String> {
    let mut x = [P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0];
    let mut counts: [libc::c_long; 3] = [0; 3];
    let t0 = Instant::now();
    // SAFETY: `x` holds the 4 values and `counts` the 3 the function writes.
    let rc = unsafe {
        dopri5_plant_open_loop(h, n as libc::c_long, x.as_mut_ptr(), counts.as_mut_ptr())
    };
    let secs = t0.elapsed().as_secs_f64();
    if rc != 0 {
        return Err(format!("the C DOPRI5 failed (h = {h} s, {n} steps)"));
    }
    Ok(OpenLoop {
        secs,
        x,
        steps: counts[0] as u64,
        rejected: counts[1] as u64,
        rhs: counts[2] as u64,
    })
}

/// The C right-hand side (out of line) at `x` with the open-loop case's
/// kl and d.
pub fn rhs(u: f64, x: &[f64; 4]) -> [f64; 4] {
    let mut f = [0.0; 4];
    // SAFETY: arrays of the 4 values the function reads and writes.
    unsafe { dopri5_plant_rhs(u, x.as_ptr(), f.as_mut_ptr()) };
    f
}
