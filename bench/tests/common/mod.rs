//! Shared by the no-allocation tests: an allocation counter for the current
//! thread (the `#[global_allocator]` of each test binary, so it also sees
//! every allocation of the C ABI compiled into that binary) and a no-op
//! FMI logger.
#![allow(dead_code)]

use fmi_layer::types::{fmi2CallbackFunctions, fmi2String};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, c_int, c_void};

pub struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator; counting touches only a
// const-initialised thread-local Cell, which never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, new_size) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations (alloc, alloc_zeroed, realloc) made by this thread so far.
pub fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

/// A no-op logger (non-variadic: see `fmi_host::Logger6`).
unsafe extern "C" fn logger6(
    _env: *mut c_void,
    _name: fmi2String,
    _status: c_int,
    _category: fmi2String,
    _fmt: fmi2String,
    _text: *const c_char,
) {
}

/// Callbacks with the no-op logger and no memory functions.
pub fn callbacks() -> fmi2CallbackFunctions {
    fmi_host::callbacks_with(logger6, std::ptr::null_mut())
}

/// The counter works: a heap allocation on this thread is seen.
pub fn assert_counter_sees_allocations() {
    let before = allocs();
    let b = std::hint::black_box(Box::new([0u8; 64]));
    drop(b);
    assert!(
        allocs() > before,
        "the counting allocator saw no allocation"
    );
}

/// The allocations in a plant's timed run of `step(k, t, h, u)`, the k-th
/// communication step of `h` from `t` (the time computed as the FMU does)
/// with the input `u` (5 Hz, 0.02): after a warm-up of 10 x 1e-5 s (the
/// first step chooses the initial step size), 20000 x 1e-5 s (one clipped
/// internal step each) and 500 x 1e-3 s (several internal steps: FSAL,
/// step-size control, rejections) are counted.
pub fn allocations_in_steps(mut step: impl FnMut(usize, f64, f64, f64)) -> usize {
    let mut t_now = 0.0f64;
    let mut run = |steps: usize, h: f64| {
        let t_base = t_now;
        for k in 0..steps {
            let t = t_base + k as f64 * h;
            let u = 0.02 * (2.0 * std::f64::consts::PI * 5.0 * t).sin();
            step(k, t, h, u);
        }
        t_now = t_base + steps as f64 * h;
    };
    run(10, 1e-5);
    let a0 = allocs();
    run(20_000, 1e-5);
    run(500, 1e-3);
    allocs() - a0
}

/// An FMI 2.0 Co-Simulation instance named `$name` of the model `$info`
/// (a `ModelInfo`), from the C ABI that `export_fmu!` compiled into this
/// test binary (its functions in scope), in Initialization Mode after
/// fmi2SetupExperiment (0 to 10 s); the counter sees the instance's own
/// allocations.
#[macro_export]
macro_rules! co_simulation_in_initialization {
    ($name:expr, $info:expr, $cb:expr) => {{
        let ok = fmi_layer::types::fmi2OK as i32;
        let guid = std::ffi::CString::new(fmi_layer::guid($info)).unwrap();
        let (name, cb): (&std::ffi::CStr, &fmi_layer::types::fmi2CallbackFunctions) = ($name, $cb);
        let before_instantiate = common::allocs();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                1, // fmi2CoSimulation
                guid.as_ptr(),
                c"file:///tmp".as_ptr(),
                cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        // The counter sees the C ABI's own allocations (the instance itself).
        assert!(common::allocs() > before_instantiate);
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0) as i32, ok);
            assert_eq!(fmi2EnterInitializationMode(c) as i32, ok);
        }
        c
    }};
}
