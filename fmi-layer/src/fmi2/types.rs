//! The FMI 2.0 C types, written by hand after `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h`. Enums that arrive *from* the master are plain C ints
//! and are converted with `TryFrom`, so an out-of-range value is an error, not UB.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub use crate::status::Status;
use libc::{c_char, c_int, c_uint, c_void, size_t};

/// `fmi2Component`: FMI 2.0's opaque pointer to an instance, returned by fmi2Instantiate.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: FMI 2.0's opaque pointer to the master's context, passed back to its
/// callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: FMI 2.0's opaque pointer to a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`: FMI 2.0's `unsigned int` that names a variable.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`: FMI 2.0's `double`.
pub type fmi2Real = f64;
/// `fmi2Integer`: FMI 2.0's `int`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean`: FMI 2.0's `int` boolean ([`fmi2True`] or [`fmi2False`]).
pub type fmi2Boolean = c_int;
/// `fmi2Char`: FMI 2.0's `char`.
pub type fmi2Char = c_char;
/// `fmi2String`: FMI 2.0's `const char*`, a NUL-terminated string.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`: FMI 2.0's `char` of a serialized FMU state.
pub type fmi2Byte = c_char;

/// `fmi2Type` and `fmi2StatusKind` as they cross the ABI: plain C ints.
pub type fmi2Type = c_int;
/// `fmi2StatusKind` (the argument of fmi2Get*Status), a C int; see [`Fmi2StatusKind`].
pub type fmi2StatusKind = c_int;

/// `fmi2True`: FMI 2.0's true, 1.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`: FMI 2.0's false, 0.
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2Status`: the layer's [`Status`], whose codes are FMI 2.0's.
pub type fmi2Status = Status;
/// `fmi2OK`: the call succeeded.
pub const fmi2OK: fmi2Status = Status::OK;
/// `fmi2Warning`: the call succeeded, with a warning that was logged.
pub const fmi2Warning: fmi2Status = Status::Warning;
/// `fmi2Discard`: the result is to be discarded (a step the FMU could not complete); the instance
/// can go on.
pub const fmi2Discard: fmi2Status = Status::Discard;
/// `fmi2Error`: the call failed; the instance may only be reset, freed or have its state read.
pub const fmi2Error: fmi2Status = Status::Error;
/// `fmi2Fatal`: the model computations are irreparably broken, for every instance.
pub const fmi2Fatal: fmi2Status = Status::Fatal;
/// `fmi2Pending`: an asynchronous fmi2DoStep still runs (never returned here: steps are
/// synchronous).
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
    /// Another fmi2NewDiscreteStates call is needed (event iteration goes on).
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The model asks the master to stop the simulation.
    pub terminateSimulation: fmi2Boolean,
    /// The nominal values of the continuous states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// The continuous states were changed (re-initialized) by the event.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// Whether [`fmi2EventInfo::nextEventTime`] holds a time event.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The time of the next time event, if [`fmi2EventInfo::nextEventTimeDefined`].
    pub nextEventTime: fmi2Real,
}

/// `fmi2Type`, as received from the master.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2Type {
    /// `fmi2ModelExchange` (0): the master integrates the model.
    ModelExchange,
    /// `fmi2CoSimulation` (1): the FMU steps itself.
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
    /// `fmi2DoStepStatus` (0): the status of an asynchronous fmi2DoStep.
    DoStepStatus,
    /// `fmi2PendingStatus` (1): what a pending fmi2DoStep is doing.
    PendingStatus,
    /// `fmi2LastSuccessfulTime` (2): the time the last fmi2DoStep reached.
    LastSuccessfulTime,
    /// `fmi2Terminated` (3): whether the FMU asks the master to stop.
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
/// `fmi2CallbackAllocateMemory`: the master's `calloc` (the layer allocates with Rust's allocator
/// and does not call it).
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: size_t, size: size_t) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`: the master's `free`, the partner of [`fmi2CallbackAllocateMemory`].
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
/// `fmi2StepFinished`: the master's callback for an asynchronous fmi2DoStep (never called: steps
/// are synchronous).
pub type fmi2StepFinished =
    Option<unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: c_int)>;

/// `fmi2CallbackFunctions`, laid out exactly as in `fmi2FunctionTypes.h`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// The master's logger; required (fmi2Instantiate returns NULL without one).
    pub logger: fmi2CallbackLogger,
    /// The master's allocator.
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// The master's deallocator.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// The callback of an asynchronous fmi2DoStep (may be absent).
    pub stepFinished: fmi2StepFinished,
    /// The master's pointer, passed back as the logger's first argument.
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
