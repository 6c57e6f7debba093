//! The control laws: saturation (4), the switching functions, the sliding
//! surface (6), P, PI, PI with back-calculation anti-windup, integral SMC (5)
//! and integral SMC with the realizable reference (18)–(19).

use crate::gains::{Design, Gains};
use fmi_layer::math;

/// The actuator saturation of eq. (4), ½(|u + u_max| − |u − u_max|), evaluated
/// as the equivalent clamp to [−u_max, u_max]: the literal form rounds past the
/// limit (0.1 A → 0.020000000000000004 A for u_max = 0.02 A). Never panics.
pub fn saturate(u: f64, u_max: f64) -> f64 {
    if u > u_max {
        u_max
    } else if u < -u_max {
        -u_max
    } else {
        u
    }
}

/// sign(x) with sign(0) = 0 (and 0 for NaN).
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Which control law; the numbers are the FMI enumeration items.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// u = k0·(y_ref − y).
    P = 1,
    /// u = k0·(y_ref − y) − ki·y_int, ẏ_int = y − y_ref.
    Pi = 2,
    /// PI with back-calculation anti-windup (tracking time constant Tt).
    PiAntiWindup = 3,
    /// Integral SMC, eqs. (5)–(6), ẏ_int = ỹ.
    Ismc = 4,
    /// Integral SMC with the realizable reference, ẏ_int = ỹ − σ/C3 (19).
    IsmcRealizable = 5,
}

impl Law {
    pub const ALL: [Law; 5] = [
        Law::P,
        Law::Pi,
        Law::PiAntiWindup,
        Law::Ismc,
        Law::IsmcRealizable,
    ];

    /// The law with FMI enumeration item `i` (1-based).
    pub fn from_index(i: i32) -> Option<Law> {
        Law::ALL.into_iter().find(|l| *l as i32 == i)
    }

    /// The enumeration item's name.
    pub fn name(self) -> &'static str {
        match self {
            Law::P => "P",
            Law::Pi => "PI",
            Law::PiAntiWindup => "PI_antiwindup",
            Law::Ismc => "ISMC",
            Law::IsmcRealizable => "ISMC_realizable",
        }
    }

    /// Whether u is computed from σ (the sliding-mode laws).
    pub fn is_sliding(self) -> bool {
        matches!(self, Law::Ismc | Law::IsmcRealizable)
    }
}

/// The anti-windup scheme of `PI_antiwindup`; the numbers are the FMI items.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AntiWindup {
    /// Conditional integration (clamping): the integrator stops while the
    /// command is saturated and integrating would drive it further out.
    Clamping = 1,
    /// Back-calculation: ẏ_int = ỹ − (sat(u) − u)/(ki·Tt).
    BackCalculation = 2,
}

impl AntiWindup {
    pub const ALL: [AntiWindup; 2] = [AntiWindup::Clamping, AntiWindup::BackCalculation];

    /// The scheme with FMI enumeration item `i` (1-based).
    pub fn from_index(i: i32) -> Option<AntiWindup> {
        AntiWindup::ALL.into_iter().find(|s| *s as i32 == i)
    }

    /// The enumeration item's name.
    pub fn name(self) -> &'static str {
        match self {
            AntiWindup::Clamping => "clamping",
            AntiWindup::BackCalculation => "back_calculation",
        }
    }
}

/// Which function replaces sign(σ) in (5); the numbers are the FMI items.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Switching {
    /// sign(σ).
    Sign = 1,
    /// tanh(A·σ).
    Tanh = 2,
    /// sat(σ/φ) = max(−1, min(1, σ/φ)).
    Sat = 3,
}

impl Switching {
    pub const ALL: [Switching; 3] = [Switching::Sign, Switching::Tanh, Switching::Sat];

    /// The switching function with FMI enumeration item `i` (1-based).
    pub fn from_index(i: i32) -> Option<Switching> {
        Switching::ALL.into_iter().find(|s| *s as i32 == i)
    }

    /// The enumeration item's name.
    pub fn name(self) -> &'static str {
        match self {
            Switching::Sign => "sign",
            Switching::Tanh => "tanh",
            Switching::Sat => "sat",
        }
    }

    /// The switching function's value at σ, in [−1, 1].
    pub fn eval(self, sigma: f64, a: f64, phi: f64) -> f64 {
        match self {
            Switching::Sign => sgn(sigma),
            Switching::Tanh => math::tanh(a * sigma),
            Switching::Sat => saturate(sigma / phi, 1.0),
        }
    }
}

/// The sliding surface (6), with C1 = −S2/S1 so that C1·P̃2 + P̃1 = (E − E_e)/S1,
/// E = S1·P1 − S2·P2 and E_e = kl·y_ref (nominal kl), and v_e = 0.
pub fn sigma(g: &Gains, d: &Design, y_int: f64, y: f64, y_ref: f64, v: f64, e: f64) -> f64 {
    g.c4 * y_int + g.c3 * (y - y_ref) + g.c2 * (v - 0.0) + (e - d.kl * y_ref) / d.s1 // (6)
}

/// A validated law configuration: everything the law needs to compute u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    pub law: Law,
    pub switching: Switching,
    pub anti_windup: AntiWindup,
    /// Proportional gain k0 [A/m].
    pub k0: f64,
    /// Integral gain ki [A/(m·s)].
    pub ki: f64,
    /// Back-calculation tracking time constant Tt [s] (PI_antiwindup).
    pub tt: f64,
    /// tanh slope A [1/Pa].
    pub a: f64,
    /// Boundary-layer width φ [Pa].
    pub phi: f64,
    /// Saturation limit u_max [A].
    pub u_max: f64,
    pub gains: Gains,
    pub design: Design,
}

/// The law evaluated at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operating {
    /// ỹ = y − y_ref [m].
    pub y_tilde: f64,
    /// σ of (6) [Pa].
    pub sigma: f64,
    /// The law's command before saturation [A].
    pub u_raw: f64,
    /// The command after saturation (4) [A].
    pub u: f64,
}

impl Config {
    /// Evaluates the law for a measured y, the fed-back velocity `v` and force
    /// `e` (measured or estimated) and the integral state `y_int`.
    pub fn evaluate(&self, y_ref: f64, y: f64, v: f64, e: f64, y_int: f64) -> Operating {
        let y_tilde = y - y_ref;
        let sigma = sigma(&self.gains, &self.design, y_int, y, y_ref, v, e);
        let u_raw = match self.law {
            Law::P => -self.k0 * y_tilde,
            Law::Pi | Law::PiAntiWindup => -self.k0 * y_tilde - self.ki * y_int,
            Law::Ismc | Law::IsmcRealizable => {
                -self.u_max * self.switching.eval(sigma, self.a, self.phi) // (5)
            }
        };
        Operating {
            y_tilde,
            sigma,
            u_raw,
            u: saturate(u_raw, self.u_max), // (4)
        }
    }

    /// Whether the command is at (or beyond) the actuator limit.
    pub fn saturated(&self, op: &Operating) -> bool {
        op.u_raw.abs() >= self.u_max
    }

    /// ẏ_int at the operating point `op`.
    pub fn y_int_rate(&self, op: &Operating) -> f64 {
        match self.law {
            Law::P => 0.0,
            Law::Pi | Law::Ismc => op.y_tilde,
            Law::PiAntiWindup => match self.anti_windup {
                // Conditional integration (Åström & Hägglund, Advanced PID
                // Control, 2006, §3.5): integrating ỹ moves u_raw at −ki·ỹ;
                // hold the integrator when that would deepen the saturation.
                AntiWindup::Clamping => {
                    let deeper = (op.u_raw > self.u_max && op.y_tilde < 0.0)
                        || (op.u_raw < -self.u_max && op.y_tilde > 0.0);
                    if deeper { 0.0 } else { op.y_tilde }
                }
                // Back-calculation (ibid.): the integrator is driven back by the
                // excess of the command over what the actuator delivers.
                AntiWindup::BackCalculation => op.y_tilde - (op.u - op.u_raw) / (self.ki * self.tt),
            },
            Law::IsmcRealizable => op.y_tilde - op.sigma / self.gains.c3, // (19)
        }
    }
}
