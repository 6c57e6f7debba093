//! The shadow of the FMI 3.0 state machine, written from the lists of
//! allowed function calls of FMI 3.0.2: the common states (section 2.3),
//! Model Exchange (section 3.2) and Co-Simulation (section 4.2). It is the
//! oracle of `tests/random_calls3.rs`, and shares no code with the layer's
//! call-sequence table, which it checks.
//!
//! Where the FMU declares that it does not offer an option the standard
//! allows, [`declined`] says so (the call is refused with a reason); where
//! the standard's lists do not name a call that is harmless to answer, the
//! rule is [`Rule::Either`] (the importer must not make the call, so the
//! FMU may answer it or refuse it).

/// The states an instance of these FMUs can be in (no Configuration,
/// Reconfiguration, Clock Activation or Intermediate Update Mode: no
/// structural parameters, clocks or intermediate update). Named as the
/// FMUs print them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum S3 {
    Instantiated,
    InitializationMode,
    StepMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
}

/// The interface an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum If3 {
    CoSimulation,
    ModelExchange,
}

/// What the standard says of a call in a state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Listed among the allowed calls of the state.
    Allowed,
    /// Not listed, and the call would change or compute something the
    /// state does not allow: the FMU must refuse it (fmi3Error, and so
    /// Terminated, section 2.3.1).
    Forbidden,
    /// Not listed, but answering it does no harm: either answer is fine.
    Either,
}

/// The FMI 3.0 functions that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F3 {
    SetDebugLogging,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat32,
    GetFloat64,
    GetInt8,
    GetUInt8,
    GetInt16,
    GetUInt16,
    GetInt32,
    GetUInt32,
    GetInt64,
    GetUInt64,
    GetBoolean,
    GetString,
    GetBinary,
    GetClock,
    SetFloat32,
    SetFloat64,
    SetInt8,
    SetUInt8,
    SetInt16,
    SetUInt16,
    SetInt32,
    SetUInt32,
    SetInt64,
    SetUInt64,
    SetBoolean,
    SetString,
    SetBinary,
    SetClock,
    GetNumberOfVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetIntervalDecimal,
    SetIntervalDecimal,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    ActivateModelPartition,
}

pub const ALL_F3: [F3; 63] = {
    use F3::*;
    [
        SetDebugLogging,
        EnterInitializationMode,
        ExitInitializationMode,
        EnterEventMode,
        Terminate,
        Reset,
        GetFloat32,
        GetFloat64,
        GetInt8,
        GetUInt8,
        GetInt16,
        GetUInt16,
        GetInt32,
        GetUInt32,
        GetInt64,
        GetUInt64,
        GetBoolean,
        GetString,
        GetBinary,
        GetClock,
        SetFloat32,
        SetFloat64,
        SetInt8,
        SetUInt8,
        SetInt16,
        SetUInt16,
        SetInt32,
        SetUInt32,
        SetInt64,
        SetUInt64,
        SetBoolean,
        SetString,
        SetBinary,
        SetClock,
        GetNumberOfVariableDependencies,
        GetFMUState,
        SetFMUState,
        FreeFMUState,
        SerializedFMUStateSize,
        SerializeFMUState,
        DeserializeFMUState,
        GetDirectionalDerivative,
        GetAdjointDerivative,
        EnterConfigurationMode,
        ExitConfigurationMode,
        GetIntervalDecimal,
        SetIntervalDecimal,
        EvaluateDiscreteStates,
        UpdateDiscreteStates,
        EnterContinuousTimeMode,
        CompletedIntegratorStep,
        SetTime,
        SetContinuousStates,
        GetContinuousStateDerivatives,
        GetEventIndicators,
        GetContinuousStates,
        GetNominalsOfContinuousStates,
        GetNumberOfEventIndicators,
        GetNumberOfContinuousStates,
        EnterStepMode,
        GetOutputDerivatives,
        DoStep,
        ActivateModelPartition,
    ]
};

impl F3 {
    /// The C name.
    pub fn c_name(self) -> String {
        format!("fmi3{self:?}")
    }

    /// Whether it is one of fmi3Get{VariableType}.
    pub fn is_getter(self) -> bool {
        use F3::*;
        matches!(
            self,
            GetFloat32
                | GetFloat64
                | GetInt8
                | GetUInt8
                | GetInt16
                | GetUInt16
                | GetInt32
                | GetUInt32
                | GetInt64
                | GetUInt64
                | GetBoolean
                | GetString
                | GetBinary
        )
    }

    /// Whether it is one of fmi3Set{VariableType} (clocks aside).
    pub fn is_setter(self) -> bool {
        use F3::*;
        matches!(
            self,
            SetFloat32
                | SetFloat64
                | SetInt8
                | SetUInt8
                | SetInt16
                | SetUInt16
                | SetInt32
                | SetUInt32
                | SetInt64
                | SetUInt64
                | SetBoolean
                | SetString
                | SetBinary
        )
    }

    /// The interface a function is restricted to, if it is ("can only be
    /// called in Model Exchange", "not allowed in Co-Simulation", ...).
    pub fn only(self) -> Option<If3> {
        use F3::*;
        match self {
            EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates
            | GetNumberOfEventIndicators
            | GetNumberOfContinuousStates => Some(If3::ModelExchange),
            EnterStepMode | GetOutputDerivatives | DoStep => Some(If3::CoSimulation),
            _ => None,
        }
    }

    /// The standard's rule for calling `self` on an instance of `iface` in
    /// state `s`.
    pub fn rule(self, iface: If3, s: S3) -> Rule {
        use F3::*;
        use S3::*;
        if self.only().is_some_and(|i| i != iface) {
            return Rule::Forbidden;
        }
        let yes = |b: bool| if b { Rule::Allowed } else { Rule::Forbidden };
        // Initialization Mode and the Initialized super state (section 2.3.4:
        // Event, Step and Continuous-Time Mode), with Terminated.
        let initialized_or_terminated = s != Instantiated;
        match self {
            // Super state FMU State Settable (section 2.3.1): every state.
            SetDebugLogging
            | Reset
            | GetFMUState
            | SetFMUState
            | FreeFMUState
            | SerializedFMUStateSize
            | SerializeFMUState
            | DeserializeFMUState => Rule::Allowed,
            EnterInitializationMode => yes(s == Instantiated),
            ExitInitializationMode => yes(s == InitializationMode),
            // Continuous-Time Mode (3.2.1), and Step Mode (4.2.1) for an
            // importer that chose eventModeUsed.
            EnterEventMode => yes(matches!(s, StepMode | ContinuousTimeMode)),
            // Super state Initialized (2.3.4).
            Terminate => yes(matches!(s, StepMode | EventMode | ContinuousTimeMode)),
            // Listed in every state; in Instantiated by the table of
            // section 2.3.2 ("Get variable start values").
            f if f.is_getter() => Rule::Allowed,
            // Every state but Terminated (which lists no setter).
            f if f.is_setter() => yes(s != Terminated),
            // Event Mode only (2.3.5). The FMU has no clocks, so outside
            // Event Mode a refusal of the clock reference is as good.
            GetClock | SetClock if s == EventMode => Rule::Allowed,
            GetClock | SetClock if s == Terminated && self == SetClock => Rule::Forbidden,
            GetClock | SetClock => Rule::Either,
            // Section 2.2.10 puts no state on these inquiries.
            GetNumberOfVariableDependencies => Rule::Either,
            // Initialization Mode, Step, Event and Continuous-Time Mode, Terminated.
            GetDirectionalDerivative | GetAdjointDerivative => yes(initialized_or_terminated),
            // Instantiated, Step Mode (to Reconfiguration Mode), Event Mode.
            EnterConfigurationMode => yes(matches!(s, Instantiated | StepMode | EventMode)),
            // Configuration and Reconfiguration Mode, never entered.
            ExitConfigurationMode => Rule::Forbidden,
            // Clock intervals: Initialization Mode and Event Mode; with no
            // clocks, a refusal elsewhere is as good as "not allowed".
            GetIntervalDecimal | SetIntervalDecimal => {
                if matches!(s, InitializationMode | EventMode) {
                    Rule::Allowed
                } else {
                    Rule::Either
                }
            }
            EvaluateDiscreteStates | UpdateDiscreteStates => yes(s == EventMode),
            EnterContinuousTimeMode => yes(s == EventMode),
            CompletedIntegratorStep | SetContinuousStates => yes(s == ContinuousTimeMode),
            // Listed in Continuous-Time Mode only (3.2.1); FMI 2.0 also
            // allowed it in Event Mode, where setting the time does not move
            // anything the FMU has computed.
            SetTime => match s {
                ContinuousTimeMode => Rule::Allowed,
                EventMode => Rule::Either,
                _ => Rule::Forbidden,
            },
            GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates => yes(initialized_or_terminated && s != StepMode),
            // Listed in Instantiated and Event Mode (2.3.2, 2.3.5); the
            // number is a constant of the modelDescription, so answering
            // it in the other Model Exchange states is harmless.
            GetNumberOfEventIndicators | GetNumberOfContinuousStates => match s {
                Instantiated | EventMode => Rule::Allowed,
                InitializationMode | ContinuousTimeMode | Terminated => Rule::Either,
                StepMode => Rule::Forbidden,
            },
            // From Event Mode (2.3.5), which a Co-Simulation instance of
            // these FMUs never enters (eventModeUsed is refused).
            EnterStepMode => yes(s == EventMode),
            GetOutputDerivatives => yes(matches!(s, StepMode | Terminated)),
            DoStep => yes(s == StepMode),
            // Scheduled Execution only.
            ActivateModelPartition => Rule::Forbidden,
            _ => unreachable!("{self:?}"),
        }
    }

    /// The state after a successful call (fmi3OK or fmi3Warning) in `s`,
    /// except for fmi3SetFMUState (the saved state's).
    pub fn after(self, iface: If3, s: S3) -> S3 {
        use F3::*;
        match self {
            EnterInitializationMode => S3::InitializationMode,
            ExitInitializationMode => match iface {
                If3::ModelExchange => S3::EventMode,
                // eventModeUsed = false (2.3.3).
                If3::CoSimulation => S3::StepMode,
            },
            EnterEventMode => S3::EventMode,
            EnterContinuousTimeMode => S3::ContinuousTimeMode,
            EnterStepMode => S3::StepMode,
            Terminate => S3::Terminated,
            Reset => S3::Instantiated,
            _ => s,
        }
    }
}

/// Why this FMU refuses a call the standard allows: an option its
/// modelDescription does not offer. Needles of the message.
pub fn declined(f: F3, iface: If3) -> Option<&'static [&'static str]> {
    use F3::*;
    match f {
        // hasEventMode="false": the importer must instantiate with
        // eventModeUsed = false and then must not call it (4.2.1).
        EnterEventMode if iface == If3::CoSimulation => Some(&["Event Mode"]),
        EnterConfigurationMode => Some(&["structural parameters"]),
        GetIntervalDecimal | SetIntervalDecimal => Some(&["no clocks"]),
        EvaluateDiscreteStates => Some(&["providesEvaluateDiscreteStates"]),
        GetOutputDerivatives => Some(&["output derivatives"]),
        GetNumberOfVariableDependencies => Some(&["dependencies"]),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_fmu_state_functions_and_getters_work_everywhere() {
        for f in ALL_F3 {
            let everywhere = [
                S3::Instantiated,
                S3::InitializationMode,
                S3::EventMode,
                S3::ContinuousTimeMode,
                S3::Terminated,
            ]
            .iter()
            .all(|&s| f.rule(If3::ModelExchange, s) == Rule::Allowed);
            let expected = f.is_getter()
                || matches!(
                    f,
                    F3::SetDebugLogging
                        | F3::Reset
                        | F3::GetFMUState
                        | F3::SetFMUState
                        | F3::FreeFMUState
                        | F3::SerializedFMUStateSize
                        | F3::SerializeFMUState
                        | F3::DeserializeFMUState
                );
            assert_eq!(everywhere, expected, "{f:?}");
        }
    }

    #[test]
    fn terminated_allows_reading_and_restoring_only() {
        let s = S3::Terminated;
        assert_eq!(F3::DoStep.rule(If3::CoSimulation, s), Rule::Forbidden);
        assert_eq!(F3::SetFloat64.rule(If3::CoSimulation, s), Rule::Forbidden);
        assert_eq!(F3::Terminate.rule(If3::CoSimulation, s), Rule::Forbidden);
        assert_eq!(F3::GetFloat64.rule(If3::CoSimulation, s), Rule::Allowed);
        assert_eq!(F3::SetFMUState.rule(If3::CoSimulation, s), Rule::Allowed);
        assert_eq!(F3::Reset.rule(If3::CoSimulation, s), Rule::Allowed);
    }
}

/// The FMI 3.0 type of a table variable, as the modelDescription declares it
/// (an Enumeration is read and written as Int64).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum T3 {
    Float64,
    Int32,
    Int64,
    Boolean,
}

/// The [`T3`] of a variable of kind `k`.
pub fn type_of<M>(k: &fmi_layer::Kind<M>) -> T3 {
    use fmi_layer::Kind;
    match k {
        Kind::Real { .. } => T3::Float64,
        Kind::Integer { .. } => T3::Int32,
        Kind::Enumeration { .. } => T3::Int64,
        Kind::Boolean { .. } => T3::Boolean,
    }
}
