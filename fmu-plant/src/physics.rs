//! The plant of the paper, eqs. (1a)–(1d) with the valve flows (2)–(3).
//!
//! All quantities are SI; the valve current `u` is in amperes. State vector
//! `x = [P1, P2, v, y]` (Pa, Pa, m/s, m).

use nalgebra::SVector;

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
    #[inline]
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
}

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
    };

    /// Chamber volumes `(V0 + S1·y, V0 − S2·y)` [m³].
    #[inline]
    pub fn volumes(&self, y: f64) -> (f64, f64) {
        (self.V0 + self.S1 * y, self.V0 - self.S2 * y)
    }

    /// Whether both chamber volumes are positive at `y` (inside the stroke).
    #[inline]
    pub fn in_stroke(&self, y: f64) -> bool {
        let (v1, v2) = self.volumes(y);
        v1 > 0.0 && v2 > 0.0
    }

    /// The open stroke `(−V0/S1, V0/S2)` [m].
    pub fn stroke(&self) -> (f64, f64) {
        (-self.V0 / self.S1, self.V0 / self.S2)
    }

    /// Leakage term `α(Ps + Pr − 2P)/(1 + γ|u|)` shared by (2) and (3).
    #[inline]
    fn leakage(&self, p: f64, u: f64) -> f64 {
        self.alpha * (self.Ps + self.Pr - 2.0 * p) / (1.0 + self.gamma * u.abs())
    }

    /// Flow into chamber 1 [m³/s], eq. (2).
    #[inline]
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
    #[inline]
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

    /// The right-hand side of eqs. (1a)–(1d): `ẋ = f(x, u, d, F_load)`.
    ///
    /// `F_load` [N] opposes extension and enters (1c) as `−F_load`. Outside the
    /// stroke the result is meaningless (a chamber volume is ≤ 0); callers
    /// check [`Params::in_stroke`].
    #[inline]
    pub fn rhs(&self, x: &State, u: f64, d: f64, f_load: f64) -> State {
        let (p1, p2, v, y) = (x[P1], x[P2], x[V], x[Y]);
        let (v1, v2) = self.volumes(y);
        let dp1 = self.B / v1 * (self.q1(p1, u) - self.S1 * v); // (1a)
        let dp2 = self.B / v2 * (self.q2(p2, u) + self.S2 * v); // (1b)
        let dv =
            (self.S1 * p1 - self.S2 * p2 - self.b * v - self.kl * y - f_load) / (self.m + self.m0); // (1c), with the external load
        let dy = v + d; // (1d)
        State::new(dp1, dp2, dv, dy)
    }
}

impl Default for Params {
    fn default() -> Self {
        Params::NOMINAL
    }
}
