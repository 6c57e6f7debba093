//! `HydraulicServo.fmu`'s binary: the FMI 2.0 Co-Simulation C ABI of
//! `fmi2-export`, instantiated for [`fmu_plant::Plant`].

fmi2_export::export_fmu!(fmu_plant::Plant);
