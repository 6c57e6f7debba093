//! `HydraulicServo.fmu`'s binary: the FMI 2.0 Co-Simulation C ABI of
//! `fmi-layer`, instantiated for [`fmu_plant::Plant`].

fmi_layer::export_fmu!(fmu_plant::Plant);
