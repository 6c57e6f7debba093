//! `y_filter`: the first-order low-pass of the measured y before the implicit
//! law's observer, and the velocity at t_k that the law takes from the
//! filtered estimates.
//!
//! # The filter
//! `τ·ẏ_f = y − y_f`, stepped with the exact factor `1 − exp(−dt/τ)` in each of
//! the observer's sub-steps on the linearly interpolated samples, so it
//! advances once per communication step, together with the observer's
//! catch-up from the last sample to the current one.
//!
//! # Its lag, and the law
//! The observer slides on y_f, not on y. The mechanics it models, (1c) and
//! (1d), are linear, so its estimates are the filtered states: with
//! F(s) = 1/(1 + τs), v̂ ≈ F·v and Δ̂ ≈ F·Δ. The law's σ (6) and its one-step
//! model take v at t_k, and v is where the law is most sensitive: through
//! the hydraulic stiffness over the valve horizon, −H·B·(S1²/V1 + S2²/V2)/S1
//! per m/s. So the law takes v at t_k by inverting F with the nominal
//! model's acceleration (1c) of the filtered motion, not by differentiating y:
//!
//! ```text
//!   v(t_k) = v̂ + τ·v̂',    v̂' = (Δ̂ − b·v̂ − kl·ŷ)/(m + m0)        F⁻¹ = 1 + τs, (1c)
//! ```
//!
//! Δ̂ is used as it is: the law with a spool tolerates its lag, and a lead of
//! Δ̂ from the model's Ė makes it limit-cycle (the controller's README has
//! the measurements).

use crate::observer::{ObserverParams, ObserverState};
use fmi_layer::math;

/// The exact factor of one step `dt` of the filter with time constant `tau`:
/// `y_f += gain·(y − y_f)`.
pub fn gain(tau: f64, dt: f64) -> f64 {
    -math::exp_m1(-dt / tau)
}

/// The velocity at the sample from the estimates of the filtered motion:
/// `v̂ + τ·(Δ̂ − b·v̂ − kl·ŷ)/(m + m0)` (1c).
pub fn velocity(obs: &ObserverState, p: &ObserverParams, tau: f64) -> f64 {
    let v_dot = (obs.delta - p.b * obs.v_hat - p.kl * obs.y_hat) / p.mass; // (1c)
    obs.v_hat + tau * v_dot
}
