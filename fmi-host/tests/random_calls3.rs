//! Randomized FMI 3.0 call sequences through the shipped binaries: for
//! each FMU and interface (Co-Simulation for all three, Model Exchange for
//! the plant and Dahlquist), a fixed-seed xorshift PRNG drives 100,000
//! calls of random fmi3* functions with random arguments: any value
//! reference (the table's, unknown ones, the independent variable's),
//! `nValues` that disagrees with `nValueReferences`, NULL arrays and output
//! pointers, NaN, ±Inf, subnormal and huge values, booleans other than 0/1,
//! enumeration values off their list, bad times and step sizes, foreign and
//! freed FMU states, garbage serialized states, the other FMU's instance.
//!
//! Next to each instance runs the shadow of the FMI 3.0 state machine
//! (`fmi_host::shadow3`, from the standard's lists). After every call:
//! - the status is fmi3OK..fmi3Error, never fmi3Fatal;
//! - a call the standard forbids returns fmi3Error and logs why ("not
//!   allowed in state <state>", or the other interface);
//! - every refusal predictable from the arguments happens with fmi3Error
//!   and a message naming the problem, and every predicted success happens;
//! - after fmi3Error the shadow is in Terminated (section 2.3.1), so the
//!   next calls check that the FMU is too;
//! - a refused call, and every getter, leaves the instance's data (model
//!   and time keeping, read from its own serialized FMU state) unchanged;
//!   only a step the model itself fails may move it.
//!
//! Floors on each kind of refusal make sure the run reached them.

mod common;
use common::Data;
use common::rng::Rng;
use fmi_host::fmi3::{ERROR, FATAL, Instance3, Library3, State, log_message};
use fmi_host::shadow3::{ALL_F3, F3, If3, Rule, S3, T3, declined, type_of};
use fmi_host::{Messages, workspace_binary};
use fmi_layer::export::time_tolerance;
use fmi_layer::{Causality, Kind, Model, Variability};
use fmu_controller::Controller;
use fmu_dahlquist::Dahlquist;
use fmu_plant::Plant;
use libc::{c_char, c_int, c_void, size_t};
use std::collections::BTreeMap;
use std::ffi::CString;
use std::ptr;
use std::sync::{Arc, OnceLock};

/// Random calls per model and interface: 100,000, or FMI_HOST_CALLS3
/// (scripts/memcheck.sh runs fewer under valgrind).
fn calls() -> u64 {
    std::env::var("FMI_HOST_CALLS3")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000)
}
const TIME_VR: u32 = fmi_layer::fmi3::TIME_VR;

fn lib3(file: &str) -> Arc<Library3> {
    Library3::load(&workspace_binary(file)).unwrap_or_else(|e| panic!("{e}: run ./build-fmu.sh"))
}

fn plant3() -> Arc<Library3> {
    static L: OnceLock<Arc<Library3>> = OnceLock::new();
    L.get_or_init(|| lib3("libhydraulic_servo.so")).clone()
}
fn controller3() -> Arc<Library3> {
    static L: OnceLock<Arc<Library3>> = OnceLock::new();
    L.get_or_init(|| lib3("libintegral_smc.so")).clone()
}
fn dahlquist3() -> Arc<Library3> {
    static L: OnceLock<Arc<Library3>> = OnceLock::new();
    L.get_or_init(|| lib3("libdahlquist.so")).clone()
}

impl Rng {
    /// A Float64 argument: ordinary, or one of the values that break things.
    fn float(&mut self, normal: f64) -> f64 {
        match self.below(12) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 5e-324,
            4 => 1e300,
            5 => -1e300,
            6 => 0.0,
            7 => -normal,
            _ => normal * (0.5 + (self.next() % 1000) as f64 / 1000.0),
        }
    }
}

/// Whether element i's value is refused for its variable: (kind, needle).
type BadValue<'a, M> =
    dyn Fn(usize, &fmi_layer::Variable<M>) -> Option<(&'static str, &'static str)> + 'a;

/// What a performed call gives: the status, the expectation, the kinds of
/// refusal predicted, and the state after success if it is not the rule's.
type Outcome = (c_int, Expect, Vec<&'static str>, Option<S3>);

/// The expectation of a call that the state allows.
#[derive(Debug, Clone)]
enum Expect {
    Ok,
    /// fmi3Error with a message containing one of these.
    Error(Vec<&'static str>),
    /// Either; an error names one of these (empty: any reason).
    OkOr(Vec<&'static str>),
}

/// What a call whose output pointer is NULL if `null_p` (and that
/// otherwise may answer OK or as the model says) must answer.
fn null_or_ok(null_p: bool) -> Expect {
    if null_p {
        Expect::Error(vec!["is NULL"])
    } else {
        Expect::OkOr(vec![])
    }
}

/// What a vector call of `n` elements (the model has `want`), its array
/// NULL if `null_p`, must be refused for: the messages' needles and the
/// refusal kinds.
fn vector_faults(n: usize, want: usize, null_p: bool) -> (Vec<&'static str>, Vec<&'static str>) {
    let (mut ndl, mut k) = (vec![], vec![]);
    if n != want {
        ndl.push("but this model has");
        k.push("length");
    }
    if null_p && n > 0 {
        ndl.push("is NULL");
        k.push("NULL");
    }
    (ndl, k)
}

struct Slot {
    inst: Instance3,
    s: S3,
    /// Whether a parameter may differ from its start value (set since the
    /// last reset, or restored): only then may fmi3ExitInitializationMode
    /// refuse.
    touched: bool,
    /// This instance's live FMU states and the machine state each holds.
    states: Vec<(State, S3)>,
}

#[derive(Debug, Default)]
struct Stats {
    calls: u64,
    by_status: [u64; 4],
    refusals: BTreeMap<&'static str, u64>,
    steps_ok: u64,
    inits_ok: u64,
    in_terminated: u64,
}

struct Fuzz<M: Model> {
    rng: Rng,
    lib: Arc<Library3>,
    token: String,
    iface: If3,
    slots: Vec<Slot>,
    /// An instance of another FMU, passed as a foreign instance.
    witness: Instance3,
    witness_blob: Vec<u8>,
    /// Serialized states handed out by this FMU, with their machine state.
    blobs: Vec<(Vec<u8>, S3)>,
    stats: Stats,
    n: u64,
    _m: std::marker::PhantomData<M>,
}

fn has(m: &[(c_int, String, String)], name: &str, needles: &[&str]) -> bool {
    m.iter().any(|(st, _, text)| {
        *st == ERROR
            && text.starts_with(&format!("{name}: "))
            && (needles.is_empty() || needles.iter().any(|n| text.contains(n)))
    })
}

impl<M: Model> Fuzz<M> {
    fn new(lib: Arc<Library3>, iface: If3, witness: Instance3, seed: u64) -> Self {
        let witness_blob = witness.snapshot().expect("witness state");
        Fuzz {
            rng: Rng(seed),
            lib,
            token: fmi_layer::guid(M::info()),
            iface,
            slots: Vec::new(),
            witness,
            witness_blob,
            blobs: Vec::new(),
            stats: Stats::default(),
            n: 0,
            _m: std::marker::PhantomData,
        }
    }

    fn refused(&mut self, kind: &'static str) {
        *self.stats.refusals.entry(kind).or_default() += 1;
    }

    fn instantiate(&mut self) {
        self.n += 1;
        let name = format!("fuzz{}", self.n);
        let logging = self.rng.chance(0.2);
        let inst = match self.iface {
            If3::CoSimulation => Instance3::co_simulation(&self.lib, &name, &self.token, logging),
            If3::ModelExchange => Instance3::model_exchange(&self.lib, &name, &self.token, logging),
        }
        .expect("a valid instantiation succeeds");
        self.slots.push(Slot {
            inst,
            s: S3::Instantiated,
            touched: false,
            states: Vec::new(),
        });
    }

    /// An instantiation with one bad argument, or of an option not
    /// offered: NULL, and a message when there is a logger.
    fn instantiate_bad(&mut self) {
        let f = self.lib.fns;
        let sink: Box<Messages> = Box::default();
        let env = &*sink as *const Messages as *mut c_void;
        let token = CString::new(self.token.clone()).unwrap();
        let case = self.rng.below(7);
        let (name, tok, event_mode, n_required): (*const c_char, *const c_char, u8, size_t) =
            match case {
                0 => (ptr::null(), token.as_ptr(), 0, 0),
                1 => (c"  ".as_ptr(), token.as_ptr(), 0, 0),
                2 => (c"x".as_ptr(), ptr::null(), 0, 0),
                3 => (c"x".as_ptr(), c"{not-the-token}".as_ptr(), 0, 0),
                4 => (c"x".as_ptr(), token.as_ptr(), 1, 0),
                5 => (c"x".as_ptr(), token.as_ptr(), 0, 1),
                _ => (c"x".as_ptr(), token.as_ptr(), 0, 0),
            };
        let required = [0u32];
        // SAFETY: NULL or valid strings; the environment outlives the call.
        let c = unsafe {
            if case == 6 {
                (f.fmi3InstantiateScheduledExecution)(
                    name,
                    tok,
                    ptr::null(),
                    0,
                    0,
                    env,
                    Some(log_message),
                    ptr::null(),
                    ptr::null(),
                    ptr::null(),
                )
            } else {
                (f.fmi3InstantiateCoSimulation)(
                    name,
                    tok,
                    ptr::null(),
                    0,
                    0,
                    event_mode,
                    0,
                    required.as_ptr(),
                    n_required,
                    env,
                    Some(log_message),
                    ptr::null(),
                )
            }
        };
        self.stats.calls += 1;
        assert!(
            c.is_null(),
            "bad instantiation case {case} gave an instance"
        );
        let m = sink.lock().unwrap();
        assert!(
            m.iter().any(|(st, ..)| *st == ERROR),
            "bad instantiation case {case} logged nothing"
        );
        self.refused("instantiation");
    }

    fn data(&self, i: usize) -> Data {
        let blob = self.slots[i]
            .inst
            .snapshot()
            .expect("the FMU-state functions work in every state");
        Data::decode::<M>(&self.token, &blob)
    }

    /// The instance's time, through the independent variable.
    fn time(&self, i: usize) -> f64 {
        let mut t = [f64::NAN];
        assert_eq!(self.slots[i].inst.get_f64(&[TIME_VR], &mut t), 0);
        t[0]
    }

    fn run(&mut self) {
        let calls = calls();
        while self.stats.calls < calls {
            if self.slots.is_empty() {
                self.instantiate();
                continue;
            }
            match self.rng.below(200) {
                0 if self.slots.len() < 3 => self.instantiate(),
                1 => self.instantiate_bad(),
                2 if self.slots.len() > 1 => {
                    let i = self.rng.below(self.slots.len());
                    self.slots.swap_remove(i);
                }
                3 => {
                    // SAFETY: NULL is ignored (section 2.3.1).
                    unsafe { (self.lib.fns.fmi3FreeInstance)(ptr::null_mut()) };
                }
                4..=99 => {
                    let i = self.rng.below(self.slots.len());
                    let f = self.progress(self.slots[i].s);
                    self.call(i, f, true);
                }
                _ => {
                    let i = self.rng.below(self.slots.len());
                    let f = self.rng.pick(&ALL_F3);
                    self.call(i, f, false);
                }
            }
        }
    }

    /// A call that moves the life cycle on, with valid arguments.
    fn progress(&mut self, s: S3) -> F3 {
        use F3::*;
        let me = self.iface == If3::ModelExchange;
        self.rng.pick(match s {
            S3::Instantiated => &[EnterInitializationMode, EnterInitializationMode, SetFloat64][..],
            S3::InitializationMode => &[ExitInitializationMode, ExitInitializationMode, SetFloat64],
            S3::StepMode => &[
                DoStep,
                DoStep,
                DoStep,
                DoStep,
                SetFloat64,
                GetFloat64,
                GetFMUState,
                SetFMUState,
                SerializeFMUState,
                DeserializeFMUState,
                Terminate,
            ],
            S3::EventMode => &[
                UpdateDiscreteStates,
                EnterContinuousTimeMode,
                EnterContinuousTimeMode,
                SetFloat64,
                GetFMUState,
            ],
            S3::ContinuousTimeMode if me => &[
                SetTime,
                SetContinuousStates,
                GetContinuousStateDerivatives,
                CompletedIntegratorStep,
                EnterEventMode,
                GetFMUState,
                SetFMUState,
                Terminate,
            ],
            _ => &[Reset, Reset, SetFMUState, GetFloat64, DeserializeFMUState],
        })
    }

    fn random_vrs(&mut self, n: usize, ty: T3, tame: bool) -> Vec<u32> {
        let vars = M::info().variables;
        let typed: Vec<u32> = M::info()
            .indexed()
            .filter(|(_, v)| type_of(&v.kind) == ty)
            .map(|(r, _)| r)
            .collect();
        (0..n)
            .map(|_| match if tame { 9 } else { self.rng.below(14) } {
                0 => vars.len() as u32,
                1 => u32::MAX,
                2 => TIME_VR,
                3 => self.rng.next() as u32,
                4..=6 => self.rng.below(vars.len()) as u32,
                _ if !typed.is_empty() => self.rng.pick(&typed),
                _ => self.rng.below(vars.len()) as u32,
            })
            .collect()
    }

    fn random_n(&mut self, tame: bool) -> usize {
        if tame {
            1
        } else {
            self.rng.pick(&[0, 1, 1, 1, 2, 3, 5])
        }
    }

    /// Whether the standard lets the importer set `v` in state `s`
    /// (sections 2.3.2, 2.3.3, 2.3.5, 3.2.1, 4.2.1).
    fn settable(v: &fmi_layer::Variable<M>, s: S3) -> bool {
        let param_or_input = matches!(v.causality, Causality::Parameter | Causality::Input)
            && v.variability != Variability::Constant;
        match s {
            S3::Instantiated | S3::InitializationMode => param_or_input,
            S3::StepMode | S3::EventMode => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter
                        && v.variability == Variability::Tunable)
            }
            S3::ContinuousTimeMode => {
                v.causality == Causality::Input && v.variability == Variability::Continuous
            }
            S3::Terminated => false,
        }
    }

    /// The expectation of fmi3Set/Get<ty> of `vrs` with `n_values` values
    /// (`vals_ok(i)`: element i's value is acceptable for its variable;
    /// `in_range(i)`: it is within the variable's min/max).
    #[allow(clippy::too_many_arguments)]
    fn predict(
        &mut self,
        set: bool,
        ty: Option<T3>,
        vrs: &[u32],
        n_values: usize,
        nulls: bool,
        s: S3,
        bad_value: &BadValue<'_, M>,
        in_range: &dyn Fn(usize, &fmi_layer::Variable<M>) -> bool,
    ) -> (Expect, Vec<&'static str>) {
        let info = M::info();
        let mut needles = Vec::new();
        let mut kinds = Vec::new();
        let mut add = |k: &'static str, n: &'static str| {
            kinds.push(k);
            needles.push(n);
        };
        if n_values != vrs.len() {
            add("nValues", "nValues");
        }
        if nulls && !vrs.is_empty() {
            add("NULL", "is NULL");
        }
        let mut tunes = false;
        let mut ranged = false;
        for (i, &r) in vrs.iter().enumerate() {
            if r == TIME_VR {
                if set {
                    add("time", "time");
                } else if ty != Some(T3::Float64) {
                    add("type", "time");
                }
                continue;
            }
            let Some(v) = info.variable(r) else {
                add("vr", "unknown value reference");
                continue;
            };
            if Some(type_of(&v.kind)) != ty {
                add("type", ", not a");
                continue;
            }
            if !set {
                continue;
            }
            if !Self::settable(v, s) {
                add("not settable", "cannot be set");
                continue;
            }
            if let Some((k, n)) = bad_value(i, v) {
                add(k, n);
                continue;
            }
            let after_init = !matches!(s, S3::Instantiated | S3::InitializationMode);
            if after_init && !in_range(i, v) {
                ranged = true;
            }
            tunes |= v.causality == Causality::Parameter && after_init;
        }
        if !needles.is_empty() {
            return (Expect::Error(needles), kinds);
        }
        if ranged {
            return (
                Expect::Error(vec!["below its minimum", "above its maximum"]),
                vec!["range"],
            );
        }
        if tunes {
            // A tunable parameter is also checked by the model's own rules.
            return (Expect::OkOr(vec!["kept"]), kinds);
        }
        (Expect::Ok, kinds)
    }

    /// One call of `f` on slot `i`, checked against the shadow.
    fn call(&mut self, i: usize, f: F3, tame: bool) {
        let s = self.slots[i].s;
        let name = f.c_name();
        let which = if tame { 99 } else { self.rng.below(60) };
        let (foreign, null) = (which == 0, which == 1);
        let c = common::component(foreign, null, self.witness.c, self.slots[i].inst.c);
        let before = self.data(i);
        let n0 = self.slots[i].inst.n_messages();
        let nw = self.witness.n_messages();
        let (status, expect, kinds, after) = self.dispatch(i, f, c, s, tame);
        self.stats.calls += 1;
        assert!(
            (0..=FATAL).contains(&status),
            "{name}: status {status} is not an fmi3Status"
        );
        assert_ne!(status, FATAL, "{name} in {s:?}: fmi3Fatal");
        self.stats.by_status[status as usize] += 1;
        if s == S3::Terminated {
            self.stats.in_terminated += 1;
        }
        if foreign || null {
            assert_eq!(status, ERROR, "{name} with a NULL or foreign instance");
            assert_eq!(
                self.witness.n_messages(),
                nw,
                "{name}: the other FMU was touched"
            );
            assert_eq!(self.data(i), before, "{name}: a foreign call changed data");
            self.refused(if null {
                "NULL instance"
            } else {
                "foreign instance"
            });
            return;
        }
        let log = self.slots[i].inst.messages_since(n0);
        let ctx = || format!("{name} in {s:?}: expected {expect:?}, got {status}; log {log:?}");
        let rule = f.rule(self.iface, s);
        let refused_keeps = |fz: &mut Self, kind: &'static str| {
            assert_eq!(fz.data(i), before, "{}: a refused call changed data", ctx());
            fz.slots[i].s = S3::Terminated;
            fz.refused(kind);
        };
        match rule {
            Rule::Forbidden => {
                assert_eq!(status, ERROR, "{}", ctx());
                assert!(
                    has(&log, &name, &["not allowed in state", "instantiated as"]),
                    "{}",
                    ctx()
                );
                refused_keeps(self, "state");
                return;
            }
            Rule::Either if status == ERROR => {
                assert!(has(&log, &name, &[]), "{}", ctx());
                refused_keeps(self, "state or option");
                return;
            }
            _ => {}
        }
        if let Some(why) = declined(f, self.iface) {
            assert_eq!(status, ERROR, "{}", ctx());
            assert!(has(&log, &name, why), "{}", ctx());
            refused_keeps(self, "option not offered");
            return;
        }
        match &expect {
            Expect::Ok => assert!(status <= 1, "{}", ctx()),
            Expect::Error(n) => {
                assert_eq!(status, ERROR, "{}", ctx());
                assert!(has(&log, &name, n), "{}", ctx());
            }
            Expect::OkOr(n) => {
                assert!(status <= 1 || status == ERROR, "{}", ctx());
                if status == ERROR {
                    assert!(has(&log, &name, n), "{}", ctx());
                }
            }
        }
        if status == ERROR {
            let model_failure = matches!(expect, Expect::OkOr(_))
                && matches!(
                    f,
                    F3::DoStep | F3::ExitInitializationMode | F3::CompletedIntegratorStep
                );
            if !model_failure {
                assert_eq!(
                    self.data(i),
                    before,
                    "{}: a refused call changed data",
                    ctx()
                );
            }
            self.slots[i].s = S3::Terminated;
            let kind = kinds.first().copied().unwrap_or("model");
            self.refused(kind);
            return;
        }
        let pure = f.is_getter()
            || matches!(
                f,
                F3::GetFMUState
                    | F3::FreeFMUState
                    | F3::SerializedFMUStateSize
                    | F3::SerializeFMUState
                    | F3::DeserializeFMUState
                    | F3::SetDebugLogging
                    | F3::GetContinuousStates
                    | F3::GetNominalsOfContinuousStates
                    | F3::GetEventIndicators
                    | F3::GetNumberOfContinuousStates
                    | F3::GetNumberOfEventIndicators
                    | F3::GetDirectionalDerivative
                    | F3::GetAdjointDerivative
                    | F3::GetClock
            );
        if pure {
            assert_eq!(self.data(i), before, "{}: a getter changed data", ctx());
        }
        self.slots[i].s = after.unwrap_or_else(|| f.after(self.iface, s));
        match f {
            F3::DoStep => self.stats.steps_ok += 1,
            F3::ExitInitializationMode => self.stats.inits_ok += 1,
            F3::Reset => self.slots[i].touched = false,
            // A restored state may hold parameters set before it was saved.
            F3::SetFMUState | F3::DeserializeFMUState => self.slots[i].touched = true,
            _ => {}
        }
    }

    /// Performs the call, giving its [`Outcome`].
    fn dispatch(&mut self, i: usize, f: F3, c: *mut c_void, s: S3, tame: bool) -> Outcome {
        let fns = self.lib.fns;
        let nx = M::info().n_states();
        let null_p = !tame && self.rng.chance(0.05);
        let ok = |st: c_int| (st, Expect::Ok, vec![], None);
        // SAFETY (whole body): `c` is NULL or a live instance of this or the
        // other FMU; every array is NULL or a live buffer of at least the
        // stated length; every FMU state passed is NULL or one this
        // instance handed out and has not freed (foreign ones are checked
        // by the FMU against its own list before any use).
        unsafe {
            use F3::*;
            match f {
                SetDebugLogging => {
                    let names = [c"logStatusError", c"logAll", c"noSuchCategory"];
                    let n = self.random_n(tame);
                    let picks: Vec<*const c_char> =
                        (0..n).map(|_| self.rng.pick(&names).as_ptr()).collect();
                    let bad = picks.iter().any(|&p| p == names[2].as_ptr());
                    let on = self.rng.below(2) as u8;
                    let arr = if null_p { ptr::null() } else { picks.as_ptr() };
                    let st = (fns.fmi3SetDebugLogging)(c, on, n, arr);
                    let e = if null_p && n > 0 {
                        Expect::Error(vec!["is NULL"])
                    } else if bad {
                        Expect::Error(vec!["unknown log category"])
                    } else {
                        Expect::Ok
                    };
                    (st, e, vec!["category"], None)
                }
                EnterInitializationMode => {
                    let start = if tame { 0.0 } else { self.rng.float(0.5) };
                    let stop = if tame { 1e6 } else { self.rng.float(2.0) };
                    let tol = if tame { 1e-6 } else { self.rng.float(1e-6) };
                    let (td, sd) = (self.rng.below(2) as u8, self.rng.below(2) as u8);
                    let st = (fns.fmi3EnterInitializationMode)(c, td, tol, start, sd, stop);
                    let mut n = vec![];
                    if !start.is_finite() {
                        n.push("startTime");
                    }
                    if sd == 1 && !(stop.is_finite() && stop >= start) {
                        n.push("stopTime");
                    }
                    if td == 1 && !(tol.is_finite() && tol > 0.0) {
                        n.push("tolerance");
                    }
                    let e = if n.is_empty() {
                        Expect::Ok
                    } else {
                        Expect::Error(n)
                    };
                    (st, e, vec!["non-finite"], None)
                }
                ExitInitializationMode => {
                    let st = (fns.fmi3ExitInitializationMode)(c);
                    let e = if self.slots[i].touched {
                        Expect::OkOr(vec![])
                    } else {
                        Expect::Ok
                    };
                    (st, e, vec!["parameter"], None)
                }
                EnterEventMode => ok((fns.fmi3EnterEventMode)(c)),
                Terminate => ok((fns.fmi3Terminate)(c)),
                Reset => ok((fns.fmi3Reset)(c)),
                EnterConfigurationMode => ok((fns.fmi3EnterConfigurationMode)(c)),
                ExitConfigurationMode => ok((fns.fmi3ExitConfigurationMode)(c)),
                EvaluateDiscreteStates => ok((fns.fmi3EvaluateDiscreteStates)(c)),
                EnterContinuousTimeMode => ok((fns.fmi3EnterContinuousTimeMode)(c)),
                EnterStepMode => ok((fns.fmi3EnterStepMode)(c)),
                ActivateModelPartition => ok((fns.fmi3ActivateModelPartition)(c, 0, 0.0)),
                GetNumberOfVariableDependencies => {
                    let mut n = 0;
                    ok((fns.fmi3GetNumberOfVariableDependencies)(c, 0, &mut n))
                }
                GetIntervalDecimal => {
                    let (vr, mut x, mut q) = (0u32, 0.0, 0);
                    ok((fns.fmi3GetIntervalDecimal)(c, &vr, 1, &mut x, &mut q))
                }
                SetIntervalDecimal => ok((fns.fmi3SetIntervalDecimal)(c, &0, 1, &1.0)),
                GetOutputDerivatives => {
                    let (vr, order, mut x) = (0u32, 1i32, 0.0);
                    ok((fns.fmi3GetOutputDerivatives)(c, &vr, 1, &order, &mut x, 1))
                }
                GetFloat64 | GetInt32 | GetInt64 | GetBoolean | GetFloat32 | GetInt8 | GetUInt8
                | GetInt16 | GetUInt16 | GetUInt32 | GetUInt64 | GetString | GetBinary => {
                    self.get(f, c, s, tame, null_p)
                }
                SetFloat64 | SetInt32 | SetInt64 | SetBoolean | SetFloat32 | SetInt8 | SetUInt8
                | SetInt16 | SetUInt16 | SetUInt32 | SetUInt64 | SetString | SetBinary => {
                    self.set(i, f, c, s, tame, null_p)
                }
                GetClock | SetClock => {
                    let n = self.random_n(tame);
                    let vrs = self.random_vrs(n, T3::Boolean, false);
                    let mut vals = vec![0u8; n];
                    let st = if f == GetClock {
                        (fns.fmi3GetClock)(c, vrs.as_ptr(), n, vals.as_mut_ptr())
                    } else {
                        (fns.fmi3SetClock)(c, vrs.as_ptr(), n, vals.as_ptr())
                    };
                    // No variable is a clock.
                    let e = if n == 0 {
                        Expect::Ok
                    } else {
                        Expect::Error(vec!["unknown value reference", ", not a", "time"])
                    };
                    (st, e, vec!["type"], None)
                }
                GetFMUState => {
                    if null_p {
                        let st = (fns.fmi3GetFMUState)(c, ptr::null_mut());
                        return (st, Expect::Error(vec!["NULL"]), vec!["NULL"], None);
                    }
                    let mut st_p: State = ptr::null_mut();
                    let st = (fns.fmi3GetFMUState)(c, &mut st_p);
                    if st <= 1 && !st_p.is_null() && c == self.slots[i].inst.c {
                        self.slots[i].states.push((st_p, s));
                    }
                    ok(st)
                }
                SetFMUState => {
                    let k = self.slots[i].states.len();
                    let pick = if k > 0 && (tame || self.rng.chance(0.7)) {
                        Some(self.rng.below(k))
                    } else {
                        None
                    };
                    match pick {
                        Some(j) => {
                            let (p, saved) = self.slots[i].states[j];
                            let st = (fns.fmi3SetFMUState)(c, p);
                            (st, Expect::Ok, vec![], Some(saved))
                        }
                        None => {
                            // NULL, or another instance's state (foreign here).
                            let p = self
                                .slots
                                .iter()
                                .enumerate()
                                .find(|(j, sl)| *j != i && !sl.states.is_empty())
                                .map(|(_, sl)| sl.states[0].0)
                                .unwrap_or(ptr::null_mut());
                            let st = (fns.fmi3SetFMUState)(c, p);
                            (
                                st,
                                Expect::Error(vec!["FMUState", "FMUstate"]),
                                vec!["bad state"],
                                None,
                            )
                        }
                    }
                }
                FreeFMUState => {
                    if self.slots[i].states.is_empty() || self.rng.chance(0.2) {
                        // *FMUState == NULL: ignored.
                        let mut p: State = ptr::null_mut();
                        return ok((fns.fmi3FreeFMUState)(c, &mut p));
                    }
                    let j = self.rng.below(self.slots[i].states.len());
                    let (mut p, saved) = self.slots[i].states.swap_remove(j);
                    let st = (fns.fmi3FreeFMUState)(c, &mut p);
                    assert!(
                        p.is_null() || st == ERROR,
                        "fmi3FreeFMUState leaves *FMUState"
                    );
                    if st == ERROR {
                        // Not freed (the instance was NULL or foreign): keep it.
                        self.slots[i].states.push((p, saved));
                    }
                    ok(st)
                }
                SerializedFMUStateSize | SerializeFMUState => {
                    let Some(&(p, saved)) = self.slots[i].states.first() else {
                        let mut n = 0;
                        let mut b = [0u8; 8];
                        let st = if f == SerializeFMUState {
                            (fns.fmi3SerializeFMUState)(c, ptr::null_mut(), b.as_mut_ptr(), 8)
                        } else {
                            (fns.fmi3SerializedFMUStateSize)(c, ptr::null_mut(), &mut n)
                        };
                        return (
                            st,
                            Expect::Error(vec!["FMUstate", "FMUState"]),
                            vec!["bad state"],
                            None,
                        );
                    };
                    let mut n: size_t = 0;
                    let st = (fns.fmi3SerializedFMUStateSize)(c, p, &mut n);
                    if st != 0 || f == SerializedFMUStateSize {
                        return ok(st);
                    }
                    let short = !tame && self.rng.chance(0.1);
                    let len = if short { n / 2 } else { n };
                    let mut buf = vec![0u8; len];
                    let st = (fns.fmi3SerializeFMUState)(c, p, buf.as_mut_ptr(), len);
                    if short {
                        return (st, Expect::Error(vec!["size", "bytes"]), vec!["size"], None);
                    }
                    if st == 0 && self.blobs.len() < 16 {
                        self.blobs.push((buf, saved));
                    }
                    ok(st)
                }
                DeserializeFMUState => {
                    let (bytes, good) = match self.rng.below(5) {
                        _ if tame && !self.blobs.is_empty() => {
                            let k = self.rng.below(self.blobs.len());
                            (self.blobs[k].0.clone(), true)
                        }
                        0 => (self.witness_blob.clone(), false),
                        1 => ((0..64).map(|_| self.rng.next() as u8).collect(), false),
                        2 if !self.blobs.is_empty() => {
                            let mut b = self.blobs[0].0.clone();
                            let k = self.rng.below(b.len());
                            b[k] ^= 0x5a;
                            (b, false)
                        }
                        _ if !self.blobs.is_empty() => {
                            let k = self.rng.below(self.blobs.len());
                            (self.blobs[k].0.clone(), true)
                        }
                        _ => (vec![1, 2, 3], false),
                    };
                    let mut p: State = ptr::null_mut();
                    let st = (fns.fmi3DeserializeFMUState)(c, bytes.as_ptr(), bytes.len(), &mut p);
                    if st <= 1 && !p.is_null() && c == self.slots[i].inst.c {
                        let saved = self
                            .blobs
                            .iter()
                            .find(|(b, _)| *b == bytes)
                            .map(|x| x.1)
                            .unwrap_or(s);
                        self.slots[i].states.push((p, saved));
                    }
                    let e = if good {
                        Expect::Ok
                    } else {
                        Expect::Error(vec![""])
                    };
                    (st, e, vec!["bad state"], None)
                }
                DoStep => {
                    let t_now = if s == S3::StepMode { self.time(i) } else { 0.0 };
                    let t = if tame || self.rng.chance(0.7) {
                        t_now
                    } else {
                        self.rng.float(t_now + 1.0)
                    };
                    let h = if tame || self.rng.chance(0.6) {
                        self.rng.pick(&[1e-5, 1e-4, 1e-3])
                    } else {
                        self.rng.float(1e-3)
                    };
                    let mut out = [0u8; 3];
                    let mut last = f64::NAN;
                    let st = if null_p {
                        (fns.fmi3DoStep)(
                            c,
                            t,
                            h,
                            0,
                            ptr::null_mut(),
                            &mut out[1],
                            &mut out[2],
                            &mut last,
                        )
                    } else {
                        let [a, b, d] = &mut out;
                        (fns.fmi3DoStep)(c, t, h, 0, a, b, d, &mut last)
                    };
                    if st <= 1 {
                        assert_eq!(out, [0, 0, 0], "no event, no termination, no early return");
                        let tol = time_tolerance(t + h);
                        assert!(
                            (last - (t + h)).abs() <= tol,
                            "lastSuccessfulTime {last} after {t} + {h}"
                        );
                    }
                    let mut n = vec![];
                    let mut k = vec![];
                    if null_p {
                        n.push("is NULL");
                        k.push("NULL");
                    }
                    if !(h.is_finite() && h > 0.0) {
                        n.push("communicationStepSize");
                        k.push("non-finite");
                    }
                    let on_time = (t - t_now).abs() <= time_tolerance(t_now);
                    if s == S3::StepMode && !on_time {
                        n.push("currentCommunicationPoint");
                        k.push("time");
                    }
                    let e = if n.is_empty() {
                        // The stop time, and the plant's stroke.
                        Expect::OkOr(vec![])
                    } else {
                        Expect::Error(n)
                    };
                    (st, e, k, None)
                }
                UpdateDiscreteStates => {
                    let mut b = [9u8; 5];
                    let mut next = 0.0;
                    let st = if null_p {
                        (fns.fmi3UpdateDiscreteStates)(
                            c,
                            ptr::null_mut(),
                            &mut b[1],
                            &mut b[2],
                            &mut b[3],
                            &mut b[4],
                            &mut next,
                        )
                    } else {
                        let [a, b1, b2, b3, b4] = &mut b;
                        (fns.fmi3UpdateDiscreteStates)(c, a, b1, b2, b3, b4, &mut next)
                    };
                    if st <= 1 {
                        assert!(b.iter().all(|&x| x <= 1), "fmi3Boolean outputs are 0 or 1");
                    }
                    (st, null_or_ok(null_p), vec!["NULL"], None)
                }
                CompletedIntegratorStep => {
                    let (mut a, mut b) = (9u8, 9u8);
                    let st = if null_p {
                        (fns.fmi3CompletedIntegratorStep)(c, 1, ptr::null_mut(), &mut b)
                    } else {
                        (fns.fmi3CompletedIntegratorStep)(c, 1, &mut a, &mut b)
                    };
                    (st, null_or_ok(null_p), vec!["NULL"], None)
                }
                SetTime => {
                    let t = if tame {
                        self.time(i) + 1e-4
                    } else {
                        self.rng.float(1.0)
                    };
                    let st = (fns.fmi3SetTime)(c, t);
                    let e = if t.is_finite() {
                        Expect::OkOr(vec![])
                    } else {
                        Expect::Error(vec!["finite"])
                    };
                    (st, e, vec!["non-finite"], None)
                }
                SetContinuousStates => {
                    let n = if tame || self.rng.chance(0.7) {
                        nx
                    } else {
                        self.rng.below(nx + 3)
                    };
                    let mut x = vec![0.0; n.max(nx)];
                    if s == S3::ContinuousTimeMode {
                        let _ = (fns.fmi3GetContinuousStates)(c, x.as_mut_ptr(), nx);
                    }
                    let poison = !tame && self.rng.chance(0.3) && n > 0;
                    if poison {
                        let k = self.rng.below(n);
                        x[k] = self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
                    }
                    let p = if null_p { ptr::null() } else { x.as_ptr() };
                    let st = (fns.fmi3SetContinuousStates)(c, p, n);
                    let (mut ndl, mut k) = vector_faults(n, nx, null_p);
                    if poison && !null_p {
                        ndl.push("not finite");
                        k.push("non-finite");
                    }
                    let e = if ndl.is_empty() {
                        Expect::OkOr(vec!["kept"])
                    } else {
                        Expect::Error(ndl)
                    };
                    (st, e, k, None)
                }
                GetContinuousStateDerivatives
                | GetEventIndicators
                | GetContinuousStates
                | GetNominalsOfContinuousStates => {
                    let want = if f == GetEventIndicators {
                        M::N_EVENT_INDICATORS
                    } else {
                        nx
                    };
                    let n = if tame || self.rng.chance(0.7) {
                        want
                    } else {
                        self.rng.below(want + 3)
                    };
                    let mut x = vec![f64::NAN; n.max(1)];
                    let p = if null_p {
                        ptr::null_mut()
                    } else {
                        x.as_mut_ptr()
                    };
                    let g = match f {
                        GetContinuousStateDerivatives => fns.fmi3GetContinuousStateDerivatives,
                        GetEventIndicators => fns.fmi3GetEventIndicators,
                        GetContinuousStates => fns.fmi3GetContinuousStates,
                        _ => fns.fmi3GetNominalsOfContinuousStates,
                    };
                    let st = g(c, p, n);
                    if st <= 1 && !null_p {
                        assert!(
                            x[..n].iter().all(|v| v.is_finite()),
                            "{f:?} gave {x:?} with OK"
                        );
                    }
                    let (ndl, k) = vector_faults(n, want, null_p);
                    let e = if !ndl.is_empty() {
                        Expect::Error(ndl)
                    } else if f == GetContinuousStateDerivatives {
                        Expect::OkOr(vec![])
                    } else {
                        Expect::Ok
                    };
                    (st, e, k, None)
                }
                GetNumberOfEventIndicators | GetNumberOfContinuousStates => {
                    let mut n: size_t = 99;
                    let p = if null_p {
                        ptr::null_mut()
                    } else {
                        &mut n as *mut size_t
                    };
                    let st = if f == GetNumberOfEventIndicators {
                        (fns.fmi3GetNumberOfEventIndicators)(c, p)
                    } else {
                        (fns.fmi3GetNumberOfContinuousStates)(c, p)
                    };
                    if st <= 1 && !null_p {
                        let want = if f == GetNumberOfEventIndicators {
                            M::N_EVENT_INDICATORS
                        } else {
                            nx
                        };
                        assert_eq!(n, want, "{f:?}");
                    }
                    let e = if null_p {
                        Expect::Error(vec!["NULL"])
                    } else {
                        Expect::Ok
                    };
                    (st, e, vec!["NULL"], None)
                }
                GetDirectionalDerivative | GetAdjointDerivative => {
                    let nu = self.random_n(tame);
                    let nk = self.random_n(tame);
                    let unknowns = self.random_vrs(nu, T3::Float64, false);
                    let knowns = self.random_vrs(nk, T3::Float64, false);
                    let adj = f == GetAdjointDerivative;
                    let (n_in, n_out) = if adj { (nu, nk) } else { (nk, nu) };
                    let mismatch = !tame && self.rng.chance(0.2);
                    let n_seed = if mismatch { n_in + 1 } else { n_in };
                    let seed: Vec<f64> = (0..n_seed.max(1)).map(|_| self.rng.float(1.0)).collect();
                    let mut out = vec![0.0; n_out.max(1)];
                    let g = if adj {
                        fns.fmi3GetAdjointDerivative
                    } else {
                        fns.fmi3GetDirectionalDerivative
                    };
                    let st = g(
                        c,
                        unknowns.as_ptr(),
                        nu,
                        knowns.as_ptr(),
                        nk,
                        seed.as_ptr(),
                        n_seed,
                        out.as_mut_ptr(),
                        n_out,
                    );
                    if st <= 1 {
                        assert!(
                            out[..n_out].iter().all(|v| v.is_finite()),
                            "{f:?} gave {out:?} with OK"
                        );
                    }
                    let e = if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
                        // providesDirectionalDerivatives="false" (and adjoint).
                        Expect::Error(vec!["not provided"])
                    } else if mismatch {
                        Expect::Error(vec!["nSeed"])
                    } else {
                        Expect::OkOr(vec![])
                    };
                    (st, e, vec!["length"], None)
                }
            }
        }
    }

    /// fmi3Get<type>.
    unsafe fn get(&mut self, f: F3, c: *mut c_void, s: S3, tame: bool, null_p: bool) -> Outcome {
        let fns = self.lib.fns;
        let ty = match f {
            F3::GetFloat64 => Some(T3::Float64),
            F3::GetInt32 => Some(T3::Int32),
            F3::GetInt64 => Some(T3::Int64),
            F3::GetBoolean => Some(T3::Boolean),
            _ => None,
        };
        let n = self.random_n(tame);
        let vrs = self.random_vrs(n, ty.unwrap_or(T3::Float64), tame);
        let n_values = if !tame && self.rng.chance(0.1) {
            n + 1
        } else {
            n
        };
        let cap = n.max(n_values).max(1);
        let vp = if null_p && self.rng.chance(0.5) {
            ptr::null()
        } else {
            vrs.as_ptr()
        };
        let out_null = null_p && !vp.is_null();
        let mut buf = vec![0u64; cap];
        let bp = buf.as_mut_ptr();
        macro_rules! g {
            ($fn:ident, $t:ty) => {{
                let p = if out_null {
                    ptr::null_mut()
                } else {
                    bp as *mut $t
                };
                // SAFETY: see dispatch; the buffer holds `cap` u64s.
                unsafe { (fns.$fn)(c, vp, n, p, n_values) }
            }};
        }
        let st = match f {
            F3::GetFloat64 => g!(fmi3GetFloat64, f64),
            F3::GetInt32 => g!(fmi3GetInt32, i32),
            F3::GetInt64 => g!(fmi3GetInt64, i64),
            F3::GetBoolean => g!(fmi3GetBoolean, u8),
            F3::GetFloat32 => g!(fmi3GetFloat32, f32),
            F3::GetInt8 => g!(fmi3GetInt8, i8),
            F3::GetUInt8 => g!(fmi3GetUInt8, u8),
            F3::GetInt16 => g!(fmi3GetInt16, i16),
            F3::GetUInt16 => g!(fmi3GetUInt16, u16),
            F3::GetUInt32 => g!(fmi3GetUInt32, u32),
            F3::GetUInt64 => g!(fmi3GetUInt64, u64),
            F3::GetString => g!(fmi3GetString, *const c_char),
            _ => {
                let mut sizes = vec![0usize; cap];
                let p = if out_null {
                    ptr::null_mut()
                } else {
                    bp as *mut *const u8
                };
                // SAFETY: as above.
                unsafe { (fns.fmi3GetBinary)(c, vp, n, sizes.as_mut_ptr(), p, n_values) }
            }
        };
        if st <= 1 && f == F3::GetFloat64 && !out_null {
            let x: Vec<f64> = buf[..n].iter().map(|&b| f64::from_bits(b)).collect();
            assert!(
                x.iter().all(|v| v.is_finite()),
                "fmi3GetFloat64 gave {x:?} with OK"
            );
        }
        if st <= 1 && f == F3::GetBoolean && !out_null {
            let bytes = buf.as_ptr() as *const u8;
            // SAFETY: the buffer holds at least n bytes.
            assert!(
                (0..n).all(|k| unsafe { *bytes.add(k) } <= 1),
                "a Boolean that is not 0 or 1"
            );
        }
        let (e, k) = self.predict(
            false,
            ty,
            &vrs,
            n_values,
            null_p,
            s,
            &|_, _| None,
            &|_, _| true,
        );
        // Binary's nValues is not that of a scalar array here: the arrays
        // and the references decide.
        let e = if f == F3::GetBinary {
            relax_nvalues(e)
        } else {
            e
        };
        (st, e, k, None)
    }

    /// fmi3Set<type>.
    unsafe fn set(
        &mut self,
        i: usize,
        f: F3,
        c: *mut c_void,
        s: S3,
        tame: bool,
        null_p: bool,
    ) -> Outcome {
        let fns = self.lib.fns;
        let info = M::info();
        let ty = match f {
            F3::SetFloat64 => Some(T3::Float64),
            F3::SetInt32 => Some(T3::Int32),
            F3::SetInt64 => Some(T3::Int64),
            F3::SetBoolean => Some(T3::Boolean),
            _ => None,
        };
        let n = self.random_n(tame);
        let mut vrs = self.random_vrs(n, ty.unwrap_or(T3::Float64), tame);
        if tame {
            // A settable variable of this state, at its start value.
            let ok: Vec<u32> = info
                .indexed()
                .filter(|(_, v)| type_of(&v.kind) == T3::Float64 && Self::settable(v, s))
                .map(|(r, _)| r)
                .collect();
            if ok.is_empty() {
                vrs.clear();
            } else {
                vrs = vec![self.rng.pick(&ok)];
            }
        }
        let n = vrs.len();
        let n_values = if !tame && self.rng.chance(0.1) {
            n + 1
        } else {
            n
        };
        let cap = n.max(n_values).max(1);
        let start = |r: u32| match info.variable(r).map(|v| &v.kind) {
            Some(Kind::Real { start, .. }) => start.unwrap_or(0.0),
            _ => 0.0,
        };
        let floats: Vec<f64> = (0..cap)
            .map(|k| {
                let s0 = vrs.get(k).map(|&r| start(r)).unwrap_or(0.0);
                if tame {
                    s0
                } else {
                    self.rng.float(if s0 == 0.0 { 0.01 } else { s0 })
                }
            })
            .collect();
        let ints: Vec<i64> = (0..cap)
            .map(|_| {
                self.rng
                    .pick(&[0, 1, 2, 3, 7, -1, i64::MAX, i64::MIN, 1 << 40])
            })
            .collect();
        let bytes: Vec<u8> = (0..cap)
            .map(|_| self.rng.pick(&[0, 1, 1, 0, 2, 255]))
            .collect();
        let vp = if null_p && self.rng.chance(0.5) {
            ptr::null()
        } else {
            vrs.as_ptr()
        };
        let in_null = null_p && !vp.is_null();
        let i32s: Vec<i32> = ints.iter().map(|&x| x as i32).collect();
        let zeros = vec![0u64; cap];
        let strs: Vec<*const c_char> = vec![c"x".as_ptr(); cap];
        macro_rules! s {
            ($fn:ident, $p:expr) => {{
                let p = if in_null { ptr::null() } else { $p };
                // SAFETY: see dispatch; the values hold `cap` elements.
                unsafe { (fns.$fn)(c, vp, n, p, n_values) }
            }};
        }
        let st = match f {
            F3::SetFloat64 => s!(fmi3SetFloat64, floats.as_ptr()),
            F3::SetInt32 => s!(fmi3SetInt32, i32s.as_ptr()),
            F3::SetInt64 => s!(fmi3SetInt64, ints.as_ptr()),
            F3::SetBoolean => s!(fmi3SetBoolean, bytes.as_ptr()),
            F3::SetFloat32 => s!(fmi3SetFloat32, zeros.as_ptr() as *const f32),
            F3::SetInt8 => s!(fmi3SetInt8, zeros.as_ptr() as *const i8),
            F3::SetUInt8 => s!(fmi3SetUInt8, zeros.as_ptr() as *const u8),
            F3::SetInt16 => s!(fmi3SetInt16, zeros.as_ptr() as *const i16),
            F3::SetUInt16 => s!(fmi3SetUInt16, zeros.as_ptr() as *const u16),
            F3::SetUInt32 => s!(fmi3SetUInt32, zeros.as_ptr() as *const u32),
            F3::SetUInt64 => s!(fmi3SetUInt64, zeros.as_ptr()),
            F3::SetString => s!(fmi3SetString, strs.as_ptr()),
            _ => {
                let sizes = vec![0usize; cap];
                let p = if in_null {
                    ptr::null()
                } else {
                    strs.as_ptr() as *const *const u8
                };
                // SAFETY: as above.
                unsafe { (fns.fmi3SetBinary)(c, vp, n, sizes.as_ptr(), p, n_values) }
            }
        };
        let bad = |k: usize, v: &fmi_layer::Variable<M>| -> Option<(&'static str, &'static str)> {
            match (&v.kind, f) {
                (Kind::Real { .. }, F3::SetFloat64) if !floats[k].is_finite() => {
                    Some(("non-finite", "not finite"))
                }
                (Kind::Boolean { .. }, F3::SetBoolean) if bytes[k] > 1 => {
                    Some(("bool byte", "0 or 1"))
                }
                (Kind::Enumeration { ty, .. }, F3::SetInt64)
                    if ints[k] < 1 || ints[k] > ty.items.len() as i64 =>
                {
                    Some(("enumeration", "not an item"))
                }
                _ => None,
            }
        };
        let in_range = |k: usize, v: &fmi_layer::Variable<M>| -> bool {
            match (&v.kind, f) {
                (Kind::Real { min, max, .. }, F3::SetFloat64) => {
                    min.is_none_or(|m| floats[k] >= m) && max.is_none_or(|m| floats[k] <= m)
                }
                (Kind::Integer { min, max, .. }, F3::SetInt32) => {
                    min.is_none_or(|m| i32s[k] >= m) && max.is_none_or(|m| i32s[k] <= m)
                }
                _ => true,
            }
        };
        let (e, k) = self.predict(true, ty, &vrs, n_values, null_p, s, &bad, &in_range);
        let e = if f == F3::SetBinary || f == F3::SetString {
            relax_nvalues(e)
        } else {
            e
        };
        if st <= 1
            && matches!(s, S3::Instantiated | S3::InitializationMode)
            && vrs.iter().any(|&r| {
                info.variable(r)
                    .is_some_and(|v| v.causality == Causality::Parameter)
            })
        {
            self.slots[i].touched = true;
        }
        (st, e, k, None)
    }
}

/// For the functions of types no variable has: every reference is refused
/// whatever `nValues` says, so an nValues refusal is not required.
fn relax_nvalues(e: Expect) -> Expect {
    match e {
        Expect::Error(mut n) => {
            n.push("");
            Expect::Error(n)
        }
        other => other,
    }
}

impl<M: Model> Drop for Fuzz<M> {
    fn drop(&mut self) {
        self.slots.clear();
    }
}

/// Runs one model and interface, and checks the floors.
fn fuzz<M: Model>(label: &str, lib: Arc<Library3>, iface: If3, witness: Instance3, seed: u64) {
    let t0 = std::time::Instant::now();
    let mut fz = Fuzz::<M>::new(lib, iface, witness, seed);
    fz.run();
    let st = std::mem::take(&mut fz.stats);
    drop(fz);
    eprintln!("{label}: {st:?} in {:?}", t0.elapsed());
    assert_eq!(
        st.by_status.iter().sum::<u64>() + st.refusals["instantiation"],
        st.calls
    );
    // The floors are for 100,000 calls, scaled down for a shorter run.
    let floor = |n: f64| (n * calls() as f64 / 100_000.0).ceil() as u64;
    assert!(
        st.steps_ok > floor(300.0) || iface == If3::ModelExchange,
        "{label}: {} good steps",
        st.steps_ok
    );
    assert!(
        st.inits_ok > floor(100.0),
        "{label}: {} initializations",
        st.inits_ok
    );
    assert!(
        st.in_terminated > floor(1000.0),
        "{label}: {} calls in Terminated",
        st.in_terminated
    );
    // The kinds of refusal both interfaces must show, around those of one.
    let before: &[&str] = &[
        "state",
        "vr",
        "type",
        "NULL",
        "nValues",
        "non-finite",
        "not settable",
        "time",
    ];
    let only: &[&str] = match iface {
        If3::CoSimulation => &["bool byte", "enumeration"],
        If3::ModelExchange => &["length"],
    };
    let after: &[&str] = &[
        "option not offered",
        "bad state",
        "instantiation",
        "NULL instance",
        "foreign instance",
    ];
    let floors = [before, only, after].concat();
    // Only a model with a settable variable of the type can refuse its values.
    let settable = |t: T3| {
        M::info().variables.iter().any(|v| {
            type_of(&v.kind) == t && matches!(v.causality, Causality::Parameter | Causality::Input)
        })
    };
    for &k in &floors {
        if (k == "bool byte" && !settable(T3::Boolean))
            || (k == "enumeration" && !settable(T3::Int64))
        {
            continue;
        }
        let n = st.refusals.get(k).copied().unwrap_or(0);
        assert!(
            n >= floor(20.0),
            "{label}: only {n} refusals of kind '{k}'; {:?}",
            st.refusals
        );
    }
}

fn witness(lib: Arc<Library3>, token: String) -> Instance3 {
    Instance3::co_simulation(&lib, "witness", &token, false).unwrap()
}

#[test]
fn fmi3_random_calls_plant_co_simulation() {
    let w = witness(controller3(), fmi_layer::guid(Controller::info()));
    fuzz::<Plant>(
        "plant CS",
        plant3(),
        If3::CoSimulation,
        w,
        0x3eed_0001_dead_beef,
    );
}

#[test]
fn fmi3_random_calls_controller_co_simulation() {
    let w = witness(plant3(), fmi_layer::guid(Plant::info()));
    fuzz::<Controller>(
        "controller CS",
        controller3(),
        If3::CoSimulation,
        w,
        0x3eed_0002_cafe_f00d,
    );
}

#[test]
fn fmi3_random_calls_dahlquist_co_simulation() {
    let w = witness(plant3(), fmi_layer::guid(Plant::info()));
    fuzz::<Dahlquist>(
        "Dahlquist CS",
        dahlquist3(),
        If3::CoSimulation,
        w,
        0x3eed_0003_0bad_cafe,
    );
}

#[test]
fn fmi3_random_calls_plant_model_exchange() {
    let w = witness(dahlquist3(), fmi_layer::guid(Dahlquist::info()));
    fuzz::<Plant>(
        "plant ME",
        plant3(),
        If3::ModelExchange,
        w,
        0x3eed_0004_feed_face,
    );
}

#[test]
fn fmi3_random_calls_dahlquist_model_exchange() {
    let w = witness(controller3(), fmi_layer::guid(Controller::info()));
    fuzz::<Dahlquist>(
        "Dahlquist ME",
        dahlquist3(),
        If3::ModelExchange,
        w,
        0x3eed_0005_5eed_1234,
    );
}
