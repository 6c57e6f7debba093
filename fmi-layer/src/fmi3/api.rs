//! The generic bodies of the FMI 3.0 functions that differ from FMI 2.0:
//! instantiation, the experiment in fmi3EnterInitializationMode, the typed
//! getters and setters (with `nValues`, the Int64 Enumerations and the
//! independent variable `time`), fmi3DoStep with its outputs, the
//! directional and adjoint derivatives, and Model Exchange's event
//! functions. Everything else forwards to the shared bodies in
//! `fmi2::api` and `fmi2::me` with this front's function names; the
//! exported C symbols (`c_api.rs`) forward here.
//!
//! # Safety
//! As for FMI 2.0: every function checks the pointers it is given for
//! NULL; beyond that the master must pass pointers valid for the lengths it
//! states, as the FMI 3.0 standard requires.

pub use super::machine::Interface;
use super::machine::{Func, MachineState};
use super::types::*;
use crate::fmi2::api::{
    c_str, enter, get_one_real, in_slice, out_slice, set_all, set_experiment, set_one_input, step,
};
use crate::fmi2::me::{Seeded, completed_step, directional, discrete_update};
use crate::guid::identity;
use crate::instance::{Fail, Instance, error, with_instance};
use crate::logging::{LogCtx, Logger};
use crate::model::Model;
use crate::table::{Kind, Variable};
use libc::size_t;
use std::ffi::{CStr, CString};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

/// The value reference of the independent variable `time`, which FMI 3.0
/// requires (it is not in the table, and FMI 2.0 does not declare it):
/// i32::MAX, out of the way of the table's positions.
pub const TIME_VR: u32 = 2_147_483_647;

// ---------------------------------------------------------- instantiation

/// The arguments every fmi3Instantiate* shares.
pub struct Instantiation {
    /// `instanceName`: the instance's name, for log messages.
    pub instance_name: fmi3String,
    /// `instantiationToken`: must match the modelDescription's.
    pub token: fmi3String,
    /// `loggingOn`: whether debug logging starts enabled.
    pub logging_on: fmi3Boolean,
    /// `instanceEnvironment`: the master's pointer, passed back to its logger.
    pub environment: fmi3InstanceEnvironment,
    /// `logMessage`: the master's logger.
    pub log_message: fmi3LogMessageCallback,
}

/// fmi3InstantiateCoSimulation and fmi3InstantiateModelExchange: a new
/// instance, or NULL with a message naming the problem. `refusal` is a
/// reason of the caller's to refuse (an option this FMU does not offer).
///
/// # Safety
/// Pointer arguments must be NULL or valid C strings.
pub unsafe fn instantiate<M: Model>(
    a: Instantiation,
    interface: Interface,
    refusal: Option<String>,
) -> fmi3Instance {
    let body = || -> fmi3Instance {
        let info = M::info();
        let name = if a.instance_name.is_null() {
            String::new()
        } else {
            // SAFETY: non-null, NUL-terminated per the standard.
            unsafe { CStr::from_ptr(a.instance_name) }
                .to_string_lossy()
                .into_owned()
        };
        let categories: Vec<&'static str> = info.all_log_categories().map(|(n, _)| n).collect();
        let logger = Logger::Fmi3 {
            log_message: a.log_message,
            environment: a.environment,
        };
        let on = a.logging_on != fmi3False;
        let log = LogCtx::new(
            logger,
            CString::new(name.clone()).unwrap_or_default(),
            categories,
            on,
        );
        let function = match interface {
            Interface::ModelExchange => "fmi3InstantiateModelExchange",
            _ => "fmi3InstantiateCoSimulation",
        };
        let refuse = |msg: String| -> fmi3Instance {
            log.send(fmi3Error, "logStatusError", &format!("{function}: {msg}"));
            ptr::null_mut()
        };
        if name.trim().is_empty() {
            return refuse("instanceName is NULL or empty".into());
        }
        let id = identity::<M>();
        let expected = id.guid;
        // SAFETY: NULL is handled by c_str.
        match unsafe { c_str(a.token, "instantiationToken") } {
            Ok(g) if g == expected.as_str() => {}
            Ok(g) => {
                return refuse(format!(
                    "instantiationToken mismatch: the master passed '{g}', this binary is '{expected}'"
                ));
            }
            Err(f) => return refuse(f.message),
        }
        if interface == Interface::ModelExchange && !M::MODEL_EXCHANGE {
            return refuse("this FMU supports Co-Simulation only".into());
        }
        if let Some(why) = refusal {
            return refuse(why);
        }
        if !id.table_ok {
            // The reason, computed again only here.
            let e = info.check().err().unwrap_or_default();
            return refuse(format!("internal variable table error: {e}"));
        }
        let mut inst = Instance::<M>::new(log, on, id, interface);
        inst.version = crate::machine::Version::Fmi3;
        if inst.log.tracing() {
            inst.log.send(fmi3OK, "logAll", function);
        }
        Box::into_raw(Box::new(inst)) as fmi3Instance
    };
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(ptr::null_mut())
}

/// fmi3InstantiateScheduledExecution: not offered, so NULL, with a message.
///
/// # Safety
/// `instance_name` must be NULL or a C string.
pub unsafe fn instantiate_scheduled_execution(
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let logger = Logger::Fmi3 {
        log_message,
        environment,
    };
    let log = LogCtx::new(logger, CString::default(), Vec::new(), false);
    log.send(
        fmi3Error,
        "logStatusError",
        "fmi3InstantiateScheduledExecution: this FMU offers Co-Simulation and \
         Model Exchange only, not Scheduled Execution",
    );
    ptr::null_mut()
}

// --------------------------------------------------------- initialization

/// fmi3EnterInitializationMode: the experiment (FMI 2.0's
/// fmi2SetupExperiment) and the change to Initialization Mode.
///
/// # Safety
/// `c` must be NULL or a live instance.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    let tol = (tolerance_defined != fmi3False).then_some(tolerance);
    let stop = (stop_time_defined != fmi3False).then_some(stop_time);
    let (func, next) = (
        Func::EnterInitializationMode,
        MachineState::InitializationMode,
    );
    // SAFETY: the caller's contract is the shared body's.
    unsafe { set_experiment::<M, _>(func, c, tol, start_time, stop, Some(next)) }
}

/// fmi3EnterEventMode: from Continuous-Time Mode in Model Exchange; a
/// Co-Simulation instance has no Event Mode (`hasEventMode="false"`).
///
/// # Safety
/// `c` must be NULL or a live instance.
pub unsafe fn enter_event_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, Func::EnterEventMode, |inst| {
        if inst.interface != Interface::ModelExchange {
            return Err(error(
                "this FMU has no Event Mode in Co-Simulation (hasEventMode=\"false\"; \
                 instantiate with eventModeUsed = false)",
            ));
        }
        inst.sim.state = MachineState::EventMode;
        Ok(fmi3OK)
    })
}

/// fmi3EnterStepMode: Event Mode to Step Mode in Co-Simulation (never
/// reached here, since a Co-Simulation instance has no Event Mode).
///
/// # Safety
/// `c` must be NULL or a live instance.
pub unsafe fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: the caller's contract is enter's (module documentation).
    unsafe { enter::<M, _>(Func::EnterStepMode, c, MachineState::StepComplete) }
}

// ------------------------------------------------------------ get and set

/// The FMI 3.0 type of a variable, and the types the C API names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// `fmi3Float32`.
    Float32,
    /// `fmi3Float64`: a table's Real.
    Float64,
    /// `fmi3Int8`.
    Int8,
    /// `fmi3UInt8`.
    UInt8,
    /// `fmi3Int16`.
    Int16,
    /// `fmi3UInt16`.
    UInt16,
    /// `fmi3Int32`: a table's Integer.
    Int32,
    /// `fmi3UInt32`.
    UInt32,
    /// `fmi3Int64`: a table's Enumeration.
    Int64,
    /// `fmi3UInt64`.
    UInt64,
    /// `fmi3Boolean`: a table's Boolean.
    Boolean,
    /// `fmi3String`.
    String,
    /// `fmi3Binary`.
    Binary,
    /// `fmi3Clock`.
    Clock,
}

impl Type {
    /// The type of a table variable: Real is Float64, Integer Int32,
    /// Enumeration Int64 (its values are passed as fmi3Int64).
    pub fn of<M>(v: &Variable<M>) -> Type {
        match v.kind {
            Kind::Real { .. } => Type::Float64,
            Kind::Integer { .. } => Type::Int32,
            Kind::Enumeration { .. } => Type::Int64,
            Kind::Boolean { .. } => Type::Boolean,
        }
    }

    fn article(self) -> &'static str {
        match self {
            Type::Int8 | Type::Int16 | Type::Int32 | Type::Int64 => "an",
            _ => "a",
        }
    }
}

/// The variable with value reference `vr` and FMI 3.0 type `ty`.
#[inline]
pub(crate) fn lookup<M: Model>(vr: u32, ty: Type) -> Result<&'static Variable<M>, Fail> {
    match M::info().variable(vr) {
        Some(v) if Type::of(v) == ty => Ok(v),
        found => Err(lookup_error(vr, ty, found)),
    }
}

/// Why [`lookup`] found no `ty` variable at `vr`.
#[cold]
#[inline(never)]
fn lookup_error<M>(vr: u32, ty: Type, found: Option<&Variable<M>>) -> Fail {
    let want = format!("{} {ty:?}", ty.article());
    match found {
        None if vr == TIME_VR => error(format!(
            "value reference {vr} (time) is a Float64, not {want}"
        )),
        None => error(format!("unknown value reference {vr}")),
        Some(v) => {
            let t = Type::of(v);
            let what = match v.kind {
                Kind::Enumeration { .. } => "an Enumeration (read and written as Int64)".into(),
                _ => format!("{} {t:?}", t.article()),
            };
            error(format!(
                "value reference {vr} ({}) is {what}, not {want}",
                v.name
            ))
        }
    }
}

/// FMI 3.0's `nValues`: for scalar variables, one value per reference.
fn check_n_values(n_values: size_t, nvr: size_t) -> Result<(), Fail> {
    if n_values == nvr {
        Ok(())
    } else {
        Err(error(format!(
            "nValues = {n_values}, but the {nvr} value references name {nvr} scalar variables"
        )))
    }
}

/// Shared shape of the getters: the arrays, `nValues`, and each element
/// through `read`.
///
/// # Safety
/// `c` must be NULL or a live instance; the arrays as the master states.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get<M: Model, T>(
    c: fmi3Instance,
    func: Func,
    vr: *const fmi3ValueReference,
    nvr: size_t,
    value: *mut T,
    n_values: size_t,
    read: impl Fn(u32, &Instance<M>) -> Result<T, Fail>,
) -> fmi3Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        check_n_values(n_values, nvr)?;
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 3.0).
        let vrs = unsafe { in_slice(vr, nvr, "valueReferences") }?;
        // SAFETY: a non-NULL array from the master holds the stated number of writable elements (FMI 3.0).
        let out = unsafe { out_slice(value, nvr, "values") }?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = read(r, inst)?;
        }
        Ok(fmi3OK)
    })
}

/// fmi3GetFloat64: one finite Float64 (`nValues` = 1) without the
/// boundary's frame, as fmi2GetReal; anything else through [`get`].
///
/// # Safety
/// `c` must be NULL or a live instance; the arrays as the master states.
#[inline(always)]
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: size_t,
    value: *mut fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    if n_values == nvr {
        // SAFETY: the caller's contract, get's.
        if let Some(s) = unsafe { get_one_real::<M, _>(Func::GetFloat64, c, vr, nvr, value) } {
            return s;
        }
    }
    // SAFETY: the caller's contract, get's.
    unsafe { get_float64_checked::<M>(c, vr, nvr, value, n_values) }
}

/// fmi3GetFloat64 with every check (the boundary's frame).
///
/// # Safety
/// See [`get_float64`].
#[inline(never)]
unsafe fn get_float64_checked<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: size_t,
    value: *mut fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    let func = Func::GetFloat64;
    // SAFETY: the caller's contract, get's.
    unsafe { get(c, func, vr, nvr, value, n_values, read_float64::<M>) }
}

/// fmi3SetFloat64: one finite value of a Float64 input without a min or
/// max after initialization (`nValues` = 1) without the boundary's frame,
/// as fmi2SetReal; anything else through [`set`].
///
/// # Safety
/// `c` must be NULL or a live instance; the arrays as the master states.
#[inline(always)]
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: size_t,
    value: *const fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    if n_values == nvr {
        // SAFETY: the caller's contract, set's.
        if let Some(s) = unsafe { set_one_input::<M, _>(Func::SetFloat64, c, vr, nvr, value) } {
            return s;
        }
    }
    // SAFETY: the caller's contract, set's.
    unsafe { set_float64_checked::<M>(c, vr, nvr, value, n_values) }
}

/// fmi3SetFloat64 with every check (the boundary's frame).
///
/// # Safety
/// See [`set_float64`].
#[inline(never)]
unsafe fn set_float64_checked<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: size_t,
    value: *const fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    let (func, ty) = (Func::SetFloat64, Type::Float64);
    let (check, apply) = (finite::<M>, apply_float64::<M>);
    // SAFETY: the caller's contract, set's.
    unsafe { set(c, func, ty, vr, nvr, value, n_values, check, apply) }
}

/// A Float64 variable's value, or the time; never a non-finite value.
pub fn read_float64<M: Model>(vr: u32, inst: &Instance<M>) -> Result<f64, Fail> {
    // One match on the table's entry: time lies outside the table's
    // positions, so it is looked for only where no variable is.
    let v = match M::info().variable(vr) {
        Some(v) => v,
        None if vr == TIME_VR => return Ok(inst.sim.time),
        None => return Err(lookup_error::<M>(vr, Type::Float64, None)),
    };
    let Kind::Real { get, .. } = v.kind else {
        return Err(lookup_error(vr, Type::Float64, Some(v)));
    };
    let x = get(&inst.model);
    if x.is_finite() {
        Ok(x)
    } else {
        Err(error(format!("{} (vr {vr}) = {x} is not finite", v.name)))
    }
}

/// An Int32 variable's value.
pub fn read_int32<M: Model>(vr: u32, inst: &Instance<M>) -> Result<i32, Fail> {
    match lookup::<M>(vr, Type::Int32)?.kind {
        Kind::Integer { get, .. } => Ok(get(&inst.model)),
        _ => Err(error(format!("value reference {vr} is not an Int32"))),
    }
}

/// An Enumeration's value, as Int64.
pub fn read_int64<M: Model>(vr: u32, inst: &Instance<M>) -> Result<i64, Fail> {
    match lookup::<M>(vr, Type::Int64)?.kind {
        Kind::Enumeration { get, .. } => Ok(get(&inst.model) as i64),
        _ => Err(error(format!("value reference {vr} is not an Int64"))),
    }
}

/// A Boolean's value, as C's `bool`.
pub fn read_boolean<M: Model>(vr: u32, inst: &Instance<M>) -> Result<fmi3Boolean, Fail> {
    match lookup::<M>(vr, Type::Boolean)?.kind {
        Kind::Boolean { get, .. } => Ok(boolean(get(&inst.model))),
        _ => Err(error(format!("value reference {vr} is not a Boolean"))),
    }
}

/// A type no variable of the table has: any value reference is refused
/// with the reason (the arrays and `nValues` are checked first).
pub fn read_none<M: Model, T>(ty: Type) -> impl Fn(u32, &Instance<M>) -> Result<T, Fail> {
    move |vr, _| {
        Err(lookup::<M>(vr, ty)
            .err()
            .unwrap_or_else(|| error("no such variable")))
    }
}

/// Shared shape of the setters: the arrays, `nValues`, then the shared
/// check-then-apply of FMI 2.0 (`set_all`), so a refused call changes
/// nothing.
///
/// # Safety
/// `c` must be NULL or a live instance; the arrays as the master states.
#[allow(clippy::too_many_arguments)]
pub unsafe fn set<M: Model, T: Copy>(
    c: fmi3Instance,
    func: Func,
    ty: Type,
    vr: *const fmi3ValueReference,
    nvr: size_t,
    value: *const T,
    n_values: size_t,
    check: impl Fn(&'static Variable<M>, T) -> Result<(), Fail>,
    apply: impl Fn(&'static Variable<M>, &mut M, T),
) -> fmi3Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        check_n_values(n_values, nvr)?;
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 3.0).
        let vrs = unsafe { in_slice(vr, nvr, "valueReferences") }?;
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 3.0).
        let values = unsafe { in_slice(value, nvr, "values") }?;
        // Time lies outside the table's positions: lookup refuses it, and
        // only then is the reason replaced by the one for time.
        let find = |r: u32| {
            lookup::<M>(r, ty).map_err(|e| if r == TIME_VR { time_not_settable() } else { e })
        };
        set_all(inst, vrs, values, find, check, apply)
    })
}

/// Why `time` cannot be set.
#[cold]
#[inline(never)]
fn time_not_settable() -> Fail {
    error(format!(
        "value reference {TIME_VR} is time, the independent variable: \
         it cannot be set (FMI 3.0 section 2.4.7)"
    ))
}

/// The check of a Float64 value: finite.
pub fn finite<M: Model>(v: &'static Variable<M>, x: f64) -> Result<(), Fail> {
    if x.is_finite() {
        Ok(())
    } else {
        let vr = M::info().vr(v.name).unwrap_or(u32::MAX);
        Err(error(format!(
            "{} (vr {vr}) = {x} refused: not finite; the value is kept",
            v.name
        )))
    }
}

/// The check of an Enumeration's Int64 value: one of its items.
pub fn enumeration_item<M: Model>(v: &'static Variable<M>, x: i64) -> Result<(), Fail> {
    match v.kind {
        Kind::Enumeration { ty, .. } if x < 1 || x > ty.items.len() as i64 => Err(error(format!(
            "{} = {x} is not an item of {} (1..={}: {})",
            v.name,
            ty.name,
            ty.items.len(),
            ty.items.iter().map(|i| i.0).collect::<Vec<_>>().join(", ")
        ))),
        _ => Ok(()),
    }
}

/// The check of a Boolean value: C's `bool` is 0 or 1.
pub fn bool_byte<M: Model>(v: &'static Variable<M>, x: fmi3Boolean) -> Result<(), Fail> {
    if x <= 1 {
        Ok(())
    } else {
        Err(error(format!(
            "{} = {x} refused: an fmi3Boolean is 0 or 1; the value is kept",
            v.name
        )))
    }
}

/// Writes an fmi3Float64 through the table's setter of a Real; the
/// `apply_*` functions do nothing for a variable of another type.
pub fn apply_float64<M: Model>(v: &'static Variable<M>, m: &mut M, x: f64) {
    if let Kind::Real { set: Some(f), .. } = v.kind {
        f(m, x)
    }
}

/// Writes an fmi3Int32 through the table's setter of an Integer.
pub fn apply_int32<M: Model>(v: &'static Variable<M>, m: &mut M, x: i32) {
    if let Kind::Integer { set: Some(f), .. } = v.kind {
        f(m, x)
    }
}

/// Writes an fmi3Int64 through the table's setter of an Enumeration.
pub fn apply_int64<M: Model>(v: &'static Variable<M>, m: &mut M, x: i64) {
    // enumeration_item has checked the range, so the value fits an i32.
    if let Kind::Enumeration { set: Some(f), .. } = v.kind {
        f(m, x as i32)
    }
}

/// Writes an fmi3Boolean through the table's setter of a Boolean
/// (any byte but 0 is true).
pub fn apply_boolean<M: Model>(v: &'static Variable<M>, m: &mut M, x: fmi3Boolean) {
    if let Kind::Boolean { set: Some(f), .. } = v.kind {
        f(m, x != fmi3False)
    }
}

/// An Int32's range is the table's (checked by `set_all`); any value passes here.
pub fn any<M, T>(_: &'static Variable<M>, _: T) -> Result<(), Fail> {
    Ok(())
}

/// fmi3GetBinary and fmi3GetClock, and the setters of types the table has
/// none of: `nValues` (where the function has it) and the arrays are
/// checked, and every value reference refused.
///
/// # Safety
/// `c` must be NULL or a live instance; the arrays as the master states.
pub unsafe fn none<M: Model>(
    c: fmi3Instance,
    func: Func,
    ty: Type,
    vr: *const fmi3ValueReference,
    nvr: size_t,
    values_null: bool,
    n_values: Option<size_t>,
) -> fmi3Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |_| {
        if let Some(n) = n_values {
            check_n_values(n, nvr)?;
        }
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 3.0).
        let vrs = unsafe { in_slice(vr, nvr, "valueReferences") }?;
        if values_null && nvr > 0 {
            return Err(error(format!(
                "values is NULL but nValueReferences is {nvr}"
            )));
        }
        match vrs.first() {
            Some(&r) => lookup::<M>(r, ty).map(|_| fmi3OK),
            None => Ok(fmi3OK),
        }
    })
}

// -------------------------------------------------------------- stepping

/// A master-supplied output argument; NULL is an error that keeps the state.
///
/// # Safety
/// `p` must be NULL or writable.
unsafe fn output<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Fail> {
    // SAFETY: per the contract, non-NULL means writable.
    unsafe { p.as_mut() }.ok_or_else(|| error(format!("{what} is NULL; the state is kept")))
}

/// fmi3DoStep: the shared step, then its outputs. Early return is not
/// offered, no events are signalled, and `lastSuccessfulTime` is always
/// written (also when the step fails: the time the FMU stays at).
///
/// # Safety
/// `c` must be NULL or a live instance; the output pointers writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, Func::DoStep, |inst| {
        // One test for the four pointers; the message names the first NULL.
        if event_handling_needed.is_null()
            | terminate_simulation.is_null()
            | early_return.is_null()
            | last_successful_time.is_null()
        {
            return Err(null_step_output([
                (event_handling_needed.is_null(), "eventHandlingNeeded"),
                (terminate_simulation.is_null(), "terminateSimulation"),
                (early_return.is_null(), "earlyReturn"),
                (last_successful_time.is_null(), "lastSuccessfulTime"),
            ]));
        }
        let result = step(inst, current_communication_point, communication_step_size);
        // SAFETY: non-NULL output pointers from the master are writable (FMI 3.0).
        unsafe { *event_handling_needed = fmi3False };
        // SAFETY: as above.
        unsafe { *terminate_simulation = fmi3False };
        // SAFETY: as above.
        unsafe { *early_return = fmi3False };
        // SAFETY: as above.
        unsafe { *last_successful_time = inst.sim.last_successful_time };
        result
    })
}

/// Why fmi3DoStep refused its output pointers: the first that is NULL.
#[cold]
#[inline(never)]
fn null_step_output(outputs: [(bool, &str); 4]) -> Fail {
    let what = outputs
        .iter()
        .find(|(null, _)| *null)
        .map_or("an output", |(_, w)| w);
    error(format!("{what} is NULL; the state is kept"))
}

// ------------------------------------------------ directional derivatives

/// fmi3GetDirectionalDerivative (`sensitivity = J · seed`) and
/// fmi3GetAdjointDerivative (`sensitivity = Jᵀ · seed`), with `J` the
/// model's analytic Jacobian of `unknowns` by `knowns` at the current point.
///
/// # Safety
/// `c` must be NULL or a live instance; the arrays as the master states.
#[allow(clippy::too_many_arguments)]
pub unsafe fn derivative<M: Model>(
    c: fmi3Instance,
    adjoint: bool,
    unknowns: *const fmi3ValueReference,
    n_unknowns: size_t,
    knowns: *const fmi3ValueReference,
    n_knowns: size_t,
    seed: *const fmi3Float64,
    n_seed: size_t,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: size_t,
) -> fmi3Status {
    let func = if adjoint {
        Func::GetAdjointDerivative
    } else {
        Func::GetDirectionalDerivative
    };
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
            return Err(error(
                "derivatives are not provided (providesDirectionalDerivatives=\"false\")",
            ));
        }
        // The seed runs over the knowns (directional) or the unknowns
        // (adjoint), the sensitivity over the other.
        let (n_in, n_out) = if adjoint {
            (n_unknowns, n_knowns)
        } else {
            (n_knowns, n_unknowns)
        };
        if n_seed != n_in || n_sensitivity != n_out {
            return Err(error(format!(
                "nSeed = {n_seed} and nSensitivity = {n_sensitivity}, but {} needs {n_in} and {n_out} \
                 ({n_unknowns} unknowns, {n_knowns} knowns)",
                func.name()
            )));
        }
        let a = Seeded {
            unknowns: (unknowns, n_unknowns),
            knowns: (knowns, n_knowns),
            seed: (seed, n_seed),
            out: (sensitivity, n_sensitivity),
            names: ["unknowns", "knowns", "seed", "sensitivity"],
            roles: ["unknowns:", "knowns:"],
        };
        // SAFETY: the arrays are as the master states (module documentation).
        unsafe { directional(inst, a, adjoint) }
    })
}

// --------------------------------------------------------- Model Exchange

/// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// `c` must be NULL or a live instance; `n` writable or NULL.
pub unsafe fn get_number<M: Model>(c: fmi3Instance, func: Func, n: *mut size_t) -> fmi3Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        // SAFETY: a non-NULL size_t* from the master is writable (FMI 3.0).
        let out = unsafe { n.as_mut() }.ok_or_else(|| error("the output pointer is NULL"))?;
        *out = match func {
            Func::GetNumberOfEventIndicators => M::N_EVENT_INDICATORS,
            _ => inst.state_vrs.count(),
        };
        Ok(fmi3OK)
    })
}

/// fmi3UpdateDiscreteStates: one step of the model's event iteration.
///
/// # Safety
/// `c` must be NULL or a live instance; the output pointers writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: Model>(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, Func::UpdateDiscreteStates, |inst| {
        // SAFETY: a non-NULL output pointer from the master is writable (FMI 3.0).
        let again = unsafe { output(discrete_states_need_update, "discreteStatesNeedUpdate") }?;
        // SAFETY: as above.
        let stop = unsafe { output(terminate_simulation, "terminateSimulation") }?;
        // SAFETY: as above.
        let nominals = unsafe { output(nominals_changed, "nominalsOfContinuousStatesChanged") }?;
        // SAFETY: as above.
        let values = unsafe { output(values_changed, "valuesOfContinuousStatesChanged") }?;
        // SAFETY: as above.
        let defined = unsafe { output(next_event_time_defined, "nextEventTimeDefined") }?;
        // SAFETY: as above.
        let next = unsafe { output(next_event_time, "nextEventTime") }?;
        let u = discrete_update(inst)?;
        *again = fmi3False;
        *stop = boolean(u.terminate);
        *nominals = boolean(u.nominals_changed);
        *values = boolean(u.values_of_continuous_states_changed);
        *defined = boolean(u.next_event_time.is_some());
        *next = u.next_event_time.unwrap_or(0.0);
        Ok(fmi3OK)
    })
}

/// fmi3CompletedIntegratorStep.
///
/// # Safety
/// `c` must be NULL or a live instance; the output pointers writable.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi3Instance,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    let func = Func::CompletedIntegratorStep;
    // SAFETY: the caller's contract is the shared body's.
    unsafe { completed_step::<M, _, _>(func, c, enter_event_mode, terminate_simulation, boolean) }
}

// ------------------------------------------------- capabilities not offered

/// An fmi3Error for a capability the modelDescription does not declare.
///
/// # Safety
/// `c` must be NULL or a live instance.
pub unsafe fn not_offered<M: Model>(c: fmi3Instance, func: Func, why: &str) -> fmi3Status {
    // SAFETY: the caller's contract is the shared body's.
    unsafe { crate::fmi2::api::not_offered::<M, Func>(c, func, why) }
}

/// Why fmi3InstantiateCoSimulation refuses the options it was given, if
/// it does: Event Mode and intermediate update are not offered.
pub fn co_simulation_refusal(event_mode_used: fmi3Boolean, n_required: size_t) -> Option<String> {
    if event_mode_used != fmi3False {
        return Some(
            "eventModeUsed = true, but this FMU has no Event Mode in Co-Simulation \
             (hasEventMode=\"false\")"
                .into(),
        );
    }
    if n_required > 0 {
        return Some(format!(
            "{n_required} requiredIntermediateVariables given, but this FMU offers no \
             intermediate update (providesIntermediateUpdate=\"false\")"
        ));
    }
    None
}

// The reasons the capabilities not offered give.

/// Why fmi3GetNumberOfVariableDependencies and fmi3GetVariableDependencies
/// return fmi3Error.
pub const NO_DEPENDENCIES: &str = "per-element dependencies are not provided \
    (providesPerElementDependencies=\"false\"); the modelDescription's ModelStructure lists them";
/// Why fmi3EnterConfigurationMode and fmi3ExitConfigurationMode return
/// fmi3Error.
pub const NO_STRUCTURAL_PARAMETERS: &str =
    "this FMU has no structural parameters, so no Configuration Mode";
/// Why the clocks' interval and shift functions (fmi3GetIntervalDecimal to
/// fmi3SetShiftFraction) return fmi3Error.
pub const NO_CLOCKS: &str = "this FMU has no clocks";
/// Why fmi3EvaluateDiscreteStates returns fmi3Error.
pub const NO_EVALUATE_DISCRETE_STATES: &str =
    "not provided (providesEvaluateDiscreteStates=\"false\")";
/// Why fmi3GetOutputDerivatives returns fmi3Error.
pub const NO_OUTPUT_DERIVATIVES: &str =
    "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")";
/// Why fmi3ActivateModelPartition returns fmi3Error.
pub const NO_SCHEDULED_EXECUTION: &str = "this FMU does not offer Scheduled Execution";
