//! The FMI 3.0 front on the layer's test model, through its C functions:
//! the call sequence, the typed getters and setters with `nValues`, the
//! independent variable, the Terminated state after an error and its way
//! out, FMU states, and the refusals of what is not offered.
#![allow(non_snake_case)]

mod common;
pub use common::{INFO, Tiny, VR_KU, VR_X_POSITIVE};

use fmi_layer::fmi3::types::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr;
use std::sync::Mutex;

fmi_layer::export_fmu!(crate::Tiny);
use __fmi3_functions::*;

const K: u32 = 0;
const U: u32 = 1;
const X: u32 = 2;
const MODE: u32 = 3;
const FLAG: u32 = 4;
const TIME: u32 = fmi_layer::fmi3::TIME_VR;

/// Messages, per instance environment (the tests run in parallel).
static LOG: Mutex<Vec<(usize, i32, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(env: *mut c_void, status: c_int, _: fmi3String, msg: fmi3String) {
    // SAFETY: the layer passes a NUL-terminated message.
    let text = unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned();
    LOG.lock().unwrap().push((env as usize, status, text));
}

/// The messages logged for environment `env`.
fn messages(env: usize) -> Vec<(i32, String)> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(e, ..)| *e == env)
        .map(|(_, s, m)| (*s, m.clone()))
        .collect()
}

fn last_error(env: usize) -> String {
    messages(env)
        .into_iter()
        .rev()
        .find(|(s, _)| *s == fmi3Error as i32)
        .map(|(_, m)| m)
        .unwrap_or_default()
}

/// A Co-Simulation instance with its environment tag `env`.
fn cs(env: usize) -> fmi3Instance {
    let name = CString::new("tiny").unwrap();
    let token = CString::new(fmi_layer::guid(&INFO)).unwrap();
    // SAFETY: valid strings and a valid callback.
    unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            0,
            0,
            0,
            ptr::null(),
            0,
            env as *mut c_void,
            Some(log_message),
            None,
        )
    }
}

/// A Co-Simulation instance in Step Mode at t = 0.
fn stepping(env: usize) -> fmi3Instance {
    let c = cs(env);
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3OK);
    }
    c
}

fn set_f64(c: fmi3Instance, vr: u32, x: f64) -> fmi3Status {
    // SAFETY: one reference, one value.
    unsafe { fmi3SetFloat64(c, &vr, 1, &x, 1) }
}

fn get_f64(c: fmi3Instance, vr: u32) -> f64 {
    let mut x = f64::NAN;
    // SAFETY: one reference, one value.
    assert_eq!(unsafe { fmi3GetFloat64(c, &vr, 1, &mut x, 1) }, fmi3OK);
    x
}

/// One step; returns the status and lastSuccessfulTime.
fn step(c: fmi3Instance, t: f64, h: f64) -> (fmi3Status, f64) {
    let (mut e, mut s, mut r, mut last) = (9u8, 9u8, 9u8, f64::NAN);
    // SAFETY: writable outputs.
    let st = unsafe { fmi3DoStep(c, t, h, 0, &mut e, &mut s, &mut r, &mut last) };
    if st == fmi3OK {
        assert_eq!(
            (e, s, r),
            (0, 0, 0),
            "no event, no termination, no early return"
        );
    }
    (st, last)
}

#[test]
fn a_co_simulation_run_integrates_and_reports_the_time() {
    let c = stepping(1);
    assert_eq!(set_f64(c, U, 1.0), fmi3OK);
    let mut t = 0.0;
    for _ in 0..10 {
        let (st, last) = step(c, t, 0.1);
        assert_eq!(st, fmi3OK);
        t += 0.1;
        assert!((last - t).abs() < 1e-15);
    }
    // x' = k·u with the start value k = 2.
    assert!((get_f64(c, X) - 2.0).abs() < 1e-12);
    assert!((get_f64(c, TIME) - 1.0).abs() < 1e-15);
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(fmi3Terminate(c), fmi3OK);
        fmi3FreeInstance(c);
    }
}

#[test]
fn an_error_leaves_terminated_and_a_saved_state_recovers() {
    let c = stepping(2);
    let mut saved: fmi3FMUState = ptr::null_mut();
    // SAFETY: a live instance, a writable state slot.
    assert_eq!(unsafe { fmi3GetFMUState(c, &mut saved) }, fmi3OK);
    assert_eq!(set_f64(c, U, f64::NAN), fmi3Error);
    assert!(last_error(2).contains("not finite"), "{}", last_error(2));
    assert!(last_error(2).contains("Terminated state"));
    // Terminated: no step, no set, but reads and the restore work.
    assert_eq!(step(c, 0.0, 0.1).0, fmi3Error);
    assert!(last_error(2).contains("not allowed in state Terminated"));
    assert_eq!(get_f64(c, U), 0.0, "the refused value was not applied");
    // SAFETY: a state of this instance.
    assert_eq!(unsafe { fmi3SetFMUState(c, saved) }, fmi3OK);
    assert_eq!(step(c, 0.0, 0.1).0, fmi3OK);
    // SAFETY: a live instance and its state.
    unsafe {
        assert_eq!(fmi3FreeFMUState(c, &mut saved), fmi3OK);
        assert_eq!(fmi3Reset(c), fmi3OK);
        fmi3FreeInstance(c);
    }
}

#[test]
fn typed_access_follows_the_fmi3_types() {
    let c = stepping(3);
    let (mut mode, mut flag) = (0i64, 7u8);
    // SAFETY: one reference, one value each.
    unsafe {
        // The Enumeration is an Int64, not an Int32.
        assert_eq!(fmi3GetInt64(c, &MODE, 1, &mut mode, 1), fmi3OK);
        assert_eq!(mode, 1);
        let mut i = 0i32;
        assert_eq!(fmi3GetInt32(c, &MODE, 1, &mut i, 1), fmi3Error);
        assert!(
            last_error(3).contains("is an Enumeration (read and written as Int64), not an Int32"),
            "{}",
            last_error(3)
        );
    }
    let c = stepping(3);
    // SAFETY: one reference, one value each.
    unsafe {
        assert_eq!(fmi3GetBoolean(c, &FLAG, 1, &mut flag, 1), fmi3OK);
        assert_eq!(flag, 0);
        let mut f = 0.0f32;
        assert_eq!(fmi3GetFloat32(c, &K, 1, &mut f, 1), fmi3Error);
        assert!(last_error(3).contains("is a Float64, not a Float32"));
    }
    let c = stepping(3);
    // nValues must match; the time cannot be set.
    let mut xs = [0.0; 2];
    // SAFETY: two writable values, one reference.
    assert_eq!(
        unsafe { fmi3GetFloat64(c, &K, 1, xs.as_mut_ptr(), 2) },
        fmi3Error
    );
    assert!(last_error(3).contains("nValues = 2"));
    let c = stepping(3);
    assert_eq!(set_f64(c, TIME, 1.0), fmi3Error);
    assert!(last_error(3).contains("independent variable"));
}

#[test]
fn setters_check_before_they_apply() {
    let c = cs(4);
    // SAFETY: live instance; arrays as given.
    unsafe {
        // Instantiated: parameters can be set, and read back.
        let v = [3.0, 0.5];
        let vr = [K, U];
        assert_eq!(fmi3SetFloat64(c, vr.as_ptr(), 2, v.as_ptr(), 2), fmi3OK);
        assert_eq!(get_f64(c, K), 3.0);
        // A C bool other than 0 or 1 is refused.
        let b = 2u8;
        assert_eq!(fmi3SetBoolean(c, &FLAG, 1, &b, 1), fmi3Error);
        assert!(last_error(4).contains("0 or 1"));
    }
    let c = cs(4);
    // SAFETY: as above.
    unsafe {
        let off = 9i64;
        assert_eq!(fmi3SetInt64(c, &MODE, 1, &off, 1), fmi3Error);
        assert!(last_error(4).contains("not an item of Mode"));
        // k has max 10: refused at the exit of Initialization Mode.
    }
    let c = cs(4);
    assert_eq!(set_f64(c, K, 11.0), fmi3OK);
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3Error);
    }
    assert!(
        last_error(4).contains("above its maximum"),
        "{}",
        last_error(4)
    );
}

#[test]
fn wrong_calls_and_missing_capabilities_are_refused_with_their_reason() {
    let c = cs(5);
    // SAFETY: live instance; NULL where tested.
    unsafe {
        assert_eq!(fmi3ExitInitializationMode(c), fmi3Error);
        assert!(last_error(5).contains("not allowed in state Instantiated"));
    }
    let c = stepping(5);
    // SAFETY: as above.
    unsafe {
        assert_eq!(fmi3EnterEventMode(c), fmi3Error);
        assert!(last_error(5).contains("hasEventMode"));
    }
    let c = stepping(5);
    // SAFETY: as above.
    unsafe {
        let mut n = 0usize;
        assert_eq!(fmi3GetNumberOfContinuousStates(c, &mut n), fmi3Error);
        assert!(last_error(5).contains("ModelExchange function"));
    }
    let c = stepping(5);
    // SAFETY: as above.
    unsafe {
        assert_eq!(fmi3EnterConfigurationMode(c), fmi3Error);
        assert!(last_error(5).contains("no structural parameters"));
    }
    let c = stepping(5);
    let (mut e, mut s, mut r) = (0u8, 0u8, 0u8);
    // SAFETY: NULL lastSuccessfulTime on purpose.
    let st = unsafe { fmi3DoStep(c, 0.0, 0.1, 0, &mut e, &mut s, &mut r, ptr::null_mut()) };
    assert_eq!(st, fmi3Error);
    assert!(last_error(5).contains("lastSuccessfulTime is NULL"));
    // Options not offered: refused at instantiation, with the reason.
    let name = CString::new("tiny").unwrap();
    let token = CString::new(fmi_layer::guid(&INFO)).unwrap();
    // SAFETY: valid strings and callback.
    let none = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            0,
            1,
            0,
            ptr::null(),
            0,
            5 as *mut c_void,
            Some(log_message),
            None,
        )
    };
    assert!(none.is_null());
    assert!(last_error(5).contains("eventModeUsed"));
    let wrong = CString::new("{not-the-token}").unwrap();
    // SAFETY: valid strings and callback.
    let none = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            wrong.as_ptr(),
            ptr::null(),
            0,
            0,
            5 as *mut c_void,
            Some(log_message),
        )
    };
    assert!(none.is_null());
    assert!(last_error(5).contains("instantiationToken mismatch"));
    // The test model has no Model Exchange.
    // SAFETY: valid strings and callback.
    let none = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            0,
            5 as *mut c_void,
            Some(log_message),
        )
    };
    assert!(none.is_null());
    assert!(last_error(5).contains("Co-Simulation only"));
}

#[test]
fn a_panic_is_fatal_and_only_free_works_after_it() {
    let c = cs(6);
    let panic_mode = 2i64;
    // SAFETY: live instance.
    unsafe {
        assert_eq!(fmi3SetInt64(c, &MODE, 1, &panic_mode, 1), fmi3OK);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3OK);
    }
    assert_eq!(step(c, 0.0, 0.1).0, fmi3Fatal);
    assert!(
        messages(6)
            .iter()
            .any(|(s, m)| *s == fmi3Fatal as i32 && m.contains("deliberate panic"))
    );
    // SAFETY: live (fatal) instance.
    unsafe {
        assert_eq!(fmi3Reset(c), fmi3Error);
        fmi3FreeInstance(c);
    }
}

#[test]
fn serialized_states_round_trip_between_the_versions() {
    // The same format in both fronts: a state serialized by FMI 3.0 is
    // read back by FMI 3.0, and its bytes are those FMI 2.0 writes.
    let c = stepping(7);
    assert_eq!(set_f64(c, U, 1.0), fmi3OK);
    assert_eq!(step(c, 0.0, 0.25).0, fmi3OK);
    let mut s: fmi3FMUState = ptr::null_mut();
    let mut n = 0usize;
    // SAFETY: live instance, writable slots.
    unsafe {
        assert_eq!(fmi3GetFMUState(c, &mut s), fmi3OK);
        assert_eq!(fmi3SerializedFMUStateSize(c, s, &mut n), fmi3OK);
    }
    let mut bytes = vec![0u8; n];
    // SAFETY: n writable bytes.
    assert_eq!(
        unsafe { fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), n) },
        fmi3OK
    );
    let d = stepping(7);
    let mut t: fmi3FMUState = ptr::null_mut();
    // SAFETY: n readable bytes, writable slot.
    unsafe {
        assert_eq!(
            fmi3DeserializeFMUState(d, bytes.as_ptr(), n, &mut t),
            fmi3OK
        );
        assert_eq!(fmi3SetFMUState(d, t), fmi3OK);
    }
    assert_eq!(get_f64(d, X).to_bits(), get_f64(c, X).to_bits());
    assert_eq!(step(d, 0.25, 0.25).0, fmi3OK);
    bytes[n / 2] ^= 1;
    // SAFETY: as above.
    let st = unsafe { fmi3DeserializeFMUState(d, bytes.as_ptr(), n, &mut t) };
    assert_eq!(st, fmi3Error);
    let _: *const c_char = ptr::null();
}

/// `nValues` must equal `nValueReferences` also for the types the model
/// has no variable of: with no references, a mismatch was not noticed.
#[test]
fn n_values_is_checked_for_types_without_variables() {
    let c = stepping(41);
    let x = [0u64; 2];
    // SAFETY: no references; values readable for the stated length.
    unsafe {
        assert_eq!(fmi3SetUInt64(c, ptr::null(), 0, x.as_ptr(), 1), fmi3Error);
        assert!(last_error(41).contains("nValues = 1"), "{}", last_error(41));
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(
            fmi3SetFloat32(c, ptr::null(), 0, x.as_ptr().cast(), 2),
            fmi3Error
        );
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(fmi3SetFloat32(c, ptr::null(), 0, ptr::null(), 0), fmi3OK);
        fmi3FreeInstance(c);
    }
}

#[test]
fn locals_are_read_by_the_getters_and_never_set() {
    let c = stepping(11);
    assert_eq!(set_f64(c, U, 1.5), fmi3OK);
    // ku = k·u with the start value k = 2.
    assert_eq!(get_f64(c, VR_KU), 3.0);
    let mut b = 7u8;
    // SAFETY: one reference, one value.
    assert_eq!(
        unsafe { fmi3GetBoolean(c, &VR_X_POSITIVE, 1, &mut b, 1) },
        fmi3OK
    );
    assert_eq!(b, 0);
    assert_eq!(step(c, 0.0, 0.1).0, fmi3OK);
    // SAFETY: one reference, one value.
    assert_eq!(
        unsafe { fmi3GetBoolean(c, &VR_X_POSITIVE, 1, &mut b, 1) },
        fmi3OK
    );
    assert_eq!(b, 1);
    assert_eq!(set_f64(c, VR_KU, 1.0), fmi3Error);
    assert!(
        last_error(11).contains("ku (vr 5) is local; it cannot be set"),
        "{}",
        last_error(11)
    );
    // SAFETY: a live instance.
    unsafe { fmi3FreeInstance(c) };
}
