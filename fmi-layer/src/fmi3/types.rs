//! The FMI 3.0 C types, written by hand after `fmi3PlatformTypes.h` and
//! `fmi3FunctionTypes.h`. `fmi3Boolean` is C's `bool`; values that arrive
//! from the master are read as bytes ([`fmi3Boolean`] is `u8` here), so a
//! byte other than 0 or 1 is an answerable input, not undefined behaviour.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub use crate::status::Status;
use libc::{c_char, c_void, size_t};

/// `fmi3Instance`: FMI 3.0's opaque pointer to an instance, returned by fmi3Instantiate*.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: FMI 3.0's opaque pointer to the master's context, passed back to its
/// callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: FMI 3.0's opaque pointer to a saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`: FMI 3.0's `uint32_t` that names a variable.
pub type fmi3ValueReference = u32;
/// `fmi3Float32`: FMI 3.0's `float`.
pub type fmi3Float32 = f32;
/// `fmi3Float64`: FMI 3.0's `double` (FMI 2.0's `fmi2Real`).
pub type fmi3Float64 = f64;
/// `fmi3Int8`: FMI 3.0's `int8_t`.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`: FMI 3.0's `uint8_t`.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`: FMI 3.0's `int16_t`.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`: FMI 3.0's `uint16_t`.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`: FMI 3.0's `int32_t` (FMI 2.0's `fmi2Integer`).
pub type fmi3Int32 = i32;
/// `fmi3UInt32`: FMI 3.0's `uint32_t`.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`: FMI 3.0's `int64_t`.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`: FMI 3.0's `uint64_t`.
pub type fmi3UInt64 = u64;
/// `fmi3Boolean`: FMI 3.0's C99 `bool`, one byte.
pub type fmi3Boolean = u8;
/// `fmi3Char`: FMI 3.0's `char`.
pub type fmi3Char = c_char;
/// `fmi3String`: FMI 3.0's `const char*`, a NUL-terminated UTF-8 string.
pub type fmi3String = *const fmi3Char;
/// `fmi3Byte`: FMI 3.0's `uint8_t` of binary values and serialized FMU states.
pub type fmi3Byte = u8;
/// `fmi3Binary`: FMI 3.0's `const uint8_t*` to a binary value (its size passed beside it).
pub type fmi3Binary = *const fmi3Byte;
/// `fmi3Clock`: FMI 3.0's clock value, a C99 `bool`, one byte (no clocks are
/// offered).
pub type fmi3Clock = u8;
/// `fmi3IntervalQualifier`, a C enum: what fmi3GetIntervalDecimal says of a
/// clock's interval (no clocks are offered).
pub type fmi3IntervalQualifier = libc::c_int;

/// `fmi3True`: FMI 3.0's `true`, 1.
pub const fmi3True: fmi3Boolean = 1;
/// `fmi3False`: FMI 3.0's `false`, 0.
pub const fmi3False: fmi3Boolean = 0;

/// `fmi3Status`: the layer's [`Status`], whose codes are FMI 3.0's.
pub type fmi3Status = Status;
/// `fmi3OK`: the call succeeded.
pub const fmi3OK: fmi3Status = Status::OK;
/// `fmi3Warning`: the call succeeded, with a warning that was logged.
pub const fmi3Warning: fmi3Status = Status::Warning;
/// `fmi3Discard`: the result is to be discarded (a step the FMU could not complete); the instance
/// can go on.
pub const fmi3Discard: fmi3Status = Status::Discard;
/// `fmi3Error`: the call failed; the instance can only be reset, freed or set to a saved FMU state.
pub const fmi3Error: fmi3Status = Status::Error;
/// `fmi3Fatal`: the model computations are irreparably broken, for every instance.
pub const fmi3Fatal: fmi3Status = Status::Fatal;

/// `fmi3LogMessageCallback`: the master's logger, given at fmi3Instantiate*.
pub type fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        status: libc::c_int,
        category: fmi3String,
        message: fmi3String,
    ),
>;

/// `fmi3IntermediateUpdateCallback` (never called: intermediate update is
/// not offered).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        intermediateUpdateTime: fmi3Float64,
        intermediateVariableSetRequested: fmi3Boolean,
        intermediateVariableGetAllowed: fmi3Boolean,
        intermediateStepFinished: fmi3Boolean,
        canReturnEarly: fmi3Boolean,
        earlyReturnRequested: *mut fmi3Boolean,
        earlyReturnTime: *mut fmi3Float64,
    ),
>;

/// `fmi3ClockUpdateCallback` (never called: no clocks).
pub type fmi3ClockUpdateCallback =
    Option<unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment)>;

/// `fmi3LockPreemptionCallback` (Scheduled Execution, not offered).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (Scheduled Execution, not offered).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// The [`fmi3Boolean`] of an output argument: [`fmi3True`] or [`fmi3False`].
pub fn boolean(b: bool) -> fmi3Boolean {
    if b { fmi3True } else { fmi3False }
}

/// `size_t`: the sizes and counts of FMI 3.0's array arguments (`nValues`,
/// `nValueReferences`, a binary's size).
pub type Size = size_t;
