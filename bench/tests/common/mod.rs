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
