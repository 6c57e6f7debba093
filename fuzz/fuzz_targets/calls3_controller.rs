//! An FMI 3.0 call program (bytes decoded into fmi3* calls) on the C ABI
//! of this model, checked against the shadow of FMI 3.0's state machine
//! (see fmu_fuzz::fmi3::calls3).
#![no_main]

fmi_layer::export_fmu!(fmu_controller::Controller);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmu_fuzz::fmi3::calls3::<fmu_controller::Controller>(&fmi_host::in_process_fns3!(), data);
});
