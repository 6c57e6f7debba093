//! `IntegralSMC.fmu`'s binary: the FMI 2.0 Co-Simulation C ABI of
//! `fmi2-export`, instantiated for [`fmu_controller::Controller`].

fmi2_export::export_fmu!(fmu_controller::Controller);
