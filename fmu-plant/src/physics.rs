//! The plant of the paper, eqs. (1a)–(1d) with the valve flows (2)–(3),
//! and two optional effects beyond the paper: end stops
//! ([`Params::stop_force`]) and cavitation through an entrained-air bulk
//! modulus ([`Params::bulk_modulus`]).
//!
//! All quantities are SI; the valve current `u` is in amperes. State vector
//! `x = [P1, P2, v, y]` (Pa, Pa, m/s, m).

use fmi_layer::math;
use nalgebra::{SMatrix, SVector};

/// The state vector `[P1, P2, v, y]`.
pub type State = SVector<f64, 4>;

/// Indices into [`State`].
pub const P1: usize = 0;
pub const P2: usize = 1;
pub const V: usize = 2;
pub const Y: usize = 3;

/// How the valve's turbulent orifice treats a pressure outside `[Pr, Ps]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orifice {
    /// Eqs. (2)–(3) verbatim, each sqrt argument clamped at 0: no flow through
    /// a metering edge whose pressure drop has the wrong sign.
    Paper,
    /// Turbulent orifice with a signed sqrt, `sign(Δp)·sqrt(|Δp|)`: the flow
    /// reverses when a chamber pressure leaves `[Pr, Ps]`.
    TwoWay,
}

impl Orifice {
    /// The FMI enumeration value (1 = paper, 2 = two_way).
    pub fn code(self) -> i32 {
        match self {
            Orifice::Paper => 1,
            Orifice::TwoWay => 2,
        }
    }

    /// From the FMI enumeration value.
    pub fn from_code(c: i32) -> Option<Self> {
        match c {
            1 => Some(Orifice::Paper),
            2 => Some(Orifice::TwoWay),
            _ => None,
        }
    }

    /// The orifice's root of a pressure drop `dp` [Pa] → [Pa^1/2].
    #[inline(always)]
    pub fn root(self, dp: f64) -> f64 {
        match self {
            Orifice::Paper => dp.max(0.0).sqrt(),
            Orifice::TwoWay => dp.signum() * dp.abs().sqrt(),
        }
    }
}

/// The plant's parameters, named as in the paper's nomenclature.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Effective bulk modulus [Pa].
    pub B: f64,
    /// Supply pressure [Pa] (absolute).
    pub Ps: f64,
    /// Return pressure [Pa] (absolute).
    pub Pr: f64,
    /// Rod mass [kg].
    pub m0: f64,
    /// Piston area, chamber 1 (cap side) [m²].
    pub S1: f64,
    /// Piston area, chamber 2 (rod side) [m²].
    pub S2: f64,
    /// Chamber volume at y = 0 [m³].
    pub V0: f64,
    /// Load mass [kg].
    pub m: f64,
    /// Viscous friction [kg/s].
    pub b: f64,
    /// Spring stiffness [N/m].
    pub kl: f64,
    /// Valve flow gain [m³ s⁻¹ A⁻¹ Pa^-1/2].
    pub k: f64,
    /// Valve leakage coefficient [m³ s⁻¹ Pa⁻¹].
    pub alpha: f64,
    /// Leakage reduction with the opening [1/A]: `1 + γ|u|` must be
    /// dimensionless with u in amperes (the nomenclature prints s⁻¹, a typo).
    pub gamma: f64,
    /// Orifice model outside `[Pr, Ps]`.
    pub orifice: Orifice,
    /// Whether the cylinder has end stops at `y_min` and `y_max`.
    pub end_stops: bool,
    /// Lower end stop [m] (the piston touches the cap-side stop).
    pub y_min: f64,
    /// Upper end stop [m] (the piston touches the rod-side stop).
    pub y_max: f64,
    /// Contact stiffness of the end stops [N/m].
    pub k_stop: f64,
    /// Hunt–Crossley contact damping of the end stops [N·s/m²].
    pub d_stop: f64,
    /// Whether the bulk modulus depends on pressure (entrained air).
    pub cavitation: bool,
    /// Volume of undissolved air per volume of liquid at atmospheric
    /// pressure [1].
    pub air_fraction: f64,
    /// Polytropic index of the air [1].
    pub n_poly: f64,
    /// Pressure at and above which all entrained air is dissolved [Pa]
    /// (absolute); there the bulk modulus is exactly `B`.
    pub P_dissolve: f64,
}

/// Atmospheric pressure [Pa], the reference of `air_fraction`.
pub const P_ATM: f64 = 101_325.0;

impl Params {
    /// The nomenclature's values.
    pub const NOMINAL: Params = Params {
        B: 2.2e9,
        Ps: 300e5,
        Pr: 1e5,
        m0: 50.0,
        S1: 3.1e-3,
        S2: 1.5e-3,
        V0: 0.458e-3,
        m: 20.0,
        b: 590.0,
        kl: 125000.0,
        k: 1.46e-5,
        alpha: 4.605e-13,
        gamma: 10622.0,
        orifice: Orifice::Paper,
        end_stops: true,
        y_min: -0.05,
        y_max: 0.27,
        k_stop: 1e9,
        d_stop: 5e9,
        cavitation: false,
        air_fraction: 0.005,
        n_poly: 1.4,
        P_dissolve: 3e6,
    };

    /// Chamber volumes `(V0 + S1·y, V0 − S2·y)` [m³].
    #[inline(always)]
    pub fn volumes(&self, y: f64) -> (f64, f64) {
        (self.V0 + self.S1 * y, self.V0 - self.S2 * y)
    }

    /// Whether both chamber volumes are positive at `y` (inside the stroke).
    #[inline(always)]
    pub fn in_stroke(&self, y: f64) -> bool {
        let (v1, v2) = self.volumes(y);
        v1 > 0.0 && v2 > 0.0
    }

    /// The open stroke `(−V0/S1, V0/S2)` [m].
    pub fn stroke(&self) -> (f64, f64) {
        (-self.V0 / self.S1, self.V0 / self.S2)
    }

    /// Leakage term `α(Ps + Pr − 2P)/(1 + γ|u|)` shared by (2) and (3).
    #[inline(always)]
    fn leakage(&self, p: f64, u: f64) -> f64 {
        self.alpha * (self.Ps + self.Pr - 2.0 * p) / (1.0 + self.gamma * u.abs())
    }

    /// Flow into chamber 1 [m³/s], eq. (2).
    #[inline(always)]
    pub fn q1(&self, p1: f64, u: f64) -> f64 {
        let o = self.orifice;
        // (2): u ≥ 0 meters supply → chamber 1; u < 0 meters chamber 1 → return.
        let root = if u >= 0.0 {
            o.root(self.Ps - p1)
        } else {
            o.root(p1 - self.Pr)
        };
        self.k * u * root + self.leakage(p1, u)
    }

    /// Flow into chamber 2 [m³/s], eq. (3).
    #[inline(always)]
    pub fn q2(&self, p2: f64, u: f64) -> f64 {
        let o = self.orifice;
        // (3): u ≥ 0 meters chamber 2 → return; u < 0 meters supply → chamber 2.
        let root = if u >= 0.0 {
            o.root(p2 - self.Pr)
        } else {
            o.root(self.Ps - p2)
        };
        -self.k * u * root + self.leakage(p2, u)
    }

    /// Hydraulic force `S1·P1 − S2·P2` [N].
    #[inline]
    pub fn f_hyd(&self, x: &State) -> f64 {
        self.S1 * x[P1] - self.S2 * x[P2]
    }

    /// Whether `y` is beyond an end stop (always false without end stops).
    #[inline(always)]
    pub fn in_contact(&self, y: f64) -> bool {
        self.end_stops && (y < self.y_min || y > self.y_max)
    }

    /// Force of the end stops on the rod [N] at position `y` and rod speed
    /// `ydot = v + d` [m/s]: the Hunt–Crossley contact law with exponent 1,
    /// `F = k_stop·δ + d_stop·δ·dδ/dt` for a penetration `δ > 0`, never
    /// pulling (clamped at 0). Exactly 0 between the stops and without end
    /// stops.
    #[inline(always)]
    pub fn stop_force(&self, y: f64, ydot: f64) -> f64 {
        if !self.end_stops {
            0.0
        } else if y < self.y_min {
            let delta = self.y_min - y;
            (self.k_stop * delta - self.d_stop * delta * ydot).max(0.0)
        } else if y > self.y_max {
            let delta = y - self.y_max;
            -(self.k_stop * delta + self.d_stop * delta * ydot).max(0.0)
        } else {
            0.0
        }
    }

    /// Effective bulk modulus [Pa] at the absolute pressure `p` [Pa].
    ///
    /// Without cavitation, the constant `B` of eqs. (1a)–(1b). With it, the
    /// liquid/entrained-air mixture of Merritt (*Hydraulic Control Systems*,
    /// 1967), the form Simscape's hydraulic fluid blocks use,
    ///
    /// ```text
    /// E(p) = B·(1 + a·θ) / (1 + a·B·(θ/(n·p) − θ')),   a = air_fraction·(P_ATM/p)^(1/n),
    /// ```
    ///
    /// with `θ(p)` the entrained share of the air: 1 up to `P_ATM`, falling
    /// smoothly (cubic smoothstep, `θ'` its derivative) to 0 at
    /// `P_dissolve`, where all air is dissolved, as in Simscape's isothermal
    /// liquid with air dissolution. `E = B` exactly at and above
    /// `P_dissolve`; as `p → 0`, `E → n·p → 0`, so a chamber pressure cannot
    /// reach 0. `E = 0` for `p ≤ 0`.
    #[inline(always)]
    pub fn bulk_modulus(&self, p: f64) -> f64 {
        if !self.cavitation || p >= self.P_dissolve {
            return self.B;
        }
        if !(p > 0.0) {
            return 0.0;
        }
        let (theta, dtheta) = if p <= P_ATM {
            (1.0, 0.0)
        } else {
            let span = self.P_dissolve - P_ATM;
            let s = (p - P_ATM) / span;
            (1.0 - s * s * (3.0 - 2.0 * s), -6.0 * s * (1.0 - s) / span)
        };
        let a = self.air_fraction * math::pow(P_ATM / p, 1.0 / self.n_poly);
        self.B * (1.0 + a * theta) / (1.0 + a * self.B * (theta / (self.n_poly * p) - dtheta))
    }

    /// The right-hand side of eqs. (1a)–(1d): `ẋ = f(x, u, d, F_load)`.
    ///
    /// `F_load` [N] opposes extension and enters (1c) as `−F_load`. With end
    /// stops, their contact force is added to (1c) beyond a stop; between
    /// the stops the expression is exactly the paper's. With cavitation, `B`
    /// becomes [`Params::bulk_modulus`] of each chamber's pressure. Outside
    /// the stroke the result is meaningless (a chamber volume is ≤ 0);
    /// callers check [`Params::in_stroke`].
    #[inline(always)]
    pub fn rhs(&self, x: &State, u: f64, d: f64, f_load: f64) -> State {
        let (p1, p2, y) = (x[P1], x[P2], x[Y]);
        let (v1, v2) = self.volumes(y);
        let (n1, n2, force) = self.balance(x, u, d, f_load);
        let dp1 = self.bulk_modulus(p1) / v1 * n1; // (1a)
        let dp2 = self.bulk_modulus(p2) / v2 * n2; // (1b)
        let dv = force / (self.m + self.m0); // (1c)
        let dy = x[V] + d; // (1d)
        State::new(dp1, dp2, dv, dy)
    }

    /// The balances inside eqs. (1a)–(1c): the net flows into chambers 1
    /// and 2, `Q1 − S1·v` and `Q2 + S2·v` [m³/s], and the net force on the
    /// rod [N] (hydraulic, friction, spring, `−F_load`, and the end stops
    /// beyond a stop). An equilibrium with `dy/dt = 0` is a zero of all
    /// three with `v = −d`.
    ///
    /// Beyond a stop, the chambers see the rod's actual speed `v + d`
    /// instead of `v`: the stop holds the rod (`dy/dt → 0`, so `v → −d`),
    /// and the perturbation `d` must not keep compressing a chamber whose
    /// volume no longer changes (with `v`, P1 and P2 would drift without
    /// bound at a stop whenever `d ≠ 0`).
    #[inline(always)]
    pub fn balance(&self, x: &State, u: f64, d: f64, f_load: f64) -> (f64, f64, f64) {
        let (p1, p2, v, y) = (x[P1], x[P2], x[V], x[Y]);
        let contact = self.in_contact(y);
        let w = if contact { v + d } else { v };
        let n1 = self.q1(p1, u) - self.S1 * w;
        let n2 = self.q2(p2, u) + self.S2 * w;
        let mut force = self.S1 * p1 - self.S2 * p2 - self.b * v - self.kl * y - f_load;
        if contact {
            force += self.stop_force(y, v + d);
        }
        (n1, n2, force)
    }
}

/// Eqs. (1a)–(1d) prepared for the stages of one Co-Simulation step with
/// the inputs held, the paper's orifice, no cavitation and a static valve:
/// what depends only on the parameters and the inputs (`k·u`, `1 + γ|u|`,
/// `Ps + Pr`, `m + m0`, which metering edges `u` opens) is evaluated once,
/// at [`Params::held`], not at every stage. [`Held::rhs`] is
/// [`Params::rhs`] bit for bit: the same roundings in the same order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Held<'a> {
    /// The parameters.
    p: &'a Params,
    /// `k·u` of (2).
    ku: f64,
    /// `−k·u` of (3), as `(−k)·u`.
    nku: f64,
    /// `1 + γ|u|` of the leakage, once per chamber (the two chambers'
    /// terms are worked out side by side, from pairs of equal values).
    den: [f64; 2],
    /// `Ps + Pr` of the leakage, once per chamber.
    ps_pr: [f64; 2],
    /// `α` of the leakage, once per chamber.
    alpha: [f64; 2],
    /// `B` of (1a)–(1b), once per chamber.
    bulk: [f64; 2],
    /// `V0` of the chamber volumes, once per chamber.
    v0: [f64; 2],
    /// The rod's areas as the volumes take them, `(S1, −S2)`: `V0 + S1·y`,
    /// `V0 + (−S2)·y` (a negated factor rounds as the subtraction does).
    area: [f64; 2],
    /// `m + m0` of (1c).
    mass: f64,
    /// The metering edges `u` opens, as the pressure drops across them
    /// `Δp_i = s_i·P_i + c_i`: `u ≥ 0` (supply → chamber 1, chamber 2 →
    /// return) gives `Ps − P1` and `P2 − Pr`, `u < 0` gives `P1 − Pr` and
    /// `Ps − P2`. A sign of ±1 and an addition round as the subtraction
    /// does, so the drops keep their bits without a branch per stage.
    s: [f64; 2],
    /// The other side's pressure of each edge: `Ps` or `−Pr`.
    c: [f64; 2],
    u: f64,
    d: f64,
    f_load: f64,
}

impl Params {
    /// The stages' [`Held`] right-hand side at the held inputs, if it
    /// applies: the paper's orifice and no cavitation (the caller checks the
    /// valve is static).
    ///
    /// With end stops, the stops must lie inside the stroke (both dead
    /// volumes `V0 + S1·y_min`, `V0 − S2·y_max` positive, as the plant's
    /// parameter check demands): then a rod between them is inside the
    /// stroke, since rounding is monotonic, and [`Held::rhs`] tests only
    /// the stops.
    #[inline]
    pub fn held(&self, u: f64, d: f64, f_load: f64) -> Option<Held<'_>> {
        if self.orifice != Orifice::Paper || self.cavitation {
            return None;
        }
        if self.end_stops
            && !(self.V0 + self.S1 * self.y_min > 0.0 && self.V0 - self.S2 * self.y_max > 0.0)
        {
            return None;
        }
        let (s, c) = if u >= 0.0 {
            ([-1.0, 1.0], [self.Ps, -self.Pr])
        } else {
            ([1.0, -1.0], [-self.Pr, self.Ps])
        };
        Some(Held {
            p: self,
            ku: self.k * u,
            nku: -self.k * u,
            den: [1.0 + self.gamma * u.abs(); 2],
            ps_pr: [self.Ps + self.Pr; 2],
            alpha: [self.alpha; 2],
            bulk: [self.B; 2],
            v0: [self.V0; 2],
            area: [self.S1, -self.S2],
            mass: self.m + self.m0,
            s,
            c,
            u,
            d,
            f_load,
        })
    }
}

impl Held<'_> {
    /// The parameters and the held inputs `(u, d, F_load)`.
    #[inline(always)]
    pub fn at(&self) -> (&Params, f64, f64, f64) {
        (self.p, self.u, self.d, self.f_load)
    }

    /// Eqs. (1a)–(1d) at `x` between the end stops (`STOPS`: whether the
    /// plant has them) and inside the stroke. `Err(Beyond::Stop)` beyond a
    /// stop, or with `y` NaN: the caller checks the stroke and evaluates
    /// [`Params::rhs`] there; `Err(Beyond::Stroke)` (without stops) outside
    /// the stroke ([`Params::in_stroke`]).
    #[inline(always)]
    pub fn rhs<const STOPS: bool>(&self, x: &State) -> Result<State, Beyond> {
        let p = self.p;
        let (p1, p2, v, y) = (x[P1], x[P2], x[V], x[Y]);
        if STOPS {
            // Beyond a stop (or y NaN); between them, inside the stroke
            // (Params::held).
            if !(y >= p.y_min && y <= p.y_max) {
                return Err(Beyond::Stop);
            }
        } else if !p.in_stroke(y) {
            return Err(Beyond::Stroke);
        }
        let v1 = self.v0[0] + self.area[0] * y;
        let v2 = self.v0[1] + self.area[1] * y;
        // The roots of (2) and (3).
        let r1 = Orifice::Paper.root(self.s[0] * p1 + self.c[0]);
        let r2 = Orifice::Paper.root(self.s[1] * p2 + self.c[1]);
        let q1 = self.ku * r1 + self.alpha[0] * (self.ps_pr[0] - 2.0 * p1) / self.den[0]; // (2)
        let q2 = self.nku * r2 + self.alpha[1] * (self.ps_pr[1] - 2.0 * p2) / self.den[1]; // (3)
        let n1 = q1 - self.area[0] * v;
        let n2 = q2 - self.area[1] * v;
        let force = p.S1 * p1 - p.S2 * p2 - p.b * v - p.kl * y - self.f_load;
        Ok(State::new(
            self.bulk[0] / v1 * n1, // (1a)
            self.bulk[1] / v2 * n2, // (1b)
            force / self.mass,      // (1c)
            v + self.d,             // (1d)
        ))
    }
}

/// Where [`Held::rhs`] does not apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Beyond {
    /// Outside the open stroke: a chamber volume is ≤ 0.
    Stroke,
    /// Beyond an end stop: the contact force enters (1c).
    Stop,
}

impl Default for Params {
    fn default() -> Self {
        Params::NOMINAL
    }
}

/// The analytic Jacobian of [`Params::rhs`]: `fx = ∂f/∂x` (4×4, columns
/// `P1, P2, v, y`) and `fw = ∂f/∂(u, d, F_load)` (4×3).
///
/// Where the right-hand side has a kink, the derivative of the branch that
/// [`Params::rhs`] evaluates at that point is returned:
/// - the paper's clamped sqrt `sqrt(max(Δp, 0))` at `Δp ≤ 0`: 0, the
///   derivative of the clamped side (at `Δp = 0` the other side's is
///   infinite); `two_way` at `Δp = 0` has an infinite derivative and returns
///   a non-finite entry (refused by the FMI layer);
/// - `u = 0` (the valve's metering edges switch, and `|u|` in the leakage):
///   the right-sided derivative, `u → 0+`;
/// - the end stops at `y = y_min`, `y = y_max`: the inside's derivative (0),
///   and 0 where the contact force is clamped at 0 (never pulling);
/// - the cavitation bulk modulus at `p = P_ATM`: the derivative from below;
///   at `p ≥ P_dissolve`: 0 (constant `B`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobian {
    /// `∂f/∂x`, `fx[(i, j)] = ∂ẋ_i/∂x_j`.
    pub fx: SMatrix<f64, 4, 4>,
    /// `∂f/∂(u, d, F_load)`.
    pub fw: SMatrix<f64, 4, 3>,
}

/// Indices of the inputs in [`Jacobian::fw`].
pub const U: usize = 0;
/// See [`U`].
pub const D: usize = 1;
/// See [`U`].
pub const F_LOAD: usize = 2;

impl Orifice {
    /// The derivative of [`Orifice::root`] at `dp` (see [`Jacobian`] for
    /// the kink at 0).
    #[inline]
    pub fn droot(self, dp: f64) -> f64 {
        match self {
            Orifice::Paper if dp > 0.0 => 0.5 / dp.sqrt(),
            Orifice::Paper => 0.0,
            Orifice::TwoWay => 0.5 / dp.abs().sqrt(),
        }
    }
}

impl Params {
    /// `(∂Q1/∂P1, ∂Q1/∂u)` of eq. (2).
    #[inline]
    pub fn dq1(&self, p1: f64, u: f64) -> (f64, f64) {
        let o = self.orifice;
        let (root, droot_dp) = if u >= 0.0 {
            (o.root(self.Ps - p1), -o.droot(self.Ps - p1))
        } else {
            (o.root(p1 - self.Pr), o.droot(p1 - self.Pr))
        };
        let (dl_dp, dl_du) = self.dleakage(p1, u);
        // u·root(Δp) is identically 0 in p at u = 0, whatever root' is.
        let dp = if u == 0.0 { 0.0 } else { self.k * u * droot_dp };
        (dp + dl_dp, self.k * root + dl_du)
    }

    /// `(∂Q2/∂P2, ∂Q2/∂u)` of eq. (3).
    #[inline]
    pub fn dq2(&self, p2: f64, u: f64) -> (f64, f64) {
        let o = self.orifice;
        let (root, droot_dp) = if u >= 0.0 {
            (o.root(p2 - self.Pr), o.droot(p2 - self.Pr))
        } else {
            (o.root(self.Ps - p2), -o.droot(self.Ps - p2))
        };
        let (dl_dp, dl_du) = self.dleakage(p2, u);
        let dp = if u == 0.0 {
            0.0
        } else {
            -self.k * u * droot_dp
        };
        (dp + dl_dp, -self.k * root + dl_du)
    }

    /// `(∂/∂P, ∂/∂u)` of the leakage term (right-sided in `u` at 0).
    #[inline]
    fn dleakage(&self, p: f64, u: f64) -> (f64, f64) {
        let den = 1.0 + self.gamma * u.abs();
        let sign = if u >= 0.0 { 1.0 } else { -1.0 };
        (
            -2.0 * self.alpha / den,
            -self.alpha * (self.Ps + self.Pr - 2.0 * p) * self.gamma * sign / (den * den),
        )
    }

    /// `(∂F/∂y, ∂F/∂ẏ)` of [`Params::stop_force`] (0 between the stops and
    /// where the force is clamped at 0).
    #[inline]
    pub fn dstop_force(&self, y: f64, ydot: f64) -> (f64, f64) {
        if !self.end_stops {
            (0.0, 0.0)
        } else if y < self.y_min {
            let delta = self.y_min - y;
            if self.k_stop * delta - self.d_stop * delta * ydot > 0.0 {
                (-self.k_stop + self.d_stop * ydot, -self.d_stop * delta)
            } else {
                (0.0, 0.0)
            }
        } else if y > self.y_max {
            let delta = y - self.y_max;
            if self.k_stop * delta + self.d_stop * delta * ydot > 0.0 {
                (-self.k_stop - self.d_stop * ydot, -self.d_stop * delta)
            } else {
                (0.0, 0.0)
            }
        } else {
            (0.0, 0.0)
        }
    }

    /// `dE/dp` of [`Params::bulk_modulus`] (see [`Jacobian`] for the kinks).
    pub fn dbulk_modulus(&self, p: f64) -> f64 {
        if !self.cavitation || p >= self.P_dissolve || !(p > 0.0) {
            return 0.0;
        }
        let n = self.n_poly;
        let (theta, dtheta, ddtheta) = if p <= P_ATM {
            (1.0, 0.0, 0.0)
        } else {
            let span = self.P_dissolve - P_ATM;
            let s = (p - P_ATM) / span;
            (
                1.0 - s * s * (3.0 - 2.0 * s),
                -6.0 * s * (1.0 - s) / span,
                -6.0 * (1.0 - 2.0 * s) / (span * span),
            )
        };
        let a = self.air_fraction * math::pow(P_ATM / p, 1.0 / n);
        let da = -a / (n * p);
        let num = self.B * (1.0 + a * theta);
        let dnum = self.B * (da * theta + a * dtheta);
        let g = theta / (n * p) - dtheta;
        let dg = dtheta / (n * p) - theta / (n * p * p) - ddtheta;
        let den = 1.0 + a * self.B * g;
        let dden = self.B * (da * g + a * dg);
        (dnum * den - num * dden) / (den * den)
    }

    /// The Jacobian of eqs. (1a)–(1d) at `x` and the inputs (see
    /// [`Jacobian`]); like [`Params::rhs`], meaningful inside the stroke.
    pub fn jacobian(&self, x: &State, u: f64, d: f64, f_load: f64) -> Jacobian {
        let (p1, p2, v, y) = (x[P1], x[P2], x[V], x[Y]);
        let (v1, v2) = self.volumes(y);
        let (n1, n2, _) = self.balance(x, u, d, f_load);
        let (e1, e2) = (self.bulk_modulus(p1), self.bulk_modulus(p2));
        let (de1, de2) = (self.dbulk_modulus(p1), self.dbulk_modulus(p2));
        let (dq1_dp, dq1_du) = self.dq1(p1, u);
        let (dq2_dp, dq2_du) = self.dq2(p2, u);
        let contact = self.in_contact(y);
        // ∂w/∂d of the chambers' rod speed w (v, or v + d beyond a stop).
        let dw_dd = if contact { 1.0 } else { 0.0 };
        let (g1, g2) = (e1 / v1, e2 / v2);
        let mut fx = SMatrix::<f64, 4, 4>::zeros();
        let mut fw = SMatrix::<f64, 4, 3>::zeros();
        // (1a): dP1 = E(P1)/(V0 + S1·y)·(Q1 − S1·w)
        fx[(P1, P1)] = de1 / v1 * n1 + g1 * dq1_dp;
        fx[(P1, V)] = -g1 * self.S1;
        fx[(P1, Y)] = -g1 * self.S1 / v1 * n1;
        fw[(P1, U)] = g1 * dq1_du;
        fw[(P1, D)] = -g1 * self.S1 * dw_dd;
        // (1b): dP2 = E(P2)/(V0 − S2·y)·(Q2 + S2·w)
        fx[(P2, P2)] = de2 / v2 * n2 + g2 * dq2_dp;
        fx[(P2, V)] = g2 * self.S2;
        fx[(P2, Y)] = g2 * self.S2 / v2 * n2;
        fw[(P2, U)] = g2 * dq2_du;
        fw[(P2, D)] = g2 * self.S2 * dw_dd;
        // (1c): dv = (S1·P1 − S2·P2 − b·v − kl·y − F_load + F_stop)/(m + m0)
        let mass = self.m + self.m0;
        let (ds_dy, ds_dydot) = if contact {
            self.dstop_force(y, v + d)
        } else {
            (0.0, 0.0)
        };
        fx[(V, P1)] = self.S1 / mass;
        fx[(V, P2)] = -self.S2 / mass;
        fx[(V, V)] = (-self.b + ds_dydot) / mass;
        fx[(V, Y)] = (-self.kl + ds_dy) / mass;
        fw[(V, D)] = ds_dydot / mass;
        fw[(V, F_LOAD)] = -1.0 / mass;
        // (1d): dy = v + d
        fx[(Y, V)] = 1.0;
        fw[(Y, D)] = 1.0;
        Jacobian { fx, fw }
    }
}

#[cfg(test)]
mod held_tests {
    use super::*;

    /// [`Held::rhs`] is [`Params::rhs`] bit for bit, over states on both
    /// sides of the supply and return pressures (clamped orifice), both signs
    /// of u and u = ±0, loads and perturbations, with and without end stops;
    /// beyond a stop and outside the stroke it says so.
    #[test]
    fn held_is_the_rhs_bit_for_bit() {
        let (mut same, mut stops, mut strokes) = (0, 0, 0);
        for end_stops in [true, false] {
            let p = Params {
                kl: 150_000.0,
                end_stops,
                ..Params::NOMINAL
            };
            for u in [0.013, -0.007, 0.0, -0.0, 0.02, -1e-9, 1.5] {
                for (d, f_load) in [(0.1, 0.0), (-0.3, 2e4), (0.0, -0.0)] {
                    let held = p.held(u, d, f_load).unwrap();
                    for i in 0..=22 {
                        let s = i as f64 / 20.0;
                        // And the pressures at the metering edges' ends.
                        let (p1, p2) = match i {
                            21 => (p.Ps, p.Pr),
                            22 => (p.Pr, p.Ps),
                            _ => (-1e5 + 3.2e7 * s, 3.1e7 - 3.2e7 * s * s),
                        };
                        for y in [-0.2, -0.06, -0.01, 0.0, 0.1, 0.28, 0.31] {
                            let x = State::new(p1, p2, 0.4 * s - 0.2, y);
                            let f = if end_stops {
                                held.rhs::<true>(&x)
                            } else {
                                held.rhs::<false>(&x)
                            };
                            match f {
                                Ok(f) => {
                                    let want = p.rhs(&x, u, d, f_load);
                                    assert_eq!(
                                        f.map(f64::to_bits),
                                        want.map(f64::to_bits),
                                        "u {u}, d {d}, F_load {f_load}, x {x:?}"
                                    );
                                    assert!(p.in_stroke(y) && !p.in_contact(y));
                                    same += 1;
                                }
                                Err(Beyond::Stop) => {
                                    assert!(end_stops && p.in_contact(y));
                                    stops += 1;
                                }
                                Err(Beyond::Stroke) => {
                                    assert!(!end_stops && !p.in_stroke(y));
                                    strokes += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
        assert!(
            same > 1000 && stops > 100 && strokes > 100,
            "{same} {stops} {strokes}"
        );
    }

    /// Held does not serve the features it leaves out.
    #[test]
    fn held_only_for_the_papers_orifice_without_cavitation() {
        let two_way = Params {
            orifice: Orifice::TwoWay,
            ..Params::NOMINAL
        };
        let cavitation = Params {
            cavitation: true,
            ..Params::NOMINAL
        };
        assert!(two_way.held(0.01, 0.0, 0.0).is_none());
        assert!(cavitation.held(0.01, 0.0, 0.0).is_none());
        assert!(Params::NOMINAL.held(0.01, 0.0, 0.0).is_some());
    }
}
