//! The paper's sliding-mode observer (the explicit discretization's) on a
//! synthetic trajectory with known v, E and d. The trajectory does not come
//! from the controller's command, so these tests use the observer that
//! does not know u; the implicit law's observer, which does, is tested in
//! closed loop (`implicit_observer.rs`).
//!
//! y(t) = 0.2·(1 − e^(−10t)), so ẏ = 2e^(−10t) = v + d and ÿ = −20e^(−10t) = v̇.
//! With d = 0.1 m/s and the true spring kl + δkl = 1.2·125000 N/m (δkl = 25000),
//! (1c) gives E = (m+m0)·ÿ + b·v + (kl + δkl)·y. The paper predicts
//! z2 → v + d (33) and Δ → E + b·d − δkl·y (36).

use fmi_layer::{Model, NoLog};
use fmu_controller::{Controller, Discretization, Feedback};

const MASS: f64 = 70.0;
const B: f64 = 590.0;
const KL: f64 = 125_000.0;
const DKL: f64 = 25_000.0;
const D: f64 = 0.1;

struct Truth {
    y: f64,
    v_plus_d: f64,
    delta: f64,
}

fn truth(t: f64) -> Truth {
    let e = (-10.0 * t).exp();
    let y = 0.2 * (1.0 - e);
    let yd = 2.0 * e;
    let ydd = -20.0 * e;
    let v = yd - D;
    let big_e = MASS * ydd + B * v + (KL + DKL) * y; // (1c)
    Truth {
        y,
        v_plus_d: v + D,                // (33)
        delta: big_e + B * D - DKL * y, // (36)
    }
}

struct Figures {
    /// First time after which |ŷ − y| ≤ 1 mm for good.
    t_converged: f64,
    /// First times after which |z2 − (v+d)| ≤ 2 mm/s and |Δ − (36)| ≤ 50 N for good.
    t_z2: f64,
    t_delta: f64,
    /// Largest errors over t ≥ 50 ms.
    y_err: f64,
    z2_err: f64,
    v_hat_err: f64,
    delta_err: f64,
    z1_err: f64,
}

fn run(h: f64, t_end: f64) -> Figures {
    let mut c = Controller::new();
    c.set_feedback(Feedback::Observer);
    c.set_discretization(Discretization::Explicit);
    c.set_inputs(0.2, 0.0, 0.0, 0.0, 0.0);
    c.initialize(&mut NoLog).unwrap();
    assert_eq!(c.y_hat(), -0.1);
    let n = (t_end / h).round() as usize;
    let mut f = Figures {
        t_converged: f64::NAN,
        t_z2: f64::NAN,
        t_delta: f64::NAN,
        y_err: 0.0,
        z2_err: 0.0,
        v_hat_err: 0.0,
        delta_err: 0.0,
        z1_err: 0.0,
    };
    for k in 0..=n {
        let t = k as f64 * h;
        let tr = truth(t);
        // Only y is measured; v, P1, P2 get nonsense, which the observer ignores.
        c.set_inputs(0.2, tr.y, 1e3, -5.0, 7e9);
        if (c.y_hat() - tr.y).abs() > 1e-3 {
            f.t_converged = f64::NAN;
        } else if f.t_converged.is_nan() {
            f.t_converged = t;
        }
        let later = |ok: bool, at: &mut f64| {
            if !ok {
                *at = f64::NAN;
            } else if at.is_nan() {
                *at = t;
            }
        };
        later((c.z2() - tr.v_plus_d).abs() <= 2e-3, &mut f.t_z2);
        later((c.e_hat() - tr.delta).abs() <= 50.0, &mut f.t_delta);
        if t >= 0.05 {
            f.y_err = f.y_err.max((c.y_hat() - tr.y).abs());
            f.z2_err = f.z2_err.max((c.z2() - tr.v_plus_d).abs());
            f.v_hat_err = f.v_hat_err.max((c.v_hat() - tr.v_plus_d).abs());
            f.delta_err = f.delta_err.max((c.e_hat() - tr.delta).abs());
            f.z1_err = f.z1_err.max((c.z1() - tr.delta).abs());
        }
        c.do_step(t, h, &mut NoLog).unwrap();
    }
    println!(
        "h = {h:e}: |y_hat - y| <= 1 mm from t = {:.4} s, |z2 - (v+d)| <= 2 mm/s from {:.4} s, \
         |Delta - (36)| <= 50 N from {:.4} s; over t >= 50 ms max errors: \
         y_hat {:.2e} m, z2 {:.2e} m/s, v_hat {:.2e} m/s, Delta {:.1} N, z1 {:.1} N",
        f.t_converged, f.t_z2, f.t_delta, f.y_err, f.z2_err, f.v_hat_err, f.delta_err, f.z1_err
    );
    f
}

#[test]
fn observer_converges_to_33_and_36_at_the_default_step() {
    let f = run(1e-5, 0.5);
    assert!(f.t_converged < 0.05, "{}", f.t_converged);
    assert!(
        f.t_z2 < 0.05 && f.t_delta < 0.05,
        "{} {}",
        f.t_z2,
        f.t_delta
    );
    assert!(f.y_err < 1e-4);
    // Tolerances: 2 mm/s on z2 and v̂ (ẏ goes from 1.2 m/s to 0.013 m/s here),
    // 50 N on Δ and z1 (E goes from 24 kN to 30 kN, so < 0.25 %).
    assert!(f.z2_err < 2e-3, "z2 error {}", f.z2_err);
    assert!(f.v_hat_err < 2e-3, "v_hat error {}", f.v_hat_err);
    assert!(f.delta_err < 50.0, "Delta error {}", f.delta_err);
    assert!(f.z1_err < 50.0, "z1 error {}", f.z1_err);
}

#[test]
fn observer_stays_stable_and_close_up_to_h_1e_4() {
    for h in [2e-5, 5e-5, 1e-4] {
        let f = run(h, 0.5);
        assert!(f.t_converged < 0.05, "h {h}: {}", f.t_converged);
        assert!(f.z2_err < 5e-3, "h {h}: z2 error {}", f.z2_err);
        assert!(f.v_hat_err < 5e-3, "h {h}: v_hat error {}", f.v_hat_err);
        // τ_z1 = 3e-5 s < h here: the hold's corners show through, still < 4 % of E.
        assert!(f.delta_err < 1000.0, "h {h}: Delta error {}", f.delta_err);
    }
}

#[test]
fn observer_keeps_sliding_with_the_measurement_at_rest() {
    // y constant at 0.2 with d = 0.1: v = −0.1, E = b·v + 1.2·kl·y = −59 + 30000.
    // Expected: z2 → 0, Δ → E + b·d − δkl·y = kl·y = 25000 exactly.
    let mut c = Controller::new();
    c.set_feedback(Feedback::Observer);
    c.set_discretization(Discretization::Explicit);
    c.initialize(&mut NoLog).unwrap();
    let h = 1e-5;
    for k in 0..20_000 {
        c.set_inputs(0.2, 0.2, 0.0, 0.0, 0.0);
        c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
    }
    assert!((c.y_hat() - 0.2).abs() < 1e-9, "{}", c.y_hat());
    assert!(
        c.z2().abs() < 1e-6 && c.v_hat().abs() < 1e-6,
        "{} {}",
        c.z2(),
        c.v_hat()
    );
    assert!((c.e_hat() - 25_000.0).abs() < 1e-3, "{}", c.e_hat());
}
