//! The plant (target/x86_64-unknown-linux-gnu/release/libhydraulic_servo.so) as Model Exchange
//! through its C ABI: fmi2GetDerivatives equals `fmu_plant::physics` bit
//! for bit, fmi2GetDirectionalDerivative equals the analytic Jacobian, the
//! nominals, and the stroke guard (an error with a message, the state kept).
//! The state vector is P1, P2, v, y and the servo valve's spool (x_v, w_v),
//! constant here: the valve is static by default.

mod common;

use common::rng::Rng;
use common::{plant_guid, plant_lib};
use fmi_host::{Instance, vr_of};
use fmu_plant::{Params, Plant, State};

fn vr(name: &str) -> u32 {
    vr_of::<Plant>(name).unwrap()
}

/// A Model Exchange plant in continuous-time mode.
fn continuous(bools: &[(u32, bool)]) -> Instance {
    let inst = Instance::new_me(&plant_lib(), "plant-me", &plant_guid(), true).unwrap();
    inst.init_with(None, &[], &[], bools).unwrap();
    let f = *inst.fns();
    // SAFETY: a live instance.
    inst.check(unsafe { (f.fmi2EnterContinuousTimeMode)(inst.c) })
        .unwrap();
    inst
}

/// The number of continuous states: eqs. (1a)-(1d) and the spool.
const NX: usize = 6;

fn set_point(inst: &Instance, x: &State, w: [f64; 3]) -> i32 {
    let f = *inst.fns();
    assert_eq!(inst.set_real(&[vr("u"), vr("d"), vr("F_load")], &w), 0);
    let x6 = [x[0], x[1], x[2], x[3], 0.0, 0.0];
    // SAFETY: a live instance; an array of NX.
    unsafe { (f.fmi2SetContinuousStates)(inst.c, x6.as_ptr(), NX) }
}

fn random_point(rng: &mut Rng) -> (State, [f64; 3]) {
    let x = State::new(
        rng.uniform(2e5, 2.9e7),
        rng.uniform(2e5, 2.9e7),
        rng.uniform(-0.5, 0.5),
        rng.uniform(-0.1, 0.3),
    );
    let w = [
        rng.uniform(-0.03, 0.03),
        rng.uniform(-0.2, 0.2),
        rng.uniform(-5e3, 5e3),
    ];
    (x, w)
}

#[test]
fn derivatives_and_jacobian_equal_the_physics_module_bit_for_bit() {
    let inst = continuous(&[]);
    let f = *inst.fns();
    let p = Params::NOMINAL;
    let mut rng = Rng(0x5eed_1234_abcd_ef01);
    let states = [vr("P1"), vr("P2"), vr("v"), vr("y")];
    let knowns = [
        states[0],
        states[1],
        states[2],
        states[3],
        vr("u"),
        vr("d"),
        vr("F_load"),
    ];
    let ders = [vr("der(P1)"), vr("der(P2)"), vr("der(v)"), vr("der(y)")];
    for _ in 0..200 {
        // Between and beyond the end stops (y in -0.1..0.3 m).
        let (x, w) = random_point(&mut rng);
        assert_eq!(set_point(&inst, &x, w), 0, "{}", inst.last_message());
        let mut dx = [0.0; NX];
        // SAFETY: a live instance; an array of NX.
        assert_eq!(
            unsafe { (f.fmi2GetDerivatives)(inst.c, dx.as_mut_ptr(), NX) },
            0
        );
        let rhs = p.rhs(&x, w[0], w[1], w[2]);
        for i in 0..4 {
            assert_eq!(dx[i].to_bits(), rhs[i].to_bits(), "der {i} at {x:?}, {w:?}");
        }
        // The static valve's spool does not move.
        assert_eq!(dx[4..], [0.0, 0.0]);
        let j = p.jacobian(&x, w[0], w[1], w[2]);
        for (c, &k) in knowns.iter().enumerate() {
            let mut col = [0.0; 4];
            // SAFETY: a live instance; arrays of the stated lengths.
            let st = unsafe {
                (f.fmi2GetDirectionalDerivative)(
                    inst.c,
                    ders.as_ptr(),
                    4,
                    &k,
                    1,
                    &1.0,
                    col.as_mut_ptr(),
                )
            };
            assert_eq!(st, 0, "{}", inst.last_message());
            for (i, got) in col.iter().enumerate() {
                let e = if c < 4 {
                    j.fx[(i, c)]
                } else {
                    j.fw[(i, c - 4)]
                };
                assert_eq!(got.to_bits(), e.to_bits(), "d der {i} / d known {c}");
            }
        }
    }
    let mut nominal = [0.0; NX];
    // SAFETY: a live instance; an array of NX.
    assert_eq!(
        unsafe { (f.fmi2GetNominalsOfContinuousStates)(inst.c, nominal.as_mut_ptr(), NX) },
        0
    );
    assert_eq!(nominal, [1e7, 1e7, 1.0, 0.1, 0.02, 10.0]);
}

#[test]
fn leaving_the_open_stroke_is_an_error_and_keeps_the_state() {
    let inst = continuous(&[(vr("end_stops"), false)]);
    let f = *inst.fns();
    let good = State::new(1e7, 1e7, 0.0, 0.1);
    assert_eq!(set_point(&inst, &good, [0.0; 3]), 0);
    let (_, hi) = Params::NOMINAL.stroke();
    let out = State::new(1e7, 1e7, 0.0, hi + 1e-3);
    assert_eq!(set_point(&inst, &out, [0.0; 3]), 3);
    assert!(
        inst.last_message().contains("leaves the stroke"),
        "{}",
        inst.last_message()
    );
    let mut x = [0.0; NX];
    // SAFETY: a live instance; an array of NX.
    unsafe { (f.fmi2GetContinuousStates)(inst.c, x.as_mut_ptr(), NX) };
    assert_eq!(x, [1e7, 1e7, 0.0, 0.1, 0.0, 0.0]);
}

#[test]
fn non_finite_inputs_are_refused_by_get_derivatives() {
    let inst = continuous(&[]);
    let f = *inst.fns();
    // The layer may refuse the input itself; either way, never NaN with fmi2OK.
    let st = inst.set_real(&[vr("u")], &[f64::NAN]);
    if st == 0 {
        let mut dx = [0.0; NX];
        // SAFETY: a live instance; an array of NX.
        let st = unsafe { (f.fmi2GetDerivatives)(inst.c, dx.as_mut_ptr(), NX) };
        assert_eq!(st, 3);
        assert!(
            inst.last_message().contains("not finite"),
            "{}",
            inst.last_message()
        );
    } else {
        assert!(st >= 3, "{st}");
    }
}
