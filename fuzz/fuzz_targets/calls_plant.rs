//! A call program (bytes decoded into FMI calls) on the C ABI of this
//! model, checked against the shadow state machine (see fmu_fuzz::calls).
#![no_main]

fmi_layer::export_fmu!(fmu_plant::Plant);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmu_fuzz::calls::<fmu_plant::Plant>(&fmi_host::in_process_fns!(), data);
});
