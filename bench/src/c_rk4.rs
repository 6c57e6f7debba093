//! The hand-written C baseline of the doStep benchmark (`bench/c/rk4_plant.c`,
//! eqs. (1)–(3) and a classical fixed-step RK4, compiled by `build.rs` with
//! the system's gcc): the open-loop case of [`crate::open_loop_fmi`] with
//! `sub` RK4 steps of h/sub per communication step.

use crate::OpenLoop;
use fmu_plant::P_START_DEFAULT;
use std::time::Instant;

unsafe extern "C" {
    fn rk4_plant_open_loop(h: f64, n: libc::c_long, sub: libc::c_long, x: *mut f64);
}

/// `n` communication steps of `h`, `sub` RK4 steps each, from the default
/// start; the final `[P1, P2, v, y]` and the wall time.
pub fn open_loop_c(h: f64, n: usize, sub: usize) -> OpenLoop {
    let mut x = [P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0];
    let t0 = Instant::now();
    // SAFETY: `x` holds the 4 values the function reads and writes.
    unsafe { rk4_plant_open_loop(h, n as libc::c_long, sub as libc::c_long, x.as_mut_ptr()) };
    let secs = t0.elapsed().as_secs_f64();
    OpenLoop {
        secs,
        x,
        steps: (n * sub) as u64,
        rejected: 0,
        rhs: (4 * n * sub) as u64,
    }
}

/// The reference of the open-loop case at communication step `h`: the same
/// C RK4 at 1e-7 s (u held over each communication step), to t = 1 s.
pub fn reference(h: f64) -> [f64; 4] {
    let n = (1.0 / h).round() as usize;
    open_loop_c(h, n, (h / 1e-7).round() as usize).x
}
