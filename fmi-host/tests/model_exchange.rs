//! The example FMU (target/x86_64-unknown-linux-gnu/release/libdahlquist.so) as Model Exchange
//! through its C ABI: the call-sequence rules of FMI 2.0 section 3.2.3,
//! written out here by hand from the standard's table (independent of the
//! layer's own table), for every function in every state; the
//! Co-Simulation functions refused on a Model Exchange instance and the
//! reverse; non-finite states and time refused; the derivatives and the
//! Jacobian against -k·x. Run under valgrind by scripts/memcheck.sh.

mod common;

use common::{dahlquist_guid as guid, dahlquist_lib as lib, event_info_all_set};
use fmi_host::{Instance, Library};
use fmu_dahlquist::Dahlquist;
use std::ptr::{null, null_mut};
use std::sync::Arc;

fn vr(name: &str) -> u32 {
    common::vr::<Dahlquist>(name)
}

/// fmi2GetDirectionalDerivative of one unknown by one known with `seed`:
/// the status.
fn one_derivative(inst: &Instance, unknown: u32, known: u32, seed: f64) -> i32 {
    let mut du = 0.0;
    // SAFETY: a live instance; arrays of length 1.
    unsafe {
        (inst.fns().fmi2GetDirectionalDerivative)(inst.c, &unknown, 1, &known, 1, &seed, &mut du)
    }
}

/// The Model Exchange states a test can put an instance in.
#[derive(Debug, Clone, Copy, PartialEq)]
enum St {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}

const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::EventMode,
    St::ContinuousTimeMode,
    St::Terminated,
    St::Error,
];

/// A Model Exchange instance brought to `s` by the standard's calls.
fn in_state(lib: &Arc<Library>, s: St) -> Instance {
    let inst = Instance::new_me(lib, "me", &guid(), false).unwrap();
    let f = *inst.fns();
    let c = inst.c;
    // SAFETY: a live instance; every pointer argument is valid.
    let ok = |st: i32| assert!(st <= 1, "status {st}: {}", inst.last_message());
    if s == St::Instantiated {
        return inst;
    }
    // SAFETY: a live instance.
    ok(unsafe { (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0) });
    // SAFETY: a live instance.
    ok(unsafe { (f.fmi2EnterInitializationMode)(c) });
    if s == St::InitializationMode {
        return inst;
    }
    // SAFETY: a live instance.
    ok(unsafe { (f.fmi2ExitInitializationMode)(c) });
    match s {
        St::EventMode => {}
        // SAFETY: a live instance.
        St::Terminated => ok(unsafe { (f.fmi2Terminate)(c) }),
        St::ContinuousTimeMode | St::Error => {
            // SAFETY: a live instance.
            ok(unsafe { (f.fmi2EnterContinuousTimeMode)(c) });
            if s == St::Error {
                let nan = f64::NAN;
                // SAFETY: a live instance, an array of one element.
                assert_eq!(unsafe { (f.fmi2SetContinuousStates)(c, &nan, 1) }, 3);
            }
        }
        _ => unreachable!(),
    }
    inst
}

/// Where each function may be called in Model Exchange (FMI 2.0,
/// section 3.2.3); `None` for the Co-Simulation functions.
fn allowed(name: &str) -> Option<&'static [St]> {
    use St::*;
    const AFTER_INIT: &[St] = &[
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    const ALL: &[St] = &STATES;
    Some(match name {
        "fmi2SetDebugLogging" | "fmi2Reset" | "fmi2GetFMUstate" => ALL,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[Instantiated],
        "fmi2ExitInitializationMode" => &[InitializationMode],
        "fmi2Terminate" => &[EventMode, ContinuousTimeMode],
        "fmi2GetReal" | "fmi2GetDirectionalDerivative" => AFTER_INIT,
        "fmi2SetReal" => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
        ],
        "fmi2SetTime" => &[EventMode, ContinuousTimeMode],
        "fmi2SetContinuousStates" | "fmi2EnterEventMode" | "fmi2CompletedIntegratorStep" => {
            &[ContinuousTimeMode]
        }
        "fmi2NewDiscreteStates" | "fmi2EnterContinuousTimeMode" => &[EventMode],
        "fmi2GetContinuousStates" | "fmi2GetDerivatives" | "fmi2GetEventIndicators" => AFTER_INIT,
        "fmi2GetNominalsOfContinuousStates" => ALL,
        _ => return None,
    })
}

type Call = fn(&Instance) -> i32;

/// The entry of `calls` for the status getter `$f`: its name, and a call
/// asking for status kind `$kind` into a value that starts as `$init`.
macro_rules! status_call {
    ($f:ident, $kind:expr, $init:expr) => {
        (stringify!($f), |i| {
            let mut s = $init;
            // SAFETY: a live instance and a valid pointer.
            unsafe { (i.fns().$f)(i.c, $kind, &mut s) }
        })
    };
}

/// Every function that takes an instance (except fmi2FreeInstance), each
/// called with valid arguments.
fn calls() -> Vec<(&'static str, Call)> {
    // SAFETY (all closures): a live instance and valid pointers of the stated lengths.
    vec![
        ("fmi2SetDebugLogging", |i| unsafe {
            (i.fns().fmi2SetDebugLogging)(i.c, 0, 0, null())
        }),
        ("fmi2SetupExperiment", |i| unsafe {
            (i.fns().fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0)
        }),
        ("fmi2EnterInitializationMode", |i| unsafe {
            (i.fns().fmi2EnterInitializationMode)(i.c)
        }),
        ("fmi2ExitInitializationMode", |i| unsafe {
            (i.fns().fmi2ExitInitializationMode)(i.c)
        }),
        ("fmi2Terminate", |i| unsafe { (i.fns().fmi2Terminate)(i.c) }),
        ("fmi2Reset", |i| unsafe { (i.fns().fmi2Reset)(i.c) }),
        ("fmi2GetReal", |i| {
            let mut x = [0.0];
            i.get_real(&[vr("x")], &mut x)
        }),
        ("fmi2SetReal", |i| i.set_real(&[], &[])),
        ("fmi2GetFMUstate", |i| {
            let mut s = null_mut();
            unsafe { (i.fns().fmi2GetFMUstate)(i.c, &mut s) }
        }),
        ("fmi2GetDirectionalDerivative", |i| {
            let (u, k, dk, mut du) = ([vr("der(x)")], [vr("x")], [1.0], [0.0]);
            unsafe {
                (i.fns().fmi2GetDirectionalDerivative)(
                    i.c,
                    u.as_ptr(),
                    1,
                    k.as_ptr(),
                    1,
                    dk.as_ptr(),
                    du.as_mut_ptr(),
                )
            }
        }),
        ("fmi2SetTime", |i| unsafe {
            (i.fns().fmi2SetTime)(i.c, 0.5)
        }),
        ("fmi2SetContinuousStates", |i| unsafe {
            (i.fns().fmi2SetContinuousStates)(i.c, &0.5, 1)
        }),
        ("fmi2GetContinuousStates", |i| {
            let mut x = 0.0;
            unsafe { (i.fns().fmi2GetContinuousStates)(i.c, &mut x, 1) }
        }),
        ("fmi2GetDerivatives", |i| {
            let mut x = 0.0;
            unsafe { (i.fns().fmi2GetDerivatives)(i.c, &mut x, 1) }
        }),
        ("fmi2GetNominalsOfContinuousStates", |i| {
            let mut x = 0.0;
            unsafe { (i.fns().fmi2GetNominalsOfContinuousStates)(i.c, &mut x, 1) }
        }),
        ("fmi2GetEventIndicators", |i| unsafe {
            (i.fns().fmi2GetEventIndicators)(i.c, null_mut(), 0)
        }),
        ("fmi2EnterEventMode", |i| unsafe {
            (i.fns().fmi2EnterEventMode)(i.c)
        }),
        ("fmi2NewDiscreteStates", |i| {
            let mut e = event_info_all_set(7.0);
            let st = unsafe { (i.fns().fmi2NewDiscreteStates)(i.c, &mut e) };
            if st == 0 {
                assert_eq!(e.newDiscreteStatesNeeded, 0);
                assert_eq!(e.terminateSimulation, 0);
                assert_eq!(e.nextEventTimeDefined, 0);
            }
            st
        }),
        ("fmi2EnterContinuousTimeMode", |i| unsafe {
            (i.fns().fmi2EnterContinuousTimeMode)(i.c)
        }),
        ("fmi2CompletedIntegratorStep", |i| {
            let (mut e, mut t) = (1, 1);
            let st = unsafe { (i.fns().fmi2CompletedIntegratorStep)(i.c, 1, &mut e, &mut t) };
            if st == 0 {
                assert_eq!((e, t), (0, 0));
            }
            st
        }),
        ("fmi2DoStep", |i| i.do_step(0.0, 0.1)),
        ("fmi2CancelStep", |i| unsafe {
            (i.fns().fmi2CancelStep)(i.c)
        }),
        status_call!(fmi2GetStatus, 0, 0),
        status_call!(fmi2GetRealStatus, 2, 0.0),
        status_call!(fmi2GetIntegerStatus, 0, 0),
        status_call!(fmi2GetBooleanStatus, 4, 0),
        status_call!(fmi2GetStringStatus, 1, null()),
        ("fmi2SetRealInputDerivatives", |i| unsafe {
            (i.fns().fmi2SetRealInputDerivatives)(i.c, null(), 0, null(), null())
        }),
        ("fmi2GetRealOutputDerivatives", |i| unsafe {
            (i.fns().fmi2GetRealOutputDerivatives)(i.c, null(), 0, null(), null_mut())
        }),
    ]
}

#[test]
fn every_function_outside_its_states_is_an_error_with_a_message() {
    let lib = lib();
    for (name, call) in calls() {
        for s in STATES {
            let inst = in_state(&lib, s);
            let status = call(&inst);
            match allowed(name) {
                Some(states) if states.contains(&s) => {
                    assert!(
                        status <= 1,
                        "{name} in {s:?}: status {status}: {}",
                        inst.last_message()
                    );
                }
                Some(_) => {
                    assert_eq!(status, 3, "{name} in {s:?}");
                    let msg = inst.last_message();
                    let want = format!("{name}: not allowed in state {s:?}");
                    assert!(msg.contains(&want), "{name} in {s:?}: {msg}");
                }
                None => {
                    assert_eq!(status, 3, "{name} in {s:?}");
                    let msg = inst.last_message();
                    assert!(
                        msg.contains(&format!(
                            "{name}: a CoSimulation function; this instance was \
                             instantiated as ModelExchange"
                        )),
                        "{name} in {s:?}: {msg}"
                    );
                }
            }
        }
    }
}

#[test]
fn model_exchange_functions_are_refused_on_a_co_simulation_instance() {
    let lib = lib();
    for (name, call) in calls() {
        if !name.contains("Continuous")
            && !matches!(
                name,
                "fmi2SetTime"
                    | "fmi2GetDerivatives"
                    | "fmi2GetEventIndicators"
                    | "fmi2EnterEventMode"
                    | "fmi2NewDiscreteStates"
                    | "fmi2CompletedIntegratorStep"
            )
        {
            continue;
        }
        let inst = Instance::new(&lib, "cs", &guid(), false).unwrap();
        inst.init(None, &[], &[]).unwrap();
        assert_eq!(call(&inst), 3, "{name}");
        let msg = inst.last_message();
        assert!(
            msg.contains(&format!(
                "{name}: a ModelExchange function; this instance was instantiated as CoSimulation"
            )),
            "{msg}"
        );
    }
}

#[test]
fn derivatives_and_jacobian_follow_minus_k_x() {
    let lib = lib();
    let inst = in_state(&lib, St::EventMode);
    assert_eq!(inst.set_real(&[vr("k")], &[2.5]), 0);
    let f = *inst.fns();
    let c = inst.c;
    // SAFETY (this test): a live instance and valid pointers of the stated lengths.
    assert_eq!(unsafe { (f.fmi2EnterContinuousTimeMode)(c) }, 0);
    for x in [-3.0, 0.0, 0.125, 1e6] {
        assert_eq!(unsafe { (f.fmi2SetContinuousStates)(c, &x, 1) }, 0);
        let (mut dx, mut back) = (0.0, 0.0);
        assert_eq!(unsafe { (f.fmi2GetDerivatives)(c, &mut dx, 1) }, 0);
        assert_eq!(unsafe { (f.fmi2GetContinuousStates)(c, &mut back, 1) }, 0);
        assert_eq!(dx, -2.5 * x);
        assert_eq!(back, x);
        let (u, k, dk, mut du) = ([vr("der(x)"), vr("x")], [vr("x")], [2.0], [0.0; 2]);
        let st = unsafe {
            (f.fmi2GetDirectionalDerivative)(
                c,
                u.as_ptr(),
                2,
                k.as_ptr(),
                1,
                dk.as_ptr(),
                du.as_mut_ptr(),
            )
        };
        assert_eq!(st, 0, "{}", inst.last_message());
        assert_eq!(du, [-5.0, 2.0]);
    }
    // A parameter is not a known, a derivative is not a known.
    for bad in [vr("k"), vr("der(x)")] {
        assert_eq!(one_derivative(&inst, vr("der(x)"), bad, 1.0), 3);
        assert!(
            inst.last_message()
                .contains("is not a Real input or a continuous state")
        );
    }
}

#[test]
fn non_finite_states_time_and_seeds_are_refused_and_the_state_kept() {
    let lib = lib();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let inst = in_state(&lib, St::ContinuousTimeMode);
        let f = *inst.fns();
        let c = inst.c;
        // SAFETY (this test): a live instance and valid pointers of the stated lengths.
        assert_eq!(unsafe { (f.fmi2SetContinuousStates)(c, &bad, 1) }, 3);
        assert!(
            inst.last_message().contains("not finite"),
            "{}",
            inst.last_message()
        );
        let mut x = 0.0;
        assert_eq!(unsafe { (f.fmi2GetContinuousStates)(c, &mut x, 1) }, 0);
        assert_eq!(x, 1.0, "the start value is kept");

        let inst = in_state(&lib, St::ContinuousTimeMode);
        let c = inst.c;
        assert_eq!(unsafe { (f.fmi2SetTime)(c, bad) }, 3);
        assert!(inst.last_message().contains("fmi2SetTime: time = "));

        let inst = in_state(&lib, St::ContinuousTimeMode);
        assert_eq!(one_derivative(&inst, vr("der(x)"), vr("x"), bad), 3);
        assert!(inst.last_message().contains("dvKnown[0]"));
    }
    // Wrong lengths and NULL arrays.
    let inst = in_state(&lib, St::ContinuousTimeMode);
    let f = *inst.fns();
    let mut two = [0.0; 2];
    // SAFETY: a live instance; the FMU must refuse the lengths before reading.
    assert_eq!(
        unsafe { (f.fmi2GetDerivatives)(inst.c, two.as_mut_ptr(), 2) },
        3
    );
    assert!(inst.last_message().contains("but this model has 1"));
    let inst = in_state(&lib, St::ContinuousTimeMode);
    // SAFETY: a live instance; NULL with a length is refused.
    assert_eq!(unsafe { (f.fmi2GetDerivatives)(inst.c, null_mut(), 1) }, 3);
    assert!(inst.last_message().contains("NULL"));
}

#[test]
fn fmu_states_do_not_cross_interfaces() {
    let lib = lib();
    let cs = Instance::new(&lib, "cs", &guid(), false).unwrap();
    cs.init(None, &[], &[]).unwrap();
    let s = cs.get_state().unwrap();
    let bytes = cs.serialize(s).unwrap();
    let me = in_state(&lib, St::EventMode);
    let e = me.deserialize(&bytes).unwrap_err();
    assert!(e.contains("another interface"), "{e}");
    // Within Model Exchange a state round-trips, mode included.
    let me = in_state(&lib, St::ContinuousTimeMode);
    let mut s = me.get_state().unwrap();
    let bytes = me.serialize(s).unwrap();
    let mut d = me.deserialize(&bytes).unwrap();
    me.set_state(d).unwrap();
    // SAFETY: a live instance.
    assert_eq!(unsafe { (me.fns().fmi2EnterEventMode)(me.c) }, 0);
    me.free_state(&mut s).unwrap();
    me.free_state(&mut d).unwrap();
}
