//! No heap allocation in the FMI 3.0 hot paths of the plant after
//! initialization: a Co-Simulation loop of fmi3SetFloat64, fmi3DoStep,
//! fmi3GetFloat64 and fmi3GetInt32, and Model Exchange's
//! fmi3SetTime, fmi3SetContinuousStates and fmi3GetContinuousStateDerivatives.
//! The C ABI is compiled into this test binary, under its counting global
//! allocator, by the same `export_fmu!` line as the HydraulicServo cdylib.
#![allow(non_snake_case)]

mod common;

use common::{allocations_in_steps, allocs, assert_counter_sees_allocations};
use std::ffi::{CString, c_char, c_int, c_void};
use std::ptr;

fmi_layer::export_fmu!(fmu_plant::Plant);
use __fmi3_functions::*;

const OK: fmi_layer::Status = fmi_layer::Status::OK;

unsafe extern "C" fn quiet(_: *mut c_void, _: c_int, _: *const c_char, _: *const c_char) {}

fn vr(name: &str) -> u32 {
    fmu_plant::INFO.vr(name).expect(name)
}

fn token() -> CString {
    CString::new(fmi_layer::guid(&fmu_plant::INFO)).unwrap()
}

#[test]
fn fmi3_co_simulation_set_step_get_do_not_allocate_after_initialization() {
    assert_counter_sees_allocations();
    let token = token();
    // SAFETY: valid strings and a valid logger.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"plant".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            0,
            0,
            0,
            ptr::null(),
            0,
            ptr::null_mut(),
            Some(quiet),
            None,
        )
    };
    assert!(!c.is_null());
    // SAFETY (all calls below): a live instance; arrays of the stated length.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, 10.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
    }
    let vu = vr("u");
    let outputs = ["y", "v", "P1", "P2", "Q1", "Q2", "F_hyd"].map(vr);
    let counters = ["n_steps", "n_rhs"].map(vr);
    let mut y = [0.0; 7];
    let mut n = [0i32; 2];
    let run = |_: usize, t: f64, h: f64, u: f64| {
        let (mut e, mut s, mut r, mut last) = (0u8, 0u8, 0u8, 0.0);
        // SAFETY: as above.
        unsafe {
            assert_eq!(fmi3SetFloat64(c, &vu, 1, &u, 1), OK);
            assert_eq!(
                fmi3DoStep(c, t, h, 1, &mut e, &mut s, &mut r, &mut last),
                OK
            );
            assert_eq!(
                fmi3GetFloat64(c, outputs.as_ptr(), 7, y.as_mut_ptr(), 7),
                OK
            );
            assert_eq!(fmi3GetInt32(c, counters.as_ptr(), 2, n.as_mut_ptr(), 2), OK);
        }
    };
    let spent = allocations_in_steps(run);
    assert_eq!(
        spent, 0,
        "{spent} heap allocations in 20500 x (fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64, fmi3GetInt32)"
    );
    assert!(n[0] > 20_500, "n_steps = {}", n[0]);
    // SAFETY: a live instance, freed once.
    unsafe {
        assert_eq!(fmi3Terminate(c), OK);
        fmi3FreeInstance(c);
    }
}

#[test]
fn fmi3_model_exchange_states_and_derivatives_do_not_allocate_after_initialization() {
    assert_counter_sees_allocations();
    let token = token();
    // SAFETY: valid strings and a valid logger.
    let c = unsafe {
        fmi3InstantiateModelExchange(
            c"plant".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            0,
            ptr::null_mut(),
            Some(quiet),
        )
    };
    assert!(!c.is_null());
    let nx = fmu_plant::INFO.n_states();
    let mut x = vec![0.0; nx];
    let mut dx = vec![0.0; nx];
    let (mut b, mut next) = ([0u8; 5], 0.0);
    // SAFETY (all calls below): a live instance; arrays of the stated length.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        let [a, b1, b2, b3, b4] = &mut b;
        assert_eq!(
            fmi3UpdateDiscreteStates(c, a, b1, b2, b3, b4, &mut next),
            OK
        );
        assert_eq!(fmi3EnterContinuousTimeMode(c), OK);
        assert_eq!(fmi3GetContinuousStates(c, x.as_mut_ptr(), nx), OK);
    }
    // Explicit Euler on the plant's derivatives, small enough to stay in
    // the stroke at u = 0 (the rod at rest).
    let h = 1e-7;
    let mut step = |k: usize| {
        // SAFETY: as above.
        unsafe {
            assert_eq!(fmi3SetTime(c, k as f64 * h), OK);
            assert_eq!(fmi3SetContinuousStates(c, x.as_ptr(), nx), OK);
            assert_eq!(
                fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), nx),
                OK
            );
        }
        for (xi, di) in x.iter_mut().zip(&dx) {
            *xi += h * di;
        }
    };
    step(0);
    let a0 = allocs();
    for k in 1..20_000 {
        step(k);
    }
    let spent = allocs() - a0;
    assert_eq!(
        spent, 0,
        "{spent} heap allocations in 20000 x (fmi3SetTime, fmi3SetContinuousStates, \
         fmi3GetContinuousStateDerivatives)"
    );
    // SAFETY: a live instance, freed once.
    unsafe { fmi3FreeInstance(c) };
}
