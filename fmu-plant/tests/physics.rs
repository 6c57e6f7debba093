//! Physics tests of eqs. (1)–(3), against hand-computed or independently
//! solved references (never the code under test).

use fmu_plant::physics::{P1, P2, V, Y};
use fmu_plant::{Orifice, P_START_DEFAULT, Params, Plant, SolverSettings, State};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn with(orifice: Orifice) -> Params {
    Params {
        orifice,
        ..Params::NOMINAL
    }
}

// Expected values computed by hand (Python, math module) from the printed
// formulas with k = 1.46e-5, alpha = 4.605e-13, gamma = 10622, Ps = 300e5,
// Pr = 1e5, e.g. case A:
//   Q1 = k*u*sqrt(Ps-P1) + alpha*(Ps+Pr-2*P1)/(1+gamma*u)
//      = 1.46e-7*sqrt(1e7) + 4.605e-13*(-9.9e6)/107.22.
const TOL: f64 = 1e-12;

#[test]
fn flows_u_positive() {
    // (2), (3), u >= 0 branch; P1 = 200 bar, P2 = 100 bar.
    for o in [Orifice::Paper, Orifice::TwoWay] {
        let p = with(o);
        assert!(rel(p.q1(2e7, 0.01), 0.0004616500187986853) < TOL);
        assert!(rel(p.q2(1e7, 0.01), -0.000459334896931095) < TOL);
    }
}

#[test]
fn flows_u_negative() {
    // (2), (3), u < 0 branch: 1 - gamma*u = 1 + gamma*|u|.
    for o in [Orifice::Paper, Orifice::TwoWay] {
        let p = with(o);
        assert!(rel(p.q1(2e7, -0.01), -0.0006513399938632057) < TOL);
        assert!(rel(p.q2(1e7, -0.01), 0.0006529752279973701) < TOL);
    }
}

#[test]
fn flows_u_zero_is_leakage_only() {
    let p = with(Orifice::Paper);
    // alpha*(Ps+Pr-2*P1) = 4.605e-13*(-9.9e6)
    assert!(rel(p.q1(2e7, 0.0), -4.55895e-06) < TOL);
    assert!(rel(p.q2(2e7, 0.0), -4.55895e-06) < TOL);
}

#[test]
fn flows_outside_pr_ps_paper_clamps() {
    let p = with(Orifice::Paper);
    // u > 0, P1 = 310 bar > Ps, P2 = 0.5 bar < Pr: sqrt arguments < 0 -> 0,
    // leakage only: alpha*(Ps+Pr-2P)/(1+gamma*0.01).
    assert!(rel(p.q1(3.1e7, 0.01), -1.3700755456071628e-07) < TOL);
    assert!(rel(p.q2(5e4, 0.01), 1.2884722999440403e-07) < TOL);
    // u < 0, P1 = 0.5 bar < Pr, P2 = 310 bar > Ps.
    assert!(rel(p.q1(5e4, -0.01), 1.2884722999440403e-07) < TOL);
    assert!(rel(p.q2(3.1e7, -0.01), -1.3700755456071628e-07) < TOL);
}

#[test]
fn flows_outside_pr_ps_two_way_reverses() {
    let p = with(Orifice::TwoWay);
    // u > 0: Q1 = k*u*(-sqrt(1e6)) + leak: chamber 1 vents back to supply.
    assert!(rel(p.q1(3.1e7, 0.01), -0.00014613700755456072) < TOL);
    // u > 0: Q2 = -k*u*(-sqrt(5e4)) + leak: the return line refills chamber 2.
    assert!(rel(p.q2(5e4, 0.01), 3.277543970149133e-05) < TOL);
    // u < 0: the mirror cases.
    assert!(rel(p.q1(5e4, -0.01), 3.277543970149133e-05) < TOL);
    assert!(rel(p.q2(3.1e7, -0.01), -0.00014613700755456072) < TOL);
}

#[test]
fn orifices_agree_inside_pr_ps() {
    let (a, b) = (with(Orifice::Paper), with(Orifice::TwoWay));
    for &u in &[-0.02, -0.003, 0.0, 0.004, 0.02] {
        for i in 0..=20 {
            let pr = a.Pr + (a.Ps - a.Pr) * i as f64 / 20.0;
            assert_eq!(a.q1(pr, u), b.q1(pr, u));
            assert_eq!(a.q2(pr, u), b.q2(pr, u));
        }
    }
}

#[test]
fn rhs_terms_by_hand() {
    // (1a)-(1d) at a generic point, each term written out by hand.
    let p = Params::NOMINAL;
    let x = State::new(2e7, 1e7, 0.1, 0.05);
    let (u, d, fl) = (0.01, 0.1, 1000.0);
    let f = p.rhs(&x, u, d, fl);
    let v1 = 0.458e-3 + 3.1e-3 * 0.05;
    let v2 = 0.458e-3 - 1.5e-3 * 0.05;
    let dp1 = 2.2e9 / v1 * (0.0004616500187986853 - 3.1e-3 * 0.1);
    let dp2 = 2.2e9 / v2 * (-0.000459334896931095 + 1.5e-3 * 0.1);
    let dv = (3.1e-3 * 2e7 - 1.5e-3 * 1e7 - 590.0 * 0.1 - 125000.0 * 0.05 - 1000.0) / 70.0;
    assert!(rel(f[P1], dp1) < 1e-12);
    assert!(rel(f[P2], dp2) < 1e-12);
    assert!(rel(f[V], dv) < 1e-12);
    assert_eq!(f[Y], 0.2);
}

#[test]
fn leakage_equilibrium_has_zero_pressure_derivatives() {
    for o in [Orifice::Paper, Orifice::TwoWay] {
        let p = with(o);
        let pe = (p.Ps + p.Pr) / 2.0;
        assert_eq!(pe, P_START_DEFAULT);
        let f = p.rhs(&State::new(pe, pe, 0.0, 0.0), 0.0, 0.0, 0.0);
        assert_eq!(f[P1], 0.0);
        assert_eq!(f[P2], 0.0);
        // Not an equilibrium of the rod: S1 != S2, so (1c) accelerates it.
        assert!(rel(f[V], pe * (3.1e-3 - 1.5e-3) / 70.0) < 1e-12);
    }
}

/// Steady extension speed for constant u > 0 with kl = b = 0, F_load = 0,
/// solved from the algebraic balance of (1)-(3) by bisection, written here
/// without the crate: Q1 = S1·v, Q2 = −S2·v, S1·P1 = S2·P2.
fn steady_speed(u: f64) -> (f64, f64, f64) {
    let (ps, pr, s1, s2) = (300e5, 1e5, 3.1e-3, 1.5e-3);
    let (k, a, g) = (1.46e-5, 4.605e-13, 10622.0);
    let leak = |p: f64| a * (ps + pr - 2.0 * p) / (1.0 + g * u);
    let v_from_1 = |p1: f64| (k * u * (ps - p1).sqrt() + leak(p1)) / s1;
    let v_from_2 = |p2: f64| (k * u * (p2 - pr).sqrt() - leak(p2)) / s2;
    // g(P1) = v_from_1(P1) - v_from_2(S1 P1 / S2) decreases in P1.
    let (mut lo, mut hi) = (pr * s2 / s1 + 1.0, ps * s2 / s1);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if v_from_1(mid) - v_from_2(mid * s1 / s2) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let p1 = 0.5 * (lo + hi);
    (v_from_1(p1), p1, p1 * s1 / s2)
}

#[test]
fn steady_speed_matches_algebraic_balance() {
    for &u in &[0.005, 0.01, 0.02] {
        let (v_ss, p1_ss, p2_ss) = steady_speed(u);
        // The paper's open stroke (no end stops), to have room to run.
        let params = Params {
            kl: 0.0,
            b: 0.0,
            end_stops: false,
            ..Params::NOMINAL
        };
        // Start near the lower stroke end so the rod has room to run.
        let (lo, hi) = params.stroke();
        let y0 = lo + 0.01;
        let x0 = State::new(P_START_DEFAULT, P_START_DEFAULT, 0.0, y0);
        let mut plant = Plant::new(params, x0, SolverSettings::DEFAULT).unwrap();
        plant.set_inputs(u, 0.0, 0.0);
        // Run until y is 2 cm short of the upper end (at most 3 s).
        let h = 1e-3;
        let mut t = 0.0;
        while plant.state()[Y] < hi - 0.02 && t < 3.0 {
            plant.advance(t, h).unwrap();
            t += h;
        }
        let x = plant.state();
        println!(
            "u = {u}: t = {t:.3} s, v = {:.6e} (balance {v_ss:.6e}), P1 = {:.6e} ({p1_ss:.6e}), P2 = {:.6e} ({p2_ss:.6e})",
            x[V], x[P1], x[P2]
        );
        assert!(t > 0.4, "too short a run to settle: {t}");
        println!("  relative difference {:.3e}", rel(x[V], v_ss));
        assert!(rel(x[V], v_ss) < 0.005, "v = {} vs {v_ss}", x[V]);
    }
}

/// Stiffest eigenvalue near Pr at the stall of `near_pr_bounded_step_count`:
/// (B/V2)·k·u/(2·sqrt(P2−Pr)) with Q2 = 0 → sqrt(P2−Pr) = alpha(Ps−Pr)/(k u (1+γu)).
fn stall_lambda(y: f64, u: f64) -> f64 {
    let (b, ps, pr, s2, v0) = (2.2e9, 300e5, 1e5, 1.5e-3, 0.458e-3);
    let (k, a, g) = (1.46e-5, 4.605e-13, 10622.0);
    let root = a * (ps - pr) / (k * u * (1.0 + g * u));
    b / (v0 - s2 * y) * k * u / (2.0 * root)
}

#[test]
fn near_ps_and_pr_bounded_step_count() {
    // A stiff spring stalls the rod with the valve fully open: P1 → Ps and
    // P2 → Pr, where the sqrt terms make (1a)-(1b) stiff and non-Lipschitz.
    // The explicit DP5 is then stability-limited, h ≈ 3.3/λ: the step count
    // must stay bounded by that, with no step-size collapse.
    for o in [Orifice::Paper, Orifice::TwoWay] {
        let params = Params {
            kl: 1e6,
            orifice: o,
            ..Params::NOMINAL
        };
        let u = 0.02;
        let y_stall = (params.S1 * params.Ps - params.S2 * params.Pr) / params.kl;
        let x0 = State::new(params.Ps - 1e3, params.Pr + 1e3, 0.0, y_stall);
        let mut plant = Plant::new(params, x0, SolverSettings::DEFAULT).unwrap();
        plant.set_inputs(u, 0.0, 0.0);
        let (h, n) = (1e-3, 100);
        for i in 0..n {
            plant.advance(i as f64 * h, h).unwrap();
        }
        let x = plant.state();
        let s = plant.stats();
        let t_sim = h * n as f64;
        let lam = stall_lambda(y_stall, u);
        let bound = 1.5 * lam / 3.3;
        println!(
            "{o:?}: Ps-P1 = {:.3e} Pa, P2-Pr = {:.3e} Pa, {:.3e} accepted/s, {:.3e} rejected/s, \
             {:.3e} rhs/s; stall λ = {lam:.3e} 1/s, bound {bound:.3e} steps/s",
            params.Ps - x[P1],
            x[P2] - params.Pr,
            s.accepted as f64 / t_sim,
            s.rejected as f64 / t_sim,
            s.rhs as f64 / t_sim
        );
        assert!(x.iter().all(|v| v.is_finite()));
        assert!((x[Y] - y_stall).abs() < 1e-3);
        assert!((x[P2] - params.Pr).abs() < 1e3);
        assert!((s.accepted as f64) / t_sim < bound);
        assert!((s.rejected as f64) < 0.5 * s.accepted as f64);
    }
}
