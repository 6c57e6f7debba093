//! The FMI 3.0 call-sequence rules as data (sections 2.3, 3.2 and 4.2 of
//! the standard): every function with the states it may be called in and
//! the interface it belongs to, over the layer's [`MachineState`]. Step
//! Mode is the layer's `StepComplete`; an error leaves the instance in
//! Terminated (section 2.3.1), so FMI 3.0 never uses the Error state.
//!
//! Not offered, so never entered: Configuration and Reconfiguration Mode
//! (no structural parameters), Clock Activation Mode (no clocks),
//! Intermediate Update Mode (no intermediate update), Event Mode in
//! Co-Simulation (`hasEventMode="false"`), Scheduled Execution.

use crate::machine::{CONT, DONE, EVENT, FATAL, INIT, INST, TERM};
pub use crate::machine::{Interface, MachineState};
use crate::machine::{Version, front_call};

/// Every live state: the "FMU State Settable" super state.
const ANY: u16 = INST | INIT | DONE | EVENT | CONT | TERM;
/// Where variables can be read.
const GET: u16 = INST | INIT | DONE | EVENT | CONT | TERM;
/// Where variables can be written (which ones is checked per variable).
const SET: u16 = INST | INIT | DONE | EVENT | CONT;
/// Initialization Mode and the Initialized super state, with Terminated.
const INITIALIZED: u16 = INIT | DONE | EVENT | CONT | TERM;
/// Model Exchange's state vectors.
const VECTORS: u16 = INIT | EVENT | CONT | TERM;

/// The FMI 3.0 functions that take an instance, their C names, their
/// interface and the states they may be called in.
macro_rules! functions {
    ($($variant:ident $name:literal $iface:ident $mask:expr;)+) => {
        crate::listed_enum! {
            /// Every FMI 3.0 function that takes an instance, each variant
            /// named after its function (`EnterStepMode` is
            /// fmi3EnterStepMode); public only for the code `export_fmu!`
            /// generates.
            #[doc(hidden)]
            #[derive(Debug, Clone, Copy, PartialEq, Eq)]
            pub enum Func {
                $($variant,)+
            }
        }

        impl Func {
            /// The C name, for log messages.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Func::$variant => $name,)+
                }
            }

            /// The interface the function belongs to.
            pub const fn interface(self) -> Interface {
                match self {
                    $(Func::$variant => Interface::$iface,)+
                }
            }

            /// The states the function may be called in.
            pub const fn mask(self) -> u16 {
                match self {
                    $(Func::$variant => $mask,)+
                }
            }
        }
    };
}

functions! {
    SetDebugLogging "fmi3SetDebugLogging" Both ANY;
    FreeInstance "fmi3FreeInstance" Both ANY | FATAL;
    EnterInitializationMode "fmi3EnterInitializationMode" Both INST;
    ExitInitializationMode "fmi3ExitInitializationMode" Both INIT;
    EnterEventMode "fmi3EnterEventMode" Both DONE | CONT;
    Terminate "fmi3Terminate" Both DONE | EVENT | CONT;
    Reset "fmi3Reset" Both ANY;
    GetFloat32 "fmi3GetFloat32" Both GET;
    GetFloat64 "fmi3GetFloat64" Both GET;
    GetInt8 "fmi3GetInt8" Both GET;
    GetUInt8 "fmi3GetUInt8" Both GET;
    GetInt16 "fmi3GetInt16" Both GET;
    GetUInt16 "fmi3GetUInt16" Both GET;
    GetInt32 "fmi3GetInt32" Both GET;
    GetUInt32 "fmi3GetUInt32" Both GET;
    GetInt64 "fmi3GetInt64" Both GET;
    GetUInt64 "fmi3GetUInt64" Both GET;
    GetBoolean "fmi3GetBoolean" Both GET;
    GetString "fmi3GetString" Both GET;
    GetBinary "fmi3GetBinary" Both GET;
    GetClock "fmi3GetClock" Both GET;
    SetFloat32 "fmi3SetFloat32" Both SET;
    SetFloat64 "fmi3SetFloat64" Both SET;
    SetInt8 "fmi3SetInt8" Both SET;
    SetUInt8 "fmi3SetUInt8" Both SET;
    SetInt16 "fmi3SetInt16" Both SET;
    SetUInt16 "fmi3SetUInt16" Both SET;
    SetInt32 "fmi3SetInt32" Both SET;
    SetUInt32 "fmi3SetUInt32" Both SET;
    SetInt64 "fmi3SetInt64" Both SET;
    SetUInt64 "fmi3SetUInt64" Both SET;
    SetBoolean "fmi3SetBoolean" Both SET;
    SetString "fmi3SetString" Both SET;
    SetBinary "fmi3SetBinary" Both SET;
    SetClock "fmi3SetClock" Both SET;
    GetNumberOfVariableDependencies "fmi3GetNumberOfVariableDependencies" Both ANY;
    GetVariableDependencies "fmi3GetVariableDependencies" Both ANY;
    GetFMUState "fmi3GetFMUState" Both ANY;
    SetFMUState "fmi3SetFMUState" Both ANY;
    FreeFMUState "fmi3FreeFMUState" Both ANY;
    SerializedFMUStateSize "fmi3SerializedFMUStateSize" Both ANY;
    SerializeFMUState "fmi3SerializeFMUState" Both ANY;
    DeserializeFMUState "fmi3DeserializeFMUState" Both ANY;
    GetDirectionalDerivative "fmi3GetDirectionalDerivative" Both INITIALIZED;
    GetAdjointDerivative "fmi3GetAdjointDerivative" Both INITIALIZED;
    EnterConfigurationMode "fmi3EnterConfigurationMode" Both INST | DONE | EVENT;
    ExitConfigurationMode "fmi3ExitConfigurationMode" Both 0;
    GetIntervalDecimal "fmi3GetIntervalDecimal" Both ANY;
    GetIntervalFraction "fmi3GetIntervalFraction" Both ANY;
    GetShiftDecimal "fmi3GetShiftDecimal" Both ANY;
    GetShiftFraction "fmi3GetShiftFraction" Both ANY;
    SetIntervalDecimal "fmi3SetIntervalDecimal" Both ANY;
    SetIntervalFraction "fmi3SetIntervalFraction" Both ANY;
    SetShiftDecimal "fmi3SetShiftDecimal" Both ANY;
    SetShiftFraction "fmi3SetShiftFraction" Both ANY;
    EvaluateDiscreteStates "fmi3EvaluateDiscreteStates" Both EVENT;
    UpdateDiscreteStates "fmi3UpdateDiscreteStates" Both EVENT;
    EnterContinuousTimeMode "fmi3EnterContinuousTimeMode" ModelExchange EVENT;
    CompletedIntegratorStep "fmi3CompletedIntegratorStep" ModelExchange CONT;
    SetTime "fmi3SetTime" ModelExchange EVENT | CONT;
    SetContinuousStates "fmi3SetContinuousStates" ModelExchange CONT;
    GetContinuousStateDerivatives "fmi3GetContinuousStateDerivatives" ModelExchange VECTORS;
    GetEventIndicators "fmi3GetEventIndicators" ModelExchange VECTORS;
    GetContinuousStates "fmi3GetContinuousStates" ModelExchange VECTORS;
    GetNominalsOfContinuousStates "fmi3GetNominalsOfContinuousStates" ModelExchange VECTORS;
    GetNumberOfEventIndicators "fmi3GetNumberOfEventIndicators" ModelExchange INST | VECTORS;
    GetNumberOfContinuousStates "fmi3GetNumberOfContinuousStates" ModelExchange INST | VECTORS;
    // From Event Mode, which a Co-Simulation instance never enters here.
    EnterStepMode "fmi3EnterStepMode" CoSimulation 0;
    GetOutputDerivatives "fmi3GetOutputDerivatives" CoSimulation DONE | TERM;
    DoStep "fmi3DoStep" CoSimulation DONE;
    ActivateModelPartition "fmi3ActivateModelPartition" Both 0;
}

front_call!(Func, Version::Fmi3, me: "FMI 3.0 sections 2.3 and 3.2", cs: "FMI 3.0 sections 2.3 and 4.2");

#[cfg(test)]
mod tests {
    use super::*;
    use MachineState as S;

    /// The states an FMI 3.0 instance can reach.
    const REACHED: [MachineState; 7] = [
        S::Instantiated,
        S::InitializationMode,
        S::StepComplete,
        S::Terminated,
        S::Fatal,
        S::EventMode,
        S::ContinuousTimeMode,
    ];

    #[test]
    fn the_error_state_is_never_used() {
        assert!(Func::ALL.iter().all(|f| !f.allowed_in(S::Error)));
    }

    #[test]
    fn fmu_states_can_be_restored_from_terminated() {
        // An error leaves the instance in Terminated: a saved state must
        // be restorable from there, and Reset must work.
        for f in [Func::SetFMUState, Func::GetFMUState, Func::Reset] {
            assert!(f.allowed_in(S::Terminated), "{f:?}");
        }
        assert!(!Func::DoStep.allowed_in(S::Terminated));
        assert!(!Func::SetFloat64.allowed_in(S::Terminated));
        assert!(Func::GetFloat64.allowed_in(S::Terminated));
    }

    #[test]
    fn step_and_model_exchange_functions_in_their_modes() {
        assert!(Func::DoStep.allowed_in(S::StepComplete));
        assert!(!Func::DoStep.allowed_in(S::InitializationMode));
        assert!(Func::SetContinuousStates.allowed_in(S::ContinuousTimeMode));
        assert!(!Func::SetContinuousStates.allowed_in(S::EventMode));
        assert!(Func::UpdateDiscreteStates.allowed_in(S::EventMode));
        assert!(!Func::Terminate.allowed_in(S::InitializationMode));
        assert!(Func::GetFloat64.allowed_in(S::Instantiated));
        for &f in Func::ALL {
            for s in REACHED {
                if f.allowed_in(s) && f.interface() != Interface::Both {
                    assert!(s.belongs_to(f.interface()), "{f:?} in {s:?}");
                }
            }
        }
    }
}
