//! The sliding-mode observer (25)–(29).
//!
//! # Equivalent output injection
//! Taken literally, (29) gives z2 − v̂ = L3·sign(y − ŷ), so sign(z2 − v̂) in (26)
//! and (28) would be sign(y − ŷ) and the cascade would collapse. The proof
//! (30)–(36) uses the *equivalent* value of each output, the average of the
//! switching expression while the stage before slides. It is produced here by
//! Utkin's equivalent-control method: a first-order low-pass filter of the
//! paper's output expressions (Utkin, *Sliding Modes in Control and
//! Optimization*, 1992, ch. 2; Utkin, Guldner & Shi, *Sliding Mode Control in
//! Electro-Mechanical Systems*, 2009, §3.2):
//!
//! ```text
//!   τ_z2·ż2 = v̂ + L3·sign(y − ŷ) − z2                (29)
//!   τ_z1·ż1 = Δ + (m+m0)·L2·sign(z2 − v̂) − z1        (28)
//! ```
//!
//! Sliding on ŷ = y makes z2 → v + d (33); sliding on v̂ = z2 makes
//! z1 → E + b·d − δkl·y (36); Δ follows z1 by (25).
//!
//! # Discretisation
//! Each sign(·) of (25)–(27) is discretised by the implicit (backward) Euler
//! scheme for differential inclusions of Acary & Brogliato (*Implicit Euler
//! numerical scheme and chattering-free implementation of sliding mode
//! systems*, Systems & Control Letters 59, 2010): for x' ∈ f − L·Sgn(x) the step
//! is x⁺ = x + dt·f − dt·L·s with s = sat((x + dt·f)/(dt·L)). While sliding,
//! s is exactly the discrete equivalent injection, so the stages do not
//! chatter and stay stable for any step; before sliding it is the paper's
//! ±L. The smooth terms are explicit. The stages are updated in cascade order
//! (27) → (29) → (26) → (28) → (25), each using the newest values of the one
//! before. Explicit Euler of the same cascade chatters by L·dt per step and,
//! with the measurement held over a communication step, locks into sub-step
//! patterns that corrupt the filtered equivalent values.
//!
//! The caller feeds y linearly interpolated between two samples, so the
//! observer does not see the staircase of a held measurement.
//!
//! # With the implicit law
//! [`ObserverState::step_with`] adds the nominal model's Ė under the held
//! command, valve − stiffness·v̂ ([`EModel`]), as a known drift of (25), so
//! that Δ follows the command at once and the injection corrects only the
//! model's error; the plain [`ObserverState::step`] is the paper's observer,
//! for which E's dynamics are unknown. The controller's README derives it.

use crate::implicit::EModel;
use crate::laws::saturate;
use fmi_layer::math;

/// Observer gains, filter time constants and the nominal model used in (26).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverParams {
    /// L1 [N/s], gain of (25).
    pub l1: f64,
    /// L2 [m/s²], gain of (26).
    pub l2: f64,
    /// L3 [m/s], gain of (27).
    pub l3: f64,
    /// Time constant of the filter producing z2 (29) [s].
    pub tau_z2: f64,
    /// Time constant of the filter producing z1 (28) [s].
    pub tau_z1: f64,
    /// Nominal moving mass m + m0 [kg].
    pub mass: f64,
    /// Nominal friction b [N·s/m].
    pub b: f64,
    /// Nominal spring kl [N/m].
    pub kl: f64,
}

/// The paper's gains with this crate's default filter time constants.
impl Default for ObserverParams {
    fn default() -> Self {
        ObserverParams {
            l1: 1e7,
            l2: 3000.0,
            l3: 30.0,
            tau_z2: TAU_Z2_DEFAULT,
            tau_z1: TAU_Z1_DEFAULT,
            mass: 70.0,
            b: 590.0,
            kl: 125_000.0,
        }
    }
}

/// Default τ_z2 [s].
pub const TAU_Z2_DEFAULT: f64 = 3e-5;
/// Default τ_z1 [s].
pub const TAU_Z1_DEFAULT: f64 = 3e-5;

/// The observer's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverState {
    /// ŷ [m], estimate of y.
    pub y_hat: f64,
    /// v̂ [m/s], estimate of v + d.
    pub v_hat: f64,
    /// Δ [N], estimate of E + b·d − δkl·y.
    pub delta: f64,
    /// z2 [m/s] (29), equivalent value of v̂ + L3·sign(y − ŷ): estimate of v + d.
    pub z2: f64,
    /// z1 [N] (28), equivalent value of Δ + (m+m0)·L2·sign(z2 − v̂).
    pub z1: f64,
}

/// The discrete injections of one step: the values in [−1, 1] that stand
/// for sign(·) in (25), (26) and (27).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Injections {
    /// For sign(z1 − Δ) in (25).
    pub s1: f64,
    /// For sign(z2 − v̂) in (26).
    pub s2: f64,
    /// For sign(y − ŷ) in (27).
    pub s3: f64,
}

/// Per-step constants, computed once per communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepFactors {
    /// The internal step [s].
    pub dt: f64,
    /// 1 − exp(−dt/τ_z2): exact discretisation of the z2 filter.
    pub alpha_z2: f64,
    /// 1 − exp(−dt/τ_z1).
    pub alpha_z1: f64,
}

impl ObserverParams {
    /// The factors for internal step `dt`.
    pub fn factors(&self, dt: f64) -> StepFactors {
        StepFactors {
            dt,
            alpha_z2: -math::exp_m1(-dt / self.tau_z2),
            alpha_z1: -math::exp_m1(-dt / self.tau_z1),
        }
    }
}

impl ObserverState {
    /// The state at t = 0: ŷ, v̂, Δ as given, z2 = v̂ and z1 = Δ (no injection yet).
    pub fn start(y_hat: f64, v_hat: f64, delta: f64) -> ObserverState {
        ObserverState {
            y_hat,
            v_hat,
            delta,
            z2: v_hat,
            z1: delta,
        }
    }

    /// One step of length `f.dt` towards the measurement `y` (its value at the
    /// end of the step).
    pub fn step(&mut self, p: &ObserverParams, y: f64, f: &StepFactors) {
        self.step_with(p, y, f, &EModel::default());
    }

    /// [`Self::step`] with the nominal model's Ė = valve − stiffness·v̂ as
    /// the known drift of (25).
    /// Returns the three injections, each in [−1, 1].
    pub fn step_with(
        &mut self,
        p: &ObserverParams,
        y: f64,
        f: &StepFactors,
        m: &EModel,
    ) -> Injections {
        let dt = f.dt;
        // (27): ŷ' = v̂ + L3·sign(y − ŷ), implicit in sign.
        let s3 = saturate((y - self.y_hat - dt * self.v_hat) / (dt * p.l3), 1.0);
        let y_hat_rate = self.v_hat + p.l3 * s3; // (27)
        self.y_hat += dt * y_hat_rate;
        self.z2 += f.alpha_z2 * (y_hat_rate - self.z2); // (29), equivalent value
        // (26): v̂' = (Δ − b·z2 − kl·ŷ)/(m+m0) + L2·sign(z2 − v̂), implicit in sign.
        let a = (self.delta - p.b * self.z2 - p.kl * self.y_hat) / p.mass;
        let s2 = saturate((self.z2 - self.v_hat - dt * a) / (dt * p.l2), 1.0);
        self.v_hat += dt * (a + p.l2 * s2); // (26)
        self.z1 += f.alpha_z1 * (self.delta + p.mass * p.l2 * s2 - self.z1); // (28)
        // (25): Δ' = L1·sign(z1 − Δ), implicit in sign.
        let e_dot = m.valve - m.stiffness * self.v_hat;
        let s1 = saturate((self.z1 - self.delta - dt * e_dot) / (dt * p.l1), 1.0);
        self.delta += dt * (e_dot + p.l1 * s1); // (25)
        Injections { s1, s2, s3 }
    }

    /// Sets every component of magnitude below f64::MIN_POSITIVE (a
    /// subnormal number) to 0.
    pub fn flush_subnormals(&mut self) {
        for x in [
            &mut self.y_hat,
            &mut self.v_hat,
            &mut self.delta,
            &mut self.z2,
            &mut self.z1,
        ] {
            if x.is_subnormal() {
                *x = 0.0;
            }
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        [self.y_hat, self.v_hat, self.delta, self.z2, self.z1]
            .iter()
            .all(|x| x.is_finite())
    }
}
