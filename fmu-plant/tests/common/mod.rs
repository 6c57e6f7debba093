//! Independent reference code for the tests: the benchmarks' reference
//! (`bench/src/reference.rs`), the plant's equations written again from the
//! paper on plain arrays and a classical fixed-step RK4, using nothing from
//! the crate under test. It is compiled here from its file, not taken as a
//! dependency: the bench crate depends on this crate, so this crate's tests
//! cannot depend on it. One copy, checked against the plant by both its users
//! (these tests; the work-precision benchmark).
// Each test uses a part of it.
#![allow(dead_code, unused_imports)]

#[path = "../../../bench/src/reference.rs"]
mod reference;

pub use reference::{open_loop_rk4, rk4_step, u_open_loop};
