//! No heap allocation in fmi2SetReal, fmi2DoStep, fmi2GetReal, fmi2GetInteger and
//! fmi2GetDirectionalDerivative of the
//! plant after initialization. The C ABI is compiled into this test
//! binary, under its counting global allocator, by the same
//! `export_fmu!` line as the HydraulicServo cdylib.
#![allow(non_snake_case)]

mod common;

use common::{allocations_in_steps, assert_counter_sees_allocations, callbacks};
use fmi_layer::types::fmi2OK;

fmi_layer::export_fmu!(fmu_plant::Plant);
use __fmi2_functions::*;

fn vr(name: &str) -> u32 {
    fmu_plant::INFO.vr(name).expect(name)
}

#[test]
fn set_step_get_do_not_allocate_after_initialization() {
    assert_counter_sees_allocations();
    let cb = callbacks();
    let c = co_simulation_in_initialization!(c"plant", &fmu_plant::INFO, &cb);
    let ok = fmi2OK as i32;
    // SAFETY (all calls below): a live instance; arrays of the stated length.
    unsafe {
        let params = [vr("kl"), vr("d")];
        assert_eq!(
            fmi2SetReal(c, params.as_ptr(), 2, [150000.0, 0.1].as_ptr()) as i32,
            ok
        );
        assert_eq!(fmi2ExitInitializationMode(c) as i32, ok);
    }

    let vu = vr("u");
    let inputs = [vr("u"), vr("d"), vr("F_load")];
    let outputs = ["y", "v", "P1", "P2", "Q1", "Q2", "F_hyd"].map(vr);
    let counters = ["n_steps", "n_rhs"].map(vr);
    let mut y = [0.0; 7];
    let mut dy = [0.0; 7];
    let mut n_steps = [0; 2];
    let run = |k: usize, t: f64, h: f64, u: f64| {
        // SAFETY: as above.
        unsafe {
            assert_eq!(fmi2SetReal(c, &vu, 1, &u) as i32, ok);
            if k % 7 == 0 {
                // All three inputs in one call (d and F_load unchanged).
                let x = [u, 0.1, 0.0];
                assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 3, x.as_ptr()) as i32, ok);
            }
            assert_eq!(fmi2DoStep(c, t, h, 1) as i32, ok);
            if k % 50 == 0 {
                // A column of the outputs' Jacobian by the inputs.
                let seed = [1.0];
                let col = &inputs[k / 50 % 3..][..1];
                assert_eq!(
                    fmi2GetDirectionalDerivative(
                        c,
                        outputs.as_ptr(),
                        7,
                        col.as_ptr(),
                        1,
                        seed.as_ptr(),
                        dy.as_mut_ptr()
                    ) as i32,
                    ok
                );
            }
            assert_eq!(
                fmi2GetReal(c, outputs.as_ptr(), 7, y.as_mut_ptr()) as i32,
                ok
            );
            assert_eq!(
                fmi2GetInteger(c, counters.as_ptr(), 2, n_steps.as_mut_ptr()) as i32,
                ok
            );
        }
    };
    let n = allocations_in_steps(run);
    assert_eq!(
        n, 0,
        "{n} heap allocations in 20500 x (SetReal, DoStep, GetReal, GetInteger) and 410 x \
         GetDirectionalDerivative after initialization"
    );
    assert!(n_steps[0] > 20_500, "n_steps = {}", n_steps[0]);
    // SAFETY: a live instance, freed once.
    unsafe {
        assert_eq!(fmi2Terminate(c) as i32, ok);
        fmi2FreeInstance(c);
    }
}
