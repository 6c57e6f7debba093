//! The declared position sensor (`y_resolution`, `y_noise`) and what the
//! controller derives from it (`src/sensor.rs`): the law's sampling period,
//! counted, and the law at it against the controller stepped at that period;
//! the chamber model's rest and constraint, the exact prediction against an
//! RK4 of its model, and that the feature changes nothing where it does not
//! apply.

use fmi_layer::{Kind, Model, NoLog, Reader, Writer, fresh};
use fmu_controller::gains::Design;
use fmu_controller::implicit::{ChamberModel, Hydraulics, SpoolModel};
use fmu_controller::sensor;
use fmu_controller::{Controller, Feedback};

fn set_real(c: &mut Controller, name: &str, v: f64) {
    match &fmu_controller::INFO.by_name(name).unwrap().kind {
        Kind::Real { set: Some(f), .. } => f(c, v),
        Kind::Enumeration { set: Some(f), .. } => f(c, v as i32),
        _ => panic!("{name}"),
    }
}

const OMEGA: f64 = 2.0 * std::f64::consts::PI * 100.0;

#[test]
fn the_law_samples_at_the_shortest_multiple_of_h_where_the_told_valve_responds() {
    let sm = SpoolModel {
        omega: OMEGA,
        zeta: 0.7,
    };
    // Counted: the least n with ω·n·h ≥ θ (1/4 observer, 1 full state).
    let least = |h: f64, theta: f64| (1u64..).find(|&n| OMEGA * n as f64 * h >= theta).unwrap();
    for h in [
        1e-5, 1e-4, 2e-4, 3e-4, 3.9e-4, 4e-4, 5e-4, 1e-3, 1.5e-3, 1.6e-3, 2e-3,
    ] {
        assert_eq!(
            sensor::law_samples(&sm, h, true),
            least(h, 0.25),
            "observer, h = {h}"
        );
        assert_eq!(
            sensor::law_samples(&sm, h, false),
            least(h, 1.0),
            "full state, h = {h}"
        );
    }
    // The figures the documentation gives for 100 Hz: 0.1 ms -> 4 (0.4 ms),
    // 0.2 ms -> 2, 0.5 ms -> 1 with the observer; 0.1 ms -> 16 (1.6 ms),
    // 0.5 ms -> 4, 1 ms -> 2, 2 ms -> 1 with full state.
    let obs: Vec<u64> = [1e-4, 2e-4, 5e-4]
        .iter()
        .map(|&h| sensor::law_samples(&sm, h, true))
        .collect();
    assert_eq!(obs, [4, 2, 1]);
    let fs: Vec<u64> = [1e-4, 5e-4, 1e-3, 2e-3]
        .iter()
        .map(|&h| sensor::law_samples(&sm, h, false))
        .collect();
    assert_eq!(fs, [16, 4, 2, 1]);
}

/// u and the observer's y_hat over `n` steps of `h`, the inputs of step k
/// from `inputs(k)` (y, v, P1, P2).
fn run(
    c: &mut Controller,
    h: f64,
    n: usize,
    inputs: impl Fn(usize) -> [f64; 4],
) -> Vec<(u64, u64)> {
    (0..n)
        .map(|k| {
            let [y, v, p1, p2] = inputs(k);
            c.set_inputs(0.2, y, v, p1, p2);
            let out = (c.output_u().to_bits(), c.y_hat().to_bits());
            c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
            out
        })
        .collect()
}

#[test]
fn with_a_declared_sensor_the_law_is_the_controller_stepped_at_its_own_period() {
    // h = 2^-13 s, so that n·h and the sum of n steps are the same double.
    let h = 1.0 / 8192.0;
    let y = |t: f64| 0.2 - 1e-3 * (-20.0 * t).exp() + 1e-6 * (t * 7919.0).sin();
    for (fb, n) in [(Feedback::Observer, 4), (Feedback::FullState, 14)] {
        let sm = SpoolModel {
            omega: OMEGA,
            zeta: 0.7,
        };
        assert_eq!(sensor::law_samples(&sm, h, fb == Feedback::Observer), n);
        let inputs = |t: f64| [y(t), -0.1, 110.1e5, 60.0e5];
        let mut fast = controller(fb, true, true);
        let a = run(&mut fast, h, 40 * n as usize, |k| inputs(k as f64 * h));
        let mut slow = controller(fb, true, true);
        let t_law = n as f64 * h;
        let b = run(&mut slow, t_law, 40, |j| inputs(j as f64 * t_law));
        for (j, got) in b.iter().enumerate() {
            // Each of the n steps of a sample holds the law's answer at it,
            // and the observer's estimates of it.
            for i in 0..n as usize {
                assert_eq!(a[j * n as usize + i], *got, "{fb:?}: sample {j}, step {i}");
            }
        }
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
fn a_declared_sensor_changes_the_law_only_with_a_valve_declared() {
    // With a valve, declared: the law's own period (full state, observer).
    for fb in [Feedback::FullState, Feedback::Observer] {
        let a = us(&mut controller(fb, false, true), 1e-4, 3000);
        let b = us(&mut controller(fb, true, true), 1e-4, 3000);
        assert_ne!(a, b, "{fb:?}");
    }
    // Without a valve declared, the sensor changes nothing with full state.
    for h in [1e-4, 2e-3] {
        let a = us(&mut controller(Feedback::FullState, false, false), h, 300);
        let b = us(&mut controller(Feedback::FullState, true, false), h, 300);
        assert_eq!(a, b, "h = {h}");
    }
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

/// A valve told so slow that the law's period would need more than the
/// bound of observer sub-steps: the step is refused, the message names the
/// law's period, and the controller keeps its state.
#[test]
fn a_law_period_beyond_the_work_bound_is_refused_with_its_reason() {
    let mut c = fmi_layer::fresh::<Controller>();
    c.set_feedback(Feedback::FullState);
    set_real(&mut c, "valve_bandwidth", 1e-3);
    set_real(&mut c, "y_resolution", 1e-6);
    c.initialize(&mut NoLog).unwrap();
    c.set_inputs(0.2, 0.19, 0.0, 110.1e5, 60.0e5);
    let keep = *c.state();
    let e = c.do_step(0.0, 1e-4, &mut NoLog).unwrap_err();
    assert!(
        e.message.contains("internal steps of observer_step"),
        "{}",
        e.message
    );
    assert!(e.message.contains("the law samples every"), "{}", e.message);
    assert!(
        e.message.contains("valve_bandwidth = 0.001 Hz"),
        "{}",
        e.message
    );
    assert_eq!(*c.state(), keep);
}

#[test]
fn the_observer_horizon_is_half_the_hydraulic_period_at_the_rod_position() {
    use fmu_controller::implicit::half_period;
    use std::f64::consts::PI;
    let (d, hyd) = (Design::PAPER, Hydraulics::PAPER);
    // By hand from the paper's values (m + m0 = 70 kg, S1 = 3.1e-3 m²,
    // S2 = 1.5e-3 m², V0 = 0.458e-3 m³, B = 2.2e9 Pa): at y = 0.2 m
    // V1 = 1.078e-3 m³, V2 = 0.158e-3 m³, K_h = B·(S1²/V1 + S2²/V2) =
    // 5.09414e7 N/m, ω_h = 853.0731 rad/s; mid-stroke K_h = B·(S1² + S2²)/V0
    // = 5.69712e7 N/m, ω_h = 902.1358 rad/s.
    assert!((half_period(&d, &hyd, 0.2) - PI / 853.0731).abs() < 1e-9);
    assert!((half_period(&d, &hyd, 0.0) - PI / 902.1358).abs() < 1e-9);
    // Past the stroke (V2 <= 0 from y = V0/S2 = 0.305 m): the mid-stroke period.
    assert_eq!(half_period(&d, &hyd, 0.4), half_period(&d, &hyd, 0.0));
    assert_eq!(half_period(&d, &hyd, f64::NAN), half_period(&d, &hyd, 0.0));
}
