//! The FMI 3.0 side of the master: the binary's fmi3* functions resolved
//! into [`Fns3`], and [`Instance3`], one Co-Simulation or Model Exchange
//! instance with a logger of the C signature
//! `(instanceEnvironment, status, category, message)` (FMI 3.0's logger is
//! not variadic). Statuses are read as C ints, as the C enum crosses the ABI.
#![allow(non_snake_case)]

use crate::Messages;
use libc::{c_char, c_int, c_void, size_t};
use std::ffi::CString;
use std::ptr;
use std::sync::Arc;

pub type Inst = *mut c_void;
pub type State = *mut c_void;
type Vr = *const u32;
/// `fmi3LogMessageCallback`.
pub type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// fmi3OK .. fmi3Fatal, as C ints.
pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;

crate::loader::fmi_functions! {
    /// The binary's FMI 3.0 functions, resolved once.
    struct Fns3, in_process_fns3, __fmi3_functions, fmi3::Fns3;
    fmi3GetVersion: unsafe extern "C" fn() -> *const c_char;
    fmi3SetDebugLogging: unsafe extern "C" fn(Inst, u8, size_t, *const *const c_char) -> c_int;
    fmi3InstantiateModelExchange: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char,
        u8, u8, *mut c_void, Option<LogMessage>) -> Inst;
    fmi3InstantiateCoSimulation: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char,
        u8, u8, u8, u8, Vr, size_t, *mut c_void, Option<LogMessage>, *const c_void) -> Inst;
    fmi3InstantiateScheduledExecution: unsafe extern "C" fn(*const c_char, *const c_char,
        *const c_char, u8, u8, *mut c_void, Option<LogMessage>, *const c_void, *const c_void,
        *const c_void) -> Inst;
    fmi3FreeInstance: unsafe extern "C" fn(Inst);
    fmi3EnterInitializationMode: unsafe extern "C" fn(Inst, u8, f64, f64, u8, f64) -> c_int;
    fmi3ExitInitializationMode: unsafe extern "C" fn(Inst) -> c_int;
    fmi3EnterEventMode: unsafe extern "C" fn(Inst) -> c_int;
    fmi3Terminate: unsafe extern "C" fn(Inst) -> c_int;
    fmi3Reset: unsafe extern "C" fn(Inst) -> c_int;
    fmi3GetFloat32: unsafe extern "C" fn(Inst, Vr, size_t, *mut f32, size_t) -> c_int;
    fmi3GetFloat64: unsafe extern "C" fn(Inst, Vr, size_t, *mut f64, size_t) -> c_int;
    fmi3GetInt8: unsafe extern "C" fn(Inst, Vr, size_t, *mut i8, size_t) -> c_int;
    fmi3GetUInt8: unsafe extern "C" fn(Inst, Vr, size_t, *mut u8, size_t) -> c_int;
    fmi3GetInt16: unsafe extern "C" fn(Inst, Vr, size_t, *mut i16, size_t) -> c_int;
    fmi3GetUInt16: unsafe extern "C" fn(Inst, Vr, size_t, *mut u16, size_t) -> c_int;
    fmi3GetInt32: unsafe extern "C" fn(Inst, Vr, size_t, *mut i32, size_t) -> c_int;
    fmi3GetUInt32: unsafe extern "C" fn(Inst, Vr, size_t, *mut u32, size_t) -> c_int;
    fmi3GetInt64: unsafe extern "C" fn(Inst, Vr, size_t, *mut i64, size_t) -> c_int;
    fmi3GetUInt64: unsafe extern "C" fn(Inst, Vr, size_t, *mut u64, size_t) -> c_int;
    fmi3GetBoolean: unsafe extern "C" fn(Inst, Vr, size_t, *mut u8, size_t) -> c_int;
    fmi3GetString: unsafe extern "C" fn(Inst, Vr, size_t, *mut *const c_char, size_t) -> c_int;
    fmi3GetBinary: unsafe extern "C" fn(Inst, Vr, size_t, *mut size_t, *mut *const u8, size_t) -> c_int;
    fmi3GetClock: unsafe extern "C" fn(Inst, Vr, size_t, *mut u8) -> c_int;
    fmi3SetFloat32: unsafe extern "C" fn(Inst, Vr, size_t, *const f32, size_t) -> c_int;
    fmi3SetFloat64: unsafe extern "C" fn(Inst, Vr, size_t, *const f64, size_t) -> c_int;
    fmi3SetInt8: unsafe extern "C" fn(Inst, Vr, size_t, *const i8, size_t) -> c_int;
    fmi3SetUInt8: unsafe extern "C" fn(Inst, Vr, size_t, *const u8, size_t) -> c_int;
    fmi3SetInt16: unsafe extern "C" fn(Inst, Vr, size_t, *const i16, size_t) -> c_int;
    fmi3SetUInt16: unsafe extern "C" fn(Inst, Vr, size_t, *const u16, size_t) -> c_int;
    fmi3SetInt32: unsafe extern "C" fn(Inst, Vr, size_t, *const i32, size_t) -> c_int;
    fmi3SetUInt32: unsafe extern "C" fn(Inst, Vr, size_t, *const u32, size_t) -> c_int;
    fmi3SetInt64: unsafe extern "C" fn(Inst, Vr, size_t, *const i64, size_t) -> c_int;
    fmi3SetUInt64: unsafe extern "C" fn(Inst, Vr, size_t, *const u64, size_t) -> c_int;
    fmi3SetBoolean: unsafe extern "C" fn(Inst, Vr, size_t, *const u8, size_t) -> c_int;
    fmi3SetString: unsafe extern "C" fn(Inst, Vr, size_t, *const *const c_char, size_t) -> c_int;
    fmi3SetBinary: unsafe extern "C" fn(Inst, Vr, size_t, *const size_t, *const *const u8, size_t) -> c_int;
    fmi3SetClock: unsafe extern "C" fn(Inst, Vr, size_t, *const u8) -> c_int;
    fmi3GetNumberOfVariableDependencies: unsafe extern "C" fn(Inst, u32, *mut size_t) -> c_int;
    fmi3GetFMUState: unsafe extern "C" fn(Inst, *mut State) -> c_int;
    fmi3SetFMUState: unsafe extern "C" fn(Inst, State) -> c_int;
    fmi3FreeFMUState: unsafe extern "C" fn(Inst, *mut State) -> c_int;
    fmi3SerializedFMUStateSize: unsafe extern "C" fn(Inst, State, *mut size_t) -> c_int;
    fmi3SerializeFMUState: unsafe extern "C" fn(Inst, State, *mut u8, size_t) -> c_int;
    fmi3DeserializeFMUState: unsafe extern "C" fn(Inst, *const u8, size_t, *mut State) -> c_int;
    fmi3GetDirectionalDerivative: unsafe extern "C" fn(Inst, Vr, size_t, Vr, size_t, *const f64,
        size_t, *mut f64, size_t) -> c_int;
    fmi3GetAdjointDerivative: unsafe extern "C" fn(Inst, Vr, size_t, Vr, size_t, *const f64,
        size_t, *mut f64, size_t) -> c_int;
    fmi3EnterConfigurationMode: unsafe extern "C" fn(Inst) -> c_int;
    fmi3ExitConfigurationMode: unsafe extern "C" fn(Inst) -> c_int;
    fmi3GetIntervalDecimal: unsafe extern "C" fn(Inst, Vr, size_t, *mut f64, *mut c_int) -> c_int;
    fmi3SetIntervalDecimal: unsafe extern "C" fn(Inst, Vr, size_t, *const f64) -> c_int;
    fmi3EvaluateDiscreteStates: unsafe extern "C" fn(Inst) -> c_int;
    fmi3UpdateDiscreteStates: unsafe extern "C" fn(Inst, *mut u8, *mut u8, *mut u8, *mut u8,
        *mut u8, *mut f64) -> c_int;
    fmi3EnterContinuousTimeMode: unsafe extern "C" fn(Inst) -> c_int;
    fmi3CompletedIntegratorStep: unsafe extern "C" fn(Inst, u8, *mut u8, *mut u8) -> c_int;
    fmi3SetTime: unsafe extern "C" fn(Inst, f64) -> c_int;
    fmi3SetContinuousStates: unsafe extern "C" fn(Inst, *const f64, size_t) -> c_int;
    fmi3GetContinuousStateDerivatives: unsafe extern "C" fn(Inst, *mut f64, size_t) -> c_int;
    fmi3GetEventIndicators: unsafe extern "C" fn(Inst, *mut f64, size_t) -> c_int;
    fmi3GetContinuousStates: unsafe extern "C" fn(Inst, *mut f64, size_t) -> c_int;
    fmi3GetNominalsOfContinuousStates: unsafe extern "C" fn(Inst, *mut f64, size_t) -> c_int;
    fmi3GetNumberOfEventIndicators: unsafe extern "C" fn(Inst, *mut size_t) -> c_int;
    fmi3GetNumberOfContinuousStates: unsafe extern "C" fn(Inst, *mut size_t) -> c_int;
    fmi3EnterStepMode: unsafe extern "C" fn(Inst) -> c_int;
    fmi3GetOutputDerivatives: unsafe extern "C" fn(Inst, Vr, size_t, *const i32, *mut f64, size_t) -> c_int;
    fmi3DoStep: unsafe extern "C" fn(Inst, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int;
    fmi3ActivateModelPartition: unsafe extern "C" fn(Inst, u32, f64) -> c_int;
}

/// A binary's FMI 3.0 functions (or those linked into this process).
pub type Library3 = crate::loader::Loaded<Fns3>;

/// The FMI 3.0 logger: appends (status, category, message) to the
/// [`Messages`] that `env` points to.
///
/// # Safety
/// `env` must be NULL or point to a live [`Messages`]; the strings NULL or
/// NUL-terminated.
pub unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the caller's contract is push_message's.
    unsafe { crate::loader::push_message(env, status, category, message) }
}

/// Which interface an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind3 {
    CoSimulation,
    ModelExchange,
}

/// One FMI 3.0 instance; dropping it calls fmi3FreeInstance.
pub struct Instance3 {
    pub lib: Arc<Library3>,
    pub c: Inst,
    pub kind: Kind3,
    pub messages: Box<Messages>,
}

// SAFETY: an FMU instance may be used from any thread, one at a time.
unsafe impl Send for Instance3 {}

impl Instance3 {
    /// fmi3InstantiateCoSimulation (no Event Mode, no early return, no
    /// intermediate variables); Err with the log on NULL.
    pub fn co_simulation(
        lib: &Arc<Library3>,
        name: &str,
        token: &str,
        logging_on: bool,
    ) -> Result<Instance3, String> {
        Self::new(lib, name, token, logging_on, Kind3::CoSimulation)
    }

    /// fmi3InstantiateModelExchange; Err with the log on NULL.
    pub fn model_exchange(
        lib: &Arc<Library3>,
        name: &str,
        token: &str,
        logging_on: bool,
    ) -> Result<Instance3, String> {
        Self::new(lib, name, token, logging_on, Kind3::ModelExchange)
    }

    fn new(
        lib: &Arc<Library3>,
        name: &str,
        token: &str,
        logging_on: bool,
        kind: Kind3,
    ) -> Result<Instance3, String> {
        let messages: Box<Messages> = Box::default();
        let env = &*messages as *const Messages as *mut c_void;
        let (n, t) = (
            CString::new(name).unwrap_or_default(),
            CString::new(token).unwrap_or_default(),
        );
        let f = &lib.fns;
        let c = match kind {
            // SAFETY: valid strings; the logger's environment outlives the instance.
            Kind3::CoSimulation => unsafe {
                (f.fmi3InstantiateCoSimulation)(
                    n.as_ptr(),
                    t.as_ptr(),
                    ptr::null(),
                    0,
                    logging_on as u8,
                    0,
                    0,
                    ptr::null(),
                    0,
                    env,
                    Some(log_message),
                    ptr::null(),
                )
            },
            // SAFETY: as above.
            Kind3::ModelExchange => unsafe {
                (f.fmi3InstantiateModelExchange)(
                    n.as_ptr(),
                    t.as_ptr(),
                    ptr::null(),
                    0,
                    logging_on as u8,
                    env,
                    Some(log_message),
                )
            },
        };
        if c.is_null() {
            let function = format!("fmi3Instantiate{kind:?}");
            return Err(crate::loader::null_instance(&function, &messages));
        }
        Ok(Instance3 {
            lib: lib.clone(),
            c,
            kind,
            messages,
        })
    }

    pub fn fns(&self) -> &Fns3 {
        &self.lib.fns
    }

    /// Ok for fmi3OK and fmi3Warning, else Err with the status and the last message.
    pub fn check(&self, status: c_int) -> Result<(), String> {
        crate::loader::check(status, &self.messages)
    }

    /// fmi3EnterInitializationMode(start 0, stop), the Float64 parameters,
    /// fmi3ExitInitializationMode.
    pub fn init(&self, stop: Option<f64>, reals: &[(u32, f64)]) -> Result<(), String> {
        let f = self.fns();
        let (defined, stop) = (stop.is_some() as u8, stop.unwrap_or(0.0));
        // SAFETY: a live instance.
        self.check(unsafe { (f.fmi3EnterInitializationMode)(self.c, 0, 0.0, 0.0, defined, stop) })?;
        for &(vr, x) in reals {
            self.check(self.set_f64(&[vr], &[x]))?;
        }
        // SAFETY: a live instance.
        self.check(unsafe { (f.fmi3ExitInitializationMode)(self.c) })
    }

    pub fn set_f64(&self, vr: &[u32], x: &[f64]) -> c_int {
        // SAFETY: arrays of the stated lengths.
        unsafe { (self.fns().fmi3SetFloat64)(self.c, vr.as_ptr(), vr.len(), x.as_ptr(), x.len()) }
    }

    pub fn get_f64(&self, vr: &[u32], x: &mut [f64]) -> c_int {
        // SAFETY: arrays of the stated lengths.
        unsafe {
            (self.fns().fmi3GetFloat64)(self.c, vr.as_ptr(), vr.len(), x.as_mut_ptr(), x.len())
        }
    }

    /// fmi3DoStep; the status and lastSuccessfulTime.
    pub fn do_step(&self, t: f64, h: f64) -> (c_int, f64) {
        let (mut e, mut s, mut r, mut last) = (0u8, 0u8, 0u8, f64::NAN);
        // SAFETY: a live instance and writable outputs.
        let st =
            unsafe { (self.fns().fmi3DoStep)(self.c, t, h, 1, &mut e, &mut s, &mut r, &mut last) };
        (st, last)
    }

    /// fmi3GetFMUState into a new state.
    pub fn get_state(&self) -> Result<State, String> {
        let mut s: State = ptr::null_mut();
        // SAFETY: a live instance and a valid out pointer.
        self.check(unsafe { (self.fns().fmi3GetFMUState)(self.c, &mut s) })?;
        Ok(s)
    }

    /// fmi3SetFMUState.
    // The FMU compares `s` with its own live states before any use.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_state(&self, s: State) -> c_int {
        // SAFETY: a live instance; the FMU checks that `s` is one of its own.
        unsafe { (self.fns().fmi3SetFMUState)(self.c, s) }
    }

    /// fmi3FreeFMUState; `*s` is NULL afterwards.
    pub fn free_state(&self, s: &mut State) -> c_int {
        // SAFETY: a live instance and a valid pointer to a state pointer.
        unsafe { (self.fns().fmi3FreeFMUState)(self.c, s) }
    }

    /// fmi3SerializedFMUStateSize and fmi3SerializeFMUState.
    // The FMU compares `s` with its own live states before any use.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, s: State) -> Result<Vec<u8>, String> {
        let f = self.fns();
        let mut n: size_t = 0;
        // SAFETY: a live instance and a valid out pointer.
        self.check(unsafe { (f.fmi3SerializedFMUStateSize)(self.c, s, &mut n) })?;
        let mut buf = vec![0u8; n];
        // SAFETY: a live instance and a buffer of `n` bytes.
        self.check(unsafe { (f.fmi3SerializeFMUState)(self.c, s, buf.as_mut_ptr(), n) })?;
        Ok(buf)
    }

    /// The instance's current FMU state, serialized (get, serialize, free).
    pub fn snapshot(&self) -> Result<Vec<u8>, String> {
        let mut s = self.get_state()?;
        let bytes = self.serialize(s);
        self.check(self.free_state(&mut s))?;
        bytes
    }

    /// fmi3DeserializeFMUState into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<State, String> {
        let mut s: State = ptr::null_mut();
        // SAFETY: a live instance, a buffer of the stated length, a valid out pointer.
        self.check(unsafe {
            (self.fns().fmi3DeserializeFMUState)(self.c, bytes.as_ptr(), bytes.len(), &mut s)
        })?;
        Ok(s)
    }

    /// The number of messages so far.
    pub fn n_messages(&self) -> usize {
        self.messages.lock().map(|m| m.len()).unwrap_or(0)
    }

    /// The messages from position `from` on.
    pub fn messages_since(&self, from: usize) -> Vec<(c_int, String, String)> {
        self.messages
            .lock()
            .map(|m| m.get(from..).unwrap_or_default().to_vec())
            .unwrap_or_default()
    }

    /// The text of the last log message, or "".
    pub fn last_message(&self) -> String {
        crate::loader::last_message(&self.messages)
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed exactly once.
        unsafe { (self.lib.fns.fmi3FreeInstance)(self.c) }
    }
}
