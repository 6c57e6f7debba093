// The FMI 3.0 C ABI (Co-Simulation and Model Exchange), written out literally so that cbindgen
// sees every symbol. It is not a module of fmi-layer: build.rs turns it
// into the FMI 3.0 half of the `export_fmu!(Model)` macro (with
// `type FmuModel = Model;` and `fmi_layer::` read as `$crate::`). Every
// body forwards to the generic bodies: `fmi3` (what differs from FMI 2.0)
// or the shared ones with this front's function names. The boundary there
// (`with_instance`) checks pointers and call order and catches panics.
//
// Safety: every function is called by an FMI master, which must pass the
// pointers and lengths the FMI 3.0 standard describes; NULL pointers are
// detected and answered with fmi3Error (or NULL from the instantiation
// functions).

use fmi_layer::export::fmi3::{Func, Type, api, api3, me};
use fmi_layer::export::{c_int, size_t};
#[allow(unused_imports)]
use fmi_layer::fmi3::types::*;

/// Returns "3.0".
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> fmi3String {
    c"3.0".as_ptr()
}

/// Turns debug logging on or off, for all or the named categories.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: size_t,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::set_debug_logging::<FmuModel, _>(
            Func::SetDebugLogging,
            instance,
            loggingOn as c_int,
            nCategories,
            categories,
        )
    }
}

/// A Model Exchange instance, or NULL with a message.
///
/// # Safety
/// Strings must be NULL or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (resourcePath, visible);
        api3::instantiate::<FmuModel>(
            api3::Instantiation {
                instance_name: instanceName,
                token: instantiationToken,
                logging_on: loggingOn,
                environment: instanceEnvironment,
                log_message: logMessage,
            },
            api3::Interface::ModelExchange,
            None,
        )
    }
}

/// A Co-Simulation instance, or NULL with a message.
///
/// # Safety
/// Strings must be NULL or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: size_t,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (
            resourcePath,
            visible,
            earlyReturnAllowed,
            requiredIntermediateVariables,
            intermediateUpdate,
        );
        api3::instantiate::<FmuModel>(
            api3::Instantiation {
                instance_name: instanceName,
                token: instantiationToken,
                logging_on: loggingOn,
                environment: instanceEnvironment,
                log_message: logMessage,
            },
            api3::Interface::CoSimulation,
            api3::co_simulation_refusal(eventModeUsed, nRequiredIntermediateVariables),
        )
    }
}

/// Not offered: NULL, with a message.
///
/// # Safety
/// `logMessage` must be NULL or a valid callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (
            instanceName,
            instantiationToken,
            resourcePath,
            visible,
            loggingOn,
            clockUpdate,
            lockPreemption,
            unlockPreemption,
        );
        api3::instantiate_scheduled_execution(instanceEnvironment, logMessage)
    }
}

/// Frees the instance; NULL is ignored.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::free_instance::<FmuModel, _>(Func::FreeInstance, instance) }
}

/// The experiment, and Initialization Mode.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::enter_initialization_mode::<FmuModel>(
            instance,
            toleranceDefined,
            tolerance,
            startTime,
            stopTimeDefined,
            stopTime,
        )
    }
}

/// Checks the parameters and starts the simulation.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::exit_initialization_mode::<FmuModel, _>(Func::ExitInitializationMode, instance) }
}

/// Event Mode (Model Exchange only).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api3::enter_event_mode::<FmuModel>(instance) }
}

/// Terminated.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::terminate::<FmuModel, _>(Func::Terminate, instance) }
}

/// Back to the freshly instantiated condition.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::reset::<FmuModel, _>(Func::Reset, instance) }
}

/// This FMU has no Float32 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Float32,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetFloat32,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3Float32>(Type::Float32),
        )
    }
}

/// Reads Float64 variables.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Float64,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get_float64::<FmuModel>(instance, valueReferences, nValueReferences, values, nValues)
    }
}

/// This FMU has no Int8 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Int8,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetInt8,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3Int8>(Type::Int8),
        )
    }
}

/// This FMU has no UInt8 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3UInt8,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetUInt8,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3UInt8>(Type::UInt8),
        )
    }
}

/// This FMU has no Int16 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Int16,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetInt16,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3Int16>(Type::Int16),
        )
    }
}

/// This FMU has no UInt16 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3UInt16,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetUInt16,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3UInt16>(Type::UInt16),
        )
    }
}

/// Reads Int32 variables.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Int32,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetInt32,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_int32::<FmuModel>,
        )
    }
}

/// This FMU has no UInt32 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3UInt32,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetUInt32,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3UInt32>(Type::UInt32),
        )
    }
}

/// Reads Int64 variables.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Int64,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetInt64,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_int64::<FmuModel>,
        )
    }
}

/// This FMU has no UInt64 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3UInt64,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetUInt64,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3UInt64>(Type::UInt64),
        )
    }
}

/// Reads Boolean variables.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Boolean,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetBoolean,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_boolean::<FmuModel>,
        )
    }
}

/// This FMU has no String variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3String,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get::<FmuModel, _>(
            instance,
            Func::GetString,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::read_none::<FmuModel, fmi3String>(Type::String),
        )
    }
}

/// This FMU has no Binary variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    valueSizes: *mut size_t,
    values: *mut fmi3Binary,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = valueSizes;
        api3::none::<FmuModel>(
            instance,
            Func::GetBinary,
            Type::Binary,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// This FMU has no clocks: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *mut fmi3Clock,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::GetClock,
            Type::Clock,
            valueReferences,
            nValueReferences,
            values.is_null(),
            None,
        )
    }
}

/// This FMU has no Float32 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Float32,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetFloat32,
            Type::Float32,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// Writes Float64 variables; a refused value changes nothing.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Float64,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::set_float64::<FmuModel>(instance, valueReferences, nValueReferences, values, nValues)
    }
}

/// This FMU has no Int8 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Int8,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetInt8,
            Type::Int8,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// This FMU has no UInt8 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3UInt8,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetUInt8,
            Type::UInt8,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// This FMU has no Int16 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Int16,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetInt16,
            Type::Int16,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// This FMU has no UInt16 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3UInt16,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetUInt16,
            Type::UInt16,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// Writes Int32 variables; a refused value changes nothing.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Int32,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::set::<FmuModel, fmi3Int32>(
            instance,
            Func::SetInt32,
            Type::Int32,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::any::<FmuModel, fmi3Int32>,
            api3::apply_int32::<FmuModel>,
        )
    }
}

/// This FMU has no UInt32 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3UInt32,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetUInt32,
            Type::UInt32,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// Writes Int64 variables; a refused value changes nothing.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Int64,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::set::<FmuModel, fmi3Int64>(
            instance,
            Func::SetInt64,
            Type::Int64,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::enumeration_item::<FmuModel>,
            api3::apply_int64::<FmuModel>,
        )
    }
}

/// This FMU has no UInt64 variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3UInt64,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetUInt64,
            Type::UInt64,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// Writes Boolean variables; a refused value changes nothing.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Boolean,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::set::<FmuModel, fmi3Boolean>(
            instance,
            Func::SetBoolean,
            Type::Boolean,
            valueReferences,
            nValueReferences,
            values,
            nValues,
            api3::bool_byte::<FmuModel>,
            api3::apply_boolean::<FmuModel>,
        )
    }
}

/// This FMU has no String variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3String,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetString,
            Type::String,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// This FMU has no Binary variables: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    valueSizes: *const size_t,
    values: *const fmi3Binary,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = valueSizes;
        api3::none::<FmuModel>(
            instance,
            Func::SetBinary,
            Type::Binary,
            valueReferences,
            nValueReferences,
            values.is_null(),
            Some(nValues),
        )
    }
}

/// This FMU has no clocks: refuses any value reference.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    values: *const fmi3Clock,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::none::<FmuModel>(
            instance,
            Func::SetClock,
            Type::Clock,
            valueReferences,
            nValueReferences,
            values.is_null(),
            None,
        )
    }
}

/// Not offered (providesPerElementDependencies="false"; the dependencies are in the modelDescription).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReference, nDependencies);
        api3::not_offered::<FmuModel>(
            instance,
            Func::GetNumberOfVariableDependencies,
            api3::NO_DEPENDENCIES,
        )
    }
}

/// Not offered (providesPerElementDependencies="false").
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut size_t,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut size_t,
    dependencyKinds: *mut c_int,
    nDependencies: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (
            dependent,
            elementIndicesOfDependent,
            independents,
            elementIndicesOfIndependents,
            dependencyKinds,
            nDependencies,
        );
        api3::not_offered::<FmuModel>(
            instance,
            Func::GetVariableDependencies,
            api3::NO_DEPENDENCIES,
        )
    }
}

/// Saves the instance's state (a new one if `*FMUState` is NULL).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::get_fmu_state::<FmuModel, _>(Func::GetFMUState, instance, FMUState) }
}

/// Restores a state of this instance.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::set_fmu_state::<FmuModel, _>(Func::SetFMUState, instance, FMUState) }
}

/// Frees a state of this instance.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api::free_fmu_state::<FmuModel, _>(Func::FreeFMUState, instance, FMUState) }
}

/// The size of a serialized state.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::serialized_fmu_state_size::<FmuModel, _>(
            Func::SerializedFMUStateSize,
            instance,
            FMUState,
            size,
        )
    }
}

/// Serializes a state (versioned, checksummed).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::serialize_fmu_state::<FmuModel, _>(
            Func::SerializeFMUState,
            instance,
            FMUState,
            serializedState.cast(),
            size,
        )
    }
}

/// Reads a serialized state; anything else is refused.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: size_t,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api::deserialize_fmu_state::<FmuModel, _>(
            Func::DeserializeFMUState,
            instance,
            serializedState.cast(),
            size,
            FMUState,
        )
    }
}

/// `sensitivity = J · seed`, from the model's analytic Jacobian.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: size_t,
    knowns: *const fmi3ValueReference,
    nKnowns: size_t,
    seed: *const fmi3Float64,
    nSeed: size_t,
    sensitivity: *mut fmi3Float64,
    nSensitivity: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::derivative::<FmuModel>(
            instance,
            false,
            unknowns,
            nUnknowns,
            knowns,
            nKnowns,
            seed,
            nSeed,
            sensitivity,
            nSensitivity,
        )
    }
}

/// `sensitivity = Jᵀ · seed`, from the model's analytic Jacobian.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: size_t,
    knowns: *const fmi3ValueReference,
    nKnowns: size_t,
    seed: *const fmi3Float64,
    nSeed: size_t,
    sensitivity: *mut fmi3Float64,
    nSensitivity: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::derivative::<FmuModel>(
            instance,
            true,
            unknowns,
            nUnknowns,
            knowns,
            nKnowns,
            seed,
            nSeed,
            sensitivity,
            nSensitivity,
        )
    }
}

/// Not offered: this FMU has no structural parameters.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::not_offered::<FmuModel>(
            instance,
            Func::EnterConfigurationMode,
            api3::NO_STRUCTURAL_PARAMETERS,
        )
    }
}

/// Never in Configuration Mode: refused.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::not_offered::<FmuModel>(
            instance,
            Func::ExitConfigurationMode,
            api3::NO_STRUCTURAL_PARAMETERS,
        )
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, intervals, qualifiers);
        api3::not_offered::<FmuModel>(instance, Func::GetIntervalDecimal, api3::NO_CLOCKS)
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (
            valueReferences,
            nValueReferences,
            counters,
            resolutions,
            qualifiers,
        );
        api3::not_offered::<FmuModel>(instance, Func::GetIntervalFraction, api3::NO_CLOCKS)
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, shifts);
        api3::not_offered::<FmuModel>(instance, Func::GetShiftDecimal, api3::NO_CLOCKS)
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, counters, resolutions);
        api3::not_offered::<FmuModel>(instance, Func::GetShiftFraction, api3::NO_CLOCKS)
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    intervals: *const fmi3Float64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, intervals);
        api3::not_offered::<FmuModel>(instance, Func::SetIntervalDecimal, api3::NO_CLOCKS)
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, counters, resolutions);
        api3::not_offered::<FmuModel>(instance, Func::SetIntervalFraction, api3::NO_CLOCKS)
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    shifts: *const fmi3Float64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, shifts);
        api3::not_offered::<FmuModel>(instance, Func::SetShiftDecimal, api3::NO_CLOCKS)
    }
}

/// Not offered: this FMU has no clocks.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, counters, resolutions);
        api3::not_offered::<FmuModel>(instance, Func::SetShiftFraction, api3::NO_CLOCKS)
    }
}

/// Not offered (providesEvaluateDiscreteStates="false").
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::not_offered::<FmuModel>(
            instance,
            Func::EvaluateDiscreteStates,
            api3::NO_EVALUATE_DISCRETE_STATES,
        )
    }
}

/// One step of the model's event iteration.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::update_discrete_states::<FmuModel>(
            instance,
            discreteStatesNeedUpdate,
            terminateSimulation,
            nominalsOfContinuousStatesChanged,
            valuesOfContinuousStatesChanged,
            nextEventTimeDefined,
            nextEventTime,
        )
    }
}

/// Continuous-Time Mode.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::enter_continuous_time_mode::<FmuModel, _>(Func::EnterContinuousTimeMode, instance)
    }
}

/// The end of an integrator step.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::completed_integrator_step::<FmuModel>(
            instance,
            noSetFMUStatePriorToCurrentPoint,
            enterEventMode,
            terminateSimulation,
        )
    }
}

/// Sets the time (finite).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { me::set_time::<FmuModel, _>(Func::SetTime, instance, time) }
}

/// Sets the continuous states (finite).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::set_continuous_states::<FmuModel, _>(
            Func::SetContinuousStates,
            instance,
            continuousStates,
            nContinuousStates,
        )
    }
}

/// The state derivatives.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::get_derivatives::<FmuModel, _>(
            Func::GetContinuousStateDerivatives,
            instance,
            derivatives,
            nContinuousStates,
        )
    }
}

/// The event indicators (none).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::get_event_indicators::<FmuModel, _>(
            Func::GetEventIndicators,
            instance,
            eventIndicators,
            nEventIndicators,
        )
    }
}

/// The continuous states.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::get_continuous_states::<FmuModel, _>(
            Func::GetContinuousStates,
            instance,
            continuousStates,
            nContinuousStates,
        )
    }
}

/// The states' nominal values.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        me::get_nominals::<FmuModel, _>(
            Func::GetNominalsOfContinuousStates,
            instance,
            nominals,
            nContinuousStates,
        )
    }
}

/// The number of event indicators.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get_number::<FmuModel>(instance, Func::GetNumberOfEventIndicators, nEventIndicators)
    }
}

/// The number of continuous states.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::get_number::<FmuModel>(
            instance,
            Func::GetNumberOfContinuousStates,
            nContinuousStates,
        )
    }
}

/// Step Mode (from Event Mode, which this FMU does not use in Co-Simulation).
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe { api3::enter_step_mode::<FmuModel>(instance) }
}

/// Not offered (maxOutputDerivativeOrder="0").
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: size_t,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: size_t,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (valueReferences, nValueReferences, orders, values, nValues);
        api3::not_offered::<FmuModel>(
            instance,
            Func::GetOutputDerivatives,
            api3::NO_OUTPUT_DERIVATIVES,
        )
    }
}

/// One communication step; never returns early.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        api3::do_step::<FmuModel>(
            instance,
            currentCommunicationPoint,
            communicationStepSize,
            noSetFMUStatePriorToCurrentPoint,
            eventHandlingNeeded,
            terminateSimulation,
            earlyReturn,
            lastSuccessfulTime,
        )
    }
}

/// Scheduled Execution is not offered.
///
/// # Safety
/// `instance` must be NULL or a live instance; arrays as the standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status {
    // SAFETY: the master passes what this function's contract (above) asks.
    unsafe {
        let _ = (clockReference, activationTime);
        api3::not_offered::<FmuModel>(
            instance,
            Func::ActivateModelPartition,
            api3::NO_SCHEDULED_EXECUTION,
        )
    }
}
