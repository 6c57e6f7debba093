//! Randomized call sequences through the C ABI (abuse and
//! endurance): for each FMU, a fixed-seed xorshift PRNG drives more than
//! 20,000 calls of random FMI functions with random arguments (NaN, ±Inf,
//! huge, negative, zero, NULL arrays and NULL out-pointers where the standard
//! lets the FMU detect them, foreign FMU states, the other FMU's component,
//! garbage serialized states). Dangling non-null pointers are never passed.
//!
//! Next to the FMUs runs a shadow of the FMI 2.0 Co-Simulation state machine,
//! written from the standard's table (section 4.2.4; `fmi_host::shadow`), not taken from the
//! layer. After every call the test checks:
//! - the status is one of fmi2OK..fmi2Pending, and never fmi2Fatal (a Fatal
//!   means a panic reached the boundary);
//! - a call the standard forbids in the shadow state returns fmi2Error and
//!   logs "<function>: not allowed in state <state>", which also proves the
//!   FMU's own state equals the shadow's; in particular after an fmi2Error
//!   only the calls the standard allows do anything;
//! - every refusal that can be predicted from the arguments (NULL arrays,
//!   unknown or mistyped value references, non-settable variables, NaN/Inf,
//!   bad step sizes, wrong communication points, the stop time, bad status
//!   kinds, unknown log categories, foreign or corrupted FMU states) happens,
//!   with fmi2Error and a logged message, and every predicted success happens;
//! - a call that returns fmi2Error, and every getter, leaves the instance's
//!   data unchanged (compared through its own serialized FMU state);
//! - every serialized state the FMU hands out is accepted back.
//!
//!
//! The Model Exchange instances of the example FMU and of the plant get the
//! same kind of oracle from one shared driver (the section "Model
//! Exchange" below), with a shadow of the Model Exchange state machine
//! (section 3.2.3).
//!
//! A watchdog fails the test if the sequence does not finish in time (a hang).

mod common;
use common::rng::Rng;
use common::*;
use fmi_host::shadow::{ALL_F, F, ME_F, MeF, MeS, S};
use fmi_host::{Instance, Library, Messages, callbacks};
use fmi_layer::export::time_tolerance;
use fmi_layer::types::*;
use fmi_layer::{BaseType, Kind, Model};
use fmu_controller::Controller;
use fmu_plant::{Orifice, P_START_DEFAULT, Params, Plant, State};
use libc::{c_char, c_int, size_t};
use std::ffi::CString;
use std::ptr;
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

/// Random operations per FMU (the helper calls that check the results come
/// on top of these).
const OPS: u64 = 25_000;
/// How long one FMU's sequence may take (about 1 s in debug; 120 s leaves
/// room for a slow machine; scripts/memcheck.sh raises it for valgrind
/// through FMI_HOST_WATCHDOG_S).
fn watchdog() -> Duration {
    let s = std::env::var("FMI_HOST_WATCHDOG_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(120);
    Duration::from_secs(s)
}

// ------------------------------------------------------------------ PRNG

impl Rng {
    /// `chance(p)`, except never when `tame`.
    fn wild(&mut self, tame: bool, p: f64) -> bool {
        !tame && self.chance(p)
    }
}

// ---------------------------------------------------- the shadow machine

// The states, functions and call-order tables of the FMI 2.0 standard live in
// fmi_host::shadow (shared with the fuzz targets in fuzz/).

/// The shadow of one FMU state (fmi2FMUstate or serialized bytes).
#[derive(Debug, Clone, Copy)]
struct Shadow {
    s: S,
    stop: Option<f64>,
    /// Whether a parameter was set since the last reset: only then may
    /// fmi2ExitInitializationMode refuse.
    touched: bool,
}

impl Shadow {
    fn fresh() -> Shadow {
        Shadow {
            s: S::Instantiated,
            stop: None,
            touched: false,
        }
    }
}

struct Slot {
    inst: Instance,
    sh: Shadow,
    /// Live FMU states of this instance and their shadows.
    states: Vec<(fmi2FMUstate, Shadow)>,
}

/// What the check after a call expects.
#[derive(Debug, Clone)]
enum Expect {
    /// fmi2OK (or a warning).
    Ok,
    /// fmi2Error, and a logged message containing this text.
    Error(&'static str),
    /// Either; an error must come with a message containing this text.
    OkOr(&'static str),
    /// fmi2OK, or fmi2Discard for a status the FMU cannot give.
    OkOrDiscard,
}

// ------------------------------------------------------------ the fuzzer

struct Fuzz<M: Model> {
    rng: Rng,
    lib: Arc<Library>,
    guid: String,
    slots: Vec<Slot>,
    /// An instance of the other FMU: its component and one of its states
    /// are passed here as foreign pointers.
    witness: Instance,
    witness_state: fmi2FMUstate,
    /// A serialized state of the other FMU.
    witness_blob: Vec<u8>,
    /// Serialized states handed out by instances of this FMU.
    blobs: Vec<(Vec<u8>, Shadow)>,
    /// Callbacks for the raw fmi2Instantiate calls (kept alive).
    _sink: Box<Messages>,
    cb: Box<fmi2CallbackFunctions>,
    stats: Stats,
    /// Set for the calls that move an instance along its life cycle: their
    /// arguments are valid, so the sequence gets past the state machine.
    tame: bool,
    progress: Arc<Mutex<String>>,
    _m: std::marker::PhantomData<M>,
}

#[derive(Debug, Default)]
struct Stats {
    ops: u64,
    calls: u64,
    by_status: [u64; 6],
    refused_by_state: u64,
    after_error: u64,
    model_step_errors: u64,
    steps_ok: u64,
    exits_ok: u64,
    instantiated: u64,
}

fn fnv(bytes: &[u8]) -> u64 {
    fmi_layer::export::fnv1a(0xcbf2_9ce4_8422_2325, bytes)
}

impl<M: Model> Fuzz<M> {
    fn new(lib: Arc<Library>, guid: String, other: (Arc<Library>, String), seed: u64) -> Self {
        let witness = Instance::new(&other.0, "witness", &other.1, false).expect("witness");
        let witness_state = witness.get_state().expect("witness state");
        let witness_blob = witness.serialize(witness_state).expect("witness blob");
        let sink: Box<Messages> = Box::default();
        let cb = Box::new(callbacks(&sink));
        Fuzz {
            rng: Rng(seed),
            lib,
            guid,
            slots: Vec::new(),
            witness,
            witness_state,
            witness_blob,
            blobs: Vec::new(),
            _sink: sink,
            cb,
            stats: Stats::default(),
            tame: false,
            progress: Arc::new(Mutex::new(String::new())),
            _m: std::marker::PhantomData,
        }
    }

    fn note(&self, what: String) {
        if let Ok(mut p) = self.progress.lock() {
            *p = what;
        }
    }

    fn count(&mut self, status: c_int) -> c_int {
        self.stats.calls += 1;
        assert!(
            (0..=5).contains(&status),
            "status {status} is not an fmi2Status"
        );
        self.stats.by_status[status as usize] += 1;
        status
    }

    fn instantiate_valid(&mut self) {
        let logging = self.rng.chance(0.2);
        let n = self.stats.instantiated;
        let inst = Instance::new(&self.lib, &format!("fuzz{n}"), &self.guid, logging)
            .expect("a valid fmi2Instantiate must succeed");
        self.stats.calls += 1;
        self.stats.instantiated += 1;
        self.slots.push(Slot {
            inst,
            sh: Shadow::fresh(),
            states: Vec::new(),
        });
    }

    /// fmi2Instantiate with one bad argument: must return NULL.
    fn instantiate_bad(&mut self) {
        let f = self.lib.fns;
        let good_guid = CString::new(self.guid.clone()).unwrap();
        let bad_guid = c"{00000000-0000-0000-0000-000000000000}";
        let mut no_logger = *self.cb;
        no_logger.logger = None;
        let case = self.rng.below(8);
        let (name, ty, guid, cb): (fmi2String, c_int, fmi2String, *const fmi2CallbackFunctions) =
            match case {
                0 => (c"x".as_ptr(), 1, bad_guid.as_ptr(), &*self.cb),
                // Model Exchange is a bad type only for a Co-Simulation-only model.
                1 => {
                    let ty = if M::MODEL_EXCHANGE { -1 } else { 0 };
                    (c"x".as_ptr(), ty, good_guid.as_ptr(), &*self.cb)
                }
                2 => (c"x".as_ptr(), 7, good_guid.as_ptr(), &*self.cb),
                3 => (ptr::null(), 1, good_guid.as_ptr(), &*self.cb),
                4 => (c"".as_ptr(), 1, good_guid.as_ptr(), &*self.cb),
                5 => (c"x".as_ptr(), 1, ptr::null(), &*self.cb),
                6 => (c"x".as_ptr(), 1, good_guid.as_ptr(), ptr::null()),
                _ => (c"x".as_ptr(), 1, good_guid.as_ptr(), &no_logger),
            };
        self.note(format!("fmi2Instantiate bad case {case}"));
        // SAFETY: NULL or valid strings and callbacks.
        let c = unsafe { (f.fmi2Instantiate)(name, ty, guid, c"file:///tmp".as_ptr(), cb, 0, 0) };
        self.stats.calls += 1;
        if !c.is_null() {
            // SAFETY: a live instance we just got.
            unsafe { (f.fmi2FreeInstance)(c) };
            panic!("fmi2Instantiate bad case {case} returned an instance");
        }
    }

    /// The data of a slot, through GetFMUstate/Serialize/FreeFMUstate, all of
    /// which the standard allows in every state the shadow can be in.
    fn data(&mut self, i: usize) -> Data {
        let inst = &self.slots[i].inst;
        let mut st = inst.get_state().expect("fmi2GetFMUstate for a check");
        let blob = inst
            .serialize(st)
            .expect("fmi2SerializeFMUstate for a check");
        inst.free_state(&mut st)
            .expect("fmi2FreeFMUstate for a check");
        self.stats.calls += 4;
        Data::decode::<M>(&self.guid, &blob)
    }

    /// The current time of a slot in StepComplete or Terminated.
    fn now(&mut self, i: usize) -> f64 {
        let mut t = f64::NAN;
        // SAFETY: a live instance and a valid out pointer.
        let st = unsafe { (self.lib.fns.fmi2GetRealStatus)(self.slots[i].inst.c, 2, &mut t) };
        self.count(st);
        assert_eq!(
            st, 0,
            "fmi2GetRealStatus(LastSuccessfulTime) in StepComplete"
        );
        t
    }

    fn random_real(&mut self, start: Option<f64>) -> f64 {
        let s = start.unwrap_or(0.0);
        if self.tame {
            return if self.rng.chance(0.5) {
                s
            } else {
                s * (0.8 + 0.4 * self.rng.unit())
            };
        }
        match self.rng.below(14) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => -1.0,
            5 => 1e300,
            6 => -1e300,
            7 => 5e-324,
            8 => -s,
            9..=11 => s * (0.5 + 1.5 * self.rng.unit()),
            _ => s,
        }
    }

    fn random_vrs(&mut self, n: usize, ty: BaseType) -> Vec<u32> {
        let vars = M::info().variables;
        let typed: Vec<u32> = M::info()
            .indexed()
            .filter(|(_, v)| v.base_type() == ty)
            .map(|(vr, _)| vr)
            .collect();
        let tame = self.tame;
        (0..n)
            .map(|_| match if tame { 19 } else { self.rng.below(20) } {
                0 => vars.len() as u32,
                1 => u32::MAX,
                2 => self.rng.next() as u32,
                3 | 4 => self.rng.below(vars.len()) as u32,
                _ if !typed.is_empty() => {
                    let settable: Vec<u32> = typed
                        .iter()
                        .copied()
                        .filter(|&r| vars[r as usize].settable_during_init())
                        .collect();
                    if tame && !settable.is_empty() {
                        settable[self.rng.below(settable.len())]
                    } else {
                        typed[self.rng.below(typed.len())]
                    }
                }
                _ => self.rng.below(vars.len()) as u32,
            })
            .collect()
    }

    fn random_n(&mut self) -> usize {
        if self.tame {
            return self.rng.pick(&[1, 1, 2]);
        }
        self.rng.pick(&[0, 1, 1, 1, 2, 3, 5])
    }

    /// The expected outcome of fmi2Set<ty> of `vrs` in state `s`, with
    /// `bad_value(i)` telling whether element i's value is refused as such.
    fn predict_set(
        &self,
        vrs: &[u32],
        ty: BaseType,
        s: S,
        bad_value: impl Fn(usize) -> Option<&'static str>,
        in_range: impl Fn(usize) -> bool,
    ) -> Expect {
        let info = M::info();
        let during_init = matches!(s, S::Instantiated | S::InitializationMode);
        for (i, &r) in vrs.iter().enumerate() {
            let Some(v) = info.variable(r) else {
                return Expect::Error("unknown value reference");
            };
            if v.base_type() != ty {
                return Expect::Error(", not a");
            }
            let settable = if during_init {
                v.settable_during_init()
            } else {
                v.settable_after_init()
            };
            if !settable {
                return Expect::Error("cannot be set in state");
            }
            if let Some(why) = bad_value(i) {
                return Expect::Error(why);
            }
        }
        if !during_init && !(0..vrs.len()).all(in_range) {
            return Expect::Error("its m");
        }
        // A tunable parameter between steps is also checked by the model's
        // own rules (Model::retune), which may refuse it.
        let tunes = vrs.iter().any(|&r| {
            info.variable(r)
                .is_some_and(|v| v.causality == fmi_layer::Causality::Parameter)
        });
        if !during_init && tunes {
            return Expect::OkOr("the previous values are kept");
        }
        Expect::Ok
    }

    fn run(&mut self, ops: u64) {
        let mut live_check = 0u64;
        while self.stats.ops < ops {
            self.stats.ops += 1;
            if self.slots.is_empty() {
                self.instantiate_valid();
                continue;
            }
            match self.rng.below(100) {
                0 if self.slots.len() < 3 => self.instantiate_valid(),
                1 => self.instantiate_bad(),
                2 => {
                    // fmi2FreeInstance: NULL is ignored; else a random instance.
                    if self.rng.chance(0.3) {
                        // SAFETY: NULL is allowed.
                        unsafe { (self.lib.fns.fmi2FreeInstance)(ptr::null_mut()) };
                        self.stats.calls += 1;
                    } else if self.slots.len() > 1 || self.rng.chance(0.5) {
                        let i = self.rng.below(self.slots.len());
                        self.slots.swap_remove(i); // Drop calls fmi2FreeInstance
                        self.stats.calls += 1;
                    }
                }
                3 => {
                    // The inquiry functions.
                    // SAFETY: no arguments; static strings back.
                    let v = unsafe { std::ffi::CStr::from_ptr((self.lib.fns.fmi2GetVersion)()) };
                    assert_eq!(v.to_str(), Ok("2.0"));
                    // SAFETY: as above.
                    let p =
                        unsafe { std::ffi::CStr::from_ptr((self.lib.fns.fmi2GetTypesPlatform)()) };
                    assert_eq!(p.to_str(), Ok("default"));
                    self.stats.calls += 2;
                }
                4..=54 => {
                    // Along the life cycle, with valid arguments.
                    let i = self.rng.below(self.slots.len());
                    let f = self.rng.pick(match self.slots[i].sh.s {
                        S::Instantiated => &[
                            F::SetupExperiment,
                            F::EnterInitializationMode,
                            F::EnterInitializationMode,
                            F::SetReal,
                            F::SetInteger,
                        ][..],
                        S::InitializationMode => &[
                            F::ExitInitializationMode,
                            F::ExitInitializationMode,
                            F::SetReal,
                            F::SetInteger,
                            F::GetReal,
                        ][..],
                        S::StepComplete => &[
                            F::DoStep,
                            F::DoStep,
                            F::DoStep,
                            F::DoStep,
                            F::SetReal,
                            F::GetReal,
                            F::GetFMUstate,
                            F::SetFMUstate,
                            F::SerializeFMUstate,
                            F::DeSerializeFMUstate,
                        ][..],
                        S::Terminated => &[F::Reset, F::GetReal, F::SetFMUstate][..],
                        S::Error => &[F::Reset, F::SetFMUstate, F::SetFMUstate, F::GetReal][..],
                    });
                    self.tame = true;
                    self.call(i, f);
                    // A burst of steps, each one an operation of its own.
                    if f == F::DoStep {
                        for _ in 0..self.rng.below(12) {
                            if self.slots[i].sh.s != S::StepComplete || self.stats.ops >= ops {
                                break;
                            }
                            self.stats.ops += 1;
                            self.call(i, F::DoStep);
                        }
                    }
                    self.tame = false;
                }
                _ => {
                    let i = self.rng.below(self.slots.len());
                    let f = self.rng.pick(&ALL_F);
                    self.call(i, f);
                }
            }
            live_check += 1;
            if live_check == 1000 {
                live_check = 0;
                // Every slot is still a live, consistent instance.
                for i in 0..self.slots.len() {
                    let _ = self.data(i);
                }
            }
        }
    }

    /// One random call of `f` on slot `i`, checked against the shadow.
    fn call(&mut self, i: usize, f: F) {
        let s = self.slots[i].sh.s;
        let name = f.c_name();
        // Sometimes the component is NULL or the other FMU's component: the
        // call must be refused without touching anything.
        let which = if self.tame { 49 } else { self.rng.below(50) };
        let foreign = which == 0;
        let null = which == 1;
        let c = common::component(foreign, null, self.witness.c, self.slots[i].inst.c);
        let before = self.data(i);
        let n_msgs = self.slots[i].inst.messages.lock().map(|m| m.len()).unwrap();
        let n_witness = self.witness.messages.lock().map(|m| m.len()).unwrap();
        self.note(format!("op {}: {name} in {s:?}", self.stats.ops));

        let (status, expect, after) = self.dispatch(i, f, c, s);
        let status = self.count(status);
        assert_ne!(
            status,
            4,
            "{name} returned fmi2Fatal: {:?}",
            self.slots.get(i).map(|x| x.inst.last_message())
        );

        if foreign || null {
            assert_eq!(status, 3, "{name} with a NULL or foreign component");
            assert_eq!(
                self.witness.messages.lock().map(|m| m.len()).unwrap(),
                n_witness,
                "{name}: the other FMU's instance was touched"
            );
            assert_eq!(self.data(i), before, "{name}: foreign call changed data");
            self.slots[i].sh.s = s;
            return;
        }

        let new_msgs: Vec<(c_int, String, String)> = self.slots[i]
            .inst
            .messages
            .lock()
            .map(|m| m[n_msgs..].to_vec())
            .unwrap();
        let error_logged = |needle: &str| {
            new_msgs.iter().any(|(st, cat, text)| {
                *st == 3
                    && cat == "logStatusError"
                    && text.starts_with(&format!("{name}: "))
                    && text.contains(needle)
            })
        };
        let ctx =
            || format!("{name} in {s:?}, expected {expect:?}, got {status}; log {new_msgs:?}");

        if !f.allowed(s) {
            self.stats.refused_by_state += 1;
            if s == S::Error {
                self.stats.after_error += 1;
            }
            assert_eq!(status, 3, "{}", ctx());
            assert!(
                error_logged(&format!("not allowed in state {s:?}")),
                "{}",
                ctx()
            );
            assert_eq!(self.data(i), before, "{}: refused call changed data", ctx());
            self.slots[i].sh.s = S::Error;
            return;
        }

        match &expect {
            Expect::Ok => assert!(status <= 1, "{}", ctx()),
            Expect::Error(needle) => {
                assert_eq!(status, 3, "{}", ctx());
                assert!(error_logged(needle), "{}", ctx());
            }
            Expect::OkOr(needle) => {
                assert!(status <= 1 || status == 3, "{}", ctx());
                if status == 3 {
                    assert!(error_logged(needle), "{}", ctx());
                }
            }
            Expect::OkOrDiscard => assert!(matches!(status, 0 | 2), "{}", ctx()),
        }
        if status == 3 {
            let model_step_failure = f == F::DoStep && matches!(expect, Expect::OkOr(_));
            if model_step_failure {
                self.stats.model_step_errors += 1;
            } else {
                assert_eq!(
                    self.data(i),
                    before,
                    "{}: a refused call changed data",
                    ctx()
                );
            }
            self.slots[i].sh.s = S::Error;
            return;
        }
        let pure = matches!(
            f,
            F::GetReal
                | F::GetInteger
                | F::GetBoolean
                | F::GetString
                | F::GetStatus
                | F::GetRealStatus
                | F::GetIntegerStatus
                | F::GetBooleanStatus
                | F::GetStringStatus
                | F::GetFMUstate
                | F::SerializedFMUstateSize
                | F::SerializeFMUstate
                | F::DeSerializeFMUstate
                | F::FreeFMUstate
                | F::SetDebugLogging
        );
        if pure {
            assert_eq!(self.data(i), before, "{}: a getter changed data", ctx());
        }
        if let Some(sh) = after {
            self.slots[i].sh = sh;
        }
    }

    /// Performs the call; returns the status, the expectation and, on
    /// success, the new shadow.
    fn dispatch(
        &mut self,
        i: usize,
        f: F,
        c: fmi2Component,
        s: S,
    ) -> (c_int, Expect, Option<Shadow>) {
        let fns = self.lib.fns;
        let sh = self.slots[i].sh;
        // SAFETY (whole body): `c` is NULL, a live instance of this FMU or of
        // the other one; every array is NULL or a live buffer of the stated
        // length; every FMU state passed is NULL or a live state of some
        // live instance.
        unsafe {
            match f {
                F::SetDebugLogging => {
                    let names: &[&std::ffi::CStr] = &[
                        c"logEvents",
                        c"logStatusWarning",
                        c"logStatusError",
                        c"logAll",
                        c"logStatusDiscard",
                        c"logNoSuchCategory",
                        c"",
                    ];
                    let n = self.random_n();
                    let mut ptrs: Vec<fmi2String> = (0..n)
                        .map(|_| names[self.rng.below(names.len())].as_ptr())
                        .collect();
                    if n > 0 && self.rng.chance(0.1) {
                        let k = self.rng.below(n);
                        ptrs[k] = ptr::null();
                    }
                    let null_array = n > 0 && self.rng.chance(0.1);
                    let on = self.rng.below(2) as c_int;
                    let st = (fns.fmi2SetDebugLogging)(
                        c,
                        on,
                        n,
                        if null_array {
                            ptr::null()
                        } else {
                            ptrs.as_ptr()
                        },
                    );
                    let expect = if null_array {
                        Expect::Error("is NULL")
                    } else if let Some(p) = ptrs.iter().find(|p| {
                        p.is_null() || {
                            let t = std::ffi::CStr::from_ptr(**p).to_bytes();
                            t == b"logNoSuchCategory" || t.is_empty()
                        }
                    }) {
                        if p.is_null() {
                            Expect::Error("is NULL")
                        } else {
                            Expect::Error("unknown log category")
                        }
                    } else {
                        Expect::Ok
                    };
                    (st, expect, None)
                }
                F::SetupExperiment => {
                    let tol_def = self.rng.below(2) as c_int;
                    let tame = self.tame;
                    let tol = if tame {
                        1e-6
                    } else {
                        self.rng.pick(&[1e-6, 0.0, -1.0, f64::NAN, 1e300])
                    };
                    let start = self.rng.pick(if tame {
                        &[0.0, 0.0, 0.5, -1.0, 1e6][..]
                    } else {
                        &[0.0, 0.0, 0.0, 0.5, -1.0, 1e6, f64::NAN, f64::INFINITY][..]
                    });
                    let stop_def = self.rng.below(2) as c_int;
                    let stop = match if tame {
                        self.rng.pick(&[0, 1, 2, 7])
                    } else {
                        self.rng.below(8)
                    } {
                        0 => start + 0.01,
                        1 => start + 0.05,
                        2 => start + 1.0,
                        3 => start,
                        4 => start - 1.0,
                        5 => f64::NAN,
                        6 => f64::INFINITY,
                        _ => 1e300,
                    };
                    let st = (fns.fmi2SetupExperiment)(c, tol_def, tol, start, stop_def, stop);
                    let expect = if !start.is_finite() {
                        Expect::Error("startTime")
                    } else if stop_def != 0 && !(stop.is_finite() && stop >= start) {
                        Expect::Error("stopTime")
                    } else if tol_def != 0 && !(tol.is_finite() && tol > 0.0) {
                        Expect::Error("tolerance")
                    } else {
                        Expect::Ok
                    };
                    let after = Shadow {
                        stop: (stop_def != 0).then_some(stop),
                        ..sh
                    };
                    (st, expect, Some(after))
                }
                F::EnterInitializationMode => {
                    let st = (fns.fmi2EnterInitializationMode)(c);
                    let after = Shadow {
                        s: S::InitializationMode,
                        ..sh
                    };
                    (st, Expect::Ok, Some(after))
                }
                F::ExitInitializationMode => {
                    let st = (fns.fmi2ExitInitializationMode)(c);
                    let expect = if sh.touched {
                        Expect::OkOr("fmi2ExitInitializationMode: ")
                    } else {
                        Expect::Ok
                    };
                    if st <= 1 && f.allowed(s) {
                        self.stats.exits_ok += 1;
                    }
                    let after = Shadow {
                        s: S::StepComplete,
                        ..sh
                    };
                    (st, expect, Some(after))
                }
                F::Terminate => {
                    let st = (fns.fmi2Terminate)(c);
                    let after = Shadow {
                        s: S::Terminated,
                        ..sh
                    };
                    (st, Expect::Ok, Some(after))
                }
                F::Reset => {
                    let st = (fns.fmi2Reset)(c);
                    (st, Expect::Ok, Some(Shadow::fresh()))
                }
                F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => {
                    let ty = match f {
                        F::GetReal => BaseType::Real,
                        F::GetInteger => BaseType::Integer,
                        F::GetBoolean => BaseType::Boolean,
                        _ => BaseType::String,
                    };
                    let n = self.random_n();
                    let vrs = self.random_vrs(n, ty);
                    let null_vr = n > 0 && self.rng.wild(self.tame, 0.05);
                    let null_val = n > 0 && self.rng.wild(self.tame, 0.05);
                    let vp = if null_vr { ptr::null() } else { vrs.as_ptr() };
                    let mut reals = vec![0.0f64; n];
                    let mut ints = vec![0 as c_int; n];
                    let mut strs = vec![ptr::null::<c_char>(); n];
                    let st = match f {
                        F::GetReal => (fns.fmi2GetReal)(
                            c,
                            vp,
                            n,
                            if null_val {
                                ptr::null_mut()
                            } else {
                                reals.as_mut_ptr()
                            },
                        ),
                        F::GetInteger => (fns.fmi2GetInteger)(
                            c,
                            vp,
                            n,
                            if null_val {
                                ptr::null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                        F::GetBoolean => (fns.fmi2GetBoolean)(
                            c,
                            vp,
                            n,
                            if null_val {
                                ptr::null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                        _ => (fns.fmi2GetString)(
                            c,
                            vp,
                            n,
                            if null_val {
                                ptr::null_mut()
                            } else {
                                strs.as_mut_ptr()
                            },
                        ),
                    };
                    let info = M::info();
                    let expect = if null_vr || null_val {
                        Expect::Error("is NULL")
                    } else if vrs.iter().any(|&r| info.variable(r).is_none()) {
                        // The first bad reference decides; a mistyped one
                        // may come before an unknown one.
                        Expect::Error("value reference")
                    } else if vrs
                        .iter()
                        .any(|&r| info.variable(r).map(|v| v.base_type()) != Some(ty))
                    {
                        Expect::Error(", not a")
                    } else if ty == BaseType::Real {
                        Expect::OkOr("is not finite")
                    } else {
                        Expect::Ok
                    };
                    if st == 0 && ty == BaseType::Real {
                        assert!(
                            reals.iter().all(|x| x.is_finite()),
                            "fmi2GetReal returned a non-finite value with fmi2OK"
                        );
                    }
                    (st, expect, None)
                }
                F::SetReal => {
                    let n = self.random_n();
                    let vrs = self.random_vrs(n, BaseType::Real);
                    let info = M::info();
                    let vals: Vec<f64> = vrs
                        .iter()
                        .map(|&r| {
                            let start = info.variable(r).and_then(|v| match v.kind {
                                Kind::Real { start, .. } => start,
                                _ => None,
                            });
                            let input = info
                                .variable(r)
                                .is_some_and(|v| v.causality == fmi_layer::Causality::Input);
                            if self.tame && input && self.rng.chance(0.05) {
                                // Finite but far out: the next steps must fail
                                // cleanly (or cope), never crash or hang.
                                self.rng.pick(&[1e300, -1e300, 1e6, -1e6, 50.0, -50.0])
                            } else {
                                self.random_real(start)
                            }
                        })
                        .collect();
                    let null_vr = n > 0 && self.rng.wild(self.tame, 0.03);
                    let null_val = n > 0 && self.rng.wild(self.tame, 0.03);
                    let st = (fns.fmi2SetReal)(
                        c,
                        if null_vr { ptr::null() } else { vrs.as_ptr() },
                        n,
                        if null_val { ptr::null() } else { vals.as_ptr() },
                    );
                    let expect = if null_vr || null_val {
                        Expect::Error("is NULL")
                    } else {
                        self.predict_set(
                            &vrs,
                            BaseType::Real,
                            s,
                            |k| (!vals[k].is_finite()).then_some("not finite"),
                            |k| match info.variable(vrs[k]).map(|v| &v.kind) {
                                Some(Kind::Real { min, max, .. }) => {
                                    min.is_none_or(|lo| vals[k] >= lo)
                                        && max.is_none_or(|hi| vals[k] <= hi)
                                }
                                _ => true,
                            },
                        )
                    };
                    let touched = sh.touched || self.sets_parameter(&vrs);
                    (st, expect, Some(Shadow { touched, ..sh }))
                }
                F::SetInteger => {
                    let n = self.random_n();
                    let vrs = self.random_vrs(n, BaseType::Integer);
                    let choices: &[c_int] = if self.tame {
                        &[1, 1, 2]
                    } else {
                        &[1, 1, 2, 2, 3, 4, 5, 0, -1, 6, 99, i32::MIN, i32::MAX]
                    };
                    let vals: Vec<c_int> = (0..n).map(|_| self.rng.pick(choices)).collect();
                    let null_val = n > 0 && self.rng.wild(self.tame, 0.05);
                    let st = (fns.fmi2SetInteger)(
                        c,
                        vrs.as_ptr(),
                        n,
                        if null_val { ptr::null() } else { vals.as_ptr() },
                    );
                    let info = M::info();
                    let expect = if null_val {
                        Expect::Error("is NULL")
                    } else {
                        self.predict_set(
                            &vrs,
                            BaseType::Integer,
                            s,
                            |k| match info.variable(vrs[k]).map(|v| &v.kind) {
                                Some(Kind::Enumeration { ty, .. })
                                    if vals[k] < 1 || vals[k] as usize > ty.items.len() =>
                                {
                                    Some("is not an item")
                                }
                                _ => None,
                            },
                            |_| true,
                        )
                    };
                    let touched = sh.touched || self.sets_parameter(&vrs);
                    (st, expect, Some(Shadow { touched, ..sh }))
                }
                F::SetBoolean => {
                    let n = self.random_n();
                    let vrs = self.random_vrs(n, BaseType::Boolean);
                    let vals: Vec<c_int> = (0..n).map(|_| self.rng.pick(&[0, 1, 2, -1])).collect();
                    let st = (fns.fmi2SetBoolean)(c, vrs.as_ptr(), n, vals.as_ptr());
                    let expect = self.predict_set(&vrs, BaseType::Boolean, s, |_| None, |_| true);
                    (st, expect, None)
                }
                F::SetString => {
                    let n = self.random_n();
                    let vrs = self.random_vrs(n, BaseType::String);
                    let vals: Vec<fmi2String> = (0..n)
                        .map(|_| {
                            if self.rng.chance(0.3) {
                                ptr::null()
                            } else {
                                c"text %s %n".as_ptr()
                            }
                        })
                        .collect();
                    let st = (fns.fmi2SetString)(c, vrs.as_ptr(), n, vals.as_ptr());
                    // No String variables: any reference is refused.
                    let expect = if n == 0 {
                        Expect::Ok
                    } else {
                        Expect::Error("value reference")
                    };
                    (st, expect, None)
                }
                F::GetFMUstate => {
                    let case = self.rng.below(10);
                    let own = self.own_state(i);
                    let mut slot: fmi2FMUstate = match case {
                        0..=4 => ptr::null_mut(),
                        5..=7 if own.is_some() => own
                            .map(|k| self.slots[i].states[k].0)
                            .unwrap_or(ptr::null_mut()),
                        8 => self.foreign_state(i),
                        _ => ptr::null_mut(),
                    };
                    let prior = slot;
                    let null_arg = case == 9;
                    let st = (fns.fmi2GetFMUstate)(
                        c,
                        if null_arg { ptr::null_mut() } else { &mut slot },
                    );
                    let is_own =
                        !prior.is_null() && self.slots[i].states.iter().any(|x| x.0 == prior);
                    let expect = if null_arg {
                        Expect::Error("is NULL")
                    } else if !prior.is_null() && !is_own {
                        Expect::Error("neither NULL nor a state of this instance")
                    } else {
                        Expect::Ok
                    };
                    if st <= 1 && f.allowed(s) && !slot.is_null() {
                        if let Some(e) = self.slots[i].states.iter_mut().find(|x| x.0 == slot) {
                            e.1 = sh;
                        } else {
                            self.slots[i].states.push((slot, sh));
                        }
                    }
                    (st, expect, None)
                }
                F::SetFMUstate => {
                    let (p, target) = self.state_arg(i);
                    let st = (fns.fmi2SetFMUstate)(c, p);
                    match target {
                        Some(t) => (st, Expect::Ok, Some(t)),
                        None => (st, Expect::Error("not a live state of this instance"), None),
                    }
                }
                F::FreeFMUstate => {
                    let null_arg = self.rng.chance(0.05);
                    let (mut p, target) = self.state_arg(i);
                    let prior = p;
                    let st =
                        (fns.fmi2FreeFMUstate)(c, if null_arg { ptr::null_mut() } else { &mut p });
                    let expect = if null_arg {
                        Expect::Error("FMUstate is NULL")
                    } else if prior.is_null() || target.is_some() {
                        Expect::Ok
                    } else {
                        Expect::Error("not a live state of this instance")
                    };
                    if st <= 1 && f.allowed(s) && !null_arg && target.is_some() {
                        assert!(p.is_null(), "fmi2FreeFMUstate must set the state to NULL");
                        self.slots[i].states.retain(|x| x.0 != prior);
                    }
                    (st, expect, None)
                }
                F::SerializedFMUstateSize => {
                    let (p, target) = self.state_arg(i);
                    let null_size = self.rng.chance(0.1);
                    let mut size: size_t = 0;
                    let st = (fns.fmi2SerializedFMUstateSize)(
                        c,
                        p,
                        if null_size {
                            ptr::null_mut()
                        } else {
                            &mut size
                        },
                    );
                    let expect = if target.is_none() {
                        Expect::Error("not a live state")
                    } else if null_size {
                        Expect::Error("size is NULL")
                    } else {
                        Expect::Ok
                    };
                    (st, expect, None)
                }
                F::SerializeFMUstate => {
                    let (p, target) = self.state_arg(i);
                    let mut size: size_t = 0;
                    if target.is_some() {
                        let st = (fns.fmi2SerializedFMUstateSize)(c, p, &mut size);
                        self.count(st);
                    }
                    let wrong = self.rng.below(8);
                    let (n, null_buf) = match wrong {
                        0 => (size.saturating_sub(1), false),
                        1 => (size + 1, false),
                        2 => (0, false),
                        3 => (size, true),
                        _ => (size, false),
                    };
                    let mut buf = vec![0u8; n];
                    let st = (fns.fmi2SerializeFMUstate)(
                        c,
                        p,
                        if null_buf {
                            ptr::null_mut()
                        } else {
                            buf.as_mut_ptr() as *mut c_char
                        },
                        n,
                    );
                    let expect = if target.is_none() {
                        Expect::Error("not a live state")
                    } else if n != size {
                        Expect::Error("bytes")
                    } else if null_buf && n > 0 {
                        Expect::Error("is NULL")
                    } else {
                        Expect::Ok
                    };
                    if let Some(t) = target.filter(|_| st == 0 && f.allowed(s)) {
                        if self.blobs.len() >= 16 {
                            let k = self.rng.below(self.blobs.len());
                            self.blobs.swap_remove(k);
                        }
                        self.blobs.push((buf, t));
                    }
                    (st, expect, None)
                }
                F::DeSerializeFMUstate => {
                    let (bytes, sh_of, needle) = self.random_blob();
                    let null_bytes = !bytes.is_empty() && self.rng.chance(0.03);
                    let null_arg = self.rng.chance(0.03);
                    let own = self.own_state(i);
                    let mut slot: fmi2FMUstate = match self.rng.below(6) {
                        0 if own.is_some() => own
                            .map(|k| self.slots[i].states[k].0)
                            .unwrap_or(ptr::null_mut()),
                        1 => self.foreign_state(i),
                        _ => ptr::null_mut(),
                    };
                    let prior = slot;
                    let is_own =
                        !prior.is_null() && self.slots[i].states.iter().any(|x| x.0 == prior);
                    let st = (fns.fmi2DeSerializeFMUstate)(
                        c,
                        if null_bytes {
                            ptr::null()
                        } else {
                            bytes.as_ptr() as *const c_char
                        },
                        bytes.len(),
                        if null_arg { ptr::null_mut() } else { &mut slot },
                    );
                    let expect = if null_arg {
                        Expect::Error("FMUstate is NULL")
                    } else if null_bytes {
                        Expect::Error("is NULL")
                    } else if let Some(nd) = needle {
                        Expect::Error(nd)
                    } else if !prior.is_null() && !is_own {
                        Expect::Error("neither NULL nor a state of this instance")
                    } else {
                        Expect::Ok
                    };
                    if st <= 1 && f.allowed(s) && !slot.is_null() {
                        let t = sh_of.expect("a refused blob was accepted");
                        if let Some(e) = self.slots[i].states.iter_mut().find(|x| x.0 == slot) {
                            e.1 = t;
                        } else {
                            self.slots[i].states.push((slot, t));
                        }
                    }
                    (st, expect, None)
                }
                F::GetDirectionalDerivative => {
                    let vr = [0u32];
                    let dv = [1.0f64];
                    let mut out = [0.0f64];
                    let st = (fns.fmi2GetDirectionalDerivative)(
                        c,
                        vr.as_ptr(),
                        1,
                        vr.as_ptr(),
                        1,
                        dv.as_ptr(),
                        out.as_mut_ptr(),
                    );
                    // Value reference 0 is an input of both models: not an unknown.
                    let why = if M::PROVIDES_DIRECTIONAL_DERIVATIVE {
                        "is not a Real output"
                    } else {
                        "not provided"
                    };
                    (st, Expect::Error(why), None)
                }
                F::SetRealInputDerivatives => {
                    let vr = [0u32];
                    let order = [1 as c_int];
                    let v = [f64::NAN];
                    let st = (fns.fmi2SetRealInputDerivatives)(
                        c,
                        vr.as_ptr(),
                        1,
                        order.as_ptr(),
                        v.as_ptr(),
                    );
                    (st, Expect::Error("not used"), None)
                }
                F::GetRealOutputDerivatives => {
                    let vr = [0u32];
                    let order = [1 as c_int];
                    let mut v = [0.0f64];
                    let st = (fns.fmi2GetRealOutputDerivatives)(
                        c,
                        vr.as_ptr(),
                        1,
                        order.as_ptr(),
                        v.as_mut_ptr(),
                    );
                    (st, Expect::Error("not provided"), None)
                }
                F::DoStep => self.do_step(i, c, s),
                F::CancelStep => ((fns.fmi2CancelStep)(c), Expect::Error("not allowed"), None),
                F::GetStatus
                | F::GetRealStatus
                | F::GetIntegerStatus
                | F::GetBooleanStatus
                | F::GetStringStatus => {
                    let kind = self.rng.pick(&[0, 1, 2, 3, -1, 4, 1000]);
                    let null_out = self.rng.chance(0.1);
                    let mut r = 0.0f64;
                    let mut k: c_int = 0;
                    let mut p: fmi2String = ptr::null();
                    let st = match f {
                        F::GetStatus => (fns.fmi2GetStatus)(
                            c,
                            kind,
                            if null_out { ptr::null_mut() } else { &mut k },
                        ),
                        F::GetRealStatus => (fns.fmi2GetRealStatus)(
                            c,
                            kind,
                            if null_out { ptr::null_mut() } else { &mut r },
                        ),
                        F::GetIntegerStatus => (fns.fmi2GetIntegerStatus)(
                            c,
                            kind,
                            if null_out { ptr::null_mut() } else { &mut k },
                        ),
                        F::GetBooleanStatus => (fns.fmi2GetBooleanStatus)(
                            c,
                            kind,
                            if null_out { ptr::null_mut() } else { &mut k },
                        ),
                        _ => (fns.fmi2GetStringStatus)(
                            c,
                            kind,
                            if null_out { ptr::null_mut() } else { &mut p },
                        ),
                    };
                    let expect = if !(0..=3).contains(&kind) {
                        Expect::Error("is not an fmi2StatusKind")
                    } else if null_out {
                        Expect::Error("value is NULL")
                    } else {
                        Expect::OkOrDiscard
                    };
                    if st == 0 && f == F::GetRealStatus && kind == 2 {
                        assert!(r.is_finite());
                    }
                    (st, expect, None)
                }
            }
        }
    }

    /// fmi2DoStep with a random communication point and step.
    unsafe fn do_step(
        &mut self,
        i: usize,
        c: fmi2Component,
        s: S,
    ) -> (c_int, Expect, Option<Shadow>) {
        let sh = self.slots[i].sh;
        let now = if s == S::StepComplete && c == self.slots[i].inst.c {
            self.now(i)
        } else {
            0.0
        };
        let tame = self.tame;
        let t = match if tame { 19 } else { self.rng.below(20) } {
            0 => f64::NAN,
            1 => now + 1.0,
            2 => now - 1e-3,
            3 => now + 1e-12 * now.abs().max(1.0),
            4 => f64::INFINITY,
            _ => now,
        };
        // Only a step the stop time refuses may be long: the FMUs integrate
        // whatever they are asked to, and 1e300 s would never end.
        let bounded = sh.stop.is_some_and(|stop| stop - now <= 2.0);
        let h = match if tame {
            10 + self.rng.below(10)
        } else {
            self.rng.below(20)
        } {
            0 => 0.0,
            1 => -1e-5,
            2 => f64::NAN,
            3 => f64::INFINITY,
            4 => f64::NEG_INFINITY,
            5 if bounded => 1e300,
            6 if bounded => (sh.stop.unwrap() - now).max(1e-9),
            7 if bounded => (sh.stop.unwrap() - now) * 1.5 + 1e-3,
            8 => 1e-3 * self.rng.unit() + 1e-9,
            9 => 5e-324,
            10..=14 => 1e-4,
            _ => 1e-5,
        };
        let h = if !bounded && h.is_finite() && h > 1e-2 {
            1e-4
        } else {
            h
        };
        // SAFETY: `c` is NULL or a live component.
        let st = unsafe { (self.lib.fns.fmi2DoStep)(c, t, h, self.rng.below(2) as c_int) };
        let expect = if !(h.is_finite() && h > 0.0) {
            Expect::Error("communicationStepSize")
        } else if !t.is_finite() || (t - now).abs() > time_tolerance(now) {
            Expect::Error("currentCommunicationPoint")
        } else if sh
            .stop
            .is_some_and(|stop| now + h > stop + time_tolerance(stop))
        {
            Expect::Error("passes the stop time")
        } else {
            Expect::OkOr("failed")
        };
        if st <= 1 && s == S::StepComplete {
            self.stats.steps_ok += 1;
        }
        (st, expect, None)
    }

    fn sets_parameter(&self, vrs: &[u32]) -> bool {
        vrs.iter().any(|&r| {
            M::info()
                .variable(r)
                .is_some_and(|v| v.causality == fmi_layer::Causality::Parameter)
        })
    }

    fn own_state(&mut self, i: usize) -> Option<usize> {
        let n = self.slots[i].states.len();
        (n > 0).then(|| self.rng.below(n))
    }

    /// A live state that is not slot i's: another slot's, or the other FMU's.
    fn foreign_state(&mut self, i: usize) -> fmi2FMUstate {
        let others: Vec<fmi2FMUstate> = self
            .slots
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != i)
            .flat_map(|(_, s)| s.states.iter().map(|x| x.0))
            .collect();
        if !others.is_empty() && self.rng.chance(0.5) {
            others[self.rng.below(others.len())]
        } else {
            self.witness_state
        }
    }

    /// A state argument: one of slot i's (with its shadow), NULL or foreign.
    fn state_arg(&mut self, i: usize) -> (fmi2FMUstate, Option<Shadow>) {
        match if self.tame { 9 } else { self.rng.below(10) } {
            0 => (ptr::null_mut(), None),
            1 => (self.foreign_state(i), None),
            _ => match self.own_state(i) {
                Some(k) => {
                    let (p, t) = self.slots[i].states[k];
                    (p, Some(t))
                }
                None => (ptr::null_mut(), None),
            },
        }
    }

    /// Bytes for fmi2DeSerializeFMUstate: a good state of this FMU (its
    /// shadow), or a bad one (the text its refusal must contain).
    fn random_blob(&mut self) -> (Vec<u8>, Option<Shadow>, Option<&'static str>) {
        let good =
            (!self.blobs.is_empty()).then(|| self.blobs[self.rng.below(self.blobs.len())].clone());
        let case = if self.tame { 9 } else { self.rng.below(10) };
        match (case, good) {
            (0, _) => {
                let n = self.rng.below(300);
                let b: Vec<u8> = (0..n).map(|_| self.rng.next() as u8).collect();
                let needle = if n < 20 { "too short" } else { "bad magic" };
                (b, None, Some(needle))
            }
            (1, _) => (self.witness_blob.clone(), None, Some("another FMU")),
            (2, _) => (Vec::new(), None, Some("too short")),
            (3, Some((b, _))) => {
                let n = self.rng.below(b.len());
                let needle = if n < 20 { "too short" } else { "checksum" };
                (b[..n].to_vec(), None, Some(needle))
            }
            (4, Some((mut b, _))) => {
                b[8..12].copy_from_slice(&2u32.to_le_bytes());
                (b, None, Some("format version"))
            }
            (5, Some((mut b, _))) => {
                let k = 20 + self.rng.below(b.len() - 20);
                b[k] ^= 1 << self.rng.below(8);
                (b, None, Some("checksum"))
            }
            (6, Some((mut b, _))) => {
                // A consistent checksum over a body with an impossible machine
                // state: the layer must check the content, not only the sum.
                let glen = u64::from_le_bytes(b[20..28].try_into().unwrap()) as usize;
                let at = 28 + glen;
                b[at..at + 4].copy_from_slice(&77u32.to_le_bytes());
                let sum = fnv(&b[20..]);
                b[12..20].copy_from_slice(&sum.to_le_bytes());
                (b, None, Some("invalid machine state"))
            }
            (_, Some((b, t))) => (b, Some(t), None),
            (_, None) => (b"RSFMI2ST".to_vec(), None, Some("too short")),
        }
    }
}

impl<M: Model> Drop for Fuzz<M> {
    fn drop(&mut self) {
        let _ = self.witness.free_state(&mut self.witness_state);
    }
}

/// Runs the fuzzer on a thread, failing if it does not finish in time.
fn fuzz<M: Model>(
    label: &str,
    mine: (Arc<Library>, String),
    other: (Arc<Library>, String),
    seed: u64,
) {
    let progress = Arc::new(Mutex::new(String::from("starting")));
    let p2 = progress.clone();
    let (tx, rx) = mpsc::channel();
    let t0 = Instant::now();
    let worker = std::thread::spawn(move || {
        let mut fz = Fuzz::<M>::new(mine.0, mine.1, other, seed);
        fz.progress = p2;
        fz.run(OPS);
        let stats = std::mem::take(&mut fz.stats);
        drop(fz);
        let _ = tx.send(stats);
    });
    let limit = watchdog();
    match rx.recv_timeout(limit) {
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            // The worker panicked before sending: re-raise its panic.
            if let Err(e) = worker.join() {
                std::panic::resume_unwind(e);
            }
            unreachable!("the worker ended without a result");
        }
        Ok(stats) => {
            eprintln!("{label}: {stats:?} in {:?}", t0.elapsed());
            assert!(stats.ops >= 20_000);
            // The run must have reached the interesting parts, not only
            // bounced off the state machine.
            assert!(
                stats.steps_ok > 200,
                "{label}: only {} good steps",
                stats.steps_ok
            );
            assert!(
                stats.exits_ok > 50,
                "{label}: only {} initializations",
                stats.exits_ok
            );
            assert!(
                stats.after_error > 200,
                "{label}: {} calls after an error",
                stats.after_error
            );
            assert_eq!(stats.by_status[4], 0);
            assert!(stats.by_status[0] > 1000 && stats.by_status[3] > 1000);
            worker.join().unwrap();
        }
        Err(mpsc::RecvTimeoutError::Timeout) => {
            let last = progress.lock().map(|p| p.clone()).unwrap_or_default();
            panic!("{label}: no result after {limit:?} (hang?); last call: {last}");
        }
    }
}

#[test]
fn random_call_sequences_plant() {
    fuzz::<Plant>(
        "HydraulicServo",
        (plant_lib(), plant_guid()),
        (controller_lib(), controller_guid()),
        0x5eed_0001_dead_beef,
    );
}

#[test]
fn random_call_sequences_controller() {
    fuzz::<Controller>(
        "IntegralSMC",
        (controller_lib(), controller_guid()),
        (plant_lib(), plant_guid()),
        0x5eed_0002_cafe_f00d,
    );
}

// ---------------------------------------------------------- Model Exchange
//
// The same oracle for Model Exchange instances of the example FMU
// (der(x) = -k·x) and of the plant (P1, P2, v, y): a shadow of the Model
// Exchange state machine, written (in `fmi_host::shadow`) from the standard's table (section
// 3.2.3), and of the model's values, driven by one function
// ([`me_fuzz`]) for both; what differs per model is a [`MeModel`]. After
// every call: never fmi2Fatal; a call the table forbids returns fmi2Error
// with "<function>: not allowed in state <state>"; the Co-Simulation
// functions are refused; every predictable refusal (NaN or infinite states,
// inputs, time and seeds, wrong vector lengths, NULL arrays, parameters
// outside their states, the model's own rules) is an fmi2Error with its
// message, after which the states and the readable values are unchanged;
// and every answer that succeeds equals the shadow model bit for bit.

/// The shadow instance: state and the model's values.
#[derive(Debug, Clone, Copy)]
struct MeShadow<V> {
    s: MeS,
    v: V,
}

/// A directional derivative to ask for, and its predicted answer: the
/// result, or a needle of the refusal's message.
struct Directional {
    unknowns: Vec<u32>,
    knowns: Vec<u32>,
    seed: Vec<f64>,
    want: Result<Vec<f64>, String>,
}

/// One model's part of the Model Exchange oracle: its shadow values, the
/// random arguments it is driven with, and the answers it must give.
/// A refusal is predicted as a needle the message must contain; "…" in a
/// needle separates parts that must all occur.
trait MeModel {
    /// The shadow of the model's variables.
    type Vals: Copy + std::fmt::Debug;
    /// The values after instantiation and fmi2Reset (the table's starts).
    fn fresh(&self) -> Self::Vals;
    /// The number of continuous states.
    fn nx(&self) -> usize;
    /// A random fmi2SetReal in state `s` (one the table allows): value
    /// references, values, and the refusal predicted; without one, `next`
    /// takes the new values.
    fn set_real(
        &self,
        rng: &mut Rng,
        tame: bool,
        s: MeS,
        next: &mut Self::Vals,
    ) -> (Vec<u32>, Vec<f64>, Option<String>);
    /// The refusal fmi2ExitInitializationMode must give; without one,
    /// `next` becomes the initialized model.
    fn exit_init(&self, next: &mut Self::Vals) -> Option<String>;
    /// Value references fmi2GetReal is checked on, with their shadow values.
    fn readable(&self, v: &Self::Vals) -> (Vec<u32>, Vec<f64>);
    /// `nx` random states for fmi2SetContinuousStates.
    fn random_states(&self, rng: &mut Rng, tame: bool) -> Vec<f64>;
    /// The model's own refusal of finite states.
    fn refuse_states(&self, x: &[f64]) -> Option<String>;
    fn set_states(&self, v: &mut Self::Vals, x: &[f64]);
    fn states(&self, v: &Self::Vals) -> Vec<f64>;
    /// der(x), evaluated without fmi2GetDerivatives (`inst` may be read),
    /// or the model's refusal.
    fn derivatives(&self, inst: &Instance, v: &Self::Vals) -> Result<Vec<f64>, String>;
    fn nominals(&self) -> Vec<f64>;
    /// A random fmi2GetDirectionalDerivative and its answer.
    fn directional(
        &self,
        rng: &mut Rng,
        tame: bool,
        inst: &Instance,
        v: &Self::Vals,
    ) -> Directional;
}

/// Whether `m` contains every "…"-separated part of `needle`.
fn has_all(m: &str, needle: &str) -> bool {
    needle.split('…').all(|p| m.contains(p))
}

/// fmi2GetContinuousStates and fmi2GetReal equal the shadow bit for bit
/// (the shadow state must allow both).
fn me_check_kept<M: MeModel>(model: &M, inst: &Instance, v: &M::Vals, why: &str) {
    let f = *inst.fns();
    let nx = model.nx();
    let mut x = vec![f64::NAN; nx];
    // SAFETY: a live instance; an array of nx.
    let s = unsafe { (f.fmi2GetContinuousStates)(inst.c, x.as_mut_ptr(), nx) };
    assert_eq!(s, 0, "{why}: {}", inst.last_message());
    let want = model.states(v);
    assert_eq!(
        bits(&x),
        bits(&want),
        "{why}: states {x:?}, shadow {want:?}"
    );
    let (vrs, want) = model.readable(v);
    let mut got = vec![f64::NAN; vrs.len()];
    assert_eq!(
        inst.get_real(&vrs, &mut got),
        0,
        "{why}: {}",
        inst.last_message()
    );
    assert_eq!(
        bits(&got),
        bits(&want),
        "{why}: values {got:?}, shadow {want:?}"
    );
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Random Model Exchange calls per model (a Model Exchange instance
/// spends fewer of them between events than a Co-Simulation one between
/// steps, so there are more).
const ME_OPS: u64 = 4 * OPS;

/// Drives ME_OPS random Model Exchange calls against the shadow of `model`
/// and checks every answer (see the section's comment).
fn me_fuzz<M: MeModel>(
    label: &str,
    model: &M,
    lib: &Arc<Library>,
    guid: &str,
    seed: u64,
) -> MeStats {
    let ops = ME_OPS;
    let nx = model.nx();
    let mut rng = Rng(seed);
    let mut st = MeStats::default();
    let t0 = Instant::now();
    let limit = watchdog();
    let fresh = || MeShadow {
        s: MeS::Instantiated,
        v: model.fresh(),
    };
    let mut inst = Instance::new_me(lib, "me-fuzz", guid, false).expect("instantiate");
    let mut sh = fresh();
    let f = *inst.fns();
    for op in 0..ops {
        assert!(
            t0.elapsed() < limit,
            "{label}: no end after {limit:?} (hang?)"
        );
        if op % 5000 == 4999 {
            // A fresh instance now and then (fmi2FreeInstance in any state).
            inst = Instance::new_me(lib, "me-fuzz", guid, op % 2 == 0).expect("instantiate");
            sh = fresh();
        }
        // Mostly the next call of the life cycle, with plausible arguments
        // (tame) but sometimes wild ones; otherwise any call, any arguments.
        let progress = rng.chance(0.6);
        let func = if progress {
            me_progress(sh.s, &mut rng)
        } else {
            rng.pick(&ME_F)
        };
        let tame = progress && !rng.chance(0.1);
        let allowed = func.allowed(sh.s) == Some(true);
        let c = inst.c;
        // What the standard and the model say must happen: None = fmi2OK.
        let mut expect: Option<String> = None;
        let mut next = sh;
        // SAFETY (all calls below): a live instance; every pointer is NULL
        // (with a length the FMU checks) or valid for the stated length.
        let status = match func {
            MeF::SetupExperiment => unsafe { (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0) },
            MeF::EnterInitializationMode => {
                next.s = MeS::InitializationMode;
                unsafe { (f.fmi2EnterInitializationMode)(c) }
            }
            MeF::ExitInitializationMode => {
                expect = model.exit_init(&mut next.v);
                next.s = MeS::EventMode;
                unsafe { (f.fmi2ExitInitializationMode)(c) }
            }
            MeF::Terminate => {
                next.s = MeS::Terminated;
                unsafe { (f.fmi2Terminate)(c) }
            }
            MeF::Reset => {
                next = fresh();
                inst.reset()
            }
            MeF::SetReal => {
                let (vrs, vals, e) = model.set_real(&mut rng, tame, sh.s, &mut next.v);
                expect = e;
                inst.set_real(&vrs, &vals)
            }
            MeF::GetReal => {
                let (vrs, want) = model.readable(&sh.v);
                let mut got = vec![f64::NAN; vrs.len()];
                let s = inst.get_real(&vrs, &mut got);
                if s == 0 {
                    assert_eq!(bits(&got), bits(&want), "{label}: {got:?} in {:?}", sh.s);
                }
                s
            }
            MeF::SetTime => {
                let t = me_value(&mut rng, tame, 10.0);
                if !t.is_finite() {
                    expect = Some("not finite".into());
                }
                unsafe { (f.fmi2SetTime)(c, t) }
            }
            MeF::SetContinuousStates => {
                let mut x = model.random_states(&mut rng, tame);
                let n = if rng.wild(tame, 0.1) { nx + 1 } else { nx };
                let null = rng.wild(tame, 0.05);
                if n != nx {
                    expect = Some(format!("nx = {n}, but this model has {nx}"));
                } else if null {
                    expect = Some("x is NULL".into());
                } else if x.iter().any(|v| !v.is_finite()) {
                    expect = Some("not finite; the states are kept".into());
                } else if let Some(e) = model.refuse_states(&x) {
                    expect = Some(format!("{e}…; the states are kept"));
                } else {
                    model.set_states(&mut next.v, &x);
                    st.states_set += allowed as u64;
                }
                x.push(f64::NAN);
                let p = if null { ptr::null() } else { x.as_ptr() };
                unsafe { (f.fmi2SetContinuousStates)(c, p, n) }
            }
            MeF::GetContinuousStates | MeF::GetDerivatives | MeF::GetNominalsOfContinuousStates => {
                let n = if rng.wild(tame, 0.1) {
                    rng.pick(&[0, nx + 1])
                } else {
                    nx
                };
                let null = rng.wild(tame, 0.05);
                let mut want = Vec::new();
                if n != nx {
                    expect = Some(format!("the vector length = {n}, but this model has {nx}"));
                } else if null {
                    expect = Some("the output vector is NULL".into());
                } else if allowed {
                    // Evaluated before the call, which may read the FMU.
                    want = match func {
                        MeF::GetContinuousStates => model.states(&sh.v),
                        MeF::GetDerivatives => match model.derivatives(&inst, &sh.v) {
                            Ok(dx) => dx,
                            Err(e) => {
                                expect = Some(e);
                                vec![]
                            }
                        },
                        _ => model.nominals(),
                    };
                    if let Some(i) = want.iter().position(|v| !v.is_finite()) {
                        // Never a non-finite value with fmi2OK.
                        assert_eq!(func, MeF::GetDerivatives, "{label}: {want:?}");
                        expect = Some(format!("= {} is not finite at t = ", want[i]));
                    }
                }
                let mut out = vec![f64::NAN; nx + 1];
                let p = if null {
                    ptr::null_mut()
                } else {
                    out.as_mut_ptr()
                };
                let s = unsafe {
                    match func {
                        MeF::GetContinuousStates => (f.fmi2GetContinuousStates)(c, p, n),
                        MeF::GetDerivatives => (f.fmi2GetDerivatives)(c, p, n),
                        _ => (f.fmi2GetNominalsOfContinuousStates)(c, p, n),
                    }
                };
                if s == 0 && expect.is_none() {
                    assert_eq!(
                        bits(&out[..nx]),
                        bits(&want),
                        "{label}: {func:?} in {:?}: {:?}, expected {want:?}",
                        sh.s,
                        &out[..nx]
                    );
                    st.derivatives_checked += (func == MeF::GetDerivatives) as u64;
                }
                s
            }
            MeF::GetEventIndicators => {
                // Neither model has event indicators: the empty vector, or
                // a wrong length.
                if rng.wild(tame, 0.1) {
                    expect = Some("the vector length = 1, but this model has 0".into());
                    let mut z = [f64::NAN];
                    unsafe { (f.fmi2GetEventIndicators)(c, z.as_mut_ptr(), 1) }
                } else {
                    unsafe { (f.fmi2GetEventIndicators)(c, ptr::null_mut(), 0) }
                }
            }
            MeF::EnterEventMode => {
                next.s = MeS::EventMode;
                unsafe { (f.fmi2EnterEventMode)(c) }
            }
            MeF::NewDiscreteStates => {
                let null = rng.wild(tame, 0.1);
                let mut e = event_info_all_set(1.0);
                if null {
                    expect = Some("fmi2EventInfo is NULL".into());
                }
                let p = if null {
                    ptr::null_mut()
                } else {
                    &mut e as *mut _
                };
                let s = unsafe { (f.fmi2NewDiscreteStates)(c, p) };
                if s == 0 {
                    assert_eq!(
                        (
                            e.newDiscreteStatesNeeded,
                            e.terminateSimulation,
                            e.nextEventTimeDefined
                        ),
                        (0, 0, 0)
                    );
                }
                s
            }
            MeF::EnterContinuousTimeMode => {
                next.s = MeS::ContinuousTimeMode;
                unsafe { (f.fmi2EnterContinuousTimeMode)(c) }
            }
            MeF::CompletedIntegratorStep => {
                let (mut e, mut t) = (1, 1);
                let s = unsafe { (f.fmi2CompletedIntegratorStep)(c, 1, &mut e, &mut t) };
                if s == 0 {
                    assert_eq!((e, t), (0, 0));
                }
                s
            }
            MeF::GetDirectionalDerivative => {
                if !allowed {
                    // Refused by the state: no arrays needed.
                    let n = ptr::null();
                    unsafe {
                        (f.fmi2GetDirectionalDerivative)(
                            c,
                            n,
                            0,
                            n,
                            0,
                            ptr::null(),
                            ptr::null_mut(),
                        )
                    }
                } else {
                    let d = model.directional(&mut rng, tame, &inst, &sh.v);
                    if let Err(e) = &d.want {
                        expect = Some(e.clone());
                    }
                    let mut du = vec![f64::NAN; d.unknowns.len()];
                    let s = unsafe {
                        (f.fmi2GetDirectionalDerivative)(
                            c,
                            d.unknowns.as_ptr(),
                            d.unknowns.len(),
                            d.knowns.as_ptr(),
                            d.knowns.len(),
                            d.seed.as_ptr(),
                            du.as_mut_ptr(),
                        )
                    };
                    if let (0, Ok(want)) = (s, &d.want) {
                        assert_eq!(bits(&du), bits(want), "{label}: {du:?}, expected {want:?}");
                        st.jacobians_checked += 1;
                    }
                    s
                }
            }
            MeF::DoStep => inst.do_step(0.0, 0.1),
            MeF::GetRealStatus => {
                let mut x = 0.0;
                unsafe { (f.fmi2GetRealStatus)(c, 2, &mut x) }
            }
        };
        st.ops += 1;
        assert!(
            (0..=5).contains(&status),
            "{label}: {func:?}: status {status}"
        );
        st.by_status[status as usize] += 1;
        assert_ne!(
            status,
            4,
            "{label}: {func:?}: fmi2Fatal: {}",
            inst.last_message()
        );
        let name = func.c_name();
        match func.allowed(sh.s) {
            None => {
                assert_eq!(status, 3, "{label}: {name} on Model Exchange");
                let m = inst.last_message();
                assert!(
                    m.contains(&format!("{name}: a CoSimulation function")),
                    "{m}"
                );
                sh.s = MeS::Error;
            }
            Some(false) => {
                assert_eq!(status, 3, "{label}: {name} in {:?}", sh.s);
                let m = inst.last_message();
                let want = format!("{name}: not allowed in state {:?}", sh.s);
                assert!(m.contains(&want), "{label}: {m}, expected {want}");
                st.refused_by_state += 1;
                sh.s = MeS::Error;
            }
            Some(true) => match expect {
                None => {
                    assert_eq!(
                        status,
                        0,
                        "{label}: {name} in {:?}: {}",
                        sh.s,
                        inst.last_message()
                    );
                    sh = next;
                }
                Some(needle) => {
                    assert_eq!(
                        status, 3,
                        "{label}: {name} in {:?}: expected '{needle}'",
                        sh.s
                    );
                    let m = inst.last_message();
                    assert!(
                        has_all(&m, &needle),
                        "{label}: {name}: '{m}' lacks '{needle}'"
                    );
                    *st.refusals.entry(needle).or_default() += 1;
                    // Nothing changed (readable in the Error state unless
                    // the refusal came before initialization started).
                    if sh.s != MeS::Instantiated {
                        me_check_kept(model, &inst, &sh.v, &format!("after '{m}'"));
                        st.kept_checked += 1;
                    }
                    sh.s = MeS::Error;
                }
            },
        }
    }
    eprintln!("{label} (Model Exchange): {st:?} in {:?}", t0.elapsed());
    // The run must have reached the interesting parts.
    assert_eq!(st.ops, ops);
    assert!(st.derivatives_checked > 1000, "{label}: {st:?}");
    assert!(st.jacobians_checked > 800, "{label}: {st:?}");
    assert!(st.states_set > 500, "{label}: {st:?}");
    assert!(st.refused_by_state > 5000, "{label}: {st:?}");
    assert!(st.kept_checked > 1000, "{label}: {st:?}");
    assert!(
        st.by_status[0] > 20_000 && st.by_status[3] > 5000,
        "{label}: {st:?}"
    );
    st
}

#[derive(Debug, Default)]
struct MeStats {
    ops: u64,
    by_status: [u64; 6],
    refused_by_state: u64,
    derivatives_checked: u64,
    jacobians_checked: u64,
    states_set: u64,
    kept_checked: u64,
    /// Predicted refusals that happened, by needle.
    refusals: std::collections::BTreeMap<String, u64>,
}

/// A random Real: mostly moderate, sometimes NaN, ±Inf.
fn me_value(rng: &mut Rng, tame: bool, scale: f64) -> f64 {
    if rng.wild(tame, 0.1) {
        rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY])
    } else {
        (rng.unit() * 2.0 - 1.0) * scale
    }
}

/// The next call along the life cycle from `s`.
fn me_progress(s: MeS, rng: &mut Rng) -> MeF {
    match s {
        MeS::Instantiated => rng.pick(&[MeF::SetupExperiment, MeF::EnterInitializationMode]),
        MeS::InitializationMode => rng.pick(&[MeF::SetReal, MeF::ExitInitializationMode]),
        MeS::EventMode => rng.pick(&[
            MeF::NewDiscreteStates,
            MeF::EnterContinuousTimeMode,
            MeF::SetReal,
        ]),
        // Mostly the integrator's calls between two events.
        MeS::ContinuousTimeMode => rng.pick(&[
            MeF::SetTime,
            MeF::SetContinuousStates,
            MeF::SetContinuousStates,
            MeF::GetContinuousStates,
            MeF::GetDerivatives,
            MeF::GetDerivatives,
            MeF::GetDirectionalDerivative,
            MeF::SetReal,
            MeF::CompletedIntegratorStep,
            MeF::EnterEventMode,
        ]),
        MeS::Terminated | MeS::Error => MeF::Reset,
    }
}

// ------------------------------------------- the example FMU (Dahlquist)

/// The example FMU's value references; its shadow is `(k, x_start, x)`.
struct DahlquistMe {
    k: u32,
    x_start: u32,
    x: u32,
    der_x: u32,
}

#[derive(Debug, Clone, Copy)]
struct DahlquistVals {
    k: f64,
    x_start: f64,
    x: f64,
}

impl MeModel for DahlquistMe {
    type Vals = DahlquistVals;

    fn fresh(&self) -> DahlquistVals {
        // The table's start values.
        DahlquistVals {
            k: 1.0,
            x_start: 1.0,
            x: 1.0,
        }
    }

    fn nx(&self) -> usize {
        1
    }

    fn set_real(
        &self,
        rng: &mut Rng,
        tame: bool,
        s: MeS,
        next: &mut DahlquistVals,
    ) -> (Vec<u32>, Vec<f64>, Option<String>) {
        let which = if rng.chance(0.7) {
            self.k
        } else {
            self.x_start
        };
        let v = if rng.wild(tame, 0.1) {
            -rng.unit()
        } else {
            me_value(rng, tame, 1e3).abs()
        };
        let init = matches!(s, MeS::Instantiated | MeS::InitializationMode);
        let expect = if s == MeS::ContinuousTimeMode {
            Some("cannot be set in state ContinuousTimeMode")
        } else if which == self.x_start && !init {
            Some("cannot change after initialization")
        } else if !v.is_finite() {
            Some("not finite")
        } else if which == self.k && !init && v < 0.0 {
            Some("is below its minimum 0")
        } else {
            if which == self.k {
                next.k = v;
            } else {
                next.x_start = v;
                next.x = v;
            }
            None
        };
        (vec![which], vec![v], expect.map(String::from))
    }

    fn exit_init(&self, next: &mut DahlquistVals) -> Option<String> {
        if next.k < 0.0 {
            return Some("k =".into());
        }
        next.x = next.x_start;
        None
    }

    fn readable(&self, v: &DahlquistVals) -> (Vec<u32>, Vec<f64>) {
        (
            vec![self.k, self.x_start, self.x],
            vec![v.k, v.x_start, v.x],
        )
    }

    fn random_states(&self, rng: &mut Rng, tame: bool) -> Vec<f64> {
        vec![me_value(rng, tame, 1e3)]
    }

    fn refuse_states(&self, _: &[f64]) -> Option<String> {
        None
    }

    fn set_states(&self, v: &mut DahlquistVals, x: &[f64]) {
        v.x = x[0];
    }

    fn states(&self, v: &DahlquistVals) -> Vec<f64> {
        vec![v.x]
    }

    fn derivatives(&self, _: &Instance, v: &DahlquistVals) -> Result<Vec<f64>, String> {
        Ok(vec![-v.k * v.x])
    }

    fn nominals(&self) -> Vec<f64> {
        vec![1.0]
    }

    fn directional(
        &self,
        rng: &mut Rng,
        tame: bool,
        _: &Instance,
        v: &DahlquistVals,
    ) -> Directional {
        let seed = me_value(rng, tame, 10.0);
        let known = if rng.wild(tame, 0.1) { self.k } else { self.x };
        let want = if known == self.k {
            Err("is not a Real input or a continuous state".into())
        } else if !seed.is_finite() {
            Err("dvKnown[0]".into())
        } else {
            Ok(vec![-v.k * seed])
        };
        Directional {
            unknowns: vec![self.der_x],
            knowns: vec![known],
            seed: vec![seed],
            want,
        }
    }
}

#[test]
fn random_call_sequences_model_exchange_example() {
    let lib = fmi_host::Library::load(&fmi_host::workspace_binary("libdahlquist.so"))
        .unwrap_or_else(|e| panic!("{e}: run ./build-fmu.sh first"));
    let guid = fmi_layer::guid(<fmu_dahlquist::Dahlquist as Model>::info());
    let vr = |n: &str| vr::<fmu_dahlquist::Dahlquist>(n);
    let model = DahlquistMe {
        k: vr("k"),
        x_start: vr("x_start"),
        x: vr("x"),
        der_x: vr("der(x)"),
    };
    let st = me_fuzz("Dahlquist", &model, &lib, &guid, 0x5eed_0003_0bad_cafe);
    for needle in ["k =", "not finite; the states are kept", "dvKnown[0]"] {
        assert!(st.refusals.contains_key(needle), "{needle}: {st:?}");
    }
}

// ------------------------------------------------------------- the plant

/// The plant's value references. Its shadow is the start values, the
/// states, the inputs and B (the one physical parameter the sequence sets
/// before initialization); the other parameters keep their start values.
struct PlantMe {
    /// P1, P2, v, y, spool, spool_rate (the state vector's order; the
    /// servo valve's spool is constant with the default static valve).
    states: [u32; 6],
    ders: [u32; 4],
    /// u, d, F_load.
    inputs: [u32; 3],
    /// P1_start, P2_start, v_start, y_start.
    starts: [u32; 4],
    b: u32,
}

#[derive(Debug, Clone, Copy)]
struct PlantVals {
    x_start: [f64; 4],
    x: [f64; 6],
    /// u, d, F_load.
    w: [f64; 3],
    b: f64,
}

const PLANT_INPUTS: [&str; 3] = ["u", "d", "F_load"];
const PLANT_STARTS: [&str; 4] = ["P1_start", "P2_start", "v_start", "y_start"];
/// The plant's current parameters, read through fmi2GetReal,
/// fmi2GetInteger and fmi2GetBoolean.
fn plant_params(inst: &Instance) -> Params {
    let vr = vr::<Plant>;
    let get = |name: &str| {
        let mut x = [f64::NAN];
        assert_eq!(
            inst.get_real(&[vr(name)], &mut x),
            0,
            "{}",
            inst.last_message()
        );
        x[0]
    };
    let mut orifice = [0];
    assert_eq!(inst.get_integer(&[vr("orifice")], &mut orifice), 0);
    let (bools, mut b) = ([vr("end_stops"), vr("cavitation")], [0; 2]);
    let f = *inst.fns();
    // SAFETY: a live instance; arrays of 2.
    let s = unsafe { (f.fmi2GetBoolean)(inst.c, bools.as_ptr(), 2, b.as_mut_ptr()) };
    assert_eq!(s, 0, "{}", inst.last_message());
    Params {
        B: get("B"),
        Ps: get("Ps"),
        Pr: get("Pr"),
        m0: get("m0"),
        S1: get("S1"),
        S2: get("S2"),
        V0: get("V0"),
        m: get("m"),
        b: get("b"),
        kl: get("kl"),
        k: get("k"),
        alpha: get("alpha"),
        gamma: get("gamma"),
        orifice: Orifice::from_code(orifice[0]).expect("orifice"),
        end_stops: b[0] != 0,
        y_min: get("y_min"),
        y_max: get("y_max"),
        k_stop: get("k_stop"),
        d_stop: get("d_stop"),
        cavitation: b[1] != 0,
        air_fraction: get("air_fraction"),
        n_poly: get("n_poly"),
        P_dissolve: get("P_dissolve"),
    }
}

/// Whether both chamber volumes are positive at `y` (the nominal V0, S1,
/// S2, which the sequence never changes): -V0/S1 < y < V0/S2.
fn plant_in_stroke(y: f64) -> bool {
    let p = Params::NOMINAL;
    p.V0 + p.S1 * y > 0.0 && p.V0 - p.S2 * y > 0.0
}

impl PlantMe {
    /// A random value of state `i` (P1, P2, v, y): tame ones physically
    /// plausible (pressures in [Pr, Ps], y inside the stroke, beyond the
    /// end stops too), wild ones anywhere, sometimes not finite.
    fn state_value(rng: &mut Rng, tame: bool, i: usize) -> f64 {
        let p = Params::NOMINAL;
        let (lo, hi) = (-p.V0 / p.S1, p.V0 / p.S2);
        let between = |rng: &mut Rng, a: f64, b: f64| a + (b - a) * rng.unit();
        if rng.wild(tame, 0.05) {
            return rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        }
        if rng.wild(tame, 0.05) {
            // Finite, but too large for the equations.
            return rng.pick(&[1e300, -1e300]);
        }
        let wild = rng.wild(tame, 0.15);
        match (i, wild) {
            (0 | 1, false) => between(rng, p.Pr, p.Ps),
            (0 | 1, true) => between(rng, -1e7, 8e7),
            (2, false) => between(rng, -0.5, 0.5),
            (2, true) => between(rng, -50.0, 50.0),
            (_, false) => between(rng, 0.99 * lo, 0.99 * hi),
            (_, true) => between(rng, 1.5 * lo, 1.5 * hi),
        }
    }

    /// A random input `i` (u, d, F_load): tame ones within ±0.02 A,
    /// ±0.1 m/s, ±5 kN.
    fn input_value(rng: &mut Rng, tame: bool, i: usize) -> f64 {
        let scale = [0.02, 0.1, 5e3][i] * if rng.wild(tame, 0.1) { 100.0 } else { 1.0 };
        me_value(rng, tame, scale)
    }
}

impl MeModel for PlantMe {
    type Vals = PlantVals;

    fn nx(&self) -> usize {
        6
    }

    fn fresh(&self) -> PlantVals {
        // The table's start values; before initialization the states
        // follow the start values (the spool at rest, closed).
        let x = [P_START_DEFAULT, P_START_DEFAULT, 0.0, 0.0];
        PlantVals {
            x_start: x,
            x: [x[0], x[1], x[2], x[3], 0.0, 0.0],
            w: [0.0; 3],
            b: Params::NOMINAL.B,
        }
    }

    fn set_real(
        &self,
        rng: &mut Rng,
        tame: bool,
        state: MeS,
        next: &mut PlantVals,
    ) -> (Vec<u32>, Vec<f64>, Option<String>) {
        let init = matches!(state, MeS::Instantiated | MeS::InitializationMode);
        // Before initialization mostly start values and B, then inputs.
        if rng.chance(if init { 0.3 } else { 0.7 }) {
            // Inputs, settable in every state that allows fmi2SetReal; all
            // three at once or one. A refusal keeps all three.
            let idx: Vec<usize> = if rng.chance(0.3) {
                vec![0, 1, 2]
            } else {
                vec![rng.below(3)]
            };
            let vals: Vec<f64> = idx
                .iter()
                .map(|&i| Self::input_value(rng, tame, i))
                .collect();
            let vrs = idx.iter().map(|&i| self.inputs[i]).collect();
            let expect = match idx.iter().zip(&vals).find(|(_, v)| !v.is_finite()) {
                Some((&i, _)) => Some(format!(
                    "{} (vr {}) = …refused: not finite; the value is kept",
                    PLANT_INPUTS[i], self.inputs[i]
                )),
                None => {
                    for (&i, &v) in idx.iter().zip(&vals) {
                        next.w[i] = v;
                    }
                    None
                }
            };
            return (vrs, vals, expect);
        }
        // A start value or B: fixed parameters.
        let i = rng.below(5);
        let (vr, v) = if i < 4 {
            let p = Params::NOMINAL;
            let v = match Self::state_value(rng, tame, i) {
                // A tame start between the end stops.
                _ if i == 3 && tame => p.y_min + (p.y_max - p.y_min) * rng.unit(),
                v => v,
            };
            (self.starts[i], v)
        } else {
            let b = Params::NOMINAL.B;
            let v = if rng.wild(tame, 0.2) {
                2e6 * rng.unit()
            } else {
                b * (0.5 + 1.5 * rng.unit())
            };
            (self.b, v)
        };
        let expect = if state == MeS::ContinuousTimeMode {
            Some("cannot be set in state ContinuousTimeMode".into())
        } else if !init {
            Some("a fixed parameter and cannot change after initialization".into())
        } else if !v.is_finite() {
            Some("refused: not finite; the value is kept".into())
        } else {
            if i < 4 {
                next.x_start[i] = v;
                next.x[i] = v;
            } else {
                next.b = v;
            }
            None
        };
        (vec![vr], vec![v], expect)
    }

    fn exit_init(&self, next: &mut PlantVals) -> Option<String> {
        // The table's minima in table order (B, P1_start, P2_start), then
        // the model's rules in its order.
        let p = Params::NOMINAL;
        let xs = next.x_start;
        if next.b < 1e6 {
            return Some("B = …is below its minimum".into());
        }
        for (i, name) in PLANT_STARTS[..2].iter().enumerate() {
            if xs[i] < 0.0 {
                return Some(format!("{name} = …is below its minimum"));
            }
        }
        for (i, name) in PLANT_STARTS[..2].iter().enumerate() {
            if xs[i] > 2.0 * p.Ps {
                return Some(format!("parameter {name} = …violates the rule 0 <= {name}"));
            }
        }
        if !plant_in_stroke(xs[3]) {
            return Some("parameter y_start = …violates the rule -V0/S1 < y_start".into());
        }
        // With the end stops (the default), between them.
        if !(p.y_min..=p.y_max).contains(&xs[3]) {
            return Some("parameter y_start = …violates the rule y_min <= y_start <= y_max".into());
        }
        next.x = [xs[0], xs[1], xs[2], xs[3], 0.0, 0.0];
        None
    }

    fn readable(&self, v: &PlantVals) -> (Vec<u32>, Vec<f64>) {
        let mut vrs = Vec::with_capacity(12);
        let mut vals = Vec::with_capacity(12);
        for (vr, x) in self.states.iter().zip(v.x) {
            vrs.push(*vr);
            vals.push(x);
        }
        for (vr, x) in self.inputs.iter().zip(v.w) {
            vrs.push(*vr);
            vals.push(x);
        }
        for (vr, x) in self.starts.iter().zip(v.x_start) {
            vrs.push(*vr);
            vals.push(x);
        }
        vrs.push(self.b);
        vals.push(v.b);
        (vrs, vals)
    }

    fn random_states(&self, rng: &mut Rng, tame: bool) -> Vec<f64> {
        let mut x: Vec<f64> = (0..4).map(|i| Self::state_value(rng, tame, i)).collect();
        // The spool (constant with the static valve) at rest, drawn from
        // nothing: the sequence of the paper's four states stays the one
        // the refusal counts below were set with.
        x.extend([0.0, 0.0]);
        x
    }

    fn refuse_states(&self, x: &[f64]) -> Option<String> {
        (!plant_in_stroke(x[3])).then(|| "leaves the stroke".into())
    }

    fn set_states(&self, v: &mut PlantVals, x: &[f64]) {
        v.x.copy_from_slice(x);
    }

    fn states(&self, v: &PlantVals) -> Vec<f64> {
        v.x.to_vec()
    }

    /// `Params::rhs` with the parameters the FMU reports: this checks the
    /// FMI plumbing (the right states, inputs and parameters reach the
    /// model, the answer reaches the master unchanged), not the physics,
    /// which the physics module's own tests check.
    /// Outside the stroke (a start value before initialization) the
    /// plant refuses.
    fn derivatives(&self, inst: &Instance, v: &PlantVals) -> Result<Vec<f64>, String> {
        if !plant_in_stroke(v.x[3]) {
            return Err("leaves the stroke".into());
        }
        let x = State::new(v.x[0], v.x[1], v.x[2], v.x[3]);
        let mut f = plant_params(inst)
            .rhs(&x, v.w[0], v.w[1], v.w[2])
            .as_slice()
            .to_vec();
        // The static valve's spool does not move.
        f.extend([0.0, 0.0]);
        Ok(f)
    }

    fn nominals(&self) -> Vec<f64> {
        vec![1e7, 1e7, 1.0, 0.1, 0.02, 10.0]
    }

    /// All four derivatives with respect to one state or input, from
    /// `Params::jacobian` with the parameters the FMU reports (as in
    /// [`PlantMe::derivatives`]).
    fn directional(
        &self,
        rng: &mut Rng,
        tame: bool,
        inst: &Instance,
        v: &PlantVals,
    ) -> Directional {
        let seed = me_value(rng, tame, 10.0);
        let col = rng.below(7);
        let wrong = rng.wild(tame, 0.1);
        let known = match (wrong, col) {
            (true, _) => self.b,
            (false, 0..4) => self.states[col],
            (false, _) => self.inputs[col - 4],
        };
        let want = if wrong {
            Err("is not a Real input or a continuous state".into())
        } else if !seed.is_finite() {
            Err("dvKnown[0]".into())
        } else if !plant_in_stroke(v.x[3]) {
            Err("leaves the stroke".into())
        } else {
            let x = State::new(v.x[0], v.x[1], v.x[2], v.x[3]);
            let j = plant_params(inst).jacobian(&x, v.w[0], v.w[1], v.w[2]);
            let du: Vec<f64> = (0..4)
                .map(|i| {
                    let a = if col < 4 {
                        j.fx[(i, col)]
                    } else {
                        j.fw[(i, col - 4)]
                    };
                    // The layer's J·seed for one known.
                    std::iter::once(a * seed).sum::<f64>()
                })
                .collect();
            match du.iter().position(|d| !d.is_finite()) {
                Some(i) => Err(format!("dvUnknown[{i}] = ")),
                None => Ok(du),
            }
        };
        Directional {
            unknowns: self.ders.to_vec(),
            knowns: vec![known],
            seed: vec![seed],
            want,
        }
    }
}

#[test]
fn random_call_sequences_model_exchange_plant() {
    let vr = vr::<Plant>;
    let model = PlantMe {
        states: ["P1", "P2", "v", "y", "spool", "spool_rate"].map(vr),
        ders: ["der(P1)", "der(P2)", "der(v)", "der(y)"].map(vr),
        inputs: PLANT_INPUTS.map(vr),
        starts: PLANT_STARTS.map(vr),
        b: vr("B"),
    };
    let st = me_fuzz(
        "HydraulicServo",
        &model,
        &plant_lib(),
        &plant_guid(),
        0x5eed_0004_feed_face,
    );
    // Each of the plant's own refusals happened, and often enough.
    let hits = |part: &str| -> u64 {
        st.refusals
            .iter()
            .filter(|(n, _)| n.contains(part))
            .map(|(_, k)| k)
            .sum()
    };
    for (part, n) in [
        ("leaves the stroke", 20),
        ("is not finite at t = ", 2),
        ("refused: not finite", 50),
        ("y_start", 5),
        ("P1_start", 1),
        ("P2_start", 1),
        ("B = ", 1),
        ("dvKnown[0]", 50),
        ("dvUnknown", 1),
    ] {
        assert!(hits(part) >= n, "{part}: {st:?}");
    }
}
