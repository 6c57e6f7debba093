//! The fuzz targets' harness. Every target links one model with its
//! `export_fmu!` C ABI and hands the FMI functions ([`fmi_host::Fns`], from
//! `fmi_host::in_process_fns!`) and libFuzzer's bytes to one of:
//!
//! - [`state`]: the bytes (raw, or behind a correct header and checksum, or
//!   also behind the FMU's own GUID) go to fmi2DeSerializeFMUstate; an
//!   accepted state is set with fmi2SetFMUstate, stepped, and read with every
//!   getter;
//! - [`calls`]: the bytes are a program of FMI calls (Co-Simulation or Model
//!   Exchange) with arbitrary value references, lengths, values, times and
//!   step sizes;
//! - [`instantiate`]: the bytes are fmi2Instantiate's strings and flags;
//! - [`fmi3`]: the same for the FMI 3.0 functions (`calls3`, `instantiate3`),
//!   which share the byte reader [`In`] and the checks of the log and of
//!   finiteness below.
//!
//! Every call goes through [`Harness::check`], the oracle: no fmi2Fatal (a
//! panic anywhere is a crash: the panic hook of libfuzzer-sys aborts before
//! the boundary could catch it), no fmi2Pending; a call the standard
//! forbids in the shadow state (`fmi_host::shadow`, written from the
//! standard's tables) or on the other interface is refused with fmi2Error
//! and its message; an fmi2Error logs its reason; fmi2Discard only from the
//! status getters; and every Real an fmi2OK call returns is finite. The
//! shadow follows the FMU through its life cycle and through the FMU states
//! it saves, serializes and reads back.
#![allow(non_snake_case, clippy::missing_safety_doc)]

pub mod fmi3;

use fmi_host::shadow::{CALLS, Call, F, MeF, MeS, S};
use fmi_host::{Fns, Instance, Library, Messages};
use fmi_layer::export::{FNV_OFFSET, deserialize, fnv1a};
use fmi_layer::types::*;
use fmi_layer::{BaseType, Model};
use libc::{c_char, c_int, size_t};
use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::Arc;

// ------------------------------------------------------------ the input

/// A cursor over the fuzzer's bytes; reads past the end give zeros.
pub struct In<'a> {
    d: &'a [u8],
    i: usize,
}

/// Reals a decoder picks by a small tag: the boundary cases.
pub const SPECIAL: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-5,
    1e-3,
    0.5,
    10.0,
    1e300,
    -1e300,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    5e-324,
    1e-310,
    f64::MAX,
];

/// Step sizes of the "tame" steps, which move the simulation along.
pub const STEPS: [f64; 8] = [1e-5, 1e-4, 1e-3, 2e-3, 1e-2, 0.1, 2e-5, 5e-4];

impl<'a> In<'a> {
    pub fn new(d: &'a [u8]) -> Self {
        In { d, i: 0 }
    }
    pub fn done(&self) -> bool {
        self.i >= self.d.len()
    }
    pub fn u8(&mut self) -> u8 {
        let x = self.d.get(self.i).copied().unwrap_or(0);
        self.i += 1;
        x
    }
    pub fn take(&mut self, n: usize) -> &'a [u8] {
        let a = self.i.min(self.d.len());
        let b = (a + n).min(self.d.len());
        self.i = a + n;
        &self.d[a..b]
    }
    pub fn u32(&mut self) -> u32 {
        let mut b = [0u8; 4];
        b[..].copy_from_slice(&pad::<4>(self.take(4)));
        u32::from_le_bytes(b)
    }
    pub fn f64(&mut self) -> f64 {
        let tag = self.u8();
        if tag < 0xc0 {
            // Mostly ordinary numbers near the boundary cases.
            let x = SPECIAL[(tag & 15) as usize];
            match tag >> 4 {
                0..=7 => x,
                8 => x * 1e5,
                9 => x * 1e-9,
                10 => -x * 2.5,
                _ => x + 0.25,
            }
        } else {
            f64::from_bits(u64::from_le_bytes(pad::<8>(self.take(8))))
        }
    }
    pub fn int(&mut self) -> c_int {
        let tag = self.u8();
        match tag {
            0..=199 => (tag % 8) as c_int - 1,
            _ => self.u32() as c_int,
        }
    }
    /// An array length: mostly small, sometimes longer than the table.
    pub fn count(&mut self) -> usize {
        match self.u8() {
            x @ 0..=199 => (x % 9) as usize,
            x @ 200..=249 => x as usize - 150,
            _ => 1024,
        }
    }
    /// Bytes of a C string (without its NUL).
    pub fn text(&mut self) -> Vec<u8> {
        let n = self.u8() as usize % 48;
        self.take(n).iter().copied().filter(|&b| b != 0).collect()
    }
    /// The communication point and step size of a DoStep from the FMU's
    /// time `t`: mostly `t` and a tame step, else any; and the tag byte.
    pub fn step_from(&mut self, t: f64) -> (u8, f64, f64) {
        let b = self.u8();
        let (t, h) = if b < 0xc0 {
            (t, STEPS[b as usize % STEPS.len()])
        } else if b < 0xe0 {
            (t, self.f64())
        } else {
            (self.f64(), self.f64())
        };
        (b, t, h)
    }
    /// A time for SetTime: mostly a tame step after `t`, else any.
    pub fn time_after(&mut self, t: f64) -> f64 {
        let b = self.u8();
        if b < 0xc0 {
            t + STEPS[b as usize % STEPS.len()]
        } else {
            self.f64()
        }
    }
    /// Continuous states for SetContinuousStates: mostly `x` scaled a
    /// little, else any number of any values; and the tag byte.
    pub fn states_near(&mut self, x: &[f64]) -> (u8, Vec<f64>) {
        let b = self.u8();
        let x = if b < 0x80 {
            let scale = 1.0 + (b as f64 - 64.0) * 1e-3;
            x.iter().map(|x| x * scale).collect()
        } else {
            let n = self.count();
            (0..n).map(|_| self.f64()).collect()
        };
        (b, x)
    }
    /// The categories of a SetDebugLogging call (at most 8; each the
    /// FMU's own, any text, or NULL), and whether the array is NULL.
    pub fn categories(&mut self, all: &[&str]) -> (Vec<Option<CString>>, bool) {
        let n = self.count().min(8);
        let null = self.u8() == 0xff;
        let cats = (0..n)
            .map(|_| {
                let b = self.u8();
                if b == 0xff {
                    return None;
                }
                let text = if b < 0xc0 && !all.is_empty() {
                    all[b as usize % all.len()].as_bytes().to_vec()
                } else {
                    self.text()
                };
                CString::new(text).ok()
            })
            .collect();
        (cats, null)
    }
    /// A C string of an instantiation: NULL, `own` (the right value, if
    /// given), or any bytes (no NUL) of any length up to 511.
    pub fn c_string(&mut self, own: Option<&str>) -> Option<CString> {
        let b = self.u8();
        if b == 0xff {
            return None;
        }
        let bytes = match own {
            Some(g) if b < 0x80 => g.as_bytes().to_vec(),
            _ => {
                let n = self.u8() as usize * 2 + (b as usize % 2);
                self.take(n).iter().copied().filter(|&c| c != 0).collect()
            }
        };
        CString::new(bytes).ok()
    }
}

fn pad<const N: usize>(b: &[u8]) -> [u8; N] {
    let mut out = [0u8; N];
    out[..b.len()].copy_from_slice(b);
    out
}

// ------------------------------------------------ the shared oracle parts

/// Whether a message logged since the last clear satisfies `want`
/// (status, category, text), without copying the messages.
pub fn logged(m: &Messages, want: impl Fn(c_int, &str, &str) -> bool) -> bool {
    m.lock()
        .is_ok_and(|m| m.iter().any(|(s, cat, text)| want(*s, cat, text)))
}

/// A copy of the messages, for a failure's text.
pub fn log_of(m: &Messages) -> Vec<(c_int, String, String)> {
    m.lock().map(|m| m.clone()).unwrap_or_default()
}

/// Whether an Error's reason was logged: status Error, category
/// logStatusError, the text starting with the function's name.
pub fn reason_logged(m: &Messages, name: &str) -> bool {
    let prefix = format!("{name}: ");
    logged(m, |s, cat, text| {
        s == 3 && cat == "logStatusError" && text.starts_with(&prefix)
    })
}

/// Every Real (Float64) a call returned with OK (status 0) is finite.
pub fn finite(name: &str, status: c_int, xs: &[f64]) {
    if status == 0 {
        assert!(
            xs.iter().all(|x| x.is_finite()),
            "{name} returned OK and a non-finite value: {xs:?}"
        );
    }
}

/// Whether a step of `h` over the least `*_step` parameter `least` needs
/// more than 10^7 internal steps but not more than 10^9: legitimate, and
/// minutes long by design, so the harnesses do not ask for it. (Beyond
/// 10^9 the plant and beyond 10^5 the controller refuse at once, which
/// is fuzzed.)
pub fn too_long(h: f64, least: f64) -> bool {
    let n = h / least;
    n > 1e7 && n <= 1e9
}

/// The Real parameters of `M` that bound an internal step (`*_step`).
fn step_params<M: Model>() -> Vec<u32> {
    M::info()
        .indexed()
        .filter(|(_, v)| v.base_type() == BaseType::Real && v.name.ends_with("_step"))
        .map(|(vr, _)| vr)
        .collect()
}

// ---------------------------------------------------------- the shadow

/// The shadow state of an instance of either interface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum St {
    Cs(S),
    Me(MeS),
}

impl St {
    /// The shadow of a machine state as the layer prints it, for an
    /// instance of this interface; `None` if the interface has no such state.
    fn named(me: bool, name: &str) -> Option<St> {
        Some(if me {
            St::Me(match name {
                "Instantiated" => MeS::Instantiated,
                "InitializationMode" => MeS::InitializationMode,
                "EventMode" => MeS::EventMode,
                "ContinuousTimeMode" => MeS::ContinuousTimeMode,
                "Terminated" => MeS::Terminated,
                "Error" => MeS::Error,
                _ => return None,
            })
        } else {
            St::Cs(match name {
                "Instantiated" => S::Instantiated,
                "InitializationMode" => S::InitializationMode,
                "StepComplete" => S::StepComplete,
                "Terminated" => S::Terminated,
                "Error" => S::Error,
                _ => return None,
            })
        })
    }
}

/// The status getters, the only functions that may return fmi2Discard.
fn is_status_query(op: Call) -> bool {
    matches!(
        op,
        Call::Cs(
            F::GetStatus
                | F::GetRealStatus
                | F::GetIntegerStatus
                | F::GetBooleanStatus
                | F::GetStringStatus
        )
    )
}

/// What the shadow says of a call.
#[derive(Debug)]
enum Rule {
    /// Allowed: fmi2OK/fmi2Warning, or fmi2Error with a logged reason.
    Allowed,
    /// Refused whatever the arguments: fmi2Error with this message.
    Refused(String),
    /// The shadow has no table entry (Model Exchange calls of the getters
    /// and setters of other types, and of the FMU-state functions): any
    /// status but fmi2Fatal, fmi2Pending and fmi2Discard.
    Unknown,
}

/// One live FMU state, with the shadow state and time it holds.
struct Saved {
    s: fmi2FMUstate,
    st: St,
    t: f64,
}

/// The instance under test and its shadow.
pub struct Harness<M: Model> {
    lib: Arc<Library>,
    inst: Instance,
    me: bool,
    guid: String,
    st: St,
    /// The time the next "tame" step starts at (the FMU's current time).
    t: f64,
    saved: Vec<Saved>,
    blobs: Vec<(Vec<u8>, St, f64)>,
    /// The continuous states last read (Model Exchange).
    x: Vec<f64>,
    by_type: [Vec<u32>; 4],
    /// The Real parameters that bound an internal step (`*_step`).
    steps: Vec<u32>,
    categories: Vec<&'static str>,
    _m: std::marker::PhantomData<M>,
}

fn fns_lib(fns: &Fns) -> Arc<Library> {
    Library::in_process(*fns, "in-process")
}

impl<M: Model> Harness<M> {
    /// An instance of this FMU (Model Exchange if `me`); `None` if it
    /// offers no Model Exchange.
    pub fn new(fns: &Fns, me: bool) -> Option<Self> {
        let lib = fns_lib(fns);
        let guid = guid_of::<M>();
        let inst = if me {
            Instance::new_me(&lib, "fuzz", &guid, false)
        } else {
            Instance::new(&lib, "fuzz", &guid, false)
        };
        let inst = match inst {
            Ok(i) => i,
            Err(e) => {
                assert!(me && !M::MODEL_EXCHANGE, "fmi2Instantiate failed: {e}");
                return None;
            }
        };
        Some(Harness {
            lib,
            inst,
            me,
            guid,
            st: if me {
                St::Me(MeS::Instantiated)
            } else {
                St::Cs(S::Instantiated)
            },
            t: 0.0,
            saved: Vec::new(),
            blobs: Vec::new(),
            x: Vec::new(),
            by_type: [
                BaseType::Real,
                BaseType::Integer,
                BaseType::Boolean,
                BaseType::String,
            ]
            .map(Self::vrs_of),
            steps: step_params::<M>(),
            categories: M::info().all_log_categories().map(|c| c.0).collect(),
            _m: std::marker::PhantomData,
        })
    }

    /// Brings a reused instance back to a fresh one's state: its FMU states
    /// freed, fmi2Reset, logging off. (fmi2Instantiate costs more than most
    /// programs, so the targets keep one instance per interface; a crash
    /// found that way replays the same from a fresh instance.)
    fn renew(&mut self) {
        for sv in std::mem::take(&mut self.saved) {
            let mut s = sv.s;
            // SAFETY: a live instance and one of its live states.
            let st = unsafe { (self.f().fmi2FreeFMUstate)(self.c(), &mut s) };
            assert!(st <= 1, "fmi2FreeFMUstate of a live state: {st}");
        }
        self.blobs.clear();
        self.x.clear();
        // SAFETY: a live instance.
        let st = unsafe { (self.f().fmi2Reset)(self.c()) };
        assert!(st <= 1, "fmi2Reset: {st}");
        // SAFETY: a live instance; no categories.
        let st = unsafe { (self.f().fmi2SetDebugLogging)(self.c(), 0, 0, ptr::null()) };
        assert!(st <= 1, "fmi2SetDebugLogging: {st}");
        self.st = St::named(self.me, "Instantiated").expect("a shared state");
        self.t = 0.0;
    }

    fn f(&self) -> Fns {
        self.lib.fns
    }
    fn c(&self) -> fmi2Component {
        self.inst.c
    }

    fn rule(&self, op: Call) -> Rule {
        let name = op.c_name();
        match self.st {
            St::Cs(s) => {
                if op.me_only() {
                    return Rule::Refused(format!("{name}: a ModelExchange function"));
                }
                let f = op.cs().expect("every other function is in the table");
                if f.allowed(s) {
                    Rule::Allowed
                } else {
                    Rule::Refused(format!("{name}: not allowed in state {s:?}"))
                }
            }
            St::Me(s) => {
                if op.cs_only() {
                    return Rule::Refused(format!("{name}: a CoSimulation function"));
                }
                match op.me().map(|f| f.allowed(s)) {
                    Some(Some(true)) => Rule::Allowed,
                    Some(Some(false)) => {
                        Rule::Refused(format!("{name}: not allowed in state {s:?}"))
                    }
                    Some(None) => Rule::Refused(format!("{name}: a CoSimulation function")),
                    None => Rule::Unknown,
                }
            }
        }
    }

    fn error_state(&self) -> St {
        if self.me {
            St::Me(MeS::Error)
        } else {
            St::Cs(S::Error)
        }
    }

    /// Runs one call through the oracle. `call` performs it; the result is
    /// whether it succeeded (fmi2OK or fmi2Warning, or a status query's
    /// fmi2Discard), after which the caller applies its transition.
    fn check(&mut self, op: Call, call: impl FnOnce(&Self) -> c_int) -> Option<c_int> {
        let rule = self.rule(op);
        if let Ok(mut m) = self.inst.messages.lock() {
            m.clear();
        }
        let status = call(self);
        let name = op.c_name();
        let m = &*self.inst.messages;
        assert!(
            (0..=3).contains(&status),
            "{name} in {:?} returned {status} (fmi2Fatal or fmi2Pending or no status): {:?}",
            self.st,
            log_of(m)
        );
        match rule {
            Rule::Refused(want) => {
                assert_eq!(status, 3, "{name} in {:?}: expected {want}", self.st);
                assert!(
                    logged(m, |s, _, text| s == 3 && text.contains(&want)),
                    "{name}: expected the message {want:?}, got {:?}",
                    log_of(m)
                );
                self.st = self.error_state();
                None
            }
            Rule::Allowed | Rule::Unknown => {
                if status == 3 {
                    assert!(
                        reason_logged(m, &name),
                        "{name} returned fmi2Error without its reason: {:?}",
                        log_of(m)
                    );
                    self.st = self.error_state();
                    return None;
                }
                assert!(
                    status != 2 || is_status_query(op),
                    "{name} in {:?} returned fmi2Discard: {:?}",
                    self.st,
                    log_of(m)
                );
                Some(status)
            }
        }
    }

    fn finite(op: Call, status: c_int, xs: &[f64]) {
        finite(&op.c_name(), status, xs);
    }

    fn vrs_of(ty: BaseType) -> Vec<u32> {
        M::info()
            .indexed()
            .filter(|(_, v)| v.base_type() == ty)
            .map(|(vr, _)| vr)
            .collect()
    }

    /// The value references of each base type (computed once).
    fn typed(&self, ty: BaseType) -> &[u32] {
        &self.by_type[ty as usize]
    }

    fn vr(&self, inp: &mut In, ty: BaseType) -> u32 {
        let b = inp.u8();
        let n = M::info().variables.len();
        if b < 0xa0 {
            let own = self.typed(ty);
            if own.is_empty() {
                b as u32 % n as u32
            } else {
                own[b as usize % own.len()]
            }
        } else if b < 0xf0 {
            b as u32 % (n as u32 + 2)
        } else {
            inp.u32()
        }
    }

    fn vrs(&self, inp: &mut In, ty: BaseType) -> Vec<u32> {
        let n = inp.count();
        (0..n).map(|_| self.vr(inp, ty)).collect()
    }

    // ------------------------------------------------- the calls themselves

    pub fn setup(&mut self, tol_def: c_int, tol: f64, start: f64, stop_def: c_int, stop: f64) {
        let ok = self.check(Call::Cs(F::SetupExperiment), |h| {
            // SAFETY: a live instance.
            unsafe { (h.f().fmi2SetupExperiment)(h.c(), tol_def, tol, start, stop_def, stop) }
        });
        if ok.is_some() {
            self.t = start;
        }
    }

    fn simple(&mut self, op: Call) -> bool {
        let f = self.f();
        let fun = match op {
            Call::Cs(F::EnterInitializationMode) => f.fmi2EnterInitializationMode,
            Call::Cs(F::ExitInitializationMode) => f.fmi2ExitInitializationMode,
            Call::Cs(F::Terminate) => f.fmi2Terminate,
            Call::Cs(F::Reset) => f.fmi2Reset,
            Call::Cs(F::CancelStep) => f.fmi2CancelStep,
            Call::Me(MeF::EnterEventMode) => f.fmi2EnterEventMode,
            Call::Me(MeF::EnterContinuousTimeMode) => f.fmi2EnterContinuousTimeMode,
            _ => unreachable!("{op:?} takes arguments"),
        };
        // SAFETY: a live instance.
        let ok = self.check(op, |h| unsafe { fun(h.c()) }).is_some();
        if ok {
            let me = self.me;
            let next = match op {
                Call::Cs(F::EnterInitializationMode) => Some("InitializationMode"),
                Call::Cs(F::ExitInitializationMode) if me => Some("EventMode"),
                Call::Cs(F::ExitInitializationMode) => Some("StepComplete"),
                Call::Cs(F::Terminate) => Some("Terminated"),
                Call::Cs(F::Reset) => Some("Instantiated"),
                Call::Me(MeF::EnterEventMode) => Some("EventMode"),
                Call::Me(MeF::EnterContinuousTimeMode) => Some("ContinuousTimeMode"),
                _ => None,
            };
            if let Some(n) = next {
                self.st = St::named(me, n).expect("a state of this interface");
            }
            if op == Call::Cs(F::Reset) {
                self.t = 0.0;
            }
        }
        ok
    }

    pub fn get_real(&mut self, vrs: &[u32], null: bool) {
        let mut out = vec![0.0; vrs.len()];
        let p = if null {
            ptr::null_mut()
        } else {
            out.as_mut_ptr()
        };
        let st = self.check(Call::Cs(F::GetReal), |h| {
            // SAFETY: arrays of the stated length (or NULL).
            unsafe { (h.f().fmi2GetReal)(h.c(), vrs.as_ptr(), vrs.len(), p) }
        });
        if let Some(st) = st {
            Self::finite(Call::Cs(F::GetReal), st, &out);
        }
    }

    fn get_ints(&mut self, op: Call, vrs: &[u32]) {
        let mut out = vec![0 as c_int; vrs.len()];
        let f = if op == Call::Cs(F::GetInteger) {
            self.f().fmi2GetInteger
        } else {
            self.f().fmi2GetBoolean
        };
        self.check(op, |h| {
            // SAFETY: arrays of the stated length.
            unsafe { f(h.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        });
    }

    fn get_strings(&mut self, vrs: &[u32]) {
        let mut out: Vec<fmi2String> = vec![ptr::null(); vrs.len()];
        let st = self.check(Call::Cs(F::GetString), |h| {
            // SAFETY: arrays of the stated length.
            unsafe { (h.f().fmi2GetString)(h.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        });
        if st.is_some() {
            for p in out {
                assert!(!p.is_null(), "fmi2GetString succeeded with a NULL string");
                // SAFETY: the FMU returned a NUL-terminated string.
                let _ = unsafe { CStr::from_ptr(p) }.to_bytes().len();
            }
        }
    }

    fn set_real(&mut self, vrs: &[u32], xs: &[f64]) {
        self.check(Call::Cs(F::SetReal), |h| {
            // SAFETY: arrays of the stated length.
            unsafe { (h.f().fmi2SetReal)(h.c(), vrs.as_ptr(), vrs.len(), xs.as_ptr()) }
        });
    }

    fn set_ints(&mut self, op: Call, vrs: &[u32], xs: &[c_int]) {
        let f = if op == Call::Cs(F::SetInteger) {
            self.f().fmi2SetInteger
        } else {
            self.f().fmi2SetBoolean
        };
        self.check(op, |h| {
            // SAFETY: arrays of the stated length.
            unsafe { f(h.c(), vrs.as_ptr(), vrs.len(), xs.as_ptr()) }
        });
    }

    fn set_strings(&mut self, vrs: &[u32], xs: &[Option<CString>]) {
        let ps: Vec<fmi2String> = xs
            .iter()
            .map(|x| x.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
            .collect();
        self.check(Call::Cs(F::SetString), |h| {
            // SAFETY: arrays of the stated length; strings NUL-terminated or NULL.
            unsafe { (h.f().fmi2SetString)(h.c(), vrs.as_ptr(), vrs.len(), ps.as_ptr()) }
        });
    }

    pub fn get_state(&mut self, slot: Option<usize>) {
        let mut s = slot.map_or(ptr::null_mut(), |i| self.saved[i].s);
        let ok = self.check(Call::Cs(F::GetFMUstate), |h| {
            // SAFETY: a live instance and a valid out pointer.
            unsafe { (h.f().fmi2GetFMUstate)(h.c(), &mut s) }
        });
        if ok.is_some() {
            assert!(!s.is_null(), "fmi2GetFMUstate succeeded with NULL");
            let (st, t) = (self.st, self.t);
            match slot {
                Some(i) => {
                    assert_eq!(
                        s, self.saved[i].s,
                        "fmi2GetFMUstate moved an existing state"
                    );
                    self.saved[i].st = st;
                    self.saved[i].t = t;
                }
                None => self.saved.push(Saved { s, st, t }),
            }
        }
    }

    pub fn set_state(&mut self, slot: Option<usize>) {
        let s = slot.map_or(ptr::null_mut(), |i| self.saved[i].s);
        let ok = self.check(Call::Cs(F::SetFMUstate), |h| {
            // SAFETY: a live instance; `s` is NULL or one of its live states.
            unsafe { (h.f().fmi2SetFMUstate)(h.c(), s) }
        });
        match (ok, slot) {
            (Some(_), None) => panic!("fmi2SetFMUstate accepted NULL"),
            (Some(_), Some(i)) => {
                self.st = self.saved[i].st;
                self.t = self.saved[i].t;
            }
            (None, _) => {}
        }
    }

    fn free_state(&mut self, i: usize) {
        let mut s = self.saved[i].s;
        let ok = self.check(Call::Cs(F::FreeFMUstate), |h| {
            // SAFETY: a live instance and one of its live states.
            unsafe { (h.f().fmi2FreeFMUstate)(h.c(), &mut s) }
        });
        if ok.is_some() {
            assert!(s.is_null(), "fmi2FreeFMUstate left the pointer set");
            self.saved.remove(i);
        }
    }

    fn serialize(&mut self, i: usize, short: bool) {
        let s = self.saved[i].s;
        let mut n: size_t = 0;
        let ok = self.check(Call::Cs(F::SerializedFMUstateSize), |h| {
            // SAFETY: a live instance, one of its states, a valid out pointer.
            unsafe { (h.f().fmi2SerializedFMUstateSize)(h.c(), s, &mut n) }
        });
        if ok.is_none() {
            return;
        }
        let size = if short { n.saturating_sub(1) } else { n };
        let mut buf = vec![0u8; size];
        let ok = self.check(Call::Cs(F::SerializeFMUstate), |h| {
            // SAFETY: a live instance and a buffer of `size` bytes.
            unsafe {
                (h.f().fmi2SerializeFMUstate)(h.c(), s, buf.as_mut_ptr() as *mut c_char, size)
            }
        });
        if ok.is_some() {
            assert!(
                !short,
                "fmi2SerializeFMUstate wrote into a buffer too small"
            );
            if self.blobs.len() < 8 {
                let (st, t) = (self.saved[i].st, self.saved[i].t);
                self.blobs.push((buf, st, t));
            }
        }
    }

    /// fmi2DeSerializeFMUstate; on success the new state's slot.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Option<usize> {
        let mut s: fmi2FMUstate = ptr::null_mut();
        let ok = self.check(Call::Cs(F::DeSerializeFMUstate), |h| {
            // SAFETY: a live instance, a buffer of the stated length, a valid out pointer.
            unsafe {
                (h.f().fmi2DeSerializeFMUstate)(
                    h.c(),
                    bytes.as_ptr() as *const c_char,
                    bytes.len(),
                    &mut s,
                )
            }
        });
        ok?;
        assert!(!s.is_null(), "fmi2DeSerializeFMUstate succeeded with NULL");
        // The layer's own reader must agree, and the state must be one of
        // this interface.
        let snap = deserialize::<M>(&self.guid, bytes)
            .unwrap_or_else(|e| panic!("the FMU accepted a state its reader refuses: {e}"));
        let name = format!("{:?}", snap.sim.state);
        let st = St::named(self.me, &name).unwrap_or_else(|| {
            panic!(
                "a {} instance accepted a state saved in {name}",
                self.kind()
            )
        });
        self.saved.push(Saved {
            s,
            st,
            t: snap.sim.time,
        });
        Some(self.saved.len() - 1)
    }

    fn kind(&self) -> &'static str {
        if self.me {
            "Model Exchange"
        } else {
            "Co-Simulation"
        }
    }

    /// The step, unless the FMU would accept it and it is [`too_long`].
    pub fn do_step(&mut self, t: f64, h: f64, flag: c_int) {
        if self.st == St::Cs(S::StepComplete) && h.is_finite() && h > 0.0 && !self.steps.is_empty()
        {
            let vrs = self.steps.clone();
            let mut out = vec![0.0; vrs.len()];
            let st = self.check(Call::Cs(F::GetReal), |x| {
                // SAFETY: arrays of the stated length.
                unsafe { (x.f().fmi2GetReal)(x.c(), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
            });
            if let Some(code) = st {
                Self::finite(Call::Cs(F::GetReal), code, &out);
                let least = out.iter().fold(f64::INFINITY, |a, &b| a.min(b));
                if too_long(h, least) {
                    return;
                }
            }
        }
        let ok = self.check(Call::Cs(F::DoStep), |x| {
            // SAFETY: a live instance.
            unsafe { (x.f().fmi2DoStep)(x.c(), t, h, flag) }
        });
        if ok.is_some() {
            self.t = t + h;
        }
    }

    fn status(&mut self, op: Call, kind: c_int) {
        let f = self.f();
        match op {
            Call::Cs(F::GetRealStatus) => {
                let mut x = 0.0;
                // SAFETY: a valid out pointer.
                let st = self.check(op, |h| unsafe {
                    (f.fmi2GetRealStatus)(h.c(), kind, &mut x)
                });
                if let Some(st) = st {
                    Self::finite(op, st, &[x]);
                }
            }
            Call::Cs(F::GetStringStatus) => {
                let mut x: fmi2String = ptr::null();
                // SAFETY: a valid out pointer.
                let st = self.check(op, |h| unsafe {
                    (f.fmi2GetStringStatus)(h.c(), kind, &mut x)
                });
                if st == Some(0) {
                    assert!(!x.is_null(), "fmi2GetStringStatus: fmi2OK with NULL");
                    // SAFETY: the FMU returned a NUL-terminated string.
                    let _ = unsafe { CStr::from_ptr(x) };
                }
            }
            _ => {
                let fun = match op {
                    Call::Cs(F::GetStatus) => f.fmi2GetStatus,
                    Call::Cs(F::GetIntegerStatus) => f.fmi2GetIntegerStatus,
                    _ => f.fmi2GetBooleanStatus,
                };
                let mut x: c_int = 0;
                // SAFETY: a valid out pointer.
                self.check(op, |h| unsafe { fun(h.c(), kind, &mut x) });
            }
        }
    }

    fn directional(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) {
        let mut out = vec![0.0; unknowns.len()];
        let st = self.check(Call::Cs(F::GetDirectionalDerivative), |h| {
            // SAFETY: arrays of the stated lengths.
            unsafe {
                (h.f().fmi2GetDirectionalDerivative)(
                    h.c(),
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns.as_ptr(),
                    knowns.len(),
                    seed.as_ptr(),
                    out.as_mut_ptr(),
                )
            }
        });
        if let Some(st) = st {
            Self::finite(Call::Cs(F::GetDirectionalDerivative), st, &out);
        }
    }

    fn input_derivatives(&mut self, vrs: &[u32], orders: &[c_int], xs: &[f64]) {
        self.check(Call::Cs(F::SetRealInputDerivatives), |h| {
            // SAFETY: arrays of the stated length.
            unsafe {
                (h.f().fmi2SetRealInputDerivatives)(
                    h.c(),
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    xs.as_ptr(),
                )
            }
        });
    }

    fn output_derivatives(&mut self, vrs: &[u32], orders: &[c_int]) {
        let mut out = vec![0.0; vrs.len()];
        let st = self.check(Call::Cs(F::GetRealOutputDerivatives), |h| {
            // SAFETY: arrays of the stated length.
            unsafe {
                (h.f().fmi2GetRealOutputDerivatives)(
                    h.c(),
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    out.as_mut_ptr(),
                )
            }
        });
        if let Some(st) = st {
            Self::finite(Call::Cs(F::GetRealOutputDerivatives), st, &out);
        }
    }

    fn debug_logging(&mut self, on: c_int, cats: &[Option<CString>], null: bool) {
        let ps: Vec<fmi2String> = cats
            .iter()
            .map(|x| x.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
            .collect();
        let p = if null { ptr::null() } else { ps.as_ptr() };
        self.check(Call::Cs(F::SetDebugLogging), |h| {
            // SAFETY: `ps.len()` strings (NUL-terminated or NULL), or NULL.
            unsafe { (h.f().fmi2SetDebugLogging)(h.c(), on, ps.len(), p) }
        });
    }

    pub fn set_time(&mut self, t: f64) {
        let ok = self.check(Call::Me(MeF::SetTime), |h| {
            // SAFETY: a live instance.
            unsafe { (h.f().fmi2SetTime)(h.c(), t) }
        });
        if ok.is_some() {
            self.t = t;
        }
    }

    fn me_vector(&mut self, op: Call, n: usize) {
        let f = self.f();
        let fun = match op {
            Call::Me(MeF::GetContinuousStates) => f.fmi2GetContinuousStates,
            Call::Me(MeF::GetDerivatives) => f.fmi2GetDerivatives,
            Call::Me(MeF::GetNominalsOfContinuousStates) => f.fmi2GetNominalsOfContinuousStates,
            _ => f.fmi2GetEventIndicators,
        };
        let mut out = vec![0.0; n];
        // SAFETY: an array of `n` values.
        let st = self.check(op, |h| unsafe { fun(h.c(), out.as_mut_ptr(), n) });
        if let Some(st) = st {
            Self::finite(op, st, &out);
            if op == Call::Me(MeF::GetContinuousStates) {
                self.x = out;
            }
        }
    }

    fn set_states(&mut self, x: &[f64]) {
        self.check(Call::Me(MeF::SetContinuousStates), |h| {
            // SAFETY: an array of `x.len()` values.
            unsafe { (h.f().fmi2SetContinuousStates)(h.c(), x.as_ptr(), x.len()) }
        });
    }

    fn new_discrete(&mut self, null: bool) {
        let mut e = fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        let p: *mut fmi2EventInfo = if null { ptr::null_mut() } else { &mut e };
        let st = self.check(Call::Me(MeF::NewDiscreteStates), |h| {
            // SAFETY: a valid out pointer or NULL.
            unsafe { (h.f().fmi2NewDiscreteStates)(h.c(), p) }
        });
        if st == Some(0) && e.nextEventTimeDefined != 0 && !null {
            Self::finite(Call::Me(MeF::NewDiscreteStates), 0, &[e.nextEventTime]);
        }
    }

    fn completed(&mut self, flag: c_int, null: bool) {
        let (mut a, mut b) = (0, 0);
        let (pa, pb): (*mut c_int, *mut c_int) = if null {
            (ptr::null_mut(), ptr::null_mut())
        } else {
            (&mut a, &mut b)
        };
        self.check(Call::Me(MeF::CompletedIntegratorStep), |h| {
            // SAFETY: valid out pointers or NULL.
            unsafe { (h.f().fmi2CompletedIntegratorStep)(h.c(), flag, pa, pb) }
        });
    }

    /// Every getter, on every variable, and the interface's vectors.
    pub fn read_all(&mut self) {
        let [reals, ints, bools, strings] = self.by_type.clone();
        self.get_real(&reals, false);
        self.get_ints(Call::Cs(F::GetInteger), &ints);
        self.get_ints(Call::Cs(F::GetBoolean), &bools);
        self.get_strings(&strings);
        if self.me {
            let nx = M::info().n_states();
            for op in [
                Call::Me(MeF::GetContinuousStates),
                Call::Me(MeF::GetDerivatives),
                Call::Me(MeF::GetNominalsOfContinuousStates),
            ] {
                self.me_vector(op, nx);
            }
            self.me_vector(Call::Me(MeF::GetEventIndicators), M::N_EVENT_INDICATORS);
        } else {
            for kind in 0..4 {
                for op in [
                    Call::Cs(F::GetStatus),
                    Call::Cs(F::GetRealStatus),
                    Call::Cs(F::GetIntegerStatus),
                    Call::Cs(F::GetBooleanStatus),
                    Call::Cs(F::GetStringStatus),
                ] {
                    self.status(op, kind);
                }
            }
        }
    }

    /// The call that moves the instance along its life cycle from the shadow
    /// state, with valid arguments.
    pub fn advance(&mut self, h: f64) {
        match self.st {
            St::Cs(S::Instantiated) | St::Me(MeS::Instantiated) => {
                self.setup(0, 0.0, 0.0, 0, 0.0);
                self.simple(Call::Cs(F::EnterInitializationMode));
            }
            St::Cs(S::InitializationMode) | St::Me(MeS::InitializationMode) => {
                self.simple(Call::Cs(F::ExitInitializationMode));
            }
            St::Cs(S::StepComplete) => self.do_step(self.t, h, 1),
            St::Me(MeS::EventMode) => {
                self.new_discrete(false);
                self.simple(Call::Me(MeF::EnterContinuousTimeMode));
            }
            St::Me(MeS::ContinuousTimeMode) => {
                let nx = M::info().n_states();
                self.me_vector(Call::Me(MeF::GetContinuousStates), nx);
                self.set_time(self.t + h);
                let x = self.x.clone();
                self.set_states(&x);
                self.completed(1, false);
            }
            St::Cs(S::Terminated | S::Error) | St::Me(MeS::Terminated | MeS::Error) => {
                self.simple(Call::Cs(F::Reset));
            }
        }
    }

    /// Decodes and performs one call of the program.
    pub fn step(&mut self, inp: &mut In) {
        let code = inp.u8() as usize;
        if code % (CALLS.len() + 1) == CALLS.len() {
            let h = STEPS[inp.u8() as usize % STEPS.len()];
            self.advance(h);
            return;
        }
        let op = CALLS[code % (CALLS.len() + 1)];
        match op {
            Call::Cs(F::SetDebugLogging) => {
                let on = inp.int();
                let (cats, null) = inp.categories(&self.categories);
                self.debug_logging(on, &cats, null);
            }
            Call::Cs(F::SetupExperiment) => {
                let (td, tol, start, sd, stop) =
                    (inp.int(), inp.f64(), inp.f64(), inp.int(), inp.f64());
                self.setup(td, tol, start, sd, stop);
            }
            Call::Cs(
                F::EnterInitializationMode
                | F::ExitInitializationMode
                | F::Terminate
                | F::Reset
                | F::CancelStep,
            )
            | Call::Me(MeF::EnterEventMode | MeF::EnterContinuousTimeMode) => {
                self.simple(op);
            }
            Call::Cs(F::GetReal) => {
                let vrs = self.vrs(inp, BaseType::Real);
                let null = inp.u8() == 0xff;
                self.get_real(&vrs, null);
            }
            Call::Cs(F::GetInteger | F::GetBoolean) => {
                let ty = if op == Call::Cs(F::GetInteger) {
                    BaseType::Integer
                } else {
                    BaseType::Boolean
                };
                let vrs = self.vrs(inp, ty);
                self.get_ints(op, &vrs);
            }
            Call::Cs(F::GetString) => {
                let vrs = self.vrs(inp, BaseType::String);
                self.get_strings(&vrs);
            }
            Call::Cs(F::SetReal) => {
                let vrs = self.vrs(inp, BaseType::Real);
                let xs: Vec<f64> = vrs.iter().map(|_| inp.f64()).collect();
                self.set_real(&vrs, &xs);
            }
            Call::Cs(F::SetInteger | F::SetBoolean) => {
                let ty = if op == Call::Cs(F::SetInteger) {
                    BaseType::Integer
                } else {
                    BaseType::Boolean
                };
                let vrs = self.vrs(inp, ty);
                let xs: Vec<c_int> = vrs.iter().map(|_| inp.int()).collect();
                self.set_ints(op, &vrs, &xs);
            }
            Call::Cs(F::SetString) => {
                let vrs = self.vrs(inp, BaseType::String);
                let xs: Vec<Option<CString>> = vrs
                    .iter()
                    .map(|_| {
                        if inp.u8() == 0xff {
                            None
                        } else {
                            CString::new(inp.text()).ok()
                        }
                    })
                    .collect();
                self.set_strings(&vrs, &xs);
            }
            Call::Cs(F::GetFMUstate) => {
                let b = inp.u8() as usize;
                let slot = if self.saved.is_empty() || (b % 2 == 0 && self.saved.len() < 8) {
                    None
                } else {
                    Some(b / 2 % self.saved.len())
                };
                self.get_state(slot);
            }
            Call::Cs(F::SetFMUstate) => {
                let b = inp.u8() as usize;
                let slot =
                    (!self.saved.is_empty() && b != 0xff).then(|| b % self.saved.len().max(1));
                self.set_state(slot);
            }
            Call::Cs(F::FreeFMUstate) => {
                let b = inp.u8() as usize;
                if !self.saved.is_empty() {
                    self.free_state(b % self.saved.len());
                }
            }
            Call::Cs(F::SerializedFMUstateSize | F::SerializeFMUstate) => {
                let b = inp.u8() as usize;
                if !self.saved.is_empty() {
                    self.serialize(b % self.saved.len(), b >= 0xf0);
                }
            }
            Call::Cs(F::DeSerializeFMUstate) => {
                let b = inp.u8();
                let bytes = if b < 0x80 && !self.blobs.is_empty() {
                    let mut x = self.blobs[b as usize % self.blobs.len()].0.clone();
                    // Sometimes corrupted: one byte changed, or truncated.
                    match inp.u8() {
                        0..=127 => {}
                        128..=191 => {
                            let at = inp.u32() as usize % x.len().max(1);
                            if let Some(v) = x.get_mut(at) {
                                *v ^= inp.u8() | 1;
                            }
                        }
                        _ => {
                            let n = inp.u32() as usize % (x.len() + 1);
                            x.truncate(n);
                        }
                    }
                    x
                } else {
                    let n = inp.u8() as usize * 4;
                    state_bytes::<M>(&self.guid, b, inp.take(n))
                };
                self.deserialize(&bytes);
            }
            Call::Cs(F::GetDirectionalDerivative) => {
                let unknowns = self.vrs(inp, BaseType::Real);
                let knowns = self.vrs(inp, BaseType::Real);
                let seed: Vec<f64> = knowns.iter().map(|_| inp.f64()).collect();
                self.directional(&unknowns, &knowns, &seed);
            }
            Call::Cs(F::SetRealInputDerivatives) => {
                let vrs = self.vrs(inp, BaseType::Real);
                let orders: Vec<c_int> = vrs.iter().map(|_| inp.int()).collect();
                let xs: Vec<f64> = vrs.iter().map(|_| inp.f64()).collect();
                self.input_derivatives(&vrs, &orders, &xs);
            }
            Call::Cs(F::GetRealOutputDerivatives) => {
                let vrs = self.vrs(inp, BaseType::Real);
                let orders: Vec<c_int> = vrs.iter().map(|_| inp.int()).collect();
                self.output_derivatives(&vrs, &orders);
            }
            Call::Cs(F::DoStep) => {
                let (_, t, h) = inp.step_from(self.t);
                let flag = inp.int();
                self.do_step(t, h, flag);
            }
            Call::Cs(
                F::GetStatus
                | F::GetRealStatus
                | F::GetIntegerStatus
                | F::GetBooleanStatus
                | F::GetStringStatus,
            ) => {
                let kind = inp.int();
                self.status(op, kind);
            }
            Call::Me(MeF::SetTime) => {
                let t = inp.time_after(self.t);
                self.set_time(t);
            }
            Call::Me(MeF::SetContinuousStates) => {
                let (_, x) = inp.states_near(&self.x);
                self.set_states(&x);
            }
            Call::Me(
                MeF::GetContinuousStates
                | MeF::GetDerivatives
                | MeF::GetNominalsOfContinuousStates
                | MeF::GetEventIndicators,
            ) => {
                let b = inp.u8();
                let n = if b < 0xc0 {
                    if op == Call::Me(MeF::GetEventIndicators) {
                        M::N_EVENT_INDICATORS
                    } else {
                        M::info().n_states()
                    }
                } else {
                    inp.count()
                };
                self.me_vector(op, n);
            }
            Call::Me(MeF::NewDiscreteStates) => {
                let null = inp.u8() == 0xff;
                self.new_discrete(null);
            }
            Call::Me(MeF::CompletedIntegratorStep) => {
                let flag = inp.int();
                let null = inp.u8() == 0xff;
                self.completed(flag, null);
            }
            // CALLS names a function both interfaces have by its `F`.
            Call::Me(m) => unreachable!("{m:?} is not in CALLS"),
        }
    }
}

impl<M: Model> Drop for Harness<M> {
    fn drop(&mut self) {
        for sv in std::mem::take(&mut self.saved) {
            let mut s = sv.s;
            // SAFETY: a live instance and one of its live states.
            let st = unsafe { (self.f().fmi2FreeFMUstate)(self.c(), &mut s) };
            if !std::thread::panicking() {
                assert!(st <= 1, "fmi2FreeFMUstate of a live state: {st}");
            }
        }
    }
}

/// The bytes of a serialized state from the fuzzer's `body`: as they are
/// (`mode` 0 mod 3), behind the format's magic, version and a correct
/// checksum (1), or also behind this FMU's GUID (2), so that the mutations
/// reach the readers of the layer's bookkeeping and of the model's payload.
pub fn state_bytes<M: Model>(guid: &str, mode: u8, body: &[u8]) -> Vec<u8> {
    let body = match mode % 3 {
        0 => return body.to_vec(),
        1 => body.to_vec(),
        _ => {
            let mut b = (guid.len() as u64).to_le_bytes().to_vec();
            b.extend_from_slice(guid.as_bytes());
            b.extend_from_slice(body);
            b
        }
    };
    let mut out = b"RSFMI2ST".to_vec();
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&fnv1a(FNV_OFFSET, &body).to_le_bytes());
    out.extend_from_slice(&body);
    out
}

// ------------------------------------------------------------ the targets

/// This thread's harnesses: (harness type, Model Exchange, the harness).
type Kept = Vec<(std::any::TypeId, bool, Box<dyn std::any::Any>)>;

thread_local! {
    static HARNESSES: std::cell::RefCell<Kept> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Runs `body` on this thread's harness of type `H` for the interface
/// (`make` on first use, `renew` on every later one); nothing if `make`
/// gives `None` (the FMU has no such interface).
pub(crate) fn with_kept<H: 'static>(
    me: bool,
    make: impl FnOnce() -> Option<H>,
    renew: impl FnOnce(&mut H),
    body: impl FnOnce(&mut H),
) {
    let id = std::any::TypeId::of::<H>();
    let cached = HARNESSES.with(|c| {
        let mut c = c.borrow_mut();
        let i = c.iter().position(|(t, m, _)| *t == id && *m == me)?;
        Some(c.swap_remove(i).2)
    });
    let mut h: Box<H> = match cached {
        Some(b) => {
            let mut h = b.downcast::<H>().expect("keyed by type");
            renew(&mut h);
            h
        }
        None => match make() {
            Some(h) => Box::new(h),
            None => return,
        },
    };
    body(&mut h);
    HARNESSES.with(|c| c.borrow_mut().push((id, me, h)));
}

fn with_harness<M: Model>(fns: &Fns, me: bool, body: impl FnOnce(&mut Harness<M>)) {
    with_kept(me, || Harness::<M>::new(fns, me), Harness::renew, body);
}

/// Target 1: fmi2DeSerializeFMUstate of the bytes (see [`state_bytes`];
/// the first byte picks the mode and the interface), then
/// fmi2SetFMUstate, every getter, a few steps along the life cycle, and
/// every getter again.
pub fn state<M: Model>(fns: &Fns, data: &[u8]) {
    let Some((&head, body)) = data.split_first() else {
        return;
    };
    let me = M::MODEL_EXCHANGE && head & 0x80 != 0;
    with_harness::<M>(fns, me, |h| {
        let guid = h.guid.clone();
        let bytes = state_bytes::<M>(&guid, head, body);
        let Some(slot) = h.deserialize(&bytes) else {
            return;
        };
        h.set_state(Some(slot));
        h.read_all();
        let step = STEPS[(head as usize >> 2) % STEPS.len()];
        for _ in 0..3 {
            h.advance(step);
        }
        h.read_all();
    });
}

/// Target 2: a call program. The first byte picks the interface (Model
/// Exchange if the FMU has it and the byte is odd); every call after it is
/// decoded by [`Harness::step`]. At most 256 calls.
pub fn calls<M: Model>(fns: &Fns, data: &[u8]) {
    let mut inp = In::new(data);
    let me = M::MODEL_EXCHANGE && inp.u8() % 2 == 1;
    with_harness::<M>(fns, me, |h| {
        let mut n = 0;
        while !inp.done() && n < 256 {
            h.step(&mut inp);
            n += 1;
        }
        h.read_all();
    });
}

/// The GUID of `M`, computed once per model (it hashes the whole variable
/// table, which cost the instantiate target a good part of its time when
/// computed for every input). Kept in a static, so that LeakSanitizer sees
/// it as reachable.
pub(crate) fn guid_of<M: Model>() -> String {
    static GUIDS: std::sync::Mutex<Vec<(std::any::TypeId, String)>> =
        std::sync::Mutex::new(Vec::new());
    let id = std::any::TypeId::of::<M>();
    let mut g = GUIDS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, s)) = g.iter().find(|(t, _)| *t == id) {
        return s.clone();
    }
    let s = fmi_layer::guid(M::info());
    g.push((id, s.clone()));
    s
}

/// Target 3: fmi2Instantiate with the bytes as instance name, GUID and
/// resourceLocation (each of any bytes and length, or NULL), fmuType,
/// visible and loggingOn of any value, and the callbacks with or without a
/// logger. The oracle: an instance exactly when the name is not empty, the
/// type is one the FMU offers and the GUID is its own, and the logger is
/// there; that instance initializes and steps (or enters event mode).
pub fn instantiate<M: Model>(fns: &Fns, data: &[u8]) {
    let mut inp = In::new(data);
    let flags = inp.u8();
    let guid = guid_of::<M>();
    let name = inp.c_string(None);
    let g = inp.c_string(Some(&guid));
    let res = inp.c_string(Some("file:///tmp/resources"));
    let fmu_type = match flags % 4 {
        0 => 0,
        1 | 2 => 1,
        _ => inp.int(),
    };
    let logger = flags & 0x10 == 0;
    let (visible, logging_on) = (inp.int(), inp.int());

    let messages: Box<fmi_host::Messages> = Box::default();
    let mut cb = fmi_host::callbacks(&messages);
    if !logger {
        cb.logger = None;
    }
    let cb_ptr: *const fmi2CallbackFunctions = if flags & 0x20 != 0 && flags & 0x40 != 0 {
        ptr::null()
    } else {
        &cb
    };
    let p = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
    // SAFETY: strings NUL-terminated or NULL, callbacks valid or NULL.
    let c = unsafe {
        (fns.fmi2Instantiate)(
            p(&name),
            fmu_type,
            p(&g),
            p(&res),
            cb_ptr,
            visible,
            logging_on,
        )
    };
    let type_ok = fmu_type == 1 || (fmu_type == 0 && M::MODEL_EXCHANGE);
    let name_ok = name.as_ref().is_some_and(|n| !n.as_bytes().is_empty());
    let guid_ok = g.as_ref().is_some_and(|x| x.as_bytes() == guid.as_bytes());
    let want = type_ok && name_ok && guid_ok && logger && !cb_ptr.is_null();
    assert_eq!(
        !c.is_null(),
        want,
        "fmi2Instantiate(name {name:?}, type {fmu_type}, GUID {g:?}, resources {res:?}, \
         logger {logger}, callbacks {}): {:?}",
        !cb_ptr.is_null(),
        messages.lock().map(|m| m.clone()).unwrap_or_default()
    );
    if !want && logger && !cb_ptr.is_null() {
        assert!(
            messages.lock().is_ok_and(|m| m
                .iter()
                .any(|(s, _, t)| *s == 3 && t.starts_with("fmi2Instantiate: "))),
            "fmi2Instantiate refused without saying why"
        );
    }
    if c.is_null() {
        return;
    }
    let f = fns;
    // SAFETY: a live instance, freed once at the end.
    unsafe {
        assert_eq!((f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!((f.fmi2EnterInitializationMode)(c), 0);
        assert!((f.fmi2ExitInitializationMode)(c) <= 1);
        if fmu_type == 1 {
            assert!((f.fmi2DoStep)(c, 0.0, 1e-3, 1) <= 1);
        } else {
            let mut e = std::mem::zeroed::<fmi2EventInfo>();
            assert!((f.fmi2NewDiscreteStates)(c, &mut e) <= 1);
        }
        (f.fmi2FreeInstance)(c);
    }
}
