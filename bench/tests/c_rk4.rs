//! The C baseline (`bench/c/rk4_plant.c`) against the independent Rust
//! reference of the work–precision benchmark (`bench/src/reference.rs`):
//! two codes written separately from eqs. (1)–(3), the same RK4 and input
//! (u on the 1 ms grid when h = 1 ms), so they agree to round-off.

use fmu_bench::{c_rk4, reference};

#[test]
fn c_rk4_agrees_with_the_rust_reference() {
    let c = c_rk4::open_loop_c(1e-3, 1000, 10).x;
    let r = reference::open_loop_rk4(10);
    for i in 0..4 {
        let scale = r[i].abs().max(1e-3);
        assert!(
            (c[i] - r[i]).abs() <= 1e-10 * scale,
            "component {i}: C {} Rust {}",
            c[i],
            r[i]
        );
    }
}

/// RK4 is 4th order: halving the step divides the error by 16 or more
/// (more at 1 ms, where the steps are not yet in the asymptotic range).
#[test]
fn c_rk4_converges_at_fourth_order() {
    let x_ref = c_rk4::reference(1e-3);
    let err = |sub| (c_rk4::open_loop_c(1e-3, 1000, sub).x[3] - x_ref[3]).abs();
    let ratio = err(2) / err(4);
    assert!(ratio >= 14.0, "error ratio {ratio}");
}
