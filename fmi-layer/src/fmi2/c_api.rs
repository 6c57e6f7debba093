// The FMI 2.0 C ABI (Co-Simulation and Model Exchange), written out literally so that cbindgen
// sees every symbol. It is not a module of fmi-layer: build.rs turns it
// into the `export_fmu!(Model)` macro (with `type FmuModel = Model;` and
// `fmi_layer::` read as `$crate::`), and every body forwards to the
// generic implementation in `fmi_layer::api`. The boundary there
// (`with_instance`) checks pointers and call order and catches panics.
//
// Safety: every function is called by an FMI master, which must pass the
// pointers and lengths the FMI 2.0 standard describes; NULL pointers are
// detected and answered with fmi2Error (or NULL from fmi2Instantiate).

use fmi_layer::export::{Func, api, me, size_t};
#[allow(unused_imports)]
use fmi_layer::types::*;

/// Returns "default".
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String {
    api::get_types_platform()
}

/// Returns "2.0".
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> fmi2String {
    api::get_version()
}

/// # Safety
/// `categories` must hold `nCategories` C strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: size_t,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::set_debug_logging::<FmuModel, _>(
            Func::SetDebugLogging,
            c,
            loggingOn,
            nCategories,
            categories,
        )
    }
}

/// # Safety
/// Strings must be NULL or NUL-terminated; `functions` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::instantiate::<FmuModel>(
            instanceName,
            fmuType,
            fmuGUID,
            fmuResourceLocation,
            functions,
            visible,
            loggingOn,
        )
    }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::free_instance::<FmuModel, _>(Func::FreeInstance, c) }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::setup_experiment::<FmuModel>(
            c,
            toleranceDefined,
            tolerance,
            startTime,
            stopTimeDefined,
            stopTime,
        )
    }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::enter_initialization_mode::<FmuModel>(c) }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::exit_initialization_mode::<FmuModel, _>(Func::ExitInitializationMode, c) }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::terminate::<FmuModel, _>(Func::Terminate, c) }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::reset::<FmuModel, _>(Func::Reset, c) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_real::<FmuModel, _>(Func::GetReal, c, vr, nvr, value) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_integer::<FmuModel, _>(Func::GetInteger, c, vr, nvr, value) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_boolean::<FmuModel>(c, vr, nvr, value) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_string::<FmuModel, _>(Func::GetString, c, vr, nvr, value) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::set_real::<FmuModel, _>(Func::SetReal, c, vr, nvr, value) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::set_integer::<FmuModel, _>(Func::SetInteger, c, vr, nvr, value) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::set_boolean::<FmuModel>(c, vr, nvr, value) }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::set_string::<FmuModel, _>(Func::SetString, c, vr, nvr, value) }
}

/// # Safety
/// `FMUstate` must be NULL or point to NULL or to a state of this instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_fmu_state::<FmuModel, _>(Func::GetFMUstate, c, FMUstate) }
}

/// # Safety
/// `c` must be NULL or a live instance; any `FMUstate` value is checked.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::set_fmu_state::<FmuModel, _>(Func::SetFMUstate, c, FMUstate) }
}

/// # Safety
/// `FMUstate` must be NULL or a valid pointer to a state pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::free_fmu_state::<FmuModel, _>(Func::FreeFMUstate, c, FMUstate) }
}

/// # Safety
/// `size` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::serialized_fmu_state_size::<FmuModel, _>(
            Func::SerializedFMUstateSize,
            c,
            FMUstate,
            size,
        )
    }
}

/// # Safety
/// `serializedState` must hold `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::serialize_fmu_state::<FmuModel, _>(
            Func::SerializeFMUstate,
            c,
            FMUstate,
            serializedState,
            size,
        )
    }
}

/// # Safety
/// `serializedState` must hold `size` bytes; `FMUstate` as in fmi2GetFMUstate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: size_t,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::deserialize_fmu_state::<FmuModel, _>(
            Func::DeSerializeFMUstate,
            c,
            serializedState,
            size,
            FMUstate,
        )
    }
}

/// fmi2Error with a message unless the model provides directional
/// derivatives (providesDirectionalDerivative).
///
/// # Safety
/// The arrays must hold `nUnknown` and `nKnown` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: size_t,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: size_t,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::get_directional_derivative::<FmuModel>(
            c,
            vUnknown_ref,
            nUnknown,
            vKnown_ref,
            nKnown,
            dvKnown,
            dvUnknown,
        )
    }
}

/// Not offered (canInterpolateInputs="false"): fmi2Error.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: size_t,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::not_offered::<FmuModel, _>(
            c,
            Func::SetRealInputDerivatives,
            "input derivatives are not used (canInterpolateInputs=\"false\"); inputs are held constant over a step",
        )
    }
}

/// Not offered (maxOutputDerivativeOrder="0"): fmi2Error.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: size_t,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::not_offered::<FmuModel, _>(
            c,
            Func::GetRealOutputDerivatives,
            "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")",
        )
    }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::do_step::<FmuModel>(
            c,
            currentCommunicationPoint,
            communicationStepSize,
            noSetFMUStatePriorToCurrentPoint,
        )
    }
}

/// Steps are synchronous, so there is never a step to cancel: fmi2Error.
///
/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::cancel_step::<FmuModel>(c) }
}

/// # Safety
/// `value` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_status::<FmuModel, fmi2Status>(c, Func::GetStatus, s, value, |_, _| None) }
}

/// # Safety
/// `value` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_status::<FmuModel, _>(c, Func::GetRealStatus, s, value, api::real_status) }
}

/// # Safety
/// `value` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::get_status::<FmuModel, fmi2Integer>(c, Func::GetIntegerStatus, s, value, |_, _| None)
    }
}

/// # Safety
/// `value` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::get_status::<FmuModel, _>(c, Func::GetBooleanStatus, s, value, api::boolean_status)
    }
}

/// # Safety
/// `value` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::get_status::<FmuModel, fmi2String>(c, Func::GetStringStatus, s, value, |_, _| None)
    }
}

// ------------------------------------------------------------ Model Exchange
// (fmi2Error with a message on a Co-Simulation instance; fmi2Instantiate
// refuses fmi2ModelExchange for a model without Model Exchange.)

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::set_time::<FmuModel, _>(Func::SetTime, c, time) }
}

/// # Safety
/// `x` must hold `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: size_t,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::set_continuous_states::<FmuModel, _>(Func::SetContinuousStates, c, x, nx) }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::enter_event_mode::<FmuModel, _>(Func::EnterEventMode, c) }
}

/// # Safety
/// `fmi2eventInfo` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    fmi2eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::new_discrete_states::<FmuModel>(c, fmi2eventInfo) }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::enter_continuous_time_mode::<FmuModel, _>(Func::EnterContinuousTimeMode, c) }
}

/// # Safety
/// `enterEventMode` and `terminateSimulation` must be NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::completed_integrator_step::<FmuModel>(
            c,
            noSetFMUStatePriorToCurrentPoint,
            enterEventMode,
            terminateSimulation,
        )
    }
}

/// # Safety
/// `derivatives` must hold `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::get_derivatives::<FmuModel, _>(Func::GetDerivatives, c, derivatives, nx) }
}

/// # Safety
/// `eventIndicators` must hold `ni` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: size_t,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::get_event_indicators::<FmuModel, _>(Func::GetEventIndicators, c, eventIndicators, ni)
    }
}

/// # Safety
/// `x` must hold `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::get_continuous_states::<FmuModel, _>(Func::GetContinuousStates, c, x, nx) }
}

/// # Safety
/// `x_nominal` must hold `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::get_nominals::<FmuModel, _>(Func::GetNominalsOfContinuousStates, c, x_nominal, nx)
    }
}
