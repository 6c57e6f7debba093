//! The generic bodies of the FMI 2.0 Model Exchange functions (section 3.2),
//! and fmi2GetDirectionalDerivative for both interfaces. Same frame as
//! `api.rs`: one checked conversion of the component pointer, then the
//! boundary `with_instance`, which also refuses these functions on a
//! Co-Simulation instance.
//!
//! # Safety
//! As in `api.rs`: the master passes pointers valid for the lengths it
//! states; NULL is answered with fmi2Error.

use crate::fmi2::api::{enter, in_slice, out_slice};
use crate::fmi2::machine::{Func, Interface, MachineState};
use crate::fmi2::types::*;
use crate::instance::{Fail, Instance, Outcome, error, with_instance};
use crate::machine::Call;
use crate::model::{DiscreteUpdate, Model};
use crate::table::{BaseType, Causality, ModelInfo, StateVrs, Variable};
use libc::size_t;
use std::mem::MaybeUninit;

fn boolean(b: bool) -> fmi2Boolean {
    if b { fmi2True } else { fmi2False }
}

/// The master's vector length must be the model's.
pub(crate) fn check_len(n: size_t, expected: usize, what: &str) -> Result<(), Fail> {
    if n == expected {
        Ok(())
    } else {
        Err(wrong_len(n, expected, what))
    }
}

/// Why [`check_len`] refused `n` (out of line, as the other error texts).
#[cold]
#[inline(never)]
fn wrong_len(n: size_t, expected: usize, what: &str) -> Fail {
    error(format!("{what} = {n}, but this model has {expected}"))
}

/// The first non-finite element of `x`, named by `name(i)`, is an error.
pub(crate) fn check_finite(x: &[f64], what: impl Fn(usize) -> String) -> Result<(), Fail> {
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(error(format!("{} = {} is not finite", what(i), x[i]))),
    }
}

/// The name of continuous state `i`.
pub(crate) fn state_name<M: Model>(i: usize) -> String {
    let info: &ModelInfo<M> = M::info();
    info.state_vrs()
        .nth(i)
        .and_then(|vr| info.variable(vr))
        .map_or(format!("state {i}"), |v| format!("state {i} ({})", v.name))
}

/// The name of derivative `i`.
pub(crate) fn derivative_name<M: Model>(i: usize) -> String {
    M::info()
        .derivatives()
        .nth(i)
        .map_or(format!("derivative {i}"), |(_, v)| v.name.to_string())
}

/// fmi2SetTime. The time must be finite.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_time<M: Model, F: Call>(func: F, c: fmi2Component, time: fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        if !time.is_finite() {
            return Err(error(format!(
                "time = {time} is not finite; the time stays {}",
                inst.sim.time
            )));
        }
        inst.sim.time = time;
        inst.model.set_time(time);
        Ok(fmi2OK)
    })
}

/// fmi2SetContinuousStates. Every element is checked before any is applied.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_continuous_states<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    x: *const fmi2Real,
    nx: size_t,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        check_len(nx, inst.state_vrs.count(), "nx")?;
        // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0).
        let x = unsafe { in_slice(x, nx, "x") }?;
        check_finite(x, |i| state_name::<M>(i))
            .map_err(|f| error(format!("{}; the states are kept", f.message)))?;
        inst.model
            .set_continuous_states(x)
            .map_err(|e| error(format!("{e}; the states are kept")))?;
        Ok(fmi2OK)
    })
}

/// The number of continuous states of an instance.
fn n_states<M: Model>(inst: &Instance<M>) -> usize {
    inst.state_vrs.count()
}

/// A vector getter's read for a vector the model always fills.
fn always<M>(fill: fn(&M, &mut [f64])) -> impl FnOnce(&M, &mut [f64]) -> Result<(), String> {
    move |m, out| {
        fill(m, out);
        Ok(())
    }
}

/// Shared shape of the vector getters: length check, the model's answer,
/// and never a non-finite value with fmi2OK.
unsafe fn get_vector<M: Model, F: Call>(
    c: fmi2Component,
    func: F,
    out: *mut fmi2Real,
    n: size_t,
    expected: impl FnOnce(&Instance<M>) -> usize,
    name: fn(usize) -> String,
    read: impl FnOnce(&M, &mut [f64]) -> Result<(), String>,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        check_len(n, expected(inst), "the vector length")?;
        // SAFETY: a non-NULL array from the master holds the stated number of writable elements (FMI 2.0).
        let out = unsafe { out_slice(out, n, "the output vector") }?;
        read(&inst.model, out).map_err(error)?;
        check_finite(out, name).map_err(|f| {
            error(format!(
                "{} at t = {} (states and inputs too large for the model?)",
                f.message, inst.sim.time
            ))
        })?;
        Ok(fmi2OK)
    })
}

/// fmi2GetContinuousStates.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_continuous_states<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    let read = always(M::continuous_states);
    // SAFETY: the caller's contract is get_vector's (module documentation).
    unsafe { get_vector(c, func, x, nx, n_states, state_name::<M>, read) }
}

/// fmi2GetDerivatives.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_derivatives<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    let read = |m: &M, dx: &mut [f64]| m.derivatives(dx);
    // SAFETY: the caller's contract is get_vector's (module documentation).
    unsafe { get_vector(c, func, dx, nx, n_states, derivative_name::<M>, read) }
}

/// fmi2GetNominalsOfContinuousStates.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_nominals<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    nominals: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    let read = always(M::nominals);
    let name = |i| format!("the nominal of {}", state_name::<M>(i));
    // SAFETY: the caller's contract is get_vector's (module documentation).
    unsafe { get_vector(c, func, nominals, nx, n_states, name, read) }
}

/// fmi2GetEventIndicators.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_event_indicators<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: size_t,
) -> fmi2Status {
    let n = |_: &Instance<M>| M::N_EVENT_INDICATORS;
    let read = always(M::event_indicators);
    let name = |i| format!("event indicator {i}");
    // SAFETY: the caller's contract is get_vector's (module documentation).
    unsafe { get_vector(c, func, z, ni, n, name, read) }
}

/// fmi2EnterEventMode.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_event_mode<M: Model, F: Call>(func: F, c: fmi2Component) -> fmi2Status {
    // SAFETY: the caller's contract is enter's (module documentation).
    unsafe { enter::<M, _>(func, c, MachineState::EventMode) }
}

/// One step of the model's event iteration, for both fronts: on a copy of
/// the model, kept only if the step succeeds with a finite next event time.
pub(crate) fn discrete_update<M: Model>(inst: &mut Instance<M>) -> Result<DiscreteUpdate, Fail> {
    let mut model = inst.model.clone();
    let u = model
        .update_discrete_states(inst.sim.time, &mut inst.log)
        .map_err(|e| error(format!("{e}; the model is kept")))?;
    if let Some(t) = u.next_event_time.filter(|&t| !t.is_finite()) {
        return Err(error(format!("next event time {t} is not finite")));
    }
    inst.model = model;
    Ok(u)
}

/// fmi2NewDiscreteStates: one step of the model's event iteration.
///
/// # Safety
/// See the module documentation.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    event_info: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, Func::NewDiscreteStates, |inst| {
        // SAFETY: a non-NULL fmi2EventInfo* from the master is writable (FMI 2.0).
        let out = unsafe { event_info.as_mut() }.ok_or_else(|| error("fmi2EventInfo is NULL"))?;
        let u = discrete_update(inst)?;
        *out = fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2False,
            terminateSimulation: boolean(u.terminate),
            nominalsOfContinuousStatesChanged: boolean(u.nominals_changed),
            valuesOfContinuousStatesChanged: boolean(u.values_of_continuous_states_changed),
            nextEventTimeDefined: boolean(u.next_event_time.is_some()),
            nextEventTime: u.next_event_time.unwrap_or(0.0),
        };
        Ok(fmi2OK)
    })
}

/// fmi2EnterContinuousTimeMode.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_continuous_time_mode<M: Model, F: Call>(
    func: F,
    c: fmi2Component,
) -> fmi2Status {
    // SAFETY: the caller's contract is enter's (module documentation).
    unsafe { enter::<M, _>(func, c, MachineState::ContinuousTimeMode) }
}

/// A completed integrator step, for both fronts: the model says whether it
/// asks for Event Mode (written to `enter_event_mode` in the front's C
/// boolean, `boolean`), and the current time becomes the last successful
/// one.
///
/// # Safety
/// See the module documentation.
pub(crate) unsafe fn completed_step<M: Model, F: Call, B>(
    func: F,
    c: *mut libc::c_void,
    enter_event_mode: *mut B,
    terminate_simulation: *mut B,
    boolean: fn(bool) -> B,
) -> Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, func, |inst| {
        // SAFETY: a non-NULL boolean pointer from the master is writable (FMI 2.0 and 3.0).
        let event =
            unsafe { enter_event_mode.as_mut() }.ok_or_else(|| error("enterEventMode is NULL"))?;
        // SAFETY: a non-NULL boolean pointer from the master is writable (FMI 2.0 and 3.0).
        let stop = unsafe { terminate_simulation.as_mut() }
            .ok_or_else(|| error("terminateSimulation is NULL"))?;
        let wants_event = inst
            .model
            .completed_integrator_step(&mut inst.log)
            .map_err(error)?;
        inst.sim.last_successful_time = inst.sim.time;
        *event = boolean(wants_event);
        *stop = boolean(false);
        Ok(Status::OK)
    })
}

/// fmi2CompletedIntegratorStep.
///
/// # Safety
/// See the module documentation.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    let func = Func::CompletedIntegratorStep;
    // SAFETY: the caller's contract is completed_step's (module documentation).
    unsafe { completed_step::<M, _, _>(func, c, enter_event_mode, terminate_simulation, boolean) }
}

/// Whether `vr` is a Real variable of the table that `fits`; the error
/// names it (`what`) and says what it should be (`expected`).
fn derivative_variable<M: Model>(
    vr: u32,
    what: &str,
    fits: impl FnOnce(&Variable<M>) -> bool,
    expected: &str,
) -> Result<(), Fail> {
    let v = M::info()
        .variable(vr)
        .ok_or_else(|| error(format!("unknown value reference {vr}")))?;
    if v.base_type() == BaseType::Real && fits(v) {
        return Ok(());
    }
    Err(error(format!("{what} {vr} ({}) is not {expected}", v.name)))
}

/// Whether `vr` may be an unknown of a directional derivative.
fn valid_unknown<M: Model>(vr: u32, interface: Interface, what: &str) -> Result<(), Fail> {
    let me = interface == Interface::ModelExchange;
    let fits =
        |v: &Variable<M>| v.causality == Causality::Output || (me && v.derivative_of.is_some());
    let expected = match interface {
        Interface::ModelExchange => "a Real output or a state derivative",
        _ => "a Real output",
    };
    derivative_variable(vr, what, fits, expected)
}

/// Whether `vr` may be a known of a directional derivative.
fn valid_known<M: Model>(
    vr: u32,
    interface: Interface,
    states: &StateVrs,
    what: &str,
) -> Result<(), Fail> {
    let me = interface == Interface::ModelExchange;
    let fits =
        |v: &Variable<M>| v.causality == Causality::Input || (me && states.contains(M::info(), vr));
    let expected = match interface {
        Interface::ModelExchange => "a Real input or a continuous state",
        _ => "a Real input",
    };
    derivative_variable(vr, what, fits, expected)
}

/// The arrays of a directional (or adjoint) derivative as the master
/// passes them, each with its length, and the names the front gives them:
/// `names` of the unknowns, the knowns, the seed and the result, `roles` of
/// an unknown and a known in the message on an invalid one.
pub(crate) struct Seeded<'a> {
    pub unknowns: (*const u32, size_t),
    pub knowns: (*const u32, size_t),
    pub seed: (*const f64, size_t),
    pub out: (*mut f64, size_t),
    pub names: [&'a str; 4],
    pub roles: [&'a str; 2],
}

/// The arrays, the checks and the product of a directional (or, `adjoint`,
/// an adjoint) derivative, for both fronts: every unknown and known valid,
/// the seed finite, then `out = J · seed` (`Jᵀ · seed`).
///
/// # Safety
/// Each array of `a` must be NULL or valid for its length.
pub(crate) unsafe fn directional<M: Model>(
    inst: &Instance<M>,
    a: Seeded<'_>,
    adjoint: bool,
) -> Outcome {
    let [n_unknowns, n_knowns, n_seed, n_out] = a.names;
    // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0 and 3.0).
    let unknowns = unsafe { in_slice(a.unknowns.0, a.unknowns.1, n_unknowns) }?;
    // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0 and 3.0).
    let knowns = unsafe { in_slice(a.knowns.0, a.knowns.1, n_knowns) }?;
    // SAFETY: a non-NULL array from the master holds the stated number of readable elements (FMI 2.0 and 3.0).
    let seed = unsafe { in_slice(a.seed.0, a.seed.1, n_seed) }?;
    // SAFETY: a non-NULL array from the master holds the stated number of writable elements (FMI 2.0 and 3.0).
    let out = unsafe { out_slice(a.out.0, a.out.1, n_out) }?;
    for &vr in unknowns {
        valid_unknown::<M>(vr, inst.interface, a.roles[0])?;
    }
    for &vr in knowns {
        valid_known::<M>(vr, inst.interface, &inst.state_vrs, a.roles[1])?;
    }
    check_finite(seed, |j| format!("{n_seed}[{j}]"))?;
    jacobian_times(&inst.model, unknowns, knowns, seed, out, adjoint)
        .map_err(|f| error(f.message.replace("result", n_out)))?;
    Ok(Status::OK)
}

/// fmi2GetDirectionalDerivative: `dvUnknown = J · dvKnown`, with `J` from
/// the model's [`Model::jacobian`] at the current point.
///
/// # Safety
/// See the module documentation.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    v_unknown: *const fmi2ValueReference,
    n_unknown: size_t,
    v_known: *const fmi2ValueReference,
    n_known: size_t,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live instance (module documentation).
    let inst = unsafe { Instance::<M>::from_ptr(c) };
    with_instance::<M, _>(inst, Func::GetDirectionalDerivative, |inst| {
        if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
            return Err(error(
                "directional derivatives are not provided (providesDirectionalDerivative=\"false\")",
            ));
        }
        let a = Seeded {
            unknowns: (v_unknown, n_unknown),
            knowns: (v_known, n_known),
            seed: (dv_known, n_known),
            out: (dv_unknown, n_unknown),
            names: ["vUnknown_ref", "vKnown_ref", "dvKnown", "dvUnknown"],
            roles: ["vUnknown_ref", "vKnown_ref"],
        };
        // SAFETY: the arrays are as the master states (module documentation).
        unsafe { directional(inst, a, false) }
    })
}

/// How many Jacobian entries (unknowns × knowns) are computed on the stack;
/// larger requests (more than any model here asks: the plant's largest is
/// 6 × 9) go to the heap. Kept under 4 KiB, so the frame needs no stack probe.
const JACOBIAN_ON_STACK: usize = 128;

/// `out = J · seed` (or, `adjoint`, `out = Jᵀ · seed`), with `J` the model's
/// Jacobian of `unknowns` by `knowns`; a non-finite result element is an
/// error. Shared by both fronts; no heap allocation for the tables here.
pub(crate) fn jacobian_times<M: Model>(
    model: &M,
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    out: &mut [f64],
    adjoint: bool,
) -> Result<(), Fail> {
    let n = unknowns.len() * knowns.len();
    // Only the n elements used are zeroed: zeroing all 4 KiB cost more than
    // the plant's whole Jacobian.
    let mut stack = [MaybeUninit::<f64>::uninit(); JACOBIAN_ON_STACK];
    let mut heap = Vec::new();
    let jac: &mut [f64] = if n <= JACOBIAN_ON_STACK {
        let used = &mut stack[..n];
        for e in used.iter_mut() {
            e.write(0.0);
        }
        // SAFETY: every element of `used` was just initialized.
        unsafe { &mut *(used as *mut [MaybeUninit<f64>] as *mut [f64]) }
    } else {
        heap.resize(n, 0.0);
        &mut heap
    };
    model.jacobian(unknowns, knowns, jac).map_err(error)?;
    let nk = knowns.len();
    for (o, r) in out.iter_mut().enumerate() {
        *r = if adjoint {
            (0..unknowns.len()).map(|i| jac[i * nk + o] * seed[i]).sum()
        } else {
            jac[o * nk..(o + 1) * nk]
                .iter()
                .zip(seed)
                .map(|(a, b)| a * b)
                .sum()
        };
    }
    check_finite(out, |i| format!("result[{i}]"))
}
