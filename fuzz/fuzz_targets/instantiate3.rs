//! fmi3Instantiate* with arbitrary strings and flags (see
//! fmu_fuzz::fmi3::instantiate3), on the plant's C ABI (the arguments are
//! read by the generic layer).
#![no_main]

fmi_layer::export_fmu!(fmu_plant::Plant);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmu_fuzz::fmi3::instantiate3::<fmu_plant::Plant>(&fmi_host::in_process_fns3!(), data);
});
