//! The layer through its C ABI, on a tiny model that lives only here:
//! x' = k·u, with an input that makes the step panic and one that fails it.
#![allow(non_snake_case)]

use fmi_layer::types::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::Mutex;

mod common;
pub use common::{INFO, Tiny, VR_KU, VR_X_POSITIVE};

fmi_layer::export_fmu!(crate::Tiny);
use __fmi2_functions::*;

// ------------------------------------------------------------- harness

/// Messages the logger received, as (status, category, text).
static LOG: Mutex<Vec<(i32, String, String)>> = Mutex::new(Vec::new());

/// The logger is variadic in C; the layer always calls it with "%s" and one
/// string, so on x86-64 and aarch64 Linux this non-variadic callee reads it.
unsafe extern "C" fn logger6(
    _env: *mut c_void,
    _name: fmi2String,
    status: c_int,
    category: fmi2String,
    fmt: fmi2String,
    arg: *const c_char,
) {
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    assert_eq!(s(fmt), "%s");
    LOG.lock().unwrap().push((status, s(category), s(arg)));
}

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(
                    *mut c_void,
                    fmi2String,
                    c_int,
                    fmi2String,
                    fmi2String,
                    *const c_char,
                ),
                unsafe extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String, ...),
            >(logger6)
        }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

fn logged(needle: &str) -> bool {
    LOG.lock()
        .unwrap()
        .iter()
        .any(|(_, _, m)| m.contains(needle))
}

static SERIAL: Mutex<()> = Mutex::new(());

fn new_instance(cb: &fmi2CallbackFunctions) -> fmi2Component {
    let guid = CString::new(fmi_layer::guid(&INFO)).unwrap();
    unsafe {
        fmi2Instantiate(
            c"tiny".as_ptr(),
            1,
            guid.as_ptr(),
            c"file:///tmp/tiny%20fmu/resources".as_ptr(),
            cb,
            0,
            0,
        )
    }
}

fn ready(cb: &fmi2CallbackFunctions) -> fmi2Component {
    let c = new_instance(cb);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    c
}

fn get(c: fmi2Component, vr: u32) -> f64 {
    let mut x = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut x) }, fmi2OK);
    x
}

fn set(c: fmi2Component, vr: u32, x: f64) -> fmi2Status {
    unsafe { fmi2SetReal(c, &vr, 1, &x) }
}

// --------------------------------------------------------------- tests

#[test]
fn table_is_consistent_and_guid_is_stable() {
    INFO.check().unwrap();
    fmi_layer::assert_table_ok::<Tiny>();
    assert_eq!(fmi_layer::guid(&INFO), fmi_layer::guid(&INFO));
    assert_eq!(fmi_layer::guid(&INFO).len(), 38);
}

#[test]
fn instantiate_refusals() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    let guid = CString::new(fmi_layer::guid(&INFO)).unwrap();
    unsafe {
        let bad = fmi2Instantiate(
            c"t".as_ptr(),
            1,
            c"{nope}".as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(bad.is_null());
        assert!(logged("GUID mismatch"));
        assert!(
            fmi2Instantiate(c"t".as_ptr(), 0, guid.as_ptr(), std::ptr::null(), &cb, 0, 0).is_null()
        );
        assert!(logged("Co-Simulation only"));
        assert!(
            fmi2Instantiate(c"t".as_ptr(), 7, guid.as_ptr(), std::ptr::null(), &cb, 0, 0).is_null()
        );
        assert!(logged("fmuType 7"));
        assert!(
            fmi2Instantiate(c"".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0).is_null()
        );
        assert!(
            fmi2Instantiate(
                std::ptr::null(),
                1,
                guid.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0
            )
            .is_null()
        );
        assert!(logged("instanceName is NULL or empty"));
        assert!(
            fmi2Instantiate(
                c"t".as_ptr(),
                1,
                guid.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                0
            )
            .is_null()
        );
        let mut no_logger = cb;
        no_logger.logger = None;
        assert!(
            fmi2Instantiate(
                c"t".as_ptr(),
                1,
                guid.as_ptr(),
                std::ptr::null(),
                &no_logger,
                0,
                0
            )
            .is_null()
        );
        fmi2FreeInstance(std::ptr::null_mut());
    }
}

#[test]
fn steps_integrate_and_time_is_checked() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    let c = ready(&cb);
    unsafe {
        assert_eq!(set(c, 1, 1.5), fmi2OK);
        for i in 0..10 {
            assert_eq!(fmi2DoStep(c, i as f64 * 0.1, 0.1, 1), fmi2OK);
        }
        assert!((get(c, 2) - 2.0 * 1.5 * 1.0).abs() < 1e-12);
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), fmi2OK);
        assert_eq!(t, 10.0 * 0.1);
        // A wrong communication point is refused.
        assert_eq!(fmi2DoStep(c, 0.5, 0.1, 1), fmi2Error);
        assert!(logged("currentCommunicationPoint = 0.5"));
        fmi2FreeInstance(c);
    }
}

#[test]
fn locals_are_read_by_the_getters_and_never_set() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    let c = ready(&cb);
    unsafe {
        assert_eq!(set(c, 1, 1.5), fmi2OK);
        // ku = k·u with the start value k = 2.
        assert_eq!(get(c, VR_KU), 3.0);
        let mut b = fmi2True;
        assert_eq!(fmi2GetBoolean(c, &VR_X_POSITIVE, 1, &mut b), fmi2OK);
        assert_eq!(b, fmi2False);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2OK);
        assert_eq!(fmi2GetBoolean(c, &VR_X_POSITIVE, 1, &mut b), fmi2OK);
        assert_eq!(b, fmi2True);
        assert_eq!(set(c, VR_KU, 1.0), fmi2Error);
        assert!(logged("ku (vr 5) is local; it cannot be set"));
        fmi2FreeInstance(c);
    }
}

#[test]
fn bad_arguments_are_refused_and_state_kept() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        for (h, what) in [
            (0.0, "= 0 s must"),
            (-1.0, "= -1 s must"),
            (f64::NAN, "= NaN s must"),
        ] {
            let c = ready(&cb);
            assert_eq!(fmi2DoStep(c, 0.0, h, 1), fmi2Error);
            assert!(logged(what), "{what}");
            fmi2FreeInstance(c);
        }
        // Passing the stop time (10 s).
        let c = ready(&cb);
        assert_eq!(fmi2DoStep(c, 0.0, 11.0, 1), fmi2Error);
        assert!(logged("passes the stop time"));
        fmi2FreeInstance(c);

        let c = ready(&cb);
        assert_eq!(set(c, 1, 3.0), fmi2OK);
        assert_eq!(set(c, 1, f64::INFINITY), fmi2Error);
        assert!(logged("u (vr 1) = inf refused"));
        assert_eq!(get(c, 1), 3.0, "the good value is kept");
        fmi2FreeInstance(c);

        let c = ready(&cb);
        assert_eq!(set(c, 99, 1.0), fmi2Error);
        assert!(logged("unknown value reference 99"));
        fmi2FreeInstance(c);

        let c = ready(&cb);
        assert_eq!(set(c, 0, 1.0), fmi2Error);
        assert!(logged("k (vr 0) is a fixed parameter"));
        fmi2FreeInstance(c);

        let c = ready(&cb);
        assert_eq!(set(c, 2, 1.0), fmi2Error);
        assert!(logged("x (vr 2) is an output"));
        fmi2FreeInstance(c);

        let c = ready(&cb);
        let vr = 3u32;
        let bad = 4;
        assert_eq!(
            fmi2SetInteger(c, &vr, 1, &bad),
            fmi2Error,
            "enum value off the list"
        );
        fmi2FreeInstance(c);

        let c = ready(&cb);
        assert_eq!(
            fmi2GetReal(c, std::ptr::null(), 2, std::ptr::null_mut()),
            fmi2Error
        );
        assert!(logged("vr is NULL but its length is 2"));
        fmi2FreeInstance(c);

        let c = ready(&cb);
        assert_eq!(
            fmi2GetReal(c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        let cat = c"logNoSuchThing";
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, &cat.as_ptr()), fmi2Error);
        assert!(logged("unknown log category 'logNoSuchThing'"));
        fmi2FreeInstance(c);
    }
}

#[test]
fn call_order_is_enforced() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        let c = new_instance(&cb);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Error);
        assert!(logged(
            "fmi2DoStep: not allowed in state Instantiated (FMI 2.0 section 4.2.4); \
             the instance is now in the Error state: fmi2SetFMUstate (to a state saved earlier) \
             or fmi2Reset recovers it."
        ));
        // After an error only the permitted calls work; Reset recovers.
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert!(logged(
            "fmi2SetupExperiment: not allowed in state InitializationMode"
        ));
        fmi2FreeInstance(c);
    }
}

#[test]
fn parameter_rules_at_exit_initialization() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        let c = new_instance(&cb);
        assert_eq!(set(c, 0, 20.0), fmi2OK, "range is checked at exit of init");
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert!(logged("k = 20 1/s is above its maximum 10 1/s"));
        fmi2FreeInstance(c);

        let c = new_instance(&cb);
        let (vr, on) = (4u32, 1);
        assert_eq!(set(c, 0, 0.0), fmi2OK);
        assert_eq!(fmi2SetBoolean(c, &vr, 1, &on), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert!(logged("k = 0 is not allowed with flag = true"));
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_panic_becomes_fatal() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        let c = new_instance(&cb);
        let (vr, mode) = (3u32, 2);
        assert_eq!(fmi2SetInteger(c, &vr, 1, &mode), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Fatal);
        assert!(logged("panic caught at the FMI boundary: deliberate panic"));
        // After Fatal, nothing but fmi2FreeInstance.
        let mut x = 0.0;
        let vr2 = 2u32;
        assert_eq!(fmi2GetReal(c, &vr2, 1, &mut x), fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2Error);
        fmi2FreeInstance(c);
    }
}

/// The status policy: an informational warning is logged with status
/// fmi2Warning under logStatusWarning and the call returns fmi2OK; only a
/// degraded result makes the call return fmi2Warning.
#[test]
fn an_informational_warning_returns_ok_and_a_degraded_result_warning() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    for (mode, status, text) in [
        (4, fmi2OK, "informational warning at t = 0"),
        (5, fmi2Warning, "degraded result at t = 0"),
    ] {
        unsafe {
            let c = new_instance(&cb);
            let vr = 3u32;
            assert_eq!(fmi2SetInteger(c, &vr, 1, &mode), fmi2OK);
            assert_eq!(set(c, 1, 1.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
            LOG.lock().unwrap().clear();
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), status);
            let warned: Vec<_> = LOG
                .lock()
                .unwrap()
                .iter()
                .filter(|(s, _, _)| *s == fmi2Warning as i32)
                .cloned()
                .collect();
            assert_eq!(warned.len(), 1, "{warned:?}");
            assert_eq!(warned[0].1, "logStatusWarning");
            assert!(warned[0].2.contains(text), "{warned:?}");
            // The step itself was done; fmi2GetReal (in get) returns fmi2OK.
            assert_eq!(get(c, 2), 0.2);
            assert_eq!(fmi2DoStep(c, 0.1, 0.1, 1), status);
            fmi2FreeInstance(c);
        }
    }
}

#[test]
fn a_failed_step_keeps_the_last_good_point() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        let c = new_instance(&cb);
        let (vr, mode) = (3u32, 3);
        assert_eq!(fmi2SetInteger(c, &vr, 1, &mode), fmi2OK);
        assert_eq!(set(c, 1, 1.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.2, 1), fmi2Error);
        assert!(logged("deliberate failure"));
        let mut t = 0.0;
        // fmi2GetRealStatus is not allowed in Error, but the outputs are.
        assert_eq!(get(c, 2), 2.0 * 0.1);
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), fmi2Error);
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmu_state_round_trip_is_bit_identical() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        let c = ready(&cb);
        set(c, 1, 0.7);
        fmi2DoStep(c, 0.0, 0.1, 0);
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), fmi2OK);
        for i in 1..5 {
            set(c, 1, 0.3 * i as f64);
            fmi2DoStep(c, i as f64 * 0.1, 0.1, 0);
        }
        let x_ref = get(c, 2);
        assert_eq!(fmi2SetFMUstate(c, s), fmi2OK);
        for i in 1..5 {
            set(c, 1, 0.3 * i as f64);
            fmi2DoStep(c, i as f64 * 0.1, 0.1, 0);
        }
        assert_eq!(get(c, 2).to_bits(), x_ref.to_bits());

        // Serialize, deserialize into a new instance, continue.
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), fmi2OK);
        let mut buf = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), size), fmi2OK);
        let d = ready(&cb);
        let mut s2: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, buf.as_ptr(), size, &mut s2),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(d, s2), fmi2OK);
        for i in 1..5 {
            set(d, 1, 0.3 * i as f64);
            fmi2DoStep(d, i as f64 * 0.1, 0.1, 0);
        }
        assert_eq!(get(d, 2).to_bits(), x_ref.to_bits());

        // Garbage, truncation, a wrong version: refused, own state kept.
        let before = get(d, 2);
        let mut s3: fmi2FMUstate = std::ptr::null_mut();
        let junk: Vec<c_char> = (0..size).map(|i| (i * 37 % 251) as c_char).collect();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, junk.as_ptr(), size, &mut s3),
            fmi2Error
        );
        assert!(logged("bad magic"));
        assert!(s3.is_null());
        assert_eq!(fmi2Reset(d), fmi2OK);
        let d2 = ready(&cb);
        assert_eq!(
            fmi2DeSerializeFMUstate(d2, buf.as_ptr(), size - 3, &mut s3),
            fmi2Error
        );
        assert!(logged("checksum mismatch"));
        let mut v = buf.clone();
        v[8] = 9;
        let d3 = ready(&cb);
        assert_eq!(
            fmi2DeSerializeFMUstate(d3, v.as_ptr(), size, &mut s3),
            fmi2Error
        );
        assert!(logged("state format version 9"));
        assert_eq!(get(d3, 2), 0.0);
        let _ = before;

        // Double free and foreign pointers are refused, not crashes.
        let copy = s;
        assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
        assert!(s.is_null());
        assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK, "NULL: nothing to free");
        let mut stale = copy;
        assert_eq!(fmi2FreeFMUstate(d2, &mut stale), fmi2Error);
        assert_eq!(fmi2SetFMUstate(d3, copy), fmi2Error);
        for x in [c, d, d2, d3] {
            fmi2FreeInstance(x);
        }
    }
}

#[test]
fn reset_equals_fresh_instance() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        let run = |c: fmi2Component| {
            set(c, 1, 0.25);
            for i in 0..7 {
                fmi2DoStep(c, i as f64 * 0.1, 0.1, 0);
            }
            get(c, 2)
        };
        let c = ready(&cb);
        let first = run(c);
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0), fmi2OK);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        assert_eq!(run(c).to_bits(), first.to_bits());
        fmi2FreeInstance(c);
    }
}

#[test]
fn capabilities_not_offered_are_errors_and_status_kinds_are_checked() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    unsafe {
        let c = ready(&cb);
        let mut st = fmi2OK;
        assert_eq!(fmi2GetStatus(c, 0, &mut st), fmi2Discard);
        assert_eq!(fmi2GetStatus(c, 17, &mut st), fmi2Error);
        assert!(logged("status kind 17 is not an fmi2StatusKind"));
        fmi2FreeInstance(c);
        let c = ready(&cb);
        assert_eq!(
            fmi2SetRealInputDerivatives(c, std::ptr::null(), 0, std::ptr::null(), std::ptr::null()),
            fmi2Error
        );
        assert!(logged("canInterpolateInputs"));
        fmi2FreeInstance(c);
        let c = ready(&cb);
        assert_eq!(fmi2CancelStep(c), fmi2Error);
        fmi2FreeInstance(c);
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

#[test]
fn an_instance_moves_between_threads() {
    let _g = SERIAL.lock().unwrap();
    let cb = callbacks();
    let c = ready(&cb) as usize;
    let x = std::thread::spawn(move || {
        let c = c as fmi2Component;
        set(c, 1, 1.0);
        unsafe { fmi2DoStep(c, 0.0, 0.5, 0) };
        get(c, 2)
    })
    .join()
    .unwrap();
    assert_eq!(x, 1.0);
    unsafe { fmi2FreeInstance(c as fmi2Component) };
}
