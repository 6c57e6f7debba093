//! The FMI 3.0 C types, written by hand after `fmi3PlatformTypes.h` and
//! `fmi3FunctionTypes.h`. `fmi3Boolean` is C's `bool`; values that arrive
//! from the master are read as bytes ([`fmi3Boolean`] is `u8` here), so a
//! byte other than 0 or 1 is an answerable input, not undefined behaviour.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub use crate::status::Status;
use libc::{c_char, c_void, size_t};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C99 `bool`, one byte.
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C99 `bool`, one byte.
pub type fmi3Clock = u8;
/// `fmi3IntervalQualifier`, a C enum.
pub type fmi3IntervalQualifier = libc::c_int;

pub const fmi3True: fmi3Boolean = 1;
pub const fmi3False: fmi3Boolean = 0;

/// `fmi3Status`: the layer's [`Status`], whose codes are FMI 3.0's.
pub type fmi3Status = Status;
pub const fmi3OK: fmi3Status = Status::OK;
pub const fmi3Warning: fmi3Status = Status::Warning;
pub const fmi3Discard: fmi3Status = Status::Discard;
pub const fmi3Error: fmi3Status = Status::Error;
pub const fmi3Fatal: fmi3Status = Status::Fatal;

/// `fmi3LogMessageCallback`.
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

/// The C `bool` of an output argument.
pub fn boolean(b: bool) -> fmi3Boolean {
    if b { fmi3True } else { fmi3False }
}

/// A `size_t` the front writes, as the standard types it.
pub type Size = size_t;
