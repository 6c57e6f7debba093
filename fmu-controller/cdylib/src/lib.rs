//! `IntegralSMC.fmu`'s binary: the FMI 2.0 Co-Simulation C ABI of
//! `fmi2-export`, instantiated for [`fmu_controller::Controller`].
#![allow(non_snake_case, clippy::missing_safety_doc)]

type FmuModel = fmu_controller::Controller;
include!("../../../fmi2-export/src/c_api.rs");
