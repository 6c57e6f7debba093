//! σ, the laws' outputs and the integrators, on hand-computed inputs.

mod common;

use common::controller;
use fmi_layer::{Model, NoLog};
use fmu_controller::laws::{AntiWindup, saturate};
use fmu_controller::{Controller, Feedback, Law, Switching};

const S1: f64 = 3.1e-3;
const S2: f64 = 1.5e-3;

/// P1 such that S1·P1 − S2·P2 = e.
fn p1_for(e: f64, p2: f64) -> f64 {
    (e + S2 * p2) / S1
}

#[test]
fn saturation_4() {
    // The closed form ½(|u + u_max| − |u − u_max|), checked on values it gets exactly.
    let literal = |u: f64, m: f64| 0.5 * ((u + m).abs() - (u - m).abs());
    for u in [-3.0, -2.0, -1.5, 0.0, 0.25, 1.0, 2.5] {
        assert_eq!(saturate(u, 2.0), literal(u, 2.0), "{u}");
    }
    assert_eq!(saturate(0.005, 0.02), 0.005);
    assert_eq!(saturate(0.1, 0.02), 0.02);
    assert_eq!(saturate(-0.1, 0.02), -0.02);
    assert_eq!(saturate(-0.02, 0.02), -0.02);
}

#[test]
fn sigma_vanishes_at_the_nominal_equilibrium() {
    for lambda in [15.0, 90.0] {
        for y_ref in [-0.1, 0.0, 0.05, 0.2, 0.3] {
            let mut c = controller(|c| {
                c.set_law(Law::Ismc);
                c.params.lambda = lambda;
            });
            // y = y_ref, v = 0, E = kl·y_ref (nominal kl), y_int = 0.
            let p2 = 12e6;
            c.set_inputs(y_ref, y_ref, 0.0, p1_for(125_000.0 * y_ref, p2), p2);
            assert_eq!(c.y_int(), 0.0);
            assert!(
                c.sigma().abs() < 1e-6,
                "λ {lambda} y_ref {y_ref}: σ = {}",
                c.sigma()
            );
            // 1 mm off the reference moves σ by C3·1e-3.
            c.set_inputs(y_ref, y_ref + 1e-3, 0.0, p1_for(125_000.0 * y_ref, p2), p2);
            let c3 = (3.0 * lambda * lambda * 70.0 - 125_000.0) / S1;
            assert!(
                (c.sigma() - c3 * 1e-3).abs() < 1e-6 * c3.abs(),
                "{}",
                c.sigma()
            );
        }
    }
}

/// The hand example: λ = 90, y_ref = 0.2, y = 0.19, v = 0.01, P1 = 12 MPa, P2 = 10 MPa.
/// E = 3.1e-3·12e6 − 1.5e-3·10e6 = 22200 N,
/// σ = C3·(−0.01) + C2·0.01 + (22200 − 25000)/3.1e-3
///   = −5083870.967741935 + 59064.51612903226 − 903225.806451613 = −5928032.258064516 Pa.
const SIGMA_HAND: f64 = -5_928_032.258_064_516;

fn hand_inputs(c: &mut Controller) {
    c.set_inputs(0.2, 0.19, 0.01, 12e6, 10e6);
}

#[test]
fn ismc_outputs_by_hand() {
    let cases: [(Switching, f64, f64, f64); 5] = [
        // (switching, A, φ, expected u)
        (Switching::Sign, 1e-5, 1e5, 0.02),
        (
            Switching::Tanh,
            1e-7,
            1e5,
            -0.02 * (1e-7 * SIGMA_HAND).tanh(),
        ),
        (Switching::Sat, 1e-5, 1e7, 0.02 * 0.592_803_225_806_451_6),
        (Switching::Sat, 1e-5, 1e6, 0.02),
        (Switching::Tanh, 1e-4, 1e5, 0.02),
    ];
    for law in [Law::Ismc, Law::IsmcRealizable] {
        for (sw, a, phi, u) in cases {
            let mut c = controller(|c| {
                c.set_law(law);
                c.set_switching(sw);
                c.params.a = a;
                c.params.phi = phi;
            });
            hand_inputs(&mut c);
            assert!((c.sigma() - SIGMA_HAND).abs() < 1e-6, "σ = {}", c.sigma());
            assert!(
                (c.output_u() - u).abs() < 1e-15,
                "{law:?} {sw:?}: u = {}",
                c.output_u()
            );
            let at_limit = (u.abs() - 0.02).abs() < 1e-12;
            assert_eq!(c.is_saturated(), at_limit, "{law:?} {sw:?}");
        }
    }
    // σ > 0 gives u = −u_max.
    let mut c = controller(|c| c.set_law(Law::Ismc));
    c.set_inputs(0.2, 0.21, 0.0, p1_for(25_000.0, 10e6), 10e6);
    assert!(c.sigma() > 0.0);
    assert_eq!(c.output_u(), -0.02);
}

#[test]
fn p_outputs_by_hand() {
    let mut c = controller(|c| c.set_law(Law::P));
    for (y, u, sat) in [
        (0.19, 0.005, false),  // 0.5·0.01
        (0.1, 0.02, true),     // 0.5·0.1 = 0.05 → saturated
        (0.3, -0.02, true),    // −0.05 → saturated
        (0.21, -0.005, false), // −0.005
    ] {
        c.set_inputs(0.2, y, 0.0, 15.05e6, 15.05e6);
        assert!(
            (c.output_u() - u).abs() < 1e-15,
            "y {y}: u {}",
            c.output_u()
        );
        assert_eq!(c.is_saturated(), sat, "y {y}");
    }
    // P has no integral.
    c.do_step(0.0, 0.01, &mut NoLog).unwrap();
    assert_eq!(c.y_int(), 0.0);
}

#[test]
fn pi_outputs_by_hand() {
    for law in [Law::Pi, Law::PiAntiWindup] {
        let mut c = controller(|c| c.set_law(law));
        c.set_inputs(0.2, 0.19, 0.0, 15.05e6, 15.05e6);
        assert!((c.output_u() - 0.005).abs() < 1e-15);
        // ỹ = −0.01 for 0.1 s: y_int = −0.001 (unsaturated, so no anti-windup action).
        c.do_step(0.0, 0.1, &mut NoLog).unwrap();
        assert!((c.y_int() + 0.001).abs() < 1e-12, "{}", c.y_int());
        // u = 0.5·0.01 − 0.5·(−0.001) = 0.0055
        assert!((c.output_u() - 0.0055).abs() < 1e-12, "{}", c.output_u());
        // Far off: saturated.
        c.set_inputs(0.2, 0.0, 0.0, 15.05e6, 15.05e6);
        assert_eq!(c.output_u(), 0.02);
        assert!(c.is_saturated());
    }
}

#[test]
fn ismc_integral_is_the_plain_integral() {
    let mut c = controller(|c| c.set_law(Law::Ismc));
    hand_inputs(&mut c);
    c.do_step(0.0, 0.05, &mut NoLog).unwrap();
    // ẏ_int = ỹ = −0.01 over 0.05 s.
    assert!((c.y_int() + 5e-4).abs() < 1e-12, "{}", c.y_int());
}

#[test]
fn realizable_integral_follows_19() {
    // With the inputs held, (19) is linear in y_int:
    // ẏ_int = ỹ − (C4·y_int + σ0)/C3, σ0 = σ at y_int = 0, so
    // y_int(t) = y*·(1 − exp(−(C4/C3)·t)), y* = (C3·ỹ − σ0)/C4.
    let c3 = 1_576_000.0 / S1;
    let c4 = 51_030_000.0 / S1;
    let y_star = (c3 * -0.01 - SIGMA_HAND) / c4;
    for t in [1e-6, 0.01, 0.05] {
        let mut c = controller(|c| c.set_law(Law::IsmcRealizable));
        hand_inputs(&mut c);
        c.do_step(0.0, t, &mut NoLog).unwrap();
        let exact = y_star * -(-(c4 / c3) * t).exp_m1();
        // Explicit Euler with 1 µs steps: relative error ≈ (C4/C3)·dt/2 ≈ 2e-5.
        assert!(
            (c.y_int() - exact).abs() <= 5e-5 * exact.abs(),
            "t {t}: {} vs {exact}",
            c.y_int()
        );
    }
}

#[test]
fn under_constant_saturation_pi_winds_up_and_antiwindup_does_not() {
    // y held at 0, y_ref = 0.2: the P part alone asks 0.1 A ≫ u_max.
    let run = |law: Law, aw: AntiWindup, t_end: f64| {
        let mut c = controller(|c| {
            c.set_law(law);
            c.params.antiwindup = aw as i32;
            c.params.tt = 1.0;
            c.params.internal_step = 1e-4;
        });
        c.set_inputs(0.2, 0.0, 0.0, 15.05e6, 15.05e6);
        let mut t = 0.0;
        let h = 1e-3;
        let mut max_abs: f64 = 0.0;
        while t < t_end - 1e-9 {
            assert_eq!(c.output_u(), 0.02);
            c.do_step(t, h, &mut NoLog).unwrap();
            t += h;
            max_abs = max_abs.max(c.y_int().abs());
        }
        (c.y_int(), max_abs)
    };
    for t in [1.0, 2.0, 3.0] {
        // PI: y_int = ∫ỹ = −0.2·t, without bound.
        let (pi, _) = run(Law::Pi, AntiWindup::Clamping, t);
        assert!((pi + 0.2 * t).abs() < 1e-9, "t {t}: {pi}");
        // Clamping: never integrates while integrating deepens the saturation.
        let (cl, cl_max) = run(Law::PiAntiWindup, AntiWindup::Clamping, t);
        assert_eq!((cl, cl_max), (0.0, 0.0));
        // Back-calculation, Tt = 1 s: ẏ_int = −0.04 − y_int, so
        // y_int = −0.04·(1 − e^(−t)), bounded by 0.04.
        let (bc, bc_max) = run(Law::PiAntiWindup, AntiWindup::BackCalculation, t);
        let exact = -0.04 * -(-t).exp_m1();
        assert!((bc - exact).abs() < 1e-4, "t {t}: {bc} vs {exact}");
        assert!(bc_max <= 0.04, "{bc_max}");
    }
}

#[test]
fn clamping_integrates_again_once_the_error_reverses() {
    let mut c = controller(|c| c.set_law(Law::PiAntiWindup));
    // Saturated high but the error says "come down": integrate.
    c.set_inputs(0.2, 0.0, 0.0, 15.05e6, 15.05e6);
    c.do_step(0.0, 0.1, &mut NoLog).unwrap();
    assert_eq!(c.y_int(), 0.0);
    c.set_inputs(0.2, 0.25, 0.0, 15.05e6, 15.05e6); // u_raw = −0.025 < −u_max, ỹ > 0: hold
    c.do_step(0.1, 0.1, &mut NoLog).unwrap();
    assert_eq!(c.y_int(), 0.0);
    c.set_inputs(0.2, 0.21, 0.0, 15.05e6, 15.05e6); // unsaturated: integrate ỹ = 0.01
    c.do_step(0.2, 0.1, &mut NoLog).unwrap();
    assert!((c.y_int() - 1e-3).abs() < 1e-12, "{}", c.y_int());
}

#[test]
fn full_state_sigma_uses_the_pressures_and_observer_sigma_does_not() {
    let mut full = controller(|c| c.set_law(Law::Ismc));
    let mut obs = controller(|c| {
        c.set_law(Law::Ismc);
        c.set_feedback(Feedback::Observer);
    });
    for c in [&mut full, &mut obs] {
        hand_inputs(c);
    }
    assert!((full.sigma() - SIGMA_HAND).abs() < 1e-6);
    // Observer at its start: v̂ = 0, Δ = 0, so σ = C3·ỹ + (0 − kl·y_ref)/S1.
    let expect = 508_387_096.774_193_5 * -0.01 - 25_000.0 / S1;
    assert!((obs.sigma() - expect).abs() < 1e-6, "{}", obs.sigma());
}
