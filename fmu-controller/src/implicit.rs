//! The implicit (backward-Euler) discretization of the sliding-mode laws, after
//! Acary & Brogliato (*Implicit Euler numerical scheme and chattering-free
//! implementation of sliding mode systems*, Systems & Control Letters 59,
//! 2010): u_k is chosen so that the surface predicted at the next sample,
//! σ_{k+1}, is on the switching law evaluated *at σ_{k+1}*, not at σ_k.
//!
//! # The one-step model
//! Over one sampling period h the command u_k is held. With the controller's
//! nominal model (eqs. 1–3 with the design kl, d = 0 because d is unknown,
//! leakage neglected) one explicit Euler step of the plant from the samples
//! at t_k gives, for σ of (6):
//!
//! ```text
//!   σ_{k+1} = σ_k + h·(C4·ẏ_int + C3·v + C2·v̇ + Ė/S1)
//!   v̇      = (E − b·v − kl·y)/(m + m0)                              (1c)
//!   Ė      = S1·Ṗ1 − S2·Ṗ2 = −B·(S1²/V1 + S2²/V2)·v + G±·u          (1a), (1b)
//!   G+     = B·k·(S1·√(Ps − P1)/V1 + S2·√(P2 − Pr)/V2)   for u ≥ 0   (2), (3)
//!   G−     = B·k·(S1·√(P1 − Pr)/V1 + S2·√(Ps − P2)/V2)   for u < 0
//! ```
//!
//! with V1 = V0 + S1·y and V2 = V0 − S2·y. The integral state is discretized
//! consistently, with σ at the end of the step: ẏ_int = ỹ_k for ISMC (5) and
//! ẏ_int = ỹ_k − σ_{k+1}/C3 for the realizable reference (19). So
//!
//! ```text
//!   D·σ_{k+1} = σ̃ + h·(G±/S1)·u,   σ̃ = σ_k + h·a_k,
//!   a_k = C4·ỹ_k + C3·v + C2·v̇ + Ė_free/S1,    D = 1 + h·C4/C3 (19), D = 1 (5).
//! ```
//!
//! σ_{k+1} increases with u in both valve directions (G± ≥ 0), so the
//! equation u = −u_max·s(σ_{k+1}(u)) has exactly one solution, and its sign
//! is that of −σ̃. For s = sign it is the projection of the equivalent control
//! onto [−u_max, u_max]:
//!
//! ```text
//!   u_k = sat(−σ̃·S1/(h·G±), u_max),   G± the gain of the direction −sign(σ̃),
//! ```
//!
//! which puts σ_{k+1} = 0 whenever that needs |u| ≤ u_max (no chattering) and
//! is −u_max·sign(σ̃) otherwise; for |σ_k| > h·|a_k| that is the explicit
//! law's −u_max·sign(σ_k). For s = sat(σ/φ) the same linear equation gives
//! u_k = sat(−u_max·σ̃/(D·φ + u_max·h·G±/S1), u_max); for s = tanh(A·σ) it is
//! solved by a safeguarded Newton iteration. The integral state then takes
//! σ_{k+1} of the command actually applied.
//!
//! # Feedback
//! With full-state feedback v, P1, P2 (and E) are the measured samples. With
//! the observer, v and E are the observer's v̂ and Δ, and the chamber
//! pressures that set G± are estimated from Δ with the steady flow balance of
//! the valve direction (the valve's two orifices pass the flows S1·ẏ and
//! S2·ẏ): (Ps − P1)/S1² = (P2 − Pr)/S2² for u ≥ 0 and
//! (P1 − Pr)/S1² = (Ps − P2)/S2² for u < 0, with E = S1·P1 − S2·P2. An error
//! in G± only scales the one-step correction: σ contracts as long as the true
//! gain is below twice the estimate.

use crate::laws::{Config, Law, Switching, saturate};
use fmi_layer::math;

/// Which discretization the sliding-mode laws use; the numbers are the FMI items.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretization {
    /// u_k = −u_max·s(σ_k), integral state integrated in internal sub-steps.
    Explicit = 1,
    /// u_k from σ_{k+1} predicted with the nominal model (this module).
    Implicit = 2,
}

impl Discretization {
    pub const ALL: [Discretization; 2] = [Discretization::Explicit, Discretization::Implicit];

    /// The discretization with FMI enumeration item `i` (1-based).
    pub fn from_index(i: i32) -> Option<Discretization> {
        Discretization::ALL.into_iter().find(|d| *d as i32 == i)
    }

    /// The enumeration item's name.
    pub fn name(self) -> &'static str {
        match self {
            Discretization::Explicit => "explicit",
            Discretization::Implicit => "implicit",
        }
    }
}

/// The nominal hydraulics the implicit law predicts with (eqs. 1a, 1b, 2, 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hydraulics {
    /// Bulk modulus B [Pa].
    pub bulk: f64,
    /// Supply pressure Ps [Pa].
    pub ps: f64,
    /// Return pressure Pr [Pa].
    pub pr: f64,
    /// Chamber volume at y = 0, V0 [m³].
    pub v0: f64,
    /// Valve flow gain k [m³/(s·A·√Pa)].
    pub k: f64,
}

impl Hydraulics {
    /// The paper's values.
    pub const PAPER: Hydraulics = Hydraulics {
        bulk: 2.2e9,
        ps: 300e5,
        pr: 1e5,
        v0: 0.458e-3,
        k: 1.46e-5,
    };
}

/// The samples at t_k the law uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub y_ref: f64,
    /// Measured y [m].
    pub y: f64,
    /// Fed-back velocity [m/s] (v, or v̂ with the observer).
    pub v: f64,
    /// Fed-back force E = S1·P1 − S2·P2 [N] (or Δ with the observer).
    pub e: f64,
    /// Chamber pressures [Pa], or `None` to estimate them from `e`.
    pub p: Option<(f64, f64)>,
    /// ỹ_int at t_k [m·s].
    pub y_int: f64,
}

/// The law's answer for one sampling period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// σ_k of (6) [Pa].
    pub sigma: f64,
    /// The command that solves the implicit equation before projection onto
    /// [−u_max, u_max] [A] (±∞ when the valve has no authority).
    pub u_raw: f64,
    /// u_k, held over [t_k, t_k + h) [A].
    pub u: f64,
}

/// The parts of the one-step prediction that do not depend on u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// σ_k [Pa].
    pub sigma: f64,
    /// σ̃ = σ_k + h·a_k [Pa].
    pub sigma_free: f64,
    /// dσ_{k+1}·D/du for u ≥ 0 and for u < 0: h·G±/S1 [Pa/A].
    pub slope: (f64, f64),
    /// D = 1 + h·C4/C3 for the realizable reference, 1 otherwise.
    pub d: f64,
    /// The period h it predicts over [s].
    pub h: f64,
    /// The hydraulic stiffness B·(S1²/V1 + S2²/V2) of (1a)–(1b) at y_k
    /// [N/m]: Ė with the valve closed is −stiffness·v.
    pub stiffness: f64,
    /// The valve gains (G+, G−) of (2)–(3) in Ė [N/(s·A)].
    pub gains: (f64, f64),
}

impl Prediction {
    /// σ_{k+1} for the command `u` held over the step.
    pub fn sigma_next(&self, u: f64) -> f64 {
        let slope = if u >= 0.0 { self.slope.0 } else { self.slope.1 };
        (self.sigma_free + slope * u) / self.d
    }

    /// The one-step model's Ė = valve − stiffness·v under the command `u`:
    /// its valve term G±·u [N/s] and the stiffness.
    pub fn e_model(&self, u: f64, s1: f64) -> EModel {
        let slope = if u >= 0.0 { self.slope.0 } else { self.slope.1 };
        let valve = slope * s1 / self.h * u;
        EModel {
            valve: if valve.is_finite() { valve } else { 0.0 },
            stiffness: if self.stiffness.is_finite() {
                self.stiffness
            } else {
                0.0
            },
        }
    }
}

/// Ė of the nominal model, (1a)–(1b) with (2)–(3), under a held command:
/// Ė = valve − stiffness·v.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EModel {
    /// G±·u [N/s].
    pub valve: f64,
    /// B·(S1²/V1 + S2²/V2) [N/m].
    pub stiffness: f64,
}

fn root(x: f64) -> f64 {
    x.max(0.0).sqrt()
}

/// The valve gains (G+, G−) of eqs. (2)–(3) in Ė [N/(s·A)].
fn valve_gains(cfg: &Config, hyd: &Hydraulics, y: f64, p1: f64, p2: f64) -> (f64, f64) {
    let d = &cfg.design;
    let (v1, v2) = (hyd.v0 + d.s1 * y, hyd.v0 - d.s2 * y);
    if v1 <= 0.0 || v2 <= 0.0 {
        return (0.0, 0.0); // outside the stroke: no model
    }
    let bk = hyd.bulk * hyd.k;
    let plus = bk * (d.s1 * root(hyd.ps - p1) / v1 + d.s2 * root(p2 - hyd.pr) / v2);
    let minus = bk * (d.s1 * root(p1 - hyd.pr) / v1 + d.s2 * root(hyd.ps - p2) / v2);
    (plus, minus)
}

/// P1, P2 consistent with the force `e` under the steady flow balance of each
/// valve direction: ((P1, P2) for u ≥ 0, (P1, P2) for u < 0).
pub fn pressures_from_force(cfg: &Config, hyd: &Hydraulics, e: f64) -> [(f64, f64); 2] {
    let d = &cfg.design;
    let r = (d.s2 / d.s1).powi(2);
    let den = d.s1 + d.s2 * r;
    // u ≥ 0: P2 = Pr + r·(Ps − P1).
    let p1p = (e + d.s2 * hyd.pr + d.s2 * r * hyd.ps) / den;
    // u < 0: P2 = Ps − r·(P1 − Pr).
    let p1m = (e + d.s2 * hyd.ps - d.s2 * r * hyd.pr) / den;
    [
        (p1p, hyd.pr + r * (hyd.ps - p1p)),
        (p1m, hyd.ps - r * (p1m - hyd.pr)),
    ]
}

/// The nominal model's Ė under the command `u` at position `y`, with the
/// chamber pressures estimated from the force `e` (as with the observer):
/// what [`Prediction::e_model`] gives, without the rest of the prediction.
pub fn e_model(cfg: &Config, hyd: &Hydraulics, y: f64, e: f64, u: f64) -> EModel {
    let d = &cfg.design;
    let [(p1p, p2p), (p1m, p2m)] = pressures_from_force(cfg, hyd, e);
    let g = if u >= 0.0 {
        valve_gains(cfg, hyd, y, p1p, p2p).0
    } else {
        valve_gains(cfg, hyd, y, p1m, p2m).1
    };
    let (v1, v2) = (hyd.v0 + d.s1 * y, hyd.v0 - d.s2 * y);
    let stiffness = hyd.bulk * (d.s1 * d.s1 / v1 + d.s2 * d.s2 / v2);
    let valve = g * u;
    EModel {
        valve: if valve.is_finite() { valve } else { 0.0 },
        stiffness: if stiffness.is_finite() {
            stiffness
        } else {
            0.0
        },
    }
}

/// The one-step prediction of σ from the samples `s`, for a period `h`.
pub fn predict(cfg: &Config, hyd: &Hydraulics, h: f64, s: &Sample) -> Prediction {
    let (g, d) = (&cfg.gains, &cfg.design);
    let sigma = crate::laws::sigma(g, d, s.y_int, s.y, s.y_ref, s.v, s.e); // (6)
    let (v1, v2) = (hyd.v0 + d.s1 * s.y, hyd.v0 - d.s2 * s.y);
    let v_dot = (s.e - d.b * s.v - d.kl * s.y) / d.mass(); // (1c), nominal kl, d = 0
    let stiffness = hyd.bulk * (d.s1 * d.s1 / v1 + d.s2 * d.s2 / v2);
    let e_free = -stiffness * s.v; // (1a)-(1b), u = 0
    let e_free = if e_free.is_finite() { e_free } else { 0.0 };
    let a = g.c4 * (s.y - s.y_ref) + g.c3 * s.v + g.c2 * v_dot + e_free / d.s1;
    let gains = match s.p {
        Some((p1, p2)) => valve_gains(cfg, hyd, s.y, p1, p2),
        None => {
            let [(p1p, p2p), (p1m, p2m)] = pressures_from_force(cfg, hyd, s.e);
            (
                valve_gains(cfg, hyd, s.y, p1p, p2p).0,
                valve_gains(cfg, hyd, s.y, p1m, p2m).1,
            )
        }
    };
    let dd = if cfg.law == Law::IsmcRealizable {
        1.0 + h * g.c4 / g.c3 // (19) with σ_{k+1}
    } else {
        1.0
    };
    Prediction {
        sigma,
        sigma_free: sigma + h * a,
        slope: (h * gains.0 / d.s1, h * gains.1 / d.s1),
        d: dd,
        h,
        stiffness,
        gains,
    }
}

/// The nominal servo-valve spool the law may know: a second-order lag from
/// the command u to the opening x_v that enters (2)–(3),
/// `x_v'' = ω²·(u − x_v) − 2ζω·x_v'` (ω = 2π·bandwidth).
///
/// With it, the one-step model holds u over the horizon H but lets the
/// opening follow the lag from the controller's own model of the spool
/// `(x_v, w_v)` at t_k, driven by its past commands. Ė = G±·x_v − stiffness·v,
/// so `H·u` in the prediction becomes `∫_0^H x_v dt = (H − I1)·u + I1·x_v +
/// I2·w_v`, with I1, I2 the integrals of the lag's free responses:
///
/// ```text
///   D·σ(t_k + H) = σ̃ + (G±/S1)·(I1·x_v + I2·w_v) + (H − I1)·(G±/S1)·u
/// ```
///
/// (the free part with the gain of the opening's direction at t_k). The
/// equation keeps its form, so [`solve`] applies unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpoolModel {
    /// ω = 2π·bandwidth [rad/s].
    pub omega: f64,
    /// Damping ratio ζ.
    pub zeta: f64,
}

impl SpoolModel {
    /// The transition matrix `exp(A·t)`, `A = [[0, 1], [−ω², −2ζω]]`, of
    /// the state `(x_v − u, w_v)` over `t` (any ζ > 0).
    pub fn transition(&self, t: f64) -> [[f64; 2]; 2] {
        let (w, z) = (self.omega, self.zeta);
        let mu = -z * w * t;
        let q = w * w * t * t * (z * z - 1.0);
        // exp(M) = e^mu·(c·I + s·(M − mu·I)) for the 2×2 M = A·t.
        let (c, s) = if q > 0.0 {
            let r = q.sqrt();
            let (ep, em) = (math::exp(mu + r), math::exp(mu - r));
            (0.5 * (ep + em), 0.5 * (ep - em) / r)
        } else if q < 0.0 {
            let r = (-q).sqrt();
            let e = math::exp(mu);
            let (sin, cos) = math::sin_cos(r);
            (e * cos, e * sin / r)
        } else {
            let e = math::exp(mu);
            (e, e)
        };
        let zwt = z * w * t;
        [[c + s * zwt, s * t], [-s * w * w * t, c - s * zwt]]
    }

    /// `(I1, I2)`: the integrals over `[0, t]` of the free responses of the
    /// lag from `(1, 0)` and from `(0, 1)`, by integrating the lag's equation
    /// once: `ω²·∫φ = −(φ'(t) − φ'(0) + 2ζω·(φ(t) − φ(0)))`.
    pub fn integrals(&self, t: f64) -> (f64, f64) {
        let m = self.transition(t);
        let (w, z) = (self.omega, self.zeta);
        let w2 = w * w;
        (
            -(m[1][0] + 2.0 * z * w * (m[0][0] - 1.0)) / w2,
            -(m[1][1] - 1.0 + 2.0 * z * w * m[0][1]) / w2,
        )
    }

    /// The spool `(x_v, w_v)` after `t` under the held command `u`.
    pub fn advance(&self, spool: [f64; 2], u: f64, t: f64) -> [f64; 2] {
        let m = self.transition(t);
        let e = spool[0] - u;
        [
            u + m[0][0] * e + m[0][1] * spool[1],
            m[1][0] * e + m[1][1] * spool[1],
        ]
    }

    /// `∫_0^t x_v dt` under the held command `u`.
    pub fn integral(&self, spool: [f64; 2], u: f64, t: f64) -> f64 {
        let (i1, i2) = self.integrals(t);
        (t - i1) * u + i1 * spool[0] + i2 * spool[1]
    }

    /// The prediction `p` (over its horizon `p.h`) with the opening
    /// following the lag from `spool` instead of u at once.
    pub fn prediction(&self, p: &Prediction, spool: [f64; 2], s1: f64) -> Prediction {
        let (i1, i2) = self.integrals(p.h);
        let g_free = if spool[0] >= 0.0 {
            p.gains.0
        } else {
            p.gains.1
        };
        let free = g_free / s1 * (i1 * spool[0] + i2 * spool[1]);
        let share = (p.h - i1) / p.h;
        Prediction {
            sigma_free: p.sigma_free + if free.is_finite() { free } else { 0.0 },
            slope: (p.slope.0 * share, p.slope.1 * share),
            ..*p
        }
    }

    /// The one-step model's Ė over a step `h` under the command `u`, with
    /// the opening's mean over the step: the known input of the observer.
    pub fn e_model(&self, p: &Prediction, spool: [f64; 2], u: f64, h: f64) -> EModel {
        let g = if u >= 0.0 { p.gains.0 } else { p.gains.1 };
        let valve = g * self.integral(spool, u, h) / h;
        EModel {
            valve: if valve.is_finite() { valve } else { 0.0 },
            stiffness: if p.stiffness.is_finite() {
                p.stiffness
            } else {
                0.0
            },
        }
    }
}

/// Solves u = −u_max·s(σ_{k+1}(u)) for the prediction `p`.
pub fn solve(cfg: &Config, p: &Prediction) -> Step {
    let u_max = cfg.u_max;
    let sf = p.sigma_free;
    if sf == 0.0 || sf.is_nan() {
        return Step {
            sigma: p.sigma,
            u_raw: 0.0,
            u: 0.0,
        };
    }
    if sf.is_infinite() {
        // Samples far outside the model's range: the sign law's limit.
        return Step {
            sigma: p.sigma,
            u_raw: -sf,
            u: -u_max * sf.signum(),
        };
    }
    // The command opposes σ̃; its direction picks the valve gain.
    let (dir, slope) = if sf > 0.0 {
        (-1.0, p.slope.1)
    } else {
        (1.0, p.slope.0)
    };
    let u_raw = match cfg.switching {
        Switching::Sign => {
            if slope > 0.0 {
                -sf / slope
            } else {
                dir * f64::INFINITY
            }
        }
        Switching::Sat => -u_max * sf / (p.d * cfg.phi + u_max * slope),
        Switching::Tanh => solve_tanh(cfg.a, u_max, sf, slope, p.d),
    };
    Step {
        sigma: p.sigma,
        u_raw,
        u: saturate(u_raw, u_max),
    }
}

/// The root of F(u) = u + u_max·tanh(A·(σ̃ + slope·u)/D) on [−u_max, u_max]
/// (F increases; F(0) has the sign of σ̃), by Newton's method, falling back
/// to bisection whenever a Newton step leaves the bracket or does not halve
/// |F|.
fn solve_tanh(a: f64, u_max: f64, sf: f64, slope: f64, d: f64) -> f64 {
    let f = |u: f64| {
        let t = math::tanh(a * (sf + slope * u) / d);
        (u + u_max * t, 1.0 + u_max * a * slope / d * (1.0 - t * t))
    };
    let (mut lo, mut hi) = if sf > 0.0 {
        (-u_max, 0.0)
    } else {
        (0.0, u_max)
    };
    let mut u = 0.0;
    let (mut fu, mut dfu) = f(u);
    for _ in 0..200 {
        if fu == 0.0 || hi - lo <= 1e-15 * u_max {
            break;
        }
        if fu > 0.0 {
            hi = u;
        } else {
            lo = u;
        }
        let newton = u - fu / dfu;
        let mut next = 0.5 * (lo + hi);
        let mut f_next = f(next);
        if newton > lo && newton < hi {
            let f_newton = f(newton);
            if f_newton.0.abs() <= 0.5 * fu.abs() {
                (next, f_next) = (newton, f_newton);
            }
        }
        if (next - u).abs() <= 1e-16 * u_max {
            return next;
        }
        u = next;
        (fu, dfu) = f_next;
    }
    u
}

/// u_k for the samples `s` and period `h`, and the prediction it came from.
pub fn law(cfg: &Config, hyd: &Hydraulics, h: f64, s: &Sample) -> (Step, Prediction) {
    let p = predict(cfg, hyd, h, s);
    (solve(cfg, &p), p)
}

/// ỹ_int at t_k + h for the command `u` held over the step (consistent with
/// the prediction: σ at the end of the step in (19)).
pub fn y_int_next(cfg: &Config, p: &Prediction, h: f64, s: &Sample, u: f64) -> f64 {
    let y_tilde = s.y - s.y_ref;
    match cfg.law {
        Law::IsmcRealizable => s.y_int + h * (y_tilde - p.sigma_next(u) / cfg.gains.c3), // (19)
        _ => s.y_int + h * y_tilde,                                                      // (5)
    }
}

/// What [`explicit_step_limit`] bounds, for the warning's text.
pub const LIMIT_RULE: &str = "the sigma of a 2 mm position error, 3*lambda^2*(m+m0)/S1 * 2 mm";

/// Position error [m] whose σ the explicit law's one-step jump may reach.
pub const CHATTER_BAND: f64 = 2e-3;

/// The valve gain G0/S1 [Pa/(s·A)] at rest in the middle of the stroke
/// (y = 0, P1 = P2 = (Ps + Pr)/2), where both directions have the same gain.
pub fn nominal_gain(cfg: &Config, hyd: &Hydraulics) -> f64 {
    let p = 0.5 * (hyd.ps + hyd.pr);
    valve_gains(cfg, hyd, 0.0, p, p).0 / cfg.design.s1
}

/// The communication step above which the explicit sign law chatters: while
/// it switches, u_k = ±u_max held for h moves σ by about h·(G0/S1)·u_max per
/// step, and σ has to stay below the value 3λ²(m+m0)/S1·δ (= C3 + kl/S1, the
/// sliding dynamics' stiffness in position) that a position error δ = 2 mm
/// gives. So h_max = 3λ²(m+m0)·δ/(G0·u_max).
pub fn explicit_step_limit(cfg: &Config, hyd: &Hydraulics) -> f64 {
    let d = &cfg.design;
    let lambda_sq = (cfg.gains.c3 * d.s1 + d.kl) / (3.0 * d.mass());
    3.0 * lambda_sq * d.mass() * CHATTER_BAND / (nominal_gain(cfg, hyd) * d.s1 * cfg.u_max)
}
