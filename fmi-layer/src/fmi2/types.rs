//! The FMI 2.0 C types, written by hand after `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h`. Enums that arrive *from* the master are plain C ints
//! and are converted with `TryFrom`, so an out-of-range value is an error, not UB.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub use crate::status::Status;
use libc::{c_char, c_int, c_uint, c_void, size_t};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

/// `fmi2Type` and `fmi2StatusKind` as they cross the ABI: plain C ints.
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2Status`: the layer's [`Status`], whose codes are FMI 2.0's.
pub type fmi2Status = Status;
pub const fmi2OK: fmi2Status = Status::OK;
pub const fmi2Warning: fmi2Status = Status::Warning;
pub const fmi2Discard: fmi2Status = Status::Discard;
pub const fmi2Error: fmi2Status = Status::Error;
pub const fmi2Fatal: fmi2Status = Status::Fatal;
pub const fmi2Pending: fmi2Status = Status::Pending;

/// The name FMI 2.0 gives a status, for log messages.
pub fn status_name(s: Status) -> &'static str {
    match s {
        Status::OK => "fmi2OK",
        Status::Warning => "fmi2Warning",
        Status::Discard => "fmi2Discard",
        Status::Error => "fmi2Error",
        Status::Fatal => "fmi2Fatal",
        Status::Pending => "fmi2Pending",
    }
}

/// `fmi2EventInfo`, filled by fmi2NewDiscreteStates.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct fmi2EventInfo {
    pub newDiscreteStatesNeeded: fmi2Boolean,
    pub terminateSimulation: fmi2Boolean,
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    pub nextEventTimeDefined: fmi2Boolean,
    pub nextEventTime: fmi2Real,
}

/// `fmi2Type`, as received from the master.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2Type {
    ModelExchange,
    CoSimulation,
}

impl TryFrom<c_int> for Fmi2Type {
    type Error = c_int;
    fn try_from(v: c_int) -> Result<Self, c_int> {
        match v {
            0 => Ok(Fmi2Type::ModelExchange),
            1 => Ok(Fmi2Type::CoSimulation),
            other => Err(other),
        }
    }
}

/// `fmi2StatusKind`, as received from the master.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl TryFrom<c_int> for Fmi2StatusKind {
    type Error = c_int;
    fn try_from(v: c_int) -> Result<Self, c_int> {
        match v {
            0 => Ok(Fmi2StatusKind::DoStepStatus),
            1 => Ok(Fmi2StatusKind::PendingStatus),
            2 => Ok(Fmi2StatusKind::LastSuccessfulTime),
            3 => Ok(Fmi2StatusKind::Terminated),
            other => Err(other),
        }
    }
}

/// `fmi2CallbackLogger`: variadic; we always call it as `(…, "%s", text)`.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: c_int,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: size_t, size: size_t) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type fmi2StepFinished =
    Option<unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: c_int)>;

/// `fmi2CallbackFunctions`, laid out exactly as in `fmi2FunctionTypes.h`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enums_from_c_ints_reject_out_of_range() {
        assert_eq!(Fmi2Type::try_from(1), Ok(Fmi2Type::CoSimulation));
        assert_eq!(Fmi2Type::try_from(2), Err(2));
        assert_eq!(Fmi2Type::try_from(-1), Err(-1));
        assert_eq!(
            Fmi2StatusKind::try_from(2),
            Ok(Fmi2StatusKind::LastSuccessfulTime)
        );
        assert_eq!(Fmi2StatusKind::try_from(4), Err(4));
    }
}
