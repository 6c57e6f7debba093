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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
        EModel::finite(valve, self.stiffness)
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

impl EModel {
    /// The model of these terms, a term that is not finite (outside the
    /// stroke, or a state the law cannot model) taken as 0.
    fn finite(valve: f64, stiffness: f64) -> EModel {
        let or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
        EModel {
            valve: or_zero(valve),
            stiffness: or_zero(stiffness),
        }
    }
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

/// The one-step model's Ė = G±·u − stiffness·v̂ of the prediction `p`, from
/// its valve gains (with [`predict_exact`], whose slope is not h·G±/S1).
pub fn e_model_of_gains(p: &Prediction, u: f64) -> EModel {
    let g = if u >= 0.0 { p.gains.0 } else { p.gains.1 };
    let valve = g * u;
    EModel::finite(valve, p.stiffness)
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
    EModel::finite(valve, stiffness)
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
        EModel::finite(valve, p.stiffness)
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

/// The chamber pressures of the nominal model as the observer's estimate of
/// P1, P2 (feedback = observer, where they are not measured). Of (1a)–(1b),
///
/// ```text
///   V1·Ṗ1/B = Q1 − S1·v,   V2·Ṗ2/B = S2·v − Q2                           (1a), (1b)
/// ```
///
/// the force E = S1·P1 − S2·P2 is the observer's Δ, and the combination
/// that eliminates the velocity,
///
/// ```text
///   S2·V1·Ṗ1 + S1·V2·Ṗ2 = B·(S2·Q1 − S1·Q2)
///   Q1 = k·x·√(Ps − P1), Q2 = k·x·√(P2 − Pr)   for x ≥ 0                 (2)
///   Q1 = k·x·√(P1 − Pr), Q2 = k·x·√(Ps − P2)   for x < 0                 (3)
/// ```
///
/// is integrated with the opening x of the law's own commands: it needs
/// neither v (which the observer only knows as v + d) nor the unknown d. Its
/// rest is the steady flow balance the law otherwise assumes for the
/// direction of each command, S2²·(Ps − P1) = S1²·(P2 − Pr) for x > 0 and
/// S2²·(P1 − Pr) = S1²·(Ps − P2) for x < 0, and it settles there (the
/// orifices make it stable while the valve is open), but it keeps the
/// pressures the chambers have while the command changes direction instead
/// of jumping between the two balances with the sign of the next command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChamberModel {
    pub design: crate::gains::Design,
    pub hyd: Hydraulics,
}

impl ChamberModel {
    /// The pressures after a step `dt` at position `y` with the opening `x`
    /// [A], on the force `e` at its end: the two linear equations
    /// S1·P1 − S2·P2 = e and S2·V1·P1 + S1·V2·P2 = (its value before) +
    /// dt·B·(S2·Q1 − S1·Q2), solved, kept within [Pr, Ps].
    pub fn advance(&self, p: [f64; 2], y: f64, x: f64, e: f64, dt: f64) -> [f64; 2] {
        let (d, h) = (&self.design, &self.hyd);
        let (v1, v2) = (h.v0 + d.s1 * y, h.v0 - d.s2 * y);
        if !(v1 > 0.0 && v2 > 0.0) {
            return p; // outside the stroke: no model
        }
        let (q1, q2) = if x >= 0.0 {
            (h.k * x * root(h.ps - p[0]), h.k * x * root(p[1] - h.pr))
        } else {
            (h.k * x * root(p[0] - h.pr), h.k * x * root(h.ps - p[1]))
        };
        let c = d.s2 * v1 * p[0] + d.s1 * v2 * p[1] + dt * h.bulk * (d.s2 * q1 - d.s1 * q2);
        // [S1, −S2; S2·V1, S1·V2]·(P1, P2) = (e, c).
        let det = d.s1 * d.s1 * v2 + d.s2 * d.s2 * v1;
        let p1 = (e * d.s1 * v2 + d.s2 * c) / det;
        let p2 = (d.s1 * c - d.s2 * v1 * e) / det;
        if !(p1.is_finite() && p2.is_finite()) {
            return p;
        }
        // max then min, not clamp: a restored state's parameters are only
        // known finite, and clamp panics for Pr > Ps.
        [p1.max(h.pr).min(h.ps), p2.max(h.pr).min(h.ps)]
    }
}

/// The one-step prediction of [`predict`], with the free motion and the
/// command's effect over the horizon `h` taken from the exact solution of
/// the linearized nominal model at t_k instead of one explicit Euler step.
///
/// Over a horizon of milliseconds one Euler step of the hydraulic spring is
/// far from its motion: the rod and the oil column (1c), (1a)–(1b) are an
/// oscillator of ω_h = √(K_h/(m + m0)), 900 rad/s mid-stroke (with K_h =
/// B·(S1²/V1 + S2²/V2)), so ω_h·h = 2.7 over the 3 ms of the valve horizon, where Euler
/// amplifies the free motion by √(1 + (ω_h·h)²) = 2.9 instead of turning it.
/// With K_h, G± and the volumes frozen at t_k, the model
///
/// ```text
///   ỹ' = v,   v' = (E − E_e − b·v − kl·ỹ)/(m + m0),   E' = −K_h·v + G±·x_v     (1), (1c)
///   x_v = u (static valve), or x_v'' = ω²·(u − x_v) − 2ζω·x_v' (the spool)
/// ```
///
/// is linear with u held, and its transition over h is the exponential of
/// its matrix (augmented by the constant u; scaling and squaring of a
/// Taylor series on the states scaled to one unit, ω_h·h at most a few).
/// σ of (6) at t_k + h is then C4·(ỹ_int + h·ỹ_k) + C3·ỹ + C2·v + (E −
/// E_e)/S1 of the solution, with the same rectangle rule for ỹ_int as
/// [`predict`] (so D and [`y_int_next`] keep their form); σ̃ is its value at
/// u = 0 and the slope per ampere of u its change, both linear in G± (the
/// valve drives the mechanics, not the reverse), so one exponential serves
/// both valve directions.
pub fn predict_exact(
    cfg: &Config,
    hyd: &Hydraulics,
    h: f64,
    s: &Sample,
    spool: Option<(SpoolModel, [f64; 2])>,
) -> Prediction {
    let euler = predict(cfg, hyd, h, s);
    let (g, d) = (&cfg.gains, &cfg.design);
    let mass = d.mass();
    let k_h = euler.stiffness;
    let w_h = (k_h / mass).sqrt();
    if !(w_h.is_finite() && w_h > 0.0 && h > 0.0) {
        return euler;
    }
    // States scaled to comparable units: ỹ [m], v/w_h, E'/k_h [m] (E' = E −
    // E_e), then x_v [A], w_v/ω [A], u [A]; the valve enters E'/k_h with
    // gain 1/k_h per (N/s per A) of G, taken as 1 here and applied after.
    let e_e = d.kl * s.y_ref;
    let (n, om, ze) = match spool {
        Some((sm, _)) => (6, sm.omega, sm.zeta),
        None => (4, 0.0, 0.0),
    };
    let mut a = [[0.0f64; 6]; 6];
    a[0][1] = w_h;
    a[1][0] = -d.kl / (mass * w_h);
    a[1][1] = -d.b / mass;
    a[1][2] = k_h / (mass * w_h);
    a[2][1] = -w_h;
    if n == 6 {
        a[2][3] = 1.0 / k_h;
        a[3][4] = om;
        a[4][3] = -om;
        a[4][4] = -2.0 * ze * om;
        a[4][5] = om;
    } else {
        a[2][3] = 1.0 / k_h; // x_v = u: the last state
    }
    let m = expm(&a, n, h);
    let x0 = [
        s.y - s.y_ref,
        s.v / w_h,
        (s.e - e_e) / k_h,
        spool.map_or(0.0, |(_, x)| x[0]),
        spool.map_or(0.0, |(sm, x)| x[1] / sm.omega),
    ];
    let u_col = n - 1;
    // σ of the mechanical states [ỹ, v/w_h, E'/k_h] at t_k + h.
    let c = [g.c3, g.c2 * w_h, k_h / d.s1];
    let sig = |col: &dyn Fn(usize) -> f64| c[0] * col(0) + c[1] * col(1) + c[2] * col(2);
    let mech = sig(&|r| (0..3).map(|j| m[r][j] * x0[j]).sum::<f64>());
    let valve_free = if n == 6 {
        sig(&|r| m[r][3] * x0[3] + m[r][4] * x0[4])
    } else {
        0.0
    };
    let per_u = sig(&|r| m[r][u_col]);
    let int = g.c4 * (s.y_int + h * (s.y - s.y_ref));
    let g_free = if x0[3] >= 0.0 {
        euler.gains.0
    } else {
        euler.gains.1
    };
    let sigma_free = int + mech + g_free * valve_free;
    let slope = (per_u * euler.gains.0, per_u * euler.gains.1);
    if !(sigma_free.is_finite() && slope.0.is_finite() && slope.1.is_finite()) {
        return euler;
    }
    Prediction {
        sigma_free,
        slope,
        ..euler
    }
}

/// ω_h = √(K_h/(m + m0)) [rad/s] at rest in the middle of the stroke, K_h =
/// B·(S1² + S2²)/V0.
pub fn oscillator_frequency(d: &crate::gains::Design, hyd: &Hydraulics) -> f64 {
    (hyd.bulk * (d.s1 * d.s1 + d.s2 * d.s2) / hyd.v0 / d.mass()).sqrt()
}

/// Half the period of the hydraulic oscillator at the rod position `y`,
/// π/ω_h with ω_h = √(B·(S1²/V1 + S2²/V2)/(m + m0)), V1 = V0 + S1·y and
/// V2 = V0 − S2·y (1a)–(1c); at mid-stroke's ω_h where y leaves the chambers
/// no volume.
pub fn half_period(d: &crate::gains::Design, hyd: &Hydraulics, y: f64) -> f64 {
    let (v1, v2) = (hyd.v0 + d.s1 * y, hyd.v0 - d.s2 * y);
    let w_h = (hyd.bulk * (d.s1 * d.s1 / v1 + d.s2 * d.s2 / v2) / d.mass()).sqrt();
    let w_h = if w_h.is_finite() && w_h > 0.0 && v1 > 0.0 && v2 > 0.0 {
        w_h
    } else {
        oscillator_frequency(d, hyd)
    };
    std::f64::consts::PI / w_h
}

/// exp(A·t) of the leading n×n block of `a`, by scaling and squaring of a
/// Taylor series (the block's entries times t of order one or a few).
fn expm(a: &[[f64; 6]; 6], n: usize, t: f64) -> [[f64; 6]; 6] {
    let norm = (0..n)
        .map(|i| (0..n).map(|j| (a[i][j] * t).abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut sq = 0;
    let mut scale = t;
    while norm * scale / t > 0.25 && sq < 40 {
        scale *= 0.5;
        sq += 1;
    }
    let mul = |x: &[[f64; 6]; 6], y: &[[f64; 6]; 6]| {
        let mut z = [[0.0; 6]; 6];
        for i in 0..n {
            for k in 0..n {
                let xik = x[i][k];
                for j in 0..n {
                    z[i][j] += xik * y[k][j];
                }
            }
        }
        z
    };
    let mut b = [[0.0; 6]; 6];
    for i in 0..n {
        for j in 0..n {
            b[i][j] = a[i][j] * scale;
        }
    }
    // I + B + B²/2! + ... + B^12/12!
    let mut sum = [[0.0; 6]; 6];
    let mut term = [[0.0; 6]; 6];
    for i in 0..n {
        sum[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..=12 {
        term = mul(&term, &b);
        for row in term.iter_mut().take(n) {
            for x in row.iter_mut().take(n) {
                *x /= k as f64;
            }
        }
        for i in 0..n {
            for j in 0..n {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..sq {
        sum = mul(&sum, &sum);
    }
    sum
}
