//! The shadow of the FMI 2.0 state machines, written from the standard's
//! tables (Co-Simulation: section 4.2.4; Model Exchange: section 3.2.3), not
//! taken from the layer: the oracle that the randomized call test
//! (tests/random_calls.rs) and the call-program fuzz targets (fuzz/) check
//! the FMUs' answers against. It repeats the layer's `Func` on purpose, so
//! that it shares no code with what it checks.

/// The Co-Simulation states a synchronous FMU can be in. The names are the
/// ones the layer prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum S {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

/// The Co-Simulation functions that take an instance. The list repeats the
/// layer's `Func` on purpose: the shadow is the oracle that checks the
/// layer's state machine, so it shares no code with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F {
    SetDebugLogging,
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

pub const ALL_F: [F; 30] = [
    F::SetDebugLogging,
    F::SetupExperiment,
    F::EnterInitializationMode,
    F::ExitInitializationMode,
    F::Terminate,
    F::Reset,
    F::GetReal,
    F::GetInteger,
    F::GetBoolean,
    F::GetString,
    F::SetReal,
    F::SetInteger,
    F::SetBoolean,
    F::SetString,
    F::GetFMUstate,
    F::SetFMUstate,
    F::FreeFMUstate,
    F::SerializedFMUstateSize,
    F::SerializeFMUstate,
    F::DeSerializeFMUstate,
    F::GetDirectionalDerivative,
    F::SetRealInputDerivatives,
    F::GetRealOutputDerivatives,
    F::DoStep,
    F::CancelStep,
    F::GetStatus,
    F::GetRealStatus,
    F::GetIntegerStatus,
    F::GetBooleanStatus,
    F::GetStringStatus,
];

impl F {
    pub fn c_name(self) -> String {
        let n = match self {
            F::SetDebugLogging => "SetDebugLogging",
            F::SetupExperiment => "SetupExperiment",
            F::EnterInitializationMode => "EnterInitializationMode",
            F::ExitInitializationMode => "ExitInitializationMode",
            F::Terminate => "Terminate",
            F::Reset => "Reset",
            F::GetReal => "GetReal",
            F::GetInteger => "GetInteger",
            F::GetBoolean => "GetBoolean",
            F::GetString => "GetString",
            F::SetReal => "SetReal",
            F::SetInteger => "SetInteger",
            F::SetBoolean => "SetBoolean",
            F::SetString => "SetString",
            F::GetFMUstate => "GetFMUstate",
            F::SetFMUstate => "SetFMUstate",
            F::FreeFMUstate => "FreeFMUstate",
            F::SerializedFMUstateSize => "SerializedFMUstateSize",
            F::SerializeFMUstate => "SerializeFMUstate",
            F::DeSerializeFMUstate => "DeSerializeFMUstate",
            F::GetDirectionalDerivative => "GetDirectionalDerivative",
            F::SetRealInputDerivatives => "SetRealInputDerivatives",
            F::GetRealOutputDerivatives => "GetRealOutputDerivatives",
            F::DoStep => "DoStep",
            F::CancelStep => "CancelStep",
            F::GetStatus => "GetStatus",
            F::GetRealStatus => "GetRealStatus",
            F::GetIntegerStatus => "GetIntegerStatus",
            F::GetBooleanStatus => "GetBooleanStatus",
            F::GetStringStatus => "GetStringStatus",
        };
        format!("fmi2{n}")
    }

    /// The functions only Co-Simulation has (FMI 2.0, section 4.2).
    pub fn cs_only(self) -> bool {
        matches!(
            self,
            F::SetRealInputDerivatives
                | F::GetRealOutputDerivatives
                | F::DoStep
                | F::CancelStep
                | F::GetStatus
                | F::GetRealStatus
                | F::GetIntegerStatus
                | F::GetBooleanStatus
                | F::GetStringStatus
        )
    }

    /// The Model Exchange function of the same name, if the Model Exchange
    /// shadow has one.
    pub fn me(self) -> Option<MeF> {
        ME_F.into_iter().find(|m| m.cs() == Some(self))
    }

    /// FMI 2.0, section 4.2.4, the Co-Simulation table of which function may
    /// be called in which state (for a slave whose steps never run
    /// asynchronously, so StepInProgress, StepFailed and StepCanceled do
    /// not occur).
    pub fn allowed(self, s: S) -> bool {
        use S::*;
        let inspect = matches!(s, InitializationMode | StepComplete | Terminated | Error);
        match self {
            F::SetDebugLogging | F::Reset => true,
            F::SetupExperiment | F::EnterInitializationMode => s == Instantiated,
            F::ExitInitializationMode => s == InitializationMode,
            F::Terminate | F::DoStep => s == StepComplete,
            F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => inspect,
            F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => {
                matches!(s, Instantiated | InitializationMode | StepComplete)
            }
            F::GetFMUstate
            | F::SetFMUstate
            | F::FreeFMUstate
            | F::SerializedFMUstateSize
            | F::SerializeFMUstate
            | F::DeSerializeFMUstate => true,
            F::GetDirectionalDerivative => inspect,
            F::SetRealInputDerivatives => {
                matches!(s, Instantiated | InitializationMode | StepComplete)
            }
            F::GetRealOutputDerivatives => matches!(s, StepComplete | Terminated | Error),
            F::CancelStep => false, // StepInProgress only
            F::GetStatus
            | F::GetRealStatus
            | F::GetIntegerStatus
            | F::GetBooleanStatus
            | F::GetStringStatus => matches!(s, StepComplete | Terminated),
        }
    }
}

/// The Model Exchange states, named as the layer prints them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeS {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeF {
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    SetReal,
    GetReal,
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
    GetDirectionalDerivative,
    DoStep,
    GetRealStatus,
}

pub const ME_F: [MeF; 20] = [
    MeF::SetupExperiment,
    MeF::EnterInitializationMode,
    MeF::ExitInitializationMode,
    MeF::Terminate,
    MeF::Reset,
    MeF::SetReal,
    MeF::GetReal,
    MeF::SetTime,
    MeF::SetContinuousStates,
    MeF::GetContinuousStates,
    MeF::GetDerivatives,
    MeF::GetNominalsOfContinuousStates,
    MeF::GetEventIndicators,
    MeF::EnterEventMode,
    MeF::NewDiscreteStates,
    MeF::EnterContinuousTimeMode,
    MeF::CompletedIntegratorStep,
    MeF::GetDirectionalDerivative,
    MeF::DoStep,
    MeF::GetRealStatus,
];

impl MeF {
    pub fn c_name(self) -> String {
        format!("fmi2{self:?}")
    }

    /// The Co-Simulation function of the same name; `None` for the
    /// functions only Model Exchange has (FMI 2.0, section 3.2).
    pub const fn cs(self) -> Option<F> {
        Some(match self {
            MeF::SetupExperiment => F::SetupExperiment,
            MeF::EnterInitializationMode => F::EnterInitializationMode,
            MeF::ExitInitializationMode => F::ExitInitializationMode,
            MeF::Terminate => F::Terminate,
            MeF::Reset => F::Reset,
            MeF::SetReal => F::SetReal,
            MeF::GetReal => F::GetReal,
            MeF::GetDirectionalDerivative => F::GetDirectionalDerivative,
            MeF::DoStep => F::DoStep,
            MeF::GetRealStatus => F::GetRealStatus,
            _ => return None,
        })
    }

    /// FMI 2.0, section 3.2.3; `None` for the Co-Simulation functions.
    pub fn allowed(self, s: MeS) -> Option<bool> {
        use MeS::*;
        let after_init = s != Instantiated;
        Some(match self {
            MeF::SetupExperiment | MeF::EnterInitializationMode => s == Instantiated,
            MeF::ExitInitializationMode => s == InitializationMode,
            MeF::Terminate => matches!(s, EventMode | ContinuousTimeMode),
            MeF::Reset | MeF::GetNominalsOfContinuousStates => true,
            MeF::SetReal => s != Terminated && s != Error,
            MeF::GetReal
            | MeF::GetContinuousStates
            | MeF::GetDerivatives
            | MeF::GetEventIndicators
            | MeF::GetDirectionalDerivative => after_init,
            MeF::SetTime => matches!(s, EventMode | ContinuousTimeMode),
            MeF::SetContinuousStates | MeF::EnterEventMode | MeF::CompletedIntegratorStep => {
                s == ContinuousTimeMode
            }
            MeF::NewDiscreteStates | MeF::EnterContinuousTimeMode => s == EventMode,
            MeF::DoStep | MeF::GetRealStatus => return None,
        })
    }
}

/// An FMI 2.0 function that takes an instance, of either interface: a
/// Co-Simulation function (those common to both included), or one only
/// Model Exchange has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    Cs(F),
    Me(MeF),
}

/// Every [`Call`]: [`ALL_F`], then the functions of [`ME_F`] only Model
/// Exchange has, in that order (the fuzz targets' call programs index it).
pub const CALLS: [Call; 40] = {
    let mut out = [Call::Cs(F::Reset); 40];
    let mut n = 0;
    while n < ALL_F.len() {
        out[n] = Call::Cs(ALL_F[n]);
        n += 1;
    }
    let mut i = 0;
    while i < ME_F.len() {
        if ME_F[i].cs().is_none() {
            out[n] = Call::Me(ME_F[i]);
            n += 1;
        }
        i += 1;
    }
    assert!(n == out.len(), "CALLS has room for every function");
    out
};

impl Call {
    pub fn c_name(self) -> String {
        match self {
            Call::Cs(f) => f.c_name(),
            Call::Me(m) => m.c_name(),
        }
    }

    /// The Co-Simulation function; `None` for one only Model Exchange has.
    pub fn cs(self) -> Option<F> {
        match self {
            Call::Cs(f) => Some(f),
            Call::Me(_) => None,
        }
    }

    /// The Model Exchange function; `None` where the Model Exchange shadow
    /// has none (the functions only Co-Simulation has, and the getters,
    /// setters and FMU-state functions it does not model).
    pub fn me(self) -> Option<MeF> {
        match self {
            Call::Cs(f) => f.me(),
            Call::Me(m) => Some(m),
        }
    }

    pub fn cs_only(self) -> bool {
        self.cs().is_some_and(F::cs_only)
    }

    pub fn me_only(self) -> bool {
        matches!(self, Call::Me(_))
    }
}
