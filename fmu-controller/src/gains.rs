//! Sliding-surface gains C1..C4 from the pole λ, eqs. (9) and (12)–(15), and the
//! realizability condition (21).

/// The nominal plant the controller is designed with (the paper's nomenclature).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// Load mass m [kg].
    pub m: f64,
    /// Rod mass m0 [kg].
    pub m0: f64,
    /// Piston area S1 [m²].
    pub s1: f64,
    /// Piston area S2 [m²].
    pub s2: f64,
    /// Friction coefficient b [N·s/m].
    pub b: f64,
    /// Nominal spring constant kl [N/m].
    pub kl: f64,
}

impl Design {
    /// The paper's nominal values.
    pub const PAPER: Design = Design {
        m: 20.0,
        m0: 50.0,
        s1: 3.1e-3,
        s2: 1.5e-3,
        b: 590.0,
        kl: 125_000.0,
    };

    /// Moving mass m + m0 [kg].
    pub fn mass(&self) -> f64 {
        self.m + self.m0
    }

    /// The smallest λ for which C3 > 0, so C4/C3 > 0 (20): sqrt(kl/(3(m+m0))) (21).
    pub fn lambda_min(&self) -> f64 {
        (self.kl / (3.0 * self.mass())).sqrt()
    }
}

/// The sliding-surface coefficients of eq. (6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// C1 [1], multiplies P̃2.
    pub c1: f64,
    /// C2 [Pa·s/m], multiplies ṽ.
    pub c2: f64,
    /// C3 [Pa/m], multiplies ỹ.
    pub c3: f64,
    /// C4 [Pa/(m·s)], multiplies ỹ_int.
    pub c4: f64,
}

impl Gains {
    /// Pole placement of (12) at a triple pole s = −λ.
    pub fn from_lambda(lambda: f64, d: &Design) -> Gains {
        let mm = d.mass();
        Gains {
            c1: -d.s2 / d.s1,                               // (9)
            c2: (3.0 * lambda * mm - d.b) / d.s1,           // (13)
            c3: (3.0 * lambda * lambda * mm - d.kl) / d.s1, // (14)
            c4: lambda * lambda * lambda * mm / d.s1,       // (15), sign corrected: C4 > 0
        }
    }

    /// Whether all four are finite numbers.
    pub fn all_finite(&self) -> bool {
        [self.c1, self.c2, self.c3, self.c4]
            .iter()
            .all(|c| c.is_finite())
    }

    /// The coefficients [a2, a1, a0] of the monic sliding-mode characteristic
    /// polynomial (12), s³ + a2·s² + a1·s + a0, for these gains and `d`.
    pub fn characteristic_polynomial(&self, d: &Design) -> [f64; 3] {
        let mm = d.mass();
        [
            (d.s1 * self.c2 + d.b) / mm,  // (12)
            (d.s1 * self.c3 + d.kl) / mm, // (12)
            d.s1 * self.c4 / mm,          // (12)
        ]
    }
}
