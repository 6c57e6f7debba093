//! `IntegralSMC.fmu`'s binary: the FMI 2.0 Co-Simulation C ABI of
//! `fmi-layer`, instantiated for [`fmu_controller::Controller`].

fmi_layer::export_fmu!(fmu_controller::Controller);
