//! `HydraulicServo.fmu`'s binary: the FMI 2.0 Co-Simulation C ABI of
//! `fmi2-export`, instantiated for [`fmu_plant::Plant`].
#![allow(non_snake_case, clippy::missing_safety_doc)]

type FmuModel = fmu_plant::Plant;
include!("../../../fmi2-export/src/c_api.rs");
