//! The declared position sensor (`y_resolution`, `y_noise`) and what the
//! implicit law derives from it: the observer's chamber pressures, the
//! law's own sampling period, and its horizon with the observer.
//!
//! With `y_resolution = y_noise = 0` (the defaults: an ideal sensor) nothing
//! here is used and the controller is bit-identical to the one without these
//! parameters. With a real sensor declared and the implicit law, three things
//! follow from the declared sensor, the valve and the nominal plant, none
//! tuned by hand:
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
//! # 2. The law's sampling period (with a valve declared)
//! The implicit law puts σ on the switching law one sample ahead. With the
//! static valve that asks the valve for its whole opening within a sample,
//! which it gives only where the told spool responds within one:
//! ω·T ≥ θ. Below, the spool model predicted through the lag over a fixed
//! horizon (`valve_horizon`, 3 ms), with a filter of y set from the declared
//! noise, and that model is fragile against the true valve: one faster than
//! told gives more of its opening within the horizon than the law counts
//! on, one slower less, and no horizon serves the range 0.5×–3× of the told
//! bandwidth at 1 ms (docs/encoder-grid.md has the sweep). So with a real
//! sensor declared the law samples at the shortest multiple of the
//! communication step h that meets the condition, T = n·h with
//!
//! ```text
//!   n = ceil(θ / (ω·h)),   θ = 1/4 with the observer, 1 with full state
//! ```
//!
//! and holds its command over the n steps, as a digital controller whose
//! sampling period is set by its actuator; the observer consumes y at the
//! law's samples (its catch-up runs over T, with y interpolated between
//! them). With full state θ = 1 (1.59 ms for a 100 Hz spool), since the
//! law reacts to the measured force itself, and the static valve is its
//! model; with the observer θ = 1/4 (0.40 ms), the observer's y being the
//! noisy one the law must not follow sample by sample. The thresholds are
//! those measured for the static valve at the steps themselves (with the
//! observer it settled in all of 36 valve and noise cases from ω·h = 1/4
//! and in none at ω·h ≤ 0.13; with full state in all at ω·h = 1.26 and not
//! at 0.63). Steps of h ≥ T keep n = 1. Both predict with the exact
//! solution of the linearized model ([`crate::implicit::predict_exact`]).
//!
//! # 3. The horizon with the observer: half a hydraulic period
//! Putting σ on the switching law one sample ahead gives the loop its whole
//! gain within T. With the observer, whose estimates lag the plant (it
//! consumes y at the law's samples and interpolates between them) and a
//! valve that lags its command, that gain at the rod-on-oil oscillator,
//! ω_h = √(K_h/(m + m0)) with K_h = B·(S1²/V1 + S2²/V2) (1a)–(1c), about
//! 850–900 rad/s, drives a limit cycle at 2 ms (144 Hz with lightly damped
//! valves near it, 5–8 Hz with the 50 Hz valve). So the law puts σ on the
//! switching law at t_k + H with
//!
//! ```text
//!   H = max(T, π/ω_h(y_k))     half the oscillator's period at the current y
//! ```
//!
//! predicting through the told spool's lag (the command held over H, the
//! opening following the spool model from its state). Half a period is the
//! shortest span over which one held command does not fight the
//! oscillator's own swing: the time-optimal control of an oscillator under
//! a bounded input holds each extreme for π/ω (Pontryagin, Boltyanskii,
//! Gamkrelidze & Mishchenko, *The Mathematical Theory of Optimal
//! Processes*, 1962, the harmonic oscillator). Measured (36 valve and noise
//! cases per step, h = 0.1 to 4 ms): H = c·π/ω_h(y_k) meets the targets in
//! all of them for c = 1, and loses cases at c = 0.95 (from 2.5 ms) and at
//! c = 1.03 (at 0.2 ms); the mid-stroke ω_h instead of that at y_k (at
//! y_ref = 0.2 m the period is 5.7 % longer) needs c = 1.05. The static
//! valve over H does not work (0 of 36 at 0.1 ms): the spool model is what
//! lets the longer horizon count on the opening the valve will give.
//!
//! The declared noise and resolution set nothing beyond these switches: the
//! law meets the targets over the whole grid of encoder noise (0–5 µm rms
//! at 1 µm) alike.

use crate::implicit::SpoolModel;

/// ω·T of the law's sampling period with the observer.
pub const LAW_OMEGA_T: f64 = 0.25;

/// ω·T of the law's sampling period with full state.
pub const LAW_OMEGA_T_FULL_STATE: f64 = 1.0;

/// n, the communication steps of `h` per sample of the law with the told
/// spool `spool` (the module's section 2): ceil(θ/(ω·h)), at least 1.
pub fn law_samples(spool: &SpoolModel, h: f64, observer: bool) -> u64 {
    let theta = if observer {
        LAW_OMEGA_T
    } else {
        LAW_OMEGA_T_FULL_STATE
    };
    // A hair under, so that an exact multiple is not rounded up.
    let n = (theta / (spool.omega * h) * (1.0 - 1e-12)).ceil();
    if n.is_finite() && n > 1.0 {
        n as u64
    } else {
        1
    }
}
