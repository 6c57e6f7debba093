//! The declared position sensor (`y_resolution`, `y_noise`) and what the
//! observer derives from it (`src/sensor.rs`): the filter time from an
//! independent computation of its formula, the chamber model's rest and
//! constraint, the switch of the valve model, the exact prediction against
//! an RK4 of its model, and that the feature changes nothing where it does
//! not apply.

use fmi_layer::{Kind, Model, NoLog, Reader, Writer, fresh};
use fmu_controller::gains::Design;
use fmu_controller::implicit::{ChamberModel, Hydraulics, SpoolModel};
use fmu_controller::sensor::{self, Sensor};
use fmu_controller::{Controller, Feedback};

fn set_real(c: &mut Controller, name: &str, v: f64) {
    match &fmu_controller::INFO.by_name(name).unwrap().kind {
        Kind::Real { set: Some(f), .. } => f(c, v),
        Kind::Enumeration { set: Some(f), .. } => f(c, v as i32),
        _ => panic!("{name}"),
    }
}

const OMEGA: f64 = 2.0 * std::f64::consts::PI * 100.0;

/// I1 = ∫_0^t x(s) ds of the spool's free response from (x, x') = (1, 0)
/// (x'' = −ω²x − 2ζωx'), by classical RK4 with the integral as a third state.
fn i1_rk4(omega: f64, zeta: f64, t: f64, n: usize) -> f64 {
    let f = |s: [f64; 3]| {
        [
            s[1],
            -omega * omega * s[0] - 2.0 * zeta * omega * s[1],
            s[0],
        ]
    };
    let dt = t / n as f64;
    let mut s = [1.0, 0.0, 0.0];
    for _ in 0..n {
        let k1 = f(s);
        let a = |k: [f64; 3], c: f64| [s[0] + c * k[0], s[1] + c * k[1], s[2] + c * k[2]];
        let k2 = f(a(k1, dt / 2.0));
        let k3 = f(a(k2, dt / 2.0));
        let k4 = f(a(k3, dt));
        for i in 0..3 {
            s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    s[2]
}

#[test]
fn the_filter_time_follows_from_the_declared_noise() {
    let (d, hyd) = (Design::PAPER, Hydraulics::PAPER);
    let spool = SpoolModel {
        omega: OMEGA,
        zeta: 0.7,
    };
    let horizon = 3e-3;
    // Independently: K_h = B·(S1² + S2²)/V0 and G0 = B·k·(S1·√(Ps − Pm) +
    // S2·√(Pm − Pr))/V0 at rest mid-stroke (Pm = (Ps + Pr)/2), I1 by RK4.
    let k_h = 2.2e9 * (3.1e-3f64.powi(2) + 1.5e-3f64.powi(2)) / 0.458e-3;
    let pm: f64 = 0.5 * (300e5 + 1e5);
    let g0 =
        2.2e9 * 1.46e-5 * (3.1e-3 * (300e5 - pm).sqrt() + 1.5e-3 * (pm - 1e5f64).sqrt()) / 0.458e-3;
    let i1 = i1_rk4(OMEGA, 0.7, horizon, 30_000);
    let du_dv = horizon * k_h / ((horizon - i1) * g0);
    let got = sensor::velocity_sensitivity(&d, &hyd, &spool, g0, horizon);
    assert!((got - du_dv).abs() < 1e-9 * du_dv, "{got} {du_dv}");
    for (q, noise) in [(1e-6, 5e-6), (1e-6, 0.5e-6), (1e-6, 0.0), (0.0, 2e-6)] {
        let s = Sensor {
            resolution: q,
            noise,
        };
        let tau = sensor::filter_time(&s, du_dv, 0.02);
        let want = (noise * noise + q * q).sqrt() * du_dv * sensor::U_NOISE_SHARE / 0.02;
        assert!((tau - want).abs() < 1e-12 * want, "{tau} {want}");
    }
    // The figures the documentation gives: 1.56 ms for 5 um at 1 um, 0.35 ms
    // for 0.5 um.
    let tau5 = sensor::filter_time(
        &Sensor {
            resolution: 1e-6,
            noise: 5e-6,
        },
        du_dv,
        0.02,
    );
    assert!((tau5 - 1.56e-3).abs() < 0.01e-3, "{tau5}");
    let tau05 = sensor::filter_time(
        &Sensor {
            resolution: 1e-6,
            noise: 0.5e-6,
        },
        du_dv,
        0.02,
    );
    assert!((tau05 - 0.35e-3).abs() < 0.01e-3, "{tau05}");
    // An ideal sensor needs no filter.
    assert_eq!(
        sensor::filter_time(
            &Sensor {
                resolution: 0.0,
                noise: 0.0
            },
            du_dv,
            0.02
        ),
        0.0
    );
}

#[test]
fn the_valve_model_is_used_where_the_spool_barely_moves_within_a_sample() {
    let sm = SpoolModel {
        omega: OMEGA,
        zeta: 0.7,
    };
    // ω·h < 1/4: h < 0.398 ms at 100 Hz.
    for (h, uses) in [
        (1e-4, true),
        (2e-4, true),
        (3.9e-4, true),
        (4e-4, false),
        (1e-3, false),
        (2e-3, false),
    ] {
        assert_eq!(sensor::uses_valve_model(&sm, h), uses, "h = {h}");
    }
}

#[test]
fn the_chamber_model_holds_the_force_and_rests_at_the_flow_balance() {
    let cm = ChamberModel {
        design: Design::PAPER,
        hyd: Hydraulics::PAPER,
    };
    let (s1, s2, ps, pr) = (3.1e-3, 1.5e-3, 300e5, 1e5);
    for (x, e) in [(-4.6e-3, 30e3), (4.6e-3, 30e3), (-0.02, -10e3), (0.01, 5e3)] {
        let mut p = [150.5e5; 2];
        for _ in 0..200_000 {
            p = cm.advance(p, 0.2, x, e, 1e-5);
            assert!(
                (s1 * p[0] - s2 * p[1] - e).abs() < 1e-6 * e.abs().max(1.0),
                "{p:?}"
            );
        }
        // The rest: S2²·(Ps − P1) = S1²·(P2 − Pr) for x > 0,
        // S2²·(P1 − Pr) = S1²·(Ps − P2) for x < 0 (the flows S2·Q1 = S1·Q2).
        let balance = if x > 0.0 {
            s2 * s2 * (ps - p[0]) - s1 * s1 * (p[1] - pr)
        } else {
            s2 * s2 * (p[0] - pr) - s1 * s1 * (ps - p[1])
        };
        assert!(
            balance.abs() < 1e-6 * s1 * s1 * ps,
            "x = {x}, e = {e}: {p:?} {balance}"
        );
        assert!(p.iter().all(|q| (pr..=ps).contains(q)), "{p:?}");
    }
}

fn controller(fb: Feedback, declared: bool, h_valve: bool) -> Controller {
    let mut c = fresh::<Controller>();
    c.set_feedback(fb);
    for (name, v) in [("lambda", 90.0), ("y_ref", 0.2)] {
        set_real(&mut c, name, v);
    }
    if h_valve {
        set_real(&mut c, "valve_bandwidth", 100.0);
    }
    if declared {
        set_real(&mut c, "y_resolution", 1e-6);
        set_real(&mut c, "y_noise", 0.5e-6);
    }
    c.initialize(&mut NoLog).unwrap();
    c
}

/// u over `n` steps of `h` against a prescribed y, v, P1, P2.
fn us(c: &mut Controller, h: f64, n: usize) -> Vec<u64> {
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            // Near the rest of the loop (E = kl*y_ref + b*d, v = -d), so that
            // u is not saturated.
            let y = 0.2 - 1e-3 * (-20.0 * t).exp() + 1e-6 * ((k * 7919) % 5) as f64;
            c.set_inputs(0.2, y, -0.1, 110.1e5, 60.0e5);
            let u = c.output_u();
            c.do_step(t, h, &mut NoLog).unwrap();
            u.to_bits()
        })
        .collect()
}

#[test]
fn a_declared_sensor_changes_the_full_state_law_by_its_horizon_and_at_long_steps() {
    // Full state below omega*h = 1: declared, the law is the undeclared one
    // with valve_horizon = 2*zeta/omega + 1.5 h (100 Hz / 0.7: 2.228 ms +
    // 1.5 h), bit for bit, and not the one with the 3 ms default (at the
    // DefaultExperiment's step, which the first sample predicts over); at
    // 2 ms the static valve with the exact prediction.
    let (h, n) = (1e-4, 3000);
    let lag = 2.0 * 0.7 / (2.0 * std::f64::consts::PI * 100.0);
    let mut told = controller(Feedback::FullState, false, true);
    set_real(&mut told, "valve_horizon", lag + 1.5 * h);
    let a = us(&mut told, h, n);
    let b = us(&mut controller(Feedback::FullState, true, true), h, n);
    assert_eq!(a, b);
    let c = us(&mut controller(Feedback::FullState, false, true), h, n);
    assert_ne!(b, c);
    let a = us(&mut controller(Feedback::FullState, false, true), 2e-3, 300);
    let b = us(&mut controller(Feedback::FullState, true, true), 2e-3, 300);
    assert_ne!(a, b);
    // Without a valve declared, the sensor changes nothing with full state.
    let a = us(
        &mut controller(Feedback::FullState, false, false),
        2e-3,
        300,
    );
    let b = us(&mut controller(Feedback::FullState, true, false), 2e-3, 300);
    assert_eq!(a, b);
    // The observer: different (the chamber model, the filter).
    let a = us(&mut controller(Feedback::Observer, false, true), 1e-4, 3000);
    let b = us(&mut controller(Feedback::Observer, true, true), 1e-4, 3000);
    assert_ne!(a, b);
}

#[test]
fn with_a_declared_sensor_a_restored_state_continues_bit_for_bit() {
    for h in [1e-4, 1e-3] {
        let mut a = controller(Feedback::Observer, true, true);
        us(&mut a, h, 500);
        let mut w = Writer::default();
        fmi_layer::save(&a, &mut w);
        let mut b = fresh::<Controller>();
        fmi_layer::load(&mut b, &mut Reader::new(&w.buf)).unwrap();
        assert_eq!(b.state().p_hat, a.state().p_hat);
        assert_ne!(a.state().p_hat, [150.5e5; 2], "the chamber model ran");
        let ua = us(&mut a, h, 300);
        let ub = us(&mut b, h, 300);
        assert_eq!(ua, ub, "h = {h}");
    }
}

/// σ(t_k + H) of the linearized model of `predict_exact`, integrated by
/// classical RK4 in 20 000 steps: states (ỹ, v, E − E_e, x_v, w_v), the
/// rectangle rule for ỹ_int.
#[allow(clippy::too_many_arguments)]
fn sigma_rk4(
    g: &fmu_controller::Gains,
    d: &Design,
    k_h: f64,
    gain: f64,
    spool: Option<(f64, f64)>,
    x0: [f64; 5],
    u: f64,
    y_int: f64,
    horizon: f64,
) -> f64 {
    let m = d.mass();
    let f = |x: [f64; 5]| {
        let xv = if spool.is_some() { x[3] } else { u };
        let (w, z) = spool.unwrap_or((0.0, 0.0));
        [
            x[1],
            (x[2] - d.b * x[1] - d.kl * x[0]) / m,
            -k_h * x[1] + gain * xv,
            x[4],
            w * w * (u - x[3]) - 2.0 * z * w * x[4],
        ]
    };
    let n = 20_000;
    let dt = horizon / n as f64;
    let mut x = x0;
    for _ in 0..n {
        let k1 = f(x);
        let add = |k: [f64; 5], c: f64| std::array::from_fn::<f64, 5, _>(|i| x[i] + c * k[i]);
        let k2 = f(add(k1, dt / 2.0));
        let k3 = f(add(k2, dt / 2.0));
        let k4 = f(add(k3, dt));
        for i in 0..5 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    g.c4 * (y_int + horizon * x0[0]) + g.c3 * x[0] + g.c2 * x[1] + x[2] / d.s1
}

#[test]
fn the_exact_prediction_is_the_solution_of_the_linearized_model() {
    use fmu_controller::implicit::{Sample, predict, predict_exact};
    let mut c = fresh::<Controller>();
    set_real(&mut c, "lambda", 90.0);
    c.initialize(&mut NoLog).unwrap();
    let cfg = c.params.config().unwrap();
    let hyd = Hydraulics::PAPER;
    let d = Design::PAPER;
    let s = Sample {
        y_ref: 0.2,
        y: 0.17,
        v: 0.12,
        e: 31e3,
        p: Some((120e5, 60e5)),
        y_int: -2e-4,
    };
    let sm = SpoolModel {
        omega: OMEGA,
        zeta: 0.7,
    };
    for (spool, horizon) in [
        (None, 2e-3),
        (Some((sm, [-3e-3, 1.5])), 3e-3),
        (Some((sm, [4e-3, -2.0])), 1e-3),
    ] {
        let p = predict_exact(&cfg, &hyd, horizon, &s, spool);
        let euler = predict(&cfg, &hyd, horizon, &s);
        let k_h = euler.stiffness;
        for u in [-0.02, -4e-3, 0.0, 6e-3, 0.02] {
            let gain = if u >= 0.0 {
                euler.gains.0
            } else {
                euler.gains.1
            };
            // The free part of the spool with the gain of its own direction.
            let (x0v, w0v) = spool.map_or((0.0, 0.0), |(_, x)| (x[0], x[1]));
            let g_free = if x0v >= 0.0 {
                euler.gains.0
            } else {
                euler.gains.1
            };
            let x0 = [s.y - s.y_ref, s.v, s.e - d.kl * s.y_ref, x0v, w0v];
            let sp = spool.map(|(m, _)| (m.omega, m.zeta));
            // Free motion with g_free, the command's part with gain: split
            // by linearity as the law does.
            let free = sigma_rk4(&cfg.gains, &d, k_h, g_free, sp, x0, 0.0, s.y_int, horizon);
            let mech = sigma_rk4(
                &cfg.gains,
                &d,
                k_h,
                0.0,
                sp,
                [x0[0], x0[1], x0[2], 0.0, 0.0],
                0.0,
                s.y_int,
                horizon,
            );
            let forced = sigma_rk4(
                &cfg.gains,
                &d,
                k_h,
                gain,
                sp,
                [x0[0], x0[1], x0[2], 0.0, 0.0],
                u,
                s.y_int,
                horizon,
            );
            let want = free + (forced - mech);
            let got = p.sigma_free + if u >= 0.0 { p.slope.0 } else { p.slope.1 } * u;
            assert!(
                (got - want).abs() < 1e-7 * want.abs().max(1e5),
                "H = {horizon}, u = {u}: {got} {want}"
            );
        }
    }
}

/// Found by state-controller: a restored state's parameters are only known
/// finite, and the chamber model's clamp to [Pr, Ps] panicked for Pr > Ps.
#[test]
fn the_chamber_model_does_not_panic_on_parameters_it_would_refuse() {
    let cm = ChamberModel {
        design: Design::PAPER,
        hyd: Hydraulics {
            ps: 1e5,
            pr: 300e5,
            ..Hydraulics::PAPER
        },
    };
    let p = cm.advance([150e5; 2], 0.1, -4e-3, 20e3, 1e-5);
    assert!(p.iter().all(|x| x.is_finite()), "{p:?}");
}

/// The spool's lag 2ζ/ω is the limit of I1, the area between a command step
/// and the opening, computed by RK4 of the spool's equation over 0.3 s.
#[test]
fn the_spool_lag_is_the_limit_of_its_integral_deficit() {
    for zeta in [0.5, 0.7, 0.9] {
        for hz in [50.0, 100.0, 300.0] {
            let sm = SpoolModel {
                omega: 2.0 * std::f64::consts::PI * hz,
                zeta,
            };
            let i1 = i1_rk4(sm.omega, zeta, 0.3, 300_000);
            assert!(
                (sm.lag() - i1).abs() < 1e-9,
                "{hz} Hz / {zeta}: {} vs {i1}",
                sm.lag()
            );
        }
    }
}
