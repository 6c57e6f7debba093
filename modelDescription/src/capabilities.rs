//! The interface capability flags of both model descriptions. They state
//! what the layer (`fmi-layer/`) implements, so they are fixed here, in one
//! place, for FMI 2.0 (`xml.rs`) and FMI 3.0 (`xml3.rs`). The directional
//! derivative flags are not here: they are `Model::PROVIDES_DIRECTIONAL_DERIVATIVE`.

/// FMI 2.0 `<CoSimulation>`.
pub const FMI2_CO_SIMULATION: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canHandleVariableCommunicationStepSize", "true"),
    ("canInterpolateInputs", "false"),
    ("maxOutputDerivativeOrder", "0"),
    ("canRunAsynchronuously", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canNotUseMemoryManagementFunctions", "true"),
    ("canGetAndSetFMUstate", "true"),
    ("canSerializeFMUstate", "true"),
];

/// FMI 2.0 `<ModelExchange>`, for models that offer it (`Model::MODEL_EXCHANGE`).
pub const FMI2_MODEL_EXCHANGE: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("completedIntegratorStepNotNeeded", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canNotUseMemoryManagementFunctions", "true"),
    ("canGetAndSetFMUstate", "true"),
    ("canSerializeFMUstate", "true"),
];

/// FMI 2.0: the directional derivative flag of both interfaces.
pub const FMI2_DIRECTIONAL: &[&str] = &["providesDirectionalDerivative"];

/// FMI 3.0: the flags of `fmi3InterfaceType`, common to both interfaces.
pub const FMI3_COMMON: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canGetAndSetFMUState", "true"),
    ("canSerializeFMUState", "true"),
];

/// FMI 3.0 `<ModelExchange>`, after [`FMI3_COMMON`].
pub const FMI3_MODEL_EXCHANGE: &[(&str, &str)] = &[
    ("needsCompletedIntegratorStep", "true"),
    ("providesEvaluateDiscreteStates", "false"),
];

/// FMI 3.0 `<CoSimulation>`, after [`FMI3_COMMON`]: no intermediate
/// update, no early return, no event mode.
pub const FMI3_CO_SIMULATION: &[(&str, &str)] = &[
    ("canHandleVariableCommunicationStepSize", "true"),
    ("maxOutputDerivativeOrder", "0"),
    ("providesIntermediateUpdate", "false"),
    ("mightReturnEarlyFromDoStep", "false"),
    ("canReturnEarlyAfterIntermediateUpdate", "false"),
    ("hasEventMode", "false"),
    ("providesEvaluateDiscreteStates", "false"),
];

/// FMI 3.0: the flags of both interfaces that say
/// `Model::PROVIDES_DIRECTIONAL_DERIVATIVE` (the adjoint is the transposed
/// product with the same Jacobian).
pub const FMI3_DIRECTIONAL: &[&str] = &[
    "providesDirectionalDerivatives",
    "providesAdjointDerivatives",
];
