//! `Dahlquist.fmu`'s binary.

fmi_layer::export_fmu!(fmu_dahlquist::Dahlquist);
