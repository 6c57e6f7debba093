//! Beyond the paper: the servo valve's spool and the sensors. Off by default,
//! the plant is the 4-state integration of eqs. (1)–(3) to the last bit; on,
//! the spool follows the analytic step response of a second-order lag, its
//! travel ends at the rated current, the extended Jacobian agrees with
//! finite differences, and the noise is deterministic and continues across a
//! saved state.

use fmi_layer::{Kind, Model, NoLog, Reader, Writer, fresh};
use fmu_plant::physics::{P1, P2, Y};
use fmu_plant::valve::{self, SPOOL, SPOOL_RATE, Sensor, State6, Valve};
use fmu_plant::{Dopri5, INFO, Params, Plant, SolverSettings, State};
use nalgebra::SVector;

fn set_real(m: &mut Plant, name: &str, v: f64) {
    match &INFO.by_name(name).unwrap().kind {
        Kind::Real { set: Some(f), .. } => f(m, v),
        _ => panic!("{name} is not a settable Real"),
    }
}

fn set_int(m: &mut Plant, name: &str, v: i32) {
    match &INFO.by_name(name).unwrap().kind {
        Kind::Integer { set: Some(f), .. } => f(m, v),
        _ => panic!("{name} is not a settable Integer"),
    }
}

fn get_real(m: &Plant, name: &str) -> f64 {
    match &INFO.by_name(name).unwrap().kind {
        Kind::Real { get, .. } => get(m),
        _ => panic!("{name} is not a Real"),
    }
}

fn bits(x: &State) -> [u64; 4] {
    [x[0], x[1], x[2], x[3]].map(f64::to_bits)
}

/// The open-loop input of the step tests: a 5 Hz sine of 20 mA on a 1 ms grid.
fn u_at(k: usize) -> f64 {
    0.02 * (2.0 * std::f64::consts::PI * 5.0 * (k as f64 * 1e-3)).sin()
}

#[test]
fn static_valve_is_the_four_state_integration_to_the_last_bit() {
    // The FMU with a static valve, whatever its damping and rated current,
    // against the 4-state Dopri5 on Params::rhs written out here.
    let pe = fmu_plant::P_START_DEFAULT;
    let x0 = State::new(pe, pe, 0.0, 0.0);
    let s = SolverSettings::DEFAULT;
    let mut plant = fresh::<Plant>();
    set_real(&mut plant, "valve_damping", 0.3);
    set_real(&mut plant, "u_rated", 0.001);
    set_real(&mut plant, "d", 0.1);
    plant.initialize(&mut NoLog).unwrap();
    let p = Params::NOMINAL;
    let mut x = x0;
    let mut solver = Dopri5::new(s.rtol, s.atol, s.max_step, State::new(p.Ps, p.Ps, 1.0, 1.0));
    for k in 0..500 {
        let (t, u) = (k as f64 * 1e-3, u_at(k));
        plant.set_inputs(u, 0.1, 0.0);
        plant.do_step(t, 1e-3, &mut NoLog).unwrap();
        solver.invalidate();
        solver
            .integrate(
                |_, x: &State| p.rhs(x, u, 0.1, 0.0),
                |x: &State| p.in_stroke(x[Y]),
                t,
                t + 1e-3,
                &mut x,
            )
            .unwrap();
        assert_eq!(bits(&plant.state()), bits(&x), "step {k}");
        assert_eq!(plant.spool(), [0.0, 0.0]);
        assert_eq!(plant.opening().to_bits(), u.to_bits());
    }
    assert_eq!(plant.stats(), solver.stats);
}

/// The unit step response of `ω²/(s² + 2ζωs + ω²)` for ζ < 1, from rest.
fn step_response(zeta: f64, w: f64, t: f64) -> (f64, f64) {
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let e = (-zeta * w * t).exp();
    let x = 1.0 - e * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
    let dx = e * w * w / wd * (wd * t).sin();
    (x, dx)
}

#[test]
fn spool_follows_the_second_order_step_response() {
    for (f, zeta) in [(100.0, 0.7), (30.0, 0.3), (300.0, 0.9)] {
        let mut plant = fresh::<Plant>();
        set_real(&mut plant, "valve_bandwidth", f);
        set_real(&mut plant, "valve_damping", zeta);
        plant.initialize(&mut NoLog).unwrap();
        let u = 0.004; // inside the rated 20 mA
        plant.set_inputs(u, 0.0, 0.0);
        let w = 2.0 * std::f64::consts::PI * f;
        let h = 1e-4;
        for k in 0..300 {
            plant.do_step(k as f64 * h, h, &mut NoLog).unwrap();
            let t = (k + 1) as f64 * h;
            let (x, dx) = step_response(zeta, w, t);
            let [xv, wv] = plant.spool();
            // To the integrator's tolerance, 1e-8 of the nominal values
            // (the rated 20 mA, and 20 mA times omega for the rate).
            assert!(
                (xv - u * x).abs() < 1e-8 * 0.02,
                "f {f}, t {t}: {xv} vs {}",
                u * x
            );
            assert!((wv - u * dx).abs() < 1e-8 * 0.02 * w, "f {f}, t {t}: {wv}");
            assert_eq!(plant.opening(), xv);
            assert_eq!(
                get_real(&plant, "Q1"),
                plant.params().q1(plant.state()[P1], xv)
            );
        }
    }
}

#[test]
fn spool_travel_ends_at_the_rated_current() {
    let mut plant = fresh::<Plant>();
    set_real(&mut plant, "valve_bandwidth", 100.0);
    set_real(&mut plant, "valve_damping", 0.3); // 37 % overshoot of the lag
    set_real(&mut plant, "y_start", 0.1);
    plant.initialize(&mut NoLog).unwrap();
    let rated = 0.02;
    let mut peak: f64 = 0.0;
    for (u, sign) in [(0.05, 1.0), (-0.08, -1.0)] {
        plant.set_inputs(u, 0.0, 0.0);
        for k in 0..1000 {
            plant.do_step(k as f64 * 1e-4, 1e-4, &mut NoLog).unwrap();
            let [xv, _] = plant.spool();
            peak = peak.max(xv.abs());
            assert!(plant.opening().abs() <= rated);
            if xv.abs() >= rated {
                assert_eq!(plant.opening(), sign * rated);
            }
        }
        // The command is clamped, so the spool settles at the rated current.
        assert!((plant.spool()[0] - sign * rated).abs() < 1e-6 * rated);
    }
    // The lag overshoots the clamped command; the opening does not.
    assert!(peak > 1.2 * rated, "peak {peak}");
}

#[test]
fn extended_jacobian_matches_central_differences() {
    let p = Params::NOMINAL;
    let vl = Valve {
        bandwidth: 100.0,
        damping: 0.7,
        u_rated: 0.02,
    };
    // [P1, P2, v, y, x_v, w_v, u, d, F_load], away from the kinks (x_v, u
    // inside the travel and away from 0, pressures inside [Pr, Ps]).
    let points = [
        [1.2e7, 1.6e7, 0.05, 0.1, 0.011, 3.0, 0.007, 0.1, 100.0],
        [
            2.5e7, 0.5e7, -0.2, -0.02, -0.013, -4.0, -0.015, -0.05, -300.0,
        ],
        [0.8e7, 2.2e7, 0.01, 0.2, 0.004, 0.0, -0.019, 0.0, 0.0],
    ];
    let f = |z: &SVector<f64, 9>| {
        let x = State6::new(z[0], z[1], z[2], z[3], z[4], z[5]);
        vl.rhs6(&p, &x, z[6], z[7], z[8])
    };
    let scale = [1e7, 1e7, 1.0, 0.1, 0.02, 10.0];
    for pt in points {
        let z = SVector::<f64, 9>::from(pt);
        let x = State6::new(z[0], z[1], z[2], z[3], z[4], z[5]);
        let j = vl.jacobian6(&p, &x, z[6], z[7], z[8]);
        for c in 0..9 {
            let col: State6 = if c < 6 {
                j.fx.column(c).into_owned()
            } else {
                j.fw.column(c - 6).into_owned()
            };
            let step = [1e5, 1e5, 0.1, 0.01, 1e-3, 1.0, 1e-3, 0.1, 1e4][c];
            let h = 1e-6 * z[c].abs().max(step);
            let (mut zp, mut zm) = (z, z);
            zp[c] += h;
            zm[c] -= h;
            let fd = (f(&zp) - f(&zm)) / (2.0 * h);
            let (mut err, mut norm) = (0.0f64, 0.0f64);
            for i in 0..6 {
                err = err.max((fd[i] - col[i]).abs() / scale[i]);
                norm = norm.max(col[i].abs() / scale[i]);
            }
            assert!(
                err <= 1e-6 * norm || err < 1e-12,
                "column {c} at {pt:?}: analytic {col:?}, differences {fd:?}"
            );
        }
        // With the valve on, the pressures see x_v, not u.
        assert_eq!(j.fw[(P1, 0)], 0.0);
        assert!(j.fx[(P1, SPOOL)].abs() > 0.0);
        assert_eq!(j.fx[(SPOOL, SPOOL_RATE)], 1.0);
    }
    // A static valve: the 4-state Jacobian, spool rows and columns 0.
    let stat = Valve::DEFAULT;
    let x = State6::new(1.2e7, 1.6e7, 0.05, 0.1, 0.011, 3.0);
    let j6 = stat.jacobian6(&p, &x, 0.007, 0.1, 0.0);
    let j4 = p.jacobian(&State::new(1.2e7, 1.6e7, 0.05, 0.1), 0.007, 0.1, 0.0);
    for r in 0..6 {
        for c in 0..6 {
            let e = if r < 4 && c < 4 { j4.fx[(r, c)] } else { 0.0 };
            assert_eq!(j6.fx[(r, c)], e, "({r}, {c})");
        }
        for c in 0..3 {
            let e = if r < 4 { j4.fw[(r, c)] } else { 0.0 };
            assert_eq!(j6.fw[(r, c)], e, "({r}, {c})");
        }
    }
}

#[test]
fn model_exchange_derivatives_are_the_co_simulation_right_hand_side() {
    let mut plant = fresh::<Plant>();
    set_real(&mut plant, "valve_bandwidth", 150.0);
    plant.initialize(&mut NoLog).unwrap();
    plant.set_inputs(0.01, 0.02, 10.0);
    let x = [1.1e7, 1.7e7, 0.03, 0.05, 0.012, 2.5];
    plant.set_continuous_states(&x).unwrap();
    let mut dx = [0.0; 6];
    plant.derivatives(&mut dx).unwrap();
    let p = Params::NOMINAL;
    let opening = 0.012;
    let f4 = p.rhs(&State::new(x[0], x[1], x[2], x[3]), opening, 0.02, 10.0);
    let w = 2.0 * std::f64::consts::PI * 150.0;
    for i in 0..4 {
        assert_eq!(dx[i], f4[i]);
    }
    assert_eq!(dx[4], 2.5);
    let expect = w * w * (0.01 - 0.012) - 2.0 * 0.7 * w * 2.5;
    assert!((dx[5] - expect).abs() <= 1e-12 * expect.abs());
    let mut sx = [0.0; 6];
    plant.continuous_states(&mut sx);
    assert_eq!(sx, x);
}

#[test]
fn quantizer_rounds_to_the_resolution() {
    let s = Sensor {
        y_resolution: 1e-6,
        ..Sensor::EXACT
    };
    for y in [0.0, 0.123_456_7, -0.049_999_49, 0.2 + 4e-7, 0.2 + 6e-7] {
        let q = s.y_meas(y, 0);
        let n = q / 1e-6;
        assert!((n - n.round()).abs() < 1e-6, "{y}: {q}");
        assert!((q - y).abs() <= 0.5e-6 + 1e-15, "{y}: {q}");
    }
    assert_eq!(Sensor::EXACT.y_meas(0.123, 7), 0.123);
}

#[test]
fn noise_is_standard_normal_and_white() {
    // Sample moments of 200 000 samples of each channel: mean and lag-1
    // autocorrelation within 5 standard errors of 0, variance of 1, and
    // the fourth moment of a normal (3).
    let n = 200_000u64;
    for ch in 0..3 {
        let z: Vec<f64> = (0..n).map(|k| valve::normal(42, k, ch)).collect();
        let nf = n as f64;
        let mean = z.iter().sum::<f64>() / nf;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / nf;
        let m4 = z.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / nf;
        let lag1 = z.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / nf;
        let se = 1.0 / nf.sqrt();
        assert!(mean.abs() < 5.0 * se, "channel {ch}: mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * 2f64.sqrt() * se, "var {var}");
        assert!((m4 - 3.0).abs() < 5.0 * 96f64.sqrt() * se, "m4 {m4}");
        assert!(lag1.abs() < 5.0 * se, "lag1 {lag1}");
    }
    // The channels are independent of each other.
    let c: f64 = (0..n)
        .map(|k| valve::normal(42, k, 0) * valve::normal(42, k, 1))
        .sum::<f64>()
        / n as f64;
    assert!(c.abs() < 5.0 / (n as f64).sqrt(), "cross {c}");
}

/// A plant at the realistic sensor point, `seed` as noise_seed.
fn noisy(seed: i32) -> Plant {
    let mut p = fresh::<Plant>();
    set_real(&mut p, "valve_bandwidth", 100.0);
    set_real(&mut p, "y_resolution", 1e-6);
    set_real(&mut p, "y_noise", 0.5e-6);
    set_real(&mut p, "P_noise", 0.5e5);
    set_int(&mut p, "noise_seed", seed);
    p.initialize(&mut NoLog).unwrap();
    p
}

fn measure(p: &mut Plant, k0: usize, n: usize) -> Vec<[u64; 3]> {
    (k0..k0 + n)
        .map(|k| {
            p.set_inputs(u_at(k), 0.0, 0.0);
            p.do_step(k as f64 * 1e-3, 1e-3, &mut NoLog).unwrap();
            let (a, b) = p.p_meas();
            [p.y_meas(), a, b].map(f64::to_bits)
        })
        .collect()
}

#[test]
fn same_seed_same_bits_and_a_restored_state_continues_the_sequence() {
    let (mut a, mut b, mut c) = (noisy(7), noisy(7), noisy(8));
    let ra = measure(&mut a, 0, 200);
    assert_eq!(ra, measure(&mut b, 0, 200));
    assert_ne!(ra, measure(&mut c, 0, 200));
    // The noise is there: P1_meas - P1 has the set standard deviation.
    let mut d = noisy(7);
    let mut e2 = 0.0;
    for k in 0..2000 {
        d.set_inputs(u_at(k), 0.0, 0.0);
        d.do_step(k as f64 * 1e-3, 1e-3, &mut NoLog).unwrap();
        e2 += (d.p_meas().0 - d.state()[P1]).powi(2);
    }
    let sd = (e2 / 2000.0).sqrt();
    assert!((sd - 0.5e5).abs() < 0.1 * 0.5e5, "sd {sd}");

    // Save after 200 points, continue; load into a fresh instance and
    // continue there: the same states and the same noise samples.
    let mut w = Writer::default();
    fmi_layer::save(&a, &mut w);
    assert_eq!(a.sample(), 200);
    let cont_a = measure(&mut a, 200, 300);
    let mut r = Reader::new(&w.buf);
    let mut g = fresh::<Plant>();
    fmi_layer::load(&mut g, &mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(g.sample(), 200);
    assert_eq!(cont_a, measure(&mut g, 200, 300));
    assert_eq!(bits(&a.state()), bits(&g.state()));
    assert_eq!(a.spool(), g.spool());
    // The measurement is not the truth.
    assert_ne!(a.y_meas(), a.state()[Y]);
    assert_ne!(a.p_meas().1, a.state()[P2]);
}

#[test]
fn bad_valve_and_sensor_parameters_are_refused_by_name() {
    for (name, v) in [
        ("valve_bandwidth", -1.0),
        ("y_resolution", -1e-6),
        ("y_noise", -1.0),
        ("P_noise", -1.0),
        ("valve_bandwidth", f64::NAN),
        ("y_noise", f64::INFINITY),
    ] {
        let mut p = fresh::<Plant>();
        set_real(&mut p, name, v);
        let e = p.initialize(&mut NoLog).unwrap_err();
        assert!(e.contains(name), "{name}: {e}");
    }
    for (name, v) in [("valve_damping", 0.0), ("u_rated", -0.02)] {
        let mut p = fresh::<Plant>();
        set_real(&mut p, name, v);
        // Unused with a static valve.
        p.clone().initialize(&mut NoLog).unwrap();
        set_real(&mut p, "valve_bandwidth", 100.0);
        let e = p.initialize(&mut NoLog).unwrap_err();
        assert!(e.contains(name), "{name}: {e}");
    }
}

#[test]
fn the_still_start_puts_the_spool_at_the_holding_current() {
    let mut p = fresh::<Plant>();
    set_real(&mut p, "valve_bandwidth", 100.0);
    set_real(&mut p, "y_start", 0.1);
    set_real(&mut p, "F_load", 2000.0);
    match &INFO.by_name("init").unwrap().kind {
        Kind::Enumeration { set: Some(f), .. } => f(&mut p, 2),
        _ => unreachable!(),
    }
    p.initialize(&mut NoLog).unwrap();
    assert_eq!(p.spool(), [p.u_trim(), 0.0]);
    p.set_inputs(p.u_trim(), 0.0, 2000.0);
    let y0 = p.state()[Y];
    for k in 0..1000 {
        p.do_step(k as f64 * 1e-3, 1e-3, &mut NoLog).unwrap();
    }
    assert!((p.state()[Y] - y0).abs() < 1e-9, "{}", p.state()[Y] - y0);
}

/// Found by the state-plant fuzz target: a restored state may carry any
/// sample index, and 2·k overflowed from k = 2^63 on. The noise is now
/// defined for every index (below 2^63 the same bits as before, which
/// `same_seed_same_bits_and_a_restored_state_continues_the_sequence` and
/// the realistic scenarios' reference results hold).
#[test]
fn noise_is_defined_for_every_sample_index() {
    use fmu_plant::valve::normal;
    for k in [1u64 << 63, (1 << 63) + 1, u64::MAX - 1, u64::MAX] {
        for channel in 0..3 {
            assert!(normal(7, k, channel).is_finite(), "k = {k}");
        }
    }
}
