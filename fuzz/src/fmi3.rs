//! The FMI 3.0 harness: the same kinds of target as the FMI 2.0 one
//! (the crate root), over the fmi3* functions ([`fmi_host::fmi3::Fns3`],
//! from `fmi_host::in_process_fns3!`):
//!
//! - [`calls3`]: the bytes are a program of FMI 3.0 calls (Co-Simulation,
//!   or Model Exchange where the FMU has it), any of the functions that
//!   take an instance, with arbitrary value references (the time's
//!   included), nValueReferences and nValues, values of every type, NULL
//!   arrays and output pointers, times, step sizes, seeds and FMU states;
//! - [`instantiate3`]: the bytes are the arguments of
//!   fmi3InstantiateCoSimulation, -ModelExchange or -ScheduledExecution.
//!
//! Every call goes through [`Harness3::check`], the oracle: no fmi3Fatal
//! (and no panic: the panic hook of libfuzzer-sys aborts first), no
//! fmi3Discard; a call the shadow of FMI 3.0's state machine
//! (`fmi_host::shadow3`) forbids is refused with fmi3Error and "not allowed
//! in state <the shadow's state>" (or the other interface's message); an
//! option the FMU declines (`shadow3::declined`) is refused with its
//! reason; every fmi3Error logs its reason and moves the shadow to
//! Terminated (FMI 3.0 section 2.3.1, as the layer does); every Float64
//! returned with fmi3OK is finite and every fmi3Boolean 0 or 1. The shadow
//! follows the FMU through the FMU states it saves, serializes, reads back
//! (corrupted, or re-checksummed after a change) and restores.
#![allow(clippy::too_many_arguments)]

use crate::{In, STEPS, finite, guid_of, log_of, logged, reason_logged, state_bytes};
use fmi_host::fmi3::{Fns3, Inst, Instance3, Library3, State, log_message};
use fmi_host::shadow3::{ALL_F3, F3, If3, Rule, S3, T3, declined, type_of};
use fmi_layer::Model;
use fmi_layer::export::{FNV_OFFSET, deserialize, fnv1a, time_tolerance};
use fmi_layer::fmi3::TIME_VR;
use libc::{c_char, c_int, c_void, size_t};
use std::ffi::{CStr, CString};
use std::ptr;

/// Whether to print every call, its status and its messages (the
/// environment variable FUZZ_TRACE set): to read what an input does.
fn trace() -> bool {
    static T: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *T.get_or_init(|| std::env::var_os("FUZZ_TRACE").is_some())
}

type Getter<T> = unsafe extern "C" fn(Inst, *const u32, size_t, *mut T, size_t) -> c_int;
type Setter<T> = unsafe extern "C" fn(Inst, *const u32, size_t, *const T, size_t) -> c_int;
type Vector = unsafe extern "C" fn(Inst, *mut f64, size_t) -> c_int;
type Derivative = unsafe extern "C" fn(
    Inst,
    *const u32,
    size_t,
    *const u32,
    size_t,
    *const f64,
    size_t,
    *mut f64,
    size_t,
) -> c_int;

/// The shape of an array call: nValues (mostly the number of references),
/// and whether the reference or the value array is NULL.
#[derive(Debug, Clone, Copy)]
struct Shape {
    n: usize,
    vr_null: bool,
    val_null: bool,
}

impl Shape {
    fn read(inp: &mut In, n_vrs: usize) -> Shape {
        let b = inp.u8();
        let n = match b >> 4 {
            0..=11 => n_vrs,
            12 => n_vrs + 1,
            13 => n_vrs.saturating_sub(1),
            14 => inp.count(),
            _ => n_vrs * 2,
        };
        Shape {
            n,
            vr_null: b & 15 == 14,
            val_null: b & 15 == 15,
        }
    }
    fn any_null(self) -> bool {
        self.vr_null || self.val_null
    }
    /// The reference array as passed: `vrs`, or NULL.
    fn refs(self, vrs: &[u32]) -> *const u32 {
        if self.vr_null {
            ptr::null()
        } else {
            vrs.as_ptr()
        }
    }
    /// The value array as passed: `xs`, or NULL.
    fn values<T>(self, xs: *mut T) -> *mut T {
        if self.val_null { ptr::null_mut() } else { xs }
    }
    /// After a call succeeded: no NULL array of references was read.
    fn succeeded(self, f: F3, vrs: &[u32]) {
        assert!(
            !self.any_null() || vrs.is_empty(),
            "{} succeeded with a NULL array",
            f.c_name()
        );
    }
}

/// An fmi3Boolean argument: mostly 0 or 1, sometimes any byte.
fn flag(inp: &mut In) -> u8 {
    let b = inp.u8();
    if b < 0xc0 { b & 1 } else { b }
}

/// An Int64 (enumeration) value: mostly small, sometimes any.
fn int64(inp: &mut In) -> i64 {
    match inp.u8() {
        t @ 0..=199 => (t % 8) as i64 - 1,
        200..=249 => inp.u32() as i32 as i64,
        _ => (inp.u32() as i64) << 32 | inp.u32() as i64,
    }
}

/// The shadow state of a machine state as the layer's reader decodes it
/// from a serialized state (`Debug` name), for an instance of `iface`.
fn s3_named(iface: If3, name: &str) -> Option<S3> {
    Some(match (iface, name) {
        (_, "Instantiated") => S3::Instantiated,
        (_, "InitializationMode") => S3::InitializationMode,
        (_, "Terminated") => S3::Terminated,
        (If3::CoSimulation, "StepComplete") => S3::StepMode,
        (If3::ModelExchange, "EventMode") => S3::EventMode,
        (If3::ModelExchange, "ContinuousTimeMode") => S3::ContinuousTimeMode,
        _ => return None,
    })
}

/// Puts a correct checksum on a serialized state (after a change of its
/// body), so that the change reaches the readers behind the header.
fn fix_checksum(b: &mut [u8]) {
    if b.len() >= 20 {
        let sum = fnv1a(FNV_OFFSET, &b[20..]);
        b[12..20].copy_from_slice(&sum.to_le_bytes());
    }
}

/// One live FMU state: its handle, and the shadow state and time it holds.
struct Saved {
    p: State,
    s: S3,
    t: f64,
}

/// An FMI 3.0 instance under test and its shadow.
pub struct Harness3<M: Model> {
    inst: Instance3,
    iface: If3,
    token: String,
    s: S3,
    /// The FMU's current time, where the next "tame" step starts.
    t: f64,
    saved: Vec<Saved>,
    blobs: Vec<(Vec<u8>, S3, f64)>,
    /// The continuous states last read (Model Exchange).
    x: Vec<f64>,
    by_type: [Vec<u32>; 4],
    steps: Vec<u32>,
    categories: Vec<&'static str>,
    _m: std::marker::PhantomData<M>,
}

impl<M: Model> Harness3<M> {
    /// An instance of this FMU (Model Exchange if `me`); `None` if it
    /// offers no Model Exchange.
    pub fn new(fns: &Fns3, me: bool) -> Option<Self> {
        let lib = Library3::in_process(*fns, "in-process");
        let token = guid_of::<M>();
        let inst = if me {
            Instance3::model_exchange(&lib, "fuzz3", &token, false)
        } else {
            Instance3::co_simulation(&lib, "fuzz3", &token, false)
        };
        let inst = match inst {
            Ok(i) => i,
            Err(e) => {
                assert!(me && !M::MODEL_EXCHANGE, "{e}");
                return None;
            }
        };
        let typed = |ty: T3| {
            M::info()
                .indexed()
                .filter(|(_, v)| type_of(&v.kind) == ty)
                .map(|(vr, _)| vr)
                .collect()
        };
        Some(Harness3 {
            inst,
            iface: if me {
                If3::ModelExchange
            } else {
                If3::CoSimulation
            },
            token,
            s: S3::Instantiated,
            t: 0.0,
            saved: Vec::new(),
            blobs: Vec::new(),
            x: Vec::new(),
            by_type: [T3::Float64, T3::Int32, T3::Int64, T3::Boolean].map(typed),
            steps: crate::step_params::<M>(),
            categories: M::info().all_log_categories().map(|c| c.0).collect(),
            _m: std::marker::PhantomData,
        })
    }

    /// Frees the live FMU states (before a reset, and on drop).
    fn free_all(&mut self) {
        for sv in std::mem::take(&mut self.saved) {
            let mut p = sv.p;
            // SAFETY: a live instance and one of its live states.
            let st = unsafe { (self.f().fmi3FreeFMUState)(self.c(), &mut p) };
            if !std::thread::panicking() {
                assert!(st <= 1, "fmi3FreeFMUState of a live state: {st}");
            }
        }
    }

    /// Brings a reused instance back to a fresh one's state (see the FMI
    /// 2.0 harness's `renew`): states freed, fmi3Reset, logging off.
    fn renew(&mut self) {
        self.free_all();
        self.blobs.clear();
        self.x.clear();
        // SAFETY: a live instance.
        let st = unsafe { (self.f().fmi3Reset)(self.c()) };
        assert!(st <= 1, "fmi3Reset: {st}");
        // SAFETY: a live instance; no categories.
        let st = unsafe { (self.f().fmi3SetDebugLogging)(self.c(), 0, 0, ptr::null()) };
        assert!(st <= 1, "fmi3SetDebugLogging: {st}");
        self.s = S3::Instantiated;
        self.t = 0.0;
    }

    fn f(&self) -> Fns3 {
        self.inst.lib.fns
    }
    fn c(&self) -> Inst {
        self.inst.c
    }

    /// Runs one call through the oracle; `Some(status)` if it succeeded
    /// (fmi3OK or fmi3Warning), after which the caller applies its effect.
    fn check(&mut self, f: F3, call: impl FnOnce(&Self) -> c_int) -> Option<c_int> {
        let rule = f.rule(self.iface, self.s);
        if let Ok(mut m) = self.inst.messages.lock() {
            m.clear();
        }
        let status = call(self);
        let name = f.c_name();
        let m = &*self.inst.messages;
        let s = self.s;
        if trace() {
            eprintln!("{name} in {s:?}: {status} {:?}", log_of(m));
        }
        assert!(
            matches!(status, 0 | 1 | 3),
            "{name} in {s:?} returned {status} (fmi3Discard, fmi3Fatal or no status): {:?}",
            log_of(m)
        );
        let refused = match rule {
            Rule::Forbidden => {
                let want = if f.only().is_some_and(|i| i != self.iface) {
                    "this instance was instantiated as".to_string()
                } else {
                    format!("not allowed in state {s:?}")
                };
                assert_eq!(
                    status,
                    3,
                    "{name} in {s:?}: expected {want}: {:?}",
                    log_of(m)
                );
                assert!(
                    logged(m, |st, _, text| st == 3
                        && text.starts_with(&format!("{name}: "))
                        && text.contains(&want)),
                    "{name}: expected the message {want:?}, got {:?}",
                    log_of(m)
                );
                true
            }
            _ if status == 3 => {
                assert!(
                    reason_logged(m, &name),
                    "{name} in {s:?} returned fmi3Error without its reason: {:?}",
                    log_of(m)
                );
                if let Some(why) = declined(f, self.iface) {
                    assert!(
                        logged(m, |_, _, text| why.iter().any(|w| text.contains(w))),
                        "{name}: declined without saying {why:?}: {:?}",
                        log_of(m)
                    );
                }
                true
            }
            _ => {
                assert!(
                    declined(f, self.iface).is_none(),
                    "{name} in {s:?} succeeded, but this FMU does not offer it: {:?}",
                    log_of(m)
                );
                false
            }
        };
        if refused {
            self.s = S3::Terminated;
            None
        } else {
            Some(status)
        }
    }

    fn vr(&self, inp: &mut In, ty: T3) -> u32 {
        let b = inp.u8();
        let n = M::info().variables.len() as u32;
        match b {
            0..=0x9f => {
                let own = &self.by_type[ty as usize];
                if own.is_empty() {
                    b as u32 % n
                } else {
                    own[b as usize % own.len()]
                }
            }
            0xa0..=0xdf => b as u32 % (n + 2),
            0xe0..=0xef => TIME_VR,
            _ => inp.u32(),
        }
    }

    fn vrs(&self, inp: &mut In, ty: T3) -> Vec<u32> {
        let n = inp.count();
        (0..n).map(|_| self.vr(inp, ty)).collect()
    }

    // ------------------------------------------------- the calls themselves

    fn simple(&mut self, f: F3) {
        let fns = self.f();
        let fun = match f {
            F3::ExitInitializationMode => fns.fmi3ExitInitializationMode,
            F3::EnterEventMode => fns.fmi3EnterEventMode,
            F3::Terminate => fns.fmi3Terminate,
            F3::Reset => fns.fmi3Reset,
            F3::EnterConfigurationMode => fns.fmi3EnterConfigurationMode,
            F3::ExitConfigurationMode => fns.fmi3ExitConfigurationMode,
            F3::EvaluateDiscreteStates => fns.fmi3EvaluateDiscreteStates,
            F3::EnterContinuousTimeMode => fns.fmi3EnterContinuousTimeMode,
            F3::EnterStepMode => fns.fmi3EnterStepMode,
            _ => unreachable!("{f:?} takes arguments"),
        };
        // SAFETY: a live instance.
        if self.check(f, |h| unsafe { fun(h.c()) }).is_some() {
            self.s = f.after(self.iface, self.s);
            if f == F3::Reset {
                self.t = 0.0;
            }
        }
    }

    pub fn enter_init(&mut self, td: u8, tol: f64, start: f64, sd: u8, stop: f64) {
        let ok = self.check(F3::EnterInitializationMode, |h| {
            // SAFETY: a live instance.
            unsafe { (h.f().fmi3EnterInitializationMode)(h.c(), td, tol, start, sd, stop) }
        });
        if ok.is_some() {
            self.s = S3::InitializationMode;
            self.t = start;
        }
    }

    /// fmi3Get<T> of `vrs` with the shape's nValues and NULLs; the status
    /// and the values if it succeeded.
    fn get<T: Copy>(
        &mut self,
        f: F3,
        fun: Getter<T>,
        vrs: &[u32],
        sh: Shape,
        z: T,
    ) -> Option<(c_int, Vec<T>)> {
        let mut out = vec![z; sh.n];
        let (vp, op) = (sh.refs(vrs), sh.values(out.as_mut_ptr()));
        // SAFETY: arrays of the stated lengths, or NULL.
        let st = self.check(f, |h| unsafe { fun(h.c(), vp, vrs.len(), op, sh.n) })?;
        sh.succeeded(f, vrs);
        Some((st, out))
    }

    /// fmi3Set<T>; whether it succeeded.
    fn set<T>(&mut self, f: F3, fun: Setter<T>, vrs: &[u32], vals: &[T], sh: Shape) -> bool {
        let (vp, xp) = (sh.refs(vrs), sh.values(vals.as_ptr() as *mut T));
        // SAFETY: arrays of the stated lengths, or NULL; the values are only read.
        let ok = self.check(f, |h| unsafe { fun(h.c(), vp, vrs.len(), xp, vals.len()) });
        if ok.is_some() {
            sh.succeeded(f, vrs);
        }
        ok.is_some()
    }

    fn get_f64(&mut self, vrs: &[u32], sh: Shape) -> Option<Vec<f64>> {
        let (st, out) = self.get(F3::GetFloat64, self.f().fmi3GetFloat64, vrs, sh, f64::NAN)?;
        finite("fmi3GetFloat64", st, &out);
        Some(out)
    }

    fn get_bools(&mut self, vrs: &[u32], sh: Shape) {
        if let Some((_, out)) = self.get(F3::GetBoolean, self.f().fmi3GetBoolean, vrs, sh, 9) {
            assert!(out.iter().all(|&b| b <= 1), "fmi3GetBoolean gave {out:?}");
        }
    }

    fn get_strings(&mut self, vrs: &[u32], sh: Shape) {
        let out = self.get(F3::GetString, self.f().fmi3GetString, vrs, sh, ptr::null());
        for p in out.map(|x| x.1).unwrap_or_default() {
            assert!(!p.is_null(), "fmi3GetString succeeded with a NULL string");
            // SAFETY: the FMU returned a NUL-terminated string.
            let _ = unsafe { CStr::from_ptr(p) }.to_bytes().len();
        }
    }

    fn binary(&mut self, set: bool, vrs: &[u32], sh: Shape, data: &[Vec<u8>]) {
        let mut sizes: Vec<size_t> = data.iter().map(|d| d.len()).collect();
        let mut ptrs: Vec<*const u8> = data.iter().map(|d| d.as_ptr()).collect();
        let n = sizes.len();
        let (vp, sp, pp) = (
            sh.refs(vrs),
            sh.values(sizes.as_mut_ptr()),
            sh.values(ptrs.as_mut_ptr()),
        );
        let f = if set { F3::SetBinary } else { F3::GetBinary };
        let ok = self.check(f, |h| {
            // SAFETY: arrays of the stated lengths, or NULL.
            unsafe {
                if set {
                    (h.f().fmi3SetBinary)(h.c(), vp, vrs.len(), sp, pp as *const *const u8, n)
                } else {
                    (h.f().fmi3GetBinary)(h.c(), vp, vrs.len(), sp, pp, n)
                }
            }
        });
        if ok.is_some() {
            assert!(vrs.is_empty(), "{}: no variable is Binary", f.c_name());
        }
    }

    fn clock(&mut self, set: bool, vrs: &[u32], null: bool) {
        let mut vals = vec![0u8; vrs.len()];
        let p = if null {
            ptr::null_mut()
        } else {
            vals.as_mut_ptr()
        };
        let f = if set { F3::SetClock } else { F3::GetClock };
        let ok = self.check(f, |h| {
            // SAFETY: arrays of the stated length, or NULL.
            unsafe {
                if set {
                    (h.f().fmi3SetClock)(h.c(), vrs.as_ptr(), vrs.len(), p)
                } else {
                    (h.f().fmi3GetClock)(h.c(), vrs.as_ptr(), vrs.len(), p)
                }
            }
        });
        if ok.is_some() {
            assert!(vrs.is_empty(), "{}: no variable is a clock", f.c_name());
        }
    }

    fn intervals(&mut self, set: bool, vrs: &[u32], null: bool) {
        let mut x = vec![0.0; vrs.len()];
        let mut q = vec![0 as c_int; vrs.len()];
        let (xp, qp) = if null {
            (ptr::null_mut(), ptr::null_mut())
        } else {
            (x.as_mut_ptr(), q.as_mut_ptr())
        };
        let f = if set {
            F3::SetIntervalDecimal
        } else {
            F3::GetIntervalDecimal
        };
        self.check(f, |h| {
            // SAFETY: arrays of the stated length, or NULL.
            unsafe {
                if set {
                    (h.f().fmi3SetIntervalDecimal)(h.c(), vrs.as_ptr(), vrs.len(), xp)
                } else {
                    (h.f().fmi3GetIntervalDecimal)(h.c(), vrs.as_ptr(), vrs.len(), xp, qp)
                }
            }
        });
    }

    pub fn get_state(&mut self, slot: Option<usize>, null: bool) {
        let mut p = slot.map_or(ptr::null_mut(), |i| self.saved[i].p);
        let pp: *mut State = if null { ptr::null_mut() } else { &mut p };
        // SAFETY: a live instance; a valid out pointer or NULL.
        let ok = self.check(F3::GetFMUState, |h| unsafe {
            (h.f().fmi3GetFMUState)(h.c(), pp)
        });
        if ok.is_some() {
            assert!(
                !null && !p.is_null(),
                "fmi3GetFMUState succeeded without a state"
            );
            let (s, t) = (self.s, self.t);
            match slot {
                Some(i) => {
                    assert_eq!(p, self.saved[i].p, "fmi3GetFMUState moved a state");
                    (self.saved[i].s, self.saved[i].t) = (s, t);
                }
                None => self.saved.push(Saved { p, s, t }),
            }
        }
    }

    pub fn set_state(&mut self, slot: Option<usize>) {
        let p = slot.map_or(ptr::null_mut(), |i| self.saved[i].p);
        // SAFETY: a live instance; NULL or one of its live states.
        let ok = self.check(F3::SetFMUState, |h| unsafe {
            (h.f().fmi3SetFMUState)(h.c(), p)
        });
        if ok.is_some() {
            let i = slot.expect("fmi3SetFMUState accepted NULL");
            (self.s, self.t) = (self.saved[i].s, self.saved[i].t);
        }
    }

    fn free_state(&mut self, slot: Option<usize>) {
        let mut p = slot.map_or(ptr::null_mut(), |i| self.saved[i].p);
        // SAFETY: a live instance and a pointer to NULL or one of its states.
        let ok = self.check(F3::FreeFMUState, |h| unsafe {
            (h.f().fmi3FreeFMUState)(h.c(), &mut p)
        });
        if ok.is_some() {
            assert!(p.is_null(), "fmi3FreeFMUState left the pointer set");
            if let Some(i) = slot {
                self.saved.remove(i);
            }
        }
    }

    fn serialize(&mut self, slot: Option<usize>, short: bool) {
        let p = slot.map_or(ptr::null_mut(), |i| self.saved[i].p);
        let mut n: size_t = 0;
        let ok = self.check(F3::SerializedFMUStateSize, |h| {
            // SAFETY: a live instance, NULL or one of its states, a valid out pointer.
            unsafe { (h.f().fmi3SerializedFMUStateSize)(h.c(), p, &mut n) }
        });
        if ok.is_none() {
            return;
        }
        let i = slot.expect("fmi3SerializedFMUStateSize accepted NULL");
        let size = if short { n.saturating_sub(1) } else { n };
        let mut buf = vec![0u8; size];
        let ok = self.check(F3::SerializeFMUState, |h| {
            // SAFETY: a live instance and a buffer of `size` bytes.
            unsafe { (h.f().fmi3SerializeFMUState)(h.c(), p, buf.as_mut_ptr(), size) }
        });
        if ok.is_some() {
            assert!(
                !short,
                "fmi3SerializeFMUState wrote into a buffer too small"
            );
            if self.blobs.len() < 8 {
                self.blobs.push((buf, self.saved[i].s, self.saved[i].t));
            }
        }
    }

    /// fmi3DeserializeFMUState; on success the new state's slot.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Option<usize> {
        let mut p: State = ptr::null_mut();
        let ok = self.check(F3::DeserializeFMUState, |h| {
            // SAFETY: a live instance, a buffer of the stated length, a valid out pointer.
            unsafe { (h.f().fmi3DeserializeFMUState)(h.c(), bytes.as_ptr(), bytes.len(), &mut p) }
        });
        ok?;
        assert!(!p.is_null(), "fmi3DeserializeFMUState succeeded with NULL");
        let snap = deserialize::<M>(&self.token, bytes)
            .unwrap_or_else(|e| panic!("the FMU accepted a state its reader refuses: {e}"));
        let name = format!("{:?}", snap.sim.state);
        let s = s3_named(self.iface, &name).unwrap_or_else(|| {
            panic!(
                "an FMI 3.0 {:?} instance accepted a state saved in {name}",
                self.iface
            )
        });
        self.saved.push(Saved {
            p,
            s,
            t: snap.sim.time,
        });
        Some(self.saved.len() - 1)
    }

    /// A serialized state from the program: one this instance wrote (as
    /// it is, with a byte changed, re-checksummed after a change of a byte
    /// or of the machine state, or truncated), or the program's own bytes
    /// (see [`state_bytes`]).
    fn state_from(&self, inp: &mut In) -> Vec<u8> {
        let b = inp.u8();
        if b >= 0x80 || self.blobs.is_empty() {
            let n = inp.u8() as usize * 4;
            return state_bytes::<M>(&self.token, b, inp.take(n));
        }
        let mut x = self.blobs[b as usize % self.blobs.len()].0.clone();
        match inp.u8() {
            0..=95 => {}
            m @ 96..=223 => {
                let at = inp.u32() as usize % x.len().max(1);
                if let Some(v) = x.get_mut(at) {
                    *v ^= inp.u8() | 1;
                }
                if m >= 160 {
                    fix_checksum(&mut x);
                }
            }
            224..=239 => {
                // The machine state's code, after the header and the GUID.
                let at = 20 + 8 + self.token.len();
                if let Some(v) = x.get_mut(at..at + 4) {
                    v.copy_from_slice(&(inp.u8() as u32 % 12).to_le_bytes());
                }
                fix_checksum(&mut x);
            }
            _ => {
                let n = inp.u32() as usize % (x.len() + 1);
                x.truncate(n);
            }
        }
        x
    }

    /// Directional (`adj` false) or adjoint derivative.
    fn derivative(
        &mut self,
        adj: bool,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        n_out: usize,
    ) {
        let mut out = vec![f64::NAN; n_out];
        let (f, fun): (F3, Derivative) = if adj {
            (F3::GetAdjointDerivative, self.f().fmi3GetAdjointDerivative)
        } else {
            (
                F3::GetDirectionalDerivative,
                self.f().fmi3GetDirectionalDerivative,
            )
        };
        let op = out.as_mut_ptr();
        let st = self.check(f, |h| {
            // SAFETY: arrays of the stated lengths.
            unsafe {
                fun(
                    h.c(),
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns.as_ptr(),
                    knowns.len(),
                    seed.as_ptr(),
                    seed.len(),
                    op,
                    n_out,
                )
            }
        });
        if let Some(st) = st {
            finite(&f.c_name(), st, &out);
        }
    }

    /// The step, unless it is [`crate::too_long`] for the FMU's step
    /// parameters. On success the time moves to lastSuccessfulTime.
    pub fn do_step(&mut self, t: f64, h: f64, no_prior: u8, null: bool) {
        if self.s == S3::StepMode && h.is_finite() && h > 0.0 && !self.steps.is_empty() {
            let vrs = self.steps.clone();
            let sh = Shape {
                n: vrs.len(),
                vr_null: false,
                val_null: false,
            };
            if let Some(out) = self.get_f64(&vrs, sh) {
                let least = out.iter().fold(f64::INFINITY, |a, &b| a.min(b));
                if crate::too_long(h, least) {
                    return;
                }
            }
        }
        let mut o = [9u8; 3];
        let mut last = f64::NAN;
        let [a, b, c] = &mut o;
        let ep: *mut u8 = if null { ptr::null_mut() } else { a };
        let ok = self.check(F3::DoStep, |x| {
            // SAFETY: a live instance; valid out pointers (one maybe NULL).
            unsafe { (x.f().fmi3DoStep)(x.c(), t, h, no_prior, ep, b, c, &mut last) }
        });
        if ok.is_some() {
            assert!(!null, "fmi3DoStep succeeded with a NULL output");
            assert_eq!(
                o,
                [0, 0, 0],
                "fmi3DoStep: no event, termination or early return"
            );
            assert!(
                (last - (t + h)).abs() <= step_end_slack(t, h),
                "fmi3DoStep({t}, {h}): lastSuccessfulTime {last}"
            );
            self.t = last;
        }
    }

    pub fn set_time(&mut self, t: f64) {
        // SAFETY: a live instance.
        let ok = self.check(F3::SetTime, |h| unsafe { (h.f().fmi3SetTime)(h.c(), t) });
        if ok.is_some() {
            self.t = t;
        }
    }

    fn me_vector(&mut self, f: F3, n: usize, null: bool) {
        let fns = self.f();
        let fun: Vector = match f {
            F3::GetContinuousStates => fns.fmi3GetContinuousStates,
            F3::GetContinuousStateDerivatives => fns.fmi3GetContinuousStateDerivatives,
            F3::GetNominalsOfContinuousStates => fns.fmi3GetNominalsOfContinuousStates,
            _ => fns.fmi3GetEventIndicators,
        };
        let mut out = vec![f64::NAN; n];
        let p = if null {
            ptr::null_mut()
        } else {
            out.as_mut_ptr()
        };
        // SAFETY: an array of `n` values, or NULL.
        if let Some(st) = self.check(f, |h| unsafe { fun(h.c(), p, n) }) {
            assert!(!null || n == 0, "{} succeeded with NULL", f.c_name());
            finite(&f.c_name(), st, &out);
            if f == F3::GetContinuousStates {
                self.x = out;
            }
        }
    }

    fn me_number(&mut self, f: F3, null: bool) {
        let mut n: size_t = usize::MAX;
        let p: *mut size_t = if null { ptr::null_mut() } else { &mut n };
        let fun = if f == F3::GetNumberOfEventIndicators {
            self.f().fmi3GetNumberOfEventIndicators
        } else {
            self.f().fmi3GetNumberOfContinuousStates
        };
        // SAFETY: a valid out pointer or NULL.
        if self.check(f, |h| unsafe { fun(h.c(), p) }).is_some() {
            let want = if f == F3::GetNumberOfEventIndicators {
                M::N_EVENT_INDICATORS
            } else {
                M::info().n_states()
            };
            assert!(!null && n == want, "{}: {n}, not {want}", f.c_name());
        }
    }

    fn set_states(&mut self, x: &[f64], null: bool) {
        let p = if null { ptr::null() } else { x.as_ptr() };
        self.check(F3::SetContinuousStates, |h| {
            // SAFETY: an array of `x.len()` values, or NULL.
            unsafe { (h.f().fmi3SetContinuousStates)(h.c(), p, x.len()) }
        });
    }

    fn update_discrete(&mut self, null: u8) {
        let mut b = [9u8; 5];
        let mut next = f64::NAN;
        let mut ps: Vec<*mut u8> = b.iter_mut().map(|x| x as *mut u8).collect();
        if null < 5 {
            ps[null as usize] = ptr::null_mut();
        }
        let np: *mut f64 = if null == 5 {
            ptr::null_mut()
        } else {
            &mut next
        };
        let ok = self.check(F3::UpdateDiscreteStates, |h| {
            // SAFETY: valid out pointers (one maybe NULL).
            unsafe {
                (h.f().fmi3UpdateDiscreteStates)(h.c(), ps[0], ps[1], ps[2], ps[3], ps[4], np)
            }
        });
        if ok.is_some() {
            assert!(
                null > 5,
                "fmi3UpdateDiscreteStates succeeded with a NULL output"
            );
            assert!(
                b.iter().all(|&x| x <= 1),
                "fmi3UpdateDiscreteStates gave {b:?}"
            );
            if b[4] == 1 {
                finite("fmi3UpdateDiscreteStates", 0, &[next]);
            }
        }
    }

    fn completed(&mut self, no_prior: u8, null: bool) {
        let (mut a, mut b) = (9u8, 9u8);
        let ap: *mut u8 = if null { ptr::null_mut() } else { &mut a };
        let ok = self.check(F3::CompletedIntegratorStep, |h| {
            // SAFETY: valid out pointers (one maybe NULL).
            unsafe { (h.f().fmi3CompletedIntegratorStep)(h.c(), no_prior, ap, &mut b) }
        });
        if ok.is_some() {
            assert!(
                !null && a <= 1 && b <= 1,
                "fmi3CompletedIntegratorStep gave {a}, {b}"
            );
        }
    }

    /// fmi3Get/Set of a type no variable has (zeros for the values): it
    /// may succeed only for no references.
    fn other_type(&mut self, f: F3, vrs: &[u32], sh: Shape) {
        let fns = self.f();
        macro_rules! get {
            ($fun:ident, $t:ty) => {
                self.get(f, fns.$fun, vrs, sh, <$t>::default()).is_some()
            };
        }
        macro_rules! set {
            ($fun:ident, $t:ty) => {
                self.set(f, fns.$fun, vrs, &vec![<$t>::default(); sh.n], sh)
            };
        }
        let ok = match f {
            F3::GetFloat32 => get!(fmi3GetFloat32, f32),
            F3::GetInt8 => get!(fmi3GetInt8, i8),
            F3::GetUInt8 => get!(fmi3GetUInt8, u8),
            F3::GetInt16 => get!(fmi3GetInt16, i16),
            F3::GetUInt16 => get!(fmi3GetUInt16, u16),
            F3::GetUInt32 => get!(fmi3GetUInt32, u32),
            F3::GetUInt64 => get!(fmi3GetUInt64, u64),
            F3::SetFloat32 => set!(fmi3SetFloat32, f32),
            F3::SetInt8 => set!(fmi3SetInt8, i8),
            F3::SetUInt8 => set!(fmi3SetUInt8, u8),
            F3::SetInt16 => set!(fmi3SetInt16, i16),
            F3::SetUInt16 => set!(fmi3SetUInt16, u16),
            F3::SetUInt32 => set!(fmi3SetUInt32, u32),
            _ => set!(fmi3SetUInt64, u64),
        };
        assert!(
            !ok || vrs.is_empty(),
            "{}: no variable has its type",
            f.c_name()
        );
    }

    fn debug_logging(&mut self, on: u8, cats: &[Option<CString>], null: bool) {
        let ps: Vec<*const c_char> = cats
            .iter()
            .map(|x| x.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
            .collect();
        let p = if null { ptr::null() } else { ps.as_ptr() };
        self.check(F3::SetDebugLogging, |h| {
            // SAFETY: `ps.len()` strings (NUL-terminated or NULL), or NULL.
            unsafe { (h.f().fmi3SetDebugLogging)(h.c(), on, ps.len(), p) }
        });
    }

    /// Every getter on every variable (and the time), and the interface's
    /// vectors.
    pub fn read_all(&mut self) {
        let [mut reals, ints, enums, bools] = self.by_type.clone();
        reals.push(TIME_VR);
        let full = |v: &[u32]| Shape {
            n: v.len(),
            vr_null: false,
            val_null: false,
        };
        self.get_f64(&reals, full(&reals));
        let f = self.f();
        self.get(F3::GetInt32, f.fmi3GetInt32, &ints, full(&ints), 0);
        self.get(F3::GetInt64, f.fmi3GetInt64, &enums, full(&enums), 0);
        self.get_bools(&bools, full(&bools));
        if self.iface == If3::ModelExchange {
            let nx = M::info().n_states();
            for f in [
                F3::GetContinuousStates,
                F3::GetContinuousStateDerivatives,
                F3::GetNominalsOfContinuousStates,
            ] {
                self.me_vector(f, nx, false);
            }
            self.me_vector(F3::GetEventIndicators, M::N_EVENT_INDICATORS, false);
            self.me_number(F3::GetNumberOfContinuousStates, false);
            self.me_number(F3::GetNumberOfEventIndicators, false);
        }
    }

    /// The call that moves the instance along its life cycle from the
    /// shadow state, with valid arguments.
    pub fn advance(&mut self, h: f64) {
        match self.s {
            S3::Instantiated => self.enter_init(0, 0.0, 0.0, 0, 0.0),
            S3::InitializationMode => self.simple(F3::ExitInitializationMode),
            S3::StepMode => self.do_step(self.t, h, 0, false),
            S3::EventMode => {
                self.update_discrete(6);
                self.simple(F3::EnterContinuousTimeMode);
            }
            S3::ContinuousTimeMode => {
                let nx = M::info().n_states();
                self.me_vector(F3::GetContinuousStates, nx, false);
                self.set_time(self.t + h);
                let x = self.x.clone();
                self.set_states(&x, false);
                self.completed(1, false);
            }
            S3::Terminated => self.simple(F3::Reset),
        }
    }

    /// A slot of the live states from a byte: `None` (NULL) for 0xff or
    /// when there is none.
    fn slot(&self, b: u8) -> Option<usize> {
        (!self.saved.is_empty() && b != 0xff).then(|| b as usize % self.saved.len())
    }

    /// An fmi3Get<T> or fmi3Set<T> from the program: references mostly of
    /// the type, the shape, and for a setter the values.
    fn access(&mut self, f: F3, inp: &mut In) {
        use F3::*;
        assert!(f.is_getter() || f.is_setter(), "{f:?}");
        let ty = match f {
            GetInt32 | SetInt32 => T3::Int32,
            GetInt64 | SetInt64 => T3::Int64,
            GetBoolean | SetBoolean => T3::Boolean,
            _ => T3::Float64,
        };
        let vrs = self.vrs(inp, ty);
        let sh = Shape::read(inp, vrs.len());
        let n = sh.n;
        let fns = self.f();
        match f {
            GetFloat64 => drop(self.get_f64(&vrs, sh)),
            GetInt32 => drop(self.get(f, fns.fmi3GetInt32, &vrs, sh, 0)),
            GetInt64 => drop(self.get(f, fns.fmi3GetInt64, &vrs, sh, 0)),
            GetBoolean => self.get_bools(&vrs, sh),
            GetString => self.get_strings(&vrs, sh),
            SetFloat64 => {
                let xs: Vec<f64> = (0..n).map(|_| inp.f64()).collect();
                self.set(f, fns.fmi3SetFloat64, &vrs, &xs, sh);
            }
            SetInt32 => {
                let xs: Vec<i32> = (0..n).map(|_| inp.int()).collect();
                self.set(f, fns.fmi3SetInt32, &vrs, &xs, sh);
            }
            SetInt64 => {
                let xs: Vec<i64> = (0..n).map(|_| int64(inp)).collect();
                self.set(f, fns.fmi3SetInt64, &vrs, &xs, sh);
            }
            SetBoolean => {
                let xs: Vec<u8> = (0..n).map(|_| flag(inp)).collect();
                self.set(f, fns.fmi3SetBoolean, &vrs, &xs, sh);
            }
            SetString => {
                let xs: Vec<Option<CString>> = (0..n)
                    .map(|_| (inp.u8() != 0xff).then(|| CString::new(inp.text()).ok())?)
                    .collect();
                let ps: Vec<*const c_char> = xs
                    .iter()
                    .map(|x| x.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
                    .collect();
                self.set(f, fns.fmi3SetString, &vrs, &ps, sh);
            }
            GetBinary | SetBinary => {
                let data: Vec<Vec<u8>> = (0..n).map(|_| inp.text()).collect();
                self.binary(f == SetBinary, &vrs, sh, &data);
            }
            // No variable has the other types: every reference is refused.
            _ => self.other_type(f, &vrs, sh),
        }
    }

    /// Decodes and performs one call of the program.
    pub fn step(&mut self, inp: &mut In) {
        let code = inp.u8() as usize % (ALL_F3.len() + 1);
        let Some(&f) = ALL_F3.get(code) else {
            let h = STEPS[inp.u8() as usize % STEPS.len()];
            self.advance(h);
            return;
        };
        use F3::*;
        match f {
            SetDebugLogging => {
                let on = flag(inp);
                let (cats, null) = inp.categories(&self.categories);
                self.debug_logging(on, &cats, null);
            }
            EnterInitializationMode => {
                let (td, tol, start) = (flag(inp), inp.f64(), inp.f64());
                let (sd, stop) = (flag(inp), inp.f64());
                self.enter_init(td, tol, start, sd, stop);
            }
            ExitInitializationMode
            | EnterEventMode
            | Terminate
            | Reset
            | EnterConfigurationMode
            | ExitConfigurationMode
            | EvaluateDiscreteStates
            | EnterContinuousTimeMode
            | EnterStepMode => self.simple(f),
            GetClock | SetClock => {
                let vrs = self.vrs(inp, T3::Boolean);
                let null = inp.u8() == 0xff;
                self.clock(f == SetClock, &vrs, null);
            }
            GetIntervalDecimal | SetIntervalDecimal => {
                let vrs = self.vrs(inp, T3::Float64);
                let null = inp.u8() == 0xff;
                self.intervals(f == SetIntervalDecimal, &vrs, null);
            }
            GetNumberOfVariableDependencies => {
                let vr = self.vr(inp, T3::Float64);
                let mut n: size_t = 0;
                let p: *mut size_t = if inp.u8() == 0xff {
                    ptr::null_mut()
                } else {
                    &mut n
                };
                self.check(f, |h| {
                    // SAFETY: a valid out pointer or NULL.
                    unsafe { (h.f().fmi3GetNumberOfVariableDependencies)(h.c(), vr, p) }
                });
            }
            ActivateModelPartition => {
                let (vr, t) = (self.vr(inp, T3::Float64), inp.f64());
                self.check(f, |h| {
                    // SAFETY: a live instance.
                    unsafe { (h.f().fmi3ActivateModelPartition)(h.c(), vr, t) }
                });
            }
            GetFMUState => {
                let b = inp.u8();
                let slot = if self.saved.len() < 8 && b % 2 == 0 {
                    None
                } else {
                    self.slot(b / 2)
                };
                self.get_state(slot, b == 0xfe);
            }
            SetFMUState => {
                let b = inp.u8();
                self.set_state(self.slot(b));
            }
            FreeFMUState => {
                let b = inp.u8();
                self.free_state(self.slot(b));
            }
            SerializedFMUStateSize | SerializeFMUState => {
                let b = inp.u8();
                self.serialize(self.slot(b), b >= 0xf0);
            }
            DeserializeFMUState => {
                let bytes = self.state_from(inp);
                self.deserialize(&bytes);
            }
            GetDirectionalDerivative | GetAdjointDerivative => {
                let adj = f == GetAdjointDerivative;
                let unknowns = self.vrs(inp, T3::Float64);
                let knowns = self.vrs(inp, T3::Float64);
                let (n_in, n_out) = if adj {
                    (unknowns.len(), knowns.len())
                } else {
                    (knowns.len(), unknowns.len())
                };
                let sh = Shape::read(inp, n_in);
                let seed: Vec<f64> = (0..sh.n).map(|_| inp.f64()).collect();
                let n_out = Shape::read(inp, n_out).n;
                self.derivative(adj, &unknowns, &knowns, &seed, n_out);
            }
            GetOutputDerivatives => {
                let vrs = self.vrs(inp, T3::Float64);
                let orders: Vec<i32> = vrs.iter().map(|_| inp.int()).collect();
                let sh = Shape::read(inp, vrs.len());
                let mut out = vec![0.0; sh.n];
                let op = out.as_mut_ptr();
                self.check(f, |h| {
                    // SAFETY: arrays of the stated lengths.
                    unsafe {
                        (h.f().fmi3GetOutputDerivatives)(
                            h.c(),
                            vrs.as_ptr(),
                            vrs.len(),
                            orders.as_ptr(),
                            op,
                            sh.n,
                        )
                    }
                });
            }
            DoStep => {
                let (b, t, h) = inp.step_from(self.t);
                let no_prior = flag(inp);
                self.do_step(t, h, no_prior, b & 0x3f == 0x3f);
            }
            SetTime => {
                let t = inp.time_after(self.t);
                self.set_time(t);
            }
            SetContinuousStates => {
                let (b, x) = inp.states_near(&self.x);
                self.set_states(&x, b == 0xff);
            }
            GetContinuousStates
            | GetContinuousStateDerivatives
            | GetNominalsOfContinuousStates
            | GetEventIndicators => {
                let b = inp.u8();
                let n = if b < 0xc0 {
                    if f == GetEventIndicators {
                        M::N_EVENT_INDICATORS
                    } else {
                        M::info().n_states()
                    }
                } else {
                    inp.count()
                };
                self.me_vector(f, n, b == 0xff);
            }
            GetNumberOfEventIndicators | GetNumberOfContinuousStates => {
                let null = inp.u8() == 0xff;
                self.me_number(f, null);
            }
            UpdateDiscreteStates => {
                let b = inp.u8();
                self.update_discrete(if b >= 0xf0 { b & 7 } else { 6 });
            }
            CompletedIntegratorStep => {
                let no_prior = flag(inp);
                let null = inp.u8() == 0xff;
                self.completed(no_prior, null);
            }
            // The getters and setters of the variable types.
            _ => self.access(f, inp),
        }
    }
}

impl<M: Model> Drop for Harness3<M> {
    fn drop(&mut self) {
        self.free_all();
    }
}

/// Target: an FMI 3.0 call program. The first byte picks the interface
/// (Model Exchange if the FMU has it and the byte is odd); every call
/// after it is decoded by [`Harness3::step`]. At most 256 calls, then
/// every variable is read.
pub fn calls3<M: Model>(fns: &Fns3, data: &[u8]) {
    let mut inp = In::new(data);
    let me = inp.u8() % 2 == 1 && M::MODEL_EXCHANGE;
    crate::with_kept(
        me,
        || Harness3::<M>::new(fns, me),
        Harness3::renew,
        |h| {
            let mut n = 0;
            while !inp.done() && n < 256 {
                h.step(&mut inp);
                n += 1;
            }
            h.read_all();
        },
    );
}

/// Which fmi3Instantiate* an input calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Via {
    CoSimulation,
    ModelExchange,
    ScheduledExecution,
}

/// Target: fmi3InstantiateCoSimulation, -ModelExchange or
/// -ScheduledExecution with the bytes as instance name, instantiationToken
/// and resourcePath (each of any bytes and length, or NULL), visible,
/// loggingOn, eventModeUsed and earlyReturnAllowed of any byte,
/// requiredIntermediateVariables of any count (or NULL), with or without a
/// logger. The oracle: an instance exactly when the name is not blank, the
/// token is the FMU's own, and the interface and its options are ones the
/// FMU offers (no Scheduled Execution, no Event Mode in Co-Simulation, no
/// intermediate update); otherwise NULL, with a message if there is a
/// logger. An instance initializes, steps (or updates its discrete
/// states), refuses an unknown reference, and is freed (the leak check
/// sees the rest).
pub fn instantiate3<M: Model>(fns: &Fns3, data: &[u8]) {
    let mut inp = In::new(data);
    let flags = inp.u8();
    let token = guid_of::<M>();
    let name = inp.c_string(None);
    let tok = inp.c_string(Some(&token));
    let res = inp.c_string(Some("/tmp/resources/"));
    let via = match flags & 7 {
        0..=3 => Via::CoSimulation,
        4..=6 => Via::ModelExchange,
        _ => Via::ScheduledExecution,
    };
    let logger = flags & 0x10 == 0;
    let (visible, logging_on) = (flag(&mut inp), flag(&mut inp));
    let (event_mode, early) = (flag(&mut inp), flag(&mut inp));
    let n_required = match inp.u8() {
        0..=0xbf => 0,
        _ => inp.count(),
    };
    let required: Vec<u32> = (0..n_required).map(|_| inp.u32()).collect();
    let req_p = if flags & 0x20 != 0 {
        ptr::null()
    } else {
        required.as_ptr()
    };

    let messages: Box<fmi_host::Messages> = Box::default();
    let env = &*messages as *const fmi_host::Messages as *mut c_void;
    let log = logger.then_some(log_message as fmi_host::fmi3::LogMessage);
    let p = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
    // SAFETY: strings NUL-terminated or NULL, arrays of the stated length
    // or NULL, the logger's environment outlives the instance.
    let c = unsafe {
        match via {
            Via::CoSimulation => (fns.fmi3InstantiateCoSimulation)(
                p(&name),
                p(&tok),
                p(&res),
                visible,
                logging_on,
                event_mode,
                early,
                req_p,
                n_required,
                env,
                log,
                ptr::null(),
            ),
            Via::ModelExchange => (fns.fmi3InstantiateModelExchange)(
                p(&name),
                p(&tok),
                p(&res),
                visible,
                logging_on,
                env,
                log,
            ),
            Via::ScheduledExecution => (fns.fmi3InstantiateScheduledExecution)(
                p(&name),
                p(&tok),
                p(&res),
                visible,
                logging_on,
                env,
                log,
                ptr::null(),
                ptr::null(),
                ptr::null(),
            ),
        }
    };
    let name_ok = name
        .as_ref()
        .is_some_and(|n| !String::from_utf8_lossy(n.as_bytes()).trim().is_empty());
    let tok_ok = tok
        .as_ref()
        .is_some_and(|t| t.as_bytes() == token.as_bytes());
    let offered = match via {
        Via::CoSimulation => event_mode == 0 && n_required == 0,
        Via::ModelExchange => M::MODEL_EXCHANGE,
        Via::ScheduledExecution => false,
    };
    let want = name_ok && tok_ok && offered;
    assert_eq!(
        !c.is_null(),
        want,
        "fmi3Instantiate{via:?}(name {name:?}, token {tok:?}, resources {res:?}, \
         eventModeUsed {event_mode}, {n_required} required, logger {logger}): {:?}",
        log_of(&messages)
    );
    if c.is_null() {
        if logger {
            assert!(
                logged(&messages, |s, _, t| s == 3
                    && t.starts_with("fmi3Instantiate")),
                "fmi3Instantiate{via:?} refused without saying why"
            );
        }
        return;
    }
    let f = fns;
    // SAFETY: a live instance, freed once at the end.
    unsafe {
        assert_eq!((f.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert!((f.fmi3ExitInitializationMode)(c) <= 1);
        if via == Via::CoSimulation {
            let (mut a, mut b, mut d, mut last) = (0, 0, 0, 0.0);
            let st = (f.fmi3DoStep)(c, 0.0, 1e-3, 1, &mut a, &mut b, &mut d, &mut last);
            assert!(st <= 1, "fmi3DoStep: {:?}", log_of(&messages));
        } else {
            let mut b = [0u8; 5];
            let mut next = 0.0;
            let [b0, b1, b2, b3, b4] = &mut b;
            let st = (f.fmi3UpdateDiscreteStates)(c, b0, b1, b2, b3, b4, &mut next);
            assert!(st <= 1, "fmi3UpdateDiscreteStates: {:?}", log_of(&messages));
        }
        let (vr, mut x) = (u32::MAX, 0.0);
        assert_eq!((f.fmi3GetFloat64)(c, &vr, 1, &mut x, 1), 3);
        if logger {
            assert!(reason_logged(&messages, "fmi3GetFloat64"));
        }
        (f.fmi3FreeInstance)(c);
    }
}

/// How far fmi3DoStep's lastSuccessfulTime may lie from `t + h`. The layer
/// accepts a communication point `t` within `time_tolerance` of its own
/// time and steps from its own time (its clock does not drift to the
/// master's), so the end differs from `t + h` by that offset, at most the
/// tolerance at its own time (which is within a factor 1 + 1e-9 of the
/// tolerance at `t`), and by the rounding of two sums.
fn step_end_slack(t: f64, h: f64) -> f64 {
    time_tolerance(t) * (1.0 + 1e-9) + 4.0 * f64::EPSILON * (t + h).abs().max(1.0)
}
