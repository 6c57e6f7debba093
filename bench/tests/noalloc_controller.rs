//! No heap allocation in fmi2SetReal, fmi2DoStep and fmi2GetReal of the
//! controller after initialization. The C ABI is compiled into this
//! test binary, under its counting global allocator, by the same
//! `export_fmu!` line as the IntegralSMC cdylib.
#![allow(non_snake_case)]

mod common;

use common::{allocs, assert_counter_sees_allocations, callbacks};
use fmi_layer::types::fmi2OK;
use fmu_controller::{Discretization, Feedback, Law, Switching};

fmi_layer::export_fmu!(fmu_controller::Controller);
use __fmi2_functions::*;

fn vr(name: &str) -> u32 {
    fmu_controller::INFO.vr(name).expect(name)
}

/// Scenario 5 (sign) and the observer law (sat, observer feedback), with
/// either discretization.
fn run_without_allocation(law: Law, switching: Switching, feedback: Feedback, d: Discretization) {
    assert_counter_sees_allocations();
    let cb = callbacks();
    let c = co_simulation_in_initialization!(c"controller", &fmu_controller::INFO, &cb);
    let ok = fmi2OK as i32;
    // SAFETY (all calls below): a live instance; arrays of the stated length.
    unsafe {
        let reals = [vr("lambda"), vr("u_max"), vr("kl"), vr("y_ref")];
        let x = [90.0, 0.02, 125000.0, 0.2];
        assert_eq!(fmi2SetReal(c, reals.as_ptr(), 4, x.as_ptr()) as i32, ok);
        let ints = [
            vr("law"),
            vr("switching"),
            vr("feedback"),
            vr("discretization"),
        ];
        let e = [law as i32, switching as i32, feedback as i32, d as i32];
        assert_eq!(fmi2SetInteger(c, ints.as_ptr(), 4, e.as_ptr()) as i32, ok);
        assert_eq!(fmi2ExitInitializationMode(c) as i32, ok);
    }
    let inputs = ["y_ref", "y", "v", "P1", "P2"].map(vr);
    let outputs = ["u", "sigma", "y_int", "y_hat", "v_hat", "E_hat"].map(vr);
    let mut out = [0.0; 6];
    let h = 1e-5;
    // A plant-like input: y rising towards y_ref, pressures moving.
    let mut step = |k: usize| {
        let t = k as f64 * h;
        let y = 0.2 * (1.0 - (-t / 0.05).exp());
        let x = [
            0.2,
            y,
            0.2 * (-t / 0.05).exp() / 0.05,
            15e6 + 1e6 * t,
            15e6 - 1e6 * t,
        ];
        // SAFETY: as above.
        unsafe {
            assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 5, x.as_ptr()) as i32, ok);
            assert_eq!(
                fmi2GetReal(c, outputs.as_ptr(), 6, out.as_mut_ptr()) as i32,
                ok
            );
            assert_eq!(fmi2DoStep(c, t, h, 1) as i32, ok);
        }
    };
    step(0);
    let a0 = allocs();
    for k in 1..20_000 {
        step(k);
    }
    let n = allocs() - a0;
    assert_eq!(
        n, 0,
        "{n} heap allocations in 20000 x (SetReal, GetReal, DoStep) after initialization"
    );
    assert!(out[0].abs() <= 0.02);
    // SAFETY: a live instance, freed once.
    unsafe {
        assert_eq!(fmi2Terminate(c) as i32, ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn scenario_5_set_get_step_do_not_allocate() {
    for d in Discretization::ALL {
        run_without_allocation(Law::IsmcRealizable, Switching::Sign, Feedback::FullState, d);
    }
}

#[test]
fn observer_law_set_get_step_do_not_allocate() {
    for d in Discretization::ALL {
        run_without_allocation(Law::IsmcRealizable, Switching::Sat, Feedback::Observer, d);
    }
}
