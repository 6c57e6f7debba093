//! The analytic Jacobian of eqs. (1)–(3) against central finite differences
//! of the right-hand side, at random states and inputs away from its kinks.

use fmu_plant::physics::{P_ATM, Y};
use fmu_plant::{Orifice, Params, State};
use nalgebra::SVector;

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The right-hand side as a function of `z = [P1, P2, v, y, u, d, F_load]`.
fn f(p: &Params, z: &SVector<f64, 7>) -> State {
    let x = State::new(z[0], z[1], z[2], z[3]);
    p.rhs(&x, z[4], z[5], z[6])
}

/// Scale of each row (the states' nominals) for the column comparison.
const ROW_NOMINAL: [f64; 4] = [1e7, 1e7, 1.0, 0.1];

/// Checks every column of the analytic Jacobian at `z` against central
/// differences: the largest row-scaled error of a column is within 1e-6 of
/// that column's largest row-scaled entry.
fn check(p: &Params, z: &SVector<f64, 7>, what: &str) {
    let x = State::new(z[0], z[1], z[2], z[3]);
    let j = p.jacobian(&x, z[4], z[5], z[6]);
    for c in 0..7 {
        let analytic: State = if c < 4 {
            j.fx.column(c).into_owned()
        } else {
            j.fw.column(c - 4).into_owned()
        };
        let h = 1e-6 * z[c].abs().max([1e5, 1e5, 0.1, 0.01, 1e-3, 0.1, 1e4][c]);
        let (mut zp, mut zm) = (*z, *z);
        zp[c] += h;
        zm[c] -= h;
        let fd = (f(p, &zp) - f(p, &zm)) / (2.0 * h);
        let (mut err, mut norm) = (0.0f64, 0.0f64);
        for i in 0..4 {
            err = err.max((fd[i] - analytic[i]).abs() / ROW_NOMINAL[i]);
            norm = norm.max(analytic[i].abs() / ROW_NOMINAL[i]);
        }
        assert!(
            err <= 1e-6 * norm || err < 1e-12,
            "{what}: column {c} at z = {z:?}: analytic {analytic:?}, central differences {fd:?}"
        );
    }
}

/// A random point: pressures in `p_range`, inputs with |u| >= 1e-4 A, the
/// rod between the stops or (with `contact`) beyond one by 0.1..2 mm at a
/// speed where the contact force is positive.
fn point(rng: &mut Rng, p: &Params, p_range: (f64, f64), contact: bool) -> SVector<f64, 7> {
    let u = rng.uniform(1e-4, 0.03) * if rng.next() < 0.5 { -1.0 } else { 1.0 };
    let d = rng.uniform(-0.2, 0.2);
    let (y, v) = if contact {
        let depth = rng.uniform(1e-4, 2e-3);
        let y = if rng.next() < 0.5 {
            p.y_min - depth
        } else {
            p.y_max + depth
        };
        // The contact force k_stop*delta -/+ d_stop*delta*ydot stays > 0 for |ydot| < 0.1.
        (y, rng.uniform(-0.1, 0.1) - d)
    } else {
        (
            rng.uniform(p.y_min + 1e-3, p.y_max - 1e-3),
            rng.uniform(-0.5, 0.5),
        )
    };
    let mut pick = || loop {
        let q = rng.uniform(p_range.0, p_range.1);
        // Away from the kinks at P_ATM and P_dissolve (cavitation).
        if (q - P_ATM).abs() > 1e3 && (q - p.P_dissolve).abs() > 1e3 {
            break q;
        }
    };
    let (p1, p2) = (pick(), pick());
    SVector::from([p1, p2, v, y, u, d, rng.uniform(-5e3, 5e3)])
}

#[test]
fn jacobian_matches_central_differences_at_random_points() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let two_way = Params {
        orifice: Orifice::TwoWay,
        ..Params::NOMINAL
    };
    let open = Params {
        end_stops: false,
        ..Params::NOMINAL
    };
    let cavitation = Params {
        cavitation: true,
        ..Params::NOMINAL
    };
    let cases: [(&str, Params, (f64, f64), bool); 6] = [
        ("nominal", Params::NOMINAL, (2e5, 2.9e7), false),
        ("nominal at a stop", Params::NOMINAL, (2e5, 2.9e7), true),
        // Outside [Pr, Ps]: the paper's clamped root has zero slope there.
        (
            "nominal outside [Pr, Ps]",
            Params::NOMINAL,
            (3.05e7, 3.5e7),
            false,
        ),
        ("two_way outside [Pr, Ps]", two_way, (3.05e7, 3.5e7), false),
        ("open stroke", open, (2e5, 2.9e7), false),
        // Both branches of the bulk modulus: below P_ATM and up to P_dissolve.
        ("cavitation", cavitation, (2e4, 4e6), false),
    ];
    let mut n = 0;
    for (name, p, range, contact) in cases {
        for _ in 0..120 {
            let z = point(&mut rng, &p, range, contact);
            assert!(p.in_stroke(z[Y]));
            check(&p, &z, name);
            n += 1;
        }
    }
    assert_eq!(n, 720);
}

#[test]
fn jacobian_kinks_return_the_documented_side() {
    let p = Params::NOMINAL;
    // Paper orifice at P1 = Ps with u > 0: the clamped side, slope 0 from the root.
    let (dp, _) = p.dq1(p.Ps, 0.01);
    let leak_only = -2.0 * p.alpha / (1.0 + p.gamma * 0.01);
    assert_eq!(dp, leak_only);
    // u = 0: the right-sided derivative k*sqrt(Ps - P1) + leakage slope.
    let p1 = 2e7;
    let (_, du) = p.dq1(p1, 0.0);
    let right = p.k * (p.Ps - p1).sqrt() - p.alpha * (p.Ps + p.Pr - 2.0 * p1) * p.gamma;
    assert!((du - right).abs() <= 1e-15 * right.abs());
    // Exactly at an end stop the contact force and its slope are 0 (inside).
    assert_eq!(p.dstop_force(p.y_min, -0.1), (0.0, 0.0));
    assert_eq!(p.dstop_force(p.y_max, 0.1), (0.0, 0.0));
    // two_way at zero pressure drop: an infinite slope, not a finite guess.
    let tw = Params {
        orifice: Orifice::TwoWay,
        ..p
    };
    assert!(!tw.dq1(tw.Ps, 0.01).0.is_finite());
}
