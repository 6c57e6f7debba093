//! One FMU instance, and the boundary that wraps every exported body: null
//! and state checks, panic capture, worst-status bookkeeping and logging.

use crate::guid::{Guid, Identity};
use crate::logging::LogCtx;
use crate::machine::{Call, Interface, MachineState, Version};
use crate::model::{Model, fresh};
use crate::table::StateVrs;
use crate::types::Status;
use std::panic::{AssertUnwindSafe, catch_unwind};

const INSTANCE_MAGIC: u64 = 0x4853_464d_5553_5256;

/// The layer's simulation bookkeeping, saved with every FMU state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sim {
    pub state: MachineState,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    /// Current time. With a constant step it is `t_base + n_const·h_const`,
    /// computed, not accumulated, so it does not drift.
    pub time: f64,
    pub t_base: f64,
    pub h_const: f64,
    pub n_const: u64,
    pub last_successful_time: f64,
    /// The worst status the instance has returned.
    pub worst: Status,
}

impl Sim {
    pub fn new() -> Self {
        Sim {
            state: MachineState::Instantiated,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            time: 0.0,
            t_base: 0.0,
            h_const: 0.0,
            n_const: 0,
            last_successful_time: 0.0,
            worst: Status::OK,
        }
    }

    /// Places the clock at `t` (a start or a last good point): the next
    /// constant-step run counts from there.
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
        self.t_base = t;
        self.n_const = 0;
        self.last_successful_time = t;
    }

    /// Moves time to `t_new` after a successful step of `h` from `self.time`.
    pub fn advance(&mut self, h: f64) {
        // (n_const comes from a loaded FMU state too: at u64::MAX the run
        // counts afresh from the current time.)
        let next = (self.n_const > 0 && h.to_bits() == self.h_const.to_bits())
            .then(|| self.n_const.checked_add(1))
            .flatten();
        if let Some(n) = next {
            self.n_const = n;
        } else {
            self.t_base = self.time;
            self.h_const = h;
            self.n_const = 1;
        }
        let t = self.t_base + self.n_const as f64 * self.h_const;
        // The caller checked time + h is finite; t may still round past the
        // largest f64 there, so the run counts afresh.
        // (Finite by a comparison of floats, which NaN fails.)
        self.time = if t.abs() <= f64::MAX {
            t
        } else {
            self.t_base = self.time;
            self.n_const = 1;
            self.time + h
        };
        self.last_successful_time = self.time;
    }
}

impl Default for Sim {
    fn default() -> Self {
        Sim::new()
    }
}

/// A copy of an instance's data for fmi2GetFMUstate: model and bookkeeping,
/// never the callbacks.
#[derive(Clone)]
pub struct Snapshot<M> {
    pub sim: Sim,
    pub model: M,
}

/// A failed call: the status to return and the message to log.
#[derive(Debug)]
pub struct Fail {
    pub status: Status,
    pub message: String,
}

/// An Status::Error with a message.
pub fn error(message: impl Into<String>) -> Fail {
    Fail {
        status: Status::Error,
        message: message.into(),
    }
}

/// What a body returns: a status, or a failure to log.
pub type Outcome = Result<Status, Fail>;

/// The tag at the start of every live instance of model `M`: the constant
/// mixed with the address of the model's static table, so it differs between
/// FMUs (and between two loaded copies of one), and a component of another
/// FMU built on this layer (a master mixing up its components) is recognised
/// as not ours instead of being misread. One load and one xor per call.
fn magic<M: Model>() -> u64 {
    INSTANCE_MAGIC ^ (M::info() as *const crate::table::ModelInfo<M> as usize as u64)
}

/// An FMU instance. `repr(C)` puts `magic` first, so checking a foreign
/// component reads only its first 8 bytes, never past its end.
#[repr(C)]
pub struct Instance<M: Model> {
    magic: u64,
    pub log: LogCtx,
    /// loggingOn as given to fmi2Instantiate, restored by fmi2Reset.
    pub logging_at_start: bool,
    /// The model's GUID (FMI 3.0: its instantiation token).
    pub guid: Guid,
    /// The value references of the model's continuous states.
    pub state_vrs: StateVrs,
    /// The FMI version of the front that instantiated it.
    pub version: Version,
    /// The interface it was instantiated for: CoSimulation or ModelExchange.
    pub interface: Interface,
    pub sim: Sim,
    pub model: M,
    /// FMU states handed out by this instance and not yet freed. The
    /// master's `fmi2FMUstate` is the address of one of these boxes, and is
    /// only ever compared with them ([`Instance::state_index`]), never cast
    /// back.
    pub states: Vec<Box<Snapshot<M>>>,
}

impl<M: Model> Instance<M> {
    pub(crate) fn new(log: LogCtx, logging_on: bool, id: Identity, interface: Interface) -> Self {
        Instance {
            magic: magic::<M>(),
            log,
            logging_at_start: logging_on,
            guid: id.guid,
            state_vrs: id.states,
            version: Version::Fmi2,
            interface,
            sim: Sim::new(),
            model: fresh::<M>(),
            states: Vec::new(),
        }
    }

    /// The instance behind a component pointer, if it looks like one of ours.
    /// The tag is read before any reference is formed, so a live component
    /// of another FMU built on this layer is refused without being misread.
    ///
    /// # Safety
    /// `c` must be NULL or a pointer returned by fmi2Instantiate of an FMU
    /// built on this layer (this one or another) and not yet freed.
    pub unsafe fn from_ptr<'a>(c: *mut libc::c_void) -> Option<&'a mut Self> {
        if c.is_null() {
            return None;
        }
        // SAFETY: per the contract, `c` starts with an instance's `magic`
        // (offset 0 under repr(C)).
        let tag = unsafe { (c as *const u64).read_unaligned() };
        if tag != magic::<M>() {
            return None;
        }
        // SAFETY: the tag says it is a live Instance<M>.
        unsafe { (c as *mut Self).as_mut() }
    }

    /// Back to the freshly instantiated condition (fmi2Reset).
    pub fn reset(&mut self) {
        self.sim = Sim::new();
        self.model = fresh::<M>();
        self.log.set_all(self.logging_at_start);
    }

    /// Logs a failure of `func`, records the status and moves to the state
    /// the standard requires: Fatal after a fatal error; after an error, the
    /// Error state in FMI 2.0 and Terminated in FMI 3.0 (its section 2.3.1).
    /// A message that leaves the instance there says how to get out of it.
    pub fn fail<F: Call>(&mut self, func: F, status: Status, message: &str) -> Status {
        self.sim.worst = self.sim.worst.max(status);
        let after_error = match F::VERSION {
            Version::Fmi2 => MachineState::Error,
            Version::Fmi3 => MachineState::Terminated,
        };
        let mut text = format!("{}: {message}", func.name());
        match status {
            Status::Fatal => self.sim.state = MachineState::Fatal,
            Status::Error if self.sim.state != MachineState::Fatal => {
                self.sim.state = after_error;
                text = format!(
                    "{}; {}",
                    text.trim_end_matches('.'),
                    error_state_recovery(F::VERSION)
                );
            }
            _ => {}
        }
        self.log
            .send(status, LogCtx::status_category(status), &text);
        status
    }

    /// The position in `states` of the state whose handle is `p`.
    pub fn state_index(&self, p: *mut libc::c_void) -> Option<usize> {
        if p.is_null() {
            return None;
        }
        self.states.iter().position(|b| handle(b) == p)
    }

    /// Marks the instance as freed, so a stale pointer is recognised.
    pub fn invalidate(&mut self) {
        self.magic = 0;
    }
}

/// The `fmi2FMUstate` handed to the master for a state: its box's address.
pub fn handle<M>(b: &Snapshot<M>) -> *mut libc::c_void {
    (b as *const Snapshot<M>).cast_mut().cast()
}

/// Appended to every message that leaves an instance in the state after
/// an error.
pub fn error_state_recovery(version: Version) -> &'static str {
    match version {
        Version::Fmi2 => {
            "the instance is now in the Error state: \
             fmi2SetFMUstate (to a state saved earlier) or fmi2Reset recovers it."
        }
        Version::Fmi3 => {
            "the instance is now in the Terminated state: \
             fmi3SetFMUState (to a state saved earlier) or fmi3Reset recovers it."
        }
    }
}

/// Text of a caught panic.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Whether `func` may run on `inst` now with nothing for the boundary to
/// log before it (no tracing): the checks of [`with_instance`] before its
/// body, for the fast paths that answer a call without the boundary's frame
/// and fall back to it for anything else.
#[inline(always)]
pub fn quiet<M: Model, F: Call>(inst: &Instance<M>, func: F) -> bool {
    let own = func.interface();
    (own == Interface::Both || own == inst.interface)
        && func.allowed_in(inst.sim.state)
        && !inst.log.tracing()
}

/// A panic caught by a fast path: Fatal, as [`with_instance`] answers it.
#[cold]
#[inline(never)]
pub fn caught_panic<M: Model, F: Call>(
    inst: &mut Instance<M>,
    func: F,
    p: &(dyn std::any::Any + Send),
) -> Status {
    let msg = format!("panic caught at the FMI boundary: {}", panic_text(p));
    inst.fail(func, Status::Fatal, &msg)
}

/// The boundary around every function that takes an instance: refuses a
/// component that is not one of ours (`None` from [`Instance::from_ptr`],
/// the one place a component pointer is converted), checks the state
/// machine, runs `body` under `catch_unwind`, logs failures and keeps the
/// worst status. A panic becomes Fatal.
pub fn with_instance<M: Model, F: Call>(
    inst: Option<&mut Instance<M>>,
    func: F,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> Status {
    let Some(inst) = inst else {
        return Status::Error;
    };
    let own = func.interface();
    if own != Interface::Both && own != inst.interface {
        let msg = format!(
            "a {own:?} function; this instance was instantiated as {:?}",
            inst.interface
        );
        return inst.fail(func, Status::Error, &msg);
    }
    if !func.allowed_in(inst.sim.state) {
        let msg = format!(
            "not allowed in state {} ({})",
            inst.sim.state.name(F::VERSION),
            F::rules(inst.interface)
        );
        return inst.fail(func, Status::Error, &msg);
    }
    inst.log.degraded = false;
    if inst.log.tracing() {
        inst.log.send(Status::OK, "logAll", func.name());
    }
    let result = catch_unwind(AssertUnwindSafe(|| body(&mut *inst)));
    match result {
        // The hot path: OK with nothing degraded leaves the worst status as it is.
        Ok(Ok(Status::OK)) if !inst.log.degraded => Status::OK,
        Ok(Ok(status)) => {
            let status = inst.log.call_status(status);
            inst.sim.worst = inst.sim.worst.max(status);
            status
        }
        Ok(Err(f)) => inst.fail(func, f.status, &f.message),
        Err(p) => caught_panic(inst, func, &*p),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_steps_do_not_drift() {
        let mut s = Sim::new();
        for _ in 0..300_000 {
            s.advance(1e-5);
        }
        assert_eq!(s.time, 300_000.0 * 1e-5);
        let mut acc = 0.0f64;
        for _ in 0..300_000 {
            acc += 1e-5;
        }
        // Plain accumulation would have drifted.
        assert_ne!(acc, s.time);
    }

    /// A loaded FMU state may hold any step count: at u64::MAX the next
    /// step of the same size counts afresh from the current time instead of
    /// overflowing (found by reading the code the fuzz targets state-*
    /// reach, after state-plant overflowed the solver's counters).
    #[test]
    fn a_full_step_count_rebases() {
        let mut s = Sim::new();
        s.advance(1e-3);
        s.n_const = u64::MAX;
        s.time = 5.0;
        s.advance(1e-3);
        assert_eq!(s.n_const, 1);
        assert_eq!(s.time, 5.0 + 1e-3);
    }

    /// Each end time is finite, but t_base + n·h of the run overflows: the
    /// clock counts afresh from the current time instead of becoming +inf.
    #[test]
    fn a_run_whose_product_overflows_rebases() {
        let mut s = Sim::new();
        s.time = -0.5 * f64::MAX;
        s.advance(0.6 * f64::MAX);
        let t1 = s.time;
        s.advance(0.6 * f64::MAX);
        assert_eq!(s.time, t1 + 0.6 * f64::MAX);
        assert_eq!(s.last_successful_time, s.time);
    }

    #[test]
    fn a_new_step_size_rebases() {
        let mut s = Sim::new();
        s.advance(0.1);
        s.advance(0.1);
        s.advance(0.25);
        assert_eq!(s.time, 0.2 + 0.25);
        assert_eq!(s.last_successful_time, s.time);
    }
}
