//! The generic bodies of the FMI 2.0 functions common to both interfaces and
//! of Co-Simulation's, which the FMI 3.0 front shares where the two standards
//! agree. The exported C symbols (see `c_api.rs`) forward here with the model
//! type filled in.
//!
//! # Safety
//! Every function takes raw pointers from the master. Each one checks them
//! for NULL; beyond that, the caller (the master) must pass pointers that are
//! valid for the lengths it states, as the FMI standard requires.
//!
//! Every function repeats the same frame on purpose: its `# Safety` note,
//! the one conversion of the component pointer (`Instance::from_ptr`, with
//! its `SAFETY` comment), the boundary `with_instance`, and, where it takes
//! arrays from the master, their conversions (`in_slice`, `out_slice`, each
//! with its own `SAFETY` comment). The copies are intended: they keep each
//! FMI entry point's unsafe steps visible where they are taken, one per
//! block, instead of hiding them in a macro. Where both fronts or several
//! functions take the same steps, one generic body takes them (`get_all`,
//! `set_typed`, `set_experiment`).

use crate::fmi2::machine::{Func, Interface, MachineState};
use crate::fmi2::types::*;
use crate::fmi3::api::{apply_float64, enumeration_item, finite};
use crate::fmt::{exact, time as tm};
use crate::fmustate;
use crate::guid::identity;
use crate::instance::{
    Fail, Instance, Outcome, Snapshot, caught_panic, error, handle, quiet, with_instance,
};
use crate::logging::{LogCtx, Logger};
use crate::machine::{Call, Version};
use crate::model::{Log, Model};
use crate::table::{BaseType, Kind, ModelInfo, Variable};
use crate::uri::file_uri_to_path;
use libc::{c_int, size_t};
use std::ffi::{CStr, CString};
use std::mem::MaybeUninit;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

/// A master-supplied input array of `n` elements (NULL allowed when n = 0).
pub(crate) unsafe fn in_slice<'a, T>(p: *const T, n: size_t, what: &str) -> Result<&'a [T], Fail> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(null_array(what, n));
    }
    // SAFETY: non-null, and the master promises n valid elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A master-supplied output array of `n` elements.
pub(crate) unsafe fn out_slice<'a, T>(
    p: *mut T,
    n: size_t,
    what: &str,
) -> Result<&'a mut [T], Fail> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(null_array(what, n));
    }
    // SAFETY: non-null, and the master promises n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A NULL array of non-zero length (out of line: the getters' and setters'
/// hot path only branches to it).
#[cold]
#[inline(never)]
fn null_array(what: &str, n: size_t) -> Fail {
    error(format!("{what} is NULL but its length is {n}"))
}

/// A master-supplied C string.
pub(crate) unsafe fn c_str<'a>(p: fmi2String, what: &str) -> Result<&'a str, Fail> {
    if p.is_null() {
        return Err(error(format!("{what} is NULL")));
    }
    // SAFETY: non-null and NUL-terminated per the standard.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str()
        .map_err(|_| error(format!("{what} is not valid UTF-8")))
}

/// The value reference of a table variable (for error messages).
pub(crate) fn vr_of<M: Model>(v: &Variable<M>) -> u32 {
    M::info().vr(v.name).unwrap_or(u32::MAX)
}

/// The variable with value reference `vr` and base type `ty`.
#[inline]
pub(crate) fn lookup<M: Model>(
    vr: fmi2ValueReference,
    ty: BaseType,
) -> Result<&'static Variable<M>, Fail> {
    let info: &'static ModelInfo<M> = M::info();
    match info.variable(vr) {
        Some(v) if v.base_type() == ty => Ok(v),
        found => Err(lookup_error(vr, ty, found)),
    }
}

/// Why [`lookup`] found no `ty` variable at `vr` (out of line: the hot path
/// of the getters and setters only branches to it).
#[cold]
#[inline(never)]
fn lookup_error<M>(vr: fmi2ValueReference, ty: BaseType, found: Option<&Variable<M>>) -> Fail {
    match found {
        None => error(format!("unknown value reference {vr}")),
        Some(v) => error(format!(
            "value reference {vr} ({}) is a {}, not a {}",
            v.name,
            v.base_type().name(),
            ty.name()
        )),
    }
}

/// Whether `v` may be set in `state`; the error says why not.
#[inline]
pub(crate) fn check_settable<M>(
    v: &Variable<M>,
    vr: u32,
    state: MachineState,
    version: Version,
) -> Result<(), Fail> {
    if settable(v, state) {
        Ok(())
    } else {
        Err(not_settable(v, vr, state, version))
    }
}

/// Whether the master may set `v` in `state` (the rule [`check_settable`]
/// enforces).
#[inline(always)]
fn settable<M>(v: &Variable<M>, state: MachineState) -> bool {
    match state {
        MachineState::Instantiated | MachineState::InitializationMode => v.settable_during_init(),
        // FMI 2.0 section 3.2.3: between events only continuous inputs.
        MachineState::ContinuousTimeMode => {
            v.causality == crate::Causality::Input
                && v.variability == crate::Variability::Continuous
        }
        _ => v.settable_after_init(),
    }
}

/// Why [`check_settable`] refused `v` in `state`.
#[cold]
#[inline(never)]
fn not_settable<M>(v: &Variable<M>, vr: u32, state: MachineState, version: Version) -> Fail {
    let why = match v.causality {
        crate::Causality::Output => "an output".to_string(),
        crate::Causality::CalculatedParameter => "a calculated parameter".to_string(),
        crate::Causality::Parameter
            if state == MachineState::ContinuousTimeMode
                && v.variability == crate::Variability::Tunable =>
        {
            "a tunable parameter, settable in EventMode only".to_string()
        }
        crate::Causality::Parameter => format!(
            "a {:?} parameter and cannot change after initialization",
            v.variability
        )
        .to_lowercase(),
        _ => format!("{:?}", v.causality).to_lowercase(),
    };
    error(format!(
        "{} (vr {vr}) is {why}; it cannot be set in state {}",
        v.name,
        state.name(version)
    ))
}

fn range_error(name: &str, x: String, bound: String, which: &str) -> Fail {
    error(format!("{name} = {x} is {which} {bound}"))
}

/// The table's min/max rules for one variable's current value.
pub(crate) fn check_range<M>(v: &Variable<M>, m: &M) -> Result<(), Fail> {
    match &v.kind {
        Kind::Real {
            get,
            min,
            max,
            unit,
            ..
        } => {
            let x = get(m);
            let both = |b: f64| (exact(x, unit), exact(b, unit));
            if let Some(lo) = (*min).filter(|&lo| x < lo) {
                let (x, lo) = both(lo);
                return Err(range_error(v.name, x, lo, "below its minimum"));
            }
            if let Some(hi) = (*max).filter(|&hi| x > hi) {
                let (x, hi) = both(hi);
                return Err(range_error(v.name, x, hi, "above its maximum"));
            }
        }
        Kind::Integer { get, min, max, .. } => {
            let x = get(m);
            if let Some(lo) = (*min).filter(|&lo| x < lo) {
                return Err(range_error(
                    v.name,
                    x.to_string(),
                    lo.to_string(),
                    "below its minimum",
                ));
            }
            if let Some(hi) = (*max).filter(|&hi| x > hi) {
                return Err(range_error(
                    v.name,
                    x.to_string(),
                    hi.to_string(),
                    "above its maximum",
                ));
            }
        }
        _ => {}
    }
    Ok(())
}

// ---------------------------------------------------------------- inquiry

/// fmi2GetTypesPlatform: `"default"`, the standard's `fmi2TypesPlatform.h`.
pub fn get_types_platform() -> fmi2String {
    c"default".as_ptr()
}

/// fmi2GetVersion: `"2.0"`.
pub fn get_version() -> fmi2String {
    c"2.0".as_ptr()
}

// ---------------------------------------------------------- instantiation

/// fmi2Instantiate.
///
/// # Safety
/// Pointer arguments must be NULL or valid C strings / a valid callback struct.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: c_int,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let body = || -> fmi2Component {
        // SAFETY: checked for NULL; the master owns a valid struct.
        let Some(cb) = (unsafe { functions.as_ref() }).copied() else {
            return ptr::null_mut();
        };
        if cb.logger.is_none() {
            return ptr::null_mut();
        }
        let info = M::info();
        let name = if instance_name.is_null() {
            String::new()
        } else {
            // SAFETY: non-null, NUL-terminated.
            unsafe { CStr::from_ptr(instance_name) }
                .to_string_lossy()
                .into_owned()
        };
        let categories: Vec<&'static str> = info.all_log_categories().map(|(n, _)| n).collect();
        let mut log = LogCtx::new(
            Logger::Fmi2(cb),
            CString::new(name.clone()).unwrap_or_default(),
            categories,
            logging_on != fmi2False,
        );
        let refuse = |log: &LogCtx, msg: String| -> fmi2Component {
            log.send(
                fmi2Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            ptr::null_mut()
        };
        if name.is_empty() {
            return refuse(&log, "instanceName is NULL or empty".into());
        }
        let interface = match Fmi2Type::try_from(fmu_type) {
            Ok(Fmi2Type::CoSimulation) => Interface::CoSimulation,
            Ok(Fmi2Type::ModelExchange) if M::MODEL_EXCHANGE => Interface::ModelExchange,
            Ok(Fmi2Type::ModelExchange) => {
                return refuse(
                    &log,
                    "fmuType is fmi2ModelExchange; this FMU supports Co-Simulation only".into(),
                );
            }
            Err(x) => return refuse(&log, format!("fmuType {x} is not an fmi2Type")),
        };
        let id = identity::<M>();
        let expected = id.guid;
        // SAFETY: NULL is handled by c_str.
        match unsafe { c_str(fmu_guid, "fmuGUID") } {
            Ok(g) if g == expected.as_str() => {}
            Ok(g) => {
                return refuse(
                    &log,
                    format!("GUID mismatch: the master passed '{g}', this binary is '{expected}'"),
                );
            }
            Err(f) => return refuse(&log, f.message),
        }
        if !id.table_ok {
            // The reason, computed again only here.
            let e = info.check().err().unwrap_or_default();
            return refuse(&log, format!("internal variable table error: {e}"));
        }
        // The location is checked (a master passing a bad one is told so),
        // but not kept: no model of this layer reads resources.
        if resource_location.is_null() {
            log.warning("resourceLocation is NULL; this FMU needs no resources");
        } else {
            // SAFETY: non-null, NUL-terminated.
            let text = unsafe { CStr::from_ptr(resource_location) }.to_string_lossy();
            if let Err(e) = file_uri_to_path(&text) {
                log.warning(&format!(
                    "resourceLocation not usable ({e}); this FMU needs no resources"
                ));
            }
        }
        let inst = Instance::<M>::new(log, logging_on != fmi2False, id, interface);
        if inst.log.tracing() {
            inst.log.send(fmi2OK, "logAll", "fmi2Instantiate");
        }
        Box::into_raw(Box::new(inst)) as fmi2Component
    };
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(ptr::null_mut())
}

/// fmi2FreeInstance. NULL is ignored.
///
/// # Safety
/// `c` must be NULL or a live instance of this FMU.
pub unsafe fn free_instance<M: Model, F: Call>(func: F, c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: per the contract above.
        let Some(inst) = (unsafe { Instance::<M>::from_ptr(c) }) else {
            return;
        };
        if !func.allowed_in(inst.sim.state) {
            inst.fail(
                func,
                fmi2Error,
                &format!("not allowed in state {}", inst.sim.state.name(F::VERSION)),
            );
            return;
        }
        if inst.log.tracing() {
            inst.log.send(fmi2OK, "logAll", func.name());
        }
        inst.invalidate();
        // SAFETY: came from Box::into_raw in instantiate; freed once, since
        // the magic is now cleared.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    }));
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_debug_logging<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: size_t,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        let on = logging_on != fmi2False;
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0).
        let names = unsafe { in_slice(categories, n, "categories") }?;
        if names.is_empty() {
            inst.log.set_all(on);
            return Ok(fmi2OK);
        }
        let mut idx = Vec::with_capacity(names.len());
        for &p in names {
            // SAFETY: a non-NULL string from the master is NUL-terminated (FMI 2.0).
            let name = unsafe { c_str(p, "a category name") }?;
            let i = inst.log.index(name).ok_or_else(|| {
                error(format!(
                    "unknown log category '{name}'; this FMU declares: {}",
                    inst.log.categories.join(", ")
                ))
            })?;
            idx.push(i);
        }
        idx.into_iter().for_each(|i| inst.log.set(i, on));
        Ok(fmi2OK)
    })
}

// --------------------------------------------------------- initialization

/// fmi2SetupExperiment.
///
/// # Safety
/// See the module documentation.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let tol = (tolerance_defined != fmi2False).then_some(tolerance);
    let stop = (stop_time_defined != fmi2False).then_some(stop_time);
    // SAFETY: the caller's contract is set_experiment's (module documentation).
    unsafe { set_experiment::<M, _>(Func::SetupExperiment, c, tol, start_time, stop, None) }
}

/// The body of fmi2SetupExperiment and fmi3EnterInitializationMode: the
/// [`experiment`], then the state `next` (if any).
///
/// # Safety
/// See the module documentation.
pub(crate) unsafe fn set_experiment<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    tol: Option<f64>,
    start_time: f64,
    stop: Option<f64>,
    next: Option<MachineState>,
) -> Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        experiment(inst, tol, start_time, stop)?;
        if let Some(state) = next {
            inst.sim.state = state;
        }
        Ok(fmi2OK)
    })
}

/// The experiment's tolerance, start and stop time, checked and kept, for
/// both fronts (fmi2SetupExperiment, fmi3EnterInitializationMode).
pub(crate) fn experiment<M: Model>(
    inst: &mut Instance<M>,
    tol: Option<f64>,
    start_time: f64,
    stop: Option<f64>,
) -> Outcome {
    if !start_time.is_finite() {
        return Err(error(format!(
            "startTime = {} is not finite",
            exact(start_time, "s")
        )));
    }
    if let Some(s) = stop.filter(|&s| !(s.is_finite() && s >= start_time)) {
        return Err(error(format!(
            "stopTime = {} must be finite and >= startTime = {}",
            exact(s, "s"),
            exact(start_time, "s")
        )));
    }
    if let Some(t) = tol.filter(|&t| !(t.is_finite() && t > 0.0)) {
        return Err(error(format!(
            "tolerance = {} must be finite and > 0",
            exact(t, "1")
        )));
    }
    inst.model.set_master_tolerance(tol);
    let sim = &mut inst.sim;
    sim.start_time = start_time;
    sim.stop_time = stop;
    sim.tolerance = tol;
    sim.set_time(start_time);
    Ok(fmi2OK)
}

/// The body of the functions that only change the state: `func`, where
/// it may be called, moves the instance to `next`.
///
/// # Safety
/// See the module documentation.
pub(crate) unsafe fn enter<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    next: MachineState,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        inst.sim.state = next;
        Ok(fmi2OK)
    })
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract is enter's (module documentation).
    unsafe {
        enter::<M, _>(
            Func::EnterInitializationMode,
            c,
            MachineState::InitializationMode,
        )
    }
}

/// fmi2ExitInitializationMode: checks every variable against the table's
/// min/max, then the model's own rules, then starts the simulation.
///
/// # Safety
/// See the module documentation.
pub unsafe fn exit_initialization_mode<M: Model, F: Call>(func: F, c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        for v in M::info().variables {
            if v.settable_during_init() {
                check_range(v, &inst.model)?;
            }
        }
        let mut model = inst.model.clone();
        model.initialize(&mut inst.log).map_err(error)?;
        inst.model = model;
        let sim = &mut inst.sim;
        sim.state = match inst.interface {
            Interface::ModelExchange => MachineState::EventMode,
            _ => MachineState::StepComplete,
        };
        sim.set_time(sim.start_time);
        if inst.interface == Interface::ModelExchange {
            inst.model.set_time(inst.sim.start_time);
        }
        inst.log.event("logEvents", "initialization done");
        Ok(fmi2OK)
    })
}

/// fmi2Terminate.
///
/// # Safety
/// See the module documentation.
pub unsafe fn terminate<M: Model, F: Call>(func: F, c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract is enter's (module documentation).
    unsafe { enter::<M, _>(func, c, MachineState::Terminated) }
}

/// fmi2Reset: back to the freshly instantiated condition.
///
/// # Safety
/// See the module documentation.
pub unsafe fn reset<M: Model, F: Call>(func: F, c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        inst.reset();
        Ok(fmi2OK)
    })
}

// ------------------------------------------------------------ get and set

/// Shared shape of the getters: each element through the table's getter.
pub(crate) unsafe fn get_all<M: Model, F: Call, T>(
    c: fmi2Component,
    func: F,
    ty: BaseType,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut T,
    read: impl Fn(&'static Variable<M>, &M) -> Result<T, Fail>,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0).
        let vrs = unsafe { in_slice(vr, nvr, "vr") }?;
        // SAFETY: a non-NULL array from the master holds the stated number of writable elements (FMI 2.0).
        let out = unsafe { out_slice(value, nvr, "value") }?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = read(lookup::<M>(r, ty)?, &inst.model)?;
        }
        Ok(fmi2OK)
    })
}

/// fmi2GetReal. A non-finite value is never returned with fmi2OK.
///
/// # Safety
/// See the module documentation.
#[inline(always)]
pub unsafe fn get_real<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract (module documentation).
    if let Some(s) = unsafe { get_one_real::<M, F>(func, c, vr, nvr, value) } {
        return s;
    }
    // SAFETY: the caller's contract (module documentation).
    unsafe { get_real_checked::<M, F>(func, c, vr, nvr, value) }
}

/// The instance and the one value reference of a fast path's call: `None`
/// unless `nvr` = 1, the arrays are non-NULL (`value_null` says for the
/// values), the component is ours and the call is allowed, quiet (no
/// tracing), in its state.
///
/// # Safety
/// See the module documentation.
#[inline(always)]
unsafe fn one_value<'a, M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value_null: bool,
) -> Option<(&'a mut Instance<M>, u32)> {
    if nvr != 1 || vr.is_null() || value_null {
        return None;
    }
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) }?;
    if !quiet(inst, func) {
        return None;
    }
    // SAFETY: non-NULL, and the master's array holds nvr = 1 element (FMI 2.0).
    let r = unsafe { *vr };
    Some((inst, r))
}

/// The most frequent fmi2GetReal (and fmi3GetFloat64), one finite Real,
/// without the boundary's frame: `None` (nothing done) for anything else,
/// which the checked path answers.
///
/// # Safety
/// See the module documentation.
#[inline(always)]
pub(crate) unsafe fn get_one_real<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> Option<fmi2Status> {
    // SAFETY: the caller's contract (module documentation).
    let (inst, r) = unsafe { one_value::<M, F>(func, c, vr, nvr, value.is_null()) }?;
    let Kind::Real { get, .. } = M::info().variable(r)?.kind else {
        return None;
    };
    inst.log.degraded = false;
    match catch_unwind(AssertUnwindSafe(|| get(&inst.model))) {
        // Finite by a comparison of floats, which NaN fails (is_finite
        // compiles to a longer test of the bits).
        Ok(x) if x.abs() <= f64::MAX => {
            // SAFETY: non-NULL, and writable for nvr = 1 element (FMI 2.0).
            unsafe { *value = x };
            Some(fmi2OK)
        }
        Ok(_) => None,
        Err(p) => Some(caught_panic(inst, func, &*p)),
    }
}

/// fmi2GetReal with every check (the boundary's frame).
///
/// # Safety
/// See the module documentation.
#[inline(never)]
unsafe fn get_real_checked<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    let read = |v: &'static Variable<M>, m: &M| match v.kind {
        Kind::Real { get, .. } => {
            let x = get(m);
            if x.is_finite() {
                Ok(x)
            } else {
                Err(error(format!(
                    "{} (vr {}) = {x} is not finite",
                    v.name,
                    vr_of(v)
                )))
            }
        }
        _ => Err(error(format!("{} is not a Real", v.name))),
    };
    // SAFETY: the caller's contract is get_all's (module documentation).
    unsafe { get_all(c, func, BaseType::Real, vr, nvr, value, read) }
}

/// fmi2GetInteger (Integers and Enumerations).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_integer<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let read = |v: &'static Variable<M>, m: &M| match v.kind {
        Kind::Integer { get, .. } | Kind::Enumeration { get, .. } => Ok(get(m)),
        _ => Err(error(format!("{} is not an Integer", v.name))),
    };
    // SAFETY: the caller's contract is get_all's (module documentation).
    unsafe { get_all(c, func, BaseType::Integer, vr, nvr, value, read) }
}

/// fmi2GetBoolean.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let read = |v: &'static Variable<M>, m: &M| match v.kind {
        Kind::Boolean { get, .. } => Ok(if get(m) { fmi2True } else { fmi2False }),
        _ => Err(error(format!("{} is not a Boolean", v.name))),
    };
    // SAFETY: the caller's contract is get_all's (module documentation).
    unsafe { get_all(c, Func::GetBoolean, BaseType::Boolean, vr, nvr, value, read) }
}

/// fmi2GetString: these models have no String variables.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_string<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |_| {
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0).
        let vrs = unsafe { in_slice(vr, nvr, "vr") }?;
        // SAFETY: a non-NULL array from the master holds the stated number of writable elements (FMI 2.0).
        unsafe { out_slice(value, nvr, "value") }?;
        match vrs.first() {
            Some(&r) => lookup::<M>(r, BaseType::String).map(|_| fmi2OK),
            None => Ok(fmi2OK),
        }
    })
}

/// Whether the table gives `v` a minimum or a maximum.
fn has_range<M>(v: &Variable<M>) -> bool {
    match &v.kind {
        Kind::Real { min, max, .. } => min.is_some() || max.is_some(),
        Kind::Integer { min, max, .. } => min.is_some() || max.is_some(),
        _ => false,
    }
}

/// How many looked-up variables `set_all` keeps for its second pass.
const SET_CACHE: usize = 16;

/// Shared shape of the setters: check every element first, then apply all,
/// so a refused call changes nothing.
pub(crate) fn set_all<M: Model, T: Copy>(
    inst: &mut Instance<M>,
    vrs: &[fmi2ValueReference],
    values: &[T],
    find: impl Fn(fmi2ValueReference) -> Result<&'static Variable<M>, Fail>,
    check: impl Fn(&'static Variable<M>, T) -> Result<(), Fail>,
    apply: impl Fn(&'static Variable<M>, &mut M, T),
) -> Outcome {
    let state = inst.sim.state;
    let after_init = !matches!(
        state,
        MachineState::Instantiated | MachineState::InitializationMode
    );
    // One value, the most frequent call of a master (an input per step):
    // once it is checked nothing else can be refused, so it is applied at
    // once, unless a range or a tunable parameter asks for the trial copy.
    if let (&[r], &[x]) = (vrs, values) {
        let v = find(r)?;
        check_settable(v, r, state, inst.version)?;
        check(v, x)?;
        if !(after_init && (has_range(v) || v.causality == crate::Causality::Parameter)) {
            apply(v, &mut inst.model, x);
            return Ok(fmi2OK);
        }
    }
    // The first SET_CACHE variables are looked up once, for both passes. The
    // first pass writes them before the second reads any, so the array is
    // left uninitialized (not zeroed on every call).
    let mut found = [MaybeUninit::<&'static Variable<M>>::uninit(); SET_CACHE];
    let (mut ranged, mut tunable) = (false, false);
    for (i, (&r, &x)) in vrs.iter().zip(values).enumerate() {
        let v = find(r)?;
        check_settable(v, r, state, inst.version)?;
        check(v, x)?;
        ranged |= has_range(v);
        tunable |= v.causality == crate::Causality::Parameter;
        if let Some(slot) = found.get_mut(i) {
            slot.write(v);
        }
    }
    let var = |i: usize, r: fmi2ValueReference| match found.get(i) {
        // SAFETY: the first pass above went through every i of the call
        // without an error, and wrote found[i] for each i < SET_CACHE.
        Some(v) => Ok(unsafe { v.assume_init_read() }),
        None => find(r),
    };
    if after_init && (ranged || tunable) {
        // Between steps the table's ranges, and for tunable parameters the
        // model's own rules (Model::retune), apply at once: apply to a trial
        // copy, check, and keep it only if everything holds. Without a min,
        // max or parameter in the call nothing can be refused here, so the
        // copy is skipped (the hot path: inputs between steps).
        let mut trial = inst.model.clone();
        for (i, (&r, &x)) in vrs.iter().zip(values).enumerate() {
            let v = var(i, r)?;
            apply(v, &mut trial, x);
            check_range(v, &trial)?;
        }
        if tunable {
            trial
                .retune(&mut inst.log)
                .map_err(|e| error(format!("{e}; the previous values are kept")))?;
        }
        inst.model = trial;
    } else {
        for (i, (&r, &x)) in vrs.iter().zip(values).enumerate() {
            let v = var(i, r)?;
            apply(v, &mut inst.model, x);
        }
    }
    Ok(fmi2OK)
}

/// Shared frame of the setters: the master's arrays, then [`set_all`] over
/// the variables of base type `ty`.
///
/// # Safety
/// See the module documentation.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn set_typed<M: Model, F: Call, T: Copy>(
    func: F,
    c: fmi2Component,
    ty: BaseType,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const T,
    check: impl Fn(&'static Variable<M>, T) -> Result<(), Fail>,
    apply: impl Fn(&'static Variable<M>, &mut M, T),
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0).
        let vrs = unsafe { in_slice(vr, nvr, "vr") }?;
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0).
        let values = unsafe { in_slice(value, nvr, "value") }?;
        set_all(inst, vrs, values, |r| lookup::<M>(r, ty), check, apply)
    })
}

/// fmi2SetReal. A NaN or infinite value is refused and nothing changes.
///
/// # Safety
/// See the module documentation.
#[inline(always)]
pub unsafe fn set_real<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: the caller's contract (module documentation).
    if let Some(s) = unsafe { set_one_input::<M, F>(func, c, vr, nvr, value) } {
        return s;
    }
    // SAFETY: the caller's contract (module documentation).
    unsafe { set_real_checked::<M, F>(func, c, vr, nvr, value) }
}

/// The most frequent fmi2SetReal (and fmi3SetFloat64), one finite value of
/// a Real input without a min or max after initialization (which nothing
/// else can refuse), without the boundary's frame: `None` (nothing done)
/// for anything else, which the checked path answers.
///
/// # Safety
/// See the module documentation.
#[inline(always)]
pub(crate) unsafe fn set_one_input<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> Option<fmi2Status> {
    // SAFETY: the caller's contract (module documentation).
    let (inst, r) = unsafe { one_value::<M, F>(func, c, vr, nvr, value.is_null()) }?;
    // SAFETY: one_value checked it non-NULL; the master's array holds nvr = 1 element.
    let x = unsafe { *value };
    let v = M::info().variable(r)?;
    let Kind::Real {
        set: Some(set),
        min: None,
        max: None,
        ..
    } = v.kind
    else {
        return None;
    };
    // An input after initialization, by check_settable's rule, and a
    // finite value (by a comparison of floats, which NaN fails).
    let state = inst.sim.state;
    let after_init = !matches!(
        state,
        MachineState::Instantiated | MachineState::InitializationMode
    );
    if !(after_init
        && v.causality == crate::Causality::Input
        && settable(v, state)
        && x.abs() <= f64::MAX)
    {
        return None;
    }
    inst.log.degraded = false;
    Some(
        match catch_unwind(AssertUnwindSafe(|| set(&mut inst.model, x))) {
            Ok(()) => fmi2OK,
            Err(p) => caught_panic(inst, func, &*p),
        },
    )
}

/// fmi2SetReal with every check (the boundary's frame).
///
/// # Safety
/// See the module documentation.
#[inline(never)]
unsafe fn set_real_checked<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    let (check, apply) = (finite::<M>, apply_float64::<M>);
    // SAFETY: the caller's contract is set_typed's (module documentation).
    unsafe { set_typed(func, c, BaseType::Real, vr, nvr, value, check, apply) }
}

/// fmi2SetInteger (Integers and Enumerations; an enumeration value must be
/// one of its items).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_integer<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Integer,
) -> fmi2Status {
    let check = |v, x: i32| enumeration_item(v, i64::from(x));
    let apply = |v: &'static Variable<M>, m: &mut M, x| match v.kind {
        Kind::Integer { set: Some(f), .. } | Kind::Enumeration { set: Some(f), .. } => f(m, x),
        _ => {}
    };
    // SAFETY: the caller's contract is set_typed's (module documentation).
    unsafe { set_typed(func, c, BaseType::Integer, vr, nvr, value, check, apply) }
}

/// fmi2SetBoolean.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Boolean,
) -> fmi2Status {
    let check = |_: &'static Variable<M>, _: fmi2Boolean| Ok(());
    let apply = |v: &'static Variable<M>, m: &mut M, x: fmi2Boolean| {
        if let Kind::Boolean { set: Some(f), .. } = v.kind {
            f(m, x != fmi2False)
        }
    };
    let func = Func::SetBoolean;
    // SAFETY: the caller's contract is set_typed's (module documentation).
    unsafe { set_typed(func, c, BaseType::Boolean, vr, nvr, value, check, apply) }
}

/// fmi2SetString: these models have no String variables, so the first
/// value reference is refused (after the arrays are checked).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_string<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2String,
) -> fmi2Status {
    let check = |_: &'static Variable<M>, _: fmi2String| Ok(());
    let apply = |_: &'static Variable<M>, _: &mut M, _: fmi2String| {};
    // SAFETY: the caller's contract is set_typed's (module documentation).
    unsafe { set_typed(func, c, BaseType::String, vr, nvr, value, check, apply) }
}

// -------------------------------------------------------------- stepping

/// How far the master's communication point may be from the instance's
/// time: 1e-9 relative, at least 1e-9 s absolute.
pub fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// fmi2DoStep.
///
/// # Safety
/// See the module documentation.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, Func::DoStep, |inst| {
        step(inst, current_communication_point, communication_step_size)
    })
}

/// One communication step of `h` from `t`, for both fronts: the checks of
/// the arguments, the model's step, and the clock.
/// (Finiteness by comparisons of floats, which NaN fails: `is_finite`
/// compiles to a longer test of the bits.)
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(crate) fn step<M: Model>(inst: &mut Instance<M>, t: f64, h: f64) -> Outcome {
    if !(h > 0.0 && h <= f64::MAX) {
        return Err(error(format!(
            "communicationStepSize = {} must be finite and > 0; the state is kept",
            exact(h, "s")
        )));
    }
    let now = inst.sim.time;
    // `now` is finite: `t = now` (the usual case) passes at once, a NaN or
    // infinite `t` fails the comparison.
    if t != now && !((t - now).abs() <= time_tolerance(now)) {
        return Err(error(format!(
            "currentCommunicationPoint = {} but the FMU is at t = {} \
             (tolerance {}); the state is kept",
            exact(t, "s"),
            exact(now, "s"),
            tm(time_tolerance(now))
        )));
    }
    if !(now + h <= f64::MAX) {
        return Err(error(format!(
            "a step of {} from t = {} ends beyond the largest time a Real holds; \
             the state is kept",
            exact(h, "s"),
            exact(now, "s")
        )));
    }
    // (The tolerance is worked out only past the stop time itself.)
    if let Some(stop) = inst
        .sim
        .stop_time
        .filter(|&stop| now + h > stop && now + h > stop + time_tolerance(stop))
    {
        return Err(error(format!(
            "a step of {} from t = {} passes the stop time {}; the state is kept",
            exact(h, "s"),
            exact(now, "s"),
            exact(stop, "s")
        )));
    }
    match inst.model.do_step(now, h, &mut inst.log) {
        Ok(()) => {
            inst.sim.advance(h);
            Ok(fmi2OK)
        }
        Err(e) => {
            inst.sim.set_time(e.t_good);
            Err(error(format!(
                "step from t = {} with h = {} failed: {}; \
                 the FMU stays at its last good point t = {}",
                tm(now),
                tm(h),
                e.message,
                exact(e.t_good, "s")
            )))
        }
    }
}

/// fmi2CancelStep: steps never run asynchronously, so there is nothing to cancel.
///
/// # Safety
/// See the module documentation.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, Func::CancelStep, |_| {
        Err(error("this FMU never runs a step asynchronously"))
    })
}

/// fmi2GetStatus and its typed siblings. `kind` arrives as a C int.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_status<M: Model, T>(
    c: fmi2Component,
    func: Func,
    kind: c_int,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, Fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        let k = Fmi2StatusKind::try_from(kind)
            .map_err(|x| error(format!("status kind {x} is not an fmi2StatusKind")))?;
        // SAFETY: a non-NULL value pointer from the master is writable (FMI 2.0).
        let out = unsafe { value.as_mut() }.ok_or_else(|| error("value is NULL"))?;
        match answer(inst, k) {
            Some(x) => {
                *out = x;
                Ok(fmi2OK)
            }
            None => {
                let msg = format!(
                    "{}: no information for {k:?} (this FMU steps synchronously)",
                    func.name()
                );
                inst.log.send(fmi2Discard, "logStatusDiscard", &msg);
                Ok(fmi2Discard)
            }
        }
    })
}

/// fmi2GetRealStatus: the last successful time, the one kind it answers.
pub fn real_status<M: Model>(inst: &Instance<M>, k: Fmi2StatusKind) -> Option<fmi2Real> {
    (k == Fmi2StatusKind::LastSuccessfulTime).then_some(inst.sim.last_successful_time)
}

/// fmi2GetBooleanStatus: `fmi2Terminated` is always false (a model stops
/// the master through a step error or an event, not this status).
pub fn boolean_status<M: Model>(_: &Instance<M>, k: Fmi2StatusKind) -> Option<fmi2Boolean> {
    (k == Fmi2StatusKind::Terminated).then_some(fmi2False)
}

// ------------------------------------------------- capabilities not offered

/// An fmi2Error for a capability the modelDescription does not declare.
///
/// # Safety
/// See the module documentation.
pub unsafe fn not_offered<M: Model, F: Call>(c: fmi2Component, func: F, why: &str) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |_| Err(error(why.to_string())))
}

// -------------------------------------------------------------- FMU state

/// Stores `snap` in `*slot`: reused if it is one of ours, allocated if NULL.
pub(crate) fn store<M: Model>(
    inst: &mut Instance<M>,
    slot: &mut fmi2FMUstate,
    snap: Snapshot<M>,
) -> Outcome {
    if slot.is_null() {
        let b = Box::new(snap);
        *slot = handle(&b);
        inst.states.push(b);
    } else if let Some(i) = inst.state_index(*slot) {
        *inst.states[i] = snap;
    } else {
        return Err(error(
            "*FMUstate is neither NULL nor a state of this instance",
        ));
    }
    Ok(fmi2OK)
}

/// A state saved by an instance of the other interface (a Co-Simulation
/// step state in a Model Exchange instance, or the reverse) is refused, and
/// so is a state in FMI 2.0's Error state for an FMI 3.0 instance (`version`
/// of the instance); `kept` says what the refusal leaves as it was.
pub(crate) fn fits<M>(
    snap: &Snapshot<M>,
    interface: Interface,
    version: Version,
    kept: &str,
) -> Result<(), Fail> {
    if !snap.sim.state.belongs_to(interface) {
        return Err(error(format!(
            "the state was saved in {:?}, a state of another interface than this \
             {interface:?} instance; {kept}",
            snap.sim.state
        )));
    }
    // FMI 2.0's Error state is not one of FMI 3.0's (an fmi3Error leads to
    // Terminated): an FMI 3.0 instance restored into it would be left where
    // no function, not even fmi3Reset or fmi3FreeInstance, is allowed.
    if version == Version::Fmi3 && snap.sim.state == MachineState::Error {
        return Err(error(format!(
            "the state was saved in FMI 2.0's Error state, which an FMI 3.0 \
             instance never enters; {kept}"
        )));
    }
    Ok(())
}

/// The live state of this instance with handle `p`.
pub(crate) fn live<M: Model>(
    inst: &Instance<M>,
    p: fmi2FMUstate,
    what: &str,
) -> Result<usize, Fail> {
    inst.state_index(p).ok_or_else(|| {
        error(format!(
            "FMUstate is NULL or not a live state of this instance{what}"
        ))
    })
}

/// The master's `fmi2FMUstate*` argument, where a state is written.
///
/// # Safety
/// `state` must be NULL or writable.
unsafe fn state_slot<'a>(state: *mut fmi2FMUstate) -> Result<&'a mut fmi2FMUstate, Fail> {
    // SAFETY: per the contract, a non-NULL `state` is writable.
    unsafe { state.as_mut() }.ok_or_else(|| error("FMUstate is NULL"))
}

/// The frame of the functions that write the master's `fmi2FMUstate*`:
/// the instance, the boundary, and the slot, not NULL.
///
/// # Safety
/// See the module documentation.
unsafe fn with_state_slot<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
    body: impl FnOnce(&mut Instance<M>, &mut fmi2FMUstate) -> Outcome,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        // SAFETY: a non-NULL FMUstate* from the master is writable (FMI 2.0).
        let slot = unsafe { state_slot(state) }?;
        body(inst, slot)
    })
}

/// fmi2GetFMUstate.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_fmu_state<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>, slot: &mut fmi2FMUstate| {
        let snap = Snapshot {
            sim: inst.sim,
            model: inst.model.clone(),
        };
        store(inst, slot, snap)
    };
    // SAFETY: the caller's contract is with_state_slot's (module documentation).
    unsafe { with_state_slot(func, c, state, body) }
}

/// fmi2SetFMUstate: restores data and machine state from a state of ours.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_fmu_state<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        let i = live(inst, state, "; the state is kept")?;
        let snap = &inst.states[i];
        fits(snap, inst.interface, inst.version, "the state is kept")?;
        inst.sim = snap.sim;
        inst.model = snap.model.clone();
        Ok(fmi2OK)
    })
}

/// fmi2FreeFMUstate. Freeing a state twice (or a foreign pointer) is refused.
///
/// # Safety
/// See the module documentation.
pub unsafe fn free_fmu_state<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>, slot: &mut fmi2FMUstate| {
        if slot.is_null() {
            return Ok(fmi2OK);
        }
        let Some(i) = inst.state_index(*slot) else {
            return Err(error(
                "not a live state of this instance (already freed?); nothing freed",
            ));
        };
        drop(inst.states.swap_remove(i));
        *slot = ptr::null_mut();
        Ok(fmi2OK)
    };
    // SAFETY: the caller's contract is with_state_slot's (module documentation).
    unsafe { with_state_slot(func, c, state, body) }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialized_fmu_state_size<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        let i = live(inst, state, "")?;
        // SAFETY: a non-NULL size_t* from the master is writable (FMI 2.0).
        let out = unsafe { size.as_mut() }.ok_or_else(|| error("size is NULL"))?;
        *out = fmustate::serialize(inst.guid.as_str(), &inst.states[i]).len();
        Ok(fmi2OK)
    })
}

/// fmi2SerializeFMUstate. `size` must be what fmi2SerializedFMUstateSize said.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialize_fmu_state<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        let i = live(inst, state, "")?;
        let data = fmustate::serialize(inst.guid.as_str(), &inst.states[i]);
        if size != data.len() {
            return Err(error(format!(
                "size = {size}, but the serialized state has {} bytes",
                data.len()
            )));
        }
        // SAFETY: a non-NULL array from the master holds the stated number of writable elements (FMI 2.0).
        let out = unsafe { out_slice(bytes as *mut u8, size, "serializedState") }?;
        out.copy_from_slice(&data);
        Ok(fmi2OK)
    })
}

/// fmi2DeSerializeFMUstate. Anything but an intact state of this FMU is
/// refused, and the instance keeps its own state.
///
/// # Safety
/// See the module documentation.
pub unsafe fn deserialize_fmu_state<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: size_t,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>, slot: &mut fmi2FMUstate| {
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0).
        let data = unsafe { in_slice(bytes as *const u8, size, "serializedState") }?;
        let snap = fmustate::deserialize::<M>(inst.guid.as_str(), data)
            .map_err(|e| error(format!("{e}; the instance keeps its own state")))?;
        fits(
            &snap,
            inst.interface,
            inst.version,
            "the instance keeps its own state",
        )?;
        store(inst, slot, snap)
    };
    // SAFETY: the caller's contract is with_state_slot's (module documentation).
    unsafe { with_state_slot(func, c, state, body) }
}
