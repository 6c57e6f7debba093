//! `Dahlquist.fmu`'s binary.

fmi2_export::export_fmu!(fmu_dahlquist::Dahlquist);
