//! Bad inputs through the FMI 3.0 functions of the shipped binaries, as
//! the FMI 2.0 ones are tested through fmpy: NULL pointers, wrong lengths,
//! non-finite values, wrong value references and types, calls in the wrong
//! state. Each case checks the status (fmi3Error, and Terminated after it,
//! FMI 3.0 section 2.3.1) and that the log names the problem.

mod common;
use common::vr;
use fmi_host::fmi3::{ERROR, Instance3, Library3, OK};
use fmi_host::workspace_binary;
use fmi_layer::Model;
use fmu_plant::Plant;
use std::ptr;
use std::sync::{Arc, OnceLock};

const TIME_VR: u32 = fmi_layer::fmi3::TIME_VR;

fn plant3() -> Arc<Library3> {
    static L: OnceLock<Arc<Library3>> = OnceLock::new();
    L.get_or_init(|| {
        Library3::load(&workspace_binary("libhydraulic_servo.so"))
            .unwrap_or_else(|e| panic!("{e}: run ./build-fmu.sh"))
    })
    .clone()
}

fn token() -> String {
    fmi_layer::guid(Plant::info())
}

/// A plant in Step Mode at t = 0.
fn stepping() -> Instance3 {
    let i = Instance3::co_simulation(&plant3(), "bad", &token(), false).unwrap();
    i.init(None, &[]).unwrap();
    i
}

/// Asserts fmi3Error with a message naming `needle`, then that the
/// instance is in Terminated: fmi3DoStep is refused as not allowed there.
#[track_caller]
fn refused(i: &Instance3, status: i32, needle: &str) {
    assert_eq!(status, ERROR, "{}", i.last_message());
    let m = i.messages_since(0);
    assert!(
        m.iter().any(|(s, _, t)| *s == ERROR && t.contains(needle)),
        "no error message with '{needle}': {m:?}"
    );
    let n = i.n_messages();
    assert_eq!(i.do_step(0.0, 1e-3).0, ERROR);
    let after = i.messages_since(n);
    assert!(
        after
            .iter()
            .any(|(_, _, t)| t.contains("not allowed in state Terminated")),
        "{after:?}"
    );
}

#[test]
fn null_arrays_and_output_pointers_are_refused_by_name() {
    let u = vr::<Plant>("u");
    let f = plant3().fns;
    let mut x = [0.0];
    let i = stepping();
    // SAFETY: NULL arrays with a nonzero length; the FMU must detect them.
    let st = unsafe { (f.fmi3GetFloat64)(i.c, ptr::null(), 1, x.as_mut_ptr(), 1) };
    refused(&i, st, "valueReferences is NULL");
    let i = stepping();
    // SAFETY: as above.
    let st = unsafe { (f.fmi3SetFloat64)(i.c, &u, 1, ptr::null(), 1) };
    refused(&i, st, "values is NULL");
    let i = stepping();
    let (mut a, mut b) = (0u8, 0u8);
    let mut last = 0.0;
    // SAFETY: a NULL output pointer, detected by the FMU.
    let st = unsafe {
        (f.fmi3DoStep)(
            i.c,
            0.0,
            1e-3,
            0,
            &mut a,
            &mut b,
            ptr::null_mut(),
            &mut last,
        )
    };
    refused(&i, st, "earlyReturn is NULL");
    let i = stepping();
    // SAFETY: a NULL out pointer for the state.
    let st = unsafe { (f.fmi3GetFMUState)(i.c, ptr::null_mut()) };
    refused(&i, st, "NULL");
    // A NULL instance: fmi3Error, and fmi3FreeInstance(NULL) is ignored.
    // SAFETY: NULL is detected.
    assert_eq!(unsafe { (f.fmi3Terminate)(ptr::null_mut()) }, ERROR);
    // SAFETY: as above.
    unsafe { (f.fmi3FreeInstance)(ptr::null_mut()) };
}

#[test]
fn n_values_that_disagree_with_the_references_are_refused() {
    let y = vr::<Plant>("y");
    let f = plant3().fns;
    let i = stepping();
    let mut x = [0.0; 2];
    // SAFETY: arrays of at least the stated lengths.
    let st = unsafe { (f.fmi3GetFloat64)(i.c, &y, 1, x.as_mut_ptr(), 2) };
    refused(&i, st, "nValues = 2");
    let i = stepping();
    let u = vr::<Plant>("u");
    // SAFETY: as above.
    let st = unsafe { (f.fmi3SetFloat64)(i.c, &u, 1, x.as_ptr(), 0) };
    refused(&i, st, "nValues = 0");
}

#[test]
fn non_finite_values_are_refused_and_the_input_is_kept() {
    let u = vr::<Plant>("u");
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let i = stepping();
        assert_eq!(i.set_f64(&[u], &[0.01]), OK);
        let st = i.set_f64(&[u], &[bad]);
        refused(&i, st, "not finite");
        let mut x = [0.0];
        assert_eq!(i.get_f64(&[u], &mut x), OK, "Get works in Terminated");
        assert_eq!(x[0], 0.01, "the refused value was not applied");
    }
    let i = stepping();
    let (st, _) = i.do_step(0.0, f64::NAN);
    refused(&i, st, "communicationStepSize");
    let i = stepping();
    let (st, _) = i.do_step(0.0, -1e-3);
    refused(&i, st, "communicationStepSize");
    let i = Instance3::co_simulation(&plant3(), "bad", &token(), false).unwrap();
    // SAFETY: a live instance.
    let st = unsafe { (i.fns().fmi3EnterInitializationMode)(i.c, 0, 0.0, f64::NAN, 0, 0.0) };
    assert_eq!(st, ERROR);
    assert!(
        i.last_message().contains("startTime"),
        "{}",
        i.last_message()
    );
}

#[test]
fn wrong_value_references_and_types_are_refused_by_name() {
    let f = plant3().fns;
    let i = stepping();
    let n = Plant::info().variables.len() as u32;
    let mut x = [0.0];
    assert_eq!(i.get_f64(&[n], &mut x), ERROR);
    assert!(
        i.last_message()
            .contains(&format!("unknown value reference {n}"))
    );
    let i = stepping();
    let st = i.set_f64(&[TIME_VR], &[1.0]);
    refused(&i, st, "is time, the independent variable");
    // An Int32 read of a Float64 variable names both types.
    let i = stepping();
    let y = vr::<Plant>("y");
    let mut k = [0i32];
    // SAFETY: arrays of the stated lengths.
    let st = unsafe { (f.fmi3GetInt32)(i.c, &y, 1, k.as_mut_ptr(), 1) };
    refused(&i, st, "is a Float64, not an Int32");
    // The time is a Float64 only.
    let i = stepping();
    // SAFETY: as above.
    let st = unsafe { (f.fmi3GetInt32)(i.c, &TIME_VR, 1, k.as_mut_ptr(), 1) };
    refused(&i, st, "(time) is a Float64");
    // A Boolean byte other than 0 or 1.
    let i = Instance3::co_simulation(&plant3(), "bad", &token(), false).unwrap();
    let b = vr::<Plant>("cavitation");
    // SAFETY: as above.
    let st = unsafe { (f.fmi3SetBoolean)(i.c, &b, 1, &2u8, 1) };
    assert_eq!(st, ERROR);
    assert!(i.last_message().contains("0 or 1"), "{}", i.last_message());
    // An output cannot be set.
    let i = stepping();
    let st = i.set_f64(&[y], &[0.0]);
    refused(&i, st, "cannot be set in state StepMode");
}

#[test]
fn calls_in_the_wrong_state_are_refused_naming_function_and_state() {
    let lib = plant3();
    let f = lib.fns;
    let i = Instance3::co_simulation(&lib, "bad", &token(), false).unwrap();
    let (st, _) = i.do_step(0.0, 1e-3);
    assert_eq!(st, ERROR);
    assert!(
        i.last_message()
            .starts_with("fmi3DoStep: not allowed in state Instantiated"),
        "{}",
        i.last_message()
    );
    // Now Terminated: Reset recovers.
    // SAFETY: a live instance.
    assert_eq!(unsafe { (f.fmi3Reset)(i.c) }, OK);
    i.init(None, &[]).unwrap();
    assert_eq!(i.do_step(0.0, 1e-3).0, OK);
    // A Model Exchange function on a Co-Simulation instance.
    let mut n = 0usize;
    // SAFETY: a live instance and a writable size.
    let st = unsafe { (f.fmi3GetNumberOfContinuousStates)(i.c, &mut n) };
    refused(&i, st, "instantiated as CoSimulation");
    // Event Mode is not offered in Co-Simulation.
    let i = stepping();
    // SAFETY: a live instance.
    let st = unsafe { (f.fmi3EnterEventMode)(i.c) };
    refused(&i, st, "Event Mode");
    // A saved state restores the instance out of Terminated.
    let i = stepping();
    let s = i.get_state().unwrap();
    assert_eq!(i.set_f64(&[vr::<Plant>("u")], &[f64::NAN]), ERROR);
    assert_eq!(i.set_state(s), OK);
    assert_eq!(i.do_step(0.0, 1e-3).0, OK, "{}", i.last_message());
}
