//! The declared position sensor (`y_resolution`, `y_noise`) and what the
//! implicit law derives from it: the observer's chamber pressures and filter
//! of y, where the valve model is used, and the horizon with full state.
//!
//! With `y_resolution = y_noise = 0` (the defaults: an ideal sensor) nothing
//! here is used and the controller is bit-identical to the one without these
//! parameters. With a real sensor declared and the implicit law, these
//! follow from the declared sensor and valve, none tuned by hand:
//!
//! # 1. The chamber pressures (always, with a real sensor)
//! The law's valve gains G± (2)–(3) take the chamber pressures. Without
//! pressure sensors they were the steady flow balance of the direction of
//! the next command, a jump of about 100 bar between the two directions
//! while the command changes sign; it breaks the loop into the 13 Hz cycle
//! with a valve slower or more damped than the one the law is told (with
//! the plant's own pressures in the law instead, the cycle is gone at
//! 100 Hz). So the observer keeps them as a state
//! ([`crate::implicit::ChamberModel`]): the force from Δ, the common mode
//! from the velocity-free combination of (1a)–(1b), driven by the law's own
//! opening.
//!
//! # 2. The valve model where the static valve cannot follow (ω·h < 1/4)
//! The law's spool model (`valve_bandwidth`) predicts through the lag over
//! `valve_horizon`; the static valve predicts over one sample. Against a
//! true valve of 50–300 Hz, damping 0.5–0.9, while the law is told
//! 100 Hz / 0.7, the static-valve law with the observer settles where the
//! told spool moves a fair part of its way within one sample, and the spool
//! model is then the less robust of the two (it predicts a lag the true
//! valve may not have: the model hurts below 150 Hz at 1 ms). Below, within
//! a sample the spool barely moves (its response to a step after h is
//! ω²h²/2), the static law's one-sample deadbeat asks the valve for what it
//! cannot do, and the spool model is needed. Measured with the sensor
//! declared (36 valve and noise cases per step, 1 µm resolution, 0 and
//! 5 µm noise): the static law settles in all at ω·h ≥ 0.25 (0.4 ms for
//! 100 Hz) and in none at ω·h ≤ 0.13, 23 of 36 fail at ω·h = 0.19; the spool
//! model (y filtered) settles at 0.1 ms to 1 ms in all but the 50 Hz valve
//! (and 75 Hz with damping 0.9 at 1 ms), and at 2 ms in few. So the spool
//! model is used where ω·h < 1/4 ([`VALVE_MODEL_OMEGA_H`]).
//!
//! With full state (the measured pressures and v, the sensor declared) the
//! law reacts to the measured force itself, not to an internal model, and
//! the static valve is the better model only from ω·h ≥ 1
//! ([`VALVE_MODEL_OMEGA_H_FULL_STATE`]), with the exact prediction of
//! [`crate::implicit::predict_exact`] there: measured over the same 36
//! cases, at 2 ms (ω·h = 1.26) the static valve settles in all 36 and the
//! spool model in 24; at 1 ms (0.63) 26 and 24, but the static valve
//! misses the told valve itself (100 Hz / 0.7, 5.9 mA) where the spool
//! model misses only valves faster than told; at 0.5 ms (0.31, Euler
//! prediction) the static valve settles in none and the spool model in 34.
//!
//! # 3. The horizon with full state (with the spool model)
//! The law with the spool model puts σ on the switching law at the end of
//! its horizon H, with the opening following the told lag over it. A true
//! valve faster than told gives more of its opening within H than the law
//! counts on, one slower gives less; the fixed `valve_horizon` of 3 ms is
//! the compromise at one step only. With full state and the sensor declared
//! the horizon is derived from the told valve and the step instead:
//!
//! ```text
//!   H = 2ζ/ω + 1.5·h
//! ```
//!
//! the told spool's lag (the area between a command step and the opening,
//! [`SpoolModel::lag`]; 2.23 ms for 100 Hz / 0.7) and one and a half
//! samples past it: the hold's mean delay h/2 and the sample on which the
//! next command acts. Measured over the grid (true valve 50–300 Hz, damping
//! 0.5–0.9, noise 0–5 µm, 0–1 bar; 432 runs per step): with the fixed 3 ms
//! 414, 414, 414 and 312 meet every target at 0.1, 0.2, 0.5 and 1 ms; with
//! this H 432, 432, 414 and 396. At 1 ms a longer H (4 ms) keeps valves
//! faster than told from the hydraulic oscillator's limit cycle and a
//! shorter one (2 ms) the 50 Hz valve from the 13 Hz cycle; no H serves
//! both there. The coefficient of h, over the 36 valve and noise cases per
//! step: 1 gives 36, 36, 34, 28 of 36; 1.5 gives 36, 36, 34, 32; 2 gives
//! 36, 34, 34, 28. The observer keeps `valve_horizon`: its filter of y is
//! set from the horizon (section 4), and a shorter one passes more noise
//! to u (2.2–2.6 mA at 5 µm, 0.1 and 0.2 ms).
//!
//! # 4. The filter of y, from the declared noise (with the spool model)
//! The observer differentiates y. A first-order filter τ·ẏ_f = y − y_f of
//! a white noise of rms σ_y moves y_f by (y − y_f)·h/τ per sample, a
//! velocity noise of rms σ_y/τ whatever h is. The rounding to a resolution
//! q is not the q/√12 of a uniform rounding error where it matters, near
//! rest: there the measured y steps between two levels, a jump of q that
//! the filter turns into a velocity q/τ at once. So a quantum counts in
//! full: σ_y² = y_noise² + y_resolution². The
//! law with the spool model takes v through the hydraulic stiffness over
//! its horizon H = `valve_horizon`: ∂u/∂v = H·K_h/((H − I1)·G0) (σ̃ moves
//! by H·K_h/S1 per m/s, and the command's slope is (H − I1)·G0/S1; K_h =
//! B·(S1² + S2²)/V0 and G0 at rest in the middle of the stroke, I1 the
//! spool's integral of [`crate::implicit::SpoolModel::integrals`]). Asking
//! the noise to move u by at most u_max/[`U_NOISE_SHARE`] rms gives
//!
//! ```text
//!   τ = σ_y · (∂u/∂v) · U_NOISE_SHARE / u_max
//! ```
//!
//! (1.56 ms for 5 µm rms at 1 µm resolution with the paper's hydraulics
//! and a 100 Hz / 0.7 spool over 3 ms; 0.35 ms for 0.5 µm, 0.31 ms for an
//! exact 1 µm encoder). The law then takes v at t_k
//! through the filter's inverse (`yfilter.rs`). With the static valve (ω·h
//! ≥ 1/4) there is no filter: a sample is then long enough that the noise
//! differentiated over it is small (σ_y/h), and the filter's lag breaks the
//! static law (the controller's README has the measurements). An explicit
//! `y_filter > 0` is used as it is.

use crate::gains::Design;
use crate::implicit::{Hydraulics, SpoolModel};

/// The spool model is used where ω·h is below this (ω = 2π·valve_bandwidth).
pub const VALVE_MODEL_OMEGA_H: f64 = 0.25;

/// The noise may move u by u_max/U_NOISE_SHARE rms.
pub const U_NOISE_SHARE: f64 = 40.0;

/// The declared position sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// Quantization step q [m].
    pub resolution: f64,
    /// White noise rms [m].
    pub noise: f64,
}

impl Sensor {
    /// Whether a real sensor is declared (q > 0 or noise > 0).
    pub fn is_declared(&self) -> bool {
        self.resolution > 0.0 || self.noise > 0.0
    }

    /// σ_y [m]: sqrt(noise² + q²), the noise and one quantum (see the
    /// module's section 4).
    pub fn rms(&self) -> f64 {
        (self.noise * self.noise + self.resolution * self.resolution).sqrt()
    }
}

/// With full state, the spool model is used where ω·h is below this.
pub const VALVE_MODEL_OMEGA_H_FULL_STATE: f64 = 1.0;

/// Whether the spool model is used at the sampling period `h` (observer).
pub fn uses_valve_model(spool: &SpoolModel, h: f64) -> bool {
    spool.omega * h < VALVE_MODEL_OMEGA_H
}

/// Whether the spool model is used at the sampling period `h` (full state).
pub fn full_state_uses_valve_model(spool: &SpoolModel, h: f64) -> bool {
    spool.omega * h < VALVE_MODEL_OMEGA_H_FULL_STATE
}

/// The coefficient of h in the full-state horizon (the module's section 3).
pub const FULL_STATE_HORIZON_SAMPLES: f64 = 1.5;

/// The law's horizon [s] with full state, the sensor declared and the spool
/// model `spool`, at the sampling period `h`: 2ζ/ω + 1.5·h.
pub fn full_state_horizon(spool: &SpoolModel, h: f64) -> f64 {
    spool.lag() + FULL_STATE_HORIZON_SAMPLES * h
}

/// ∂u/∂v [A·s/m] of the law with the spool model over the horizon `horizon`,
/// at rest in the middle of the stroke.
pub fn velocity_sensitivity(
    d: &Design,
    hyd: &Hydraulics,
    spool: &SpoolModel,
    g0: f64,
    horizon: f64,
) -> f64 {
    let k_h = hyd.bulk * (d.s1 * d.s1 + d.s2 * d.s2) / hyd.v0;
    let (i1, _) = spool.integrals(horizon);
    horizon * k_h / ((horizon - i1) * g0)
}

/// τ [s] of the filter of y for the sensor `s`, the law's sensitivity
/// `du_dv` [A·s/m] and the limit `u_max` [A] (0 if it is not finite).
pub fn filter_time(s: &Sensor, du_dv: f64, u_max: f64) -> f64 {
    let tau = s.rms() * du_dv * U_NOISE_SHARE / u_max;
    if tau.is_finite() && tau > 0.0 {
        tau
    } else {
        0.0
    }
}
