//! The FMI 2.0 call-sequence rules as data, for Co-Simulation (section
//! 4.2.4) and Model Exchange (section 3.2.3): every function has the set of
//! states it may be called in and the interface it belongs to, checked in
//! one place ([`Func::allowed_in`], [`Func::interface`]).

use crate::listed_enum;
use crate::machine::*;
pub use crate::machine::{Interface, MachineState};

listed_enum! {
    /// Every FMI 2.0 function that takes an instance, each variant named
    /// after its function (`DoStep` is fmi2DoStep); public only for the
    /// code `export_fmu!` generates.
    #[doc(hidden)]
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    #[allow(clippy::enum_variant_names)]
    pub enum Func {
        SetDebugLogging,
        FreeInstance,
        SetupExperiment,
        EnterInitializationMode,
        ExitInitializationMode,
        Terminate,
        Reset,
        GetReal,
        GetInteger,
        GetBoolean,
        GetString,
        SetReal,
        SetInteger,
        SetBoolean,
        SetString,
        GetFMUstate,
        SetFMUstate,
        FreeFMUstate,
        SerializedFMUstateSize,
        SerializeFMUstate,
        DeSerializeFMUstate,
        GetDirectionalDerivative,
        SetRealInputDerivatives,
        GetRealOutputDerivatives,
        DoStep,
        CancelStep,
        GetStatus,
        GetRealStatus,
        GetIntegerStatus,
        GetBooleanStatus,
        GetStringStatus,
        SetTime,
        SetContinuousStates,
        GetContinuousStates,
        GetDerivatives,
        GetNominalsOfContinuousStates,
        GetEventIndicators,
        EnterEventMode,
        NewDiscreteStates,
        EnterContinuousTimeMode,
        CompletedIntegratorStep,
    }
}

/// States after initialization in which results may be inspected.
const INSPECT: u16 = DONE | FAIL | CANC | TERM | ERR | EVENT | CONT;

impl Func {
    /// The C name, for log messages.
    pub fn name(self) -> &'static str {
        match self {
            Func::SetDebugLogging => "fmi2SetDebugLogging",
            Func::FreeInstance => "fmi2FreeInstance",
            Func::SetupExperiment => "fmi2SetupExperiment",
            Func::EnterInitializationMode => "fmi2EnterInitializationMode",
            Func::ExitInitializationMode => "fmi2ExitInitializationMode",
            Func::Terminate => "fmi2Terminate",
            Func::Reset => "fmi2Reset",
            Func::GetReal => "fmi2GetReal",
            Func::GetInteger => "fmi2GetInteger",
            Func::GetBoolean => "fmi2GetBoolean",
            Func::GetString => "fmi2GetString",
            Func::SetReal => "fmi2SetReal",
            Func::SetInteger => "fmi2SetInteger",
            Func::SetBoolean => "fmi2SetBoolean",
            Func::SetString => "fmi2SetString",
            Func::GetFMUstate => "fmi2GetFMUstate",
            Func::SetFMUstate => "fmi2SetFMUstate",
            Func::FreeFMUstate => "fmi2FreeFMUstate",
            Func::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Func::SerializeFMUstate => "fmi2SerializeFMUstate",
            Func::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Func::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Func::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Func::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Func::DoStep => "fmi2DoStep",
            Func::CancelStep => "fmi2CancelStep",
            Func::GetStatus => "fmi2GetStatus",
            Func::GetRealStatus => "fmi2GetRealStatus",
            Func::GetIntegerStatus => "fmi2GetIntegerStatus",
            Func::GetBooleanStatus => "fmi2GetBooleanStatus",
            Func::GetStringStatus => "fmi2GetStringStatus",
            Func::SetTime => "fmi2SetTime",
            Func::SetContinuousStates => "fmi2SetContinuousStates",
            Func::GetContinuousStates => "fmi2GetContinuousStates",
            Func::GetDerivatives => "fmi2GetDerivatives",
            Func::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
            Func::GetEventIndicators => "fmi2GetEventIndicators",
            Func::EnterEventMode => "fmi2EnterEventMode",
            Func::NewDiscreteStates => "fmi2NewDiscreteStates",
            Func::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Func::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
        }
    }

    /// The interface the function belongs to: called on an instance of
    /// the other interface it is refused, whatever the state.
    pub const fn interface(self) -> Interface {
        match self {
            Func::SetRealInputDerivatives
            | Func::GetRealOutputDerivatives
            | Func::DoStep
            | Func::CancelStep
            | Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => Interface::CoSimulation,
            Func::SetTime
            | Func::SetContinuousStates
            | Func::GetContinuousStates
            | Func::GetDerivatives
            | Func::GetNominalsOfContinuousStates
            | Func::GetEventIndicators
            | Func::EnterEventMode
            | Func::NewDiscreteStates
            | Func::EnterContinuousTimeMode
            | Func::CompletedIntegratorStep => Interface::ModelExchange,
            _ => Interface::Both,
        }
    }

    /// The states the function may be called in, per the standard's tables
    /// (sections 4.2.4 and 3.2.3; an instance only reaches the states of its
    /// interface). `fmi2FreeInstance` is also accepted after fmi2Fatal so
    /// the host can always release memory.
    pub const fn mask(self) -> u16 {
        match self {
            Func::SetDebugLogging => {
                INST | INIT | DONE | BUSY | FAIL | CANC | TERM | ERR | EVENT | CONT
            }
            Func::FreeInstance => {
                INST | INIT | DONE | FAIL | CANC | TERM | ERR | FATAL | EVENT | CONT
            }
            Func::SetupExperiment | Func::EnterInitializationMode => INST,
            Func::ExitInitializationMode => INIT,
            Func::Terminate => DONE | FAIL | CANC | EVENT | CONT,
            Func::Reset => INST | INIT | INSPECT,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => INIT | INSPECT,
            // Which variables may be set in which state is checked per
            // variable (inputs only in ContinuousTimeMode).
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => {
                INST | INIT | DONE | EVENT | CONT
            }
            Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => INST | INIT | INSPECT,
            Func::GetDirectionalDerivative => INIT | INSPECT,
            Func::SetRealInputDerivatives => INST | INIT | DONE,
            Func::GetRealOutputDerivatives => DONE | FAIL | CANC | TERM | ERR,
            Func::DoStep => DONE,
            Func::CancelStep => BUSY,
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => DONE | BUSY | FAIL | CANC | TERM,
            Func::SetTime => EVENT | CONT,
            Func::SetContinuousStates | Func::EnterEventMode | Func::CompletedIntegratorStep => {
                CONT
            }
            Func::NewDiscreteStates | Func::EnterContinuousTimeMode => EVENT,
            Func::GetContinuousStates | Func::GetDerivatives | Func::GetEventIndicators => {
                INIT | EVENT | CONT | TERM | ERR
            }
            Func::GetNominalsOfContinuousStates => INST | INIT | EVENT | CONT | TERM | ERR,
        }
    }
}

front_call!(Func, Version::Fmi2, me: "FMI 2.0 section 3.2.3", cs: "FMI 2.0 section 4.2.4");

#[cfg(test)]
mod tests {
    use super::*;
    use MachineState as S;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(Func::DoStep.allowed_in(S::StepComplete));
        for s in [
            S::Instantiated,
            S::InitializationMode,
            S::Terminated,
            S::Error,
            S::Fatal,
        ] {
            assert!(!Func::DoStep.allowed_in(s), "{s:?}");
        }
    }

    #[test]
    fn setup_experiment_only_before_initialization() {
        assert!(Func::SetupExperiment.allowed_in(S::Instantiated));
        assert!(!Func::SetupExperiment.allowed_in(S::InitializationMode));
        assert!(!Func::SetupExperiment.allowed_in(S::StepComplete));
    }

    #[test]
    fn after_error_only_inspection_reset_and_free() {
        let allowed: Vec<Func> = Func::ALL
            .iter()
            .copied()
            .filter(|f| f.allowed_in(S::Error))
            .collect();
        for f in &allowed {
            assert!(
                matches!(
                    f,
                    Func::SetDebugLogging
                        | Func::FreeInstance
                        | Func::Reset
                        | Func::GetReal
                        | Func::GetInteger
                        | Func::GetBoolean
                        | Func::GetString
                        | Func::GetFMUstate
                        | Func::SetFMUstate
                        | Func::FreeFMUstate
                        | Func::SerializedFMUstateSize
                        | Func::SerializeFMUstate
                        | Func::DeSerializeFMUstate
                        | Func::GetDirectionalDerivative
                        | Func::GetRealOutputDerivatives
                        | Func::GetContinuousStates
                        | Func::GetDerivatives
                        | Func::GetNominalsOfContinuousStates
                        | Func::GetEventIndicators
                ),
                "{f:?} allowed after error"
            );
        }
        assert!(!Func::DoStep.allowed_in(S::Error));
        assert!(!Func::SetReal.allowed_in(S::Error));
    }

    #[test]
    fn inputs_settable_between_steps_outputs_readable_in_init() {
        assert!(Func::SetReal.allowed_in(S::StepComplete));
        assert!(!Func::SetReal.allowed_in(S::Terminated));
        assert!(Func::GetReal.allowed_in(S::InitializationMode));
        assert!(!Func::GetReal.allowed_in(S::Instantiated));
    }

    /// The codes written into serialized states, written out here so that
    /// a reordering of the enum fails.
    const ALL_STATES: [MachineState; 11] = [
        S::Instantiated,
        S::InitializationMode,
        S::StepComplete,
        S::StepInProgress,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
        S::Fatal,
        S::EventMode,
        S::ContinuousTimeMode,
    ];

    #[test]
    fn state_codes_round_trip() {
        for (i, s) in ALL_STATES.iter().enumerate() {
            assert_eq!(MachineState::from_u32(i as u32), Some(*s));
            assert_eq!(*s as u32, i as u32);
        }
        assert_eq!(MachineState::ALL, ALL_STATES);
        assert_eq!(MachineState::from_u32(11), None);
    }

    #[test]
    fn model_exchange_functions_only_in_their_modes() {
        assert!(Func::SetContinuousStates.allowed_in(S::ContinuousTimeMode));
        assert!(!Func::SetContinuousStates.allowed_in(S::EventMode));
        assert!(Func::NewDiscreteStates.allowed_in(S::EventMode));
        assert!(!Func::NewDiscreteStates.allowed_in(S::ContinuousTimeMode));
        assert!(Func::EnterEventMode.allowed_in(S::ContinuousTimeMode));
        assert!(!Func::EnterEventMode.allowed_in(S::InitializationMode));
        assert!(!Func::SetTime.allowed_in(S::InitializationMode));
        for &f in Func::ALL {
            for s in ALL_STATES {
                if f.allowed_in(s) && f != Func::FreeInstance {
                    let i = f.interface();
                    assert!(
                        s.belongs_to(i),
                        "{f:?} allowed in {s:?} of another interface"
                    );
                }
            }
        }
        assert_eq!(Func::DoStep.interface(), Interface::CoSimulation);
        assert_eq!(Func::GetDerivatives.interface(), Interface::ModelExchange);
    }
}
