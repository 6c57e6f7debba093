//! fmi2DeSerializeFMUstate of arbitrary bytes, then fmi2SetFMUstate, steps
//! and every getter, on the C ABI of this model (see fmu_fuzz::state).
#![no_main]

fmi_layer::export_fmu!(fmu_controller::Controller);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmu_fuzz::state::<fmu_controller::Controller>(&fmi_host::in_process_fns!(), data);
});
