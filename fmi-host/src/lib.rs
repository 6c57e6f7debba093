//! A small native FMI 2.0 master (Co-Simulation, and Model Exchange calls;
//! the FMI 3.0 functions in [`fmi3`]): loads an FMU binary with
//! dlopen and calls its C ABI exactly as a C master would. Tests use it to
//! abuse the ABI; benchmarks use it to time `fmi2DoStep` without Python.
//!
//! The logger is variadic in C, and Rust cannot define a variadic function;
//! the FMUs always call it as `(…, "%s", text)`, so a six-argument callee
//! reads the text correctly under the x86-64 and AArch64 Linux calling
//! conventions, which are the platforms this project builds for.
#![allow(non_snake_case)]

use fmi_layer::types::*;
use libc::{c_char, c_int, c_void, size_t};
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

pub mod closed_loop;
pub mod fmi3;
pub mod loader;
pub mod metrics;
pub mod shadow;
pub mod shadow3;

/// The value reference of the variable `name` in model `M`'s table.
pub fn vr_of<M: fmi_layer::Model>(name: &str) -> Option<u32> {
    M::info().vr(name)
}

type Vr = *const fmi2ValueReference;

loader::fmi_functions! {
    /// The FMU's exported FMI 2.0 functions, resolved once.
    struct Fns, in_process_fns, __fmi2_functions, Fns;
    fmi2GetVersion: unsafe extern "C" fn() -> fmi2String;
    fmi2GetTypesPlatform: unsafe extern "C" fn() -> fmi2String;
    fmi2Instantiate: unsafe extern "C" fn(fmi2String, c_int, fmi2String, fmi2String,
        *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    fmi2FreeInstance: unsafe extern "C" fn(fmi2Component);
    fmi2SetDebugLogging: unsafe extern "C" fn(fmi2Component, fmi2Boolean, size_t, *const fmi2String) -> c_int;
    fmi2SetupExperiment: unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> c_int;
    fmi2EnterInitializationMode: unsafe extern "C" fn(fmi2Component) -> c_int;
    fmi2ExitInitializationMode: unsafe extern "C" fn(fmi2Component) -> c_int;
    fmi2Terminate: unsafe extern "C" fn(fmi2Component) -> c_int;
    fmi2Reset: unsafe extern "C" fn(fmi2Component) -> c_int;
    fmi2GetReal: unsafe extern "C" fn(fmi2Component, Vr, size_t, *mut f64) -> c_int;
    fmi2GetInteger: unsafe extern "C" fn(fmi2Component, Vr, size_t, *mut c_int) -> c_int;
    fmi2GetBoolean: unsafe extern "C" fn(fmi2Component, Vr, size_t, *mut c_int) -> c_int;
    fmi2GetString: unsafe extern "C" fn(fmi2Component, Vr, size_t, *mut fmi2String) -> c_int;
    fmi2SetReal: unsafe extern "C" fn(fmi2Component, Vr, size_t, *const f64) -> c_int;
    fmi2SetInteger: unsafe extern "C" fn(fmi2Component, Vr, size_t, *const c_int) -> c_int;
    fmi2SetBoolean: unsafe extern "C" fn(fmi2Component, Vr, size_t, *const c_int) -> c_int;
    fmi2SetString: unsafe extern "C" fn(fmi2Component, Vr, size_t, *const fmi2String) -> c_int;
    fmi2GetFMUstate: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> c_int;
    fmi2SetFMUstate: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> c_int;
    fmi2FreeFMUstate: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> c_int;
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut size_t) -> c_int;
    fmi2SerializeFMUstate: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut c_char, size_t) -> c_int;
    fmi2DeSerializeFMUstate: unsafe extern "C" fn(fmi2Component, *const c_char, size_t, *mut fmi2FMUstate) -> c_int;
    fmi2DoStep: unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> c_int;
    fmi2CancelStep: unsafe extern "C" fn(fmi2Component) -> c_int;
    fmi2GetStatus: unsafe extern "C" fn(fmi2Component, c_int, *mut c_int) -> c_int;
    fmi2GetRealStatus: unsafe extern "C" fn(fmi2Component, c_int, *mut f64) -> c_int;
    fmi2GetBooleanStatus: unsafe extern "C" fn(fmi2Component, c_int, *mut c_int) -> c_int;
    fmi2GetIntegerStatus: unsafe extern "C" fn(fmi2Component, c_int, *mut c_int) -> c_int;
    fmi2GetStringStatus: unsafe extern "C" fn(fmi2Component, c_int, *mut fmi2String) -> c_int;
    fmi2GetDirectionalDerivative: unsafe extern "C" fn(fmi2Component, Vr, size_t, Vr, size_t,
        *const f64, *mut f64) -> c_int;
    fmi2SetRealInputDerivatives: unsafe extern "C" fn(fmi2Component, Vr, size_t, *const c_int,
        *const f64) -> c_int;
    fmi2GetRealOutputDerivatives: unsafe extern "C" fn(fmi2Component, Vr, size_t, *const c_int,
        *mut f64) -> c_int;
    fmi2SetTime: unsafe extern "C" fn(fmi2Component, f64) -> c_int;
    fmi2SetContinuousStates: unsafe extern "C" fn(fmi2Component, *const f64, size_t) -> c_int;
    fmi2GetContinuousStates: unsafe extern "C" fn(fmi2Component, *mut f64, size_t) -> c_int;
    fmi2GetDerivatives: unsafe extern "C" fn(fmi2Component, *mut f64, size_t) -> c_int;
    fmi2GetNominalsOfContinuousStates: unsafe extern "C" fn(fmi2Component, *mut f64, size_t) -> c_int;
    fmi2GetEventIndicators: unsafe extern "C" fn(fmi2Component, *mut f64, size_t) -> c_int;
    fmi2EnterEventMode: unsafe extern "C" fn(fmi2Component) -> c_int;
    fmi2NewDiscreteStates: unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> c_int;
    fmi2EnterContinuousTimeMode: unsafe extern "C" fn(fmi2Component) -> c_int;
    fmi2CompletedIntegratorStep: unsafe extern "C" fn(fmi2Component, fmi2Boolean,
        *mut fmi2Boolean, *mut fmi2Boolean) -> c_int;
}

/// A loaded FMI 2.0 binary (or the FMI functions linked into this process).
pub type Library = loader::Loaded<Fns>;

/// Where `./build-fmu.sh` puts the shipped binaries: the cdylibs linked by
/// zig against old glibc symbol versions, in the directory of the target
/// triple (the host tools stay in `target/release/`).
pub const SHIPPED_DIR: &str = "target/x86_64-unknown-linux-gnu/release";

/// The shipped release binary of one of this workspace's FMUs, as built by
/// `./build-fmu.sh` ([`SHIPPED_DIR`]`/lib<name>.so`, the file in its `.fmu`).
/// The environment variable `FMI_HOST_BINARIES` names another directory
/// (scripts/soak.sh --tsan points it at binaries built with ThreadSanitizer).
pub fn workspace_binary(cargo_lib: &str) -> PathBuf {
    if let Some(dir) = std::env::var_os("FMI_HOST_BINARIES") {
        return PathBuf::from(dir).join(cargo_lib);
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    root.join(SHIPPED_DIR).join(cargo_lib)
}

/// Log messages received by one instance: (status, category, text).
pub type Messages = Mutex<Vec<(c_int, String, String)>>;

unsafe extern "C" fn logger6(
    env: *mut c_void,
    _name: fmi2String,
    status: c_int,
    category: fmi2String,
    _fmt: fmi2String,
    text: *const c_char,
) {
    // SAFETY: env is the &Messages we put in componentEnvironment, which the
    // Instance keeps alive for as long as the FMU instance exists; the FMU
    // passes NUL-terminated strings.
    unsafe { loader::push_message(env, status, category, text) }
}

/// The callbacks struct for an instance logging into `sink`.
pub fn callbacks(sink: &Messages) -> fmi2CallbackFunctions {
    callbacks_with(logger6, sink as *const Messages as *mut c_void)
}

/// A logger as the FMUs call it: the C logger without its variadic tail,
/// `(env, instanceName, status, category, "%s", text)` (see the module
/// documentation).
pub type Logger6 =
    unsafe extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String, *const c_char);

/// The callbacks struct with `logger`, the component environment `env`,
/// and no memory functions.
pub fn callbacks_with(logger: Logger6, env: *mut c_void) -> fmi2CallbackFunctions {
    type Var = unsafe extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String, ...);
    fmi2CallbackFunctions {
        // SAFETY: see the module documentation on the variadic logger.
        logger: Some(unsafe { std::mem::transmute::<Logger6, Var>(logger) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: env,
    }
}

/// One FMU instance. Dropping it frees the instance.
pub struct Instance {
    pub lib: Arc<Library>,
    pub c: fmi2Component,
    pub messages: Box<Messages>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY: an FMU instance may be used from any thread, one at a time.
unsafe impl Send for Instance {}

impl Instance {
    /// fmi2Instantiate as Co-Simulation; Err with the logged text on NULL.
    pub fn new(
        lib: &Arc<Library>,
        name: &str,
        guid: &str,
        logging_on: bool,
    ) -> Result<Instance, String> {
        Self::of_type(lib, name, guid, logging_on, 1)
    }

    /// fmi2Instantiate as Model Exchange; Err with the logged text on NULL.
    pub fn new_me(
        lib: &Arc<Library>,
        name: &str,
        guid: &str,
        logging_on: bool,
    ) -> Result<Instance, String> {
        Self::of_type(lib, name, guid, logging_on, 0)
    }

    /// fmi2Instantiate with `fmu_type` (0 Model Exchange, 1 Co-Simulation).
    pub fn of_type(
        lib: &Arc<Library>,
        name: &str,
        guid: &str,
        logging_on: bool,
        fmu_type: c_int,
    ) -> Result<Instance, String> {
        let messages: Box<Messages> = Box::default();
        let cb = Box::new(callbacks(&messages));
        let (n, g) = (
            CString::new(name).unwrap_or_default(),
            CString::new(guid).unwrap_or_default(),
        );
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (lib.fns.fmi2Instantiate)(
                n.as_ptr(),
                fmu_type,
                g.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*cb,
                0,
                logging_on as c_int,
            )
        };
        if c.is_null() {
            return Err(loader::null_instance("fmi2Instantiate", &messages));
        }
        Ok(Instance {
            lib: lib.clone(),
            c,
            messages,
            _callbacks: cb,
        })
    }

    pub fn fns(&self) -> &Fns {
        &self.lib.fns
    }

    /// SetupExperiment(start, stop), Enter- and ExitInitializationMode, with
    /// the given Real and Integer parameters set in between.
    pub fn init(
        &self,
        stop: Option<f64>,
        reals: &[(u32, f64)],
        ints: &[(u32, i32)],
    ) -> Result<(), String> {
        self.init_with(stop, reals, ints, &[])
    }

    /// [`Instance::init`] that also sets Boolean parameters.
    pub fn init_with(
        &self,
        stop: Option<f64>,
        reals: &[(u32, f64)],
        ints: &[(u32, i32)],
        bools: &[(u32, bool)],
    ) -> Result<(), String> {
        let f = self.fns();
        let stop_defined = stop.is_some() as c_int;
        let stop = stop.unwrap_or(0.0);
        // SAFETY: a live instance.
        self.check(unsafe { (f.fmi2SetupExperiment)(self.c, 0, 0.0, 0.0, stop_defined, stop) })?;
        // SAFETY: a live instance.
        self.check(unsafe { (f.fmi2EnterInitializationMode)(self.c) })?;
        for &(vr, x) in reals {
            // SAFETY: a live instance; arrays of length 1.
            self.check(unsafe { (f.fmi2SetReal)(self.c, &vr, 1, &x) })?;
        }
        for &(vr, x) in ints {
            // SAFETY: a live instance; arrays of length 1.
            self.check(unsafe { (f.fmi2SetInteger)(self.c, &vr, 1, &x) })?;
        }
        for &(vr, x) in bools {
            let b = x as c_int;
            // SAFETY: a live instance; arrays of length 1.
            self.check(unsafe { (f.fmi2SetBoolean)(self.c, &vr, 1, &b) })?;
        }
        // SAFETY: a live instance.
        self.check(unsafe { (f.fmi2ExitInitializationMode)(self.c) })
    }

    /// Ok for fmi2OK and fmi2Warning, else Err with the status and the last message.
    pub fn check(&self, status: c_int) -> Result<(), String> {
        loader::check(status, &self.messages)
    }

    pub fn set_real(&self, vr: &[u32], x: &[f64]) -> c_int {
        assert_eq!(vr.len(), x.len());
        // SAFETY: arrays of the stated length.
        unsafe { (self.fns().fmi2SetReal)(self.c, vr.as_ptr(), vr.len(), x.as_ptr()) }
    }

    pub fn get_real(&self, vr: &[u32], x: &mut [f64]) -> c_int {
        assert_eq!(vr.len(), x.len());
        // SAFETY: arrays of the stated length.
        unsafe { (self.fns().fmi2GetReal)(self.c, vr.as_ptr(), vr.len(), x.as_mut_ptr()) }
    }

    pub fn set_integer(&self, vr: &[u32], x: &[i32]) -> c_int {
        assert_eq!(vr.len(), x.len());
        // SAFETY: arrays of the stated length.
        unsafe { (self.fns().fmi2SetInteger)(self.c, vr.as_ptr(), vr.len(), x.as_ptr()) }
    }

    pub fn get_integer(&self, vr: &[u32], x: &mut [i32]) -> c_int {
        assert_eq!(vr.len(), x.len());
        // SAFETY: arrays of the stated length.
        unsafe { (self.fns().fmi2GetInteger)(self.c, vr.as_ptr(), vr.len(), x.as_mut_ptr()) }
    }

    /// fmi2Reset.
    pub fn reset(&self) -> c_int {
        // SAFETY: a live instance.
        unsafe { (self.fns().fmi2Reset)(self.c) }
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&self) -> Result<fmi2FMUstate, String> {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: a live instance and a valid out pointer.
        self.check(unsafe { (self.fns().fmi2GetFMUstate)(self.c, &mut s) })?;
        Ok(s)
    }

    /// fmi2GetFMUstate into an existing state of this instance.
    pub fn update_state(&self, s: &mut fmi2FMUstate) -> Result<(), String> {
        // SAFETY: a live instance and a valid out pointer.
        self.check(unsafe { (self.fns().fmi2GetFMUstate)(self.c, s) })
    }

    /// fmi2SetFMUstate.
    // The FMU compares `s` with its own live states before any use, so a
    // foreign or stale pointer is refused, not dereferenced.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_state(&self, s: fmi2FMUstate) -> Result<(), String> {
        // SAFETY: a live instance; the FMU checks that `s` is one of its own.
        self.check(unsafe { (self.fns().fmi2SetFMUstate)(self.c, s) })
    }

    /// fmi2FreeFMUstate; `*s` is NULL afterwards.
    pub fn free_state(&self, s: &mut fmi2FMUstate) -> Result<(), String> {
        // SAFETY: a live instance and a valid pointer to a state pointer.
        self.check(unsafe { (self.fns().fmi2FreeFMUstate)(self.c, s) })
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate.
    // The FMU compares `s` with its own live states before any use, so a
    // foreign or stale pointer is refused, not dereferenced.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, s: fmi2FMUstate) -> Result<Vec<u8>, String> {
        let f = self.fns();
        let mut n: size_t = 0;
        // SAFETY: a live instance and a valid out pointer.
        self.check(unsafe { (f.fmi2SerializedFMUstateSize)(self.c, s, &mut n) })?;
        let mut buf = vec![0u8; n];
        let out = buf.as_mut_ptr() as *mut c_char;
        // SAFETY: a live instance and a buffer of `n` bytes.
        self.check(unsafe { (f.fmi2SerializeFMUstate)(self.c, s, out, n) })?;
        Ok(buf)
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<fmi2FMUstate, String> {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: a live instance, a buffer of the stated length, a valid out pointer.
        self.check(unsafe {
            (self.fns().fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                &mut s,
            )
        })?;
        Ok(s)
    }

    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        // SAFETY: a live instance.
        unsafe { (self.fns().fmi2DoStep)(self.c, t, h, 1) }
    }

    /// The text of the last log message, or "".
    pub fn last_message(&self) -> String {
        loader::last_message(&self.messages)
    }

    /// Whether any log message contains `needle`.
    pub fn logged(&self, needle: &str) -> bool {
        self.messages
            .lock()
            .map(|m| m.iter().any(|x| x.2.contains(needle)))
            .unwrap_or(false)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed exactly once.
        unsafe { (self.lib.fns.fmi2FreeInstance)(self.c) }
    }
}
