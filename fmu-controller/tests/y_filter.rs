//! `y_filter` > 0 with the implicit law and the observer: the u read at a
//! communication point is the u the controller applies over the step (its
//! spool model advances under it, checked against an RK4 of the lag written
//! out here), the filter advances once per step (against the exact response
//! of the first-order lag to the interpolated ramp), and a copy of the state
//! continues bit for bit.

mod common;

use common::{PAPER_TRUTH, rk4};
use fmi_layer::{Kind, Model, NoLog, fresh};
use fmu_controller::{Controller, Feedback};

const OMEGA: f64 = 2.0 * std::f64::consts::PI * 100.0;
const ZETA: f64 = 0.7;
const TAU: f64 = 1e-3;

fn set_real(c: &mut Controller, name: &str, v: f64) {
    match &fmu_controller::INFO.by_name(name).unwrap().kind {
        Kind::Real { set: Some(f), .. } => f(c, v),
        Kind::Enumeration { set: Some(f), .. } => f(c, v as i32),
        _ => panic!("{name}"),
    }
}

/// Scenario 5's law, implicit, with the observer, a 100 Hz spool model and
/// y filtered over 1 ms.
fn controller() -> Controller {
    let mut c = fresh::<Controller>();
    c.set_feedback(Feedback::Observer);
    for (name, v) in [
        ("lambda", 90.0),
        ("valve_bandwidth", 100.0),
        ("valve_damping", ZETA),
        ("y_filter", TAU),
        ("y_ref", 0.2),
    ] {
        set_real(&mut c, name, v);
    }
    c.initialize(&mut NoLog).unwrap();
    c
}

/// The spool x'' = ω²(u − x) − 2ζω·x' over `t` under the held `u`, by
/// classical RK4 in `n` steps.
fn spool_rk4(x0: [f64; 2], u: f64, t: f64, n: usize) -> [f64; 2] {
    let f = |x: [f64; 2]| [x[1], OMEGA * OMEGA * (u - x[0]) - 2.0 * ZETA * OMEGA * x[1]];
    let h = t / n as f64;
    let mut x = x0;
    for _ in 0..n {
        let k1 = f(x);
        let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]]);
        let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]]);
        let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
        for i in 0..2 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    x
}

/// τ·ẏ_f = y − y_f from `yf0` over `h`, y rising linearly from `y0` to `y1`:
/// the exact solution.
fn filter_of_ramp(yf0: f64, y0: f64, y1: f64, h: f64) -> f64 {
    let r = (y1 - y0) / h;
    let decay = (-h / TAU).exp();
    y1 - r * TAU + (yf0 - y0 + r * TAU) * decay
}

/// The closed loop with the test plant, y quantized to 1 µm; `check` sees
/// the controller before and after each step and the u read before it.
fn run(steps: usize, mut check: impl FnMut(usize, &Controller, f64, &Controller, f64)) {
    let (h, y_ref) = (1e-4, 0.2);
    let mut c = controller();
    let mut x: [f64; 4] = [15.05e6, 15.05e6, 0.0, 0.0];
    for k in 0..steps {
        let y = (x[3] / 1e-6).round() * 1e-6;
        c.set_inputs(y_ref, y, x[2], x[0], x[1]);
        let u = c.output_u();
        let before = c.clone();
        for _ in 0..10 {
            rk4(&mut x, u, &PAPER_TRUTH, h / 10.0);
        }
        c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
        check(k, &before, u, &c, y);
    }
}

#[test]
fn the_u_read_is_the_u_the_step_applies() {
    let mut moved = 0;
    run(5000, |k, before, u, after, _| {
        let (s0, s1) = (before.state().spool, after.state().spool);
        let expect = spool_rk4(s0, u, 1e-4, 200);
        let scale = 0.02;
        assert!(
            (s1[0] - expect[0]).abs() < 1e-10 * scale
                && (s1[1] - expect[1]).abs() < 1e-10 * scale * OMEGA,
            "step {k}: the spool model moved to {s1:?}, the u read (u = {u}) gives {expect:?}"
        );
        moved += usize::from(s1 != s0);
    });
    // Not vacuous: the spool rests only while u stays saturated.
    assert!(moved > 2000, "the spool model moved in {moved} steps");
}

#[test]
fn the_filter_advances_once_per_step() {
    let mut y_prev = None;
    run(3000, |k, before, _, after, y| {
        let yf = after.state().y_filt;
        let Some(y0) = y_prev.replace(y) else {
            assert_eq!(yf, y, "the filter starts at the first sample");
            return;
        };
        // Exact for the ramp; the controller's sub-steps (observer_step =
        // 1e-5 s) sample it at their ends: within 10 % of the step's change.
        let yf0 = before.state().y_filt;
        let expect = filter_of_ramp(yf0, y0, y, 1e-4);
        assert!(
            (yf - expect).abs() <= 0.1 * (expect - yf0).abs() + 1e-15,
            "step {k}: y_filt {yf0} -> {yf}, one step of the filter gives {expect}"
        );
    });
}

#[test]
fn a_restored_state_continues_bit_for_bit() {
    // Serialized and read back through the variable table and the model's
    // own state, as fmi2SerializeFMUstate and fmi2DeSerializeFMUstate do, in
    // the middle of the settling; then both copies see the same samples.
    let mut saved = None;
    run(2001, |k, before, _, _, _| {
        if k == 2000 {
            saved = Some(before.clone());
        }
    });
    let mut original = saved.unwrap();
    let mut w = fmi_layer::Writer::default();
    fmi_layer::save(&original, &mut w);
    let mut restored = fresh::<Controller>();
    fmi_layer::load(&mut restored, &mut fmi_layer::Reader::new(&w.buf)).unwrap();
    assert_eq!(restored.state(), original.state());
    let h = 1e-4;
    for k in 2000..2500 {
        let t = k as f64 * h;
        let y = 0.2 + 1e-6 * (3.0 * (40.0 * t).sin()).round();
        for c in [&mut original, &mut restored] {
            c.set_inputs(0.2, y, 0.0, 15.05e6, 15.05e6);
        }
        assert_eq!(
            original.output_u().to_bits(),
            restored.output_u().to_bits(),
            "step {k}"
        );
        for c in [&mut original, &mut restored] {
            c.do_step(t, h, &mut NoLog).unwrap();
        }
    }
    assert_eq!(restored.state(), original.state());
}
