//! The implicit law's nominal servo-valve spool: its exact discretization
//! against a fine classical RK4 of the lag written out here, for an under-,
//! a critically and an over-damped spool; the prediction with the spool
//! against the quadrature of the opening over the horizon; and the
//! controller without `valve_bandwidth` unchanged.

use fmi_layer::{Kind, Model, NoLog, fresh};
use fmu_controller::Controller;
use fmu_controller::implicit::{Prediction, SpoolModel};

/// x'' = ω²(u − x) − 2ζω x', by classical RK4 with `n` steps over `t`.
fn rk4(omega: f64, zeta: f64, x0: [f64; 2], u: f64, t: f64, n: usize) -> ([f64; 2], f64) {
    let f = |x: [f64; 2]| [x[1], omega * omega * (u - x[0]) - 2.0 * zeta * omega * x[1]];
    let h = t / n as f64;
    let (mut x, mut integral) = (x0, 0.0);
    for _ in 0..n {
        let k1 = f(x);
        let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]]);
        let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]]);
        let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
        // ∫x dt over the step: x' = w, so Simpson on x with the RK4 stages
        // is the RK4 step of the augmented state (x, w, ∫x).
        integral += h / 6.0
            * (x[0]
                + 2.0 * (x[0] + 0.5 * h * k1[0])
                + 2.0 * (x[0] + 0.5 * h * k2[0])
                + (x[0] + h * k3[0]));
        for i in 0..2 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    (x, integral)
}

#[test]
fn exact_spool_discretization_matches_rk4() {
    let omega = 2.0 * std::f64::consts::PI * 100.0;
    for zeta in [0.3, 0.7, 1.0, 1.6] {
        let sm = SpoolModel { omega, zeta };
        for (x0, u, t) in [
            ([0.0, 0.0], 0.01, 1e-4),
            ([0.004, -3.0], -0.015, 1e-3),
            ([-0.012, 5.0], 0.02, 3e-3),
            ([0.01, 0.0], 0.01, 2e-2),
        ] {
            let (x, integral) = rk4(omega, zeta, x0, u, t, 20_000);
            let got = sm.advance(x0, u, t);
            let scale = 0.02;
            assert!(
                (got[0] - x[0]).abs() < 1e-10 * scale,
                "zeta {zeta}, t {t}: {got:?} vs {x:?}"
            );
            assert!(
                (got[1] - x[1]).abs() < 1e-10 * scale * omega,
                "zeta {zeta}, t {t}: {got:?} vs {x:?}"
            );
            let i = sm.integral(x0, u, t);
            assert!(
                (i - integral).abs() < 1e-10 * scale * t,
                "zeta {zeta}: {i} vs {integral}"
            );
        }
    }
}

#[test]
fn prediction_with_the_spool_integrates_the_opening() {
    let sm = SpoolModel {
        omega: 2.0 * std::f64::consts::PI * 100.0,
        zeta: 0.7,
    };
    let (s1, h) = (3.1e-3, 3e-3);
    let (gp, gm) = (1.2e9, 0.9e9);
    let p = Prediction {
        sigma: 1e5,
        sigma_free: 2e5,
        slope: (h * gp / s1, h * gm / s1),
        d: 1.0,
        h,
        stiffness: 5e7,
        gains: (gp, gm),
    };
    let spool = [0.006, -2.0];
    let q = sm.prediction(&p, spool, s1);
    for u in [0.004, 0.0125] {
        // D·σ(t + H) = σ̃ + (G/S1)·∫x_v dt, with ∫x_v by RK4 quadrature
        // (the opening stays positive: one valve direction, G+).
        let (_, integral) = rk4(sm.omega, sm.zeta, spool, u, h, 20_000);
        let expect = p.sigma_free + gp / s1 * integral;
        let got = q.sigma_next(u);
        assert!(
            (got - expect).abs() < 1e-9 * expect.abs(),
            "u {u}: {got} vs {expect}"
        );
    }
    // A fast spool (lag 2*zeta/omega = 1.4 ns) gives the static prediction.
    let fast = SpoolModel {
        omega: 1e9,
        zeta: 0.7,
    };
    let r = fast.prediction(&p, [0.0, 0.0], s1);
    assert!((r.sigma_next(0.01) - p.sigma_next(0.01)).abs() < 1e-5 * p.sigma_next(0.01).abs());
}

fn set_real(c: &mut Controller, name: &str, v: f64) {
    match &fmu_controller::INFO.by_name(name).unwrap().kind {
        Kind::Real { set: Some(f), .. } => f(c, v),
        _ => panic!("{name}"),
    }
}

#[test]
fn without_valve_bandwidth_the_valve_parameters_change_nothing() {
    // The default controller and one with other damping and horizon but no
    // bandwidth: the same u, bit for bit, over a prescribed response.
    let mut a = fresh::<Controller>();
    let mut b = fresh::<Controller>();
    set_real(&mut b, "valve_damping", 0.2);
    set_real(&mut b, "valve_horizon", 7e-3);
    let get_u = |c: &Controller| match &fmu_controller::INFO.by_name("u").unwrap().kind {
        Kind::Real { get, .. } => get(c),
        _ => unreachable!(),
    };
    for c in [&mut a, &mut b] {
        set_real(c, "y_ref", 0.2);
        c.initialize(&mut NoLog).unwrap();
    }
    let h = 1e-3;
    for k in 0..500 {
        let t = k as f64 * h;
        let y = 0.2 * (1.0 - (-10.0 * t).exp());
        for c in [&mut a, &mut b] {
            set_real(c, "y", y);
            set_real(c, "v", 2.0 * (-10.0 * t).exp());
        }
        assert_eq!(get_u(&a).to_bits(), get_u(&b).to_bits(), "step {k}");
        for c in [&mut a, &mut b] {
            c.do_step(t, h, &mut NoLog).unwrap();
        }
    }
}

#[test]
fn bad_valve_parameters_are_refused_by_name() {
    for (name, v, with_valve) in [
        ("valve_bandwidth", -1.0, false),
        ("valve_bandwidth", f64::NAN, false),
        ("y_filter", -1e-3, false),
        ("valve_damping", 0.0, true),
        ("valve_horizon", -1e-3, true),
    ] {
        let mut c = fresh::<Controller>();
        if with_valve {
            // Unused with a static valve.
            set_real(&mut c, name, v);
            c.clone().initialize(&mut NoLog).unwrap();
            set_real(&mut c, "valve_bandwidth", 100.0);
        } else {
            set_real(&mut c, name, v);
        }
        let e = c.initialize(&mut NoLog).unwrap_err();
        assert!(e.contains(name), "{name}: {e}");
    }
}
