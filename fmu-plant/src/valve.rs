//! Beyond the paper: the servo valve's spool dynamics and the position and
//! pressure sensors. Both are off by default (`valve_bandwidth = 0`, no
//! quantization, no noise), and then the plant is exactly eqs. (1)–(3).
//!
//! **Spool.** The paper's valve is static: the opening that enters (2)–(3)
//! is the commanded current `u`. With `valve_bandwidth = f_v > 0` the spool
//! position `x_v` (in amperes: the current that opens the valve as far) is a
//! second-order lag of the command, with `ω_v = 2π·f_v` and damping `ζ_v`:
//!
//! ```text
//! dx_v/dt = w_v
//! dw_v/dt = ω_v²·(sat(u) − x_v) − 2·ζ_v·ω_v·w_v,     sat(u) = clamp(u, ±u_rated)
//! opening = clamp(x_v, ±u_rated)                     (enters (2)-(3) in place of u)
//! ```
//!
//! The spool's travel ends at the rated current: the command is clamped to
//! it, and so is the opening (the lag's overshoot cannot open the valve
//! further).
//!
//! **Sensors.** `y_meas = q(y + y_noise·n_y)`, `P1_meas = P1 + P_noise·n_1`,
//! `P2_meas = P2 + P_noise·n_2`, with `q` the quantizer of step
//! `y_resolution` (round to the nearest multiple; 0 = exact) and `n_*`
//! standard normal samples, one per communication point. The generator is
//! counter-based: sample `k` of channel `c` is a pure function of
//! `(noise_seed, k, c)` (SplitMix64 and Box–Muller), so the FMU state only
//! has to hold `k`, and a restored state continues the same sequence.

use crate::physics::{P1, P2, Params, State, U, V, Y};
use fmi_layer::math;
use nalgebra::{SMatrix, SVector};

/// The extended state `[P1, P2, v, y, x_v, w_v]`.
pub type State6 = SVector<f64, 6>;

/// Index of the spool position `x_v` [A] in [`State6`].
pub const SPOOL: usize = 4;
/// Index of the spool rate `w_v` [A/s] in [`State6`].
pub const SPOOL_RATE: usize = 5;

/// The servo valve's spool parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Valve {
    /// Natural frequency of the spool [Hz]; 0 = the paper's static valve.
    pub bandwidth: f64,
    /// Damping ratio of the spool [1].
    pub damping: f64,
    /// Rated current [A]: the end of the spool's travel.
    pub u_rated: f64,
}

impl Valve {
    /// The defaults: static (the paper's valve), ζ = 0.7, rated 0.02 A.
    pub const DEFAULT: Valve = Valve {
        bandwidth: 0.0,
        damping: 0.7,
        u_rated: 0.02,
    };

    /// Whether the spool has dynamics (`bandwidth > 0`).
    #[inline]
    pub fn is_dynamic(&self) -> bool {
        self.bandwidth > 0.0
    }

    /// `ω_v = 2π·f_v` [rad/s].
    #[inline]
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.bandwidth
    }

    /// The travel `u_rated`, read as 0 if negative (refused at
    /// initialization; this keeps the clamps well defined before it).
    #[inline]
    fn travel(&self) -> f64 {
        self.u_rated.max(0.0)
    }

    /// The opening that enters (2)–(3) at spool position `x_v`.
    #[inline]
    pub fn opening(&self, x_v: f64) -> f64 {
        let r = self.travel();
        x_v.max(-r).min(r)
    }

    /// `d opening / d x_v` (1 on the travel, ends included; 0 beyond).
    #[inline]
    pub fn dopening(&self, x_v: f64) -> f64 {
        if x_v.abs() <= self.travel() { 1.0 } else { 0.0 }
    }

    /// The spool's derivatives `(dx_v/dt, dw_v/dt)` under the command `u`.
    #[inline]
    pub fn rhs(&self, x_v: f64, w_v: f64, u: f64) -> (f64, f64) {
        let w = self.omega();
        let r = self.travel();
        let cmd = u.max(-r).min(r);
        (w_v, w * w * (cmd - x_v) - 2.0 * self.damping * w * w_v)
    }

    /// The extended right-hand side: (1a)–(1d) at the opening, and the
    /// spool. With a static valve the opening is `u` and the spool's
    /// derivatives are 0 (its states are constants).
    pub fn rhs6(&self, p: &Params, x: &State6, u: f64, d: f64, f_load: f64) -> State6 {
        let x4 = State::new(x[P1], x[P2], x[V], x[Y]);
        if !self.is_dynamic() {
            let f = p.rhs(&x4, u, d, f_load);
            return State6::new(f[P1], f[P2], f[V], f[Y], 0.0, 0.0);
        }
        let f = p.rhs(&x4, self.opening(x[SPOOL]), d, f_load);
        let (dx, dw) = self.rhs(x[SPOOL], x[SPOOL_RATE], u);
        State6::new(f[P1], f[P2], f[V], f[Y], dx, dw)
    }

    /// The Jacobian of [`Valve::rhs6`]: `fx` (6×6, columns
    /// `P1, P2, v, y, x_v, w_v`) and `fw` (6×3, `u, d, F_load`). The kinks
    /// of the clamps at ±u_rated take the inside's derivative.
    pub fn jacobian6(&self, p: &Params, x: &State6, u: f64, d: f64, f_load: f64) -> Jacobian6 {
        let x4 = State::new(x[P1], x[P2], x[V], x[Y]);
        let mut fx = SMatrix::<f64, 6, 6>::zeros();
        let mut fw = SMatrix::<f64, 6, 3>::zeros();
        let dynamic = self.is_dynamic();
        let opening = if dynamic { self.opening(x[SPOOL]) } else { u };
        let j = p.jacobian(&x4, opening, d, f_load);
        for r in 0..4 {
            for c in 0..4 {
                fx[(r, c)] = j.fx[(r, c)];
            }
            for c in 0..3 {
                fw[(r, c)] = j.fw[(r, c)];
            }
        }
        if dynamic {
            // The opening is the spool's, not u's.
            let dop = self.dopening(x[SPOOL]);
            for r in 0..4 {
                fx[(r, SPOOL)] = j.fw[(r, U)] * dop;
                fw[(r, U)] = 0.0;
            }
            let w = self.omega();
            fx[(SPOOL, SPOOL_RATE)] = 1.0;
            fx[(SPOOL_RATE, SPOOL)] = -w * w;
            fx[(SPOOL_RATE, SPOOL_RATE)] = -2.0 * self.damping * w;
            let dcmd = if u.abs() <= self.travel() { 1.0 } else { 0.0 };
            fw[(SPOOL_RATE, U)] = w * w * dcmd;
        }
        Jacobian6 { fx, fw }
    }
}

impl Default for Valve {
    fn default() -> Self {
        Valve::DEFAULT
    }
}

/// The Jacobian of [`Valve::rhs6`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobian6 {
    /// `∂f/∂x`, columns `P1, P2, v, y, x_v, w_v`.
    pub fx: SMatrix<f64, 6, 6>,
    /// `∂f/∂(u, d, F_load)`.
    pub fw: SMatrix<f64, 6, 3>,
}

/// `[P1, P2, v, y]` and `[x_v, w_v]` as one [`State6`].
#[inline]
pub fn join(x: &State, spool: [f64; 2]) -> State6 {
    State6::new(x[P1], x[P2], x[V], x[Y], spool[0], spool[1])
}

/// The inverse of [`join`].
#[inline]
pub fn split(x: &State6) -> (State, [f64; 2]) {
    (
        State::new(x[P1], x[P2], x[V], x[Y]),
        [x[SPOOL], x[SPOOL_RATE]],
    )
}

/// The sensors' parameters.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// Quantization step of `y_meas` [m]; 0 = exact.
    pub y_resolution: f64,
    /// Standard deviation of the position noise [m].
    pub y_noise: f64,
    /// Standard deviation of the pressure noise [Pa].
    pub P_noise: f64,
    /// Seed of the noise generator.
    pub seed: i32,
}

impl Sensor {
    /// Exact sensors (the paper's).
    pub const EXACT: Sensor = Sensor {
        y_resolution: 0.0,
        y_noise: 0.0,
        P_noise: 0.0,
        seed: 1,
    };

    /// The quantizer: the nearest multiple of `y_resolution` (halves away
    /// from 0), or `z` itself for `y_resolution = 0`.
    #[inline]
    pub fn quantize(&self, z: f64) -> f64 {
        let r = self.y_resolution;
        if r > 0.0 { r * (z / r).round() } else { z }
    }

    /// The measured position at sample `k` of the true `y`.
    pub fn y_meas(&self, y: f64, k: u64) -> f64 {
        self.quantize(y + self.y_noise * normal(self.seed, k, 0))
    }

    /// The measured pressure (`chamber` 1 or 2) at sample `k` of the true `p`.
    pub fn p_meas(&self, p: f64, chamber: u64, k: u64) -> f64 {
        p + self.P_noise * normal(self.seed, k, chamber)
    }
}

impl Default for Sensor {
    fn default() -> Self {
        Sensor::EXACT
    }
}

/// SplitMix64's finalizer (Steele, Lea & Flood, OOPSLA 2014).
#[inline]
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform sample in the open interval (0, 1) from 53 random bits.
#[inline]
fn open_unit(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
}

/// Sample `k` of channel `channel` (0 = y, 1 = P1, 2 = P2) of the standard
/// normal white noise of seed `seed`: Box–Muller of two uniforms hashed
/// from `(seed, channel, k)`.
pub fn normal(seed: i32, k: u64, channel: u64) -> f64 {
    let stream = mix(((seed as u32 as u64) << 2) | (channel & 3));
    // Wrapping: a restored state may carry any sample index (the same bits
    // below 2^63).
    let u1 = open_unit(mix(stream ^ mix(k.wrapping_mul(2))));
    let u2 = open_unit(mix(stream ^ mix(k.wrapping_mul(2).wrapping_add(1))));
    (-2.0 * math::ln(u1)).sqrt() * math::cos(2.0 * std::f64::consts::PI * u2)
}
