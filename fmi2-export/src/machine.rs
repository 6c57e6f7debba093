//! The FMI 2.0 Co-Simulation call-sequence rules (section 4.2.4) as data:
//! every function has the set of states it may be called in, checked in one
//! place ([`Func::allowed_in`]).

/// The states of an FMI 2.0 Co-Simulation slave (after instantiation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl MachineState {
    const fn bit(self) -> u16 {
        1 << self as u16
    }

    /// Decodes the value written into a serialized state.
    pub fn from_u32(x: u32) -> Option<Self> {
        use MachineState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepInProgress,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
        ]
        .get(x as usize)
        .copied()
    }
}

/// Every FMI function that takes an instance.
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
}

use MachineState as S;

const INST: u16 = S::Instantiated.bit();
const INIT: u16 = S::InitializationMode.bit();
const DONE: u16 = S::StepComplete.bit();
const BUSY: u16 = S::StepInProgress.bit();
const FAIL: u16 = S::StepFailed.bit();
const CANC: u16 = S::StepCanceled.bit();
const TERM: u16 = S::Terminated.bit();
const ERR: u16 = S::Error.bit();
const FATAL: u16 = S::Fatal.bit();

/// States after initialization in which results may be inspected.
const INSPECT: u16 = DONE | FAIL | CANC | TERM | ERR;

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
        }
    }

    /// The states the function may be called in, per the standard's table.
    /// `fmi2FreeInstance` is also accepted after fmi2Fatal so the host can
    /// always release memory.
    pub const fn mask(self) -> u16 {
        match self {
            Func::SetDebugLogging => INST | INIT | DONE | BUSY | FAIL | CANC | TERM | ERR,
            Func::FreeInstance => INST | INIT | DONE | FAIL | CANC | TERM | ERR | FATAL,
            Func::SetupExperiment | Func::EnterInitializationMode => INST,
            Func::ExitInitializationMode => INIT,
            Func::Terminate => DONE | FAIL | CANC,
            Func::Reset => INST | INIT | INSPECT,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => INIT | INSPECT,
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => {
                INST | INIT | DONE
            }
            Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => INST | INIT | INSPECT,
            Func::GetDirectionalDerivative => INIT | INSPECT,
            Func::SetRealInputDerivatives => INST | INIT | DONE,
            Func::GetRealOutputDerivatives => INSPECT,
            Func::DoStep => DONE,
            Func::CancelStep => BUSY,
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => DONE | BUSY | FAIL | CANC | TERM,
        }
    }

    pub fn allowed_in(self, state: MachineState) -> bool {
        self.mask() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let allowed: Vec<Func> = ALL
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
                ),
                "{f:?} allowed after error"
            );
        }
        assert!(!Func::DoStep.allowed_in(S::Error));
        assert!(!Func::SetReal.allowed_in(S::Error));
    }

    #[test]
    fn after_fatal_only_free() {
        let allowed: Vec<Func> = ALL
            .iter()
            .copied()
            .filter(|f| f.allowed_in(S::Fatal))
            .collect();
        assert_eq!(allowed, vec![Func::FreeInstance]);
    }

    #[test]
    fn inputs_settable_between_steps_outputs_readable_in_init() {
        assert!(Func::SetReal.allowed_in(S::StepComplete));
        assert!(!Func::SetReal.allowed_in(S::Terminated));
        assert!(Func::GetReal.allowed_in(S::InitializationMode));
        assert!(!Func::GetReal.allowed_in(S::Instantiated));
    }

    #[test]
    fn state_codes_round_trip() {
        for (i, s) in ALL_STATES.iter().enumerate() {
            assert_eq!(MachineState::from_u32(i as u32), Some(*s));
        }
        assert_eq!(MachineState::from_u32(9), None);
    }

    const ALL_STATES: [MachineState; 9] = [
        S::Instantiated,
        S::InitializationMode,
        S::StepComplete,
        S::StepInProgress,
        S::StepFailed,
        S::StepCanceled,
        S::Terminated,
        S::Error,
        S::Fatal,
    ];

    const ALL: [Func; 31] = [
        Func::SetDebugLogging,
        Func::FreeInstance,
        Func::SetupExperiment,
        Func::EnterInitializationMode,
        Func::ExitInitializationMode,
        Func::Terminate,
        Func::Reset,
        Func::GetReal,
        Func::GetInteger,
        Func::GetBoolean,
        Func::GetString,
        Func::SetReal,
        Func::SetInteger,
        Func::SetBoolean,
        Func::SetString,
        Func::GetFMUstate,
        Func::SetFMUstate,
        Func::FreeFMUstate,
        Func::SerializedFMUstateSize,
        Func::SerializeFMUstate,
        Func::DeSerializeFMUstate,
        Func::GetDirectionalDerivative,
        Func::SetRealInputDerivatives,
        Func::GetRealOutputDerivatives,
        Func::DoStep,
        Func::CancelStep,
        Func::GetStatus,
        Func::GetRealStatus,
        Func::GetIntegerStatus,
        Func::GetBooleanStatus,
        Func::GetStringStatus,
    ];
}
