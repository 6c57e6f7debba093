//! A call program (bytes decoded into FMI calls) on the C ABI of this
//! model, checked against the shadow state machine (see fmu_fuzz::calls).
#![no_main]

fmi_layer::export_fmu!(fmu_dahlquist::Dahlquist);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmu_fuzz::calls::<fmu_dahlquist::Dahlquist>(&fmi_host::in_process_fns!(), data);
});
