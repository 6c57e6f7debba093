//! fmi2Instantiate with arbitrary strings (see fmu_fuzz::instantiate), on
//! the plant's C ABI (the strings are read by the generic layer).
#![no_main]

fmi_layer::export_fmu!(fmu_plant::Plant);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmu_fuzz::instantiate::<fmu_plant::Plant>(&fmi_host::in_process_fns!(), data);
});
